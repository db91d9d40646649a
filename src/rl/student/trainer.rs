//! Supervised student update on DAgger data (the paper's deploy training; Lee et al. 2020):
//!
//! ```text
//! L = c_im MSE(a_student, a_teacher) + c_rec MSE(l_student, [l_e, l_p])     (means over elements)
//! for epoch: shuffle env sequences; for each minibatch of sequences:
//!     BPTT through the segment (from the stored LSTM state, resets masked, optional truncation)
//!     clip the gradient norm; Adam step
//! ```
//!
//! Execution as PPO's: fixed shards of sequences, tiles of `tile_sequences` sequences, in-order
//! reduction, no allocation per minibatch.

use rand::seq::SliceRandom;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::config::StudentConfig;
use super::dagger::DaggerStorage;
use super::policy::{StudentPolicy, StudentTape};
use crate::nn::clip::clip_grad_norm;
use crate::nn::shards::{FlatSums, shard_range};
use crate::nn::{Adam, Shards};

/// Averages over the minibatches of an update.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct StudentStats {
    /// Mean imitation MSE.
    pub imitation_loss: f64,
    /// Mean reconstruction MSE.
    pub reconstruction_loss: f64,
    /// Mean gradient norm before clipping.
    pub grad_norm: f64,
    /// Minibatch steps.
    pub steps: usize,
}

/// Loss sums of a minibatch (squared errors, not yet averaged).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StudentSums {
    /// Sum of squared action errors.
    pub imitation: f64,
    /// Sum of squared latent errors.
    pub reconstruction: f64,
}

impl FlatSums for StudentSums {
    const LEN: usize = 2;
    fn write(&self, out: &mut Vec<f64>) {
        out.extend([self.imitation, self.reconstruction]);
    }
    fn read(v: &[f64]) -> Self {
        StudentSums {
            imitation: v[0],
            reconstruction: v[1],
        }
    }
}

#[derive(Clone, Debug)]
struct Shard {
    grads: Vec<f32>,
    sums: StudentSums,
}

/// Gathered tile (column t*b + j) and the network tape.
#[derive(Clone, Debug)]
struct Worker {
    tape: StudentTape,
    layers: usize,
    hidden: usize,
    obs: Vec<f32>,
    actions: Vec<f32>,
    latents: Vec<f32>,
    mask: Vec<f32>,
    h0: Vec<f32>,
    c0: Vec<f32>,
}

impl Worker {
    fn new(p: &StudentPolicy, sequences: usize, steps: usize) -> Self {
        let n = sequences * steps;
        let (layers, hidden) = (p.memory.num_layers(), p.memory.hidden());
        Self {
            tape: p.tape(sequences, steps),
            layers,
            hidden,
            obs: vec![0.0; p.obs_dim() * n],
            actions: vec![0.0; p.act_dim() * n],
            latents: vec![0.0; p.config().latent_dim * n],
            mask: vec![1.0; n],
            h0: vec![0.0; layers * hidden * sequences],
            c0: vec![0.0; layers * hidden * sequences],
        }
    }

    /// Copies the sequences `envs` of `d` into the tile buffers.
    fn gather(&mut self, d: &DaggerStorage, envs: &[u32]) {
        let (t_n, e_n, b) = (d.steps(), d.envs(), envs.len());
        let (od, ad, ld) = (d.obs_dim(), d.act_dim(), d.latent_dim());
        for t in 0..t_n {
            for (j, &e) in envs.iter().enumerate() {
                let (col, src) = (t * b + j, t * e_n + e as usize);
                self.obs[col * od..(col + 1) * od]
                    .copy_from_slice(&d.obs[src * od..(src + 1) * od]);
                self.actions[col * ad..(col + 1) * ad]
                    .copy_from_slice(&d.teacher_actions[src * ad..(src + 1) * ad]);
                self.latents[col * ld..(col + 1) * ld]
                    .copy_from_slice(&d.teacher_latents[src * ld..(src + 1) * ld]);
                // The state is reset before step t when the episode ended at t - 1.
                self.mask[col] = if t == 0 {
                    1.0
                } else {
                    1.0 - d.dones[src - e_n]
                };
            }
        }
        // States: per env [layers * H] -> tile [layers x H x b].
        let (h, sd) = (self.hidden, d.state_dim());
        for (j, &e) in envs.iter().enumerate() {
            for k in 0..self.layers {
                let src = e as usize * sd + k * h;
                let dst = k * h * b + j * h;
                self.h0[dst..dst + h].copy_from_slice(&d.h0[src..src + h]);
                self.c0[dst..dst + h].copy_from_slice(&d.c0[src..src + h]);
            }
        }
    }
}

