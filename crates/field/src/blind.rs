//! The omni camera's blind sector: the region in front of the kicker that the
//! kicker hides from the camera above it (report §4.3.3: "the top camera is
//! unable to detect the ball if it is closer than 0.7 m and right in front of
//! the goalkeeper").
//!
//! One definition for every model of that camera: the simulator's direct
//! measurements drop a ball whose centre lies in the sector, the renderer
//! draws the kicker over the pixels that look at the sector at the height of a
//! ball's centre, and the vision masks those same pixels, so a blob found next
//! to the kicker is never one seen through it.

use serde::{Deserialize, Serialize};

use crate::{Point2, Robot};

/// The part of the robot frame hidden by the kicker, at the height of a ball's
/// centre: ahead of the robot along `bearing_rad`, at most `range_m` from its
/// centre and at most `half_width_m` off that axis.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BlindSector {
    /// How far the kicker hides a ball, from the robot centre, m (the report's
    /// 0.7 m). Default: 0.7.
    pub range_m: f64,
    /// Half the hidden strip's width across the kicker's axis, m (ASSUMPTION:
    /// a 0.3 m kicker, three quarters of the Scout's 0.41 m body). Default: 0.15.
    pub half_width_m: f64,
    /// The kicker's mounting direction in the robot frame, rad (+π/2: the
    /// kicker on the robot's left, the keeper's default side), in [−2π, 2π]. Default: π/2.
    pub bearing_rad: f64,
}

impl Default for BlindSector {
    fn default() -> Self {
        Self {
            range_m: 0.7,
            half_width_m: 0.15,
            bearing_rad: std::f64::consts::FRAC_PI_2,
        }
    }
}

/// A blind sector that cannot be used.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("blind_sector.{name} = {value}: {reason}")]
pub struct BlindSectorError {
    /// The offending setting.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// What is wrong with it.
    pub reason: &'static str,
}

impl BlindSector {
    /// Checks every setting: range in (0, 5] m, half-width in (0, 2] m, a
    /// bearing within one turn either way (normalized to (−π, π]).
    ///
    /// # Errors
    /// The first setting out of range, by name.
    pub fn validate(self) -> Result<Self, BlindSectorError> {
        let check = |name, value: f64, ok: bool, reason| {
            if value.is_finite() && ok {
                Ok(())
            } else {
                Err(BlindSectorError {
                    name,
                    value,
                    reason,
                })
            }
        };
        check(
            "range_m",
            self.range_m,
            self.range_m > 0.0 && self.range_m <= 5.0,
            "must be in (0, 5] m",
        )?;
        check(
            "half_width_m",
            self.half_width_m,
            self.half_width_m > 0.0 && self.half_width_m <= 2.0,
            "must be in (0, 2] m",
        )?;
        check(
            "bearing_rad",
            self.bearing_rad,
            self.bearing_rad.abs() <= std::f64::consts::TAU,
            "must be in [-2π, 2π] rad (one turn either way; degrees are refused)",
        )?;
        Ok(Self {
            bearing_rad: crate::normalize_angle(self.bearing_rad),
            ..self
        })
    }

    /// True when the kicker hides the robot-frame point `p` (taken at the
    /// height of a ball's centre). False for non-finite points.
    #[must_use]
    pub fn hides(&self, p: Point2<Robot>) -> bool {
        let (s, c) = self.bearing_rad.sin_cos();
        let along = p.x * c + p.y * s;
        let across = -p.x * s + p.y * c;
        along > 0.0 && p.x.hypot(p.y) <= self.range_m && across.abs() <= self.half_width_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hides_what_lies_close_in_front_of_the_kicker_only() {
        let s = BlindSector::default().validate().unwrap();
        // The kicker faces +y (left).
        assert!(s.hides(Point2::new(0.0, 0.4)));
        assert!(s.hides(Point2::new(0.14, 0.65)));
        assert!(!s.hides(Point2::new(0.0, 0.75)), "beyond the range");
        assert!(!s.hides(Point2::new(0.2, 0.4)), "beside the kicker");
        assert!(!s.hides(Point2::new(0.0, -0.4)), "behind");
        assert!(!s.hides(Point2::new(0.4, 0.0)), "along the driving axis");
        assert!(!s.hides(Point2::new(f64::NAN, 0.4)));
        let right = BlindSector {
            bearing_rad: -std::f64::consts::FRAC_PI_2,
            ..s
        };
        assert!(right.hides(Point2::new(0.0, -0.4)) && !right.hides(Point2::new(0.0, 0.4)));
    }

    #[test]
    fn bad_settings_are_named() {
        for (sector, name) in [
            (
                BlindSector {
                    range_m: 0.0,
                    ..BlindSector::default()
                },
                "range_m",
            ),
            (
                BlindSector {
                    half_width_m: f64::NAN,
                    ..BlindSector::default()
                },
                "half_width_m",
            ),
            (
                BlindSector {
                    bearing_rad: f64::INFINITY,
                    ..BlindSector::default()
                },
                "bearing_rad",
            ),
            (
                BlindSector {
                    range_m: 1e300,
                    ..BlindSector::default()
                },
                "range_m",
            ),
        ] {
            assert_eq!(sector.validate().unwrap_err().name, name);
        }
        let parsed: BlindSector = toml::from_str("range_m = 0.5").unwrap();
        assert_eq!(parsed.half_width_m, 0.15);
        assert!(toml::from_str::<BlindSector>("rnage_m = 0.5").is_err());
    }
}
