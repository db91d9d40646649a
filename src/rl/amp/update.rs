//! AMP's discriminator update and style reward (AMP_for_hardware's `AMPPPO`, the
//! discriminator half):
//!
//! ```text
//! per minibatch:  B policy transitions from the replay buffer, B expert transitions from D
//!                 normalize s_t and s_t+1 with the AMP-state normalizer (current statistics)
//!                 gradient of  c_ls (E_D[(D-1)^2] + E_pi[(D+1)^2]) + alpha/2 E_D ||grad_x D||^2
//!                 Adam step (weight decay 1e-3 trunk, 1e-1 head)
//!                 update the normalizer with the raw policy and expert states
//! style reward:   r = max(0, 1 - 0.25 (D(norm(s_t), norm(s_t+1)) - 1)^2)
//! ```
//!
//! Execution as in PPO: fixed shards, cache-sized tiles, in-order reduction (bitwise
//! identical for any thread count), no allocation per minibatch.

use std::sync::Mutex;

use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use serde::Serialize;

use super::config::AmpConfig;
use super::discriminator::{DiscSums, DiscTape, Discriminator};
use super::expert::ExpertDataset;
use super::replay::ReplayBuffer;
use super::reward::style_reward;
use crate::nn::shards::shard_range;
use crate::nn::{Adam, Normalizer, Shards};

/// Averages over the minibatches of an update.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct AmpStats {
    /// Mean E_D[(D - 1)^2].
    pub expert_loss: f64,
    /// Mean E_pi[(D + 1)^2].
    pub policy_loss: f64,
    /// Mean E_D ||grad_x D||^2.
    pub grad_penalty: f64,
    /// Mean D on expert samples.
    pub expert_d: f64,
    /// Mean D on policy samples.
    pub policy_d: f64,
    /// Minibatch steps.
    pub steps: usize,
}

#[derive(Clone, Debug)]
struct AmpShard {
    grads: Vec<f32>,
    sums: DiscSums,
}

/// Normalizer statistics as f32 for the hot loop.
#[derive(Clone, Debug, Default)]
struct NormF32 {
    mean: Vec<f32>,
    inv: Vec<f32>,
    clip: f32,
}

impl NormF32 {
    fn load(&mut self, n: &Normalizer) {
        self.mean.clear();
        self.mean.extend(n.mean.iter().map(|&m| m as f32));
        self.inv.clear();
        self.inv
            .extend(n.var.iter().map(|&v| (1.0 / (v + n.eps).sqrt()) as f32));
        self.clip = n.clip;
    }

    /// Writes norm(s) then norm(s1) into `dst` (one column).
    fn pair(&self, s: &[f32], s1: &[f32], dst: &mut [f32]) {
        let d = s.len();
        for (k, (&a, &b)) in s.iter().zip(s1).enumerate() {
            dst[k] = ((a - self.mean[k]) * self.inv[k]).clamp(-self.clip, self.clip);
            dst[d + k] = ((b - self.mean[k]) * self.inv[k]).clamp(-self.clip, self.clip);
        }
    }
}

/// Discriminator, normalizer, optimizer and buffers of AMP.
pub struct Amp {
    /// Configuration.
    pub cfg: AmpConfig,
    /// The network.
    pub disc: Discriminator,
    /// AMP-state normalizer (statistics of s, shared by s_t and s_t+1).
    pub normalizer: Normalizer,
    adam: Adam,
    shards: Shards<AmpShard, DiscTape>,
    grads: Vec<f32>,
    norm: NormF32,
    policy_idx: Vec<u32>,
    expert_idx: Vec<u32>,
    score_tapes: Vec<Mutex<DiscTape>>,
    scratch: Vec<f32>,
}

