//! The danger zone and the arc-radius adaptation (`newRadius`, report §4.2.3).
//!
//! The radius is r_min while the ball is inside the danger zone, r_max once the ball
//! is deeper than the rZone's outer edge, and linear in the ball's depth between.

use field::{Goal, Point2};
use serde::{Deserialize, Serialize};

use crate::ControlError;

/// The rectangle in front of the own goal where a ball is dangerous (goal frame:
/// |x| ≤ width/2, y ≤ depth). Defaults are the report's chapter-6 choice.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DangerZone {
    /// Width w across the field, m (report: 5). Default: 5.0.
    pub width_m: f64,
    /// Depth h from the goal line, m (report: 4.5). Default: 4.5.
    pub depth_m: f64,
}

impl Default for DangerZone {
    fn default() -> Self {
        Self {
            width_m: 5.0,
            depth_m: 4.5,
        }
    }
}

impl DangerZone {
    /// Validates the sizes.
    pub fn validate(self) -> Result<Self, ControlError> {
        bounds::fields!(self, "danger_zone.", positive_at_most(bounds::ceiling::FIELD_M): width_m,
            depth_m)?;
        Ok(self)
    }

    /// True when `ball` is inside the zone, enlarged on every side by `margin_m`
    /// (a positive margin for leaving, a negative one for entering: hysteresis).
    #[must_use]
    pub fn contains(&self, ball: Point2<Goal>, margin_m: f64) -> bool {
        ball.x.abs() <= self.width_m / 2.0 + margin_m && ball.y <= self.depth_m + margin_m
    }
}

/// Arc radius as a function of the ball's depth.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RadiusAdaptation {
    /// Radius while the ball is in the danger zone, m. Default: 0.8.
    pub r_min_m: f64,
    /// Radius once the ball is beyond the rZone, m. Default: 1.5.
    pub r_max_m: f64,
    /// Depth of the rZone's outer edge from the goal line, m (beyond the danger zone). Default: 7.0.
    pub rzone_depth_m: f64,
}

impl Default for RadiusAdaptation {
    fn default() -> Self {
        Self {
            r_min_m: 0.8,
            r_max_m: 1.5,
            rzone_depth_m: 7.0,
        }
    }
}

impl RadiusAdaptation {
    /// Validates: 0 < r_min ≤ r_max, rZone deeper than the danger zone.
    pub fn validate(self, zone: &DangerZone) -> Result<Self, ControlError> {
        bounds::fields!(self, "", positive_at_most(bounds::ceiling::FIELD_M): r_min_m, r_max_m,
            rzone_depth_m)?;
        bounds::require(
            "r_max_m",
            self.r_max_m,
            self.r_max_m >= self.r_min_m,
            "must be at least r_min_m",
        )?;
        bounds::require(
            "rzone_depth_m",
            self.rzone_depth_m,
            self.rzone_depth_m > zone.depth_m,
            "must be deeper than the danger zone",
        )?;
        Ok(self)
    }

    /// The report's `newRadius`: r_min in the zone, r_max beyond the rZone, linear between.
    #[must_use]
    pub fn radius_for(&self, ball: Point2<Goal>, zone: &DangerZone) -> f64 {
        if zone.contains(ball, 0.0) {
            return self.r_min_m;
        }
        let t = ((ball.y - zone.depth_m) / (self.rzone_depth_m - zone.depth_m)).clamp(0.0, 1.0);
        self.r_min_m + t * (self.r_max_m - self.r_min_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn radius_is_piecewise_linear_in_depth() {
        let z = DangerZone::default();
        let a = RadiusAdaptation::default().validate(&z).unwrap();
        assert_eq!(a.radius_for(Point2::new(0.0, 2.0), &z), 0.8);
        assert_eq!(a.radius_for(Point2::new(0.0, 9.0), &z), 1.5);
        let mid = a.radius_for(Point2::new(0.0, 5.75), &z);
        assert!((mid - 1.15).abs() < 1e-12);
        // Beside the zone but shallow: still r_min (depth below the zone's edge).
        assert_eq!(a.radius_for(Point2::new(4.0, 1.0), &z), 0.8);
    }

    #[test]
    fn invalid_settings_are_named() {
        let z = DangerZone::default();
        let bad = RadiusAdaptation {
            r_min_m: 2.0,
            r_max_m: 1.0,
            rzone_depth_m: 7.0,
        };
        assert!(
            bad.validate(&z)
                .unwrap_err()
                .to_string()
                .contains("r_max_m")
        );
        assert!(
            DangerZone {
                width_m: f64::NAN,
                depth_m: 1.0
            }
            .validate()
            .is_err()
        );
    }

    #[test]
    fn hysteresis_margin() {
        let z = DangerZone::default();
        let p = Point2::new(0.0, 4.6);
        assert!(!z.contains(p, 0.0));
        assert!(z.contains(p, 0.2));
        assert!(!z.contains(Point2::new(0.0, 4.4), -0.2));
    }
}
