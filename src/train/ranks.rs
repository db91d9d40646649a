//! The ranks of a data-parallel run as the training loop sees them (docs/cluster.md): which
//! envs this rank steps, and the exchanges that make K ranks one run of all the envs.
//!
//! Per iteration: every step, whether any rank was asked to stop; after collection, the
//! rollouts of every rank interleaved into the whole run's (each rank then computes returns and
//! minibatch draws on identical data, while the gradient shards are split, see
//! `nn::shards`); the finished episodes' sums; the curriculum levels. One process skips all of
//! it.

use std::ops::Range;
use std::sync::Arc;

use super::rollout::EpisodeTally;
use crate::dist::{Comm, all_gather, any, share};
use crate::env::VecEnv;
use crate::rl::RolloutStorage;
use crate::terrain::CurriculumState;

/// This rank's place in the run.
#[derive(Clone)]
pub struct Ranks {
    pub comm: Arc<dyn Comm>,
    /// Envs of the whole run.
    pub total_envs: usize,
    /// Ranks get whole groups of this many envs (the networks' forward tiles), so each forms
    /// the tiles one process would; only the last group may be short.
    pub unit: usize,
}

impl Ranks {
    pub fn new(comm: Arc<dyn Comm>, total_envs: usize, unit: usize) -> Ranks {
        assert!(unit > 0, "ranks: the split unit must be positive");
        Ranks {
            comm,
            total_envs,
            unit,
        }
    }

    pub fn is_solo(&self) -> bool {
        self.comm.size() == 1
    }

    /// Rank 0 logs, writes checkpoints and metrics.
    pub fn is_root(&self) -> bool {
        self.comm.rank() == 0
    }

    /// The envs of rank `rank`.
    pub fn shard_of(&self, rank: usize) -> Range<usize> {
        let groups = self.total_envs.div_ceil(self.unit);
        let g = share(groups, self.comm.size(), rank);
        (g.start * self.unit).min(self.total_envs)..(g.end * self.unit).min(self.total_envs)
    }

    /// This rank's envs.
    pub fn shard(&self) -> Range<usize> {
        self.shard_of(self.comm.rank())
    }

    /// Envs of the run before and after this rank's.
    pub fn others(&self) -> (usize, usize) {
        let s = self.shard();
        (s.start, self.total_envs - s.end)
    }

    /// Whether any rank's stop flag is up.
    pub fn any_stop(&self, local: bool) -> bool {
        any(&*self.comm, local)
    }

    /// Rows `[envs, dim]` of every rank's envs, in env order.
    pub fn gather_rows(&self, local: &[f32]) -> Vec<f32> {
        all_gather(&*self.comm, local)
    }

    /// `[steps, envs, dim]` of the whole run into `dst` from every rank's `local`
    /// `[steps, own envs, dim]`: at every step the envs of rank 0 first, as one process would
    /// have stored them.
    pub fn gather_steps_into(&self, local: &[f32], dst: &mut [f32], steps: usize, dim: usize) {
        if dim == 0 {
            return;
        }
        let n = self.total_envs;
        let all = all_gather(&*self.comm, local);
        let mut at = 0;
        for rank in 0..self.comm.size() {
            let shard = self.shard_of(rank);
            let block = shard.len() * dim;
            for t in 0..steps {
                let to = (t * n + shard.start) * dim;
                dst[to..to + block].copy_from_slice(&all[at..at + block]);
                at += block;
            }
        }
    }

    /// The whole run's rollout from every rank's `local` one.
    pub fn gather_rollout(&self, local: &RolloutStorage, global: &mut RolloutStorage) {
        let steps = local.steps();
        let (o, a) = (local.obs_dim(), local.act_dim());
        let c = local.critic_obs_dim().unwrap_or(0);
        let fields: [(&[f32], &mut [f32], usize); 10] = [
            (&local.obs, &mut global.obs, o),
            (&local.critic_obs, &mut global.critic_obs, c),
            (&local.actions, &mut global.actions, a),
            (&local.mu, &mut global.mu, a),
            (&local.log_std, &mut global.log_std, a),
            (&local.log_probs, &mut global.log_probs, 1),
            (&local.values, &mut global.values, 1),
            (&local.rewards, &mut global.rewards, 1),
            (&local.dones, &mut global.dones, 1),
            (&local.timeouts, &mut global.timeouts, 1),
        ];
        for (src, dst, dim) in fields {
            self.gather_steps_into(src, dst, steps, dim);
        }
        global.mark_full();
    }

    /// The finished-episode sums of every rank, added in rank order.
    pub fn sum_tally(&self, local: &EpisodeTally) -> EpisodeTally {
        if self.is_solo() {
            return local.clone();
        }
        let mut flat = vec![
            local.episodes as f64,
            local.reward,
            local.length,
            local.terminations as f64,
            local.timeouts as f64,
            local.physics_blowups as f64,
        ];
        flat.extend(&local.terms);
        let k = flat.len();
        let all = all_gather(&*self.comm, &flat);
        let mut sum = vec![0.0; k];
        for part in all.chunks(k) {
            sum.iter_mut().zip(part).for_each(|(s, p)| *s += p);
        }
        EpisodeTally {
            episodes: sum[0] as usize,
            reward: sum[1],
            length: sum[2],
            terminations: sum[3] as usize,
            timeouts: sum[4] as usize,
            physics_blowups: sum[5] as usize,
            terms: sum[6..].to_vec(),
        }
    }

    /// `local` summed over the ranks, in rank order.
    pub fn sum(&self, local: &[f64]) -> Vec<f64> {
        let k = local.len();
        let all = all_gather(&*self.comm, local);
        let mut sum = vec![0.0; k];
        for part in all.chunks(k.max(1)) {
            sum.iter_mut().zip(part).for_each(|(s, p)| *s += p);
        }
        sum
    }

    /// Gives every rank's env the whole run's curriculum levels (each rank moves only its own
    /// envs; the others' levels are what its columns and checkpoints report).
    pub fn share_curriculum(&self, env: &mut VecEnv) -> anyhow::Result<()> {
        if self.is_solo() {
            return Ok(());
        }
        let Some(own) = env.own_curriculum_state() else {
            return Ok(());
        };
        let levels = all_gather(&*self.comm, &own.levels);
        let flags: Vec<u8> = own.constant_yaw.iter().map(|&f| f as u8).collect();
        let flags = all_gather(&*self.comm, &flags);
        let state = CurriculumState {
            levels,
            constant_yaw: flags.into_iter().map(|f| f == 1).collect(),
        };
        env.adopt_curriculum(&state)
            .map_err(|e| anyhow::anyhow!("sharing the curriculum levels across ranks: {e}"))
    }
}
