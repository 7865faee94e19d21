//! Bounds of numeric settings, checked where a configuration enters.
//!
//! Every configuration of the workspace validates its numbers with these
//! helpers, so a bad value is refused the same way everywhere: a
//! [`BoundError`] naming the setting (its dotted name, as in the TOML file),
//! the value given and the bound it breaks. NaN and the infinities break every
//! bound except [`Bound::Rule`]'s (the caller decides those).
//!
//! ```
//! # fn main() -> Result<(), bounds::BoundError> {
//! let dt_s = bounds::finite_in("sim.dt_s", 0.01, 1e-5..=0.1)?;
//! assert_eq!(dt_s, 0.01);
//! let e = bounds::positive_at_most("tasks.localize_timeout_s", 1e300, 3600.0).unwrap_err();
//! assert_eq!(e.to_string(), "tasks.localize_timeout_s = 1e300: must be in (0, 3600]");
//! # Ok(())
//! # }
//! ```

pub mod ceiling;

use std::fmt;
use std::ops::{Range, RangeInclusive};

/// An interval of the real line, each end open or closed (an infinite end is
/// always open in effect: a finite value never reaches it).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Interval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// The lower end itself is excluded.
    pub lo_open: bool,
    /// The upper end itself is excluded.
    pub hi_open: bool,
}

impl Interval {
    /// [lo, hi].
    #[must_use]
    pub const fn closed(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: false,
            hi_open: false,
        }
    }

    /// (lo, hi).
    #[must_use]
    pub const fn open(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: true,
            hi_open: true,
        }
    }

    /// (lo, hi]: above `lo`, at most `hi`.
    #[must_use]
    pub const fn above(lo: f64, hi: f64) -> Self {
        Self {
            lo,
            hi,
            lo_open: true,
            hi_open: false,
        }
    }

    /// True when `v` is finite and inside.
    #[must_use]
    pub fn contains(&self, v: f64) -> bool {
        let lo = if self.lo_open {
            v > self.lo
        } else {
            v >= self.lo
        };
        let hi = if self.hi_open {
            v < self.hi
        } else {
            v <= self.hi
        };
        v.is_finite() && lo && hi
    }
}

/// `lo..=hi`: [lo, hi].
impl From<RangeInclusive<f64>> for Interval {
    fn from(r: RangeInclusive<f64>) -> Self {
        Self::closed(*r.start(), *r.end())
    }
}

/// `lo..hi`: [lo, hi).
impl From<Range<f64>> for Interval {
    fn from(r: Range<f64>) -> Self {
        Self {
            hi_open: true,
            ..Self::closed(r.start, r.end)
        }
    }
}

impl fmt::Display for Interval {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}{}, {}{}",
            if self.lo_open { '(' } else { '[' },
            Shown(self.lo),
            Shown(self.hi),
            if self.hi_open { ')' } else { ']' }
        )
    }
}

/// The bound a setting must keep.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Bound {
    /// Any finite number.
    Finite,
    /// Finite and above 0.
    Positive,
    /// Finite and at least 0.
    NonNegative,
    /// Finite and inside the interval.
    Within(Interval),
    /// At least this (a count with no ceiling yet).
    AtLeast(f64),
    /// A rule relating settings, in words ("must not exceed towards_speed_mps").
    Rule(&'static str),
    /// The high end of a `[low, high]` range, below its low end (this).
    BelowLow(f64),
}

impl fmt::Display for Bound {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Finite => f.write_str("must be a finite number"),
            Self::Positive => f.write_str("must be a positive finite number"),
            Self::NonNegative => f.write_str("must be a finite number ≥ 0"),
            Self::Within(i) => write!(f, "must be in {i}"),
            Self::AtLeast(lo) => write!(f, "must be at least {}", Shown(*lo)),
            Self::Rule(rule) => f.write_str(rule),
            Self::BelowLow(lo) => write!(
                f,
                "a range's high end must be at least its low end, {}",
                Shown(*lo)
            ),
        }
    }
}

/// A setting outside its bound.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
#[error("{name} = {}: {bound}", Shown(*value))]
pub struct BoundError {
    /// Dotted name of the setting.
    pub name: &'static str,
    /// The value given (a count as its `f64`).
    pub value: f64,
    /// What it must be.
    pub bound: Bound,
}

/// A number as a person reads it in a message: exponent form when very large
/// or very small (`1e300`, not three hundred digits).
struct Shown(f64);

