//! A simulated game of shots through the goalkeeper's control loop gives the
//! same outcomes as `experiment::Experiment` over the same shots, configured alike.
//!
//! Same code: both step `sim::ShotRun` with the same per-shot seeds, and both
//! decide with `behaviour::Goalkeeper::step`. Configured alike: the loop's pose
//! is ground truth (`pose_source = truth`, no odometry slip) and the stand-in
//! self-localization never answers, since the experiment's keeper has no
//! vision. What still differs is below the last bits of the inputs: time
//! passes through the hardware interface's integer-nanosecond `Timestamp`, the
//! measured (u, ω) through wheel speeds, the ball through the robot frame. So
//! the test compares every shot's outcome, not the bits of every cycle.

mod common;

use experiment::{Experiment, Summary};
use sim::Outcome;
use simrobot::Script;

#[test]
fn a_game_through_the_loop_matches_the_experiment_shot_for_shot() {
    let c = common::config(&[
        "pose_source=truth",
        "sim.odometry_slip_sd=0",
        "sim.localization.enabled=false",
    ]);
    let shots = c.robot.shots.shots().unwrap();
    assert_eq!(shots.len(), 625);
    let (robot, mut dev, mut core) = common::sim(&c, Script::Shots(shots.clone()));
    let stats = common::run(&c, &mut dev, &mut core, None);
    let game = robot.results();
    assert_eq!(game.len(), shots.len());
    assert_eq!(stats.restarts, 625);

    let experiment = Experiment::new(runtime::backend::experiment_config(&c)).unwrap();
    let records = experiment.run_all(&shots, &|| {}).unwrap();
    let mut max_dt = 0.0f64;
    for (g, r) in game.iter().zip(&records) {
        assert_eq!(g.shot, r.shot);
        assert_eq!(
            g.result.outcome, r.result.outcome,
            "shot {} differs: game {:?}, experiment {:?}",
            g.index, g.result, r.result
        );
        // A touched ball bounces on until it stops or is cleared, and a second
        // touch may come from last-bit differences in the keeper's motion: the
        // first touch must agree, the end time only for untouched shots.
        match (g.result.contact, r.result.contact) {
            (Some(a), Some(b)) => assert!(a.distance(b) < 1e-6, "shot {}: {a:?} {b:?}", g.index),
            (None, None) => max_dt = max_dt.max((g.result.time_s - r.result.time_s).abs()),
            _ => panic!("shot {}: touched in one run only", g.index),
        }
    }
    // Same outcome at (nearly) the same instant: any divergence is rounding.
    assert!(max_dt < 1e-6, "largest end-time difference {max_dt} s");
    let s = Summary::of(&records);
    let saves = game
        .iter()
        .filter(|g| g.result.outcome == Outcome::Save)
        .count();
    let goals = game
        .iter()
        .filter(|g| g.result.outcome == Outcome::Goal)
        .count();
    assert_eq!((saves, goals), (s.saves, s.goals));
    assert!(
        s.saves > 0 && s.goals > 0,
        "the shots should hold both saves and goals: {s:?}"
    );
}
