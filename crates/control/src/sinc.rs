//! sinc(x) = sin(x)/x, with sinc(0) = 1, evaluated without dividing by zero.

/// Below this |x| a Taylor series replaces sin(x)/x (relative error < 1e-16).
const SERIES_LIMIT: f64 = 1e-4;

/// The unnormalized sinc function sin(x)/x.
#[must_use]
pub fn sinc(x: f64) -> f64 {
    if x.abs() < SERIES_LIMIT {
        let x2 = x * x;
        1.0 - x2 / 6.0 + x2 * x2 / 120.0
    } else {
        x.sin() / x
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn limits() {
        assert_eq!(sinc(0.0), 1.0);
        assert!((sinc(std::f64::consts::PI)).abs() < 1e-15);
    }

    proptest! {
        #[test]
        fn continuous_across_series_limit(x in 1e-6f64..1e-3) {
            prop_assert!((sinc(x) - x.sin() / x).abs() < 1e-15);
            prop_assert!(sinc(x) == sinc(-x));
        }
    }
}
