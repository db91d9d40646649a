//! One row of `metrics.csv`: what an iteration collected and how the update went. The CSV
//! header is the fields' names (see [`super::csv_record`]); a stage that logs more wraps this
//! row in its own struct with `#[serde(flatten)]` and appends its fields after it.

use serde::ser::{Serialize, SerializeMap, Serializer};

use super::csv_record::{RecordError, to_record};
use crate::rl::UpdateStats;

/// The metrics of one PPO iteration, in column order.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize)]
pub struct IterationRow {
    /// Iterations completed, counting from 1.
    pub iteration: usize,
    /// Policy steps of all envs since the start of the run (before any resume too).
    pub policy_steps: u64,
    pub steps_per_s: f64,
    pub collect_s: f64,
    pub learn_s: f64,
    /// Mean reward per env step over the rollout.
    pub mean_step_reward: f64,
    /// Mean over the episodes that finished in this rollout (NaN when none did).
    pub mean_episode_reward: f64,
    pub mean_episode_length: f64,
    pub episodes: usize,
    pub terminations: usize,
    pub timeouts: usize,
    pub physics_blowups: usize,
    /// The PPO update's statistics: value_loss .. learning_rate.
    #[serde(flatten)]
    pub update: UpdateStats,
    /// Mean standard deviation of the policy's Gaussian.
    pub action_std: f64,
    /// Per-episode means of each reward term: columns `reward/<term>`.
    #[serde(flatten)]
    pub reward_terms: RewardTerms,
}

/// Per-episode means of the env's reward terms, named as the env names them.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct RewardTerms {
    pub names: Vec<&'static str>,
    pub values: Vec<f64>,
}

impl Serialize for RewardTerms {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        assert_eq!(self.names.len(), self.values.len(), "one value per term");
        let mut map = serializer.serialize_map(Some(self.names.len()))?;
        for (name, value) in self.names.iter().zip(&self.values) {
            map.serialize_entry(&format!("reward/{name}"), value)?;
        }
        map.end()
    }
}

impl IterationRow {
    /// The CSV columns of a row for an env with these reward terms.
    pub fn columns(term_names: &[&'static str]) -> Result<Vec<String>, RecordError> {
        let row = IterationRow {
            reward_terms: RewardTerms {
                names: term_names.to_vec(),
                values: vec![0.0; term_names.len()],
            },
            ..IterationRow::default()
        };
        Ok(to_record(&row)?.names)
    }
}