impl Amp {
    /// A fresh discriminator and normalizer.
    pub fn new(cfg: AmpConfig) -> Self {
        let disc = Discriminator::new(&cfg);
        let n = disc.params.len();
        let proto = disc.tape(cfg.tile);
        Self {
            adam: Adam::new(&disc.params, cfg.adam.clone()),
            shards: Shards::new(
                cfg.grad_shards,
                |_| AmpShard {
                    grads: vec![0.0; n],
                    sums: DiscSums::default(),
                },
                move || proto.clone(),
            ),
            grads: vec![0.0; n],
            normalizer: Normalizer::new(cfg.state_dim, cfg.normalizer_eps, cfg.normalizer_clip),
            norm: NormF32::default(),
            policy_idx: Vec::new(),
            expert_idx: Vec::new(),
            score_tapes: Vec::new(),
            scratch: Vec::new(),
            disc,
            cfg,
        }
    }

    /// The Adam state.
    pub fn optimizer(&self) -> &Adam {
        &self.adam
    }

    /// The Adam state, to restore from a checkpoint.
    pub fn optimizer_mut(&mut self) -> &mut Adam {
        &mut self.adam
    }

    /// The gradient of the last minibatch.
    pub fn last_gradient(&self) -> &[f32] {
        &self.grads
    }

    /// Gradient of the minibatch (`policy_idx` into `replay`, `expert_idx` into `expert`) into
    /// [`Amp::last_gradient`]; returns loss sums.
    pub fn minibatch_gradient(
        &mut self,
        replay: &ReplayBuffer,
        expert: &ExpertDataset,
        policy_idx: &[u32],
        expert_idx: &[u32],
    ) -> DiscSums {
        let d = self.cfg.state_dim;
        assert!(
            replay.state_dim() == d && expert.state_dim() == d,
            "amp: state sizes differ (config {d}, replay {}, expert {})",
            replay.state_dim(),
            expert.state_dim()
        );
        self.norm.load(&self.normalizer);
        let p = self.disc.params.values();
        let disc = &self.disc;
        let norm = &self.norm;
        let (tile, shards) = (self.cfg.tile, self.shards.len());
        let ls_p = self.cfg.lsgan_coef / policy_idx.len().max(1) as f32;
        let ls_e = self.cfg.lsgan_coef / expert_idx.len().max(1) as f32;
        let gp = self.cfg.gradient_penalty_coef / expert_idx.len().max(1) as f32;
        let n0 = disc.input_dim();
        self.shards.run(|i, shard, tape| {
            shard.grads.fill(0.0);
            shard.sums = DiscSums::default();
            for (idx, expert_side) in [(policy_idx, false), (expert_idx, true)] {
                let r = shard_range(idx.len(), shards, i);
                let mut lo = r.start;
                while lo < r.end {
                    let hi = (lo + tile).min(r.end);
                    let x = disc.input_mut(tape, hi - lo);
                    for (j, &k) in idx[lo..hi].iter().enumerate() {
                        let (s, s1) = if expert_side {
                            expert.get(k as usize)
                        } else {
                            replay.get(k as usize)
                        };
                        norm.pair(s, s1, &mut x[j * n0..(j + 1) * n0]);
                    }
                    if expert_side {
                        disc.expert_tile_grad(p, &mut shard.grads, tape, ls_e, gp, &mut shard.sums);
                    } else {
                        disc.policy_tile_grad(p, &mut shard.grads, tape, ls_p, &mut shard.sums);
                    }
                    lo = hi;
                }
            }
        });
        self.shards.reduce(|s| &s.grads, &mut self.grads);
        let mut sums = DiscSums::default();
        for s in self.shards.gather_sums(|s| &s.sums) {
            sums.add(&s);
        }
        sums
    }

    /// Splits the gradient shards over the ranks of `comm` (docs/cluster.md).
    pub fn set_comm(&mut self, comm: std::sync::Arc<dyn crate::dist::Comm>) {
        self.shards.set_comm(comm);
    }

