//! Collection: one PPO rollout of `steps` steps of every env (act, step, store), tallying the
//! episodes that finish on the way.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rand_chacha::ChaCha8Rng;

use super::ranks::Ranks;
use super::stage::Stage;
use crate::env::{EpisodeEnd, EpisodeSummary, VecEnv};
use crate::rl::{
    ActWorkspace, ActorCritic, PolicyOutput, RolloutStorage, StepRecord, StorageError,
};

/// The episodes that finished during a rollout, summed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct EpisodeTally {
    pub episodes: usize,
    pub reward: f64,
    pub length: f64,
    /// Per reward term, in the env's term order.
    pub terms: Vec<f64>,
    pub terminations: usize,
    pub timeouts: usize,
    pub physics_blowups: usize,
}

impl EpisodeTally {
    pub(super) fn new(terms: usize) -> Self {
        EpisodeTally {
            terms: vec![0.0; terms],
            ..EpisodeTally::default()
        }
    }

    pub(super) fn add(&mut self, episode: &EpisodeSummary) {
        self.episodes += 1;
        self.reward += episode.reward;
        self.length += episode.length as f64;
        for (sum, term) in self.terms.iter_mut().zip(&episode.terms) {
            *sum += term;
        }
        match episode.end {
            EpisodeEnd::Terminated => self.terminations += 1,
            EpisodeEnd::Timeout => self.timeouts += 1,
            EpisodeEnd::PhysicsBlowUp => self.physics_blowups += 1,
        }
    }

    /// `sum` per finished episode (NaN when none finished).
    pub fn per_episode(&self, sum: f64) -> f64 {
        if self.episodes > 0 {
            sum / self.episodes as f64
        } else {
            f64::NAN
        }
    }
}

/// What a complete rollout gathered besides the stored transitions.
#[derive(Debug, Clone, PartialEq)]
pub struct RolloutSummary {
    /// Sum of all envs' rewards over all steps.
    pub step_reward_sum: f64,
    pub finished: EpisodeTally,
    /// Mean standard deviation of the policy's Gaussian at the last step.
    pub action_std: f64,
    pub seconds: f64,
}

/// The rollout's storage and the buffers the policy acts through.
pub struct Rollout {
    pub storage: RolloutStorage,
    steps: usize,
    ws: ActWorkspace,
    out: PolicyOutput,
    /// The observations the policy acted on, `[envs, obs]` and `[envs, critic_obs]`.
    obs: Vec<f32>,
    critic_obs: Vec<f32>,
    /// The rewards stored for a step, `[envs]`: the env's plus the stage's.
    rewards: Vec<f32>,
}

impl Rollout {
    /// Buffers for `steps` steps of every env of `env`; the policy runs `tile` envs at a time.
    pub fn new(env: &VecEnv, steps: usize, tile: usize) -> Self {
        let n = env.num_envs();
        let (obs, critic, actions) = (
            env.actor_layout.size,
            env.critic_layout.size,
            env.num_actions(),
        );
        Rollout {
            storage: RolloutStorage::new(steps, n, obs, Some(critic), actions),
            steps,
            ws: ActWorkspace::with_tile(tile),
            out: PolicyOutput::default(),
            obs: vec![0.0; n * obs],
            critic_obs: vec![0.0; n * critic],
            rewards: vec![0.0; n],
        }
    }

    /// Steps every env `steps` times with actions sampled from `rng` and stores the
    /// transitions, rewards shaped by `stage`. `None` when `stop` was raised mid-rollout (on
    /// any rank): the partial rollout is dropped. The summary's sums are this rank's.
    pub fn collect(
        &mut self,
        env: &mut VecEnv,
        ac: &ActorCritic,
        stage: &mut impl Stage,
        ranks: &Ranks,
        rng: &mut ChaCha8Rng,
        stop: &AtomicBool,
    ) -> Result<Option<RolloutSummary>, StorageError> {
        let started = Instant::now();
        let mut step_reward_sum = 0.0f64;
        let mut finished = EpisodeTally::new(env.reward_term_names().len());
        for _ in 0..self.steps {
            self.obs.copy_from_slice(&env.buffers.actor_obs);
            self.critic_obs.copy_from_slice(&env.buffers.critic_obs);
            let out = &mut self.out;
            let others = ranks.others();
            ac.act_among(
                &self.obs,
                Some(&self.critic_obs),
                others,
                rng,
                &mut self.ws,
                out,
            );
            env.step(&out.actions);
            self.rewards.copy_from_slice(&env.buffers.rewards);
            stage.shape_rewards(env, &mut self.rewards);
            self.storage.add_step(StepRecord {
                obs: &self.obs,
                critic_obs: Some(&self.critic_obs),
                actions: &out.actions,
                log_probs: &out.log_probs,
                values: &out.values,
                mu: &out.mu,
                log_std: &out.log_std,
                rewards: &self.rewards,
                dones: &env.buffers.dones,
                timeouts: &env.buffers.timeouts,
            })?;
            step_reward_sum += self.rewards.iter().map(|r| *r as f64).sum::<f64>();
            for episode in &env.finished {
                finished.add(episode);
            }
            if ranks.any_stop(stop.load(Ordering::Relaxed)) {
                break;
            }
        }
        if self.storage.filled() < self.steps {
            self.storage.clear();
            return Ok(None);
        }
        let log_std = &self.out.log_std;
        let action_std =
            log_std.iter().map(|l| (*l as f64).exp()).sum::<f64>() / log_std.len().max(1) as f64;
        Ok(Some(RolloutSummary {
            step_reward_sum,
            finished,
            action_std,
            seconds: started.elapsed().as_secs_f64(),
        }))
    }
}
