//! The env the trial verbs (`eval stairs`, `eval terrain`) drive: the policy's own training
//! config (observations, scales, robot) on the verb's terrain, one env per trial of a batch.

use std::path::Path;

use anyhow::Context;

use crate::cli::policy_source::PolicySource;
use crate::env::VecEnv;
use crate::eval::{Policy, evaluation_config};

/// The most envs one batch of trials runs at once.
pub const MAX_BATCH: usize = 512;

/// An evaluation env of `batch` envs on `terrain` (a preset path), stepping with `threads`
/// workers. A policy with memory that cannot act as a batch gets one env: it runs its trials
/// one after another.
pub fn trial_env(
    source: &PolicySource,
    terrain: &Path,
    batch: usize,
    threads: usize,
) -> anyhow::Result<VecEnv> {
    let cfg = evaluation_config(&source.env);
    trial_env_with(
        &source.robot_config,
        &source.name,
        cfg,
        batchable(source.policy.as_ref()),
        terrain,
        batch,
        threads,
    )
}

/// Whether `policy` can drive many envs of one batch: without memory, or as a batch with a
/// memory per env.
pub fn batchable(policy: &dyn Policy) -> bool {
    policy.is_memoryless() || policy.batch(1).is_some()
}

/// [`trial_env`] for the robot `robot_config` from the evaluation config `cfg`; `batchable`:
/// whether the driven policy (named `name` in errors) may drive many envs ([`batchable`]).
pub fn trial_env_with(
    robot_config: &Path,
    name: &str,
    mut cfg: crate::env::EnvConfig,
    batchable: bool,
    terrain: &Path,
    batch: usize,
    threads: usize,
) -> anyhow::Result<VecEnv> {
    cfg.num_envs = if batchable {
        batch.clamp(1, MAX_BATCH)
    } else {
        1
    };
    VecEnv::new(robot_config, Some(terrain), cfg, threads).with_context(|| {
        format!(
            "building the evaluation env for {name} on {}",
            terrain.display()
        )
    })
}
