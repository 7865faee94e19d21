//! The report's ball handling (§4.2.3 "Ball Movement", §4.3.3 "Prediction").
//!
//! While the ball is seen, vision's position is taken as it is — so a ghost
//! blob while tracking moves the estimate. When vision finds nothing the ball is
//! lost at once, and `checkBallMovement` accepts a position again only when two
//! consecutive detections lie within a threshold of each other (a fast ball
//! never does). The velocity is available from the third consecutive measurement
//! on, as the difference of the first and the last of the three.

use serde::{Deserialize, Serialize};

use super::Stamped;
use crate::{BehaviourError, check_positive};
use messages::BallDetection;
use messages::{BallEstimate, TrackStatus, VelocityEstimate};

/// Parameters of the report's method.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ReportTrackerConfig {
    /// `checkBallMovement` threshold: two detections closer than this are the
    /// ball, m. The report gives no value; 0.15 m is an ASSUMPTION (at 10 Hz it
    /// accepts balls slower than 1.5 m/s).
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
    last_accept_s: Option<f64>,
    estimate: BallEstimate,
}

impl ReportTracker {
    /// Validates the threshold.
    pub fn new(config: ReportTrackerConfig) -> Result<Self, BehaviourError> {
        check_positive("tracker.report.threshold_m", config.threshold_m)?;
        Ok(Self {
            config,
            history: [None; 3],
            candidate: None,
            last_accept_s: None,
            estimate: BallEstimate::default(),
        })
    }

    fn push(&mut self, s: Stamped) {
        self.history = [self.history[1], self.history[2], Some(s)];
    }

    /// Feeds one frame.
    pub fn update(&mut self, time_s: f64, detection: Option<BallDetection>) -> BallEstimate {
        let tracking = self.history[2].is_some();
        let accepted = match (tracking, detection) {
            (_, None) => {
                self.history = [None; 3];
                None
            }
            (true, Some(d)) => Some(d.position),
            (false, Some(d)) => {
                let now = Stamped {
                    time_s,
                    position: d.position,
                };
                match self.candidate.replace(now) {
                    Some(c) if c.position.distance(d.position) <= self.config.threshold_m => {
                        self.candidate = None;
                        self.push(c);
                        Some(d.position)
                    }
                    _ => None,
                }
            }
        };
        self.estimate.accepted_detection = accepted.is_some();
        match accepted {
            Some(p) => {
                self.push(Stamped {
                    time_s,
                    position: p,
                });
                self.last_accept_s = Some(time_s);
                self.estimate.status = TrackStatus::Tracking;
                self.estimate.position = p;
                self.estimate.age_s = 0.0;
                self.estimate.velocity = match self.history {
                    [Some(a), Some(_), Some(c)] if c.time_s > a.time_s => Some(VelocityEstimate {
                        velocity_mps: (c.position - a.position) * (1.0 / (c.time_s - a.time_s)),
                        std_mps: None,
                    }),
                    _ => None,
                };
            }
            None => {
                self.estimate.status = TrackStatus::Lost;
                self.estimate.velocity = None;
                if let Some(t0) = self.last_accept_s {
                    self.estimate.age_s = (time_s - t0).max(0.0);
                }
            }
        }
        self.estimate
    }
}
