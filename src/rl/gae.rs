//! Generalized advantage estimation with timeout bootstrapping (rsl_rl / legged_gym).
//!
//! Shapes: every array is `[steps, envs]` row-major (index `t * envs + e`); `last_values` is
//! `[envs]`, V(s_T) of the observation after the last step.
//!
//! ```text
//! r_t     <- r_t + gamma * V(s_t) * timeout_t            (a time-out is not a terminal state)
//! delta_t  = r_t + gamma * V(s_{t+1}) (1 - done_t) - V(s_t)
//! A_t      = delta_t + gamma * lambda * (1 - done_t) * A_{t+1}
//! R_t      = A_t + V(s_t)
//! ```
//!
//! `done_t` marks that the episode ended at step t (terminated or timed out); the env has
//! already reset, so s_{t+1} belongs to a new episode and is not used.

/// Inputs of [`compute_gae`], each `[steps, envs]` unless noted.
#[derive(Clone, Copy, Debug)]
pub struct GaeInputs<'a> {
    /// Steps per env.
    pub steps: usize,
    /// Number of envs.
    pub envs: usize,
    /// Rewards r_t.
    pub rewards: &'a [f32],
    /// V(s_t) from the rollout.
    pub values: &'a [f32],
    /// 1 where the episode ended at t, else 0.
    pub dones: &'a [f32],
    /// 1 where the episode ended at t by a time limit, else 0.
    pub timeouts: &'a [f32],
    /// V(s_T) `[envs]`.
    pub last_values: &'a [f32],
    /// Discount.
    pub gamma: f32,
    /// GAE lambda.
    pub lam: f32,
}

/// Writes advantages and returns (`[steps, envs]`).
pub fn compute_gae(x: GaeInputs<'_>, advantages: &mut [f32], returns: &mut [f32]) {
    let n = x.steps * x.envs;
    for (name, len) in [
        ("rewards", x.rewards.len()),
        ("values", x.values.len()),
        ("dones", x.dones.len()),
        ("timeouts", x.timeouts.len()),
        ("advantages", advantages.len()),
        ("returns", returns.len()),
    ] {
        assert_eq!(
            len, n,
            "gae: `{name}` has {len} values, expected [{} x {}]",
            x.steps, x.envs
        );
    }
    assert_eq!(x.last_values.len(), x.envs, "gae: last_values");
    let mut next_adv = vec![0f32; x.envs];
    for t in (0..x.steps).rev() {
        for (e, carry) in next_adv.iter_mut().enumerate() {
            let i = t * x.envs + e;
            let next_v = if t + 1 == x.steps {
                x.last_values[e]
            } else {
                x.values[i + x.envs]
            };
            let not_done = 1.0 - x.dones[i];
            let r = x.rewards[i] + x.gamma * x.values[i] * x.timeouts[i];
            let delta = r + x.gamma * next_v * not_done - x.values[i];
            let a = delta + x.gamma * x.lam * not_done * *carry;
            *carry = a;
            advantages[i] = a;
            returns[i] = a + x.values[i];
        }
    }
}

/// In-place (a - mean) / (std + 1e-8), std with Bessel's correction (`torch.std`).
pub fn normalize_advantages(adv: &mut [f32]) {
    let n = adv.len() as f64;
    if n < 2.0 {
        return;
    }
    let mean = adv.iter().map(|&a| a as f64).sum::<f64>() / n;
    let var = adv.iter().map(|&a| (a as f64 - mean).powi(2)).sum::<f64>() / (n - 1.0);
    let inv = 1.0 / (var.sqrt() + 1e-8);
    for a in adv.iter_mut() {
        *a = ((*a as f64 - mean) * inv) as f32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: the recursion unrolled by hand for one env, three steps.
    #[test]
    fn matches_hand_computed_values_with_timeout_and_done() {
        let (g, l) = (0.9f32, 0.8f32);
        let rewards = [1.0, 2.0, 3.0];
        let values = [0.5, 0.25, 1.0];
        let dones = [0.0, 1.0, 0.0];
        let timeouts = [0.0, 1.0, 0.0];
        let last = [2.0];
        let (mut adv, mut ret) = ([0f32; 3], [0f32; 3]);
        compute_gae(
            GaeInputs {
                steps: 3,
                envs: 1,
                rewards: &rewards,
                values: &values,
                dones: &dones,
                timeouts: &timeouts,
                last_values: &last,
                gamma: g,
                lam: l,
            },
            &mut adv,
            &mut ret,
        );
        let d2 = 3.0 + g * 2.0 - 1.0;
        let a2 = d2;
        let r1 = 2.0 + g * 0.25; // timeout bootstrap
        let a1 = r1 - 0.25; // done: no next value, no carry
        let d0 = 1.0 + g * 0.25 - 0.5;
        let a0 = d0 + g * l * a1;
        for (x, r) in adv.iter().zip([a0, a1, a2]) {
            assert!((x - r).abs() < 1e-6, "{x} vs {r}");
        }
        assert!((ret[0] - (a0 + 0.5)).abs() < 1e-6);
        let mut a = vec![1.0f32, 2.0, 3.0, 4.0];
        normalize_advantages(&mut a);
        assert!(a.iter().sum::<f32>().abs() < 1e-6);
        assert!((a[3] - 1.161895).abs() < 1e-5);
    }
}