    /// `steps` minibatch steps of `batch` policy and `batch` expert transitions each, at
    /// learning rate `lr` (AMP_for_hardware shares PPO's current rate).
    pub fn update(
        &mut self,
        replay: &ReplayBuffer,
        expert: &ExpertDataset,
        steps: usize,
        batch: usize,
        lr: f32,
        rng: &mut ChaCha8Rng,
    ) -> AmpStats {
        let d = self.cfg.state_dim;
        self.policy_idx.resize(batch, 0);
        self.expert_idx.resize(batch, 0);
        let mut st = AmpStats::default();
        for _ in 0..steps {
            replay.sample_indices(rng, &mut self.policy_idx);
            expert.sample_indices(rng, &mut self.expert_idx);
            let (pi, ei) = (
                std::mem::take(&mut self.policy_idx),
                std::mem::take(&mut self.expert_idx),
            );
            let sums = self.minibatch_gradient(replay, expert, &pi, &ei);
            self.adam
                .step(self.disc.params.values_mut(), &mut self.grads, lr);
            // Normalizer update with the raw states of this minibatch (s_t of each transition).
            self.scratch.clear();
            for &k in &pi {
                self.scratch.extend_from_slice(replay.get(k as usize).0);
            }
            self.normalizer.update(&self.scratch);
            self.scratch.clear();
            for &k in &ei {
                self.scratch.extend_from_slice(expert.get(k as usize).0);
            }
            self.normalizer.update(&self.scratch);
            debug_assert_eq!(self.scratch.len(), batch * d);
            self.policy_idx = pi;
            self.expert_idx = ei;
            let b = batch as f64;
            st.expert_loss += sums.expert_loss / b;
            st.policy_loss += sums.policy_loss / b;
            st.grad_penalty += sums.grad_sq / b;
            st.expert_d += sums.expert_d / b;
            st.policy_d += sums.policy_d / b;
            st.steps += 1;
        }
        let k = st.steps.max(1) as f64;
        st.expert_loss /= k;
        st.policy_loss /= k;
        st.grad_penalty /= k;
        st.expert_d /= k;
        st.policy_d /= k;
        st
    }

    /// Discriminator scores of transitions `states`, `next_states` (`[n, state_dim]` each, raw)
    /// into `scores` `[n]`. Parallel over tiles.
    pub fn scores(&mut self, states: &[f32], next_states: &[f32], scores: &mut [f32]) {
        let d = self.cfg.state_dim;
        let n = scores.len();
        assert!(
            states.len() == n * d && next_states.len() == n * d,
            "amp scores: inputs are not [{n} x {d}]"
        );
        self.norm.load(&self.normalizer);
        let tile = self.cfg.tile;
        while self.score_tapes.len() < rayon::current_num_threads() {
            self.score_tapes.push(Mutex::new(self.disc.tape(tile)));
        }
        let (disc, norm, tapes) = (&self.disc, &self.norm, &self.score_tapes);
        let p = disc.params.values();
        let n0 = disc.input_dim();
        scores
            .par_chunks_mut(tile)
            .enumerate()
            .for_each(|(t, out)| {
                let w = rayon::current_thread_index().unwrap_or(0) % tapes.len();
                let mut tape = tapes[w].lock().unwrap_or_else(|e| e.into_inner());
                let x = disc.input_mut(&mut tape, out.len());
                for j in 0..out.len() {
                    let i = t * tile + j;
                    norm.pair(
                        &states[i * d..(i + 1) * d],
                        &next_states[i * d..(i + 1) * d],
                        &mut x[j * n0..(j + 1) * n0],
                    );
                }
                disc.forward(p, &mut tape);
                out.copy_from_slice(disc.scores(&tape));
            });
    }

    /// Style rewards max(0, 1 - 0.25 (D - 1)^2) of transitions into `rewards` `[n]`.
    pub fn style_rewards(&mut self, states: &[f32], next_states: &[f32], rewards: &mut [f32]) {
        self.scores(states, next_states, rewards);
        for r in rewards.iter_mut() {
            *r = style_reward(*r);
        }
    }
}
