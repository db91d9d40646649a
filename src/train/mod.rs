//! Training runs: config, the PPO loop, metrics and checkpoints.

mod amp_stage;
mod bookkeeping;
mod checkpoint;
mod config;
mod csv_record;
pub mod distill;
mod finish;
mod iteration_row;
mod layout_check;
mod level_columns;
mod metrics;
mod progress;
mod ranks;
mod rollout;
mod run_state;
mod stage;
mod trainer;
mod update;
mod warm_start;

pub use amp_stage::{AMP_STATE_FILE, AmpColumns, AmpStage, load_expert};
pub use checkpoint::{
    ACTOR_CRITIC_KIND, TrainingCheckpoint, TrainingCheckpointError, load_policy_checkpoint,
    load_training_checkpoint, read_training_metadata, save_training_checkpoint,
};
pub use config::{MAX_THREADS, TrainConfig};
pub use csv_record::{Record, RecordError, to_record};
pub use finish::FinishConfig;
pub use iteration_row::{IterationRow, RewardTerms};
pub use layout_check::{check_collider, check_layouts};
pub use level_columns::LevelColumns;
pub use metrics::{Continued, MetricsCsv, MetricsError};
pub use trainer::{
    CHECKPOINT_FILE, CONFIG_FILE, METRICS_FILE, RunOptions, TrainOutcome, train, train_as,
};
pub use warm_start::warm_start;
