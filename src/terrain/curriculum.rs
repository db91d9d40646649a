//! The terrain curriculum: which tile each env is on, and how it moves at reset.
//!
//! A pure data structure: the env calls [`Curriculum::update`] for each env it resets, with
//! what the episode achieved, then spawns the robot at [`Curriculum::origin`]. Every env owns a
//! ChaCha stream, so the outcome does not depend on which thread resets which env or in what
//! order.

use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::{HeightGrid, TerrainError, TerrainType};

/// How an env earns a harder level.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PromotionRule {
    /// legged_gym: up if the robot walked farther than `distance_up` tiles from its origin,
    /// down if it walked less than `distance_down` of the commanded distance.
    Distance,
    /// The paper: up if the episode's linear-velocity tracking stayed above `tracking_up`,
    /// down if below `tracking_down`.
    Tracking,
}

/// Curriculum keys (`[curriculum]` in a terrain preset).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct CurriculumConfig {
    /// `tracking` (the paper) or `distance` (legged_gym).
    pub rule: PromotionRule,
    /// Envs start at a random level in 0..=max_initial_level (legged_gym uses 5).
    pub max_initial_level: usize,
    /// Tracking rule: promote when the episode's tracking score (see [`ResetStats::tracking`])
    /// exceeds this fraction of its maximum.
    pub tracking_up: f64,
    /// Tracking rule: demote below this score (our addition; 0 never demotes).
    pub tracking_down: f64,
    /// Tracking rule: an episode whose progress (see [`ResetStats::progress`]) stayed below
    /// this is demoted and never promoted (our addition; the default 0 is the paper's rule
    /// alone). Without it a robot that stands at a riser it cannot climb, under a slow command,
    /// tracks well enough to stay on its level or even rise. Off by default: the hexapod teacher
    /// trained with 0.5 climbed and descended the stair test worse (docs/terrain.md).
    pub progress_gate: f64,
    /// Distance rule: promote past this many tile sizes from the origin (legged_gym: 0.5).
    pub distance_up: f64,
    /// Distance rule: demote under this fraction of the commanded distance (legged_gym: 0.5).
    pub distance_down: f64,
    /// After an env is promoted past the top level (and sent to a random level of its type),
    /// flag it for a constant yaw command from then on (the paper).
    pub constant_yaw_after_top: bool,
}

impl Default for CurriculumConfig {
    fn default() -> Self {
        CurriculumConfig {
            rule: PromotionRule::Tracking,
            max_initial_level: 0,
            tracking_up: 0.8,
            tracking_down: 0.4,
            progress_gate: 0.0,
            distance_up: 0.5,
            distance_down: 0.5,
            constant_yaw_after_top: true,
        }
    }
}

impl CurriculumConfig {
    /// Checks the keys against a grid of `levels`; errors name them.
    pub fn validate(&self, path: &Path, levels: usize) -> Result<(), TerrainError> {
        let bad = |key: &str, reason: String| TerrainError::Invalid {
            path: path.to_path_buf(),
            key: format!("curriculum.{key}"),
            reason,
        };
        if self.max_initial_level >= levels {
            return Err(bad(
                "max_initial_level",
                format!("{} must be below levels = {levels}", self.max_initial_level),
            ));
        }
        for (key, v) in [
            ("tracking_up", self.tracking_up),
            ("tracking_down", self.tracking_down),
            ("progress_gate", self.progress_gate),
        ] {
            if !(0.0..=1.0).contains(&v) {
                return Err(bad(key, format!("{v} is outside [0, 1]")));
            }
        }
        if self.tracking_down > self.tracking_up {
            return Err(bad(
                "tracking_down",
                format!(
                    "{} is above tracking_up {}",
                    self.tracking_down, self.tracking_up
                ),
            ));
        }
        if !(self.distance_up.is_finite() && self.distance_up > 0.0) {
            return Err(bad(
                "distance_up",
                format!("{} must be positive", self.distance_up),
            ));
        }
        if !(0.0..=1.0).contains(&self.distance_down) {
            return Err(bad(
                "distance_down",
                format!("{} is outside [0, 1]", self.distance_down),
            ));
        }
        Ok(())
    }
}

/// A tile of the grid: (difficulty level, type column).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Cell {
    pub level: usize,
    pub column: usize,
}

