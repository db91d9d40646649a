//! Diagonal Gaussian policy head with a state-independent log standard deviation
//! (rsl_rl's `ActorCritic` with `noise_std_type = "log"`): pi(a | s) = N(mu(s), diag(e^{2 s})),
//! `s = log_std` a parameter vector `[act]`.
//!
//! Per sample, with sigma = e^s:
//!
//! ```text
//! log pi(a) = sum_k [ -(a_k - mu_k)^2 / (2 sigma_k^2) - s_k - ln(2 pi) / 2 ]
//! H         = sum_k [ s_k + (1 + ln(2 pi)) / 2 ]
//! KL(old || new) = sum_k [ s_k - ln sigma_old_k + (sigma_old_k^2 + (mu_old_k - mu_k)^2) / (2 sigma_k^2) - 1/2 ]
//! d log pi / d mu_k = (a_k - mu_k) / sigma_k^2      d log pi / d s_k = (a_k - mu_k)^2 / sigma_k^2 - 1
//! ```

use rand_chacha::ChaCha8Rng;

use super::init::standard_normal;
use super::params::{ParamStore, TensorId};

const HALF_LN_2PI: f32 = 0.918_938_5;

/// The head's parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct DiagGaussian {
    /// Action dimension.
    pub dim: usize,
    /// `[act]` log standard deviation.
    pub log_std: TensorId,
}

impl DiagGaussian {
    /// Allocates the log-std tensor under `name` (e.g. `log_std`).
    pub fn new(store: &mut ParamStore, name: &str, dim: usize) -> Self {
        Self {
            dim,
            log_std: store.alloc(name, &[dim]),
        }
    }

    /// Sets every standard deviation to `std`.
    pub fn init(&self, store: &mut ParamStore, std: f32) {
        assert!(
            std > 0.0,
            "gaussian head: initial std {std} must be positive"
        );
        store.get_mut(self.log_std).fill(std.ln());
    }

    /// The log-std slice of a parameter buffer.
    pub fn log_std<'a>(&self, params: &'a [f32]) -> &'a [f32] {
        self.log_std.of(params)
    }

    /// log pi(a | mu) for one sample.
    #[inline]
    pub fn log_prob(mu: &[f32], log_std: &[f32], a: &[f32]) -> f32 {
        let mut lp = 0.0;
        for ((&m, &s), &x) in mu.iter().zip(log_std).zip(a) {
            let z = (x - m) * (-s).exp();
            lp += -0.5 * z * z - s - HALF_LN_2PI;
        }
        lp
    }

    /// Adds `scale * d log pi / d mu` to `dmu` and `scale * d log pi / d log_std` to `dlog_std`.
    #[inline]
    pub fn log_prob_grad(
        mu: &[f32],
        inv_var: &[f32],
        a: &[f32],
        scale: f32,
        dmu: &mut [f32],
        dlog_std: &mut [f32],
    ) {
        for k in 0..mu.len() {
            let d = a[k] - mu[k];
            dmu[k] += scale * d * inv_var[k];
            dlog_std[k] += scale * (d * d * inv_var[k] - 1.0);
        }
    }

    /// Entropy of one sample's distribution (the same for all samples).
    pub fn entropy(log_std: &[f32]) -> f32 {
        log_std.iter().map(|&s| s + 0.5 + HALF_LN_2PI).sum()
    }

    /// KL(old || new) for one sample.
    #[inline]
    pub fn kl(
        mu_old: &[f32],
        sigma_old: &[f32],
        mu: &[f32],
        log_std: &[f32],
        inv_var: &[f32],
    ) -> f32 {
        let mut kl = 0.0;
        for k in 0..mu.len() {
            let d = mu_old[k] - mu[k];
            kl += log_std[k] - sigma_old[k].ln()
                + (sigma_old[k] * sigma_old[k] + d * d) * 0.5 * inv_var[k]
                - 0.5;
        }
        kl
    }

    /// a = mu + sigma * eps, eps ~ N(0, I).
    pub fn sample(mu: &[f32], log_std: &[f32], rng: &mut ChaCha8Rng, a: &mut [f32]) {
        for ((x, &m), &s) in a.iter_mut().zip(mu).zip(log_std) {
            *x = m + s.exp() * standard_normal(rng);
        }
    }

    /// Advances `rng` past `n` action components' draws, as [`DiagGaussian::sample`] would
    /// (another rank's envs of a data-parallel run).
    pub fn skip(rng: &mut ChaCha8Rng, n: usize) {
        for _ in 0..n {
            standard_normal(rng);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::gradcheck::assert_grads_match;

    // Reference: the Gaussian log-density, entropy and KL written in f64 from their closed forms;
    // gradients by central differences of the f64 log-density.
    #[test]
    fn log_prob_entropy_kl_and_gradients() {
        let mu = [0.3f32, -1.2, 0.05];
        let ls = [0.1f32, -0.7, 0.4];
        let a = [1.0f32, -0.9, -0.6];
        let lp64 = |p: &[f64]| -> f64 {
            (0..3)
                .map(|k| {
                    let s = p[3 + k];
                    let z = (a[k] as f64 - p[k]) / s.exp();
                    -0.5 * z * z - s - 0.5 * (2.0 * std::f64::consts::PI).ln()
                })
                .sum()
        };
        let at: Vec<f64> = mu.iter().chain(&ls).map(|&v| v as f64).collect();
        assert!((DiagGaussian::log_prob(&mu, &ls, &a) as f64 - lp64(&at)).abs() < 1e-5);
        let inv_var: Vec<f32> = ls.iter().map(|s| (-2.0 * s).exp()).collect();
        let mut g = vec![0f32; 6];
        let (dmu, dls) = g.split_at_mut(3);
        DiagGaussian::log_prob_grad(&mu, &inv_var, &a, 1.0, dmu, dls);
        assert_grads_match("gaussian log_prob", &g, &at, lp64, None);

        let h: f64 = ls
            .iter()
            .map(|&s| s as f64 + 0.5 * (2.0 * std::f64::consts::PI * std::f64::consts::E).ln())
            .sum();
        assert!((DiagGaussian::entropy(&ls) as f64 - h).abs() < 1e-5);

        // KL of a distribution to itself is 0, and matches the closed form otherwise.
        let sig: Vec<f32> = ls.iter().map(|s| s.exp()).collect();
        assert!(DiagGaussian::kl(&mu, &sig, &mu, &ls, &inv_var).abs() < 1e-6);
        let mu2 = [0.0f32, 0.0, 0.0];
        let kl64: f64 = (0..3)
            .map(|k| {
                let (s1, s2) = (1.0f64, (ls[k] as f64).exp());
                (s2 / s1).ln()
                    + (s1 * s1 + (mu2[k] - mu[k]) as f64 * (mu2[k] - mu[k]) as f64)
                        / (2.0 * s2 * s2)
                    - 0.5
            })
            .sum();
        let ones = [1f32; 3];
        assert!((DiagGaussian::kl(&mu2, &ones, &mu, &ls, &inv_var) as f64 - kl64).abs() < 1e-5);
    }
}
