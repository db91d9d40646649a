//! Adam (`torch.optim.Adam` semantics) with per-tensor L2 weight decay.
//!
//! ```text
//! g <- g + wd * p                         (wd from the tensor's `weight_decay`)
//! m <- b1 m + (1 - b1) g      v <- b2 v + (1 - b2) g^2
//! p <- p - lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
//! ```

use std::ops::Range;

use serde::{Deserialize, Serialize};

use super::fastmath::vectorized;
use super::params::ParamStore;

/// Adam hyperparameters (the learning rate is passed to each step: PPO adapts it).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AdamConfig {
    /// Decay of the first-moment estimate.
    pub beta1: f32,
    /// Decay of the second-moment estimate.
    pub beta2: f32,
    /// Added to the denominator.
    pub eps: f32,
}

impl Default for AdamConfig {
    fn default() -> Self {
        Self {
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        }
    }
}

/// Adam state for one parameter store.
#[derive(Clone, Debug)]
pub struct Adam {
    cfg: AdamConfig,
    m: Vec<f32>,
    v: Vec<f32>,
    t: u64,
    decay: Vec<(Range<usize>, f32)>,
}

impl Adam {
    /// Zero moments sized like `store`, weight decay taken from each tensor's spec.
    pub fn new(store: &ParamStore, cfg: AdamConfig) -> Self {
        let decay = store
            .specs()
            .iter()
            .filter(|s| s.weight_decay != 0.0)
            .map(|s| (s.id.range(), s.weight_decay))
            .collect();
        Self {
            cfg,
            m: store.zeros_like(),
            v: store.zeros_like(),
            t: 0,
            decay,
        }
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// First and second moments (for checkpoints).
    pub fn moments(&self) -> (&[f32], &[f32]) {
        (&self.m, &self.v)
    }

    /// Restores moments and step count.
    pub fn set_state(&mut self, m: &[f32], v: &[f32], t: u64) {
        assert!(
            m.len() == self.m.len() && v.len() == self.v.len(),
            "adam: state size"
        );
        self.m.copy_from_slice(m);
        self.v.copy_from_slice(v);
        self.t = t;
    }

    /// One update of `params` from `grads` (`grads` is modified by weight decay).
    pub fn step(&mut self, params: &mut [f32], grads: &mut [f32], lr: f32) {
        assert!(
            params.len() == self.m.len() && grads.len() == self.m.len(),
            "adam: {} params / {} grads for a state of {}",
            params.len(),
            grads.len(),
            self.m.len()
        );
        for (r, wd) in &self.decay {
            for (g, &p) in grads[r.clone()].iter_mut().zip(&params[r.clone()]) {
                *g += wd * p;
            }
        }
        self.t += 1;
        let AdamConfig { beta1, beta2, eps } = self.cfg;
        let bc1 = 1.0 - (beta1 as f64).powi(self.t as i32);
        let bc2 = 1.0 - (beta2 as f64).powi(self.t as i32);
        let step = (lr as f64 / bc1) as f32;
        let inv_sqrt_bc2 = (1.0 / bc2.sqrt()) as f32;
        let (m, v) = (&mut self.m, &mut self.v);
        vectorized(
            #[inline(always)]
            || {
                for (((p, &g), m), v) in params
                    .iter_mut()
                    .zip(grads.iter())
                    .zip(m.iter_mut())
                    .zip(v.iter_mut())
                {
                    *m = beta1 * *m + (1.0 - beta1) * g;
                    *v = beta2 * *v + (1.0 - beta2) * g * g;
                    *p -= step * *m / (v.sqrt() * inv_sqrt_bc2 + eps);
                }
            },
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: the PyTorch Adam recurrence written out in f64 for a few steps.
    #[test]
    fn matches_reference_recurrence_with_weight_decay() {
        let mut store = ParamStore::new();
        let a = store.alloc("a", &[2]);
        let b = store.alloc("b", &[1]);
        store.get_mut(a).copy_from_slice(&[0.5, -1.0]);
        store.get_mut(b).copy_from_slice(&[2.0]);
        store.set_weight_decay("b", 0.1);
        let mut adam = Adam::new(&store, AdamConfig::default());
        let mut p64 = [0.5f64, -1.0, 2.0];
        let (mut m64, mut v64) = ([0f64; 3], [0f64; 3]);
        for t in 1..=5 {
            let g = [0.1 * t as f64, -0.3, 0.7 / t as f64];
            let mut g32: Vec<f32> = g.iter().map(|&x| x as f32).collect();
            let params = store.values_mut();
            adam.step(params, &mut g32, 1e-2);
            for k in 0..3 {
                let gk = g[k] + if k == 2 { 0.1 * p64[k] } else { 0.0 };
                m64[k] = 0.9 * m64[k] + 0.1 * gk;
                v64[k] = 0.999 * v64[k] + 0.001 * gk * gk;
                let mh = m64[k] / (1.0 - 0.9f64.powi(t));
                let vh = v64[k] / (1.0 - 0.999f64.powi(t));
                p64[k] -= 1e-2 * mh / (vh.sqrt() + 1e-8);
            }
        }
        for (x, r) in store.values().iter().zip(p64) {
            assert!((*x as f64 - r).abs() < 1e-6, "{x} vs {r}");
        }
    }
}
