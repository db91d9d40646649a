//! DAgger data: the student acts in the environment, the teacher labels every step.
//!
//! Shapes: per step `[steps, envs, dim]` row-major (obs, teacher actions, teacher latents),
//! `[steps, envs]` (dones: the episode ended at t, so the state is reset before t + 1);
//! the student's LSTM state at the start of the segment is `[envs, layers, hidden]` for h and
//! for c (it is carried over from the previous segment, so BPTT is truncated at the segment
//! start).

use thiserror::Error;

/// Misuse of the DAgger buffer.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum DaggerError {
    /// `add_step` on a full segment.
    #[error("dagger storage is full ({steps} steps)")]
    Full {
        /// Capacity.
        steps: usize,
    },
    /// A slice has the wrong length.
    #[error("dagger storage: `{field}` has {got} values, expected {expected}")]
    Shape {
        /// Which input.
        field: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
}

/// One segment of DAgger data.
#[derive(Clone, Debug)]
pub struct DaggerStorage {
    steps: usize,
    envs: usize,
    obs_dim: usize,
    act_dim: usize,
    latent_dim: usize,
    state_dim: usize,
    filled: usize,
    /// Student observations `[steps, envs, obs_dim]`.
    pub obs: Vec<f32>,
    /// Teacher actions `[steps, envs, act_dim]`.
    pub teacher_actions: Vec<f32>,
    /// Teacher latents [l_e, l_p] `[steps, envs, latent_dim]`.
    pub teacher_latents: Vec<f32>,
    /// `[steps, envs]`, 1.0 = episode ended at this step.
    pub dones: Vec<f32>,
    /// LSTM h at the segment start `[envs, layers * hidden]`.
    pub h0: Vec<f32>,
    /// LSTM c at the segment start `[envs, layers * hidden]`.
    pub c0: Vec<f32>,
}

impl DaggerStorage {
    /// Buffers for `steps` x `envs`; `state_dim` = LSTM layers x hidden.
    pub fn new(
        steps: usize,
        envs: usize,
        obs_dim: usize,
        act_dim: usize,
        latent_dim: usize,
        state_dim: usize,
    ) -> Self {
        let n = steps * envs;
        Self {
            steps,
            envs,
            obs_dim,
            act_dim,
            latent_dim,
            state_dim,
            filled: 0,
            obs: vec![0.0; n * obs_dim],
            teacher_actions: vec![0.0; n * act_dim],
            teacher_latents: vec![0.0; n * latent_dim],
            dones: vec![0.0; n],
            h0: vec![0.0; envs * state_dim],
            c0: vec![0.0; envs * state_dim],
        }
    }

    /// Steps per segment.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Envs (= sequences).
    pub fn envs(&self) -> usize {
        self.envs
    }

    /// Observation size.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }

    /// Action size.
    pub fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Latent size.
    pub fn latent_dim(&self) -> usize {
        self.latent_dim
    }

    /// LSTM state size per env (layers x hidden).
    pub fn state_dim(&self) -> usize {
        self.state_dim
    }

    /// Records the student's LSTM state before the first step (`[envs, layers * hidden]`).
    pub fn set_initial_state(&mut self, h: &[f32], c: &[f32]) -> Result<(), DaggerError> {
        let n = self.envs * self.state_dim;
        for (field, got) in [("h0", h.len()), ("c0", c.len())] {
            if got != n {
                return Err(DaggerError::Shape {
                    field,
                    expected: n,
                    got,
                });
            }
        }
        self.h0.copy_from_slice(h);
        self.c0.copy_from_slice(c);
        Ok(())
    }

    /// Appends one step: student obs `[envs, obs]`, teacher labels, dones.
    pub fn add_step(
        &mut self,
        obs: &[f32],
        teacher_actions: &[f32],
        teacher_latents: &[f32],
        dones: &[bool],
    ) -> Result<(), DaggerError> {
        if self.filled == self.steps {
            return Err(DaggerError::Full { steps: self.steps });
        }
        let e = self.envs;
        for (field, got, d) in [
            ("obs", obs.len(), self.obs_dim),
            ("teacher_actions", teacher_actions.len(), self.act_dim),
            ("teacher_latents", teacher_latents.len(), self.latent_dim),
            ("dones", dones.len(), 1),
        ] {
            if got != e * d {
                return Err(DaggerError::Shape {
                    field,
                    expected: e * d,
                    got,
                });
            }
        }
        let t = self.filled;
        self.obs[t * e * self.obs_dim..(t + 1) * e * self.obs_dim].copy_from_slice(obs);
        self.teacher_actions[t * e * self.act_dim..(t + 1) * e * self.act_dim]
            .copy_from_slice(teacher_actions);
        self.teacher_latents[t * e * self.latent_dim..(t + 1) * e * self.latent_dim]
            .copy_from_slice(teacher_latents);
        for (d, &b) in self.dones[t * e..(t + 1) * e].iter_mut().zip(dones) {
            *d = b as u8 as f32;
        }
        self.filled += 1;
        Ok(())
    }

    /// Steps recorded.
    pub fn filled(&self) -> usize {
        self.filled
    }

    /// Empties the segment (keeps buffers).
    pub fn clear(&mut self) {
        self.filled = 0;
    }

    /// Marks the segment full (for callers that write the arrays directly).
    pub fn mark_full(&mut self) {
        self.filled = self.steps;
    }
}
