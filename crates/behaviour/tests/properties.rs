//! Properties of the whole step over random inputs.

mod common;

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
                keeper_twist: None,
                floor_still: None,
                localization: None,
                teammates: &[],
                team_balls: &[],
                opponents: &opponents,
                free_sector: None,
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
                keeper: PoseEstimate { pose: keeper, source: PoseSource::Truth, age_s: 0.0, suspect: false },
                keeper_twist: Some(kinematics::Twist::ZERO),
                floor_still: None,
                localization: None,
                teammates: &[],
                team_balls: &[],
                opponents: &[],
                free_sector: None,
            });
            behaviours.push((out.trace.behaviour, out.trace.task));
        }
        let settled = behaviours[10];
        prop_assert!(behaviours[10..].iter().all(|b| *b == settled), "{behaviours:?}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Whatever the keeper's heading and the opponents, a kick never points
    /// towards the own goal (more than `kick_max_angle_rad` from world +x).
    /// The keeper stands 0.6–1.4 m out and up to 1.5 m to either side of the
    /// goal centre, past the posts (1133b88 had narrowed this to ±1.0 m: a
    /// keeper that starts further than `predicates.far_m` (2 m) from the goal centre
    /// — the domain's corners — first goes back to its area (Go2Area) and
    /// never kicks; that is the machine's rule, not a wrong kick, so such
    /// starts are exempt from having to kick, not from the property).
    #[test]
    fn kicks_never_go_towards_the_own_goal(
        h in -3.1f64..3.1, ox in -4.0f64..0.0, oy in -2.0f64..2.0, kx in 0.6f64..1.4, ky in -1.5f64..1.5,
    ) {
        let field = field::Field::default();
        // In front of its goal, where the keeper plays the ball (kx m out).
        let keeper = Pose2::from_xy_heading(-field.half_length_m() + kx, ky, h);
        let mount = GoalkeeperConfig::ours().kicker.mount_rad();
        let ball = keeper.position + Vector2::from_angle(h + mount) * 0.33;
        let s = common::scenarios::Scenario {
            keeper_start: keeper,
            ball: common::scenarios::BallPath::still(ball),
            opponents: vec![Point2::new(ox, oy)],
            duration_s: 6.0,
            ..common::scenarios::ball_at_kicker(&field)
        };
        let mut gk = Goalkeeper::new(GoalkeeperConfig::ours()).unwrap();
        let run = common::scenarios::run(&mut gk, &s, &mut common::scenarios::NoNoise);
        // The kick is decided on the pose predicted `lookahead_s` ahead, with the
        // kicker within the facing tolerance of the ball.
        let c = GoalkeeperConfig::ours();
        let limit = c.tasks.kick_max_angle_rad + c.tasks.kick_facing_tolerance_rad;
        let kicks: Vec<_> = run.frames.iter().filter(|f| f.output.kick == messages::KickCommand::Kick).collect();
        // The property must be exercised: the ball lies at the kicker, the keeper
        // kicks — wherever it starts inside its area.
        let from_goal = kx.hypot(ky);
        if from_goal < c.predicates.far_m - 0.05 {
            prop_assert!(!kicks.is_empty(), "no kick in {} frames", run.frames.len());
        }
        for f in kicks {
            let dir = f.keeper.heading() + mount + f.output.twist.angular_radps * c.improvements.lookahead_s;
            prop_assert!(field::angle_difference(dir, 0.0).abs() <= limit + 0.05, "kick at {dir} rad");
        }
    }
}
