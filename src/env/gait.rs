//! The stage-1 gait clock and desired contact schedule (Walk These Ways).

/// Standard normal CDF.
#[inline]
fn normal_cdf(x: f64) -> f64 {
    0.5 * (1.0 + libm::erf(x / std::f64::consts::SQRT_2))
}

/// Desired contact of a foot at phase `phi` (cycles, any real): a square wave that is 1 in
/// stance, phi mod 1 in [0, duty), and 0 in swing, smoothed by normal CDFs of std `kappa`.
/// For duty 0.5 this is docs/rewards.md's C = Phi(phi)(1 - Phi(phi - 0.5)) + Phi(phi - 1)(1 -
/// Phi(phi - 1.5)), each Phi with std kappa.
#[inline]
pub fn desired_contact(phi: f64, duty: f64, kappa: f64) -> f64 {
    let p = phi.rem_euclid(1.0);
    let cdf = |x: f64| normal_cdf(x / kappa);
    cdf(p) * (1.0 - cdf(p - duty)) + cdf(p - 1.0) * (1.0 - cdf(p - 1.0 - duty))
}

/// A gait clock: global phase g advancing at the gait frequency, and each foot's offset.
#[derive(Debug, Clone, PartialEq)]
pub struct GaitClock {
    pub phase: f64,
    pub frequency: f64,
    pub duty: f64,
    /// Phase offset of each foot, cycles.
    pub foot_offsets: Vec<f64>,
}

impl GaitClock {
    /// Per-foot offsets from the robot's gait groups.
    pub fn new(
        frequency: f64,
        duty: f64,
        groups: &[Vec<usize>],
        offsets: &[f64],
        feet: usize,
    ) -> GaitClock {
        let mut foot_offsets = vec![0.0; feet];
        for (group, offset) in groups.iter().zip(offsets) {
            for &foot in group {
                foot_offsets[foot] = *offset;
            }
        }
        GaitClock {
            phase: 0.0,
            frequency,
            duty,
            foot_offsets,
        }
    }

    /// g <- (g + dt f) mod 1.
    #[inline]
    pub fn advance(&mut self, dt: f64) {
        self.phase = (self.phase + dt * self.frequency).rem_euclid(1.0);
    }

    /// Foot i's phase in [0, 1).
    #[inline]
    pub fn foot_phase(&self, foot: usize) -> f64 {
        (self.phase + self.foot_offsets[foot]).rem_euclid(1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn desired_contact_is_a_smoothed_square_wave() {
        // Mid-stance and mid-swing are 1 and 0 to within the CDF tails (~1e-12 at 3.5 sigma).
        assert!((desired_contact(0.25, 0.5, 0.07) - 1.0).abs() < 1e-3);
        assert!(desired_contact(0.75, 0.5, 0.07).abs() < 1e-3);
        // At a transition the smoothing gives one half.
        assert!((desired_contact(0.5, 0.5, 0.07) - 0.5).abs() < 1e-3);
        assert!((desired_contact(0.0, 0.5, 0.07) - 0.5).abs() < 1e-3);
        // Periodic.
        assert!(
            (desired_contact(1.25, 0.5, 0.07) - desired_contact(0.25, 0.5, 0.07)).abs() < 1e-12
        );
        // Over a cycle the mean equals the duty factor (symmetry of the smoothing).
        let n = 10_000;
        let mean: f64 = (0..n)
            .map(|i| desired_contact(i as f64 / n as f64, 0.6, 0.07))
            .sum::<f64>()
            / n as f64;
        assert!((mean - 0.6).abs() < 1e-3, "{mean}");
    }

    #[test]
    fn tripod_groups_are_half_a_cycle_apart() {
        let groups = vec![vec![0, 4, 2], vec![3, 1, 5]];
        let mut clock = GaitClock::new(2.0, 0.5, &groups, &[0.0, 0.5], 6);
        clock.advance(0.1);
        assert!((clock.phase - 0.2).abs() < 1e-12);
        assert!((clock.foot_phase(0) - 0.2).abs() < 1e-12);
        assert!((clock.foot_phase(1) - 0.7).abs() < 1e-12);
        assert_eq!(clock.foot_phase(0), clock.foot_phase(4));
    }
}
