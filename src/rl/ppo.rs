//! Proximal policy optimization, rsl_rl's update:
//!
//! ```text
//! for epoch in 1..=E:                       (E = num_learning_epochs)
//!     shuffle the rollout; split into M minibatches
//!     for each minibatch:
//!         forward actor + critic, loss and its gradient (ppo_loss), KL(old || new)
//!         adaptive schedule: lr from the minibatch KL
//!         clip the global gradient norm; one Adam step on actor, critic and log-std
//! ```
//!
//! Execution: a minibatch is split into `grad_shards` shards run by rayon workers; each shard
//! gathers tiles of `tile` samples, runs forward, loss and backward on them with
//! single-threaded GEMMs while the tile is in cache, and accumulates into its own gradient
//! buffer. Shard gradients are summed in order, so an update is bitwise identical for any
//! thread count. Nothing is allocated per minibatch.

use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::actor_critic::{AcTape, ActorCritic};
use super::config::{LrSchedule, PpoConfig};
use super::ppo_loss::{LossCoefs, LossSums, TileData, tile_loss};
use super::storage::RolloutStorage;
use crate::nn::clip::clip_grad_norm;
use crate::nn::shards::shard_range;
use crate::nn::{Adam, DiagGaussian, Shards};

/// Averages over the minibatches of one update. Serialized, these are the update's columns of
/// `metrics.csv`, in order.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct UpdateStats {
    /// Mean value loss.
    pub value_loss: f64,
    /// Mean surrogate loss.
    pub surrogate_loss: f64,
    /// Entropy of the policy (after the update).
    pub entropy: f64,
    /// Mean KL(old || new) measured before each step.
    pub kl: f64,
    /// Fraction of samples whose ratio was clipped.
    pub clip_fraction: f64,
    /// Mean global gradient norm before clipping.
    pub grad_norm: f64,
    /// Learning rate after the update.
    #[serde(serialize_with = "widened")]
    pub learning_rate: f32,
    /// Minibatch steps taken.
    #[serde(skip)]
    pub steps: usize,
}

/// An f32 written as the f64 it widens to, like the other float columns.
fn widened<S: serde::Serializer>(value: &f32, s: S) -> Result<S::Ok, S::Error> {
    s.serialize_f64(f64::from(*value))
}

/// One shard's accumulators.
#[derive(Clone, Debug)]
struct PpoShard {
    grads: Vec<f32>,
    sums: LossSums,
}

/// A worker thread's scratch: the network tape and the gathered tile.
#[derive(Clone, Debug)]
struct PpoWorker {
    tape: AcTape,
    obs: Vec<f32>,
    critic_obs: Vec<f32>,
    actions: Vec<f32>,
    mu_old: Vec<f32>,
    log_std_old: Vec<f32>,
    log_prob_old: Vec<f32>,
    advantages: Vec<f32>,
    values_old: Vec<f32>,
    returns: Vec<f32>,
}

impl PpoWorker {
    fn new(ac: &ActorCritic, tile: usize) -> Self {
        let a = ac.act_dim();
        Self {
            tape: ac.tape(tile),
            obs: vec![0.0; ac.obs_dim() * tile],
            critic_obs: vec![0.0; ac.critic_obs_dim().unwrap_or(0) * tile],
            actions: vec![0.0; a * tile],
            mu_old: vec![0.0; a * tile],
            log_std_old: vec![0.0; a * tile],
            log_prob_old: vec![0.0; tile],
            advantages: vec![0.0; tile],
            values_old: vec![0.0; tile],
            returns: vec![0.0; tile],
        }
    }

