//! Student (deployment policy) configuration: the paper's Table "Network architecture" and a
//! supervised update in the shape of PPO's.

use serde::{Deserialize, Serialize};

use crate::config::{InvalidValue, Validate, check};
use crate::nn::{Activation, AdamConfig};
use crate::rl::config::{MAX_GRAD_SHARDS, MAX_TILE, MAX_WIDTH, ObsSlice};

/// Student networks and training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StudentConfig {
    /// Features of the student observation fed to the LSTM (proprioception o_p).
    pub memory_input: ObsSlice,
    /// Features passed to the low-level net next to the latent (o_p and command), in the
    /// teacher's order.
    pub proprio: ObsSlice,
    /// LSTM hidden units per layer, 1 to 16384.
    pub memory_hidden: usize,
    /// LSTM layers, 1 to 16.
    pub memory_layers: usize,
    /// Hidden widths of g_m (memory -> student latent); at least one layer, widths 1 to 16384.
    pub latent_hidden: Vec<usize>,
    /// Student latent size (= teacher's l_e + l_p), 1 to 16384.
    pub latent_dim: usize,
    /// Hidden widths of the low-level net (the teacher's); at least one layer.
    pub low_level_hidden: Vec<usize>,
    /// Hidden activation of the MLPs.
    pub activation: Activation,
    /// Output activation of the low-level net (the teacher's: tanh).
    pub low_level_output_activation: Activation,
    /// Weight of the latent reconstruction loss MSE(l_student, [l_e, l_p]); not negative.
    pub reconstruction_coef: f32,
    /// Weight of the imitation loss MSE(a_student, a_teacher); not negative.
    pub imitation_coef: f32,
    /// Passes over the DAgger data per update; at least 1.
    pub num_learning_epochs: usize,
    /// Minibatches (of whole env sequences) per pass; at least 1.
    pub num_mini_batches: usize,
    /// Adam learning rate; positive.
    pub learning_rate: f32,
    /// Global gradient-norm clip (0 disables); not negative.
    pub max_grad_norm: f32,
    /// Truncated BPTT: cut the gradient every this many steps inside a sequence (0: full
    /// sequence).
    pub bptt_truncation: usize,
    /// Adam moments.
    pub adam: AdamConfig,
    /// Gradient shards per minibatch, 1 to 4096.
    pub grad_shards: usize,
    /// Sequences per tile, 1 to 65536.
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

/// The most LSTM layers a config may ask for.
pub const MAX_MEMORY_LAYERS: usize = 16;

impl Validate for StudentConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        self.memory_input.validate_within("memory_input")?;
        self.proprio.validate_within("proprio")?;
        check::count("memory_hidden", self.memory_hidden, 1..=MAX_WIDTH)?;
        check::count("memory_layers", self.memory_layers, 1..=MAX_MEMORY_LAYERS)?;
        check::widths("latent_hidden", &self.latent_hidden, MAX_WIDTH)?;
        check::count("latent_dim", self.latent_dim, 1..=MAX_WIDTH)?;
        check::widths("low_level_hidden", &self.low_level_hidden, MAX_WIDTH)?;
        check::non_negative("reconstruction_coef", self.reconstruction_coef)?;
        check::non_negative("imitation_coef", self.imitation_coef)?;
        check::at_least_one("num_learning_epochs", self.num_learning_epochs)?;
        check::at_least_one("num_mini_batches", self.num_mini_batches)?;
        check::positive("learning_rate", self.learning_rate)?;
        check::non_negative("max_grad_norm", self.max_grad_norm)?;
        self.adam.validate_within("adam")?;
        check::count("grad_shards", self.grad_shards, 1..=MAX_GRAD_SHARDS)?;
        check::count("tile_sequences", self.tile_sequences, 1..=MAX_TILE)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_pass_and_bad_values_name_the_key() {
        assert_eq!(StudentConfig::default().validate(), Ok(()));
        let cases = [
            (
                StudentConfig {
                    memory_input: ObsSlice { offset: 0, len: 0 },
                    ..StudentConfig::default()
                },
                "memory_input.len",
            ),
            (
                StudentConfig {
                    memory_layers: 0,
                    ..StudentConfig::default()
                },
                "memory_layers",
            ),
            (
                StudentConfig {
                    low_level_hidden: vec![],
                    ..StudentConfig::default()
                },
                "low_level_hidden",
            ),
            (
                StudentConfig {
                    learning_rate: f32::INFINITY,
                    ..StudentConfig::default()
                },
                "learning_rate",
            ),
            (
                StudentConfig {
                    max_grad_norm: -1.0,
                    ..StudentConfig::default()
                },
                "max_grad_norm",
            ),
        ];
        for (cfg, key) in cases {
            assert_eq!(cfg.validate().unwrap_err().key, key);
        }
        // 0 disables the gradient clip: valid.
        let unclipped = StudentConfig {
            max_grad_norm: 0.0,
            ..StudentConfig::default()
        };
        assert_eq!(unclipped.validate(), Ok(()));
    }
}
