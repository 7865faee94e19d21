//! Prints the trace of one scenario: `cargo run -p cycle --example trace -- NAME [PRESET]`.

#[path = "../tests/common/scenarios.rs"]
#[allow(dead_code)]
mod scenarios;

use behaviour::{GoalkeeperConfig, Preset};
use field::Field;
use scenarios::NoNoise;

fn main() {
    let mut args = std::env::args().skip(1);
    let name = args.next().unwrap_or_else(|| "fast_approach".into());
    let preset = match args.next().as_deref() {
        Some("report") => Preset::Report,
        Some("report_original") => Preset::ReportOriginal,
        Some("chapter6") => Preset::Chapter6,
        _ => Preset::Ours,
    };
    let field = Field::default();
    let s = match name.as_str() {
        "ball_lost" => scenarios::ball_lost(&field),
        "ghosts_while_lost" => scenarios::ghosts_while_lost(&field),
        "shot_entering_view" => scenarios::shot_entering_view(&field, 4.0),
        "ball_at_kicker" => scenarios::ball_at_kicker(&field),
        "keeper_pushed_out" => scenarios::keeper_pushed_out(&field),
        "doubtful_pose" => scenarios::doubtful_pose(&field),
        _ => scenarios::fast_approach(&field),
    };
    let run = scenarios::run(GoalkeeperConfig::preset(preset), &s, &mut NoNoise);
    for f in &run.frames {
        let o = &f.output;
        println!(
            "t={:5.2} ball=({:5.2},{:5.2}) est={:?}({:5.2},{:5.2}) keeper=({:5.2},{:5.2},{:5.2}) {:>13}/{:<13} u={:5.2} w={:5.2} {:?} {:?} [{}]",
            f.time_s,
            f.ball.x,
            f.ball.y,
            o.trace.ball.status,
            o.trace.ball.position.x,
            o.trace.ball.position.y,
            f.keeper.position.x,
            f.keeper.position.y,
            f.keeper.heading(),
            o.trace.behaviour.name(),
            o.trace.task.name(),
            o.twist.linear_mps,
            o.twist.angular_radps,
            o.kick,
            o.vision,
            o.trace.predicates
        );
    }
}