    /// Copies the rollout records `idx` into the tile buffers (column j = sample idx[j]).
    fn gather(&mut self, s: &RolloutStorage, idx: &[u32]) {
        let gather_rows = |dst: &mut [f32], src: &[f32], dim: usize| {
            for (j, &i) in idx.iter().enumerate() {
                let i = i as usize;
                dst[j * dim..(j + 1) * dim].copy_from_slice(&src[i * dim..(i + 1) * dim]);
            }
        };
        gather_rows(&mut self.obs, &s.obs, s.obs_dim());
        if let Some(d) = s.critic_obs_dim() {
            gather_rows(&mut self.critic_obs, &s.critic_obs, d);
        }
        let a = s.act_dim();
        gather_rows(&mut self.actions, &s.actions, a);
        gather_rows(&mut self.mu_old, &s.mu, a);
        gather_rows(&mut self.log_std_old, &s.log_std, a);
        gather_rows(&mut self.log_prob_old, &s.log_probs, 1);
        gather_rows(&mut self.advantages, &s.advantages, 1);
        gather_rows(&mut self.values_old, &s.values, 1);
        gather_rows(&mut self.returns, &s.returns, 1);
    }
}

/// PPO state: configuration, learning rate, Adam, gradient shards.
pub struct Ppo {
    /// Hyperparameters.
    pub cfg: PpoConfig,
    /// Current learning rate (adapted by the KL schedule).
    pub learning_rate: f32,
    adam: Adam,
    shards: Shards<PpoShard, PpoWorker>,
    grads: Vec<f32>,
    perm: Vec<u32>,
    inv_var: Vec<f32>,
}

impl Ppo {
    /// PPO for the networks of `ac`.
    pub fn new(cfg: PpoConfig, ac: &ActorCritic) -> Self {
        assert!(
            cfg.tile > 0 && cfg.grad_shards > 0 && cfg.num_mini_batches > 0,
            "ppo: tile, grad_shards and num_mini_batches must be positive"
        );
        let n = ac.params.len();
        let proto = PpoWorker::new(ac, cfg.tile);
        Self {
            learning_rate: cfg.learning_rate,
            adam: Adam::new(&ac.params, cfg.adam.clone()),
            shards: Shards::new(
                cfg.grad_shards,
                |_| PpoShard {
                    grads: vec![0.0; n],
                    sums: LossSums::default(),
                },
                move || proto.clone(),
            ),
            grads: vec![0.0; n],
            perm: Vec::new(),
            inv_var: vec![0.0; ac.act_dim()],
            cfg,
        }
    }

    /// The Adam state (for checkpoints).
    pub fn optimizer(&self) -> &Adam {
        &self.adam
    }

    /// The Adam state, mutable (for restoring checkpoints).
    pub fn optimizer_mut(&mut self) -> &mut Adam {
        &mut self.adam
    }

    /// The gradient of the last minibatch (after clipping), laid out like `ac.params`.
    pub fn last_gradient(&self) -> &[f32] {
        &self.grads
    }

