//! Halt on simulated games: the keeper plays shots with the simulated floor
//! mouse (`mouse.backend = "sim"`) while its wheels slip, it is pushed and it
//! is carried at seeded random times; every cycle's verdict is scored against
//! the simulator's truth. Prints the detection rates and the false alarms
//! (docs/robot.md "Halt: the floor mouse" quotes them):
//!
//! `cargo test -p runtime --test halt_games -- --nocapture`

mod common;

use std::sync::atomic::AtomicBool;
use std::time::Duration;

use field::{Goal, Transform, Vector2, World};
use hardware::{Clock, Timestamp};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use runtime::backend;
use runtime::run::{self, LoopEvent};
use simrobot::{Disturbance, Script};

fn at(s: f64) -> Timestamp {
    Timestamp::from_duration(Duration::from_secs_f64(s))
}

/// One scheduled disturbance and what Halt made of it.
struct Event {
    from: f64,
    until: f64,
    what: Disturbance,
    /// Cycles inside it in which the wheels drove the mouse at Halt's slip
    /// speed or faster (a slip of wheels that stand is no slip); for a carry
    /// only from Halt's lift delay on: lift needs turning wheels after that
    /// long a silence, and wheels that stop sooner show nothing.
    driving: u32,
    detected: bool,
}

#[derive(Default, Debug)]
struct Score {
    events: [(u32, u32); 3],
    quiet_cycles: u64,
    false_alarms: u64,
    quiet_s: f64,
    /// Slips and carries while the wheels stood (not scored).
    standing: u32,
}

fn kind(d: &Disturbance) -> usize {
    match d {
        Disturbance::Slip { .. } => 0,
        Disturbance::Push { .. } => 1,
        Disturbance::Carry { .. } => 2,
    }
}

/// Disturbances from 2 s until `until_s`, every 3–6 s, each 0.6–1.5 s long,
/// drawn from `seed` and scheduled on `robot`.
fn schedule(
    robot: &simrobot::SimRobot,
    seed: u64,
    until_s: f64,
    to_world: &Transform<Goal, World>,
) -> Vec<Event> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut events = Vec::new();
    let mut t = 2.0;
    while t < until_s {
        let len = rng.random_range(0.6..1.5);
        let what = disturbance(&mut rng, to_world);
        robot.disturb(at(t), at(t + len), what).unwrap();
        events.push(Event {
            from: t,
            until: t + len,
            what,
            driving: 0,
            detected: false,
        });
        t += len + rng.random_range(3.0..6.0);
    }
    events
}

/// A slip of 60–90 %, a push of 0.3–0.6 m/s in any direction, or a carry to
/// a pose in front of the goal, equally likely.
fn disturbance(rng: &mut ChaCha8Rng, to_world: &Transform<Goal, World>) -> Disturbance {
    match rng.random_range(0..3u8) {
        0 => Disturbance::Slip {
            fraction: rng.random_range(0.6..0.9),
        },
        1 => {
            let (speed, dir) = (
                rng.random_range(0.3..0.6),
                rng.random_range(-std::f64::consts::PI..std::f64::consts::PI),
            );
            Disturbance::Push {
                velocity_mps: Vector2::<World>::new(speed * dir.cos(), speed * dir.sin()),
            }
        }
        _ => Disturbance::Carry {
            to: to_world.pose(field::Pose2::from_xy_heading(
                rng.random_range(-1.0..1.0),
                rng.random_range(0.5..1.5),
                rng.random_range(-1.5..1.5),
            )),
        },
    }
}

