//! The paper's student (deployment) policy:
//!
//! ```text
//! m_t = LSTM(o_t^p, h_{t-1}, c_{t-1})         memory encoder, 3 x 256
//! l_t = g_m(m_t)                               MLP [256, 128] -> 24 (student latent)
//! a_t = low_level([l_t, o_t^p, command_t])     the teacher's low-level net (initialized from it)
//! ```
//!
//! Parameter names: `memory.weight_ih_l{k}` ... (an `nn.LSTM` named `memory`),
//! `latent.{2k}.*` (g_m), `actor.{2k}.*` (the low-level net, named as in the teacher so its
//! tensors copy over by name).
//!
//! Shapes: a training tile is b env sequences of T steps, column-major with column
//! `t * b + j`: observations `[obs_dim x T b]`, actions `[act x T b]`, latents
//! `[latent x T b]`; LSTM states `[layers x H x b]`.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::config::StudentConfig;
use crate::nn::gemm::{cm, cm_mut};
use crate::nn::{Lstm, LstmTape, Mlp, MlpTape, ParamStore};
use crate::rl::actor_critic::ActorCritic;

/// Student networks over one parameter store.
#[derive(Clone, Debug)]
pub struct StudentPolicy {
    /// All parameters.
    pub params: ParamStore,
    /// Memory encoder.
    pub memory: Lstm,
    /// g_m.
    pub latent: Mlp,
    /// Low-level net.
    pub low_level: Mlp,
    cfg: StudentConfig,
    obs_dim: usize,
    act_dim: usize,
}

/// Tile buffers of a [`StudentPolicy`].
#[derive(Clone, Debug)]
pub struct StudentTape {
    /// LSTM record.
    pub lstm: LstmTape,
    /// g_m record.
    pub latent: MlpTape,
    /// Low-level record.
    pub low: MlpTape,
    low_in: Vec<f32>,
    d_low_in: Vec<f32>,
}

impl StudentPolicy {
    /// Builds and initializes the student for observations of `obs_dim` and `act_dim` actions.
    pub fn new(cfg: &StudentConfig, obs_dim: usize, act_dim: usize) -> Self {
        for (what, s) in [("memory_input", cfg.memory_input), ("proprio", cfg.proprio)] {
            assert!(
                s.end() <= obs_dim,
                "student: {what} slice {s:?} exceeds the observation ({obs_dim})"
            );
        }
        let mut params = ParamStore::new();
        let memory = Lstm::new(
            &mut params,
            "memory",
            cfg.memory_input.len,
            cfg.memory_hidden,
            cfg.memory_layers,
        );
        let latent = Mlp::new(
            &mut params,
            "latent",
            cfg.memory_hidden,
            &cfg.latent_hidden,
            cfg.latent_dim,
            cfg.activation,
            crate::nn::Activation::Identity,
        );
        let low_level = Mlp::new(
            &mut params,
            "actor",
            cfg.latent_dim + cfg.proprio.len,
            &cfg.low_level_hidden,
            act_dim,
            cfg.activation,
            cfg.low_level_output_activation,
        );
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        memory.init(&mut params, &mut rng);
        latent.init(&mut params, &mut rng);
        low_level.init(&mut params, &mut rng);
        Self {
            params,
            memory,
            latent,
            low_level,
            cfg: cfg.clone(),
            obs_dim,
            act_dim,
        }
    }

    /// Copies the teacher's low-level net (`actor.*`) into the student's. Panics when the shapes
    /// differ (the student's low-level net must be the teacher's).
    pub fn init_low_level_from(&mut self, teacher: &ActorCritic) {
        let n = self
            .params
            .copy_prefixed(&teacher.params, "actor.", "actor.");
        assert_eq!(
            n,
            2 * self.low_level.layers().len(),
            "student: teacher has {n} of the low-level tensors"
        );
    }

    /// Configuration.
    pub fn config(&self) -> &StudentConfig {
        &self.cfg
    }

    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// LSTM state per env (layers x hidden).
    pub fn state_dim(&self) -> usize {
        self.memory.num_layers() * self.memory.hidden()
    }

