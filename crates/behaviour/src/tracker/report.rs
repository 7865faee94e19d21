//! The report's ball handling (§4.2.3 "Ball Movement", §4.3.3 "Prediction").
//!
//! While the ball is seen, vision's position is taken as it is — so a ghost
//! blob while tracking moves the estimate. When vision finds nothing the ball is
//! lost at once, and `checkBallMovement` accepts a position again only when two
//! consecutive detections lie within a threshold of each other (a fast ball
//! never does). The velocity is available from the third consecutive measurement
//! on, as the difference of the first and the last of the three.

use serde::{Deserialize, Serialize};

use super::{CaptureClock, Stamped, predicted};
use crate::BehaviourError;
use messages::BallDetection;
use messages::{BallEstimate, TrackStatus, VelocityEstimate};

/// Parameters of the report's method.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReportTrackerConfig {
    /// `checkBallMovement` threshold: two detections closer than this are the
    /// ball, m. The report gives no value; 0.15 m is an ASSUMPTION (at 10 Hz it
    /// accepts balls slower than 1.5 m/s). Default: 0.15.
    pub threshold_m: f64,
}

impl Default for ReportTrackerConfig {
    fn default() -> Self {
        Self { threshold_m: 0.15 }
    }
}

/// The report's tracker.
#[derive(Clone, Debug)]
pub struct ReportTracker {
    config: ReportTrackerConfig,
    /// The last three accepted measurements, oldest first; empty when lost.
    history: [Option<Stamped>; 3],
    /// A detection seen while lost, waiting for a second one close to it.
    candidate: Option<Stamped>,
    /// Cycle time at which the last measurement was accepted, s.
    last_accept_s: Option<f64>,
    estimate: BallEstimate,
    clock: CaptureClock,
}

impl ReportTracker {
    /// Validates the threshold.
    pub fn new(config: ReportTrackerConfig) -> Result<Self, BehaviourError> {
        bounds::positive_at_most(
            "tracker.report.threshold_m",
            config.threshold_m,
            bounds::ceiling::FIELD_M,
        )?;
        Ok(Self {
            config,
            history: [None; 3],
            candidate: None,
            last_accept_s: None,
            estimate: BallEstimate::default(),
            clock: CaptureClock::default(),
        })
    }

    fn push(&mut self, s: Stamped) {
        self.history = [self.history[1], self.history[2], Some(s)];
    }

    /// Feeds one frame at `now_s`. The measurements keep their capture times
    /// (the velocity is over them); the estimate is the last one moved to now
    /// with that velocity, when there is one. A refused detection (out of
    /// sequence: [`super::CaptureClock`]) changes nothing; no detection loses the ball.
    pub fn update(&mut self, now_s: f64, detection: Option<BallDetection>) -> BallEstimate {
        let offered = detection.is_some();
        let frame = self.clock.admit(now_s, detection);
        let tracking = self.history[2].is_some();
        let accepted = match (tracking, frame.detection) {
            (_, None) if offered => None,
            (_, None) => {
                self.history = [None; 3];
                None
            }
            (true, Some(d)) => Some(d),
            (false, Some(d)) => {
                let now = Stamped {
                    time_s: d.captured_s,
                    position: d.position,
                };
                match self.candidate.replace(now) {
                    Some(c) if c.position.distance(d.position) <= self.config.threshold_m => {
                        self.candidate = None;
                        self.push(c);
                        Some(d)
                    }
                    _ => None,
                }
            }
        };
        self.estimate.accepted_detection = accepted.is_some();
        if let Some(d) = accepted {
            self.push(Stamped {
                time_s: d.captured_s,
                position: d.position,
            });
            self.last_accept_s = Some(now_s);
            self.estimate.velocity = match self.history {
                [Some(a), Some(_), Some(c)] if c.time_s > a.time_s => Some(VelocityEstimate {
                    velocity_mps: (c.position - a.position) * (1.0 / (c.time_s - a.time_s)),
                    std_mps: None,
                }),
                _ => None,
            };
        }
        match self.history[2] {
            Some(last) => {
                self.estimate.status = TrackStatus::Tracking;
                let v = self.estimate.velocity.map(|v| v.velocity_mps);
                self.estimate.position = predicted(last, v, now_s);
            }
            None => {
                self.estimate.status = TrackStatus::Lost;
                self.estimate.velocity = None;
            }
        }
        if let Some(t0) = self.last_accept_s {
            self.estimate.age_s = (now_s - t0).max(0.0);
        }
        self.estimate
    }
}
