//! Exposed share of the goal mouth (field::ExposedGoal with the keeper's
//! footprint) for the report's arc position against coverage positioning, over
//! a grid of ball positions: `cargo run --release -p behaviour --example coverage`.

use behaviour::GoalkeeperConfig;
use behaviour::improvements::{CoverageLimits, coverage_point, exposed_fraction};
use field::{Goal, Point2, Pose2};

fn main() {
    let c = GoalkeeperConfig::ours();
    let mouth = c.field.config().goal.width_m;
    let limits = CoverageLimits {
        min_depth_m: c.tasks.coverage_min_depth_m,
        max_radius_m: c.tasks.coverage_max_radius_m,
        min_ball_gap_m: c.tasks.coverage_min_ball_gap_m,
    };
    println!(
        "| arc radius | keeper heading | balls | mean exposed, arc | mean exposed, coverage | worst ball, arc | worst ball, coverage |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    for radius in [0.6, 1.2] {
        for (hname, turn) in [
            ("kicker to the field (tangent)", 0.0),
            (
                "turned 90° (the report's Fig. 7.1)",
                std::f64::consts::FRAC_PI_2,
            ),
        ] {
            let (mut sa, mut sc, mut wa, mut wc, mut n) = (0.0, 0.0, 0.0f64, 0.0f64, 0usize);
            for i in -10..=10 {
                for j in 1..=18 {
                    let ball = Point2::<Goal>::new(i as f64 * 0.25, 0.25 + j as f64 * 0.25);
                    let theta = ball.y.atan2(ball.x);
                    let heading = theta - std::f64::consts::FRAC_PI_2 + turn;
                    let arc =
                        Pose2::from_xy_heading(radius * theta.cos(), radius * theta.sin(), heading);
                    if ball.distance(arc.position) < 0.6 {
                        continue;
                    }
                    let cov = Pose2::new(
                        coverage_point(ball, heading, &c.body, mouth, &limits),
                        heading,
                    );
                    let (a, b) = (
                        exposed_fraction(ball, arc, &c.body, mouth),
                        exposed_fraction(ball, cov, &c.body, mouth),
                    );
                    sa += a;
                    sc += b;
                    wa = wa.max(a);
                    wc = wc.max(b);
                    n += 1;
                }
            }
            let n_f = n as f64;
            println!(
                "| {radius} m | {hname} | {n} | {:.3} | {:.3} | {:.3} | {:.3} |",
                sa / n_f,
                sc / n_f,
                wa,
                wc
            );
        }
    }
}
