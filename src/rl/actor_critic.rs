//! The PPO actor-critic: a Gaussian policy pi(a | o) = N(mu(o), diag(sigma^2)) with a
//! state-independent log-std, and a value function V.
//!
//! Architectures (docs/learning.md, "Networks"):
//! - stage 1: actor MLP `[128, 128, 64]` and critic MLP `[128, 256, 128]` on the same
//!   observation; their first layers are stacked into one GEMM ([`MlpPair`]);
//! - separate critic input (asymmetric actor-critic): two plain MLPs;
//! - stage 2 (the paper's teacher): terrain encoder g_e (i_e -> l_e), privileged encoder g_p
//!   (s_p -> l_p), low-level net on `[l_e, l_p, o_p + command]` with tanh output, critic MLP
//!   `[512, 256, 128]` on the whole observation.
//!
//! Parameter names follow rsl_rl: `actor.{2k}.weight`, `critic.{2k}.weight`, `log_std`, plus
//! `terrain_encoder.*` and `privileged_encoder.*` for stage 2.
//!
//! Shapes: a tile of `b` samples is column-major `[obs_dim x b]` (row-major `[b, obs_dim]`);
//! outputs mu `[act x b]` and V `[1 x b]`.

use std::sync::Mutex;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::config::{ActorCriticConfig, EncodersConfig};
use crate::nn::gemm::{cm, cm_mut};
use crate::nn::{
    Activation, DiagGaussian, Mlp, MlpPair, MlpPairTape, MlpShape, MlpTape, ParamStore,
};

/// The paper's stage-2 actor.
#[derive(Clone, Debug, PartialEq)]
pub struct EncodedActor {
    /// g_e.
    pub terrain: Mlp,
    /// g_p.
    pub privileged: Mlp,
    /// Low-level net on `[l_e, l_p, proprio]`.
    pub low_level: Mlp,
    /// Where each block is in the observation.
    pub layout: EncodersConfig,
}

#[derive(Clone, Debug, PartialEq)]
enum Nets {
    Shared(MlpPair),
    Mlp { actor: Mlp, critic: Mlp },
    Encoded { actor: EncodedActor, critic: Mlp },
}

/// Tile buffers of an [`ActorCritic`].
#[derive(Clone, Debug)]
pub struct AcTape {
    tile: usize,
    inner: TapeInner,
}

#[derive(Clone, Debug)]
enum TapeInner {
    Shared(MlpPairTape),
    Mlp {
        actor: MlpTape,
        critic: MlpTape,
    },
    Encoded {
        terrain: MlpTape,
        privileged: MlpTape,
        low: MlpTape,
        low_in: Vec<f32>,
        d_low_in: Vec<f32>,
        critic: MlpTape,
    },
}

/// The network outputs of a tile and the buffers their gradients go to.
pub struct TileOutputs<'a> {
    /// mu `[act x b]`.
    pub mu: &'a [f32],
    /// dL/dmu `[act x b]` (write before `backward`).
    pub dmu: &'a mut [f32],
    /// V `[b]`.
    pub value: &'a [f32],
    /// dL/dV `[b]`.
    pub dvalue: &'a mut [f32],
}

/// Per-env results of a policy query. Buffers are resized on first use and reused.
#[derive(Clone, Debug, Default)]
pub struct PolicyOutput {
    /// Sampled actions `[envs, act]`.
    pub actions: Vec<f32>,
    /// log pi(a | o) `[envs]`.
    pub log_probs: Vec<f32>,
    /// V `[envs]`.
    pub values: Vec<f32>,
    /// Means `[envs, act]`.
    pub mu: Vec<f32>,
    /// Log-stds `[envs, act]`.
    pub log_std: Vec<f32>,
}

/// Scratch for batched policy queries (one tape per rayon thread) and the tile they run in:
/// envs go through the networks `tile` at a time, in tiles that start at multiples of `tile`.
#[derive(Debug)]
pub struct ActWorkspace {
    tapes: Vec<Mutex<AcTape>>,
    tile: usize,
}

/// Envs per forward tile unless a workspace says otherwise (`ppo.tile`'s default).
pub const ACT_TILE: usize = 256;

impl Default for ActWorkspace {
    fn default() -> Self {
        ActWorkspace::with_tile(ACT_TILE)
    }
}

