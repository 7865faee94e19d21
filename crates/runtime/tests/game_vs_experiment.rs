//! A simulated game of shots through the robot loop gives the same bits as
//! `experiment::Experiment` over the same shots, configured alike
//! (`backend::experiment_config`).
//!
//! Same code: both play every shot in `simrobot::SimWorld`, the one driver of
//! `sim`'s physics, with the same per-shot seeds (frame phase, camera noise,
//! odometry slip, stand-in localization), read in the order the loop reads the
//! simulated robot's devices, and decide with `cycle::CycleCore::step`. The
//! loop's own duties (watchdog, safe start, recording, team) change no command
//! in a simulated game. So every shot must end the same way at the same time
//! after the same number of cycles, with the same first touch — compared with
//! `==`, not within a tolerance.

mod common;

use experiment::{Experiment, ShotRecord};
use runtime::backend;
use runtime::recording::{Recorder, Recording};
use simrobot::{Script, ShotOutcome};

/// The game's shots and, per shot, its recorded cycles (a restart begins a
/// shot), beside the experiment's records of the same shots.
struct Both {
    game: Vec<ShotOutcome>,
    game_cycles: Vec<u32>,
    experiment: Vec<ShotRecord>,
    recording: Recording,
}

fn both(sets: &[&str]) -> Both {
    let c = common::config(sets);
    let shots = c.robot.shots.shots().unwrap();
    assert_eq!(shots.len(), 625);
    let (robot, mut dev, mut core) = common::sim(&c, Script::Shots(shots.clone()));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("game.gkrec");
    let mut rec = Recorder::create(&path, &core).unwrap();
    let stats = common::run(&c, &mut dev, &mut core, Some(&mut rec));
    rec.finish().unwrap();
    assert_eq!(stats.restarts, 625);
    assert_eq!(
        stats.watchdog_stops, 0,
        "a watchdog stop is a command the experiment lacks"
    );
    assert_eq!(stats.held_cycles, 0, "so is a hold of the safe start");
    let recording = Recording::read(&path).unwrap();
    let mut game_cycles: Vec<u32> = Vec::new();
    for r in &recording.cycles {
        if r.sensed.restart {
            game_cycles.push(0);
        }
        *game_cycles
            .last_mut()
            .expect("the first cycle follows a restart") += 1;
    }
    let experiment = Experiment::new(backend::experiment_config(&c)).unwrap();
    let records = experiment.run_all(&shots, &|| {}).unwrap();
    Both {
        game: robot.results(),
        game_cycles,
        experiment: records,
        recording,
    }
}

fn assert_same(b: &Both) {
    assert_eq!(b.game.len(), 625);
    assert_eq!(b.game_cycles.len(), 625);
    for ((g, n), r) in b.game.iter().zip(&b.game_cycles).zip(&b.experiment) {
        assert_eq!(g.shot, r.shot);
        assert_eq!(
            g.result, r.result,
            "shot {}: game {:?}, experiment {:?}",
            g.index, g.result, r.result
        );
        assert_eq!(*n, r.cycles, "shot {}: cycles", g.index);
    }
    let saves = b
        .experiment
        .iter()
        .filter(|r| r.result.contact.is_some())
        .count();
    assert!(
        saves > 100 && saves < 625,
        "the shots should hold touched and untouched ones: {saves} touched"
    );
}

#[test]
fn with_the_true_pose_a_game_is_the_experiment_shot_for_shot() {
    let b = both(&[
        "pose_source=truth",
        "sim.odometry_slip_sd=0",
        "sim.localization.enabled=false",
    ]);
    assert_same(&b);
}

/// Odometry with slip, re-anchored on the stand-in localization's fixes: with
/// a pose doubtful after 1 s the keeper stops to look now and then (the count
/// is printed: `cargo test -p runtime --test game_vs_experiment -- --nocapture`).
#[test]
fn with_slip_and_the_stand_in_localization_a_game_is_the_experiment_shot_for_shot() {
    let b = both(&["keeper.predicates.max_pose_age_s=1"]);
    assert_same(&b);
    // The stand-in answered and re-anchored the odometry: this mode is exercised.
    let fixes = b
        .recording
        .cycles
        .iter()
        .filter(|r| r.output.pose_correction.is_some())
        .count();
    println!("{fixes} pose corrections in the 625 shots");
    assert!(fixes >= 20, "{fixes} pose corrections");
}
