//! The env the trial verbs (`eval stairs`, `eval terrain`) drive: the policy's own training
//! config (observations, scales, robot) on the verb's terrain, one env per trial of a batch.

use std::path::Path;

use anyhow::Context;

use crate::cli::policy_source::PolicySource;
use crate::env::VecEnv;
use crate::eval::evaluation_config;

/// The most envs one batch of trials runs at once.
pub const MAX_BATCH: usize = 512;

/// An evaluation env of `batch` envs on `terrain` (a preset path), stepping with `threads`
/// workers. A policy with memory gets one env: it runs its trials one after another.
pub fn trial_env(
    source: &PolicySource,
    terrain: &Path,
    batch: usize,
    threads: usize,
) -> anyhow::Result<VecEnv> {
    let cfg = evaluation_config(&source.env);
    let memoryless = source.policy.is_memoryless();
    trial_env_with(
        &source.robot_config,
        &source.name,
        cfg,
        memoryless,
        terrain,
        batch,
        threads,
    )
}

/// [`trial_env`] for the robot `robot_config` from the evaluation config `cfg`; `memoryless`:
/// whether the driven policy (named `name` in errors) may act for many envs in turn.
pub fn trial_env_with(
    robot_config: &Path,
    name: &str,
    mut cfg: crate::env::EnvConfig,
    memoryless: bool,
    terrain: &Path,
    batch: usize,
    threads: usize,
) -> anyhow::Result<VecEnv> {
    cfg.num_envs = if memoryless {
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