impl ActWorkspace {
    /// Scratch that runs envs through the networks `tile` at a time (a data-parallel run
    /// splits its envs in whole tiles of this size, so every rank forms the tiles one process
    /// would, docs/cluster.md).
    pub fn with_tile(tile: usize) -> Self {
        assert!(tile > 0, "act workspace: tile must be positive");
        ActWorkspace {
            tapes: Vec::new(),
            tile,
        }
    }

    pub fn tile(&self) -> usize {
        self.tile
    }
}

/// Actor, critic and Gaussian head over one parameter store.
#[derive(Clone, Debug)]
pub struct ActorCritic {
    /// All parameters (actor, critic, log-std).
    pub params: ParamStore,
    /// The Gaussian head.
    pub head: DiagGaussian,
    cfg: ActorCriticConfig,
    obs_dim: usize,
    critic_obs_dim: Option<usize>,
    act_dim: usize,
    nets: Nets,
}

impl ActorCritic {
    /// Builds and initializes the networks. `critic_obs_dim = None`: the critic reads the
    /// policy observation.
    pub fn new(
        cfg: &ActorCriticConfig,
        obs_dim: usize,
        critic_obs_dim: Option<usize>,
        act_dim: usize,
    ) -> Self {
        let mut store = ParamStore::new();
        let act = cfg.activation;
        let critic_in = critic_obs_dim.unwrap_or(obs_dim);
        let nets = match (&cfg.encoders, critic_obs_dim) {
            (None, None) => Nets::Shared(MlpPair::new(
                &mut store,
                obs_dim,
                MlpShape {
                    prefix: "actor",
                    hidden: &cfg.actor_hidden,
                    out_dim: act_dim,
                    output: cfg.actor_output_activation,
                },
                MlpShape {
                    prefix: "critic",
                    hidden: &cfg.critic_hidden,
                    out_dim: 1,
                    output: Activation::Identity,
                },
                act,
            )),
            (None, Some(_)) => Nets::Mlp {
                actor: Mlp::new(
                    &mut store,
                    "actor",
                    obs_dim,
                    &cfg.actor_hidden,
                    act_dim,
                    act,
                    cfg.actor_output_activation,
                ),
                critic: Mlp::new(
                    &mut store,
                    "critic",
                    critic_in,
                    &cfg.critic_hidden,
                    1,
                    act,
                    Activation::Identity,
                ),
            },
            (Some(enc), _) => {
                for (what, s) in [
                    ("terrain", enc.terrain.input),
                    ("privileged", enc.privileged.input),
                    ("proprio", enc.proprio),
                ] {
                    assert!(
                        s.end() <= obs_dim,
                        "actor-critic: {what} slice {s:?} exceeds the observation ({obs_dim})"
                    );
                }
                let terrain = Mlp::new(
                    &mut store,
                    "terrain_encoder",
                    enc.terrain.input.len,
                    &enc.terrain.hidden,
                    enc.terrain.latent,
                    act,
                    Activation::Identity,
                );
                let privileged = Mlp::new(
                    &mut store,
                    "privileged_encoder",
                    enc.privileged.input.len,
                    &enc.privileged.hidden,
                    enc.privileged.latent,
                    act,
                    Activation::Identity,
                );
                let low_in = enc.terrain.latent + enc.privileged.latent + enc.proprio.len;
                let low_level = Mlp::new(
                    &mut store,
                    "actor",
                    low_in,
                    &cfg.actor_hidden,
                    act_dim,
                    act,
                    cfg.actor_output_activation,
                );
                let critic = Mlp::new(
                    &mut store,
                    "critic",
                    critic_in,
                    &cfg.critic_hidden,
                    1,
                    act,
                    Activation::Identity,
                );
                Nets::Encoded {
                    actor: EncodedActor {
                        terrain,
                        privileged,
                        low_level,
                        layout: enc.clone(),
                    },
                    critic,
                }
            }
        };
        let head = DiagGaussian::new(&mut store, "log_std", act_dim);
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        match &nets {
            Nets::Shared(p) => p.init(&mut store, &mut rng),
            Nets::Mlp { actor, critic } => {
                actor.init(&mut store, &mut rng);
                critic.init(&mut store, &mut rng);
            }
            Nets::Encoded { actor, critic } => {
                actor.terrain.init(&mut store, &mut rng);
                actor.privileged.init(&mut store, &mut rng);
                actor.low_level.init(&mut store, &mut rng);
                critic.init(&mut store, &mut rng);
            }
        }
        head.init(&mut store, cfg.init_noise_std);
        Self {
            params: store,
            head,
            cfg: cfg.clone(),
            obs_dim,
            critic_obs_dim,
            act_dim,
            nets,
        }
    }