/// Student, optimizer and shards.
pub struct StudentTrainer {
    /// The student.
    pub policy: StudentPolicy,
    /// Configuration.
    pub cfg: StudentConfig,
    adam: Adam,
    shards: Shards<Shard, Worker>,
    grads: Vec<f32>,
    perm: Vec<u32>,
    steps: usize,
}

impl StudentTrainer {
    /// Trainer for `policy` on segments of `steps` steps.
    pub fn new(policy: StudentPolicy, steps: usize) -> Self {
        let cfg = policy.config().clone();
        let n = policy.params.len();
        let proto = Worker::new(&policy, cfg.tile_sequences, steps);
        Self {
            adam: Adam::new(&policy.params, cfg.adam.clone()),
            shards: Shards::new(
                cfg.grad_shards,
                |_| Shard {
                    grads: vec![0.0; n],
                    sums: StudentSums::default(),
                },
                move || proto.clone(),
            ),
            grads: vec![0.0; n],
            perm: Vec::new(),
            policy,
            cfg,
            steps,
        }
    }

    /// The gradient of the last minibatch.
    pub fn last_gradient(&self) -> &[f32] {
        &self.grads
    }

    /// The Adam state.
    pub fn optimizer(&self) -> &Adam {
        &self.adam
    }

    /// The Adam state, to restore it on resume.
    pub fn optimizer_mut(&mut self) -> &mut Adam {
        &mut self.adam
    }

    /// Gradient of the loss over the env sequences `envs` of `data` into
    /// [`StudentTrainer::last_gradient`]; returns the squared-error sums.
    pub fn minibatch_gradient(&mut self, data: &DaggerStorage, envs: &[u32]) -> StudentSums {
        let pol = &self.policy;
        assert!(
            data.steps() == self.steps
                && data.obs_dim() == pol.obs_dim()
                && data.act_dim() == pol.act_dim()
                && data.latent_dim() == self.cfg.latent_dim
                && data.state_dim() == pol.state_dim(),
            "student: DAgger data shapes do not match the student"
        );
        let p = pol.params.values();
        let (t_n, tile, shards) = (self.steps, self.cfg.tile_sequences, self.shards.len());
        let (ad, ld) = (pol.act_dim(), self.cfg.latent_dim);
        let elems = (envs.len() * t_n) as f32;
        let (s_im, s_rec) = (
            2.0 * self.cfg.imitation_coef / (elems * ad as f32),
            2.0 * self.cfg.reconstruction_coef / (elems * ld as f32),
        );
        let trunc = (self.cfg.bptt_truncation > 0).then_some(self.cfg.bptt_truncation);
        let od = pol.obs_dim();
        self.shards.run(|i, shard, w| {
            shard.grads.fill(0.0);
            shard.sums = StudentSums::default();
            let r = shard_range(envs.len(), shards, i);
            let mut lo = r.start;
            while lo < r.end {
                let hi = (lo + tile).min(r.end);
                let b = hi - lo;
                let n = b * t_n;
                w.gather(data, &envs[lo..hi]);
                let sl = pol.memory.state_len(b);
                pol.forward(
                    p,
                    &w.obs[..od * n],
                    t_n,
                    &w.h0[..sl],
                    &w.c0[..sl],
                    Some(&w.mask[..n]),
                    &mut w.tape,
                );
                {
                    let (a, da) = w.tape.low.output_and_grad_mut();
                    for ((d, &x), &y) in da.iter_mut().zip(a).zip(&w.actions[..ad * n]) {
                        let e = x - y;
                        shard.sums.imitation += (e * e) as f64;
                        *d = s_im * e;
                    }
                    let (l, dl) = w.tape.latent.output_and_grad_mut();
                    for ((d, &x), &y) in dl.iter_mut().zip(l).zip(&w.latents[..ld * n]) {
                        let e = x - y;
                        shard.sums.reconstruction += (e * e) as f64;
                        *d = s_rec * e;
                    }
                }
                pol.backward(
                    p,
                    &mut shard.grads,
                    &w.obs[..od * n],
                    Some(&w.mask[..n]),
                    trunc,
                    &mut w.tape,
                );
                lo = hi;
            }
        });
        self.shards.reduce(|s| &s.grads, &mut self.grads);
        let mut sums = StudentSums::default();
        for s in self.shards.gather_sums(|s| &s.sums) {
            sums.imitation += s.imitation;
            sums.reconstruction += s.reconstruction;
        }
        sums
    }

