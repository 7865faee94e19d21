//! The trackers run on capture times: each detection updates the track at its
//! frame's `captured_s`, the estimate is predicted to now, and a capture time
//! out of sequence, duplicated, in the future or non-finite is refused.

use behaviour::tracker::{BallTracker, KalmanConfig, KalmanTracker, TrackerConfig};
use behaviour::{Goalkeeper, GoalkeeperConfig};
use field::{Point2, Pose2, Vector2, World};
use messages::{
    BallDetection, BallSource, CycleInput, InputFault, PoseEstimate, TeamBall, TrackStatus,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// The camera: a keeper before its goal (world frame), for the range noise.
const OBSERVER: Option<Point2<World>> = Some(Point2::new(-4.5, 0.0));

/// A ball rolling from (3, 1) towards the own goal at 5 m/s (world frame).
fn truth(t: f64) -> Point2<World> {
    Point2::new(3.0, 1.0) + Vector2::new(-5.0, -0.6) * t
}

/// The frames of a 30 Hz camera whose latency is drawn, per frame, uniformly in
/// 60–160 ms (seeded), with 2 cm noise, over `duration_s`: (delivered, captured,
/// seen), in delivery order (a frame may overtake the one before it).
fn jittered_frames(seed: u64, duration_s: f64) -> Vec<(f64, f64, Point2<World>)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 0.02).unwrap();
    let count = (duration_s * 30.0) as usize;
    let mut frames: Vec<_> = (0..count)
        .map(|k| {
            let captured = k as f64 / 30.0;
            let latency = rng.random_range(0.06..0.16);
            let p = truth(captured);
            let seen = Point2::new(p.x + noise.sample(&mut rng), p.y + noise.sample(&mut rng));
            (captured + latency, captured, seen)
        })
        .collect();
    frames.sort_by(|a, b| a.0.total_cmp(&b.0));
    frames
}

/// Mean error at now of the ball estimate over the frames after the first
/// 0.3 s: with `capture_time`, the detection's own capture time and the
/// estimate as given; without (the loop before), every detection stamped with
/// the cycle time and the estimate predicted by a fixed 0.1 s.
fn mean_error_at_now(seed: u64, capture_time: bool) -> (f64, usize) {
    let mut tracker = BallTracker::new(&TrackerConfig::default()).unwrap();
    let (mut sum, mut n, mut overtaken) = (0.0, 0, 0);
    let mut newest = f64::NEG_INFINITY;
    for (now, captured, seen) in jittered_frames(seed, 1.5) {
        if captured < newest {
            overtaken += 1;
        }
        newest = newest.max(captured);
        let stamp = if capture_time { captured } else { now };
        let e = tracker.update(now, Some(BallDetection::at(seen, stamp)), OBSERVER);
        if now < 0.3 || !e.is_valid() {
            continue;
        }
        let at_now = if capture_time {
            e.position
        } else {
            e.predicted_position(0.1, 0.0)
        };
        sum += at_now.distance(truth(now));
        n += 1;
    }
    // The cycle-time track loses the ball at times (its gate sees a jittered
    // path); the frames it keeps are scored.
    let needed = if capture_time { 30 } else { 10 };
    assert!(
        n >= needed,
        "only {n} estimates (capture time: {capture_time})"
    );
    (sum / n as f64, overtaken)
}

#[test]
fn capture_time_filtering_follows_a_jittered_latency() {
    for seed in [1, 2, 3] {
        let (with, overtaken) = mean_error_at_now(seed, true);
        let (without, _) = mean_error_at_now(seed, false);
        assert!(overtaken > 0, "seed {seed}: no frame overtook another");
        assert!(with < 0.05, "seed {seed}: capture-time error {with} m");
        assert!(
            without > 0.12 && without > 3.0 * with,
            "seed {seed}: cycle-time error {without} m vs {with} m"
        );
    }
}

/// A tracker following the ball of [`truth`] on frames captured every 0.1 s
/// and delivered 0.1 s later, up to the frame captured at 0.9 s.
fn tracking() -> KalmanTracker {
    let mut t = KalmanTracker::new(KalmanConfig::default()).unwrap();
    for k in 0..10 {
        let captured = f64::from(k) * 0.1;
        t.update(
            captured + 0.1,
            Some(BallDetection::at(truth(captured), captured)),
            OBSERVER,
        );
    }
    t
}

