//! Bookkeeping after each update: the metrics row, progress, and checkpoints on schedule.

use std::path::{Path, PathBuf};

use anyhow::Context;
use serde::Serialize;

use super::TrainConfig;
use super::checkpoint::{TrainingCheckpoint, save_training_checkpoint};
use super::iteration_row::{IterationRow, RewardTerms};
use super::level_columns::LevelColumns;
use super::metrics::MetricsCsv;
use super::progress::Progress;
use super::rollout::RolloutSummary;
use super::run_state::RunState;
use super::stage::Stage;
use super::update::UpdateSummary;
use crate::env::VecEnv;
use crate::rl::{ActorCritic, Ppo};

/// Writes the run's checkpoint: the metadata except the iteration and the curriculum is fixed
/// for a run.
pub struct CheckpointWriter {
    pub path: PathBuf,
    template: TrainingCheckpoint,
}

impl CheckpointWriter {
    pub fn new(path: PathBuf, env: &VecEnv, cfg: &TrainConfig) -> Self {
        CheckpointWriter {
            path,
            template: TrainingCheckpoint {
                iteration: 0,
                robot: env.robot().config.name.clone(),
                observation_layout: env.actor_layout.clone(),
                critic_layout: env.critic_layout.clone(),
                config: cfg.clone(),
                terrain_collider: env.terrain_collider(),
                curriculum: None,
            },
        }
    }

    /// Writes the stage's state, then the checkpoint (each atomically), for `iteration`.
    pub fn save(
        &self,
        env: &VecEnv,
        ac: &ActorCritic,
        ppo: &Ppo,
        stage: &impl Stage,
        iteration: usize,
    ) -> anyhow::Result<()> {
        let dir = self.path.parent().unwrap_or(Path::new("."));
        stage.save(dir, iteration)?;
        let state = TrainingCheckpoint {
            iteration,
            curriculum: env.curriculum_state(),
            ..self.template.clone()
        };
        save_training_checkpoint(&self.path, ac, ppo, &state)
            .with_context(|| format!("writing the checkpoint {}", self.path.display()))
    }
}

/// A metrics row: the base columns, the curriculum's, then the stage's.
#[derive(Serialize)]
struct StageRow<'a, C> {
    #[serde(flatten)]
    base: &'a IterationRow,
    #[serde(flatten)]
    levels: &'a LevelColumns,
    #[serde(flatten)]
    stage: &'a C,
}

pub struct Bookkeeping {
    pub metrics: MetricsCsv,
    pub checkpoints: CheckpointWriter,
    pub progress: Progress,
    checkpoint_every: usize,
    /// Policy steps of one iteration (steps per env times envs).
    steps_per_iteration: usize,
    term_names: Vec<&'static str>,
    /// Indices of the terms metrics.csv logs ([`VecEnv::logged_reward_terms`]).
    logged_terms: Vec<usize>,
}

impl Bookkeeping {
    pub fn new(
        metrics: MetricsCsv,
        checkpoints: CheckpointWriter,
        progress: Progress,
        env: &VecEnv,
        cfg: &TrainConfig,
    ) -> Self {
        Bookkeeping {
            metrics,
            checkpoints,
            progress,
            checkpoint_every: cfg.checkpoint_every,
            steps_per_iteration: cfg.ppo.num_steps_per_env * env.total_envs(),
            term_names: env.reward_term_names(),
            logged_terms: env.logged_reward_terms(),
        }
    }

    /// The row of the iteration `state.iteration` just completed; `stage_seconds` is the
    /// stage's update after PPO's (counted in `steps_per_s`).
    pub fn row(
        &self,
        state: &RunState,
        rollout: &RolloutSummary,
        update: &UpdateSummary,
        stage_seconds: f64,
    ) -> IterationRow {
        let collected = self.steps_per_iteration as u64;
        let finished = &rollout.finished;
        let stats = &update.stats;
        IterationRow {
            iteration: state.iteration,
            policy_steps: (state.iteration * self.steps_per_iteration) as u64,
            steps_per_s: collected as f64 / (rollout.seconds + update.seconds + stage_seconds),
            collect_s: rollout.seconds,
            learn_s: update.seconds,
            mean_step_reward: rollout.step_reward_sum / collected as f64,
            mean_episode_reward: finished.per_episode(finished.reward),
            mean_episode_length: finished.per_episode(finished.length),
            episodes: finished.episodes,
            terminations: finished.terminations,
            timeouts: finished.timeouts,
            physics_blowups: finished.physics_blowups,
            update: *stats,
            action_std: rollout.action_std,
            reward_terms: RewardTerms {
                names: self
                    .logged_terms
                    .iter()
                    .map(|&k| self.term_names[k])
                    .collect(),
                values: self
                    .logged_terms
                    .iter()
                    .map(|&k| finished.per_episode(finished.terms[k]))
                    .collect(),
            },
        }
    }

    /// Logs `row` followed by the curriculum's and the stage's columns, reports progress (and
    /// the stage's warning), and writes a checkpoint when one is due.
    pub fn record<S: Stage>(
        &mut self,
        state: &mut RunState,
        row: &IterationRow,
        columns: &S::Columns,
        learner: (&VecEnv, &ActorCritic, &Ppo, &mut S),
    ) -> anyhow::Result<()> {
        let (env, ac, ppo, stage) = learner;
        state.policy_steps += self.steps_per_iteration as u64;
        state.last_mean_reward = row.mean_episode_reward;
        state.last_mean_episode_length = row.mean_episode_length;
        let levels = LevelColumns::of(env);
        state.last_mean_level = levels.mean();
        let full = StageRow {
            base: row,
            levels: &levels,
            stage: columns,
        };
        self.metrics.row(&full).context("writing metrics.csv")?;
        let mut message = format!(
            "{:.0} steps/s | reward {:.3} | episode {:.0} steps | std {:.2}",
            row.steps_per_s, row.mean_episode_reward, row.mean_episode_length, row.action_std
        );
        if let Some(level) = levels.mean() {
            message.push_str(&format!(" | level {level:.2}"));
        }
        self.progress.report(state.iteration, message);
        if let Some(warning) = stage.warning() {
            self.progress.println(&warning);
        }
        let every = self.checkpoint_every;
        if every > 0 && state.iteration.is_multiple_of(every) {
            self.checkpoints
                .save(env, ac, ppo, &*stage, state.iteration)?;
        }
        Ok(())
    }
}
