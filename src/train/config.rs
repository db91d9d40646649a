use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::env::EnvConfig;
use crate::rl::{ActorCriticConfig, PpoConfig};

/// A training run: robot, terrain, iterations, and the env, PPO and network settings. Every key
/// has a default; `configs/hexapod_stage1.toml` documents each one.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Robot config (TOML) path or built-in name.
    pub robot: String,
    /// Terrain preset; empty = the robot's flat floor.
    pub terrain: String,
    /// PPO iterations (each collects `ppo.num_steps_per_env` steps of every env, then updates).
    pub iterations: usize,
    /// Worker threads for the envs and the learner (0 = all cores).
    pub threads: usize,
    /// Seed of the policy's sampling, the minibatch shuffles and (via `env.seed`) the envs.
    pub seed: u64,
    /// Write a checkpoint every this many iterations (and at the end).
    pub checkpoint_every: usize,
    /// Start every env at a random point of its first episode (rsl_rl's
    /// `init_at_random_ep_len`), so resets spread over the iterations instead of every env
    /// timing out in the same step; each iteration then reports finished episodes.
    pub random_initial_episode_progress: bool,
    pub env: EnvConfig,
    pub ppo: PpoConfig,
    pub policy: ActorCriticConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            robot: "hexapod".into(),
            terrain: String::new(),
            iterations: 300,
            threads: 0,
            seed: 1,
            checkpoint_every: 50,
            random_initial_episode_progress: true,
            env: EnvConfig::default(),
            ppo: PpoConfig::default(),
            policy: ActorCriticConfig::default(),
        }
    }
}

impl TrainConfig {
    /// The terrain preset, when one is set.
    pub fn terrain_path(&self) -> Option<PathBuf> {
        (!self.terrain.is_empty()).then(|| PathBuf::from(&self.terrain))
    }
}
