//! Evaluation in simulation: drivers that run a [`crate::policy::Policy`] on env 0 of a
//! [`crate::env::VecEnv`] (record the experience dataset, play a rollout, evaluate the gait),
//! the gait metrics, and the figures.

mod drive;
mod figures;
pub mod gait;
mod gait_eval;
mod measure;
mod play;
mod record;

pub use drive::{Driver, StepOutcome, evaluation_config};
pub use figures::{gait_diagram_png, velocity_tracking_png};
pub use gait::{GaitMetrics, gait_metrics};
pub use gait_eval::{EvalCommand, GaitEvalConfig, GaitReport, GaitTrace, SegmentReport, eval_gait};
pub use measure::{default_contact_threshold, foot_contacts, measured_velocity};
pub use play::{PlayConfig, PlaySummary, play, rollout_frame};
pub use record::{EXPERIENCE_SEQUENCE, RecordConfig, record_experience};
