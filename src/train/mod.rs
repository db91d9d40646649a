//! Training runs: config, the PPO loop, metrics and checkpoints.

mod checkpoint;
mod checkpoint_policy;
mod config;
mod metrics;
mod trainer;

pub use checkpoint::{
    ACTOR_CRITIC_KIND, TrainingCheckpoint, load_policy_checkpoint, load_training_checkpoint,
    read_training_metadata, save_training_checkpoint,
};
pub use checkpoint_policy::{CheckpointPolicy, checkpoint_file, checkpoint_policy_source};
pub use config::TrainConfig;
pub use metrics::MetricsCsv;
pub use trainer::{CHECKPOINT_FILE, CONFIG_FILE, METRICS_FILE, RunOptions, TrainOutcome, train};
