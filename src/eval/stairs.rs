//! `eval stairs`: the paper's stair test on terrains/stairs_eval.toml. Per riser height and
//! direction, trials from randomized starts climb the +x flight from the central platform or
//! walk down the -x flight onto it; the success rates, and the gait measured on the stairs.
//! Geometry, ranges and criteria: docs/eval.md, "eval stairs".

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::clips::Clips;
use super::gait::gait_metrics;
use super::gait_eval::GaitTrace;
use super::measure::contact_threshold;
use super::stairs_trials::StairsTrial;
use super::stall::longest_stall;
use super::trials::{Goal, Trial, TrialEnd, TrialOutcome, run_trials_filmed};
use super::{EvalError, Policy};
use crate::env::VecEnv;
use crate::mj::Data;
use crate::robot::Robot;
use crate::terrain::{GridSpec, HeightGrid, Tile};

/// The trial ranges and criteria.
#[derive(Debug, Clone, PartialEq)]
pub struct StairsEvalConfig {
    /// Trials per riser height and direction.
    pub trials: usize,
    /// Seed of the start draws (the env's own streams come from its config).
    pub seed: u64,
    /// Forward command vx, uniform in this range, m/s (vy = yaw rate = 0).
    pub speed: [f64; 2],
    /// Start offset across the stairs (y), uniform in +-this, m.
    pub lateral_offset: f64,
    /// Start yaw, uniform in +-this about facing +x, rad.
    pub yaw_perturbation: f64,
    /// Time limit = `time_margin` x (distance to the goal / slowest speed) + `time_extra_s`.
    pub time_margin: f64,
    pub time_extra_s: f64,
    /// "down" starts: every foot at least this far inside the top landing's edges, m (the
    /// outer edge behind, the first riser ahead).
    pub edge_margin: f64,
    /// Foot force above which a foot is in contact, N; 0 = 2% of the robot's weight.
    pub contact_threshold_n: f64,
    /// Contact flickers shorter than this many steps are ignored by the gait metrics.
    pub debounce_steps: usize,
    /// A trial stalls while its farthest base x grows by no more than this, m.
    pub stall_tolerance_m: f64,
    /// A timeout whose longest stall lasted at least this long counts as stalled, s.
    pub stall_s: f64,
}

impl Default for StairsEvalConfig {
    fn default() -> Self {
        StairsEvalConfig {
            trials: 100,
            seed: 0,
            speed: [0.3, 0.6],
            lateral_offset: 0.2,
            yaw_perturbation: 0.1,
            time_margin: 1.5,
            time_extra_s: 2.0,
            edge_margin: 0.05,
            contact_threshold_n: 0.0,
            debounce_steps: 2,
            stall_tolerance_m: 0.05,
            stall_s: 5.0,
        }
    }
}

/// Up the +x flight or down the -x flight, facing +x either way.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    Up,
    Down,
}

impl Direction {
    pub const BOTH: [Direction; 2] = [Direction::Up, Direction::Down];
    pub fn name(self) -> &'static str {
        match self {
            Direction::Up => "up",
            Direction::Down => "down",
        }
    }
}

/// One flight's x positions (world, m) as the trials use them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Flight {
    /// Where the base starts at yaw 0 ("down": depends on the robot's reach).
    pub start_x: f64,
    /// Where the steps begin: gait metrics count from the base passing it.
    pub stairs_x: f64,
    /// Success: the base at or past it.
    pub goal_x: f64,
    /// Total rise from start to goal, m.
    pub rise_m: f64,
}

/// The flights of one stairs_straight tile.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StairTile {
    pub level: usize,
    pub riser_m: f64,
    /// World y of the tile's centre line.
    pub centre_y: f64,
    /// World x of the central platform's edges.
    pub platform_x: [f64; 2],
    /// World x of the top tread's outer edge on the -x side (the tile's low corner).
    pub low_edge_x: f64,
    /// The first flat sample of the +x flight's top tread.
    pub top_tread_x: f64,
    /// The last flat sample of the -x flight's top landing, before its first riser down.
    pub landing_end_x: f64,
    pub risers: usize,
}

