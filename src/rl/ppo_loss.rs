//! The PPO loss of one tile and its gradient with respect to the network outputs
//! (rsl_rl's `PPO.update`):
//!
//! ```text
//! ratio   = exp(log pi(a) - log pi_old(a))
//! L_surr  = mean max(-A ratio, -A clip(ratio, 1 - eps, 1 + eps))
//! L_value = mean max((V - R)^2, (V_old + clip(V - V_old, -eps, eps) - R)^2)   (or (V - R)^2)
//! L       = L_surr + c_v L_value - c_e mean H
//! KL      = mean KL(old || new)       (drives the adaptive learning rate)
//! ```
//!
//! Gradients where `max` picks the clipped branch are zero, as in autograd. The entropy term
//! does not depend on the sample (state-independent std); its gradient, -c_e per log-std
//! entry, is added once per minibatch by the caller.
//!
//! Shapes (one tile of b samples): actions, mu, mu_old, log_std_old `[act x b]`; log_prob_old,
//! advantages, values_old, returns, V `[b]`.

use crate::nn::fastmath;

const HALF_LN_2PI: f32 = 0.918_938_5;

/// Loss constants for one minibatch.
#[derive(Clone, Copy, Debug)]
pub struct LossCoefs {
    /// Clip range epsilon.
    pub clip: f32,
    /// Value-loss weight c_v.
    pub value_coef: f32,
    /// Clipped value loss.
    pub clipped_value: bool,
    /// 1 / minibatch size (the means).
    pub inv_batch: f32,
}

/// Rollout data of a tile, gathered column by column.
#[derive(Clone, Copy, Debug)]
pub struct TileData<'a> {
    /// Actions `[act x b]`.
    pub actions: &'a [f32],
    /// log pi_old(a) `[b]`.
    pub log_prob_old: &'a [f32],
    /// Advantages `[b]`.
    pub advantages: &'a [f32],
    /// V_old `[b]`.
    pub values_old: &'a [f32],
    /// Returns `[b]`.
    pub returns: &'a [f32],
    /// mu_old `[act x b]`.
    pub mu_old: &'a [f32],
    /// log sigma_old `[act x b]`.
    pub log_std_old: &'a [f32],
}

/// Sums over samples (not yet divided by the minibatch size).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LossSums {
    /// Sum of per-sample surrogate losses.
    pub surrogate: f64,
    /// Sum of per-sample value losses.
    pub value: f64,
    /// Sum of per-sample KL(old || new).
    pub kl: f64,
    /// Samples with |ratio - 1| > eps.
    pub clipped: f64,
}

impl crate::nn::shards::FlatSums for LossSums {
    const LEN: usize = 4;
    fn write(&self, out: &mut Vec<f64>) {
        out.extend([self.surrogate, self.value, self.kl, self.clipped]);
    }
    fn read(v: &[f64]) -> Self {
        LossSums {
            surrogate: v[0],
            value: v[1],
            kl: v[2],
            clipped: v[3],
        }
    }
}

impl LossSums {
    /// Adds another partial sum.
    pub fn add(&mut self, o: &LossSums) {
        self.surrogate += o.surrogate;
        self.value += o.value;
        self.kl += o.kl;
        self.clipped += o.clipped;
    }
}

/// Computes the tile's loss terms, writes dL/dmu `[act x b]` and dL/dV `[b]`, and adds the
/// (non-entropy) dL/d log_std into `dlog_std` `[act]`. `inv_var` = exp(-2 log_std).
#[allow(clippy::too_many_arguments)]
pub fn tile_loss(
    c: LossCoefs,
    log_std: &[f32],
    inv_var: &[f32],
    d: TileData<'_>,
    mu: &[f32],
    value: &[f32],
    dmu: &mut [f32],
    dvalue: &mut [f32],
    dlog_std: &mut [f32],
    sums: &mut LossSums,
) {
    let a = log_std.len();
    let b = value.len();
    assert!(
        mu.len() == a * b
            && dmu.len() == a * b
            && d.actions.len() == a * b
            && d.mu_old.len() == a * b
            && d.log_std_old.len() == a * b,
        "ppo loss: [act x b] buffers for act {a}, b {b}"
    );
    assert!(
        dvalue.len() == b
            && d.log_prob_old.len() == b
            && d.advantages.len() == b
            && d.values_old.len() == b
            && d.returns.len() == b,
        "ppo loss: [b] buffers for b {b}"
    );
    let sum_ls: f32 = log_std.iter().sum();
    let lp_const = -sum_ls - a as f32 * HALF_LN_2PI;
    for j in 0..b {
        let cols = j * a..(j + 1) * a;
        let (m, x, mo, lso) = (
            &mu[cols.clone()],
            &d.actions[cols.clone()],
            &d.mu_old[cols.clone()],
            &d.log_std_old[cols.clone()],
        );
        // Surrogate.
        let mut q = 0.0;
        let mut kl = 0.0;
        for k in 0..a {
            let e = x[k] - m[k];
            q += e * e * inv_var[k];
            let dm = mo[k] - m[k];
            kl += log_std[k] - lso[k] + (fastmath::exp(2.0 * lso[k]) + dm * dm) * 0.5 * inv_var[k]
                - 0.5;
        }
        let log_prob = -0.5 * q + lp_const;
        let ratio = fastmath::exp(log_prob - d.log_prob_old[j]);
        let adv = d.advantages[j];
        let s1 = -adv * ratio;
        let s2 = -adv * ratio.clamp(1.0 - c.clip, 1.0 + c.clip);
        let dratio = if s1 >= s2 { -adv } else { 0.0 };
        let dlogp = dratio * ratio * c.inv_batch;
        let dm = &mut dmu[cols];
        for k in 0..a {
            let e = x[k] - m[k];
            dm[k] = dlogp * e * inv_var[k];
            dlog_std[k] += dlogp * (e * e * inv_var[k] - 1.0);
        }
        // Value.
        let (v, vo, r) = (value[j], d.values_old[j], d.returns[j]);
        let l1 = (v - r) * (v - r);
        let (lv, dv) = if c.clipped_value {
            let vc = vo + (v - vo).clamp(-c.clip, c.clip);
            let l2 = (vc - r) * (vc - r);
            if l1 >= l2 {
                (l1, 2.0 * (v - r))
            } else {
                (l2, 0.0)
            }
        } else {
            (l1, 2.0 * (v - r))
        };
        dvalue[j] = c.value_coef * dv * c.inv_batch;
        sums.surrogate += s1.max(s2) as f64;
        sums.value += lv as f64;
        sums.kl += kl as f64;
        sums.clipped += ((ratio - 1.0).abs() > c.clip) as u8 as f64;
    }
}
