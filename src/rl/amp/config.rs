//! AMP configuration (Peng et al. 2021; AMP_for_hardware's values where the paper is silent).

use serde::{Deserialize, Serialize};

use crate::nn::{Activation, AdamConfig};

/// Discriminator and AMP-update settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct AmpConfig {
    /// AMP state size (hexapod: q 18, qdot 18, base linear velocity 3, base angular velocity 3).
    pub state_dim: usize,
    /// Hidden widths of the discriminator D(s_t, s_t+1) (the paper's [1024, 512]).
    pub hidden: Vec<usize>,
    /// Hidden activation (the paper: ELU for every network).
    pub activation: Activation,
    /// Weight of the LSGAN loss E_D[(D - 1)^2] + E_pi[(D + 1)^2] (the paper's L1 has 1;
    /// AMP_for_hardware uses 0.5).
    pub lsgan_coef: f32,
    /// Gradient-penalty coefficient alpha: loss (alpha / 2) E_D ||grad_x D||^2 on expert
    /// samples (docs/learning.md, "AMP": alpha = 10).
    pub gradient_penalty_coef: f32,
    /// Adam L2 weight decay of the trunk (hidden layers).
    pub trunk_weight_decay: f32,
    /// Adam L2 weight decay of the output layer.
    pub head_weight_decay: f32,
    /// Capacity of the replay buffer of policy transitions.
    pub replay_capacity: usize,
    /// The AMP-state normalizer clips normalized values to +-this.
    pub normalizer_clip: f32,
    /// Added to the variance in the normalizer.
    pub normalizer_eps: f64,
    /// Adam moments and epsilon (the learning rate is passed per step: AMP_for_hardware
    /// shares PPO's adaptive rate).
    pub adam: AdamConfig,
    /// Gradient shards per minibatch (see `nn::shards`).
    pub grad_shards: usize,
    /// Samples per tile.
    pub tile: usize,
    /// Seed of the discriminator initialization.
    pub seed: u64,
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
        }
    }
}