impl StairTile {
    /// The geometry `straight_stairs` (src/terrain/generate.rs) gives a tile: risers every
    /// `step_cells` from the platform outward, the top tread `step_cells + landing_cells` wide
    /// at the tile's x edge. MuJoCo joins two samples by a ramp one cell wide, so each flat
    /// tread starts one sample after its riser.
    pub fn new(spec: &GridSpec, tile: &Tile) -> StairTile {
        let (n, w, h) = (spec.tile_cells, spec.step_cells, spec.horizontal_scale);
        let landing = spec.landing_cells;
        let risers = ((n - spec.platform_cells) / 2 - landing) / w;
        let inner = risers * w + landing;
        let x0 = tile.corner[0];
        StairTile {
            level: tile.level,
            riser_m: tile.value,
            centre_y: tile.origin[1],
            platform_x: [x0 + (inner as f64) * h, x0 + ((n - inner) as f64) * h],
            low_edge_x: x0,
            top_tread_x: x0 + ((n - w - landing + 1) as f64) * h,
            landing_end_x: x0 + ((w + landing - 1) as f64) * h,
            risers,
        }
    }

    /// The flight of `direction` for a robot with `reach` at its start yaw.
    ///
    /// "down" starts on the top landing, as far back as keeps the height scan's rear rows on
    /// it (a scan hanging over the tile's outer edge sees a cliff no trained terrain has),
    /// but never with a foot within `edge_margin` of either edge of the landing.
    pub fn flight(&self, direction: Direction, reach: Reach, edge_margin: f64) -> Flight {
        let rise = self.risers as f64 * self.riser_m;
        match direction {
            Direction::Up => Flight {
                start_x: 0.5 * (self.platform_x[0] + self.platform_x[1]),
                stairs_x: self.platform_x[1],
                goal_x: self.top_tread_x,
                rise_m: rise,
            },
            Direction::Down => {
                let lo = self.low_edge_x + edge_margin + reach.feet_behind;
                let hi = self.landing_end_x - edge_margin - reach.feet_ahead;
                let want = self.low_edge_x + reach.scan_behind;
                let start_x = want.min(hi).max(lo);
                Flight {
                    start_x,
                    stairs_x: start_x,
                    goal_x: self.platform_x[0],
                    rise_m: -rise,
                }
            }
        }
    }
}

/// How far a robot standing at its nominal pose reaches along world x from its base, m, at
/// one yaw.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Reach {
    /// The rearmost foot's back edge, behind the base.
    pub feet_behind: f64,
    /// The foremost foot's front edge, ahead of the base.
    pub feet_ahead: f64,
    /// The height scan's rearmost point, behind the base.
    pub scan_behind: f64,
}

impl Reach {
    /// `feet`: foot centres (base frame x, y); `radius`: the largest foot radius; `scan`: the
    /// height scan's points (yaw frame x, y).
    pub fn at_yaw(feet: &[[f64; 2]], radius: f64, scan: &[[f64; 2]], yaw: f64) -> Reach {
        let (s, c) = yaw.sin_cos();
        // The farthest of `points` along world x times `sign`.
        let farthest = |points: &[[f64; 2]], sign: f64| {
            points
                .iter()
                .map(|&[x, y]| sign * (c * x - s * y))
                .fold(f64::NEG_INFINITY, f64::max)
        };
        Reach {
            feet_behind: farthest(feet, -1.0) + radius,
            feet_ahead: farthest(feet, 1.0) + radius,
            scan_behind: farthest(scan, -1.0).max(0.0),
        }
    }
}

/// Nominal-pose foot centres relative to the base, base frame (x, y), m, and the largest foot
/// radius.
fn nominal_feet(robot: &Robot) -> (Vec<[f64; 2]>, f64) {
    let mut data = Data::new(&robot.model);
    // High above any terrain: relative foot positions do not depend on height, and a robot
    // placed into raised ground would make MuJoCo collect a pile of contacts.
    robot.place_at(&mut data, [0.0, 0.0, 100.0]);
    let feet = (0..robot.feet.len())
        .map(|i| {
            let p = robot.foot_position(&data, i);
            [p[0], p[1]]
        })
        .collect();
    let radius = robot.foot_radii.iter().copied().fold(0.0, f64::max);
    (feet, radius)
}

