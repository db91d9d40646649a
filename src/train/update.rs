//! The update: bootstrap values from the envs' current observations, GAE returns, one PPO
//! update over the stored rollout.

use std::time::Instant;

use rand_chacha::ChaCha8Rng;

use crate::env::VecEnv;
use crate::rl::{ActWorkspace, ActorCritic, Ppo, RolloutStorage, StorageError, UpdateStats};

/// What an update reports.
#[derive(Debug, Clone)]
pub struct UpdateSummary {
    pub stats: UpdateStats,
    pub seconds: f64,
}

/// Buffers of the bootstrap evaluation, `[envs]` values and `[envs, actions]` means.
pub struct Learner {
    ws: ActWorkspace,
    last_values: Vec<f32>,
    last_mu: Vec<f32>,
}

impl Learner {
    pub fn new(env: &VecEnv) -> Self {
        let n = env.num_envs();
        Learner {
            ws: ActWorkspace::default(),
            last_values: vec![0.0; n],
            last_mu: vec![0.0; n * env.num_actions()],
        }
    }

    /// Updates `ac` on the full rollout in `storage` (drawing minibatches from `rng`), then
    /// clears the storage.
    pub fn update(
        &mut self,
        env: &VecEnv,
        ac: &mut ActorCritic,
        ppo: &mut Ppo,
        storage: &mut RolloutStorage,
        rng: &mut ChaCha8Rng,
    ) -> Result<UpdateSummary, StorageError> {
        let started = Instant::now();
        ac.evaluate(
            &env.buffers.actor_obs,
            Some(&env.buffers.critic_obs),
            &mut self.ws,
            &mut self.last_mu,
            &mut self.last_values,
        );
        let cfg = &ppo.cfg;
        storage.compute_returns(
            &self.last_values,
            cfg.gamma,
            cfg.lam,
            cfg.normalize_advantage,
        )?;
        let stats = ppo.update(ac, storage, rng);
        storage.clear();
        Ok(UpdateSummary {
            stats,
            seconds: started.elapsed().as_secs_f64(),
        })
    }
}
