//! Step-by-step student inference for the environment loop: keeps every env's LSTM state
//! (`[envs, layers * hidden]` for h and c), advances it one policy step at a time, and zeroes
//! it at episode resets.

use std::sync::Mutex;

use rayon::prelude::*;

use super::policy::{StudentPolicy, StudentTape};

/// Envs per forward tile unless the runner is built with another.
pub const RUNNER_TILE: usize = 256;

#[derive(Clone, Debug)]
struct RunnerWorker {
    tape: StudentTape,
    h0: Vec<f32>,
    c0: Vec<f32>,
    h1: Vec<f32>,
    c1: Vec<f32>,
}

/// LSTM states of all envs plus scratch.
#[derive(Debug)]
pub struct StudentRunner {
    envs: usize,
    /// Envs per forward tile; tiles start at multiples of it.
    tile: usize,
    state_dim: usize,
    h: Vec<f32>,
    c: Vec<f32>,
    workers: Vec<Mutex<RunnerWorker>>,
}

impl StudentRunner {
    /// Zero states for `envs` envs.
    pub fn new(policy: &StudentPolicy, envs: usize) -> Self {
        StudentRunner::with_tile(policy, envs, RUNNER_TILE)
    }

    /// Zero states for `envs` envs, run through the networks `tile` at a time.
    pub fn with_tile(policy: &StudentPolicy, envs: usize, tile: usize) -> Self {
        assert!(tile > 0, "student runner: tile must be positive");
        let sd = policy.state_dim();
        Self {
            envs,
            tile,
            state_dim: sd,
            h: vec![0.0; envs * sd],
            c: vec![0.0; envs * sd],
            workers: Vec::new(),
        }
    }

    /// Current states `[envs, layers * hidden]` (h, c), e.g. for `DaggerStorage::set_initial_state`.
    pub fn state(&self) -> (&[f32], &[f32]) {
        (&self.h, &self.c)
    }

    /// Zeroes the state of every env whose episode ended.
    pub fn reset(&mut self, dones: &[bool]) {
        assert_eq!(dones.len(), self.envs, "student runner: dones");
        let sd = self.state_dim;
        for (e, _) in dones.iter().enumerate().filter(|(_, d)| **d) {
            self.h[e * sd..(e + 1) * sd].fill(0.0);
            self.c[e * sd..(e + 1) * sd].fill(0.0);
        }
    }

    /// One policy step: `obs` `[envs, obs_dim]` -> `actions` `[envs, act]` and, when given,
    /// student latents `[envs, latent]`; advances the states.
    pub fn act(
        &mut self,
        policy: &StudentPolicy,
        obs: &[f32],
        actions: &mut [f32],
        latents: Option<&mut [f32]>,
    ) {
        let (e_n, od, ad, sd) = (
            self.envs,
            policy.obs_dim(),
            policy.act_dim(),
            self.state_dim,
        );
        let ld = policy.config().latent_dim;
        assert!(
            obs.len() == e_n * od && actions.len() == e_n * ad,
            "student runner: obs / actions are not [{e_n} x ...]"
        );
        if let Some(l) = latents.as_deref() {
            assert_eq!(l.len(), e_n * ld, "student runner: latents");
        }
        let tile = self.tile;
        while self.workers.len() < rayon::current_num_threads() {
            let sl = policy.memory.state_len(tile);
            self.workers.push(Mutex::new(RunnerWorker {
                tape: policy.tape(tile, 1),
                h0: vec![0.0; sl],
                c0: vec![0.0; sl],
                h1: vec![0.0; sl],
                c1: vec![0.0; sl],
            }));
        }
        let (layers, hd) = (policy.memory.num_layers(), policy.memory.hidden());
        let workers = &self.workers;
        let mut lat_chunks: Vec<Option<&mut [f32]>> = match latents {
            Some(l) => l.chunks_mut(tile * ld).map(Some).collect(),
            None => (0..e_n.div_ceil(tile)).map(|_| None).collect(),
        };
        actions
            .par_chunks_mut(tile * ad)
            .zip(self.h.par_chunks_mut(tile * sd))
            .zip(self.c.par_chunks_mut(tile * sd))
            .zip(lat_chunks.par_iter_mut())
            .enumerate()
            .for_each(|(t, (((act, h), c), lat))| {
                let b = act.len() / ad;
                let w = rayon::current_thread_index().unwrap_or(0) % workers.len();
                let mut wk = workers[w].lock().unwrap_or_else(|e| e.into_inner());
                let wk = &mut *wk;
                let sl = layers * hd * b;
                for j in 0..b {
                    for k in 0..layers {
                        let (src, dst) = (j * sd + k * hd, k * hd * b + j * hd);
                        wk.h0[dst..dst + hd].copy_from_slice(&h[src..src + hd]);
                        wk.c0[dst..dst + hd].copy_from_slice(&c[src..src + hd]);
                    }
                }
                let o = &obs[t * tile * od..(t * tile + b) * od];
                policy.forward(
                    policy.params.values(),
                    o,
                    1,
                    &wk.h0[..sl],
                    &wk.c0[..sl],
                    None,
                    &mut wk.tape,
                );
                act.copy_from_slice(wk.tape.low.output());
                if let Some(l) = lat {
                    l.copy_from_slice(wk.tape.latent.output());
                }
                wk.tape.lstm.final_state(&mut wk.h1[..sl], &mut wk.c1[..sl]);
                for j in 0..b {
                    for k in 0..layers {
                        let (dst, src) = (j * sd + k * hd, k * hd * b + j * hd);
                        h[dst..dst + hd].copy_from_slice(&wk.h1[src..src + hd]);
                        c[dst..dst + hd].copy_from_slice(&wk.c1[src..src + hd]);
                    }
                }
            });
    }
}
