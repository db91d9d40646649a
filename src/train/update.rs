//! The update: bootstrap values from the envs' current observations, GAE returns, one PPO
//! update over the stored rollout.

use std::time::Instant;

use rand_chacha::ChaCha8Rng;

use super::ranks::Ranks;
use crate::env::VecEnv;
use crate::rl::{ActWorkspace, ActorCritic, Ppo, RolloutStorage, StorageError, UpdateStats};

/// What an update reports.
#[derive(Debug, Clone)]
pub struct UpdateSummary {
    pub stats: UpdateStats,
    pub seconds: f64,
}

/// Buffers of the bootstrap evaluation, `[envs]` values and `[envs, actions]` means, and in a
/// data-parallel run the whole run's rollout.
pub struct Learner {
    ws: ActWorkspace,
    last_values: Vec<f32>,
    last_mu: Vec<f32>,
    ranks: Ranks,
    whole: Option<RolloutStorage>,
}

impl Learner {
    pub fn new(env: &VecEnv, ranks: Ranks, steps: usize, tile: usize) -> Self {
        let n = env.num_envs();
        let whole = (!ranks.is_solo()).then(|| {
            RolloutStorage::new(
                steps,
                ranks.total_envs,
                env.actor_layout.size,
                Some(env.critic_layout.size),
                env.num_actions(),
            )
        });
        Learner {
            ws: ActWorkspace::with_tile(tile),
            last_values: vec![0.0; n],
            last_mu: vec![0.0; n * env.num_actions()],
            ranks,
            whole,
        }
    }

    /// Updates `ac` on the full rollout in `storage` (drawing minibatches from `rng`), then
    /// clears the storage. In a data-parallel run `storage` is this rank's share: the update
    /// runs on every rank's, interleaved as one process would hold them.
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
        let gathered: Vec<f32>;
        let (data, last_values): (&mut RolloutStorage, &[f32]) = match &mut self.whole {
            None => (storage, &self.last_values),
            Some(whole) => {
                if storage.filled() < storage.steps() {
                    return Err(StorageError::NotFull {
                        filled: storage.filled(),
                        steps: storage.steps(),
                    });
                }
                self.ranks.gather_rollout(storage, whole);
                storage.clear();
                gathered = self.ranks.gather_rows(&self.last_values);
                (whole, &gathered)
            }
        };
        data.compute_returns(last_values, cfg.gamma, cfg.lam, cfg.normalize_advantage)?;
        let stats = ppo.update(ac, data, rng);
        data.clear();
        Ok(UpdateSummary {
            stats,
            seconds: started.elapsed().as_secs_f64(),
        })
    }
}
