//! What a training stage adds to the PPO loop: reward terms of its own, an update after PPO's,
//! metrics columns, and state a checkpoint keeps. Stage 1 adds nothing ([`PlainPpo`]); stage 2's
//! discriminator ([`super::amp_stage::AmpStage`]) plugs into the same loop.

use std::path::Path;

use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::env::VecEnv;
use crate::rl::{ActorCritic, Ppo};

pub trait Stage {
    /// The stage's metrics columns (a flat struct), appended after the base columns.
    type Columns: Serialize;

    /// The names of [`Stage::Columns`]' fields as they serialize, for the CSV header.
    fn column_names(&self) -> Vec<String>;

    /// Called after each env step, before the step is stored, with that step's rewards
    /// `[envs]` (a copy of the env's): a stage may add its own terms.
    fn shape_rewards(&mut self, _env: &VecEnv, _rewards: &mut [f32]) {}

    /// Called after each PPO update with the iteration's random stream (after PPO's draws).
    fn after_update(
        &mut self,
        env: &VecEnv,
        ac: &ActorCritic,
        ppo: &Ppo,
        rng: &mut ChaCha8Rng,
    ) -> anyhow::Result<Self::Columns>;

    /// A line worth the user's attention after an iteration (e.g. a saturated discriminator).
    fn warning(&mut self) -> Option<String> {
        None
    }

    /// Writes the stage's state for iteration `iteration` into the run folder `dir`, next to
    /// the checkpoint.
    fn save(&self, _dir: &Path, _iteration: usize) -> anyhow::Result<()> {
        Ok(())
    }

    /// Instead of [`Stage::resume`], on `--resume --new-discriminator`: the stage keeps the
    /// state it was built with; `env` has just been reset where the checkpoint left its envs.
    fn restart(&mut self, _env: &VecEnv) -> anyhow::Result<()> {
        anyhow::bail!(
            "--new-discriminator: this run has no discriminator (its config sets no `experience`)"
        )
    }

    /// Reads back what [`Stage::save`] wrote for `iteration` (on `--resume`); `env` has just
    /// been reset where the checkpoint left its envs.
    fn resume(&mut self, _dir: &Path, _iteration: usize, _env: &VecEnv) -> anyhow::Result<()> {
        Ok(())
    }
}

/// Stage 1: PPO on the env's rewards alone.
pub struct PlainPpo;

/// No columns.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct NoColumns {}

impl Stage for PlainPpo {
    type Columns = NoColumns;

    fn column_names(&self) -> Vec<String> {
        Vec::new()
    }

    fn after_update(
        &mut self,
        _env: &VecEnv,
        _ac: &ActorCritic,
        _ppo: &Ppo,
        _rng: &mut ChaCha8Rng,
    ) -> anyhow::Result<NoColumns> {
        Ok(NoColumns {})
    }
}
