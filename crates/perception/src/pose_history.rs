//! The keeper's recent odometry poses, so that what a frame saw is converted with
//! the pose the robot had when the frame was *captured* — a frame reaches the
//! cycle about 0.1 s late, and turning at 3 rad/s the pose at delivery is 0.3 rad
//! off (0.9 m at 3 m range). A self-localization fix, itself valid at its frame's
//! capture time, corrects the whole history, not just the present.
//!
//! The control cycle keeps one (to convert what a frame saw), and so does a
//! vision that tracks the pose (to predict from one capture to the next).

use std::collections::VecDeque;
use std::time::Duration;

use field::{Odometry, Pose2, Transform, World, angle_difference};
use hardware::Timestamp;
use kinematics::Twist;

/// Readings kept at most (30 Hz for 4 s; no allocation after construction).
const CAPACITY: usize = 128;

/// One odometry reading: the pose and, when measured, the base's twist then.
type Reading = (Timestamp, Pose2<Odometry>, Option<Twist>);

/// Odometry poses over the last `horizon`, oldest first.
#[derive(Clone, Debug)]
pub struct PoseHistory {
    samples: VecDeque<Reading>,
    horizon: Duration,
}

impl PoseHistory {
    /// An empty history keeping readings for `horizon` (at least 1 s is meant:
    /// longer than any frame latency).
    #[must_use]
    pub fn new(horizon: Duration) -> Self {
        Self {
            samples: VecDeque::with_capacity(CAPACITY),
            horizon,
        }
    }

    /// When the newest reading was measured, if any.
    #[must_use]
    pub fn newest(&self) -> Option<Timestamp> {
        self.samples.back().map(|(t, _, _)| *t)
    }

    /// Forgets everything (the odometry was redefined).
    pub fn clear(&mut self) {
        self.samples.clear();
    }

    /// Adds a reading, with the twist measured with it if [`Self::at`] is to
    /// use it; one older than the newest (a clock step back) restarts the history.
    pub fn push(&mut self, at: Timestamp, pose: Pose2<Odometry>, twist: Option<Twist>) {
        if self.samples.back().is_some_and(|(t, _, _)| *t > at) {
            self.samples.clear();
        }
        while self.samples.len() >= CAPACITY
            || self
                .samples
                .front()
                .is_some_and(|(t, _, _)| at.saturating_since(*t) > self.horizon)
        {
            self.samples.pop_front();
        }
        self.samples.push_back((at, pose, twist));
    }

    /// The pose at `at`, interpolated between the readings around it; clamped to
    /// the oldest or newest reading outside the history. `None` when empty.
    ///
    /// With both readings' twists: cubic Hermite in position and heading, the
    /// end slopes from the twists (exact for constant acceleration in a straight
    /// line or on the spot). Without: linear (exact for a steady turn on the spot,
    /// within a few mm for an arc between 30 Hz readings, but several cm and
    /// 0.03 rad off between 5 Hz readings of a keeper that starts a dash).
    #[must_use]
    pub fn at(&self, at: Timestamp) -> Option<Pose2<Odometry>> {
        let i = self.samples.partition_point(|(t, _, _)| *t <= at);
        if i == 0 {
            return self.samples.front().map(|(_, p, _)| *p);
        }
        let Some(&(t1, p1, w1)) = self.samples.get(i) else {
            return self.samples.back().map(|(_, p, _)| *p);
        };
        let (t0, p0, w0) = self.samples[i - 1];
        let span = t1.saturating_since(t0).as_secs_f64();
        if span <= 0.0 {
            return Some(p0);
        }
        let a = at.saturating_since(t0).as_secs_f64() / span;
        let turn = angle_difference(p1.heading(), p0.heading());
        let Some((w0, w1)) = w0.zip(w1) else {
            return Some(Pose2::from_xy_heading(
                p0.position.x + a * (p1.position.x - p0.position.x),
                p0.position.y + a * (p1.position.y - p0.position.y),
                p0.heading() + a * turn,
            ));
        };
        // Hermite basis: value weights h00, h01 and slope weights h10, h11 (× span).
        let (a2, a3) = (a * a, a * a * a);
        let (h00, h01) = (2.0 * a3 - 3.0 * a2 + 1.0, 3.0 * a2 - 2.0 * a3);
        let (h10, h11) = ((a3 - 2.0 * a2 + a) * span, (a3 - a2) * span);
        let (s0, c0) = p0.heading().sin_cos();
        let (s1, c1) = p1.heading().sin_cos();
        let (u0, u1) = (w0.linear_mps, w1.linear_mps);
        Some(Pose2::from_xy_heading(
            h00 * p0.position.x + h01 * p1.position.x + h10 * u0 * c0 + h11 * u1 * c1,
            h00 * p0.position.y + h01 * p1.position.y + h10 * u0 * s0 + h11 * u1 * s1,
            p0.heading() + h01 * turn + h10 * w0.angular_radps + h11 * w1.angular_radps,
        ))
    }

