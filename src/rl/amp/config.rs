//! AMP configuration (Peng et al. 2021; AMP_for_hardware's values where the paper is silent).

use serde::{Deserialize, Serialize};

use crate::config::{InvalidValue, Validate, check};
use crate::nn::{Activation, AdamConfig};
use crate::rl::config::{MAX_GRAD_SHARDS, MAX_TILE, MAX_WIDTH};

/// Discriminator and AMP-update settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AmpConfig {
    /// AMP state size (hexapod: q 18, qdot 18, base linear velocity 3, base angular velocity 3).
    /// At least 1. Training sets it from the robot (the env's AMP layout).
    pub state_dim: usize,
    /// Hidden widths of the discriminator D(s_t, s_t+1) (the paper's [1024, 512]); at least one
    /// layer, widths 1 to 16384.
    pub hidden: Vec<usize>,
    /// Hidden activation (the paper: ELU for every network).
    pub activation: Activation,
    /// Weight of the LSGAN loss E_D[(D - 1)^2] + E_pi[(D + 1)^2] (the paper's L1 has 1;
    /// AMP_for_hardware uses 0.5); not negative.
    pub lsgan_coef: f32,
    /// Gradient-penalty coefficient alpha: loss (alpha / 2) E_D ||grad_x D||^2 on expert
    /// samples (docs/learning.md, "AMP": alpha = 10); not negative.
    pub gradient_penalty_coef: f32,
    /// Adam L2 weight decay of the trunk (hidden layers); not negative.
    pub trunk_weight_decay: f32,
    /// Adam L2 weight decay of the output layer; not negative.
    pub head_weight_decay: f32,
    /// Capacity of the replay buffer of policy transitions; at least 1.
    pub replay_capacity: usize,
    /// The AMP-state normalizer clips normalized values to +-this; positive.
    pub normalizer_clip: f32,
    /// Added to the variance in the normalizer; positive.
    pub normalizer_eps: f64,
    /// Adam moments and epsilon (the learning rate is passed per step: AMP_for_hardware
    /// shares PPO's adaptive rate).
    pub adam: AdamConfig,
    /// Gradient shards per minibatch (see `nn::shards`); 1 to 4096.
    pub grad_shards: usize,
    /// Samples per tile; 1 to 65536.
    pub tile: usize,
    /// Seed of the discriminator initialization.
    pub seed: u64,
    /// Policy transitions (from the replay buffer) and as many expert transitions per
    /// discriminator minibatch; at least 1.
    pub batch_size: usize,
    /// Discriminator minibatch steps after each PPO update; at least 1. AMP_for_hardware takes
    /// one per PPO minibatch (epochs x minibatches); docs/learning.md, "AMP schedule", has what
    /// fewer cost in time and style.
    pub updates_per_iteration: usize,
    /// Adam learning rate of the discriminator; 0 shares PPO's current (adaptive) rate, as
    /// AMP_for_hardware does. Not negative.
    pub learning_rate: f32,
}

impl Default for AmpConfig {
    fn default() -> Self {
        Self {
            state_dim: 42,
            hidden: vec![1024, 512],
            activation: Activation::Elu,
            lsgan_coef: 1.0,
            gradient_penalty_coef: 10.0,
            trunk_weight_decay: 1e-3,
            head_weight_decay: 1e-1,
            replay_capacity: 1_000_000,
            normalizer_clip: 10.0,
            normalizer_eps: 1e-4,
            adam: AdamConfig::default(),
            grad_shards: 16,
            tile: 128,
            seed: 0,
            batch_size: 4096,
            updates_per_iteration: 4,
            learning_rate: 1e-4,
        }
    }
}

impl Validate for AmpConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        check::count("state_dim", self.state_dim, 1..=MAX_WIDTH)?;
        check::widths("hidden", &self.hidden, MAX_WIDTH)?;
        for (key, coef) in [
            ("lsgan_coef", self.lsgan_coef),
            ("gradient_penalty_coef", self.gradient_penalty_coef),
            ("trunk_weight_decay", self.trunk_weight_decay),
            ("head_weight_decay", self.head_weight_decay),
        ] {
            check::non_negative(key, coef)?;
        }
        check::at_least_one("replay_capacity", self.replay_capacity)?;
        check::positive("normalizer_clip", self.normalizer_clip)?;
        check::positive("normalizer_eps", self.normalizer_eps)?;
        self.adam.validate_within("adam")?;
        check::count("grad_shards", self.grad_shards, 1..=MAX_GRAD_SHARDS)?;
        check::count("tile", self.tile, 1..=MAX_TILE)?;
        check::at_least_one("batch_size", self.batch_size)?;
        check::at_least_one("updates_per_iteration", self.updates_per_iteration)?;
        check::non_negative("learning_rate", self.learning_rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_pass_and_bad_values_name_the_key() {
        assert_eq!(AmpConfig::default().validate(), Ok(()));
        let cases = [
            (
                AmpConfig {
                    hidden: vec![1024, 0],
                    ..AmpConfig::default()
                },
                "hidden",
            ),
            (
                AmpConfig {
                    gradient_penalty_coef: -10.0,
                    ..AmpConfig::default()
                },
                "gradient_penalty_coef",
            ),
            (
                AmpConfig {
                    normalizer_eps: f64::NAN,
                    ..AmpConfig::default()
                },
                "normalizer_eps",
            ),
            (
                AmpConfig {
                    replay_capacity: 0,
                    ..AmpConfig::default()
                },
                "replay_capacity",
            ),
            (
                AmpConfig {
                    adam: AdamConfig {
                        beta2: 1.0,
                        ..AdamConfig::default()
                    },
                    ..AmpConfig::default()
                },
                "adam.beta2",
            ),
        ];
        for (cfg, key) in cases {
            assert_eq!(cfg.validate().unwrap_err().key, key);
        }
    }
}
