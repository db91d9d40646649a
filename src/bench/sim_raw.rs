use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use rayon::prelude::*;
use serde_json::json;

use super::collider_figures::{
    counting_warnings, distinct, exact_over_mujoco, stage_shares, warnings_by_kind,
};
use crate::control::PdController;
use crate::mj::{self, Data, Model, TerrainCollider};
use crate::robot::Robot;

/// Options of `gaitforge bench sim --raw`.
#[derive(Debug, Clone)]
pub struct RawSimOptions {
    pub envs: usize,
    pub threads: usize,
    /// Physics substeps per batch call (the env's decimation).
    pub substeps: usize,
    /// Measure for at least this long, s.
    pub seconds: f64,
    /// Also report where MuJoCo spends the step (its stage timers) and the mean contact,
    /// constraint-row and solver-iteration counts.
    pub profile: bool,
    /// Terrain colliders to measure; with several, each gets `seconds` in all, in `rounds`
    /// alternating slices.
    pub colliders: Vec<TerrainCollider>,
    /// Alternating slices per collider when there are several.
    pub rounds: usize,
}

impl Default for RawSimOptions {
    fn default() -> Self {
        RawSimOptions {
            envs: 512,
            threads: 1,
            substeps: 4,
            seconds: 3.0,
            profile: false,
            colliders: vec![TerrainCollider::Mujoco],
            rounds: 6,
        }
    }
}

/// Data instances stepped in rayon-parallel batches under a PD controller holding the nominal
/// pose: MuJoCo and the PD law, nothing else. Each instance steps with its own model from
/// `models` (the env bench passes the env's randomized pool).
pub struct RawStepper<'a> {
    robot: &'a Robot,
    models: Vec<&'a Model>,
    /// (index into `models`, data).
    instances: Vec<(usize, Data)>,
    pd: PdController,
    substeps: usize,
    /// Per-instance step tallies, kept only when profiling.
    tallies: Option<Vec<StepTally>>,
    chunk: usize,
    pool: rayon::ThreadPool,
    /// Steps that raised a fatal MuJoCo error; the instance was reset and went on.
    fatal_errors: AtomicU64,
}