    /// Splits the gradient shards over the ranks of `comm` (docs/cluster.md).
    pub fn set_comm(&mut self, comm: std::sync::Arc<dyn crate::dist::Comm>) {
        self.shards.set_comm(comm);
    }

    /// One update: epochs x minibatches of env sequences.
    pub fn update(&mut self, data: &DaggerStorage, rng: &mut ChaCha8Rng) -> StudentStats {
        let e = data.envs();
        let mb = e / self.cfg.num_mini_batches.max(1);
        assert!(
            mb > 0,
            "student: {e} sequences for {} minibatches",
            self.cfg.num_mini_batches
        );
        if self.perm.len() != e {
            self.perm = (0..e as u32).collect();
        }
        let mut st = StudentStats::default();
        for _ in 0..self.cfg.num_learning_epochs {
            self.perm.shuffle(rng);
            for m in 0..self.cfg.num_mini_batches {
                let idx = std::mem::take(&mut self.perm);
                let sums = self.minibatch_gradient(data, &idx[m * mb..(m + 1) * mb]);
                self.perm = idx;
                let norm = if self.cfg.max_grad_norm > 0.0 {
                    clip_grad_norm(&mut self.grads, self.cfg.max_grad_norm)
                } else {
                    crate::nn::clip::sum_of_squares(&self.grads).sqrt() as f32
                };
                self.adam.step(
                    self.policy.params.values_mut(),
                    &mut self.grads,
                    self.cfg.learning_rate,
                );
                let elems = (mb * data.steps()) as f64;
                st.imitation_loss += sums.imitation / (elems * data.act_dim() as f64);
                st.reconstruction_loss += sums.reconstruction / (elems * data.latent_dim() as f64);
                st.grad_norm += norm as f64;
                st.steps += 1;
            }
        }
        let k = st.steps.max(1) as f64;
        st.imitation_loss /= k;
        st.reconstruction_loss /= k;
        st.grad_norm /= k;
        st
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::gradcheck::{assert_grads_match, reference_lstm, reference_mlp};
    use crate::nn::init::uniform;
    use crate::rl::student::policy::tiny_student_config;
    use rand::SeedableRng;

    fn small_cfg() -> StudentConfig {
        StudentConfig {
            grad_shards: 2,
            tile_sequences: 2,
            reconstruction_coef: 0.7,
            ..tiny_student_config()
        }
    }

    // Gradient check of the whole student loss (LSTM with a reset inside a sequence and a
    // stored initial state, g_m, low-level net, imitation + reconstruction) against central
    // differences of the f64 graph built from `reference_lstm` and `reference_mlp`.
    #[test]
    fn student_loss_gradient_matches_finite_differences() {
        let cfg = small_cfg();
        let (od, ad, steps, envs) = (5, 2, 4, 3);
        let policy = StudentPolicy::new(&cfg, od, ad);
        let mut data = DaggerStorage::new(steps, envs, od, ad, cfg.latent_dim, policy.state_dim());
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        uniform(&mut rng, &mut data.obs, 1.0);
        uniform(&mut rng, &mut data.teacher_actions, 0.8);
        uniform(&mut rng, &mut data.teacher_latents, 0.8);
        uniform(&mut rng, &mut data.h0, 0.5);
        uniform(&mut rng, &mut data.c0, 0.5);
        data.dones[envs + 1] = 1.0; // env 1 resets before step 2
        data.mark_full();
        let mut tr = StudentTrainer::new(policy.clone(), steps);
        let idx = [2u32, 0, 1];
        tr.minibatch_gradient(&data, &idx);
        let grads = tr.last_gradient().to_vec();

        let hd = cfg.memory_hidden;
        let b = idx.len();
        let n = b * steps;
        // Tile-ordered inputs (column t*b + j), as the trainer gathers them.
        let col = |t: usize, j: usize| t * envs + idx[j] as usize;
        let x: Vec<f64> = (0..steps)
            .flat_map(|t| (0..b).flat_map(move |j| (0..3).map(move |k| (t, j, k))))
            .map(|(t, j, k)| data.obs[col(t, j) * od + k] as f64)
            .collect();
        let mut h0 = vec![0f64; policy.memory.state_len(b)];
        let mut c0 = h0.clone();
        for (j, &e) in idx.iter().enumerate() {
            for k in 0..cfg.memory_layers {
                for u in 0..hd {
                    h0[k * hd * b + j * hd + u] = data.h0[e as usize * 2 * hd + k * hd + u] as f64;
                    c0[k * hd * b + j * hd + u] = data.c0[e as usize * 2 * hd + k * hd + u] as f64;
                }
            }
        }
        let mask: Vec<f32> = (0..steps)
            .flat_map(|t| (0..b).map(move |j| (t, j)))
            .map(|(t, j)| {
                if t == 0 {
                    1.0
                } else {
                    1.0 - data.dones[col(t - 1, j)]
                }
            })
            .collect();
        let loss = |p: &[f64]| -> f64 {
            let m = reference_lstm(&policy.memory, p, &x, steps, b, &h0, &c0, &mask, None).top;
            let lat = reference_mlp(&policy.latent, p, &m, n);
            let mut li = Vec::new();
            for t in 0..steps {
                for j in 0..b {
                    let c = t * b + j;
                    li.extend_from_slice(&lat[c * 3..c * 3 + 3]);
                    li.extend((0..4).map(|k| data.obs[col(t, j) * od + k] as f64));
                }
            }
            let a = reference_mlp(&policy.low_level, p, &li, n);
            let (mut im, mut rec) = (0.0, 0.0);
            for t in 0..steps {
                for j in 0..b {
                    let c = t * b + j;
                    for k in 0..ad {
                        im += (a[c * ad + k] - data.teacher_actions[col(t, j) * ad + k] as f64)
                            .powi(2);
                    }
                    for k in 0..3 {
                        rec += (lat[c * 3 + k] - data.teacher_latents[col(t, j) * 3 + k] as f64)
                            .powi(2);
                    }
                }
            }
            im / (n * ad) as f64 + 0.7 * rec / (n * 3) as f64
        };
        let p64: Vec<f64> = policy.params.values().iter().map(|&v| v as f64).collect();
        assert_grads_match("student loss", &grads, &p64, loss, None);
    }

    #[test]
    fn low_level_copies_from_the_teacher() {
        use crate::rl::{ActorCritic, ActorCriticConfig};
        let teacher = ActorCritic::new(&ActorCriticConfig::stage2(), 292, None, 18);
        let mut s = StudentPolicy::new(&StudentConfig::default(), 63, 18);
        s.init_low_level_from(&teacher);
        let t = teacher.params.find("actor.2.weight").unwrap();
        let u = s.params.find("actor.2.weight").unwrap();
        assert_eq!(teacher.params.get(t.id), s.params.get(u.id));
    }
}
