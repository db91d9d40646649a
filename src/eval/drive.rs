//! Driving env 0 of a [`VecEnv`] with a [`Policy`] under commands chosen step by step: the
//! shared loop of recording, playing and evaluating.

use super::{EvalError, Policy};
use crate::env::{EnvConfig, VecEnv};

/// The env settings for recording, playing and evaluating, from the config a policy was
/// trained with (same observations, rewards and robot): one env, no domain randomization, no
/// pushes, no observation noise, no heading mode, commands never resampled (the driver sets
/// them), episodes that never time out in practice.
pub fn evaluation_config(train: &EnvConfig) -> EnvConfig {
    let mut c = train.clone();
    c.num_envs = 1;
    c.randomization.enabled = false;
    c.randomization.push_interval_s = 0.0;
    c.obs.noise = false;
    c.commands.heading_command = false;
    c.commands.resampling_time_s = 1.0e7;
    c.episode_length_s = 1.0e6;
    c
}

/// What one driven step did to env 0.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StepOutcome {
    /// The episode ended and the env was reset.
    pub done: bool,
    /// It ended by a fall (a termination or a physics blow-up), not a timeout.
    pub fell: bool,
}

/// Steps env 0 with a policy; other envs (if any) get zero actions.
pub struct Driver<'a> {
    pub env: &'a mut VecEnv,
    pub policy: &'a mut dyn Policy,
    obs: Vec<f32>,
    actions: Vec<f32>,
    /// Falls (episode ends other than timeouts) so far.
    pub falls: u32,
    /// Episode ends of any kind so far.
    pub resets: u32,
    /// Policy steps so far.
    pub steps: u64,
}

impl<'a> Driver<'a> {
    /// Starts driving: resets every env and the policy so runs are reproducible. Refuses a
    /// policy trained on another observation layout than the env's.
    pub fn new(env: &'a mut VecEnv, policy: &'a mut dyn Policy) -> Result<Driver<'a>, EvalError> {
        if let Some(reason) = policy.observation_layout().and_then(|trained| {
            trained.first_difference(&env.actor_layout, ["in training", "in this env"])
        }) {
            return Err(EvalError::Layout { reason });
        }
        env.reset_all();
        policy.reset();
        let n = env.num_envs() * env.num_actions();
        Ok(Driver {
            obs: vec![0.0; env.actor_layout.size],
            actions: vec![0.0; n],
            env,
            policy,
            falls: 0,
            resets: 0,
            steps: 0,
        })
    }

    /// One policy step under `command` (vx, vy, yaw rate). The env sets the command before the
    /// policy acts and rewrites it into the observation the policy sees, so the policy never
    /// lags a command change.
    pub fn step(&mut self, command: [f64; 3]) -> StepOutcome {
        self.env.set_command(0, command);
        let size = self.env.actor_layout.size;
        self.obs
            .copy_from_slice(&self.env.buffers.actor_obs[..size]);
        let na = self.env.num_actions();
        self.policy.act(&self.obs, &mut self.actions[..na]);
        self.env.step(&self.actions);
        self.steps += 1;
        let done = self.env.buffers.dones[0];
        let fell = done && !self.env.buffers.timeouts[0];
        if done {
            self.resets += 1;
            self.falls += fell as u32;
            self.policy.reset();
        }
        StepOutcome { done, fell }
    }

    /// The observation the policy saw at the last step (`[actor_layout.size]`).
    pub fn last_observation(&self) -> &[f32] {
        &self.obs
    }

    /// The actions env 0's policy chose at the last step.
    pub fn last_actions(&self) -> &[f32] {
        &self.actions[..self.env.num_actions()]
    }
}
