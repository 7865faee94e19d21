//! Perfect ball knowledge: every detection is the ball.

use field::Vector2;

use super::Stamped;
use messages::BallDetection;
use messages::{BallEstimate, TrackStatus, VelocityEstimate};

/// Believes every detection; the velocity is the detection's own when given,
/// else the difference of the last two detections.
#[derive(Clone, Debug, Default)]
pub struct PassThrough {
    last: Option<Stamped>,
    last_accept_s: Option<f64>,
    estimate: BallEstimate,
}

impl PassThrough {
    /// Feeds one frame.
    pub fn update(&mut self, time_s: f64, detection: Option<BallDetection>) -> BallEstimate {
        let Some(d) = detection else {
            self.last = None;
            self.estimate.status = TrackStatus::Lost;
            self.estimate.velocity = None;
            self.estimate.accepted_detection = false;
            if let Some(t0) = self.last_accept_s {
                self.estimate.age_s = (time_s - t0).max(0.0);
            }
            return self.estimate;
        };
        let velocity = d.velocity_mps.or_else(|| {
            self.last.and_then(|l| {
                let dt = time_s - l.time_s;
                (dt > 0.0).then(|| (d.position - l.position) * (1.0 / dt))
            })
        });
        self.last_accept_s = Some(time_s);
        self.last = Some(Stamped {
            time_s,
            position: d.position,
        });
        self.estimate = BallEstimate {
            status: TrackStatus::Tracking,
            position: d.position,
            position_std_m: Some(0.0),
            velocity: velocity.map(|v: Vector2<_>| VelocityEstimate {
                velocity_mps: v,
                std_mps: Some(0.0),
            }),
            age_s: 0.0,
            accepted_detection: true,
        };
        self.estimate
    }
}