/// Successes, falls and timeouts of one height and direction.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StairsCell {
    pub direction: Direction,
    pub height_m: f64,
    pub trials: usize,
    pub successes: usize,
    pub falls: usize,
    pub timeouts: usize,
    /// successes / trials.
    pub success: f64,
    /// The cell's time limit, s.
    pub time_limit_s: f64,
    /// The flight at yaw 0 (x positions, world).
    pub flight: Flight,
    /// Mean time of the successful trials, s (`null` without any).
    pub mean_success_time_s: Option<f64>,
    /// Mean over the trials of the farthest base x reached, as a fraction of the way from the
    /// start to the goal (0 to 1; 1 for a success).
    pub mean_progress: f64,
    /// Timeouts that stood for at least `stall_s` without getting `stall_tolerance_m` farther
    /// (the rest of the timeouts were still moving on, too slowly).
    #[serde(default)]
    pub stalled_timeouts: usize,
    /// What the feet did on the stairs, pooled over every trial of the cell, failures included
    /// (`null` when no trial reached the first riser).
    #[serde(default)]
    pub feet: Option<StairFeet>,
}

/// Per foot, in the report's `feet` order, over the samples on the stairs (up: with the base
/// past the first riser; down: from the start on the top landing): the fraction in contact and
/// the fraction pushing into a riser
/// ([`FACE_PUSH_RATIO`](super::trials::FACE_PUSH_RATIO)).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StairFeet {
    /// Time pooled, s.
    pub measured_s: f64,
    pub duty: Vec<f64>,
    pub face_push: Vec<f64>,
}

/// The cell's [`StairFeet`]: every trial from its first sample with the base at or past
/// `stairs_x` ([`on_stairs_from`]) to its end.
fn stair_feet(outcomes: &[TrialOutcome], stairs_x: f64, dt: f64) -> Option<StairFeet> {
    let feet = outcomes.first()?.contact.len();
    let mut samples = 0usize;
    let mut contact = vec![0usize; feet];
    let mut push = vec![0usize; feet];
    for t in outcomes {
        let k0 = first_on_stairs(t, stairs_x);
        samples += t.base.len() - k0;
        for f in 0..feet {
            contact[f] += t.contact[f][k0..].iter().filter(|&&c| c).count();
            push[f] += t.face_push[f][k0..].iter().filter(|&&c| c).count();
        }
    }
    (samples > 0).then(|| {
        let share = |n: &[usize]| n.iter().map(|&k| k as f64 / samples as f64).collect();
        StairFeet {
            measured_s: samples as f64 * dt,
            duty: share(&contact),
            face_push: share(&push),
        }
    })
}

/// Success fractions per height, in `heights_m` order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StairsSuccess {
    pub up: Vec<f64>,
    pub down: Vec<f64>,
}

/// The gait on the stairs, pooled over the successful climbs of one height.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StairsGait {
    pub direction: Direction,
    pub height_m: f64,
    /// Successful trials measured.
    pub climbs: usize,
    pub duty_factor: Vec<f64>,
    pub phase: Vec<Option<f64>>,
    pub group_phase_spread: Option<f64>,
    pub group_offset: Option<f64>,
    pub stride_period_s: Option<f64>,
    /// Time measured (the base past the first riser until success), s.
    pub measured_s: f64,
}

/// `eval stairs`'s result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StairsReport {
    pub heights_m: Vec<f64>,
    pub success: StairsSuccess,
    /// Up then down, each by height.
    pub cells: Vec<StairsCell>,
    /// On the highest height with a successful climb up (`null` without any).
    pub gait: Option<StairsGait>,
    pub robot: String,
    pub feet: Vec<String>,
    pub groups: Vec<Vec<String>>,
    pub trials_per_cell: usize,
    pub seed: u64,
    pub speed_mps: [f64; 2],
    pub lateral_offset_m: f64,
    pub yaw_perturbation_rad: f64,
    pub contact_threshold_n: f64,
    /// The trial the contact diagram shows.
    #[serde(skip)]
    pub diagram: Option<StairsDiagram>,
    /// Every trial, in cell order (`trials.csv`; not in the JSON).
    #[serde(skip)]
    pub trials: Vec<StairsTrial>,
}

