//! Rollout storage for PPO.
//!
//! Every per-step array is `[steps, envs, dim]` row-major: the record of env e at step t starts
//! at `(t * envs + e) * dim`; scalars per step are `[steps, envs]`. A rollout is filled with
//! [`RolloutStorage::add_step`] exactly `steps` times, then [`RolloutStorage::compute_returns`]
//! runs GAE, then PPO reads it, then [`RolloutStorage::clear`]. Misuse (a step too many, returns
//! before the rollout is full, a slice of the wrong length) is an error, never a silent wrap.

use thiserror::Error;

use super::gae::{GaeInputs, compute_gae, normalize_advantages};

/// Misuse of the rollout buffer.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum StorageError {
    /// `add_step` on a full rollout.
    #[error("rollout storage is full ({steps} steps); call clear() after the update")]
    Full {
        /// Capacity in steps.
        steps: usize,
    },
    /// A slice passed for `field` has the wrong length.
    #[error(
        "rollout storage: `{field}` has {got} values, expected {expected} ([envs x dim] = [{envs} x {dim}])"
    )]
    Shape {
        /// Which input.
        field: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
        /// Envs.
        envs: usize,
        /// Feature dimension.
        dim: usize,
    },
    /// Returns requested before the rollout is complete.
    #[error("rollout storage: {filled} of {steps} steps filled; returns need a full rollout")]
    NotFull {
        /// Steps added.
        filled: usize,
        /// Capacity.
        steps: usize,
    },
}

/// One environment step of all envs, as handed to [`RolloutStorage::add_step`].
#[derive(Clone, Copy, Debug)]
pub struct StepRecord<'a> {
    /// Policy observations o_t `[envs, obs_dim]`.
    pub obs: &'a [f32],
    /// Critic observations `[envs, critic_obs_dim]` (None when the critic reads `obs`).
    pub critic_obs: Option<&'a [f32]>,
    /// Actions taken `[envs, act_dim]`.
    pub actions: &'a [f32],
    /// log pi(a_t | o_t) `[envs]`.
    pub log_probs: &'a [f32],
    /// V(o_t) `[envs]`.
    pub values: &'a [f32],
    /// Policy mean `[envs, act_dim]`.
    pub mu: &'a [f32],
    /// Policy log-std `[envs, act_dim]`.
    pub log_std: &'a [f32],
    /// Rewards r_t `[envs]`.
    pub rewards: &'a [f32],
    /// Episode ended at t `[envs]`.
    pub dones: &'a [bool],
    /// Episode ended at t by a time limit `[envs]`.
    pub timeouts: &'a [bool],
}

/// A PPO rollout.
#[derive(Clone, Debug)]
pub struct RolloutStorage {
    steps: usize,
    envs: usize,
    obs_dim: usize,
    critic_obs_dim: Option<usize>,
    act_dim: usize,
    filled: usize,
    /// `[steps, envs, obs_dim]`.
    pub obs: Vec<f32>,
    /// `[steps, envs, critic_obs_dim]` (empty when the critic reads `obs`).
    pub critic_obs: Vec<f32>,
    /// `[steps, envs, act_dim]`.
    pub actions: Vec<f32>,
    /// `[steps, envs]`.
    pub log_probs: Vec<f32>,
    /// `[steps, envs]`.
    pub values: Vec<f32>,
    /// `[steps, envs, act_dim]`.
    pub mu: Vec<f32>,
    /// `[steps, envs, act_dim]`.
    pub log_std: Vec<f32>,
    /// `[steps, envs]`.
    pub rewards: Vec<f32>,
    /// `[steps, envs]`, 1.0 = episode ended.
    pub dones: Vec<f32>,
    /// `[steps, envs]`, 1.0 = ended by time limit.
    pub timeouts: Vec<f32>,
    /// `[steps, envs]`, filled by `compute_returns`.
    pub advantages: Vec<f32>,
    /// `[steps, envs]`, filled by `compute_returns`.
    pub returns: Vec<f32>,
}

impl RolloutStorage {
    /// Buffers for `steps` x `envs`. `critic_obs_dim = None`: the critic reads `obs`.
    pub fn new(
        steps: usize,
        envs: usize,
        obs_dim: usize,
        critic_obs_dim: Option<usize>,
        act_dim: usize,
    ) -> Self {
        let n = steps * envs;
        Self {
            steps,
            envs,
            obs_dim,
            critic_obs_dim,
            act_dim,
            filled: 0,
            obs: vec![0.0; n * obs_dim],
            critic_obs: vec![0.0; n * critic_obs_dim.unwrap_or(0)],
            actions: vec![0.0; n * act_dim],
            log_probs: vec![0.0; n],
            values: vec![0.0; n],
            mu: vec![0.0; n * act_dim],
            log_std: vec![0.0; n * act_dim],
            rewards: vec![0.0; n],
            dones: vec![0.0; n],
            timeouts: vec![0.0; n],
            advantages: vec![0.0; n],
            returns: vec![0.0; n],
        }
    }

    /// Steps per env.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Envs.
    pub fn envs(&self) -> usize {
        self.envs
    }

    /// Samples (steps x envs).
    pub fn len(&self) -> usize {
        self.steps * self.envs
    }

