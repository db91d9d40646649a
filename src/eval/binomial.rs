//! Confidence intervals for success rates: the Wilson score interval, which stays inside
//! [0, 1] and keeps its coverage at 0 or all successes, where the normal approximation gives a
//! zero-width interval.

/// z of a two-sided 95 % interval.
pub const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval of `successes` out of `trials` at normal quantile `z`; [0, 1]
/// without trials.
pub fn wilson_interval(successes: usize, trials: usize, z: f64) -> [f64; 2] {
    if trials == 0 {
        return [0.0, 1.0];
    }
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n);
    let half = z / (1.0 + z2 / n) * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
    [(centre - half).max(0.0), (centre + half).min(1.0)]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reference values: Wilson's closed form (Wilson 1927; what statsmodels'
    /// `proportion_confint(method="wilson")` computes) evaluated in Python's float arithmetic and
    /// rounded to 4 decimals.
    #[test]
    fn matches_the_closed_form_values() {
        let cases = [
            (86, 100, [0.7786, 0.9147]),
            (0, 100, [0.0, 0.0370]),
            (100, 100, [0.9630, 1.0]),
            (3, 5, [0.2307, 0.8824]),
        ];
        for (k, n, want) in cases {
            let got = wilson_interval(k, n, Z95);
            for i in 0..2 {
                assert!(
                    (got[i] - want[i]).abs() < 1e-4,
                    "{k}/{n}: {got:?} vs {want:?}"
                );
            }
        }
        assert_eq!(wilson_interval(0, 0, Z95), [0.0, 1.0]);
    }
}