/// A game of `shots` shots with a disturbance every 3–6 s (slip 60–90 %, a
/// push of 0.3–0.6 m/s in any direction, or a 1 m carry), each 0.6–1.5 s long.
fn game(shots: usize, seed: u64, sets: &[&str]) -> Score {
    let limit = format!("shots.limit={shots}");
    let mut all = vec!["mouse.backend=sim", limit.as_str()];
    all.extend_from_slice(sets);
    let c = common::config(&all);
    let (robot, mut dev, mut core) = common::sim(&c, Script::Shots(c.robot.shots.shots().unwrap()));
    let mut events = schedule(
        &robot,
        seed,
        40.0 * shots as f64,
        &c.keeper.field.goal_to_world(),
    );
    let mut score = Score::default();
    let mut last_s = 0.0f64;
    let slip_wheels = c.robot.mouse.halt.slip_wheels_mps;
    let lift_after = c.robot.mouse.halt.lift_after_s;
    let mut on_event = |e: LoopEvent<'_>| {
        let LoopEvent::Cycle(cycle) = e else {
            return;
        };
        let Some(r) = cycle.sensed.floor else {
            return;
        };
        let now = cycle.sensed.now.since_epoch().as_secs_f64();
        let dt = now - last_s;
        last_s = now;
        // An event is scored from its start to Halt's window and lift delay after its end.
        match events
            .iter_mut()
            .find(|ev| now >= ev.from && now < ev.until + 0.35)
        {
            Some(ev) => {
                let hit = match ev.what {
                    Disturbance::Slip { .. } => r.slip,
                    Disturbance::Push { .. } => r.push,
                    Disturbance::Carry { .. } => r.lift,
                };
                ev.detected |= hit;
                let from = match ev.what {
                    Disturbance::Carry { .. } => ev.from + lift_after,
                    _ => ev.from,
                };
                ev.driving +=
                    u32::from(now >= from && now < ev.until && r.wheels_mps >= slip_wheels);
            }
            None if now > 1.0 => {
                score.quiet_cycles += 1;
                score.quiet_s += dt;
                score.false_alarms += u64::from(r.slip || r.push || r.lift);
            }
            None => {}
        }
    };
    let mut board = blackboard::InProcess::alone(1);
    let stats = run::run(
        &mut dev,
        &mut core,
        &backend::loop_config(&c),
        None,
        &mut board,
        &AtomicBool::new(false),
        &mut on_event,
    )
    .unwrap();
    let end = robot.clock().now().since_epoch().as_secs_f64();
    assert_eq!(robot.results().len(), shots, "{stats:?}");
    for ev in events.iter().filter(|ev| ev.until < end) {
        // A slip or a carry while the wheels stood cannot show (Halt's
        // documented blind spot): counted apart.
        if !matches!(ev.what, Disturbance::Push { .. }) && ev.driving < 3 {
            score.standing += 1;
            continue;
        }
        let k = &mut score.events[kind(&ev.what)];
        k.0 += u32::from(ev.detected);
        k.1 += 1;
    }
    score
}

fn rate((hit, of): (u32, u32)) -> f64 {
    f64::from(hit) / f64::from(of.max(1))
}

#[test]
fn halt_finds_slips_pushes_and_carries_in_games_without_false_alarms() {
    for (name, sets) in [
        ("30 Hz", &[][..]),
        ("5 Hz", &["sim.camera.rate_hz=5", "watchdog_ms=400"][..]),
    ] {
        let s = game(200, 22, sets);
        let per_min = s.false_alarms as f64 / (s.quiet_s / 60.0);
        println!(
            "{name}: slip {}/{} ({:.0} %), push {}/{} ({:.0} %), carry {}/{} ({:.0} %), {} slips and carries with the wheels standing not scored; false alarms {} of {} quiet cycles ({:.2} %, {per_min:.2} per minute)",
            s.events[0].0,
            s.events[0].1,
            100.0 * rate(s.events[0]),
            s.events[1].0,
            s.events[1].1,
            100.0 * rate(s.events[1]),
            s.events[2].0,
            s.events[2].1,
            100.0 * rate(s.events[2]),
            s.standing,
            s.false_alarms,
            s.quiet_cycles,
            100.0 * s.false_alarms as f64 / s.quiet_cycles.max(1) as f64,
        );
        for (k, e) in s.events.iter().enumerate() {
            assert!(e.1 >= 5, "{name}: too few events of kind {k}: {s:?}");
        }
        assert!(rate(s.events[1]) >= 0.9, "{name}: {s:?}");
        assert!(rate(s.events[2]) >= 0.9, "{name}: {s:?}");
        assert!(rate(s.events[0]) >= 0.8, "{name}: {s:?}");
        assert!(per_min <= 1.0, "{name}: {s:?}");
    }
}
