//! Balls lying close in front of the kicker (`experiment::lying`, the
//! scenario of `shootout lying`): the kicker's blind sector costs KICK_BALL
//! most of them, the front camera wins them back.

use experiment::{Experiment, ExperimentConfig, LyingBallConfig};

/// The share of `count` lying balls kicked, at 5 Hz, with the blind sector
/// and the front camera as given. (At 30 Hz the keeper that has never seen
/// a ball finds most hidden ones by turning on its way to the safe spot, and
/// the probe's share is within the noise of 200 balls: docs/robot.md.)
fn kicked(blind: bool, front: bool, count: usize) -> f64 {
    let mut c = ExperimentConfig::scout_model(behaviour::GoalkeeperConfig::ours());
    c.camera.rate_hz = 5.0;
    if blind {
        c.camera.blind_sector = Some(field::BlindSector::default());
    }
    if front {
        // The 740K as mounted by default: on the left, where the kicker faces.
        c.camera.front = Some(sim::FrontCameraConfig::default());
        c.keeper.tasks.front_camera = true;
    }
    let exp = Experiment::new(c).unwrap();
    let config = LyingBallConfig::default();
    let balls = config.balls(&exp, count, 2003).unwrap();
    let records = exp.run_lying_all(&balls, config.duration_s).unwrap();
    records.iter().filter(|r| r.kicked_at_s.is_some()).count() as f64 / count as f64
}

#[test]
fn the_front_camera_wins_back_the_balls_the_kicker_hides() {
    let open = kicked(false, false, 200);
    let hidden = kicked(true, false, 200);
    let seen = kicked(true, true, 200);
    // Seen all around, the keeper clears nearly every ball; behind the
    // kicker, it loses many (31 % of a thousand at 5 Hz, docs/robot.md);
    // with the front camera it clears them again.
    assert!(open >= 0.95, "{open}");
    assert!(hidden <= open - 0.12, "{hidden} vs {open}");
    assert!(seen >= open - 0.05, "{seen} vs {open}");
}

#[test]
fn bad_lying_ball_settings_are_named() {
    let exp = Experiment::new(ExperimentConfig::scout_model(
        behaviour::GoalkeeperConfig::ours(),
    ))
    .unwrap();
    for (c, name) in [
        (
            LyingBallConfig {
                distance_m: [0.5, 0.3],
                ..LyingBallConfig::default()
            },
            "lying.distance_m",
        ),
        (
            LyingBallConfig {
                bearing_rad: [0.3, 4.0],
                ..LyingBallConfig::default()
            },
            "lying.bearing_rad",
        ),
        (
            LyingBallConfig {
                duration_s: 1e300,
                ..LyingBallConfig::default()
            },
            "lying.duration_s",
        ),
    ] {
        let e = c.balls(&exp, 1, 0).unwrap_err().to_string();
        assert!(e.contains(name), "{e}");
    }
}
