//! A training checkpoint: the actor-critic's tensors, Adam's moments, and what a resume or a
//! `play` needs (iteration, robot, observation layouts, the full config) in the metadata.

use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use super::TrainConfig;
use crate::checkpoint::{self, CheckpointError, CheckpointMeta};
use crate::env::ObsLayout;
use crate::mj::TerrainCollider;
use crate::nn::ParamStore;
use crate::rl::{ActorCritic, LrSchedule, Ppo};
use crate::terrain::CurriculumState;

/// Kind tag of training checkpoints.
pub const ACTOR_CRITIC_KIND: &str = "actor_critic";
pub(super) const EXP_AVG: &str = "optimizer.exp_avg.";
pub(super) const EXP_AVG_SQ: &str = "optimizer.exp_avg_sq.";

/// Why a training checkpoint could not be used.
#[derive(Debug, thiserror::Error)]
pub enum TrainingCheckpointError {
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    #[error("checkpoint {path}: metadata key `kind` is {found:?}, expected {ACTOR_CRITIC_KIND:?}")]
    Kind { path: PathBuf, found: String },
    /// The checkpoint was trained on other observations than the env now produces.
    #[error(
        "checkpoint {path}: the {which} observation layout differs from this config's: {difference}"
    )]
    Layout {
        path: PathBuf,
        /// `actor` or `critic`.
        which: &'static str,
        difference: String,
    },
    /// The checkpoint was trained with another terrain collider than this run resolves.
    #[error(
        "checkpoint {path}: trained with terrain collider `{saved}`, this run uses `{current}` \
         (set env.terrain_collider={saved} to continue it)"
    )]
    Collider {
        path: PathBuf,
        saved: TerrainCollider,
        current: TerrainCollider,
    },
}

/// The non-tensor part of a training checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingCheckpoint {
    pub iteration: usize,
    pub robot: String,
    /// The actor's observation layout (metadata key `observation_layout`).
    pub observation_layout: ObsLayout,
    /// The critic's observation layout (metadata key `extra.critic_layout`).
    pub critic_layout: ObsLayout,
    /// The config that produced it (metadata key `config`).
    pub config: TrainConfig,
    /// The narrow phase the training envs used against heightfields, resolved from the config
    /// and the robot (metadata key `extra.terrain_collider`; checkpoints written before it
    /// was recorded read as `mujoco`, the only collider there was).
    pub terrain_collider: TerrainCollider,
    /// Every env's curriculum level and constant-yaw flag (metadata key `extra.curriculum`;
    /// absent on flat ground and in checkpoints written before it was recorded).
    pub curriculum: Option<CurriculumState>,
}

/// Metadata key `extra` of a training checkpoint; `L` is the critic's layout, read as JSON
/// first so that its errors name `extra.critic_layout`.
#[derive(Debug, Serialize, Deserialize)]
struct Extra<L> {
    iteration: usize,
    robot: String,
    critic_layout: L,
    adam_steps: u64,
    learning_rate: f32,
    #[serde(default)]
    terrain_collider: TerrainCollider,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    curriculum: Option<CurriculumState>,
}

pub(super) fn moment_store(like: &ParamStore, values: &[f32]) -> ParamStore {
    let mut store = like.clone();
    store.values_mut().copy_from_slice(values);
    store
}

pub(super) fn to_json<T: Serialize>(
    path: &Path,
    key: &str,
    value: &T,
) -> Result<serde_json::Value, CheckpointError> {
    serde_json::to_value(value).map_err(|source| CheckpointError::BadMetadata {
        path: path.to_path_buf(),
        key: key.into(),
        source,
    })
}

pub(super) fn from_json<T: DeserializeOwned>(
    path: &Path,
    key: &str,
    value: &serde_json::Value,
) -> Result<T, CheckpointError> {
    T::deserialize(value).map_err(|source| CheckpointError::BadMetadata {
        path: path.to_path_buf(),
        key: key.into(),
        source,
    })
}

/// Writes the checkpoint atomically.
pub fn save_training_checkpoint(
    path: &Path,
    ac: &ActorCritic,
    ppo: &Ppo,
    state: &TrainingCheckpoint,
) -> Result<(), CheckpointError> {
    let (m, v) = ppo.optimizer().moments();
    let m = moment_store(&ac.params, m);
    let v = moment_store(&ac.params, v);
    let stores = [("", &ac.params), (EXP_AVG, &m), (EXP_AVG_SQ, &v)];
    let mut meta = CheckpointMeta::new(ACTOR_CRITIC_KIND, &stores);
    meta.observation_layout = to_json(path, "observation_layout", &state.observation_layout)?;
    meta.config = to_json(path, "config", &state.config)?;
    let extra = Extra {
        iteration: state.iteration,
        robot: state.robot.clone(),
        critic_layout: &state.critic_layout,
        adam_steps: ppo.optimizer().steps(),
        learning_rate: ppo.learning_rate,
        terrain_collider: state.terrain_collider,
        curriculum: state.curriculum.clone(),
    };
    meta.extra = to_json(path, "extra", &extra)?;
    checkpoint::save(path, &stores, &meta)
}

