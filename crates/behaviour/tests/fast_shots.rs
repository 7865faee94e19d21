//! Fast shots start a track: the Kalman tracker's pairing gate follows its
//! maximum ball speed, so 10 and 12 m/s shots lock at 5 Hz and at 30 Hz.

use behaviour::TrackerKind;
use behaviour::tracker::{BallTracker, KalmanConfig, TrackerConfig};
use field::{Point2, Vector2, World};
use messages::{BallDetection, TrackStatus};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};

/// The camera: a keeper before its goal (world frame), for the range noise.
const OBSERVER: Option<Point2<World>> = Some(Point2::new(-4.5, 0.0));

/// Frames of a shot from (0, 1) towards the own goal (world −x) at `speed_mps`,
/// seen at `rate_hz` with 3 cm noise over 10 m; returns the frame at which the track was
/// confirmed and its velocity error there, m/s.
fn lock(speed_mps: f64, rate_hz: f64, kalman: KalmanConfig) -> Option<(usize, f64)> {
    let mut tracker = BallTracker::new(&TrackerConfig {
        kind: TrackerKind::Kalman,
        kalman,
        ..TrackerConfig::default()
    })
    .unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let noise = Normal::new(0.0, 0.03).unwrap();
    let v = Vector2::new(-speed_mps, 0.2);
    // 10 m of flight (a 12 m/s shot gives four frames at 5 Hz).
    let frames = (10.0 / speed_mps * rate_hz).floor() as usize;
    for k in 0..frames {
        let t = k as f64 / rate_hz;
        let p = Point2::new(4.0, 1.0) + v * t;
        let seen = Point2::new(p.x + noise.sample(&mut rng), p.y + noise.sample(&mut rng));
        let e = tracker.update(t, Some(BallDetection::at(seen, t)), OBSERVER);
        if e.status == TrackStatus::Tracking {
            return Some((k, (e.velocity_or_zero() - v).norm()));
        }
    }
    None
}

#[test]
fn ten_and_twelve_metre_per_second_shots_lock_at_5_and_30_hz() {
    // At 5 Hz the frames are farther apart than `fast_pair_speed_mps` (8 m/s)·Δt
    // + 3σ allows: one more frame to confirm; at 30 Hz they are not.
    for (speed, rate, confirm_frame) in [
        (10.0, 5.0, 3),
        (12.0, 5.0, 3),
        (10.0, 30.0, 2),
        (12.0, 30.0, 2),
    ] {
        {
            let (frame, dv) = lock(speed, rate, KalmanConfig::default())
                .unwrap_or_else(|| panic!("{speed} m/s at {rate} Hz never tracked"));
            // Velocity within 20 % (frames 33 ms apart with 3 cm noise give
            // about ±1 m/s at 30 Hz).
            assert_eq!(frame, confirm_frame, "{speed} m/s at {rate} Hz");
            assert!(
                dv < 0.2 * speed,
                "{speed} m/s at {rate} Hz: velocity off by {dv} m/s"
            );
        }
    }
}

#[test]
fn the_gate_follows_the_configured_maximum_speed() {
    // The old 8 m/s gate (1.75 m at 5 Hz) never pairs a 10 m/s shot's frames
    // (2 m apart); at 30 Hz it still does (0.33 m apart, gate 0.42 m).
    let old = KalmanConfig {
        max_ball_speed_mps: 8.0,
        ..KalmanConfig::default()
    };
    assert_eq!(lock(10.0, 5.0, old), None);
    assert!(lock(10.0, 30.0, old).is_some());
    // A 6 m/s shot needs no extra frame.
    assert_eq!(
        lock(6.0, 5.0, KalmanConfig::default()).map(|(k, _)| k),
        Some(2)
    );
}
