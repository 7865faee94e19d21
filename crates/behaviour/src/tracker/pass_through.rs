//! Perfect ball knowledge: every detection is the ball.

use field::Vector2;

use super::{CaptureClock, Stamped, predicted};
use messages::BallDetection;
use messages::{BallEstimate, TrackStatus, VelocityEstimate};

/// Believes every detection; the velocity is the detection's own when given,
/// else the difference of the last two detections (over their capture times).
/// The estimate is the last detection moved to now with that velocity.
#[derive(Clone, Debug, Default)]
pub struct PassThrough {
    last: Option<Stamped>,
    /// Cycle time at which the last detection came, s.
    last_accept_s: Option<f64>,
    estimate: BallEstimate,
    clock: CaptureClock,
}

impl PassThrough {
    /// Feeds one frame at `now_s`; a refused detection (out of sequence:
    /// [`CaptureClock`]) changes nothing, no detection loses the ball.
    pub fn update(&mut self, now_s: f64, detection: Option<BallDetection>) -> BallEstimate {
        let offered = detection.is_some();
        match self.clock.admit(now_s, detection).detection {
            None if offered => self.estimate.accepted_detection = false,
            None => {
                self.last = None;
                self.estimate.status = TrackStatus::Lost;
                self.estimate.velocity = None;
                self.estimate.accepted_detection = false;
            }
            Some(d) => {
                let velocity = d.velocity_mps.or_else(|| {
                    self.last.and_then(|l| {
                        let dt = d.captured_s - l.time_s;
                        (dt > 0.0).then(|| (d.position - l.position) * (1.0 / dt))
                    })
                });
                self.last_accept_s = Some(now_s);
                self.last = Some(Stamped {
                    time_s: d.captured_s,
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
            }
        }
        if let Some(last) = self.last {
            let v = self.estimate.velocity.map(|v| v.velocity_mps);
            self.estimate.position = predicted(last, v, now_s);
        }
        if let Some(t0) = self.last_accept_s {
            self.estimate.age_s = (now_s - t0).max(0.0);
        }
        self.estimate
    }
}
