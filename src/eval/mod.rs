//! Evaluation in simulation: the [`Policy`] interface, drivers that run one on env 0 of a
//! [`crate::env::VecEnv`] (record the experience dataset, play a rollout, evaluate the gait),
//! trials run on many envs at once (the stair and terrain tests), the gait metrics, and the
//! figures.

mod binomial;
mod checkpoint_policy;
mod clips;
mod drive;
mod error;
mod figures;
pub mod gait;
mod gait_eval;
mod heatmap;
mod level_curves;
mod march_policy;
mod measure;
mod paper_report;
mod play;
mod policy;
mod record;
mod sim2sim;
mod sine_figure;
mod sine_tracking;
mod stairs;
mod stairs_trials;
mod stall;
mod student_policy;
mod terrain_eval;
mod trials;

pub use binomial::{Z95, wilson_interval};
pub use checkpoint_policy::{CheckpointPolicy, CheckpointPolicyError, checkpoint_file};
pub use clips::{ClipId, ClipInfo, Clips};
pub use drive::{Driver, StepOutcome, evaluation_config};
pub use error::EvalError;
pub use figures::{gait_diagram_png, velocity_tracking_png};
pub use gait::{GaitMetrics, gait_metrics};
pub use gait_eval::{
    EvalCommand, GaitEvalConfig, GaitReport, GaitTrace, SegmentReport, eval_gait, eval_gait_filmed,
};
pub use heatmap::{success_colour, success_heatmap_png};
pub use level_curves::{
    LEVEL_PREFIX, LevelCurves, LevelCurvesError, level_curves_png, read_level_curves,
};
pub use march_policy::MarchPolicy;
pub use measure::{default_contact_threshold, foot_contacts, measured_velocity};
pub use paper_report::{
    Claim, PaperRun, PaperSummary, Rate, SineSummary, Verdict, check_claims, is_tripod,
    render_report,
};
pub use play::{PlayConfig, PlaySummary, play, rollout_frame};
pub use policy::{BatchPolicy, FnPolicy, Policy, RecurrentState, ZeroPolicy};
pub use record::{EXPERIENCE_SEQUENCE, RecordConfig, record_experience};
pub use sim2sim::{DelayedObservation, Sim2SimRow, Sim2SimSetting, sim2sim_settings};
pub use sine_figure::sine_signals_png;
pub use sine_tracking::{
    Oscillation, SineSegment, SineSegmentReport, SineTrace, SineTrackingConfig, SineTrackingReport,
    eval_sine_tracking, highpass,
};
pub use stairs::{
    Direction, Flight, StairTile, StairsCell, StairsDiagram, StairsError, StairsEvalConfig,
    StairsGait, StairsReport, StairsSuccess, eval_stairs, eval_stairs_filmed, stair_tiles,
};
pub use stairs_trials::{StairsTrial, TRIALS_CSV_HEADER, trials_csv};
pub use student_policy::StudentActor;
pub use terrain_eval::{
    TerrainCell, TerrainEvalConfig, TerrainEvalError, TerrainReport, eval_terrain,
};
pub use trials::{
    FilmedTrials, Goal, Trial, TrialEnd, TrialOutcome, run_trials, run_trials_filmed,
    success_fraction,
};