impl<'a> RawStepper<'a> {
    pub fn new(
        robot: &'a Robot,
        models: Vec<&'a Model>,
        instances: Vec<(usize, Data)>,
        threads: usize,
        substeps: usize,
    ) -> anyhow::Result<RawStepper<'a>> {
        anyhow::ensure!(!instances.is_empty(), "--envs must be at least 1");
        let pool = worker_pool(threads)?;
        let chunk = chunk_for(instances.len(), threads);
        Ok(RawStepper {
            pd: PdController::nominal(robot),
            robot,
            models,
            instances,
            substeps,
            tallies: None,
            chunk,
            pool,
            fatal_errors: AtomicU64::new(0),
        })
    }

    /// Steps with `threads` workers from the next batch on.
    pub fn set_threads(&mut self, threads: usize) -> anyhow::Result<()> {
        self.pool = worker_pool(threads)?;
        self.chunk = chunk_for(self.instances.len(), threads);
        Ok(())
    }

    /// Turns on MuJoCo's stage timers (process-wide) and per-step tallies of contacts,
    /// constraint rows and solver iterations, from the next batch on; see [`Self::profile`].
    pub fn enable_profile(&mut self) {
        mj::enable_timers();
        self.tallies = Some(vec![StepTally::default(); self.instances.len()]);
    }

    /// One batch: every instance advances `substeps` physics steps.
    pub fn batch(&mut self) {
        let (robot, models, pd, substeps) = (self.robot, &self.models, &self.pd, self.substeps);
        let targets = &robot.config.nominal_pose;
        let chunk = self.chunk;
        let instances = &mut self.instances;
        let fatal_errors = &self.fatal_errors;
        let step = |m: usize, d: &mut Data, mut tally: Option<&mut StepTally>| {
            let model = models[m];
            for _ in 0..substeps {
                pd.apply(robot, targets, d);
                if d.step(model).is_err() {
                    fatal_errors.fetch_add(1, Ordering::Relaxed);
                    robot.place_standing(d, [0.0, 0.0], 0.0);
                } else if let Some(t) = tally.as_deref_mut() {
                    t.add(d);
                }
            }
        };
        self.pool.install(|| match &mut self.tallies {
            None => instances.par_chunks_mut(chunk).for_each(|chunk| {
                for (m, d) in chunk {
                    step(*m, d, None);
                }
            }),
            Some(tallies) => instances
                .par_chunks_mut(chunk)
                .zip(tallies.par_chunks_mut(chunk))
                .for_each(|(chunk, tallies)| {
                    for ((m, d), t) in chunk.iter_mut().zip(tallies) {
                        step(*m, d, Some(t));
                    }
                }),
        })
    }

    /// Where MuJoCo spent the steps since [`Self::enable_profile`] (fractions of the step time
    /// per stage, summed over instances; an instance reset by MuJoCo or the env restarts its
    /// timers), and the mean contacts, constraint rows and solver iterations per step. Null
    /// when profiling is off.
    pub fn profile(&self) -> serde_json::Value {
        let Some(tallies) = &self.tallies else {
            return serde_json::Value::Null;
        };
        let total = |stage: mj::Stage| -> f64 {
            self.instances
                .iter()
                .map(|(_, d)| d.stage_time(stage).0)
                .sum()
        };
        let step_ms = total(mj::Stage::Step);
        let mut fractions = serde_json::Map::new();
        let mut covered = 0.0;
        for stage in mj::Stage::PARTS {
            let f = total(stage) / step_ms;
            covered += f;
            fractions.insert(stage.label().into(), json!(f));
        }
        fractions.insert("other".into(), json!(1.0 - covered));
        let sum = tallies
            .iter()
            .fold(StepTally::default(), |a, b| a.merged(b));
        let per_step = |v: u64| v as f64 / sum.steps.max(1) as f64;
        let timed_steps: u64 = self
            .instances
            .iter()
            .map(|(_, d)| d.stage_time(mj::Stage::Step).1)
            .sum();
        json!({
            "stage_fractions": fractions,
            "step_us": 1e3 * step_ms / timed_steps.max(1) as f64,
            "mean_contacts": per_step(sum.contacts),
            "mean_constraint_rows": per_step(sum.rows),
            "mean_solver_iterations": per_step(sum.iterations),
        })
    }

    /// Steps that raised a fatal MuJoCo error (each instance was reset and went on).
    pub fn fatal_errors(&self) -> u64 {
        self.fatal_errors.load(Ordering::Relaxed)
    }

    /// Physics steps of one batch.
    pub fn steps_per_batch(&self) -> usize {
        self.instances.len() * self.substeps
    }

    /// Batches for at least `seconds` (and at least one): (physics steps, elapsed s).
    pub fn run_for(&mut self, seconds: f64) -> (u64, f64) {
        let start = Instant::now();
        let mut batches = 0u64;
        while batches == 0 || start.elapsed().as_secs_f64() < seconds {
            self.batch();
            batches += 1;
        }
        (
            batches * self.steps_per_batch() as u64,
            start.elapsed().as_secs_f64(),
        )
    }

    /// Steps that MuJoCo flagged as unstable (bad qacc) over all instances.
    pub fn unstable_steps(&self) -> u32 {
        self.instances
            .iter()
            .map(|(_, d)| d.warning_count(mj::Warning::BadQacc))
            .sum()
    }

    pub fn bytes_per_instance(&self) -> usize {
        self.instances[0].1.bytes()
    }

    pub fn arena_high_water(&self) -> usize {
        self.instances
            .iter()
            .map(|(_, d)| d.arena_high_water())
            .max()
            .unwrap_or(0)
    }

    /// The instances' data blocks.
    pub fn datas(&self) -> impl Iterator<Item = &Data> {
        self.instances.iter().map(|(_, d)| d)
    }

    /// Warnings per kind over all instances (see [`warnings_by_kind`]).
    pub fn warnings(&self) -> serde_json::Value {
        warnings_by_kind(self.datas())
    }
}

/// `robot`'s config matched with `model` (a copy of its model, or one with terrain added).
pub fn robot_copy(robot: &Robot, model: Model) -> Result<Robot, crate::robot::RobotError> {
    Robot::from_parts(
        robot.config.clone(),
        robot.config_path.clone(),
        robot.mjcf_path.clone(),
        model,
    )
}

fn worker_pool(threads: usize) -> anyhow::Result<rayon::ThreadPool> {
    anyhow::ensure!(threads > 0, "--threads must be at least 1");
    Ok(rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?)
}

/// Instances per rayon task: enough to amortize scheduling, few enough to balance the threads.
fn chunk_for(instances: usize, threads: usize) -> usize {
    (instances / (threads * 32)).max(1)
}

/// Running sums over one instance's steps (profiling only).
#[derive(Debug, Clone, Copy, Default)]
struct StepTally {
    steps: u64,
    contacts: u64,
    rows: u64,
    iterations: u64,
}