/// Reads the actor-critic's tensors into `ac`; returns the metadata and Adam's moments.
fn load_tensors(
    path: &Path,
    ac: &mut ActorCritic,
) -> Result<(CheckpointMeta, ParamStore, ParamStore), CheckpointError> {
    let mut m = ac.params.clone();
    let mut v = ac.params.clone();
    let meta = {
        let mut stores = [
            ("", &mut ac.params),
            (EXP_AVG, &mut m),
            (EXP_AVG_SQ, &mut v),
        ];
        checkpoint::load(path, &mut stores)?
    };
    Ok((meta, m, v))
}

/// Loads tensors and optimizer state into `ac` and `ppo` (built from the same config).
pub fn load_training_checkpoint(
    path: &Path,
    ac: &mut ActorCritic,
    ppo: &mut Ppo,
) -> Result<TrainingCheckpoint, TrainingCheckpointError> {
    let (meta, m, v) = load_tensors(path, ac)?;
    let (state, optimizer) = describe(path, &meta)?;
    ppo.optimizer_mut()
        .set_state(m.values(), v.values(), optimizer.adam_steps);
    // The adaptive schedule's current rate is state; a fixed rate is configuration, so a
    // `--set ppo.learning_rate=...` on resume takes effect.
    if ppo.cfg.schedule == LrSchedule::Adaptive {
        ppo.learning_rate = optimizer.learning_rate;
    }
    Ok(state)
}

/// Loads only the policy tensors (for `play`, `record`, `eval`).
pub fn load_policy_checkpoint(
    path: &Path,
    ac: &mut ActorCritic,
) -> Result<TrainingCheckpoint, TrainingCheckpointError> {
    let (meta, _, _) = load_tensors(path, ac)?;
    Ok(describe(path, &meta)?.0)
}

/// The metadata of a training checkpoint, without loading tensors.
pub fn read_training_metadata(path: &Path) -> Result<TrainingCheckpoint, TrainingCheckpointError> {
    let meta = checkpoint::load_metadata(path)?;
    Ok(describe(path, &meta)?.0)
}

/// Adam's state as the metadata records it.
struct OptimizerState {
    adam_steps: u64,
    learning_rate: f32,
}

fn describe(
    path: &Path,
    meta: &CheckpointMeta,
) -> Result<(TrainingCheckpoint, OptimizerState), TrainingCheckpointError> {
    if meta.kind != ACTOR_CRITIC_KIND {
        return Err(TrainingCheckpointError::Kind {
            path: path.to_path_buf(),
            found: meta.kind.clone(),
        });
    }
    let extra: Extra<serde_json::Value> = from_json(path, "extra", &meta.extra)?;
    let state = TrainingCheckpoint {
        iteration: extra.iteration,
        robot: extra.robot,
        observation_layout: from_json(path, "observation_layout", &meta.observation_layout)?,
        critic_layout: from_json(path, "extra.critic_layout", &extra.critic_layout)?,
        config: from_json(path, "config", &meta.config)?,
        terrain_collider: extra.terrain_collider,
        curriculum: extra.curriculum,
    };
    let optimizer = OptimizerState {
        adam_steps: extra.adam_steps,
        learning_rate: extra.learning_rate,
    };
    Ok((state, optimizer))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metadata_without_a_collider_reads_as_mujoco() {
        let old = serde_json::json!({
            "iteration": 3,
            "robot": "hexapod",
            "critic_layout": null,
            "adam_steps": 12,
            "learning_rate": 0.001,
        });
        let extra: Extra<serde_json::Value> = serde_json::from_value(old.clone()).unwrap();
        assert_eq!(extra.terrain_collider, TerrainCollider::Mujoco);
        let mut new = old;
        new["terrain_collider"] = "exact".into();
        let extra: Extra<serde_json::Value> = serde_json::from_value(new.clone()).unwrap();
        assert_eq!(extra.terrain_collider, TerrainCollider::Exact);
        new["terrain_collider"] = "prisms".into();
        let err = from_json::<Extra<serde_json::Value>>(Path::new("c.safetensors"), "extra", &new)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("c.safetensors") && err.contains("prisms"),
            "{err}"
        );
    }
}