    /// The configuration it was built from.
    pub fn config(&self) -> &ActorCriticConfig {
        &self.cfg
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

    /// The stage-2 actor, if this is one.
    pub fn encoded_actor(&self) -> Option<&EncodedActor> {
        match &self.nets {
            Nets::Encoded { actor, .. } => Some(actor),
            _ => None,
        }
    }

    /// The actor and critic MLPs of a stage-1 network (test support).
    #[cfg(test)]
    pub(crate) fn mlps_for_tests(&self) -> (&Mlp, &Mlp) {
        match &self.nets {
            Nets::Shared(p) => (&p.a, &p.b),
            Nets::Mlp { actor, critic } => (actor, critic),
            Nets::Encoded { .. } => panic!("not a stage-1 network"),
        }
    }

    /// Forward multiply-adds per sample (actor + critic).
    pub fn macs_per_sample(&self) -> usize {
        match &self.nets {
            Nets::Shared(p) => p.a.macs_per_sample() + p.b.macs_per_sample(),
            Nets::Mlp { actor, critic } => actor.macs_per_sample() + critic.macs_per_sample(),
            Nets::Encoded { actor, critic } => {
                actor.terrain.macs_per_sample()
                    + actor.privileged.macs_per_sample()
                    + actor.low_level.macs_per_sample()
                    + critic.macs_per_sample()
            }
        }
    }

    /// Multiply-adds per sample of the backward pass (no input gradient of the first layers).
    pub fn backward_macs_per_sample(&self) -> usize {
        let mlp = |m: &Mlp, input_grad: bool| -> usize {
            m.layers()
                .iter()
                .enumerate()
                .map(|(k, l)| l.in_dim * l.out_dim * if k == 0 && !input_grad { 1 } else { 2 })
                .sum()
        };
        match &self.nets {
            Nets::Shared(p) => mlp(&p.a, false) + mlp(&p.b, false),
            Nets::Mlp { actor, critic } => mlp(actor, false) + mlp(critic, false),
            Nets::Encoded { actor, critic } => {
                mlp(&actor.terrain, false)
                    + mlp(&actor.privileged, false)
                    + mlp(&actor.low_level, true)
                    + mlp(critic, false)
            }
        }
    }

    /// Buffers for tiles of up to `tile` samples.
    pub fn tape(&self, tile: usize) -> AcTape {
        let inner = match &self.nets {
            Nets::Shared(p) => TapeInner::Shared(p.tape(tile)),
            Nets::Mlp { actor, critic } => TapeInner::Mlp {
                actor: actor.tape(tile),
                critic: critic.tape(tile),
            },
            Nets::Encoded { actor, critic } => TapeInner::Encoded {
                terrain: actor.terrain.tape(tile),
                privileged: actor.privileged.tape(tile),
                low: actor.low_level.tape(tile),
                low_in: vec![0.0; actor.low_level.in_dim() * tile],
                d_low_in: vec![0.0; actor.low_level.in_dim() * tile],
                critic: critic.tape(tile),
            },
        };
        AcTape { tile, inner }
    }

    /// Forward on a tile: `obs` `[obs_dim x b]`, `critic_obs` `[critic_obs_dim x b]` when the
    /// critic has its own input.
    pub fn forward(
        &self,
        p: &[f32],
        obs: &[f32],
        critic_obs: Option<&[f32]>,
        batch: usize,
        tape: &mut AcTape,
    ) {
        assert!(
            batch <= tape.tile,
            "actor-critic: tile of {batch} > tape's {}",
            tape.tile
        );
        let x = cm(obs, self.obs_dim, batch);
        let cx = match (self.critic_obs_dim, critic_obs) {
            (Some(d), Some(c)) => cm(c, d, batch),
            (None, _) => x,
            (Some(_), None) => panic!("actor-critic: critic observation missing"),
        };
        match (&self.nets, &mut tape.inner) {
            (Nets::Shared(pair), TapeInner::Shared(t)) => pair.forward(p, x, t),
            (
                Nets::Mlp { actor, critic },
                TapeInner::Mlp {
                    actor: ta,
                    critic: tc,
                },
            ) => {
                actor.forward(p, x, ta);
                critic.forward(p, cx, tc);
            }
            (
                Nets::Encoded { actor, critic },
                TapeInner::Encoded {
                    terrain,
                    privileged,
                    low,
                    low_in,
                    critic: tc,
                    ..
                },
            ) => {
                self.encoded_forward(actor, p, obs, batch, terrain, privileged, low, low_in);
                critic.forward(p, cx, tc);
            }
            _ => unreachable!("actor-critic: tape built for another network"),
        }
    }

    /// The stage-2 actor on a tile: both encoders, their latents concatenated with the
    /// proprioception, the low-level net.
    #[allow(clippy::too_many_arguments)]
    fn encoded_forward(
        &self,
        actor: &EncodedActor,
        p: &[f32],
        obs: &[f32],
        batch: usize,
        terrain: &mut MlpTape,
        privileged: &mut MlpTape,
        low: &mut MlpTape,
        low_in: &mut [f32],
    ) {
        let x = cm(obs, self.obs_dim, batch);
        let l = &actor.layout;
        actor.terrain.forward(
            p,
            x.subrows(l.terrain.input.offset, l.terrain.input.len),
            terrain,
        );
        actor.privileged.forward(
            p,
            x.subrows(l.privileged.input.offset, l.privileged.input.len),
            privileged,
        );
        let (le, lp, np) = (l.terrain.latent, l.privileged.latent, l.proprio.len);
        let w = le + lp + np;
        let (te, pe) = (terrain.output(), privileged.output());
        for j in 0..batch {
            let col = &mut low_in[j * w..(j + 1) * w];
            col[..le].copy_from_slice(&te[j * le..(j + 1) * le]);
            col[le..le + lp].copy_from_slice(&pe[j * lp..(j + 1) * lp]);
            let o = j * self.obs_dim + l.proprio.offset;
            col[le + lp..].copy_from_slice(&obs[o..o + np]);
        }
        actor.low_level.forward(p, cm(low_in, w, batch), low);
    }

    /// The actor's mean action alone, without the critic (deployment, evaluation): `obs`
    /// `[obs_dim x b]` with b at most the tape's tile; writes `mu` `[act x b]`. Equal bit for
    /// bit to the `mu` of [`ActorCritic::forward`] for the networks training builds (separate
    /// actor and critic); a shared-first-layer pair runs whole, since its first layer is one
    /// stacked product.
    pub fn actor_mean(&self, obs: &[f32], tape: &mut AcTape, mu: &mut [f32]) {
        let batch = obs.len() / self.obs_dim;
        assert!(
            batch <= tape.tile && mu.len() == batch * self.act_dim,
            "actor-critic: actor_mean shapes"
        );
        let p = self.params.values();
        let x = cm(obs, self.obs_dim, batch);
        let out = match (&self.nets, &mut tape.inner) {
            (Nets::Shared(pair), TapeInner::Shared(t)) => {
                pair.forward(p, x, t);
                t.a.output()
            }
            (Nets::Mlp { actor, .. }, TapeInner::Mlp { actor: ta, .. }) => {
                actor.forward(p, x, ta);
                ta.output()
            }
            (
                Nets::Encoded { actor, .. },
                TapeInner::Encoded {
                    terrain,
                    privileged,
                    low,
                    low_in,
                    ..
                },
            ) => {
                self.encoded_forward(actor, p, obs, batch, terrain, privileged, low, low_in);
                low.output()
            }
            _ => unreachable!("actor-critic: tape built for another network"),
        };
        mu.copy_from_slice(out);
    }

    /// Outputs of the last forward and their gradient buffers.
    pub fn outputs<'a>(&self, tape: &'a mut AcTape) -> TileOutputs<'a> {
        let (actor, critic) = match &mut tape.inner {
            TapeInner::Shared(t) => (&mut t.a, &mut t.b),
            TapeInner::Mlp { actor, critic } => (actor, critic),
            TapeInner::Encoded { low, critic, .. } => (low, critic),
        };
        let (mu, dmu) = actor.output_and_grad_mut();
        let (value, dvalue) = critic.output_and_grad_mut();
        TileOutputs {
            mu,
            dmu,
            value,
            dvalue,
        }
    }

    /// Backward of the last forward (after `dmu` and `dvalue` were written), accumulating into
    /// `grads` (laid out like `params`). The log-std gradient is the caller's.
    pub fn backward(
        &self,
        p: &[f32],
        grads: &mut [f32],
        obs: &[f32],
        critic_obs: Option<&[f32]>,
        batch: usize,
        tape: &mut AcTape,
    ) {
        let x = cm(obs, self.obs_dim, batch);
        let cx = match (self.critic_obs_dim, critic_obs) {
            (Some(d), Some(c)) => cm(c, d, batch),
            _ => x,
        };
        match (&self.nets, &mut tape.inner) {
            (Nets::Shared(pair), TapeInner::Shared(t)) => pair.backward(p, grads, x, t),
            (
                Nets::Mlp { actor, critic },
                TapeInner::Mlp {
                    actor: ta,
                    critic: tc,
                },
            ) => {
                actor.backward(p, grads, x, ta, None);
                critic.backward(p, grads, cx, tc, None);
            }
            (
                Nets::Encoded { actor, critic },
                TapeInner::Encoded {
                    terrain,
                    privileged,
                    low,
                    low_in,
                    d_low_in,
                    critic: tc,
                },
            ) => {
                let l = &actor.layout;
                let (le, lp, np) = (l.terrain.latent, l.privileged.latent, l.proprio.len);
                let w = le + lp + np;
                actor.low_level.backward(
                    p,
                    grads,
                    cm(low_in, w, batch),
                    low,
                    Some(cm_mut(d_low_in, w, batch)),
                );
                {
                    let (dte, dpe) = (terrain.output_grad_mut(), privileged.output_grad_mut());
                    for j in 0..batch {
                        let col = &d_low_in[j * w..(j + 1) * w];
                        dte[j * le..(j + 1) * le].copy_from_slice(&col[..le]);
                        dpe[j * lp..(j + 1) * lp].copy_from_slice(&col[le..le + lp]);
                    }
                }
                actor.terrain.backward(
                    p,
                    grads,
                    x.subrows(l.terrain.input.offset, l.terrain.input.len),
                    terrain,
                    None,
                );
                actor.privileged.backward(
                    p,
                    grads,
                    x.subrows(l.privileged.input.offset, l.privileged.input.len),
                    privileged,
                    None,
                );
                critic.backward(p, grads, cx, tc, None);
            }
            _ => unreachable!("actor-critic: tape built for another network"),
        }
    }

    /// mu and V for every env: `obs` `[envs, obs_dim]`, `critic_obs` `[envs, critic_obs_dim]`;
    /// writes `mu` `[envs, act]` and `values` `[envs]`. Parallel over tiles of envs.
    pub fn evaluate(
        &self,
        obs: &[f32],
        critic_obs: Option<&[f32]>,
        ws: &mut ActWorkspace,
        mu: &mut [f32],
        values: &mut [f32],
    ) {
        self.evaluate_inner(obs, critic_obs, ws, mu, values, None)
    }

    /// Size of the teacher latent [l_e, l_p] (stage-2 networks; 0 otherwise).
    pub fn latent_dim(&self) -> usize {
        self.encoded_actor()
            .map_or(0, |a| a.layout.terrain.latent + a.layout.privileged.latent)
    }

    /// DAgger labels of the stage-2 teacher: action means `[envs, act]`, values `[envs]` and
    /// latents [l_e, l_p] `[envs, latent_dim]`. Panics for a network without encoders.
    pub fn teacher_labels(
        &self,
        obs: &[f32],
        critic_obs: Option<&[f32]>,
        ws: &mut ActWorkspace,
        mu: &mut [f32],
        values: &mut [f32],
        latents: &mut [f32],
    ) {
        let ld = self.latent_dim();
        assert!(
            ld > 0,
            "actor-critic: teacher labels need the stage-2 encoders"
        );
        assert_eq!(
            latents.len(),
            values.len() * ld,
            "actor-critic: latents are not [envs x {ld}]"
        );
        self.evaluate_inner(obs, critic_obs, ws, mu, values, Some(latents))
    }

    fn evaluate_inner(
        &self,
        obs: &[f32],
        critic_obs: Option<&[f32]>,
        ws: &mut ActWorkspace,
        mu: &mut [f32],
        values: &mut [f32],
        latents: Option<&mut [f32]>,
    ) {
        let tile = ws.tile;
        assert!(
            obs.len().is_multiple_of(self.obs_dim),
            "actor-critic: obs is not [envs x {}]",
            self.obs_dim
        );
        let envs = obs.len() / self.obs_dim;
        assert!(
            mu.len() == envs * self.act_dim && values.len() == envs,
            "actor-critic: output sizes"
        );
        if let Some(d) = self.critic_obs_dim {
            assert_eq!(
                critic_obs.map(<[f32]>::len),
                Some(envs * d),
                "actor-critic: critic_obs is not [envs x {d}]"
            );
        }
        while ws.tapes.len() < rayon::current_num_threads() {
            ws.tapes.push(Mutex::new(self.tape(tile)));
        }
        let tapes = &ws.tapes;
        let (od, ad, cd) = (self.obs_dim, self.act_dim, self.critic_obs_dim.unwrap_or(0));
        let ld = self.latent_dim();
        let mut lat_chunks: Vec<Option<&mut [f32]>> = match latents {
            Some(l) => l.chunks_mut(tile * ld).map(Some).collect(),
            None => (0..envs.div_ceil(tile)).map(|_| None).collect(),
        };
        mu.par_chunks_mut(tile * ad)
            .zip(values.par_chunks_mut(tile))
            .zip(lat_chunks.par_iter_mut())
            .enumerate()
            .for_each(|(k, ((mu_t, v_t), lat_t))| {
                let b = v_t.len();
                let lo = k * tile;
                let w = rayon::current_thread_index().unwrap_or(0) % tapes.len();
                let mut tape = tapes[w].lock().unwrap_or_else(|e| e.into_inner());
                let o = &obs[lo * od..(lo + b) * od];
                let c = critic_obs.map(|c| &c[lo * cd..(lo + b) * cd]);
                self.forward(self.params.values(), o, c, b, &mut tape);
                let out = self.outputs(&mut tape);
                mu_t.copy_from_slice(out.mu);
                v_t.copy_from_slice(out.value);
                if let (Some(lat), TapeInner::Encoded { low_in, .. }) = (lat_t, &tape.inner) {
                    let w = self.encoded_actor().map_or(0, |a| a.low_level.in_dim());
                    for j in 0..b {
                        lat[j * ld..(j + 1) * ld].copy_from_slice(&low_in[j * w..j * w + ld]);
                    }
                }
            });
    }

    /// Samples actions for every env (rollout): fills `out` (actions, log-probs, values, mu,
    /// log-std), `[envs, ...]`. Sampling is sequential from `rng`, so it is deterministic.
    pub fn act(
        &self,
        obs: &[f32],
        critic_obs: Option<&[f32]>,
        rng: &mut ChaCha8Rng,
        ws: &mut ActWorkspace,
        out: &mut PolicyOutput,
    ) {
        self.act_among(obs, critic_obs, (0, 0), rng, ws, out);
    }

    /// [`ActorCritic::act`] for envs that are a contiguous part of a larger batch, with
    /// `others.0` envs before them and `others.1` after (the other ranks' of a data-parallel
    /// run): `rng` advances past those envs' draws too, so every env samples the noise it
    /// would in one batch and the stream ends where one process's would.
    pub fn act_among(
        &self,
        obs: &[f32],
        critic_obs: Option<&[f32]>,
        others: (usize, usize),
        rng: &mut ChaCha8Rng,
        ws: &mut ActWorkspace,
        out: &mut PolicyOutput,
    ) {
        let envs = obs.len() / self.obs_dim;
        let a = self.act_dim;
        out.actions.resize(envs * a, 0.0);
        out.mu.resize(envs * a, 0.0);
        out.log_std.resize(envs * a, 0.0);
        out.values.resize(envs, 0.0);
        out.log_probs.resize(envs, 0.0);
        self.evaluate(obs, critic_obs, ws, &mut out.mu, &mut out.values);
        let ls = self.head.log_std(self.params.values());
        DiagGaussian::skip(rng, others.0 * a);
        for e in 0..envs {
            let r = e * a..(e + 1) * a;
            DiagGaussian::sample(&out.mu[r.clone()], ls, rng, &mut out.actions[r.clone()]);
            out.log_probs[e] =
                DiagGaussian::log_prob(&out.mu[r.clone()], ls, &out.actions[r.clone()]);
            out.log_std[r].copy_from_slice(ls);
        }
        DiagGaussian::skip(rng, others.1 * a);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::gradcheck::{assert_grads_match, reference_mlp};
    use crate::nn::init::uniform;

    /// Stage-2 encoders over an 11-feature observation: terrain 5..11, privileged 2..5,
    /// proprioception 0..2.
    fn small_encoders() -> EncodersConfig {
        EncodersConfig {
            terrain: super::super::config::EncoderConfig {
                input: super::super::config::ObsSlice { offset: 5, len: 6 },
                hidden: vec![5],
                latent: 3,
            },
            privileged: super::super::config::EncoderConfig {
                input: super::super::config::ObsSlice { offset: 2, len: 3 },
                hidden: vec![4],
                latent: 2,
            },
            proprio: super::super::config::ObsSlice { offset: 0, len: 2 },
        }
    }

    // Gradient check of the stage-2 actor-critic (encoders, concatenation, low-level net, critic)
    // for L = sum u * mu + sum w * V against central differences of the same graph built from
    // `reference_mlp` (plain f64).
    #[test]
    fn encoded_actor_critic_gradients_match_finite_differences() {
        let enc = small_encoders();
        let cfg = ActorCriticConfig {
            actor_hidden: vec![6],
            critic_hidden: vec![5],
            actor_output_activation: Activation::Tanh,
            encoders: Some(enc.clone()),
            seed: 3,
            ..Default::default()
        };
        let (od, ad, b) = (11, 3, 4);
        let ac = ActorCritic::new(&cfg, od, None, ad);
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let mut obs = vec![0f32; od * b];
        uniform(&mut rng, &mut obs, 1.0);
        let mut u = vec![0f32; ad * b];
        let mut w = vec![0f32; b];
        uniform(&mut rng, &mut u, 1.0);
        uniform(&mut rng, &mut w, 1.0);
        let mut tape = ac.tape(8);
        let p = ac.params.values();
        ac.forward(p, &obs, None, b, &mut tape);
        {
            let out = ac.outputs(&mut tape);
            out.dmu.copy_from_slice(&u);
            out.dvalue.copy_from_slice(&w);
        }
        let mut grads = ac.params.zeros_like();
        ac.backward(p, &mut grads, &obs, None, b, &mut tape);
        let ea = ac.encoded_actor().unwrap().clone();
        let Nets::Encoded { critic, .. } = &ac.nets else {
            unreachable!()
        };
        let critic = critic.clone();
        let o64: Vec<f64> = obs.iter().map(|&v| v as f64).collect();
        let rows = |s: super::super::config::ObsSlice| -> Vec<f64> {
            (0..b)
                .flat_map(|j| o64[j * od + s.offset..j * od + s.end()].to_vec())
                .collect()
        };
        let loss = |p: &[f64]| -> f64 {
            let te = reference_mlp(&ea.terrain, p, &rows(enc.terrain.input), b);
            let pe = reference_mlp(&ea.privileged, p, &rows(enc.privileged.input), b);
            let pr = rows(enc.proprio);
            let mut li = Vec::new();
            for j in 0..b {
                li.extend_from_slice(&te[j * 3..j * 3 + 3]);
                li.extend_from_slice(&pe[j * 2..j * 2 + 2]);
                li.extend_from_slice(&pr[j * 2..j * 2 + 2]);
            }
            let mu = reference_mlp(&ea.low_level, p, &li, b);
            let v = reference_mlp(&critic, p, &o64, b);
            mu.iter().zip(&u).map(|(m, &u)| m * u as f64).sum::<f64>()
                + v.iter().zip(&w).map(|(v, &w)| v * w as f64).sum::<f64>()
        };
        let p64: Vec<f64> = p.iter().map(|&v| v as f64).collect();
        let n = ac.head.log_std.offset(); // log-std gradient belongs to the loss, not the nets
        assert_grads_match(
            "encoded actor-critic",
            &grads[..n],
            &p64[..n],
            |q| {
                let mut full = p64.clone();
                full[..n].copy_from_slice(q);
                loss(&full)
            },
            None,
        );
    }

    #[test]
    fn teacher_labels_are_the_encoder_outputs() {
        let ac = ActorCritic::new(&ActorCriticConfig::stage2(), 292, None, 18);
        assert_eq!(ac.latent_dim(), 24);
        let envs = 3;
        let obs: Vec<f32> = (0..envs * 292)
            .map(|i| ((i * 7) % 11) as f32 * 0.1 - 0.5)
            .collect();
        let (mut mu, mut v, mut lat) = (
            vec![0f32; envs * 18],
            vec![0f32; envs],
            vec![0f32; envs * 24],
        );
        ac.teacher_labels(
            &obs,
            None,
            &mut ActWorkspace::default(),
            &mut mu,
            &mut v,
            &mut lat,
        );
        let ea = ac.encoded_actor().unwrap();
        let mut t = ea.terrain.tape(envs);
        let x: Vec<f32> = (0..envs)
            .flat_map(|j| obs[j * 292 + 105..(j + 1) * 292].to_vec())
            .collect();
        ea.terrain
            .forward(ac.params.values(), cm(&x, 187, envs), &mut t);
        for j in 0..envs {
            for k in 0..16 {
                assert!((lat[j * 24 + k] - t.output()[j * 16 + k]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn evaluate_matches_single_tile_forward_and_names_follow_rsl_rl() {
        let ac = ActorCritic::new(&ActorCriticConfig::default(), 7, None, 2);
        let names: Vec<&str> = ac.params.specs().iter().map(|s| s.name.as_str()).collect();
        assert_eq!(
            &names[..4],
            &[
                "actor.0.weight",
                "critic.0.weight",
                "actor.0.bias",
                "critic.0.bias"
            ]
        );
        assert!(
            names.contains(&"actor.6.weight")
                && names.contains(&"critic.6.bias")
                && names.contains(&"log_std")
        );
        let envs = 300;
        let obs: Vec<f32> = (0..envs * 7)
            .map(|i| ((i * 13) % 17) as f32 * 0.1 - 0.8)
            .collect();
        let mut ws = ActWorkspace::default();
        let mut mu = vec![0f32; envs * 2];
        let mut v = vec![0f32; envs];
        ac.evaluate(&obs, None, &mut ws, &mut mu, &mut v);
        let mut tape = ac.tape(envs);
        ac.forward(ac.params.values(), &obs, None, envs, &mut tape);
        let out = ac.outputs(&mut tape);
        for (a, b) in out.mu.iter().zip(&mu).chain(out.value.iter().zip(&v)) {
            assert!((a - b).abs() < 1e-5, "{a} vs {b}");
        }
    }

    // The actor-only pass is the same arithmetic as the full forward, so at the same batch its
    // mean actions must equal `evaluate`'s bit for bit, for the stage-1 MLPs and the stage-2 encoders.
    #[test]
    fn actor_mean_equals_the_full_forward_bit_for_bit() {
        let stage2 = ActorCriticConfig {
            actor_hidden: vec![8],
            critic_hidden: vec![6],
            encoders: Some(small_encoders()),
            ..Default::default()
        };
        for cfg in [ActorCriticConfig::default(), stage2] {
            let (od, cd, ad, envs) = (11, 7, 3, 5);
            let ac = ActorCritic::new(&cfg, od, Some(cd), ad);
            let mut rng = ChaCha8Rng::seed_from_u64(4);
            let mut obs = vec![0f32; od * envs];
            let mut critic_obs = vec![0f32; cd * envs];
            uniform(&mut rng, &mut obs, 1.0);
            uniform(&mut rng, &mut critic_obs, 1.0);
            let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            let mut ws = ActWorkspace::default();
            let mut tape = ac.tape(envs);
            // The same batch either way: a GEMM's rounding depends on its shape.
            for (lo, b) in [(0, envs), (2, 1)] {
                let o = &obs[lo * od..(lo + b) * od];
                let c = &critic_obs[lo * cd..(lo + b) * cd];
                let (mut mu, mut values) = (vec![0f32; ad * b], vec![0f32; b]);
                ac.evaluate(o, Some(c), &mut ws, &mut mu, &mut values);
                let mut alone = vec![0f32; ad * b];
                ac.actor_mean(o, &mut tape, &mut alone);
                assert_eq!(bits(&alone), bits(&mu), "batch {b}");
            }
        }
    }
}
