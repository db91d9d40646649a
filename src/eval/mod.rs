//! Evaluation in simulation: the [`Policy`] interface, drivers that run one on env 0 of a
//! [`crate::env::VecEnv`] (record the experience dataset, play a rollout, evaluate the gait),
//! the gait metrics, and the figures.

mod checkpoint_policy;
mod drive;
mod error;
mod figures;
pub mod gait;
mod gait_eval;
mod march_policy;
mod measure;
mod play;
mod policy;
mod record;
mod student_policy;

pub use checkpoint_policy::{CheckpointPolicy, CheckpointPolicyError, checkpoint_file};
pub use drive::{Driver, StepOutcome, evaluation_config};
pub use error::EvalError;
pub use figures::{gait_diagram_png, velocity_tracking_png};
pub use gait::{GaitMetrics, gait_metrics};
pub use gait_eval::{EvalCommand, GaitEvalConfig, GaitReport, GaitTrace, SegmentReport, eval_gait};
pub use march_policy::MarchPolicy;
pub use measure::{default_contact_threshold, foot_contacts, measured_velocity};
pub use play::{PlayConfig, PlaySummary, play, rollout_frame};
pub use policy::{FnPolicy, Policy, RecurrentState, ZeroPolicy};
pub use record::{EXPERIENCE_SEQUENCE, RecordConfig, record_experience};
pub use student_policy::StudentActor;
