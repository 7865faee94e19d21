//! Angle normalization: every angle the project hands around lies in (−π, π].

use std::f64::consts::{PI, TAU};

/// Maps any finite angle in radians to (−π, π]. Non-finite input is returned unchanged
/// (callers reject NaN at their boundary; this function must not hide it).
#[must_use]
pub fn normalize_angle(angle_rad: f64) -> f64 {
    if !angle_rad.is_finite() {
        return angle_rad;
    }
    // [0, 2π): rem_euclid, without its division (a libm fmod call) in the
    // common case |angle| < 2π, where x % 2π = x and the result is the same.
    let wrapped = if angle_rad.abs() < TAU {
        if angle_rad < 0.0 {
            angle_rad + TAU
        } else {
            angle_rad
        }
    } else {
        angle_rad.rem_euclid(TAU)
    };
    if wrapped > PI { wrapped - TAU } else { wrapped }
}

/// The signed shortest rotation from `from_rad` to `to_rad`, in (−π, π].
#[must_use]
pub fn angle_difference(to_rad: f64, from_rad: f64) -> f64 {
    normalize_angle(to_rad - from_rad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;
    use proptest::prelude::*;

    #[test]
    fn boundaries_are_half_open() {
        assert_abs_diff_eq!(normalize_angle(PI), PI);
        assert_abs_diff_eq!(normalize_angle(-PI), PI);
        assert_abs_diff_eq!(normalize_angle(3.0 * PI), PI, epsilon = 1e-12);
        assert_abs_diff_eq!(normalize_angle(0.0), 0.0);
        assert!(normalize_angle(f64::NAN).is_nan());
    }

    proptest! {
        #[test]
        fn result_in_range_and_equivalent(a in -1e4f64..1e4) {
            let n = normalize_angle(a);
            prop_assert!(n > -PI && n <= PI);
            // Same direction: sine and cosine agree.
            prop_assert!((n.sin() - a.sin()).abs() < 1e-9);
            prop_assert!((n.cos() - a.cos()).abs() < 1e-9);
        }

        #[test]
        fn the_fast_path_gives_rem_euclid_s_value(a in -20.0f64..20.0) {
            let r = a.rem_euclid(TAU);
            let reference = if r > PI { r - TAU } else { r };
            prop_assert_eq!(normalize_angle(a).to_bits(), reference.to_bits());
        }

        #[test]
        fn difference_is_shortest(a in -10.0f64..10.0, b in -10.0f64..10.0) {
            let d = angle_difference(a, b);
            prop_assert!(d.abs() <= PI + 1e-12);
            prop_assert!((normalize_angle(b + d) - normalize_angle(a)).abs() < 1e-9
                || (normalize_angle(b + d) - normalize_angle(a)).abs() > TAU - 1e-9);
        }
    }
}