    /// Gradient of the PPO loss over the samples `idx` of `storage` into
    /// [`Ppo::last_gradient`] (not clipped); returns the loss sums.
    pub fn minibatch_gradient(
        &mut self,
        ac: &ActorCritic,
        storage: &RolloutStorage,
        idx: &[u32],
    ) -> LossSums {
        assert_eq!(
            storage.obs_dim(),
            ac.obs_dim(),
            "ppo: storage and network observation sizes differ"
        );
        assert_eq!(
            storage.act_dim(),
            ac.act_dim(),
            "ppo: storage and network action sizes differ"
        );
        assert_eq!(
            storage.critic_obs_dim(),
            ac.critic_obs_dim(),
            "ppo: critic observation sizes differ"
        );
        let p = ac.params.values();
        let log_std = ac.head.log_std(p);
        for (iv, &s) in self.inv_var.iter_mut().zip(log_std) {
            *iv = (-2.0 * s).exp();
        }
        let coefs = LossCoefs {
            clip: self.cfg.clip_param,
            value_coef: self.cfg.value_loss_coef,
            clipped_value: self.cfg.use_clipped_value_loss,
            inv_batch: 1.0 / idx.len() as f32,
        };
        let (tile, n_shards) = (self.cfg.tile, self.shards.len());
        let inv_var = &self.inv_var;
        let ls_range = ac.head.log_std.range();
        let a = ac.act_dim();
        let has_critic_obs = ac.critic_obs_dim().is_some();
        self.shards.run(|i, shard, w| {
            shard.grads.fill(0.0);
            shard.sums = LossSums::default();
            let r = shard_range(idx.len(), n_shards, i);
            let mut lo = r.start;
            while lo < r.end {
                let hi = (lo + tile).min(r.end);
                let b = hi - lo;
                w.gather(storage, &idx[lo..hi]);
                let co = has_critic_obs.then_some(&w.critic_obs[..]);
                ac.forward(p, &w.obs, co, b, &mut w.tape);
                let out = ac.outputs(&mut w.tape);
                let data = TileData {
                    actions: &w.actions[..a * b],
                    log_prob_old: &w.log_prob_old[..b],
                    advantages: &w.advantages[..b],
                    values_old: &w.values_old[..b],
                    returns: &w.returns[..b],
                    mu_old: &w.mu_old[..a * b],
                    log_std_old: &w.log_std_old[..a * b],
                };
                tile_loss(
                    coefs,
                    log_std,
                    inv_var,
                    data,
                    out.mu,
                    out.value,
                    out.dmu,
                    out.dvalue,
                    &mut shard.grads[ls_range.clone()],
                    &mut shard.sums,
                );
                ac.backward(p, &mut shard.grads, &w.obs, co, b, &mut w.tape);
                lo = hi;
            }
        });
        self.shards.reduce(|s| &s.grads, &mut self.grads);
        // Entropy bonus: d(-c_e mean H)/d log_std_k = -c_e.
        for g in &mut self.grads[ls_range] {
            *g -= self.cfg.entropy_coef;
        }
        let mut sums = LossSums::default();
        for s in self.shards.gather_sums(|s| &s.sums) {
            sums.add(&s);
        }
        sums
    }

    /// Splits the gradient shards over the ranks of `comm` (docs/cluster.md).
    pub fn set_comm(&mut self, comm: std::sync::Arc<dyn crate::dist::Comm>) {
        self.shards.set_comm(comm);
    }

    /// One PPO update (epochs x minibatches) on a rollout whose returns are computed.
    pub fn update(
        &mut self,
        ac: &mut ActorCritic,
        storage: &RolloutStorage,
        rng: &mut ChaCha8Rng,
    ) -> UpdateStats {
        let n = storage.len();
        let mb = n / self.cfg.num_mini_batches;
        assert!(
            mb > 0,
            "ppo: rollout of {n} samples for {} minibatches",
            self.cfg.num_mini_batches
        );
        if self.perm.len() != n {
            self.perm = (0..n as u32).collect();
        }
        let mut st = UpdateStats::default();
        for _ in 0..self.cfg.num_learning_epochs {
            self.perm.shuffle(rng);
            for m in 0..self.cfg.num_mini_batches {
                let idx = std::mem::take(&mut self.perm);
                let sums = self.minibatch_gradient(ac, storage, &idx[m * mb..(m + 1) * mb]);
                self.perm = idx;
                let kl = sums.kl / mb as f64;
                if self.cfg.schedule == LrSchedule::Adaptive {
                    let target = self.cfg.desired_kl as f64;
                    if kl > 2.0 * target {
                        self.learning_rate =
                            (self.learning_rate / self.cfg.lr_factor).max(self.cfg.lr_min);
                    } else if kl < target / 2.0 && kl > 0.0 {
                        self.learning_rate =
                            (self.learning_rate * self.cfg.lr_factor).min(self.cfg.lr_max);
                    }
                }
                let norm = clip_grad_norm(&mut self.grads, self.cfg.max_grad_norm);
                self.adam
                    .step(ac.params.values_mut(), &mut self.grads, self.learning_rate);
                raise_log_std(ac, self.cfg.min_action_std);
                st.value_loss += sums.value / mb as f64;
                st.surrogate_loss += sums.surrogate / mb as f64;
                st.kl += kl;
                st.clip_fraction += sums.clipped / mb as f64;
                st.grad_norm += norm as f64;
                st.steps += 1;
            }
        }
        let k = st.steps.max(1) as f64;
        st.value_loss /= k;
        st.surrogate_loss /= k;
        st.kl /= k;
        st.clip_fraction /= k;
        st.grad_norm /= k;
        st.entropy = DiagGaussian::entropy(ac.head.log_std(ac.params.values())) as f64;
        st.learning_rate = self.learning_rate;
        st
    }
}

