//! What a training stage adds to the PPO loop: reward terms of its own, an update after PPO's,
//! and metrics columns. Stage 1 adds nothing ([`PlainPpo`]); a stage with a discriminator
//! implements [`Stage`] and plugs into the same loop.

use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use crate::env::VecEnv;
use crate::rl::ActorCritic;

pub trait Stage {
    /// The stage's metrics columns (a flat struct), appended after `reward/<term>`.
    type Columns: Serialize;

    /// The names of [`Stage::Columns`]' fields as they serialize, for the CSV header.
    fn column_names(&self, env: &VecEnv) -> Vec<String>;

    /// Called after each env step, before the step is stored, with that step's rewards
    /// `[envs]` (a copy of the env's): a stage may add its own terms.
    fn shape_rewards(&mut self, _env: &VecEnv, _rewards: &mut [f32]) {}

    /// Called after each PPO update with the iteration's random stream (after PPO's draws).
    fn after_update(
        &mut self,
        env: &VecEnv,
        ac: &ActorCritic,
        rng: &mut ChaCha8Rng,
    ) -> anyhow::Result<Self::Columns>;
}

/// Stage 1: PPO on the env's rewards alone.
pub struct PlainPpo;

/// No columns.
#[derive(Debug, Clone, Copy, Default, Serialize)]
pub struct NoColumns {}

impl Stage for PlainPpo {
    type Columns = NoColumns;

    fn column_names(&self, _env: &VecEnv) -> Vec<String> {
        Vec::new()
    }

    fn after_update(
        &mut self,
        _env: &VecEnv,
        _ac: &ActorCritic,
        _rng: &mut ChaCha8Rng,
    ) -> anyhow::Result<NoColumns> {
        Ok(NoColumns {})
    }
}
