//! The vectorized locomotion environment: N envs of one robot on one terrain, stepped in
//! rayon-parallel batches; observations, rewards, commands, resets, domain randomization.

mod collider_choice;
mod commands;
mod config;
mod env_slot;
mod gait;
mod observation;
mod randomization;
mod rewards;
mod robot_state;
mod solver_config;
mod vec_env;

pub use collider_choice::ColliderChoice;
pub use commands::{Command, wrap_angle};
pub use config::{
    CommandConfig, DEFAULT_SIM_DT, EnvConfig, GaitRewardConfig, ObsConfig, RandomizationConfig,
    RewardScales, TerminationConfig,
};
pub use env_slot::{EpisodeEnd, EpisodeSummary, env_rng};
pub use gait::{GaitClock, desired_contact};
pub use observation::{BlockSpan, ObsBlock, ObsInput, ObsLayout, ObsShape, ObsWriter};
pub use randomization::{GainDraw, ModelVariant, build_model_pool, ground_geoms};
pub use rewards::{REWARD_TERMS, RewardInput, RewardTerm, pushes_into_a_face};
pub use robot_state::RobotState;
pub use solver_config::{ConeChoice, SolverConfig};
pub use vec_env::{EnvBuffers, EnvCounters, EnvError, VecEnv};