/// Raises every log_std of `ac` below ln(`min_std`) to it (`min_std` 0: no floor).
fn raise_log_std(ac: &mut ActorCritic, min_std: f32) {
    if min_std <= 0.0 {
        return;
    }
    let floor = min_std.ln();
    let range = ac.head.log_std.range();
    for v in &mut ac.params.values_mut()[range] {
        *v = v.max(floor);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::gradcheck::{assert_grads_match, reference_mlp};
    use crate::nn::init::uniform;
    use crate::rl::config::ActorCriticConfig;
    use rand::SeedableRng;

    fn random_rollout(ac: &ActorCritic, steps: usize, envs: usize, seed: u64) -> RolloutStorage {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let (od, ad) = (ac.obs_dim(), ac.act_dim());
        let mut s = RolloutStorage::new(steps, envs, od, None, ad);
        uniform(&mut rng, &mut s.obs, 1.5);
        uniform(&mut rng, &mut s.actions, 1.5);
        uniform(&mut rng, &mut s.mu, 0.5);
        uniform(&mut rng, &mut s.log_std, 0.3);
        uniform(&mut rng, &mut s.log_probs, 3.0);
        for v in &mut s.log_probs {
            *v -= 2.0 * ad as f32;
        }
        uniform(&mut rng, &mut s.values, 1.0);
        uniform(&mut rng, &mut s.advantages, 1.0);
        uniform(&mut rng, &mut s.returns, 1.0);
        s.mark_full();
        s
    }

    // Gradient check of the whole PPO loss (clipped surrogate, clipped value loss, entropy)
    // through the stacked actor-critic: reference = the rsl_rl loss written in f64 on top of
    // `reference_mlp` forwards, central differences over every parameter. Old log-probs are
    // spread so that some ratios are clipped and some are not.
    #[test]
    fn ppo_loss_gradient_matches_finite_differences() {
        let cfg = ActorCriticConfig {
            actor_hidden: vec![6, 5],
            critic_hidden: vec![7],
            init_noise_std: 0.8,
            seed: 11,
            ..Default::default()
        };
        let ac = ActorCritic::new(&cfg, 4, None, 2);
        let mut s = random_rollout(&ac, 3, 5, 12);
        // Old log-probs near the current ones (ratio within about exp(+-0.4)).
        let (mut mu, mut v) = (vec![0f32; 15 * 2], vec![0f32; 15]);
        ac.evaluate(
            &s.obs,
            None,
            &mut crate::rl::ActWorkspace::default(),
            &mut mu,
            &mut v,
        );
        let mut noise = vec![0f32; 15];
        uniform(&mut ChaCha8Rng::seed_from_u64(13), &mut noise, 0.4);
        for i in 0..15 {
            let lp = DiagGaussian::log_prob(
                &mu[i * 2..i * 2 + 2],
                ac.head.log_std(ac.params.values()),
                &s.actions[i * 2..i * 2 + 2],
            );
            s.log_probs[i] = lp + noise[i];
        }
        let pcfg = PpoConfig {
            tile: 4,
            grad_shards: 3,
            ..Default::default()
        };
        let mut ppo = Ppo::new(pcfg.clone(), &ac);
        let idx: Vec<u32> = vec![3, 0, 14, 7, 9, 1, 12, 5, 8, 2, 11];
        let sums = ppo.minibatch_gradient(&ac, &s, &idx);
        assert!(
            sums.clipped > 0.0 && sums.clipped < idx.len() as f64,
            "test data should mix clipped and unclipped ratios: {sums:?}"
        );
        let grads = ppo.last_gradient().to_vec();
        let (actor, critic) = ac.mlps_for_tests();
        let (od, ad) = (4usize, 2usize);
        let b = idx.len();
        let x: Vec<f64> = idx
            .iter()
            .flat_map(|&i| {
                s.obs[i as usize * od..(i as usize + 1) * od]
                    .iter()
                    .map(|&v| v as f64)
            })
            .collect::<Vec<_>>();
        let ls_off = ac.head.log_std.offset();
        let loss = |p: &[f64]| -> f64 {
            let mu = reference_mlp(actor, p, &x, b);
            let v = reference_mlp(critic, p, &x, b);
            let ls = &p[ls_off..ls_off + ad];
            let (eps, mut surr, mut vl) = (pcfg.clip_param as f64, 0.0, 0.0);
            for (j, &i) in idx.iter().enumerate() {
                let i = i as usize;
                let mut lp = 0.0;
                for k in 0..ad {
                    let z = (s.actions[i * ad + k] as f64 - mu[j * ad + k]) / ls[k].exp();
                    lp += -0.5 * z * z - ls[k] - 0.5 * (2.0 * std::f64::consts::PI).ln();
                }
                let ratio = (lp - s.log_probs[i] as f64).exp();
                let adv = s.advantages[i] as f64;
                surr += (-adv * ratio).max(-adv * ratio.clamp(1.0 - eps, 1.0 + eps));
                let (vv, vo, r) = (v[j], s.values[i] as f64, s.returns[i] as f64);
                let vc = vo + (vv - vo).clamp(-eps, eps);
                vl += ((vv - r).powi(2)).max((vc - r).powi(2));
            }
            let ent: f64 = ls
                .iter()
                .map(|l| l + 0.5 + 0.5 * (2.0 * std::f64::consts::PI).ln())
                .sum();
            surr / b as f64 + pcfg.value_loss_coef as f64 * vl / b as f64
                - pcfg.entropy_coef as f64 * ent
        };
        let p64: Vec<f64> = ac.params.values().iter().map(|&v| v as f64).collect();
        assert_grads_match("ppo loss", &grads, &p64, loss, None);
    }

    #[test]
    fn update_is_bitwise_identical_across_thread_counts() {
        let run = |threads: usize| -> Vec<f32> {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let mut ac = ActorCritic::new(
                    &ActorCriticConfig {
                        seed: 2,
                        ..Default::default()
                    },
                    10,
                    None,
                    3,
                );
                let s = random_rollout(&ac, 8, 64, 3);
                let mut ppo = Ppo::new(
                    PpoConfig {
                        tile: 16,
                        grad_shards: 5,
                        ..Default::default()
                    },
                    &ac,
                );
                let mut rng = ChaCha8Rng::seed_from_u64(4);
                let st = ppo.update(&mut ac, &s, &mut rng);
                assert_eq!(st.steps, 20);
                ac.params.values().to_vec()
            })
        };
        let one = run(1);
        assert!(
            one.iter()
                .zip(run(3))
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
    }

    #[test]
    fn the_action_std_floor_holds_after_an_update() {
        let mut ac = ActorCritic::new(&ActorCriticConfig::default(), 10, None, 3);
        let range = ac.head.log_std.range();
        // One std far below the floor, one above it.
        ac.params.values_mut()[range.clone()].copy_from_slice(&[
            0.05f32.ln(),
            0.8f32.ln(),
            0.3f32.ln(),
        ]);
        let s = random_rollout(&ac, 4, 16, 5);
        let mut ppo = Ppo::new(
            PpoConfig {
                min_action_std: 0.3,
                ..Default::default()
            },
            &ac,
        );
        ppo.update(&mut ac, &s, &mut ChaCha8Rng::seed_from_u64(6));
        let std: Vec<f32> = ac.params.values()[range].iter().map(|l| l.exp()).collect();
        assert!(std.iter().all(|&v| v >= 0.3 * (1.0 - 1e-6)), "{std:?}");
        assert!(
            std[1] > 0.5,
            "a std above the floor is left to the optimizer: {std:?}"
        );
    }
}
