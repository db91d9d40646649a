//! `eval terrain`: success per terrain type and level of a preset. Trials start at tile
//! centres, walk a random heading under a forward command, and succeed once the base is half a
//! tile from the centre (legged_gym's "walked past half a tile"). Ranges and criteria:
//! docs/eval.md, "eval terrain".

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::measure::contact_threshold;
use super::trials::{Goal, Trial, TrialEnd, run_trials};
use super::{EvalError, Policy};
use crate::env::VecEnv;

/// The trial ranges and criteria.
#[derive(Debug, Clone, PartialEq)]
pub struct TerrainEvalConfig {
    /// Trials per tile.
    pub trials: usize,
    /// Seed of the start draws.
    pub seed: u64,
    /// Forward command vx, uniform in this range, m/s (vy = yaw rate = 0).
    pub speed: [f64; 2],
    /// Success distance from the tile centre, in tiles.
    pub goal_tiles: f64,
    /// Time limit = `time_margin` x (goal distance / slowest speed) + `time_extra_s`.
    pub time_margin: f64,
    pub time_extra_s: f64,
    /// Foot force above which a foot is in contact, N; 0 = 2% of the robot's weight.
    pub contact_threshold_n: f64,
}

impl Default for TerrainEvalConfig {
    fn default() -> Self {
        TerrainEvalConfig {
            trials: 10,
            seed: 0,
            speed: [0.3, 0.6],
            goal_tiles: 0.5,
            time_margin: 1.5,
            time_extra_s: 2.0,
            contact_threshold_n: 0.0,
        }
    }
}

/// One terrain type at one level, pooled over the tiles of that type.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TerrainCell {
    /// The type's name as in the preset (`stairs_up`, ...).
    #[serde(rename = "type")]
    pub kind: String,
    pub level: usize,
    /// The level property: degrees for slopes, metres otherwise.
    pub value: f64,
    pub trials: usize,
    pub successes: usize,
    pub falls: usize,
    pub timeouts: usize,
    pub success: f64,
}

/// `eval terrain`'s result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TerrainReport {
    /// Types in column order, each once.
    pub types: Vec<String>,
    pub levels: usize,
    /// `[types][levels]`: success fraction.
    pub success: Vec<Vec<f64>>,
    /// Type by type, level by level.
    pub cells: Vec<TerrainCell>,
    /// Overall success fraction.
    pub overall: f64,
    pub robot: String,
    pub trials_per_tile: usize,
    pub seed: u64,
    pub speed_mps: [f64; 2],
    /// Success radius from the tile centre, m.
    pub goal_distance_m: f64,
    pub time_limit_s: f64,
    pub contact_threshold_n: f64,
}

/// Why the terrain test could not run.
#[derive(Debug, thiserror::Error)]
pub enum TerrainEvalError {
    #[error("the env walks on the robot's flat floor: give a terrain preset")]
    NoTerrain,
    #[error(transparent)]
    Eval(#[from] EvalError),
}

/// Runs `cfg.trials` trials on every tile of `env`'s terrain (built with
/// [`super::evaluation_config`]; its `num_envs` is the batch size).
pub fn eval_terrain(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    cfg: &TerrainEvalConfig,
) -> Result<TerrainReport, TerrainEvalError> {
    let grid = env.height_grid().ok_or(TerrainEvalError::NoTerrain)?;
    let tiles = grid.tiles().to_vec();
    let levels = grid.levels();
    let goal_distance = cfg.goal_tiles * grid.spec().tile_size();
    let time_limit_s = cfg.time_margin * goal_distance / cfg.speed[0] + cfg.time_extra_s;
    let robot = env.robot();
    let threshold = contact_threshold(cfg.contact_threshold_n, robot.model.total_mass());
    let robot_name = robot.config.name.clone();
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let mut trials = Vec::with_capacity(tiles.len() * cfg.trials);
    for tile in &tiles {
        for _ in 0..cfg.trials {
            let yaw = rng.random_range(-std::f64::consts::PI..std::f64::consts::PI);
            let vx = if cfg.speed[1] > cfg.speed[0] {
                rng.random_range(cfg.speed[0]..cfg.speed[1])
            } else {
                cfg.speed[0]
            };
            trials.push(Trial {
                origin: tile.origin,
                yaw,
                command: [vx, 0.0, 0.0],
                time_limit_s,
                goal: Goal::AwayFrom {
                    centre: [tile.origin[0], tile.origin[1]],
                    distance: goal_distance,
                },
            });
        }
    }
    let outcomes = run_trials(env, policy, &trials, threshold)?;
    let mut types: Vec<String> = Vec::new();
    for t in &tiles {
        let name = t.kind.name().to_string();
        if !types.contains(&name) {
            types.push(name);
        }
    }
    let mut cells = Vec::new();
    for name in &types {
        for level in 0..levels {
            let (mut n, mut wins, mut falls, mut timeouts, mut value) = (0, 0, 0, 0, 0.0);
            for (k, tile) in tiles.iter().enumerate() {
                if tile.level != level || tile.kind.name() != name {
                    continue;
                }
                value = tile.value;
                for o in &outcomes[k * cfg.trials..(k + 1) * cfg.trials] {
                    n += 1;
                    match o.end {
                        TrialEnd::Success => wins += 1,
                        TrialEnd::Fall => falls += 1,
                        TrialEnd::Timeout => timeouts += 1,
                    }
                }
            }
            cells.push(TerrainCell {
                kind: name.clone(),
                level,
                value,
                trials: n,
                successes: wins,
                falls,
                timeouts,
                success: wins as f64 / n.max(1) as f64,
            });
        }
    }
    let success = cells
        .chunks(levels.max(1))
        .map(|row| row.iter().map(|c| c.success).collect())
        .collect();
    let wins: usize = cells.iter().map(|c| c.successes).sum();
    Ok(TerrainReport {
        types,
        levels,
        success,
        overall: wins as f64 / outcomes.len().max(1) as f64,
        cells,
        robot: robot_name,
        trials_per_tile: cfg.trials,
        seed: cfg.seed,
        speed_mps: cfg.speed,
        goal_distance_m: goal_distance,
        time_limit_s,
        contact_threshold_n: threshold,
    })
}