/// One climb up the highest stairs for the contact diagram: the first success, else the
/// attempt that got farthest.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StairsDiagram {
    pub height_m: f64,
    /// "success", "fall" or "timeout".
    pub end: &'static str,
    pub trace: GaitTrace,
}

/// The stairs_straight tiles of the grid, by level (column 0 of that type).
pub fn stair_tiles(grid: &HeightGrid) -> Vec<StairTile> {
    let column = (0..grid.columns())
        .find(|&c| grid.tile(0, c).kind == crate::terrain::TerrainType::StairsStraight);
    column.map_or_else(Vec::new, |c| {
        (0..grid.levels())
            .map(|level| StairTile::new(grid.spec(), grid.tile(level, c)))
            .collect()
    })
}

/// Why the stair test could not run.
#[derive(Debug, thiserror::Error)]
pub enum StairsError {
    #[error("the env's terrain has no stairs_straight column (use terrains/stairs_eval.toml)")]
    NoStairs,
    #[error(transparent)]
    Eval(#[from] EvalError),
}

/// Runs the stair test on `env` (built on terrains/stairs_eval.toml with
/// [`super::evaluation_config`]; its `num_envs` is the batch size).
pub fn eval_stairs(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    cfg: &StairsEvalConfig,
) -> Result<StairsReport, StairsError> {
    eval_stairs_filmed(env, policy, cfg, None)
}

/// As [`eval_stairs`]; with `clips`, films the first trial of each test as `<up|down>_<riser
/// in cm>cm`.
pub fn eval_stairs_filmed(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    cfg: &StairsEvalConfig,
    clips: Option<&mut Clips>,
) -> Result<StairsReport, StairsError> {
    let tiles = env.height_grid().map(stair_tiles).unwrap_or_default();
    if tiles.is_empty() {
        return Err(StairsError::NoStairs);
    }
    let robot = env.robot();
    let feet_names = robot.config.feet.clone();
    let groups = robot.gait_groups.clone();
    let threshold = contact_threshold(cfg.contact_threshold_n, robot.model.total_mass());
    let (feet, radius) = nominal_feet(robot);
    let scan = env.height_scan().points().to_vec();
    let reach = |yaw: f64| Reach::at_yaw(&feet, radius, &scan, yaw);
    let robot_name = robot.config.name.clone();
    let dt = env.policy_dt();
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let uniform = |rng: &mut ChaCha8Rng, lo: f64, hi: f64| {
        if hi > lo {
            rng.random_range(lo..hi)
        } else {
            lo
        }
    };
    // Cells in report order: up by height, then down by height.
    let mut cells = Vec::new();
    let mut trials = Vec::new();
    for direction in Direction::BOTH {
        for tile in &tiles {
            let nominal = tile.flight(direction, reach(0.0), cfg.edge_margin);
            let distance = (nominal.goal_x - nominal.start_x).max(0.0);
            let time_limit_s = cfg.time_margin * distance / cfg.speed[0] + cfg.time_extra_s;
            for _ in 0..cfg.trials {
                let y = tile.centre_y + uniform(&mut rng, -cfg.lateral_offset, cfg.lateral_offset);
                let yaw = uniform(&mut rng, -cfg.yaw_perturbation, cfg.yaw_perturbation);
                let vx = uniform(&mut rng, cfg.speed[0], cfg.speed[1]);
                let flight = tile.flight(direction, reach(yaw), cfg.edge_margin);
                let x = flight.start_x;
                trials.push(Trial {
                    origin: [x, y, env.ground_height(x, y)],
                    yaw,
                    command: [vx, 0.0, 0.0],
                    time_limit_s,
                    goal: Goal::PastX(flight.goal_x),
                });
            }
            cells.push((direction, *tile, nominal, time_limit_s));
        }
    }
    let filmed: Vec<(usize, String)> = cells
        .iter()
        .enumerate()
        .map(|(k, (direction, tile, _, _))| {
            let cm = (tile.riser_m * 100.0).round();
            (k * cfg.trials, format!("{}_{cm:.0}cm", direction.name()))
        })
        .collect();
    let film = clips.map(|c| (c, filmed.as_slice()));
    let outcomes = run_trials_filmed(env, policy, &trials, threshold, film)?;
    let per_cell: Vec<&[TrialOutcome]> = outcomes.chunks(cfg.trials.max(1)).collect();
    let mut report_cells = Vec::new();
    let mut trial_rows = Vec::new();
    for (k, &(direction, tile, flight, time_limit_s)) in cells.iter().enumerate() {
        let o = per_cell.get(k).copied().unwrap_or(&[]);
        let span = (flight.goal_x - flight.start_x).max(1e-9);
        let progress_of =
            |t: &TrialOutcome| ((farthest_x(t) - flight.start_x) / span).clamp(0.0, 1.0);
        let stalls: Vec<f64> = o
            .iter()
            .map(|t| longest_stall(t.base.iter().map(|b| b[0]), cfg.stall_tolerance_m) as f64 * dt)
            .collect();
        for (j, (t, &stall)) in o.iter().zip(&stalls).enumerate() {
            let started = &trials[k * cfg.trials + j];
            trial_rows.push(StairsTrial {
                direction,
                height_m: tile.riser_m,
                index: j,
                start: [started.origin[0], started.origin[1]],
                yaw: started.yaw,
                command_vx: started.command[0],
                end: t.end.name(),
                time_s: t.steps as f64 * dt,
                progress: progress_of(t),
                longest_stall_s: stall,
            });
        }
        let count = |end| o.iter().filter(|t| t.end == end).count();
        let successes = count(TrialEnd::Success);
        let times: Vec<f64> = o
            .iter()
            .filter(|t| t.end == TrialEnd::Success)
            .map(|t| t.steps as f64 * dt)
            .collect();
        let progress = o.iter().map(progress_of).sum::<f64>() / o.len().max(1) as f64;
        let stalled_timeouts = o
            .iter()
            .zip(&stalls)
            .filter(|(t, stall)| t.end == TrialEnd::Timeout && **stall >= cfg.stall_s - 1e-9)
            .count();
        report_cells.push(StairsCell {
            direction,
            height_m: tile.riser_m,
            trials: o.len(),
            successes,
            falls: count(TrialEnd::Fall),
            timeouts: count(TrialEnd::Timeout),
            success: successes as f64 / o.len().max(1) as f64,
            time_limit_s,
            flight,
            mean_success_time_s: (!times.is_empty())
                .then(|| times.iter().sum::<f64>() / times.len() as f64),
            mean_progress: progress,
            stalled_timeouts,
            feet: stair_feet(o, on_stairs_from(direction, &flight), dt),
        });
    }
    let fractions = |d: Direction| -> Vec<f64> {
        report_cells
            .iter()
            .filter(|c| c.direction == d)
            .map(|c| c.success)
            .collect()
    };
    let success = StairsSuccess {
        up: fractions(Direction::Up),
        down: fractions(Direction::Down),
    };
    // Gait on the highest height with a successful climb up; the diagram shows the first
    // climb of the highest stairs, or (without any) the attempt there that got farthest.
    let up_cells = tiles.len();
    let best = (0..up_cells).rev().find(|&k| report_cells[k].successes > 0);
    let gait = best.map(|k| {
        let stairs_x = report_cells[k].flight.stairs_x;
        let windows: Vec<Vec<Vec<bool>>> = per_cell[k]
            .iter()
            .filter(|t| t.end == TrialEnd::Success)
            .map(|t| on_stairs(t, stairs_x))
            .collect();
        let m = gait_metrics(&windows, &groups, cfg.debounce_steps);
        let samples: usize = windows.iter().map(|w| w.first().map_or(0, Vec::len)).sum();
        StairsGait {
            direction: Direction::Up,
            height_m: report_cells[k].height_m,
            climbs: windows.len(),
            duty_factor: m.duty_factor,
            phase: m.phase,
            group_phase_spread: m.group_phase_spread,
            group_offset: m.group_offset,
            stride_period_s: m.stride_samples.map(|s| s * dt),
            measured_s: samples as f64 * dt,
        }
    });
    let top = up_cells - 1;
    let top_trials = per_cell.get(top).copied().unwrap_or(&[]);
    let shown = top_trials
        .iter()
        .position(|t| t.end == TrialEnd::Success)
        .or_else(|| {
            (0..top_trials.len())
                .max_by(|&a, &b| farthest_x(&top_trials[a]).total_cmp(&farthest_x(&top_trials[b])))
        });
    let diagram = shown.map(|j| {
        let t = &top_trials[j];
        let command = trials[top * cfg.trials + j].command;
        StairsDiagram {
            height_m: report_cells[top].height_m,
            end: t.end.name(),
            trace: climb_trace(
                t,
                report_cells[top].flight.stairs_x,
                dt,
                &feet_names,
                command,
            ),
        }
    });
    Ok(StairsReport {
        heights_m: tiles.iter().map(|t| t.riser_m).collect(),
        success,
        cells: report_cells,
        gait,
        groups: groups
            .iter()
            .map(|g| g.iter().map(|&i| feet_names[i].clone()).collect())
            .collect(),
        feet: feet_names,
        robot: robot_name,
        trials_per_cell: cfg.trials,
        seed: cfg.seed,
        speed_mps: cfg.speed,
        lateral_offset_m: cfg.lateral_offset,
        yaw_perturbation_rad: cfg.yaw_perturbation,
        contact_threshold_n: threshold,
        diagram,
        trials: trial_rows,
    })
}

/// The largest base x a trial reached, m (-inf when nothing was sampled).
fn farthest_x(t: &TrialOutcome) -> f64 {
    t.base
        .iter()
        .map(|b| b[0])
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The base x from which a trial of `direction` counts as on the stairs: the first riser up, or
/// (a down trial starts on the stairs' top landing, its start x varying with its yaw) anywhere.
fn on_stairs_from(direction: Direction, flight: &Flight) -> f64 {
    match direction {
        Direction::Up => flight.stairs_x,
        Direction::Down => f64::NEG_INFINITY,
    }
}

/// The index of the first sample with the base at or past `stairs_x` (the sample count when
/// none is).
fn first_on_stairs(t: &TrialOutcome, stairs_x: f64) -> usize {
    t.base
        .iter()
        .position(|b| b[0] >= stairs_x)
        .unwrap_or(t.base.len())
}

/// The contact samples from the first with the base at or past `stairs_x` to the end.
fn on_stairs(t: &TrialOutcome, stairs_x: f64) -> Vec<Vec<bool>> {
    let k0 = first_on_stairs(t, stairs_x);
    t.contact.iter().map(|c| c[k0..].to_vec()).collect()
}

/// One trial as a gait trace: a single segment whose walk to the first riser is shaded as
/// not measured; a fall is marked at the end.
fn climb_trace(
    t: &TrialOutcome,
    stairs_x: f64,
    dt: f64,
    feet: &[String],
    command: [f64; 3],
) -> GaitTrace {
    let len = t.base.len();
    // A robot that never got onto the stairs: the whole walk is shown as measured.
    let k0 = match first_on_stairs(t, stairs_x) {
        k if k < len => k,
        _ => 0,
    };
    GaitTrace {
        dt,
        feet: feet.to_vec(),
        time: (0..len).map(|k| (k + 1) as f64 * dt).collect(),
        contact: t.contact.clone(),
        command: vec![command; len],
        measured: Vec::new(),
        segments: vec![("climb".into(), 0, k0, len)],
        falls: if t.end == TrialEnd::Fall && len > 0 {
            vec![len - 1]
        } else {
            Vec::new()
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::terrain::TerrainConfig;

    #[test]
    fn flights_follow_the_generated_heights() {
        let cfg = TerrainConfig::from_path(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/terrains/stairs_eval.toml"
        )))
        .unwrap();
        let grid = HeightGrid::generate(&cfg, cfg.seed).unwrap();
        let tiles = stair_tiles(&grid);
        assert_eq!(tiles.len(), 3);
        for t in &tiles {
            let y = t.centre_y;
            let z = |x: f64| grid.height(x, y);
            let x0 = t.low_edge_x;
            // 10 m tile: a 2 m platform at 4..6 m, ten 0.30 m treads each way, then a 1.0 m
            // landing beside the top tread: the top is 1.3 m wide.
            assert!((t.platform_x[0] - (x0 + 4.0)).abs() < 1e-9);
            assert!((t.platform_x[1] - (x0 + 6.0)).abs() < 1e-9);
            assert_eq!(t.risers, 10);
            assert!(z(x0 + 5.0).abs() < 1e-6 && z(t.platform_x[1]).abs() < 1e-6);
            assert!(z(t.platform_x[0]).abs() < 1e-6);
            // The top is ten risers up, flat from its first sample to the edge.
            let top = 10.0 * t.riser_m;
            for x in [t.top_tread_x, x0 + 9.9, x0 + 0.01, x0 + 1.27] {
                assert!((z(x) - top).abs() < 1e-5, "x {x}: {} vs {top}", z(x));
            }
            // One sample before the top lies the tread below.
            assert!((z(t.top_tread_x - 0.025) - 9.0 * t.riser_m).abs() < 1e-5);
            // The -x top landing is flat from the edge to 1.275 m; 1.3 m is the tread below.
            assert!((t.landing_end_x - (x0 + 1.275)).abs() < 1e-9);
            assert!((z(t.landing_end_x) - top).abs() < 1e-5);
            assert!((z(t.landing_end_x + 0.025) - 9.0 * t.riser_m).abs() < 1e-5);
            let reach = |scan_behind| Reach {
                feet_behind: 0.3,
                feet_ahead: 0.4,
                scan_behind,
            };
            let up = t.flight(Direction::Up, reach(0.85), 0.05);
            assert!((up.goal_x - (x0 + 8.725)).abs() < 1e-9 && up.start_x == x0 + 5.0);
            // The scan fits on the landing: its rear row just at the outer edge.
            let down = t.flight(Direction::Down, reach(0.5), 0.05);
            assert!((down.start_x - (x0 + 0.5)).abs() < 1e-9);
            assert_eq!(down.goal_x, t.platform_x[0]);
            // It does not: the front feet stop 5 cm before the riser (1.275 - 0.05 - 0.4).
            let down = t.flight(Direction::Down, reach(0.85), 0.05);
            assert!((down.start_x - (x0 + 0.825)).abs() < 1e-9);
            // A scan shorter than the feet: the rear feet stop 5 cm inside the outer edge.
            let down = t.flight(Direction::Down, reach(0.1), 0.05);
            assert!((down.start_x - (x0 + 0.35)).abs() < 1e-9);
        }
        let risers: Vec<f64> = tiles.iter().map(|t| t.riser_m).collect();
        for (r, want) in risers.iter().zip([0.10, 0.15, 0.20]) {
            assert!((r - want).abs() < 1e-12);
        }
    }

    #[test]
    fn reach_turns_with_yaw() {
        let feet = [[0.3, 0.2], [-0.3, 0.2], [-0.3, -0.2]];
        let scan = [[-0.8, -0.5], [-0.8, 0.5], [0.8, 0.5]];
        let r = Reach::at_yaw(&feet, 0.02, &scan, 0.0);
        assert!((r.feet_behind - 0.32).abs() < 1e-12 && (r.feet_ahead - 0.32).abs() < 1e-12);
        assert!((r.scan_behind - 0.8).abs() < 1e-12);
        // Turned 90 deg left, body y becomes world -x: the feet at y = +0.2 come to x = -0.2,
        // those at -0.2 to +0.2, and the scan's +0.5 column to x = -0.5.
        let r = Reach::at_yaw(&feet, 0.0, &scan, std::f64::consts::FRAC_PI_2);
        assert!((r.feet_behind - 0.2).abs() < 1e-12 && (r.feet_ahead - 0.2).abs() < 1e-12);
        assert!((r.scan_behind - 0.5).abs() < 1e-12);
        // Turned 0.1 rad: the scan's corner (-0.8, +0.5) reaches 0.8 cos 0.1 + 0.5 sin 0.1.
        let r = Reach::at_yaw(&feet, 0.0, &scan, 0.1);
        let want = 0.8 * 0.1f64.cos() + 0.5 * 0.1f64.sin();
        assert!((r.scan_behind - want).abs() < 1e-12, "{}", r.scan_behind);
    }
}
