//! Properties of the whole step over random inputs.

use behaviour::{Goalkeeper, GoalkeeperConfig, Preset};
use field::{Point2, Pose2, Vector2};
use messages::{BallDetection, CycleInput, PoseEstimate, PoseSource};
use proptest::prelude::*;

fn preset(i: usize) -> Preset {
    Preset::ALL[i % Preset::ALL.len()]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Any finite input sequence gives finite commands, and never panics.
    #[test]
    fn finite_in_finite_out(
        p in 0usize..4,
        frames in prop::collection::vec(
            (prop::option::of((-6.0f64..6.0, -4.0f64..4.0)), -6.0f64..6.0, -4.0f64..4.0, -4.0f64..4.0,
             prop::option::of((-8.0f64..8.0, -8.0f64..8.0)), any::<bool>()),
            1..60),
    ) {
        let mut gk = Goalkeeper::new(GoalkeeperConfig::preset(preset(p))).unwrap();
        let opponents = [Point2::new(-3.0, 0.5)];
        for (k, (ball, x, y, h, v, odo)) in frames.into_iter().enumerate() {
            let out = gk.step(&CycleInput {
                time_s: k as f64 * 0.1,
                ball: ball.map(|(bx, by)| BallDetection {
                    position: Point2::new(bx, by),
                    velocity_mps: v.map(|(vx, vy)| Vector2::new(vx, vy)),
                    captured_s: k as f64 * 0.1,
                }),
                keeper: PoseEstimate {
                    pose: Pose2::from_xy_heading(x, y, h),
                    source: if odo { PoseSource::Odometry } else { PoseSource::Truth },
                    age_s: k as f64,
                    suspect: false,
                },
                opponents: &opponents,
                ..CycleInput::default()
            });
            prop_assert!(out.twist.linear_mps.is_finite() && out.twist.angular_radps.is_finite(), "{out:?}");
            prop_assert!(out.trace.fault.is_none(), "{:?}", out.trace.fault);
        }
    }

    /// With the inputs frozen (no localization timer, ball away from the kicker),
    /// the behaviour settles within a few cycles and then stays.
    #[test]
    fn frozen_inputs_freeze_the_behaviour(
        p in 0usize..4,
        bx in -4.5f64..4.5, by in -2.4f64..2.4,
        x in -4.9f64..-3.0, y in -1.5f64..1.5, h in -3.1f64..3.1,
    ) {
        let keeper = Pose2::from_xy_heading(x, y, h);
        prop_assume!(keeper.position.distance(Point2::new(bx, by)) > 1.0);
        let mut config = GoalkeeperConfig::preset(preset(p));
        config.predicates.go_localize = 0;
        let mut gk = Goalkeeper::new(config).unwrap();
        let mut behaviours = Vec::new();
        for k in 0..30 {
            let out = gk.step(&CycleInput {
                time_s: k as f64 * 0.1,
                ball: Some(BallDetection::at(Point2::new(bx, by), k as f64 * 0.1)),
                keeper: PoseEstimate::truth(keeper),
                keeper_twist: Some(kinematics::Twist::ZERO),
                ..CycleInput::default()
            });
            behaviours.push((out.trace.behaviour, out.trace.task));
        }
        let settled = behaviours[10];
        prop_assert!(behaviours[10..].iter().all(|b| *b == settled), "{behaviours:?}");
    }
}
