//! Range checks shared by every config validator. Each takes the key and the value and, when
//! the value is out of range, returns an [`InvalidValue`] whose reason quotes the value as
//! written (`0 must be at least 1`, `NaN is not a finite number`). NaN fails every float check.

use std::fmt::Display;
use std::ops::RangeInclusive;

use super::InvalidValue;

/// The outcome of one check.
pub type Checked = Result<(), InvalidValue>;

/// A float read from a config (`f32` or `f64`); checked as `f64`, printed as written.
pub trait Real: Copy + Display + Into<f64> {}
impl<T: Copy + Display + Into<f64>> Real for T {}

fn fail(key: &str, reason: String) -> Checked {
    Err(InvalidValue::new(key, reason))
}

/// Neither NaN nor infinite.
pub fn finite(key: &str, value: impl Real) -> Checked {
    if value.into().is_finite() {
        Ok(())
    } else {
        fail(key, format!("{value} is not a finite number"))
    }
}

/// Finite and above zero.
pub fn positive(key: &str, value: impl Real) -> Checked {
    finite(key, value)?;
    if value.into() > 0.0 {
        Ok(())
    } else {
        fail(key, format!("{value} must be positive"))
    }
}

/// Finite and not below zero.
pub fn non_negative(key: &str, value: impl Real) -> Checked {
    finite(key, value)?;
    if value.into() >= 0.0 {
        Ok(())
    } else {
        fail(key, format!("{value} must not be negative"))
    }
}

/// Finite and within `range` (bounds included).
pub fn in_range(key: &str, value: impl Real, range: RangeInclusive<f64>) -> Checked {
    finite(key, value)?;
    if range.contains(&value.into()) {
        Ok(())
    } else {
        fail(
            key,
            format!("{value} is outside [{}, {}]", range.start(), range.end()),
        )
    }
}

/// Finite and strictly below `limit`.
pub fn below(key: &str, value: impl Real, limit: f64) -> Checked {
    finite(key, value)?;
    if value.into() < limit {
        Ok(())
    } else {
        fail(key, format!("{value} must be below {limit}"))
    }
}

/// A `[min, max]` pair of finite numbers with min <= max.
pub fn ordered_pair<T: Real>(key: &str, pair: [T; 2]) -> Checked {
    let [lo, hi] = pair;
    finite(key, lo)?;
    finite(key, hi)?;
    if lo.into() <= hi.into() {
        Ok(())
    } else {
        fail(
            key,
            format!("[{lo}, {hi}] must be [min, max] with min <= max"),
        )
    }
}

/// An [`ordered_pair`] within `range` (bounds included).
pub fn pair_in<T: Real>(key: &str, pair: [T; 2], range: RangeInclusive<f64>) -> Checked {
    ordered_pair(key, pair)?;
    let [lo, hi] = pair;
    if range.contains(&lo.into()) && range.contains(&hi.into()) {
        Ok(())
    } else {
        fail(
            key,
            format!(
                "[{lo}, {hi}] must lie within [{}, {}]",
                range.start(),
                range.end()
            ),
        )
    }
}

/// A count within `range` (bounds included).
pub fn count(key: &str, value: usize, range: RangeInclusive<usize>) -> Checked {
    if value < *range.start() {
        fail(key, format!("{value} must be at least {}", range.start()))
    } else if value > *range.end() {
        fail(key, format!("{value} is over the limit of {}", range.end()))
    } else {
        Ok(())
    }
}

/// A count of at least one.
pub fn at_least_one(key: &str, value: usize) -> Checked {
    count(key, value, 1..=usize::MAX)
}

/// Hidden-layer widths: at least one layer, each width in `1..=max`.
pub fn widths(key: &str, widths: &[usize], max: usize) -> Checked {
    if widths.is_empty() {
        return fail(key, "lists no layer: give at least one width".into());
    }
    match widths.iter().position(|w| !(1..=max).contains(w)) {
        None => Ok(()),
        Some(i) => fail(
            key,
            format!(
                "layer {i} has width {}; widths must be in 1..={max}",
                widths[i]
            ),
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reason(c: Checked) -> String {
        let e = c.unwrap_err();
        assert_eq!(e.key, "k");
        e.reason
    }

    #[test]
    fn floats_refuse_nan_infinity_and_out_of_range() {
        assert_eq!(reason(finite("k", f32::NAN)), "NaN is not a finite number");
        assert_eq!(
            reason(finite("k", f64::INFINITY)),
            "inf is not a finite number"
        );
        assert_eq!(reason(positive("k", 0.0)), "0 must be positive");
        assert_eq!(reason(positive("k", -1.0f32)), "-1 must be positive");
        assert_eq!(
            reason(positive("k", f32::NAN)),
            "NaN is not a finite number"
        );
        assert_eq!(reason(non_negative("k", -0.5)), "-0.5 must not be negative");
        assert_eq!(
            reason(in_range("k", 2.0f32, 0.0..=1.0)),
            "2 is outside [0, 1]"
        );
        assert_eq!(reason(below("k", 1.0f32, 1.0)), "1 must be below 1");
        // f32 values print as written, not as their f64 widening (0.1f32 = 0.10000000149...).
        assert_eq!(
            reason(in_range("k", 0.1f32, 0.5..=1.0)),
            "0.1 is outside [0.5, 1]"
        );
        assert!(positive("k", 1e-9f32).is_ok());
        assert!(non_negative("k", 0.0).is_ok());
        assert!(in_range("k", 1.0, 0.0..=1.0).is_ok());
        assert!(below("k", 0.999f32, 1.0).is_ok());
    }

    #[test]
    fn pairs_must_be_ordered_and_inside() {
        assert_eq!(
            reason(ordered_pair("k", [1.0, -1.0])),
            "[1, -1] must be [min, max] with min <= max"
        );
        assert!(ordered_pair("k", [f64::NAN, 1.0]).is_err());
        assert_eq!(
            reason(ordered_pair("k", [0.0, f64::INFINITY])),
            "inf is not a finite number"
        );
        assert_eq!(
            reason(pair_in("k", [-0.1, 1.0], 0.0..=10.0)),
            "[-0.1, 1] must lie within [0, 10]"
        );
        assert!(pair_in("k", [0.0, 0.0], 0.0..=10.0).is_ok());
        assert!(ordered_pair("k", [-1.0, 1.0]).is_ok());
    }

    #[test]
    fn counts_and_widths() {
        assert_eq!(
            reason(count("k", 0, 1..=usize::MAX)),
            "0 must be at least 1"
        );
        assert_eq!(
            reason(count("k", 2000, 0..=1024)),
            "2000 is over the limit of 1024"
        );
        assert!(count("k", 1024, 0..=1024).is_ok());
        assert_eq!(
            reason(widths("k", &[], 8)),
            "lists no layer: give at least one width"
        );
        assert_eq!(
            reason(widths("k", &[4, 0, 2], 8)),
            "layer 1 has width 0; widths must be in 1..=8"
        );
        assert_eq!(
            reason(widths("k", &[4, 9], 8)),
            "layer 1 has width 9; widths must be in 1..=8"
        );
        assert!(widths("k", &[8, 1], 8).is_ok());
    }
}
