//! The report's ball handling against the Kalman tracker on the scripted
//! scenarios, over many seeds: `cargo run --release -p behaviour --example tracker_compare`.
//! Prints Markdown tables (medians and totals) for docs/behaviour.md.

#[path = "../tests/common/scenarios.rs"]
#[allow(dead_code)]
mod scenarios;

use behaviour::tracker::TrackerKind;
use behaviour::{Goalkeeper, GoalkeeperConfig, Preset};
use field::Field;
use messages::{KickCommand, Predicate};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use scenarios::{Noise, Run, Scenario, Visibility};

struct Seeded(ChaCha8Rng);

impl Noise for Seeded {
    fn gaussian(&mut self) -> f64 {
        self.0.sample(StandardNormal)
    }
    fn uniform(&mut self) -> f64 {
        self.0.random::<f64>()
    }
}

const SEEDS: u64 = 100;

/// Our keeper with the given tracker, so only the tracker differs.
fn keeper(kind: TrackerKind) -> Goalkeeper {
    let mut c = GoalkeeperConfig::preset(Preset::Ours);
    c.tracker.kind = kind;
    Goalkeeper::new(c).unwrap_or_else(|e| panic!("configuration: {e}"))
}

fn runs(kind: TrackerKind, s: &Scenario) -> Vec<Run> {
    (0..SEEDS)
        .map(|seed| {
            scenarios::run(
                &mut keeper(kind),
                s,
                &mut Seeded(ChaCha8Rng::seed_from_u64(seed)),
            )
        })
        .collect()
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

fn fmt(x: Option<f64>, digits: usize) -> String {
    x.map_or("—".into(), |x| format!("{x:.digits$}"))
}

/// Position error RMS of the confirmed estimate over the visible frames until
/// the keeper first kicks (a kick redirects the ball: after it the error
/// measures the keeper's play, not the tracker).
fn position_rms(run: &Run) -> Option<f64> {
    let (sum, n) = run
        .frames
        .iter()
        .take_while(|f| f.output.kick != KickCommand::Kick)
        .filter(|f| f.visible && f.output.trace.ball.is_valid())
        .fold((0.0, 0usize), |(s, n), f| {
            (
                s + f.output.trace.ball.position.distance(f.ball).powi(2),
                n + 1,
            )
        });
    (n > 0).then(|| (sum / n as f64).sqrt())
}

/// RMS velocity error over frames with a velocity and a visible moving ball.
fn velocity_rms(run: &Run, s: &Scenario) -> Option<f64> {
    let (sum, n) = run
        .frames
        .iter()
        .take_while(|f| f.output.kick != KickCommand::Kick)
        // Confirmed estimates only (a tentative pair has an unconfirmed velocity).
        .filter(|f| f.visible && f.time_s >= s.ball.start_s && f.output.trace.ball.is_valid())
        .filter_map(|f| {
            f.output
                .trace
                .ball
                .velocity
                .map(|v| (v.velocity_mps - s.ball.velocity_mps).norm())
        })
        .fold((0.0, 0usize), |(s, n), e| (s + e * e, n + 1));
    (n > 0).then(|| (sum / n as f64).sqrt())
}

/// Velocity samples whose x component has the wrong sign (the report's complaint).
fn wrong_sign(run: &Run, s: &Scenario) -> usize {
    run.frames
        .iter()
        .take_while(|f| f.output.kick != KickCommand::Kick)
        .filter(|f| f.time_s >= s.ball.start_s && f.output.trace.ball.is_valid())
        .filter_map(|f| f.output.trace.ball.velocity)
        .filter(|v| v.velocity_mps.x * s.ball.velocity_mps.x < 0.0)
        .count()
}

fn main() {
    let field = Field::default();
    let kinds = [
        ("report (checkBallMovement + 3-sample)", TrackerKind::Report),
        ("Kalman (ours)", TrackerKind::Kalman),
    ];

    println!("Seeds per cell: {SEEDS}. Detection noise σ = 3 cm per axis unless stated.\n");
    println!("#### Frames to lock onto a shot entering the view at 10 Hz (1 = first frame)\n");
    println!(
        "| tracker | speed | median | worst | never locked |\n| --- | --- | --- | --- | --- |"
    );
    for (name, kind) in kinds {
        for speed in [1.0, 2.0, 4.0, 6.0] {
            let s = Scenario {
                miss_probability: 0.1,
                ..scenarios::shot_entering_view(&field, speed)
            };
            let r = runs(kind, &s);
            let locks: Vec<f64> = r
                .iter()
                .filter_map(|r| r.frames_to_lock().map(|k| k as f64))
                .collect();
            let never = r.len() - locks.len();
            let worst = locks
                .iter()
                .copied()
                .fold(None, |m: Option<f64>, x| Some(m.map_or(x, |m| m.max(x))));
            println!(
                "| {name} | {speed} m/s | {} | {} | {never}/{SEEDS} |",
                fmt(median(locks), 0),
                fmt(worst, 0)
            );
        }
    }

    println!("\n#### Estimate quality on a 2 m/s shot, σ = 5 cm, 10 % misses\n");
    println!(
        "| tracker | position RMS (m, median over seeds) | velocity RMS (m/s, median) | wrong-sign vₓ samples (total) |\n| --- | --- | --- | --- |"
    );
    let s = Scenario {
        detection_std_m: 0.05,
        miss_probability: 0.1,
        visibility: Visibility::Always,
        ..scenarios::shot_entering_view(&field, 2.0)
    };
    for (name, kind) in kinds {
        let r = runs(kind, &s);
        let pos = median(r.iter().filter_map(position_rms).collect());
        let vel = median(r.iter().filter_map(|x| velocity_rms(x, &s)).collect());
        let wrong: usize = r.iter().map(|x| wrong_sign(x, &s)).sum();
        println!("| {name} | {} | {} | {wrong} |", fmt(pos, 3), fmt(vel, 2));
    }

    println!("\n#### False shot alarms on a still ball 2.5 m out, σ = 5 cm, 10 % misses, 10 s\n");
    println!(
        "| tracker | frames with `ball_moving_towards_goal` (total) | frames with a valid ball (total) |\n| --- | --- | --- |"
    );
    let still = Scenario {
        duration_s: 10.0,
        detection_std_m: 0.05,
        miss_probability: 0.1,
        visibility: Visibility::Always,
        ..scenarios::ball_lost(&field)
    };
    for (name, kind) in kinds {
        let r = runs(kind, &still);
        let alarms: usize = r
            .iter()
            .map(|x| {
                x.frames
                    .iter()
                    .filter(|f| {
                        f.output
                            .trace
                            .predicates
                            .has(Predicate::BallMovingTowardsGoal)
                    })
                    .count()
            })
            .sum();
        let valid: usize = r
            .iter()
            .map(|x| {
                x.frames
                    .iter()
                    .filter(|f| f.output.trace.ball.is_valid())
                    .count()
            })
            .sum();
        println!("| {name} | {alarms} | {valid} |");
    }

    println!("\n#### Orange ghosts\n");
    println!(
        "| tracker | scenario | ghosts (total) | accepted ghosts (total) | frames believing a ball > 0.5 m off (total) |\n| --- | --- | --- | --- | --- |"
    );
    let lost = scenarios::ghosts_while_lost(&field);
    let rolled_out = Scenario {
        ghost_probability: 0.4,
        ..scenarios::ball_lost(&field)
    };
    let tracked = Scenario {
        ghost_replace_probability: 0.1,
        ..scenarios::ball_lost(&field)
    };
    let tracked = Scenario {
        visibility: Visibility::Always,
        duration_s: 6.0,
        ..tracked
    };
    for (sname, s) in [
        ("ball never seen, ghost in 40 % of frames", &lost),
        ("ball leaves view at 1 s, then ghosts in 40 %", &rolled_out),
        ("ball in view, a ghost replaces it in 10 %", &tracked),
    ] {
        for (name, kind) in kinds {
            let r = runs(kind, s);
            let ghosts: usize = r.iter().map(Run::ghosts).sum();
            let accepted: usize = r.iter().map(Run::false_acceptances).sum();
            let wrong: usize = r.iter().map(|x| x.wrong_ball_frames(0.5)).sum();
            println!("| {name} | {sname} | {ghosts} | {accepted} | {wrong} |");
        }
    }
}