#[test]
fn out_of_sequence_duplicate_future_and_nonfinite_captures_are_refused() {
    let now = 1.1;
    let mut reference = tracking();
    let expected = reference.update(now, None, OBSERVER);
    assert_eq!(expected.status, TrackStatus::Coasting);
    assert!(expected.position.distance(truth(now)) < 0.05);
    let ghost = Point2::new(2.0, -1.0);
    for captured in [0.5, 0.9, now + 0.5, f64::NAN, f64::INFINITY, now - 5.0] {
        let mut t = tracking();
        let e = t.update(now, Some(BallDetection::at(ghost, captured)), OBSERVER);
        assert!(!e.accepted_detection, "captured at {captured}");
        assert_eq!(e, expected, "captured at {captured}");
    }
    // An older frame that truly is the ball is refused too: the track never rewinds.
    let mut t = tracking();
    let e = t.update(now, Some(BallDetection::at(truth(0.85), 0.85)), OBSERVER);
    assert_eq!(e, expected);
    // A frame later than the last one, however late it arrives, is taken at its capture.
    let mut t = tracking();
    let e = t.update(now, Some(BallDetection::at(truth(0.95), 0.95)), OBSERVER);
    assert!(e.accepted_detection);
    assert!(e.position.distance(truth(now)) < 0.03, "{:?}", e.position);
    // Within the clock tolerance a capture just after now is taken as now.
    let mut t = tracking();
    let e = t.update(
        now,
        Some(BallDetection::at(truth(now), now + 0.005)),
        OBSERVER,
    );
    assert!(e.accepted_detection);
    assert_eq!(e.age_s, 0.0);
}

fn keeper_input<'a>(
    time_s: f64,
    ball: Option<BallDetection>,
    team: &'a [TeamBall],
) -> CycleInput<'a> {
    CycleInput {
        time_s,
        ball,
        keeper: PoseEstimate::truth(Pose2::from_xy_heading(-4.0, 0.0, -1.5)),
        team_balls: team,
        ..CycleInput::default()
    }
}

#[test]
fn the_keeper_flags_a_bad_capture_time_and_keeps_running() {
    let mut gk = Goalkeeper::new(GoalkeeperConfig::ours()).unwrap();
    for captured in [f64::NAN, 5.0, -10.0] {
        let out = gk.step(&keeper_input(
            1.0,
            Some(BallDetection::at(truth(0.0), captured)),
            &[],
        ));
        assert_eq!(
            out.trace.fault,
            Some(InputFault::DetectionTime),
            "{captured}"
        );
        assert!(!out.trace.ball.accepted_detection);
        assert!(out.twist.linear_mps.is_finite() && out.twist.angular_radps.is_finite());
    }
}

#[test]
fn the_team_ball_is_tracked_at_its_capture_time() {
    let config = GoalkeeperConfig::ours();
    let mut gk = Goalkeeper::new(config).unwrap();
    // Own frames captured every 0.1 s, 0.1 s late, until the one captured at 0.5 s …
    let mut last = None;
    for k in 0..=5 {
        let captured = f64::from(k) * 0.1;
        let det = BallDetection::at(truth(captured), captured);
        last = Some(gk.step(&keeper_input(captured + 0.1, Some(det), &[])).trace);
    }
    assert_eq!(last.unwrap().ball.status, TrackStatus::Tracking);
    // … then only a teammate's ball, seen `age_s` before each cycle (the gate
    // admits up to `team_ball_max_age_s`, 0.3 s).
    let age_s = 0.25;
    assert!(age_s <= config.improvements.team_ball_max_age_s);
    let mut accepted = 0;
    for k in 7..=12 {
        let now = f64::from(k) * 0.1;
        let team = [TeamBall {
            robot: 2,
            position: truth(now - age_s),
            velocity_mps: None,
            age_s,
            spread_m: Some(0.02),
        }];
        let out = gk.step(&keeper_input(now, None, &team));
        assert_eq!(out.trace.ball_source, BallSource::Team { robot: 2 });
        let e = out.trace.ball;
        if e.accepted_detection {
            accepted += 1;
            // At now, not where the teammate saw it (1.3 m back at 5 m/s × 0.25 s).
            assert!(
                e.position.distance(truth(now)) < 0.05,
                "{k}: {:?}",
                e.position
            );
            assert_eq!(e.age_s, 0.0);
        }
    }
    assert!(accepted >= 5, "{accepted} team balls accepted");
    // A teammate ball captured before the keeper's newest frame is refused.
    let mut gk = Goalkeeper::new(config).unwrap();
    for k in 0..=5 {
        let captured = f64::from(k) * 0.1;
        let det = BallDetection::at(truth(captured), captured);
        gk.step(&keeper_input(captured + 0.1, Some(det), &[]));
    }
    let stale = [TeamBall {
        robot: 2,
        position: Point2::new(0.0, -2.0),
        velocity_mps: None,
        age_s: 0.25,
        spread_m: Some(0.02),
    }];
    // Captured at 0.45 s, before the own frame of 0.5 s.
    let out = gk.step(&keeper_input(0.7, None, &stale));
    assert!(!out.trace.ball.accepted_detection);
    assert!(out.trace.ball.position.distance(truth(0.7)) < 0.05);
}