impl fmt::Display for Shown {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if v.is_finite() && v != 0.0 && !(1e-4..1e6).contains(&a) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

fn keep(name: &'static str, value: f64, ok: bool, bound: Bound) -> Result<f64, BoundError> {
    if ok {
        Ok(value)
    } else {
        Err(BoundError { name, value, bound })
    }
}

/// `value` when it is finite.
///
/// # Errors
/// NaN or an infinity.
pub fn finite(name: &'static str, value: f64) -> Result<f64, BoundError> {
    keep(name, value, value.is_finite(), Bound::Finite)
}

/// `value` when it is finite and above 0.
///
/// # Errors
/// 0, a negative number, NaN or an infinity.
pub fn positive(name: &'static str, value: f64) -> Result<f64, BoundError> {
    keep(
        name,
        value,
        value.is_finite() && value > 0.0,
        Bound::Positive,
    )
}

/// `value` when it is finite and at least 0.
///
/// # Errors
/// A negative number, NaN or an infinity.
pub fn non_negative(name: &'static str, value: f64) -> Result<f64, BoundError> {
    keep(
        name,
        value,
        value.is_finite() && value >= 0.0,
        Bound::NonNegative,
    )
}

/// `value` when it is finite and inside `within` (`lo..=hi` closed, `lo..hi`
/// half-open, or an [`Interval`]).
///
/// # Errors
/// Outside, NaN or an infinity.
pub fn finite_in(
    name: &'static str,
    value: f64,
    within: impl Into<Interval>,
) -> Result<f64, BoundError> {
    let i = within.into();
    keep(name, value, i.contains(value), Bound::Within(i))
}

/// `range` when it is `[low, high]` with both ends finite and inside
/// `within`, and low ≤ high: a setting drawn from or tested against a span
/// (a shot speed, a brightness).
///
/// # Errors
/// An end outside, NaN or an infinity; low above high.
pub fn range_in(
    name: &'static str,
    range: [f64; 2],
    within: impl Into<Interval>,
) -> Result<[f64; 2], BoundError> {
    let i = within.into();
    let [lo, hi] = range;
    finite_in(name, lo, i)?;
    finite_in(name, hi, i)?;
    keep(name, hi, lo <= hi, Bound::BelowLow(lo))?;
    Ok(range)
}

/// `value` when it is in (0, `hi`]: a positive quantity with a ceiling (a
/// duration, a distance).
///
/// # Errors
/// Outside, NaN or an infinity.
pub fn positive_at_most(name: &'static str, value: f64, hi: f64) -> Result<f64, BoundError> {
    finite_in(name, value, Interval::above(0.0, hi))
}

/// `value` when it is in [0, `hi`]: a quantity that may be 0 (a margin, a
/// noise, a lag) with a ceiling.
///
/// # Errors
/// Outside, NaN or an infinity.
pub fn non_negative_at_most(name: &'static str, value: f64, hi: f64) -> Result<f64, BoundError> {
    finite_in(name, value, 0.0..=hi)
}

/// `value` when it is a direction in [−`TURN_RAD`, `TURN_RAD`] (one turn
/// either way, [`ceiling::TURN_RAD`]): a direction in degrees is refused.
///
/// # Errors
/// Outside, NaN or an infinity.
pub fn direction(name: &'static str, value: f64) -> Result<f64, BoundError> {
    finite_in(name, value, -ceiling::TURN_RAD..=ceiling::TURN_RAD)
}

/// `value` when it is a probability, in [0, 1].
///
/// # Errors
/// Outside, NaN.
pub fn probability(name: &'static str, value: f64) -> Result<f64, BoundError> {
    finite_in(name, value, 0.0..=1.0)
}

/// A count in `lo..=hi`.
///
/// # Errors
/// Outside the range.
pub fn count_in(
    name: &'static str,
    value: u64,
    within: RangeInclusive<u64>,
) -> Result<u64, BoundError> {
    if within.contains(&value) {
        Ok(value)
    } else {
        Err(BoundError {
            name,
            // A count beyond 2^53 loses its last digits in the message only.
            value: value as f64,
            bound: Bound::Within(Interval::closed(
                *within.start() as f64,
                *within.end() as f64,
            )),
        })
    }
}

/// A count of at least `lo`.
///
/// # Errors
/// Below `lo`.
pub fn count_at_least(name: &'static str, value: u64, lo: u64) -> Result<u64, BoundError> {
    if value >= lo {
        Ok(value)
    } else {
        Err(BoundError {
            name,
            value: value as f64,
            bound: Bound::AtLeast(lo as f64),
        })
    }
}

/// Ok when `ok` holds; else an error saying `rule` about `name` = `value`:
/// for rules between settings (`far_m − far_hysteresis_m must exceed near_m`).
///
/// # Errors
/// `ok` is false.
pub fn require(
    name: &'static str,
    value: f64,
    ok: bool,
    rule: &'static str,
) -> Result<(), BoundError> {
    keep(name, value, ok, Bound::Rule(rule)).map(|_| ())
}

/// Checks fields of a configuration with one bound, naming each setting by a
/// prefix and its field's name (so a setting's name is written once: its
/// field's). Evaluates to `Result<(), BoundError>`, the first failure.
///
/// `bounds::fields!(config, "prefix.", check: field, …)` calls
/// `bounds::check("prefix.field", config.field)` for each field;
/// `bounds::fields!(config, "prefix.", check(arg): field, …)` calls
/// `bounds::check("prefix.field", config.field, arg)`.
///
/// ```
/// struct Camera { rate_hz: f64, latency_s: f64, jitter_s: f64 }
/// let c = Camera { rate_hz: 5.0, latency_s: 0.1, jitter_s: 20.0 };
/// assert!(bounds::fields!(c, "camera.", positive: rate_hz).is_ok());
/// let e = bounds::fields!(c, "camera.", finite_in(0.0..=10.0): latency_s, jitter_s);
/// assert_eq!(e.unwrap_err().name, "camera.jitter_s");
/// ```
#[macro_export]
macro_rules! fields {
    ($config:expr, $prefix:literal, $check:ident : $($field:ident),+ $(,)?) => {
        Ok::<(), $crate::BoundError>(())
            $(.and_then(|()| {
                $crate::$check(concat!($prefix, stringify!($field)), $config.$field).map(|_| ())
            }))+
    };
    ($config:expr, $prefix:literal, $check:ident ($arg:expr) : $($field:ident),+ $(,)?) => {
        Ok::<(), $crate::BoundError>(())
            $(.and_then(|()| {
                $crate::$check(concat!($prefix, stringify!($field)), $config.$field, $arg)
                    .map(|_| ())
            }))+
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_bound_refuses_nan_and_infinities() {
        for v in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert!(finite("x", v).is_err());
            assert!(positive("x", v).is_err());
            assert!(non_negative("x", v).is_err());
            assert!(finite_in("x", v, f64::NEG_INFINITY..=f64::INFINITY).is_err());
            assert!(positive_at_most("x", v, f64::INFINITY).is_err());
            assert!(probability("x", v).is_err());
        }
    }

    #[test]
    fn ends_are_open_or_closed_as_asked() {
        assert_eq!(finite_in("x", 1.0, 0.0..=1.0), Ok(1.0));
        assert!(finite_in("x", 1.0, 0.0..1.0).is_err());
        assert_eq!(finite_in("x", 0.0, 0.0..1.0), Ok(0.0));
        assert!(positive_at_most("x", 0.0, 1.0).is_err());
        assert_eq!(positive_at_most("x", 1.0, 1.0), Ok(1.0));
        assert!(finite_in("x", 0.0, Interval::open(0.0, 1.0)).is_err());
        assert!(finite_in("x", 1.0, Interval::open(0.0, 1.0)).is_err());
        assert_eq!(finite_in("x", 0.5, Interval::open(0.0, 1.0)), Ok(0.5));
        assert!(positive("x", 0.0).is_err());
        assert_eq!(non_negative("x", 0.0), Ok(0.0));
        assert!(non_negative("x", -1e-300).is_err());
        assert_eq!(count_in("n", 1, 1..=10), Ok(1));
        assert!(count_in("n", 0, 1..=10).is_err());
        assert!(require("a", 1.0, false, "must not exceed b").is_err());
        assert!(require("a", 1.0, true, "must not exceed b").is_ok());
    }

    #[test]
    fn a_range_has_both_ends_inside_and_in_order() {
        assert_eq!(range_in("r", [0.5, 2.0], 0.0..=2.0), Ok([0.5, 2.0]));
        assert_eq!(range_in("r", [1.0, 1.0], 0.0..=2.0), Ok([1.0, 1.0]));
        let e = range_in("r", [2.0, 0.5], 0.0..=2.0).unwrap_err();
        assert_eq!(
            e.to_string(),
            "r = 0.5: a range's high end must be at least its low end, 2"
        );
        assert!(range_in("r", [0.5, 2.5], 0.0..=2.0).is_err());
        assert!(range_in("r", [-0.1, 1.0], 0.0..=2.0).is_err());
        assert!(range_in("r", [f64::NAN, 1.0], f64::MIN..=f64::MAX).is_err());
        assert!(range_in("r", [0.0, f64::INFINITY], f64::MIN..=f64::MAX).is_err());
    }

    #[test]
    fn messages_name_the_setting_the_value_and_the_bound() {
        let msg = |r: Result<f64, BoundError>| r.unwrap_err().to_string();
        assert_eq!(
            msg(positive("sim.dt_s", -0.5)),
            "sim.dt_s = -0.5: must be a positive finite number"
        );
        assert_eq!(
            msg(finite_in("p", 2.0, 0.0..=1.0)),
            "p = 2: must be in [0, 1]"
        );
        assert_eq!(
            msg(finite_in("p", 1e-9, 1e-5..0.1)),
            "p = 1e-9: must be in [1e-5, 0.1)"
        );
        assert_eq!(
            msg(non_negative("q", f64::NAN)),
            "q = NaN: must be a finite number ≥ 0"
        );
        assert_eq!(
            count_at_least("n", 0, 1).unwrap_err().to_string(),
            "n = 0: must be at least 1"
        );
        assert_eq!(
            require(
                "far_m",
                1.0,
                false,
                "far_m − far_hysteresis_m must exceed near_m"
            )
            .unwrap_err()
            .to_string(),
            "far_m = 1: far_m − far_hysteresis_m must exceed near_m"
        );
    }
}