impl StepTally {
    fn add(&mut self, d: &Data) {
        self.steps += 1;
        self.contacts += d.contacts().len() as u64;
        self.rows += d.constraint_rows() as u64;
        self.iterations += d.solver_iterations() as u64;
    }

    fn merged(self, other: &StepTally) -> StepTally {
        StepTally {
            steps: self.steps + other.steps,
            contacts: self.contacts + other.contacts,
            rows: self.rows + other.rows,
            iterations: self.iterations + other.iterations,
        }
    }
}

/// Steps `envs` data instances of the robot's own model (its flat floor), each standing under
/// the PD controller, and reports physics steps per second. With several colliders each has
/// its own copy of the model and its own instances, and they take turns in `rounds` slices;
/// the top-level figures are the first collider's, `per_collider` has each one's.
pub fn raw_sim_bench(robot: &Robot, opts: &RawSimOptions) -> anyhow::Result<serde_json::Value> {
    let colliders = distinct(&opts.colliders)?;
    // One robot per collider: an instance is reset with its robot's model, which must be the
    // one it steps with (the exact arena changes the data block's size).
    let mut robots = Vec::with_capacity(colliders.len());
    for &c in &colliders {
        let mut r = robot_copy(robot, robot.model.clone())?;
        r.use_terrain_collider(c)?;
        robots.push(r);
    }
    let mut steppers = Vec::with_capacity(robots.len());
    for robot in &robots {
        let model = &robot.model;
        let instances = (0..opts.envs)
            .map(|i| {
                let mut d = Data::new(model);
                // Spread envs so none share a contact configuration bit for bit.
                robot.place_standing(&mut d, [0.0, 0.0], 0.001 * (i % 7) as f64);
                (0, d)
            })
            .collect();
        let mut stepper =
            RawStepper::new(robot, vec![model], instances, opts.threads, opts.substeps)?;
        for _ in 0..10 {
            stepper.batch();
        }
        if opts.profile {
            stepper.enable_profile();
        }
        steppers.push(stepper);
    }
    let rounds = if colliders.len() > 1 {
        opts.rounds.max(1)
    } else {
        1
    };
    let slice = opts.seconds / rounds as f64;
    // (physics steps, seconds, warning messages) per collider.
    let mut tallies = vec![(0u64, 0.0f64, 0u64); colliders.len()];
    for _ in 0..rounds {
        for (stepper, tally) in steppers.iter_mut().zip(&mut tallies) {
            let ((steps, elapsed), warned) = counting_warnings(|| stepper.run_for(slice));
            tally.0 += steps;
            tally.1 += elapsed;
            tally.2 += warned;
        }
    }
    let mut per_collider = serde_json::Map::new();
    let mut rates = Vec::new();
    for (k, &c) in colliders.iter().enumerate() {
        let (stepper, (steps, elapsed, warned)) = (&steppers[k], tallies[k]);
        let profile = stepper.profile();
        rates.push((c, steps as f64 / elapsed));
        per_collider.insert(
            c.name().into(),
            json!({
                "physics_steps": steps,
                "seconds": elapsed,
                "physics_steps_per_s": steps as f64 / elapsed,
                "bytes_per_env": stepper.bytes_per_instance(),
                "arena_bytes": robots[k].model.arena_bytes(),
                "arena_high_water": stepper.arena_high_water(),
                "unstable_steps": stepper.unstable_steps(),
                "fatal_errors": stepper.fatal_errors(),
                "warnings": stepper.warnings(),
                "warning_messages": warned,
                "stage_shares": stage_shares(&profile),
                "profile": profile,
            }),
        );
    }
    let first = &per_collider[colliders[0].name()];
    Ok(json!({
        "bench": "sim_raw",
        "robot": robot.config.name,
        "envs": opts.envs,
        "threads": opts.threads,
        "substeps": opts.substeps,
        "physics_steps": first["physics_steps"],
        "seconds": first["seconds"],
        "physics_steps_per_s": first["physics_steps_per_s"],
        "bytes_per_env": first["bytes_per_env"],
        "arena_high_water_bytes": first["arena_high_water"],
        "unstable_steps": first["unstable_steps"],
        "fatal_errors": first["fatal_errors"],
        "profile": first["profile"],
        "hfield_prefilter": mj::hfield_prefilter_enabled(),
        "mujoco_version": mj::linked_version_string(),
        "terrain_colliders": colliders.iter().map(|c| c.name()).collect::<Vec<_>>(),
        "rounds": rounds,
        "per_collider": per_collider,
        "exact_over_mujoco_steps_per_s": exact_over_mujoco(&rates),
    }))
}