    /// True for a zero-size rollout.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Policy observation size.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Critic observation size (None: the critic reads the policy observation).
    pub fn critic_obs_dim(&self) -> Option<usize> {
        self.critic_obs_dim
    }

    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Steps added so far.
    pub fn filled(&self) -> usize {
        self.filled
    }

    /// Appends one step of all envs.
    pub fn add_step(&mut self, s: StepRecord<'_>) -> Result<(), StorageError> {
        if self.filled == self.steps {
            return Err(StorageError::Full { steps: self.steps });
        }
        let e = self.envs;
        let check = |field, got: usize, dim: usize| {
            if got == e * dim {
                Ok(())
            } else {
                Err(StorageError::Shape {
                    field,
                    expected: e * dim,
                    got,
                    envs: e,
                    dim,
                })
            }
        };
        check("obs", s.obs.len(), self.obs_dim)?;
        match (self.critic_obs_dim, s.critic_obs) {
            (Some(d), Some(c)) => check("critic_obs", c.len(), d)?,
            (Some(d), None) => check("critic_obs", 0, d)?,
            (None, Some(c)) => check("critic_obs", c.len(), 0)?,
            (None, None) => {}
        }
        check("actions", s.actions.len(), self.act_dim)?;
        check("mu", s.mu.len(), self.act_dim)?;
        check("log_std", s.log_std.len(), self.act_dim)?;
        check("log_probs", s.log_probs.len(), 1)?;
        check("values", s.values.len(), 1)?;
        check("rewards", s.rewards.len(), 1)?;
        check("dones", s.dones.len(), 1)?;
        check("timeouts", s.timeouts.len(), 1)?;
        let t = self.filled;
        let put = |dst: &mut [f32], src: &[f32], dim: usize| {
            dst[t * e * dim..(t + 1) * e * dim].copy_from_slice(src);
        };
        put(&mut self.obs, s.obs, self.obs_dim);
        if let (Some(d), Some(c)) = (self.critic_obs_dim, s.critic_obs) {
            put(&mut self.critic_obs, c, d);
        }
        put(&mut self.actions, s.actions, self.act_dim);
        put(&mut self.mu, s.mu, self.act_dim);
        put(&mut self.log_std, s.log_std, self.act_dim);
        put(&mut self.log_probs, s.log_probs, 1);
        put(&mut self.values, s.values, 1);
        put(&mut self.rewards, s.rewards, 1);
        for (d, &b) in self.dones[t * e..(t + 1) * e].iter_mut().zip(s.dones) {
            *d = b as u8 as f32;
        }
        for (d, &b) in self.timeouts[t * e..(t + 1) * e].iter_mut().zip(s.timeouts) {
            *d = b as u8 as f32;
        }
        self.filled += 1;
        Ok(())
    }

    /// GAE over the full rollout (`last_values` = V(s_T) `[envs]`), then optional advantage
    /// normalization over the whole rollout.
    pub fn compute_returns(
        &mut self,
        last_values: &[f32],
        gamma: f32,
        lam: f32,
        normalize: bool,
    ) -> Result<(), StorageError> {
        if self.filled != self.steps {
            return Err(StorageError::NotFull {
                filled: self.filled,
                steps: self.steps,
            });
        }
        if last_values.len() != self.envs {
            return Err(StorageError::Shape {
                field: "last_values",
                expected: self.envs,
                got: last_values.len(),
                envs: self.envs,
                dim: 1,
            });
        }
        compute_gae(
            GaeInputs {
                steps: self.steps,
                envs: self.envs,
                rewards: &self.rewards,
                values: &self.values,
                dones: &self.dones,
                timeouts: &self.timeouts,
                last_values,
                gamma,
                lam,
            },
            &mut self.advantages,
            &mut self.returns,
        );
        if normalize {
            normalize_advantages(&mut self.advantages);
        }
        Ok(())
    }

    /// Marks the rollout empty (buffers are kept).
    pub fn clear(&mut self) {
        self.filled = 0;
    }

    /// Marks the rollout full without adding steps (for callers that write the arrays directly,
    /// e.g. benchmarks and tests).
    pub fn mark_full(&mut self) {
        self.filled = self.steps;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn misuse_is_reported() {
        let mut s = RolloutStorage::new(1, 2, 3, None, 1);
        let z = [0f32; 6];
        let rec = StepRecord {
            obs: &z,
            critic_obs: None,
            actions: &z[..2],
            log_probs: &z[..2],
            values: &z[..2],
            mu: &z[..2],
            log_std: &z[..2],
            rewards: &z[..2],
            dones: &[false, true],
            timeouts: &[false, false],
        };
        assert_eq!(
            s.compute_returns(&[0.0, 0.0], 0.99, 0.95, false),
            Err(StorageError::NotFull {
                filled: 0,
                steps: 1
            })
        );
        let bad = StepRecord {
            obs: &z[..5],
            ..rec
        };
        assert!(matches!(
            s.add_step(bad),
            Err(StorageError::Shape { field: "obs", .. })
        ));
        s.add_step(rec).unwrap();
        assert_eq!(s.dones, vec![0.0, 1.0]);
        assert_eq!(s.add_step(rec), Err(StorageError::Full { steps: 1 }));
        s.compute_returns(&[0.0, 0.0], 0.99, 0.95, false).unwrap();
    }
}