/// What an episode achieved, handed to [`Curriculum::update`] at its reset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResetStats {
    /// Horizontal distance from the spawn origin to the base at the end of the episode, m.
    pub distance: f64,
    /// |commanded xy velocity| times the episode's full length (legged_gym uses the maximum
    /// episode length, not the time survived), m.
    pub commanded_distance: f64,
    /// Linear-velocity tracking score in [0, 1]: the sum over the episode of the per-step
    /// tracking term exp(-|v_cmd - v|^2 / sigma) divided by the maximum episode length in
    /// steps, so an early fall scores low ("sustained" tracking).
    pub tracking: f64,
    /// Progress in [0, 1]: the distance the base made good along its command over the
    /// episode divided by the commanded distance, both summed step by step in the base frame
    /// ([`progress_along_command`]), so turns and a command changed halfway do not count
    /// against it; 1 when nothing was commanded.
    pub progress: f64,
}

impl Default for ResetStats {
    fn default() -> Self {
        ResetStats {
            distance: 0.0,
            commanded_distance: 0.0,
            tracking: 0.0,
            progress: 1.0,
        }
    }
}

/// One step's `[commanded speed, speed made good along the command]`, m/s, from the base-frame
/// command `[vx, vy, yaw_rate]` and base-frame velocity: the velocity projected on the
/// command's direction, clamped to [0, commanded speed], so walking faster than asked does
/// not make up for a stall and walking elsewhere counts nothing.
pub fn progress_along_command(command: [f64; 3], lin_vel: [f64; 3]) -> [f64; 2] {
    let speed = command[0].hypot(command[1]);
    if speed == 0.0 {
        return [0.0, 0.0];
    }
    let along = (lin_vel[0] * command[0] + lin_vel[1] * command[1]) / speed;
    [speed, along.clamp(0.0, speed)]
}

/// How an env moved at its reset.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Move {
    Up,
    Down,
    Stay,
    /// Promoted past the top: sent to a random level of the same type.
    Wrapped,
}

/// The mean level of one terrain type: the y-axis of the paper's ablation figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TypeLevel {
    pub kind: TerrainType,
    pub mean_level: f64,
    pub envs: usize,
}

/// Where every env stands in the curriculum, as a checkpoint records it (metadata key
/// `extra.curriculum`): one level and one constant-yaw flag per env. The envs' random streams
/// are not part of it; a resumed run draws its wrap-around levels afresh.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CurriculumState {
    pub levels: Vec<u16>,
    pub constant_yaw: Vec<bool>,
}

impl CurriculumState {
    /// The state for `envs` envs: env j takes the state of env `j * n / envs` of these `n`.
    /// Columns go to envs in order (env i of n on column `i * columns / n`), so env j lands on
    /// the column its source env was on, up to rounding at the column edges.
    pub fn resized(&self, envs: usize) -> CurriculumState {
        let n = self.levels.len();
        if n == envs || n == 0 {
            return self.clone();
        }
        let source = |j: usize| j * n / envs;
        CurriculumState {
            levels: (0..envs).map(|j| self.levels[source(j)]).collect(),
            constant_yaw: (0..envs).map(|j| self.constant_yaw[source(j)]).collect(),
        }
    }
}

/// Per-env terrain cells and the promotion rule.
#[derive(Debug, Clone)]
pub struct Curriculum {
    config: CurriculumConfig,
    levels: usize,
    column_types: Vec<TerrainType>,
    tile_size: f64,
    /// Spawn origins, `[column * levels + level]`.
    origins: Vec<[f64; 3]>,
    cells: Vec<Cell>,
    constant_yaw: Vec<bool>,
    rngs: Vec<ChaCha8Rng>,
}

impl Curriculum {
    /// `num_envs` envs spread over the columns in contiguous blocks (env i on column
    /// i * columns / num_envs, legged_gym's split), each at a random level in
    /// 0..=max_initial_level drawn from its own stream of `seed`.
    pub fn new(config: &CurriculumConfig, grid: &HeightGrid, num_envs: usize, seed: u64) -> Self {
        let levels = grid.levels();
        let columns = grid.columns();
        assert!(
            config.max_initial_level < levels,
            "max_initial_level must be below the grid's levels"
        );
        let origins = grid.tiles().iter().map(|t| t.origin).collect();
        let mut rngs = Vec::with_capacity(num_envs);
        let mut cells = Vec::with_capacity(num_envs);
        for env in 0..num_envs {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            rng.set_stream(env as u64);
            let level = rng.random_range(0..=config.max_initial_level as u32) as usize;
            cells.push(Cell {
                level,
                column: env * columns / num_envs.max(1),
            });
            rngs.push(rng);
        }
        Curriculum {
            config: config.clone(),
            levels,
            column_types: grid.spec().column_types.clone(),
            tile_size: grid.spec().tile_size(),
            origins,
            cells,
            constant_yaw: vec![false; num_envs],
            rngs,
        }
    }

