//! Reinforcement learning: rollout storage, GAE, PPO; AMP and the student come with their own
//! modules.

pub mod actor_critic;
pub mod amp;
pub mod config;
pub mod gae;
pub mod ppo;
pub mod ppo_loss;
pub mod storage;
pub mod student;

pub use actor_critic::{AcTape, ActWorkspace, ActorCritic, PolicyOutput};
pub use config::{ActorCriticConfig, EncodersConfig, LrSchedule, MAX_TILE, ObsSlice, PpoConfig};
pub use gae::{compute_gae, normalize_advantages};
pub use ppo::{Ppo, UpdateStats};
pub use storage::{RolloutStorage, StepRecord, StorageError};
