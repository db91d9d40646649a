//! Student (deployment policy) configuration: the paper's Table "Network architecture" and a
//! supervised update in the shape of PPO's.

use serde::{Deserialize, Serialize};

use crate::nn::{Activation, AdamConfig};
use crate::rl::config::ObsSlice;

/// Student networks and training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudentConfig {
    /// Features of the student observation fed to the LSTM (proprioception o_p).
    pub memory_input: ObsSlice,
    /// Features passed to the low-level net next to the latent (o_p and command), in the
    /// teacher's order.
    pub proprio: ObsSlice,
    /// LSTM hidden units per layer.
    pub memory_hidden: usize,
    /// LSTM layers.
    pub memory_layers: usize,
    /// Hidden widths of g_m (memory -> student latent).
    pub latent_hidden: Vec<usize>,
    /// Student latent size (= teacher's l_e + l_p).
    pub latent_dim: usize,
    /// Hidden widths of the low-level net (the teacher's).
    pub low_level_hidden: Vec<usize>,
    /// Hidden activation of the MLPs.
    pub activation: Activation,
    /// Output activation of the low-level net (the teacher's: tanh).
    pub low_level_output_activation: Activation,
    /// Weight of the latent reconstruction loss MSE(l_student, [l_e, l_p]).
    pub reconstruction_coef: f32,
    /// Weight of the imitation loss MSE(a_student, a_teacher).
    pub imitation_coef: f32,
    /// Passes over the DAgger data per update.
    pub num_learning_epochs: usize,
    /// Minibatches (of whole env sequences) per pass.
    pub num_mini_batches: usize,
    /// Adam learning rate.
    pub learning_rate: f32,
    /// Global gradient-norm clip (0 disables).
    pub max_grad_norm: f32,
    /// Truncated BPTT: cut the gradient every this many steps inside a sequence (0: full
    /// sequence).
    pub bptt_truncation: usize,
    /// Adam moments.
    pub adam: AdamConfig,
    /// Gradient shards per minibatch.
    pub grad_shards: usize,
    /// Sequences per tile.
    pub tile_sequences: usize,
    /// Seed of the initialization.
    pub seed: u64,
}

impl Default for StudentConfig {
    /// The hexapod student: LSTM 3 x 256 on o_p (60), g_m [256, 128] -> 24, low-level
    /// [256, 128, 64] on [latent, o_p + command] (87), tanh output.
    fn default() -> Self {
        Self {
            memory_input: ObsSlice { offset: 0, len: 60 },
            proprio: ObsSlice { offset: 0, len: 63 },
            memory_hidden: 256,
            memory_layers: 3,
            latent_hidden: vec![256, 128],
            latent_dim: 24,
            low_level_hidden: vec![256, 128, 64],
            activation: Activation::Elu,
            low_level_output_activation: Activation::Tanh,
            reconstruction_coef: 1.0,
            imitation_coef: 1.0,
            num_learning_epochs: 5,
            num_mini_batches: 4,
            learning_rate: 1e-3,
            max_grad_norm: 1.0,
            bptt_truncation: 0,
            adam: AdamConfig::default(),
            grad_shards: 16,
            tile_sequences: 32,
            seed: 0,
        }
    }
}
