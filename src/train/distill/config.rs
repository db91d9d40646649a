//! `gaitforge distill` configuration: the teacher, the DAgger schedule and the student
//! networks. `configs/hexapod_student.toml` documents every key.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use crate::config::{InvalidValue, Validate, check};
use crate::rl::student::StudentConfig;
use crate::shipped_files::shipped_path;

use super::super::config::MAX_THREADS;

/// The teacher's share of the acting early on: the teacher drives a random `start` fraction of
/// the envs in the first iteration, falling linearly to none at iteration `end_iteration`. Its
/// labels train the student on every step either way.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TeacherShare {
    /// Fraction of the envs the teacher drives in iteration 0, in [0, 1].
    pub start: f64,
    /// The first iteration in which the student drives every env.
    pub end_iteration: usize,
}

impl Default for TeacherShare {
    fn default() -> Self {
        TeacherShare {
            start: 0.5,
            end_iteration: 100,
        }
    }
}

impl TeacherShare {
    /// The fraction of envs the teacher drives in `iteration` (0-based).
    pub fn at(&self, iteration: usize) -> f64 {
        if iteration >= self.end_iteration {
            0.0
        } else {
            self.start * (1.0 - iteration as f64 / self.end_iteration as f64)
        }
    }
}

/// Where the student's curriculum starts.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq)]
#[serde(rename_all = "snake_case")]
pub enum StartLevels {
    /// The levels the teacher's envs had reached (its checkpoint's curriculum), so the
    /// student learns on the terrain its teacher masters. On another terrain preset than the
    /// teacher's, the preset's own initial levels.
    Teacher,
    /// The terrain preset's own initial levels, as a fresh training run draws them.
    Initial,
}

/// A distillation run.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DistillConfig {
    /// The stage-2 teacher: a run folder or its checkpoint (looked up like shipped files).
    pub teacher: String,
    /// Terrain preset; empty = the teacher's.
    pub terrain: String,
    /// Iterations (each collects `num_steps_per_env` steps of every env, then updates); at
    /// least 1.
    pub iterations: usize,
    /// Worker threads for the envs and the learner (0 = all cores).
    pub threads: usize,
    /// Seed of the teacher's share draws, the minibatch shuffles and (as the env seed) the envs.
    pub seed: u64,
    /// Envs; 0 = as many as the teacher trained with.
    pub num_envs: usize,
    /// Steps of every env per iteration. One segment is one sequence of the truncated BPTT:
    /// the LSTM state carries across segments, the gradient does not.
    pub num_steps_per_env: usize,
    /// Write a checkpoint every this many iterations (and at the end); at least 1.
    pub checkpoint_every: usize,
    /// Start every env at a random point of its first episode (as in training).
    pub random_initial_episode_progress: bool,
    /// The curriculum's starting levels: `teacher` or `initial`.
    pub start_levels: StartLevels,
    pub teacher_share: TeacherShare,
    /// Envs the teacher and the student run through their networks at once during collection;
    /// a run across MPI ranks hands out envs in whole tiles of this size (docs/cluster.md).
    /// 1 to 65536.
    pub forward_tile: usize,
    /// Observation latency the student learns through, in policy steps: each iteration every
    /// env draws a delay in 0 ..= this, and its student acts on the observation that many steps
    /// old while the teacher labels the current one (docs/learning.md, "Observation delay").
    /// 0 = none. At most 10.
    pub max_observation_delay: usize,
    /// The student's networks and update. `memory_input`, `proprio`, `latent_dim`,
    /// `low_level_hidden`, `low_level_output_activation` and `activation` are the teacher's and
    /// are taken from it.
    pub student: StudentConfig,
}

impl Default for DistillConfig {
    fn default() -> Self {
        DistillConfig {
            teacher: "policies/hexapod_stage2".into(),
            terrain: String::new(),
            iterations: 300,
            threads: 0,
            seed: 1,
            num_envs: 0,
            num_steps_per_env: 24,
            checkpoint_every: 50,
            random_initial_episode_progress: true,
            start_levels: StartLevels::Initial,
            teacher_share: TeacherShare::default(),
            forward_tile: crate::rl::student::RUNNER_TILE,
            max_observation_delay: 0,
            student: StudentConfig::default(),
        }
    }
}

impl DistillConfig {
    /// The teacher's folder or checkpoint.
    pub fn teacher_path(&self) -> PathBuf {
        shipped_path(&self.teacher).unwrap_or_else(|_| PathBuf::from(&self.teacher))
    }

    /// The terrain preset, when one is set here.
    pub fn terrain_path(&self) -> Option<PathBuf> {
        (!self.terrain.is_empty())
            .then(|| shipped_path(&self.terrain).unwrap_or_else(|_| PathBuf::from(&self.terrain)))
    }
}

impl Validate for DistillConfig {
    fn validate(&self) -> Result<(), InvalidValue> {
        check::at_least_one("iterations", self.iterations)?;
        check::count("threads", self.threads, 0..=MAX_THREADS)
            .map_err(|e| e.hint("0 uses all cores"))?;
        check::at_least_one("num_steps_per_env", self.num_steps_per_env)?;
        check::at_least_one("checkpoint_every", self.checkpoint_every)?;
        check::count("forward_tile", self.forward_tile, 1..=crate::rl::MAX_TILE)?;
        check::count("max_observation_delay", self.max_observation_delay, 0..=10)?;
        if !(0.0..=1.0).contains(&self.teacher_share.start) {
            return Err(InvalidValue::new(
                "teacher_share.start",
                format!("{} is outside [0, 1]", self.teacher_share.start),
            ));
        }
        self.student.validate_within("student")?;
        if self.teacher.is_empty() {
            return Err(InvalidValue::new(
                "teacher",
                "is empty: name a stage-2 run folder or checkpoint",
            ));
        }
        let teacher = self.teacher_path();
        if !teacher.exists() {
            return Err(InvalidValue::new(
                "teacher",
                format!("{} does not exist", teacher.display()),
            ));
        }
        if let Some(terrain) = self.terrain_path()
            && !terrain.is_file()
        {
            return Err(InvalidValue::new(
                "terrain",
                format!("{} does not exist", terrain.display()),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_teacher_share_falls_linearly_to_zero() {
        let s = TeacherShare {
            start: 0.5,
            end_iteration: 4,
        };
        let shares: Vec<f64> = (0..6).map(|i| s.at(i)).collect();
        assert_eq!(shares, [0.5, 0.375, 0.25, 0.125, 0.0, 0.0]);
        let never = TeacherShare {
            start: 0.5,
            end_iteration: 0,
        };
        assert_eq!(never.at(0), 0.0);
    }

    #[test]
    fn bad_values_name_their_key() {
        let cases = [
            (
                DistillConfig {
                    iterations: 0,
                    ..DistillConfig::default()
                },
                "iterations",
            ),
            (
                DistillConfig {
                    teacher_share: TeacherShare {
                        start: 1.5,
                        end_iteration: 10,
                    },
                    ..DistillConfig::default()
                },
                "teacher_share.start",
            ),
            (
                DistillConfig {
                    teacher: "no/such/teacher".into(),
                    ..DistillConfig::default()
                },
                "teacher",
            ),
        ];
        for (cfg, key) in cases {
            assert_eq!(cfg.validate().unwrap_err().key, key);
        }
    }
}