    /// A fix says the robot was at `fix` at `at`: every reading is moved by the
    /// rigid correction that takes the history's pose at `at` onto the fix, and
    /// the correction is returned (to move the present pose too). The history
    /// then reads in the odometry redefined on the world frame (as the base's
    /// does once it is reset to the corrected present pose). `None` when empty.
    pub fn correct(
        &mut self,
        at: Timestamp,
        fix: Pose2<World>,
    ) -> Option<Transform<Odometry, World>> {
        let then = self.at(at)?;
        let delta = then.robot_to_frame().inverse().then(&fix.robot_to_frame());
        for (_, p, _) in &mut self.samples {
            *p = Odometry::aligned(delta.pose(*p));
        }
        Some(delta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn ms(t: u64) -> Timestamp {
        Timestamp::from_duration(Duration::from_millis(t))
    }

    #[test]
    fn interpolates_a_spin_and_clamps_outside() {
        let mut h = PoseHistory::new(Duration::from_secs(1));
        assert!(h.at(ms(0)).is_none());
        // Spinning at 3 rad/s, read at 30 Hz (33 ms), across the ±π seam.
        for k in 0..60u64 {
            let t = k * 33;
            h.push(
                ms(t),
                Pose2::from_xy_heading(1.0, 2.0, 2.5 + 3.0 * t as f64 / 1000.0),
                None,
            );
        }
        let p = h.at(ms(1900)).unwrap();
        let want = field::normalize_angle(2.5 + 3.0 * 1.9);
        assert_abs_diff_eq!(angle_difference(p.heading(), want), 0.0, epsilon = 1e-9);
        assert_abs_diff_eq!(p.position.x, 1.0, epsilon = 1e-12);
        // Older than the horizon: forgotten, the oldest kept answers.
        let oldest = h.at(ms(0)).unwrap();
        assert!(angle_difference(oldest.heading(), field::normalize_angle(2.5)).abs() > 1.0);
        let newest = h.at(ms(5000)).unwrap();
        assert_abs_diff_eq!(
            angle_difference(newest.heading(), field::normalize_angle(2.5 + 3.0 * 1.947)),
            0.0,
            epsilon = 1e-9
        );
    }

    #[test]
    fn a_late_fix_moves_the_whole_history() {
        let mut h = PoseHistory::new(Duration::from_secs(1));
        // Driving +x at 1 m/s, odometry 0.5 m off in y.
        for k in 0..=10u64 {
            h.push(
                ms(k * 100),
                Pose2::from_xy_heading(k as f64 * 0.1, 0.5, 0.0),
                None,
            );
        }
        // Truth at 0.6 s: (0.6, 0); the fix arrives after 0.4 s more.
        let delta = h
            .correct(ms(600), Pose2::from_xy_heading(0.6, 0.0, 0.0))
            .unwrap();
        let now = delta.pose(Pose2::from_xy_heading(1.0, 0.5, 0.0));
        assert_abs_diff_eq!(now.position.x, 1.0, epsilon = 1e-12);
        assert_abs_diff_eq!(now.position.y, 0.0, epsilon = 1e-12);
        let past = h.at(ms(300)).unwrap();
        assert_abs_diff_eq!(past.position.y, 0.0, epsilon = 1e-12);
        assert_abs_diff_eq!(past.position.x, 0.3, epsilon = 1e-12);
        // A clock step back restarts it.
        h.push(ms(50), Pose2::default(), None);
        assert_abs_diff_eq!(h.at(ms(900)).unwrap().position.x, 0.0);
    }

    /// A dash from rest at 1 m/s² (x = t²/2) and, separately, a turn on the spot
    /// starting at 6 rad/s² (φ = 3t²), read at 5 Hz: with the twists the pose
    /// between readings is exact; linearly it is 5 mm and 0.03 rad off.
    #[test]
    fn the_twists_make_the_start_of_a_dash_exact_between_readings() {
        let fill = |pose: &dyn Fn(f64) -> Pose2<Odometry>, twist: &dyn Fn(f64) -> Twist| {
            let mut with = PoseHistory::new(Duration::from_secs(1));
            let mut without = PoseHistory::new(Duration::from_secs(1));
            for k in 0..=2u64 {
                let t = k as f64 * 0.2;
                with.push(ms(k * 200), pose(t), Some(twist(t)));
                without.push(ms(k * 200), pose(t), None);
            }
            (with.at(ms(300)).unwrap(), without.at(ms(300)).unwrap())
        };
        let (with, without) = fill(&|t| Pose2::from_xy_heading(0.5 * t * t, 0.0, 0.0), &|t| {
            Twist::new(t, 0.0)
        });
        assert_abs_diff_eq!(with.position.x, 0.045, epsilon = 1e-12);
        assert!((without.position.x - 0.045).abs() > 0.004, "{without:?}");
        let (with, without) = fill(&|t| Pose2::from_xy_heading(0.0, 0.0, 3.0 * t * t), &|t| {
            Twist::new(0.0, 6.0 * t)
        });
        assert_abs_diff_eq!(angle_difference(with.heading(), 0.27), 0.0, epsilon = 1e-12);
        assert!(
            angle_difference(without.heading(), 0.27).abs() > 0.02,
            "{without:?}"
        );
    }
}
