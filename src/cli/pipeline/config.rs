//! The pipeline config (configs/pipeline/*.toml): which config each stage trains with and how
//! the evaluation runs. Every key is documented in configs/pipeline/hexapod.toml.

use serde::{Deserialize, Serialize};

use crate::config::{InvalidValue, Validate, check};

/// A training stage: its config file and `--set` overrides applied on top.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct StageConfig {
    /// A config path (looked up like `--config`).
    pub config: String,
    /// `KEY=VALUE` overrides, as `--set` takes them.
    #[serde(default)]
    pub set: Vec<String>,
}

/// The experience recording.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RecordStage {
    /// Seconds driven before recording starts.
    pub warmup_s: f64,
    /// Keep a dataset during which the robot fell (`record --allow-falls`); off, a fall stops
    /// the pipeline, since the experience would teach falling.
    pub allow_falls: bool,
}

impl Default for RecordStage {
    fn default() -> Self {
        RecordStage {
            warmup_s: 1.0,
            allow_falls: false,
        }
    }
}

/// The student's evaluation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EvalStage {
    /// `eval stairs` trials per height and direction.
    pub stairs_trials: usize,
    /// `eval gait` seconds per command.
    pub gait_seconds: f64,
    /// Worker threads of the stair trials.
    pub threads: usize,
}

impl Default for EvalStage {
    fn default() -> Self {
        EvalStage {
            stairs_trials: 100,
            gait_seconds: 4.0,
            threads: 2,
        }
    }
}

/// The whole method, stage by stage.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PipelineConfig {
    pub stage1: StageConfig,
    #[serde(default)]
    pub record: RecordStage,
    /// Its `experience` and (when set) `init_from` are replaced by the pipeline's own.
    pub stage2: StageConfig,
    /// Its `teacher` is replaced by the pipeline's stage-2 run.
    pub distill: StageConfig,
    #[serde(default)]
    pub eval: EvalStage,
}

impl Validate for PipelineConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        for (name, stage) in [
            ("stage1", &self.stage1),
            ("stage2", &self.stage2),
            ("distill", &self.distill),
        ] {
            if stage.config.is_empty() {
                return Err(InvalidValue::new(
                    format!("{name}.config"),
                    "empty; name the stage's config file",
                ));
            }
            if let Some(bad) = stage.set.iter().find(|s| !s.contains('=')) {
                return Err(InvalidValue::new(
                    format!("{name}.set"),
                    format!("`{bad}` is not KEY=VALUE"),
                ));
            }
        }
        check::non_negative("record.warmup_s", self.record.warmup_s)?;
        check::at_least_one("eval.stairs_trials", self.eval.stairs_trials)?;
        check::positive("eval.gait_seconds", self.eval.gait_seconds)?;
        check::count(
            "eval.threads",
            self.eval.threads,
            1..=crate::train::MAX_THREADS,
        )?;
        Ok(())
    }
}
