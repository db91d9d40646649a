//! A training checkpoint: the actor-critic's tensors, Adam's moments, and what a resume or a
//! `play` needs (iteration, robot, observation layouts, the full config) in the metadata.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::checkpoint::{self, CheckpointError, CheckpointMeta};
use crate::nn::ParamStore;
use crate::rl::{ActorCritic, LrSchedule, Ppo};

/// Kind tag of training checkpoints.
pub const ACTOR_CRITIC_KIND: &str = "actor_critic";
const EXP_AVG: &str = "optimizer.exp_avg.";
const EXP_AVG_SQ: &str = "optimizer.exp_avg_sq.";

/// The non-tensor part of a training checkpoint.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrainingCheckpoint {
    pub iteration: usize,
    pub robot: String,
    /// The actor's observation layout (`ObsLayout` as JSON).
    pub observation_layout: serde_json::Value,
    /// The critic's observation layout.
    pub critic_layout: serde_json::Value,
    /// The `TrainConfig` that produced it.
    pub config: serde_json::Value,
}

#[derive(Debug, Serialize, Deserialize)]
struct Extra {
    iteration: usize,
    robot: String,
    critic_layout: serde_json::Value,
    adam_steps: u64,
    learning_rate: f32,
}

fn moment_store(like: &ParamStore, values: &[f32]) -> ParamStore {
    let mut store = like.clone();
    store.values_mut().copy_from_slice(values);
    store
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
    meta.observation_layout = state.observation_layout.clone();
    meta.config = state.config.clone();
    meta.extra = serde_json::to_value(Extra {
        iteration: state.iteration,
        robot: state.robot.clone(),
        critic_layout: state.critic_layout.clone(),
        adam_steps: ppo.optimizer().steps(),
        learning_rate: ppo.learning_rate,
    })
    .expect("plain data serializes");
    checkpoint::save(path, &stores, &meta)
}

/// Reads the actor-critic's tensors into `ac`; returns the metadata and Adam's moments.
fn load_tensors(
    path: &Path,
    ac: &mut ActorCritic,
) -> anyhow::Result<(CheckpointMeta, ParamStore, ParamStore)> {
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
) -> anyhow::Result<TrainingCheckpoint> {
    let (meta, m, v) = load_tensors(path, ac)?;
    let state = describe(path, &meta)?;
    let extra = extra_of(path, &meta)?;
    ppo.optimizer_mut()
        .set_state(m.values(), v.values(), extra.adam_steps);
    // The adaptive schedule's current rate is state; a fixed rate is configuration, so a
    // `--set ppo.learning_rate=...` on resume takes effect.
    if ppo.cfg.schedule == LrSchedule::Adaptive {
        ppo.learning_rate = extra.learning_rate;
    }
    Ok(state)
}

/// Loads only the policy tensors (for `play`, `record`, `eval`).
pub fn load_policy_checkpoint(
    path: &Path,
    ac: &mut ActorCritic,
) -> anyhow::Result<TrainingCheckpoint> {
    let (meta, _, _) = load_tensors(path, ac)?;
    describe(path, &meta)
}

fn extra_of(path: &Path, meta: &CheckpointMeta) -> anyhow::Result<Extra> {
    serde_json::from_value(meta.extra.clone())
        .map_err(|e| anyhow::anyhow!("{}: metadata key `extra`: {e}", path.display()))
}

/// The metadata of a training checkpoint, without loading tensors.
pub fn read_training_metadata(path: &Path) -> anyhow::Result<TrainingCheckpoint> {
    let meta = checkpoint::load_metadata(path)?;
    describe(path, &meta)
}

fn describe(path: &Path, meta: &CheckpointMeta) -> anyhow::Result<TrainingCheckpoint> {
    anyhow::ensure!(
        meta.kind == ACTOR_CRITIC_KIND,
        "{}: metadata key `kind` is {:?}, expected {ACTOR_CRITIC_KIND:?}",
        path.display(),
        meta.kind
    );
    let extra = extra_of(path, meta)?;
    Ok(TrainingCheckpoint {
        iteration: extra.iteration,
        robot: extra.robot,
        observation_layout: meta.observation_layout.clone(),
        critic_layout: extra.critic_layout,
        config: meta.config.clone(),
    })
}