    pub fn num_envs(&self) -> usize {
        self.cells.len()
    }
    pub fn config(&self) -> &CurriculumConfig {
        &self.config
    }
    /// The env's tile.
    pub fn cell(&self, env: usize) -> Cell {
        self.cells[env]
    }
    /// The env's terrain type.
    pub fn kind(&self, env: usize) -> TerrainType {
        self.column_types[self.cells[env].column]
    }
    /// Where the env spawns: its tile's centre at the terrain height there, m.
    pub fn origin(&self, env: usize) -> [f64; 3] {
        let c = self.cells[env];
        self.origins[c.column * self.levels + c.level]
    }
    /// Whether the env has passed the top level and gets a constant yaw command.
    pub fn constant_yaw(&self, env: usize) -> bool {
        self.constant_yaw[env]
    }

    /// Applies the rule to one resetting env and moves it. Call before spawning it at
    /// [`Curriculum::origin`].
    pub fn update(&mut self, env: usize, stats: &ResetStats) -> Move {
        let c = &self.config;
        let (up, down) = match c.rule {
            PromotionRule::Distance => {
                let up = stats.distance > c.distance_up * self.tile_size;
                (
                    up,
                    !up && stats.distance < c.distance_down * stats.commanded_distance,
                )
            }
            PromotionRule::Tracking => {
                let stalled = stats.progress < c.progress_gate;
                let up = stats.tracking > c.tracking_up && !stalled;
                (up, !up && (stats.tracking < c.tracking_down || stalled))
            }
        };
        let cell = &mut self.cells[env];
        if up {
            if cell.level + 1 >= self.levels {
                cell.level = self.rngs[env].random_range(0..self.levels as u32) as usize;
                if c.constant_yaw_after_top {
                    self.constant_yaw[env] = true;
                }
                Move::Wrapped
            } else {
                cell.level += 1;
                Move::Up
            }
        } else if down && cell.level > 0 {
            cell.level -= 1;
            Move::Down
        } else {
            Move::Stay
        }
    }

    /// The envs' levels and constant-yaw flags, for a checkpoint.
    pub fn state(&self) -> CurriculumState {
        CurriculumState {
            levels: self.cells.iter().map(|c| c.level as u16).collect(),
            constant_yaw: self.constant_yaw.clone(),
        }
    }

    /// Puts every env back where `state` says; refuses a state of another env count or with a
    /// level this grid does not have.
    pub fn restore(&mut self, state: &CurriculumState) -> Result<(), String> {
        let n = self.cells.len();
        if state.levels.len() != n || state.constant_yaw.len() != n {
            return Err(format!(
                "it holds {} envs' levels, this run has {n} envs",
                state.levels.len()
            ));
        }
        if let Some(&bad) = state.levels.iter().find(|&&l| l as usize >= self.levels) {
            return Err(format!(
                "level {bad} is beyond this terrain's {} levels",
                self.levels
            ));
        }
        for (cell, &level) in self.cells.iter_mut().zip(&state.levels) {
            cell.level = level as usize;
        }
        self.constant_yaw.clone_from(&state.constant_yaw);
        Ok(())
    }

    /// Mean level over all envs.
    pub fn mean_level(&self) -> f64 {
        let n = self.cells.len().max(1) as f64;
        self.cells.iter().map(|c| c.level as f64).sum::<f64>() / n
    }

    /// Mean level per terrain type present in the grid (types in column order), each over
    /// the envs on columns of that type.
    pub fn mean_level_per_type(&self) -> Vec<TypeLevel> {
        let mut out: Vec<TypeLevel> = Vec::new();
        for &kind in &self.column_types {
            if out.iter().any(|t| t.kind == kind) {
                continue;
            }
            let (sum, envs) = self
                .cells
                .iter()
                .filter(|cell| self.column_types[cell.column] == kind)
                .fold((0.0, 0), |(s, n), cell| (s + cell.level as f64, n + 1));
            out.push(TypeLevel {
                kind,
                mean_level: if envs > 0 { sum / envs as f64 } else { 0.0 },
                envs,
            });
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resized_state_keeps_each_envs_relative_position() {
        let state = CurriculumState {
            levels: vec![0, 1, 2, 3, 4, 5],
            constant_yaw: vec![false, false, false, true, true, true],
        };
        let half = state.resized(3);
        assert_eq!(half.levels, [0, 2, 4]);
        assert_eq!(half.constant_yaw, [false, false, true]);
        let double = state.resized(12);
        assert_eq!(double.levels, [0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5]);
        assert_eq!(state.resized(6), state);
    }
}