    /// Buffers for tiles of `sequences` sequences of up to `steps` steps.
    pub fn tape(&self, sequences: usize, steps: usize) -> StudentTape {
        let n = sequences * steps;
        let w = self.low_level.in_dim();
        StudentTape {
            lstm: self.memory.tape(sequences, steps),
            latent: self.latent.tape(n),
            low: self.low_level.tape(n),
            low_in: vec![0.0; w * n],
            d_low_in: vec![0.0; w * n],
        }
    }

    /// Forward on a tile: `obs` `[obs_dim x steps*b]`, states `[layers x H x b]`, reset mask
    /// `[steps*b]`. Actions in `tape.low.output()`, latents in `tape.latent.output()`.
    #[allow(clippy::too_many_arguments)]
    pub fn forward(
        &self,
        p: &[f32],
        obs: &[f32],
        steps: usize,
        h0: &[f32],
        c0: &[f32],
        mask: Option<&[f32]>,
        tape: &mut StudentTape,
    ) {
        let n = obs.len() / self.obs_dim;
        let x = cm(obs, self.obs_dim, n);
        let mi = self.cfg.memory_input;
        self.memory.forward(
            p,
            x.subrows(mi.offset, mi.len),
            steps,
            h0,
            c0,
            mask,
            &mut tape.lstm,
        );
        self.latent.forward(
            p,
            cm(tape.lstm.output(), self.memory.hidden(), n),
            &mut tape.latent,
        );
        let (l, pr) = (self.cfg.latent_dim, self.cfg.proprio);
        let w = l + pr.len;
        let lat = tape.latent.output();
        for j in 0..n {
            let col = &mut tape.low_in[j * w..(j + 1) * w];
            col[..l].copy_from_slice(&lat[j * l..(j + 1) * l]);
            let o = j * self.obs_dim + pr.offset;
            col[l..].copy_from_slice(&obs[o..o + pr.len]);
        }
        self.low_level
            .forward(p, cm(&tape.low_in, w, n), &mut tape.low);
    }

    /// Backward of the last forward. Before the call: dL/d(actions) in
    /// `tape.low.output_grad_mut()` and the latent's own loss gradient in
    /// `tape.latent.output_grad_mut()`; the imitation gradient reaching the latent through the
    /// low-level net is added here. `truncation`: see [`Lstm::backward`].
    pub fn backward(
        &self,
        p: &[f32],
        grads: &mut [f32],
        obs: &[f32],
        mask: Option<&[f32]>,
        truncation: Option<usize>,
        tape: &mut StudentTape,
    ) {
        let n = obs.len() / self.obs_dim;
        let (l, pr) = (self.cfg.latent_dim, self.cfg.proprio);
        let w = l + pr.len;
        self.low_level.backward(
            p,
            grads,
            cm(&tape.low_in, w, n),
            &mut tape.low,
            Some(cm_mut(&mut tape.d_low_in, w, n)),
        );
        {
            let dl = tape.latent.output_grad_mut();
            for j in 0..n {
                for (d, &x) in dl[j * l..(j + 1) * l]
                    .iter_mut()
                    .zip(&tape.d_low_in[j * w..j * w + l])
                {
                    *d += x;
                }
            }
        }
        {
            let hd = self.memory.hidden();
            let (m, dm) = tape.lstm.output_and_grad_mut();
            self.latent.backward(
                p,
                grads,
                cm(m, hd, n),
                &mut tape.latent,
                Some(cm_mut(dm, hd, n)),
            );
        }
        let mi = self.cfg.memory_input;
        let x = cm(obs, self.obs_dim, n);
        self.memory.backward(
            p,
            grads,
            x.subrows(mi.offset, mi.len),
            mask,
            truncation,
            &mut tape.lstm,
            None,
        );
    }
}
/// A student small enough for gradient checks: 4 observation features (the LSTM reads the
/// first 3), LSTM 2 x 4, g_m [5] -> 3, low-level [6].
#[cfg(test)]
pub(crate) fn tiny_student_config() -> StudentConfig {
    StudentConfig {
        memory_input: crate::rl::ObsSlice { offset: 0, len: 3 },
        proprio: crate::rl::ObsSlice { offset: 0, len: 4 },
        memory_hidden: 4,
        memory_layers: 2,
        latent_hidden: vec![5],
        latent_dim: 3,
        low_level_hidden: vec![6],
        seed: 4,
        ..StudentConfig::default()
    }
}
