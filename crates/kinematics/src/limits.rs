//! Actuator limits: wheel-speed saturation and acceleration limiting.

use serde::{Deserialize, Serialize};

use crate::{DiffDrive, KinematicsError, Twist};

/// Scales a twist so neither wheel exceeds `max_wheel_mps`, keeping the curvature
/// ω/u (and so the path) unchanged: both components shrink by the same factor.
pub fn saturate_wheel_speeds(
    drive: &DiffDrive,
    twist: Twist,
    max_wheel_mps: f64,
) -> Result<Twist, KinematicsError> {
    let max = bounds::positive("max_wheel_mps", max_wheel_mps)?;
    let w = drive.wheel_speeds(twist)?;
    let peak = w.left_mps.abs().max(w.right_mps.abs());
    if peak <= max {
        return Ok(twist);
    }
    let k = max / peak;
    Ok(Twist::new(twist.linear_mps * k, twist.angular_radps * k))
}

/// Acceleration bounds for the linear and angular speed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AccelerationLimits {
    /// |u̇| bound, m/s². Scout: about 1 m/s². Default: 1.0.
    pub linear_mps2: f64,
    /// |ω̇| bound, rad/s². Scout default 6 rad/s² is an ASSUMPTION (1 m/s² at each
    /// wheel over a 0.34 m track gives at most 2/0.34 ≈ 5.9 rad/s²). Default: 6.0.
    pub angular_radps2: f64,
}

impl Default for AccelerationLimits {
    fn default() -> Self {
        Self {
            linear_mps2: 1.0,
            angular_radps2: 6.0,
        }
    }
}

impl AccelerationLimits {
    /// Checks both limits against the workspace's ceilings
    /// ([`bounds::ceiling::ACCELERATION_MPS2`],
    /// [`bounds::ceiling::ANGULAR_ACCELERATION_RADPS2`]), naming them
    /// `linear` and `angular` (their full keys in the configuration that
    /// holds them).
    ///
    /// # Errors
    /// The first limit that is not in its range.
    pub fn validate_as(
        self,
        linear: &'static str,
        angular: &'static str,
    ) -> Result<Self, bounds::BoundError> {
        use bounds::ceiling::{ACCELERATION_MPS2, ANGULAR_ACCELERATION_RADPS2};
        bounds::positive_at_most(linear, self.linear_mps2, ACCELERATION_MPS2)?;
        bounds::positive_at_most(angular, self.angular_radps2, ANGULAR_ACCELERATION_RADPS2)?;
        Ok(self)
    }

    /// The twist closest to `desired` reachable from `current` within `dt_s`,
    /// each component clamped independently.
    pub fn limit(
        &self,
        current: Twist,
        desired: Twist,
        dt_s: f64,
    ) -> Result<Twist, KinematicsError> {
        let a = bounds::positive("linear_mps2", self.linear_mps2)?;
        let alpha = bounds::positive("angular_radps2", self.angular_radps2)?;
        let current = current.validate()?;
        let desired = desired.validate()?;
        let dt = bounds::finite("dt_s", dt_s)?.max(0.0);
        let step = |from: f64, to: f64, rate: f64| from + (to - from).clamp(-rate * dt, rate * dt);
        Ok(Twist::new(
            step(current.linear_mps, desired.linear_mps, a),
            step(current.angular_radps, desired.angular_radps, alpha),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn saturation_keeps_curvature_and_bound(u in -3.0f64..3.0, w in -10.0f64..10.0, max in 0.1f64..2.0) {
            let d = DiffDrive::default();
            let s = saturate_wheel_speeds(&d, Twist::new(u, w), max).unwrap();
            let ws = d.wheel_speeds(s).unwrap();
            prop_assert!(ws.left_mps.abs() <= max + 1e-9 && ws.right_mps.abs() <= max + 1e-9);
            // Same direction of the (u, ω) vector: cross product zero, dot product non-negative.
            prop_assert!((s.linear_mps * w - s.angular_radps * u).abs() < 1e-9);
            prop_assert!(s.linear_mps * u + s.angular_radps * w >= 0.0);
        }

        #[test]
        fn acceleration_is_bounded(u0 in -1.0f64..1.0, u1 in -1.0f64..1.0, w0 in -3.0f64..3.0,
                                   w1 in -3.0f64..3.0, dt in 0.0f64..0.5) {
            let l = AccelerationLimits::default();
            let out = l.limit(Twist::new(u0, w0), Twist::new(u1, w1), dt).unwrap();
            prop_assert!((out.linear_mps - u0).abs() <= l.linear_mps2 * dt + 1e-12);
            prop_assert!((out.angular_radps - w0).abs() <= l.angular_radps2 * dt + 1e-12);
            // Never overshoots the target.
            prop_assert!((out.linear_mps - u1).abs() <= (u0 - u1).abs() + 1e-12);
        }
    }
}
