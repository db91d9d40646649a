//! A student checkpoint (`kind = "student"`): the student's tensors, Adam's moments, and what
//! `eval`, `play` and a resume need in the metadata (docs/checkpoint.md, "Student checkpoints").
//! A weights-only file (`gaitforge export --weights`) drops Adam's moments, two thirds of the
//! bytes: everything but a resume reads it.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::super::checkpoint::{EXP_AVG, EXP_AVG_SQ, from_json, moment_store, to_json};
use super::DistillConfig;
use crate::checkpoint::{self, CheckpointError, CheckpointMeta};
use crate::env::{EnvConfig, ObsLayout};
use crate::mj::TerrainCollider;
use crate::rl::student::{StudentPolicy, StudentTrainer};
use crate::terrain::CurriculumState;

/// Kind tag of student checkpoints.
pub const STUDENT_KIND: &str = "student";

/// Why a student checkpoint could not be used.
#[derive(Debug, thiserror::Error)]
pub enum StudentCheckpointError {
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error("checkpoint {path}: metadata key `kind` is {found:?}, expected {STUDENT_KIND:?}")]
    Kind { path: PathBuf, found: String },
    #[error(
        "checkpoint {path} holds the student's weights only (no optimizer state): `play`, \
         `eval` and `export` read it, but a distillation cannot resume from it"
    )]
    WeightsOnly { path: PathBuf },
}

/// The non-tensor part of a student checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StudentCheckpoint {
    pub iteration: usize,
    pub robot: String,
    /// The observation the student reads its slices from: the teacher's actor observation
    /// (metadata key `observation_layout`).
    pub observation_layout: ObsLayout,
    /// The resolved distillation config (metadata key `config`).
    pub config: DistillConfig,
    /// The env settings the student ran in, the teacher's (metadata key `extra.env`).
    pub env: EnvConfig,
    /// The teacher's checkpoint (metadata key `extra.teacher`).
    pub teacher: String,
    pub terrain_collider: TerrainCollider,
    /// Every env's curriculum level (metadata key `extra.curriculum`; absent on flat ground).
    pub curriculum: Option<CurriculumState>,
}

#[derive(Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Extra {
    iteration: usize,
    robot: String,
    env: EnvConfig,
    teacher: String,
    terrain_collider: TerrainCollider,
    adam_steps: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    curriculum: Option<CurriculumState>,
}

/// Writes the student and its optimizer atomically.
pub fn save_student_checkpoint(
    path: &Path,
    trainer: &StudentTrainer,
    state: &StudentCheckpoint,
) -> Result<(), CheckpointError> {
    let params = &trainer.policy.params;
    let (m, v) = trainer.optimizer().moments();
    let (m, v) = (moment_store(params, m), moment_store(params, v));
    let stores = [("", params), (EXP_AVG, &m), (EXP_AVG_SQ, &v)];
    let meta = student_meta(path, &stores, state, trainer.optimizer().steps())?;
    checkpoint::save(path, &stores, &meta)
}

/// Writes the student's weights alone atomically: a file to ship, evaluate and export.
pub fn save_student_weights(
    path: &Path,
    policy: &StudentPolicy,
    state: &StudentCheckpoint,
) -> Result<(), CheckpointError> {
    let stores = [("", &policy.params)];
    let meta = student_meta(path, &stores, state, 0)?;
    checkpoint::save(path, &stores, &meta)
}

fn student_meta(
    path: &Path,
    stores: &[(&str, &crate::nn::ParamStore)],
    state: &StudentCheckpoint,
    adam_steps: u64,
) -> Result<CheckpointMeta, CheckpointError> {
    let mut meta = CheckpointMeta::new(STUDENT_KIND, stores);
    meta.observation_layout = to_json(path, "observation_layout", &state.observation_layout)?;
    meta.config = to_json(path, "config", &state.config)?;
    let extra = Extra {
        iteration: state.iteration,
        robot: state.robot.clone(),
        env: state.env.clone(),
        teacher: state.teacher.clone(),
        terrain_collider: state.terrain_collider,
        adam_steps,
        curriculum: state.curriculum.clone(),
    };
    meta.extra = to_json(path, "extra", &extra)?;
    Ok(meta)
}

/// Whether the file carries Adam's moments (a training checkpoint, not weights only).
fn has_optimizer(meta: &CheckpointMeta) -> bool {
    meta.shapes.keys().any(|k| k.starts_with(EXP_AVG))
}

fn describe(
    path: &Path,
    meta: &CheckpointMeta,
) -> Result<(StudentCheckpoint, u64), StudentCheckpointError> {
    if meta.kind != STUDENT_KIND {
        return Err(StudentCheckpointError::Kind {
            path: path.to_path_buf(),
            found: meta.kind.clone(),
        });
    }
    let extra: Extra = from_json(path, "extra", &meta.extra)?;
    let state = StudentCheckpoint {
        iteration: extra.iteration,
        robot: extra.robot,
        observation_layout: from_json(path, "observation_layout", &meta.observation_layout)?,
        config: from_json(path, "config", &meta.config)?,
        env: extra.env,
        teacher: extra.teacher,
        terrain_collider: extra.terrain_collider,
        curriculum: extra.curriculum,
    };
    Ok((state, extra.adam_steps))
}

/// The metadata of a student checkpoint, without its tensors.
pub fn read_student_metadata(path: &Path) -> Result<StudentCheckpoint, StudentCheckpointError> {
    let meta = checkpoint::load_metadata(path)?;
    Ok(describe(path, &meta)?.0)
}

/// The student network of a checkpoint, for `eval` and `play`.
pub fn load_student_policy(
    path: &Path,
    act_dim: usize,
) -> Result<(StudentPolicy, StudentCheckpoint), StudentCheckpointError> {
    let meta = checkpoint::load_metadata(path)?;
    let state = describe(path, &meta)?.0;
    let mut policy = StudentPolicy::new(
        &state.config.student,
        state.observation_layout.size,
        act_dim,
    );
    if has_optimizer(&meta) {
        let mut m = policy.params.clone();
        let mut v = policy.params.clone();
        checkpoint::load(
            path,
            &mut [
                ("", &mut policy.params),
                (EXP_AVG, &mut m),
                (EXP_AVG_SQ, &mut v),
            ],
        )?;
    } else {
        checkpoint::load(path, &mut [("", &mut policy.params)])?;
    }
    Ok((policy, state))
}

/// Loads the student and its optimizer into `trainer` (built from the same config), for a
/// resume.
pub fn load_student_checkpoint(
    path: &Path,
    trainer: &mut StudentTrainer,
) -> Result<StudentCheckpoint, StudentCheckpointError> {
    if !has_optimizer(&checkpoint::load_metadata(path)?) {
        return Err(StudentCheckpointError::WeightsOnly {
            path: path.to_path_buf(),
        });
    }
    let mut m = trainer.policy.params.clone();
    let mut v = trainer.policy.params.clone();
    let meta = checkpoint::load(
        path,
        &mut [
            ("", &mut trainer.policy.params),
            (EXP_AVG, &mut m),
            (EXP_AVG_SQ, &mut v),
        ],
    )?;
    let (state, steps) = describe(path, &meta)?;
    trainer
        .optimizer_mut()
        .set_state(m.values(), v.values(), steps);
    Ok(state)
}
