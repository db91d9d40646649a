use std::time::Instant;

use rayon::prelude::*;
use serde_json::json;

use crate::control::PdController;
use crate::mj::{self, Data};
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
    /// Spawn points (world; z is the ground there), cycled over the instances; empty = the
    /// world origin. The env bench passes its own spawn points so both sides touch the same
    /// terrain.
    pub origins: Vec<[f64; 3]>,
}

impl Default for RawSimOptions {
    fn default() -> Self {
        RawSimOptions {
            envs: 512,
            threads: 1,
            substeps: 4,
            seconds: 3.0,
            origins: Vec::new(),
        }
    }
}

/// Steps `envs` data instances of one shared model in rayon-parallel batches, each holding its
/// nominal pose under the PD controller, and reports physics steps per second.
pub fn raw_sim_bench(robot: &Robot, opts: &RawSimOptions) -> anyhow::Result<serde_json::Value> {
    anyhow::ensure!(opts.envs > 0, "--envs must be at least 1");
    anyhow::ensure!(opts.threads > 0, "--threads must be at least 1");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.threads)
        .build()?;
    let pd = PdController::nominal(robot);
    let targets = robot.config.nominal_pose.clone();
    let model = &robot.model;
    let mut datas: Vec<Data> = (0..opts.envs)
        .map(|i| {
            let mut d = Data::new(model);
            let o = if opts.origins.is_empty() {
                [0.0; 3]
            } else {
                opts.origins[i % opts.origins.len()]
            };
            // Spread envs so none share a contact configuration bit for bit.
            robot.place_standing(&mut d, [o[0], o[1]], o[2] + 0.001 * (i % 7) as f64);
            d
        })
        .collect();
    // Envs per rayon task: enough to amortize scheduling, few enough to balance the load.
    let chunk = (opts.envs / (opts.threads * 8)).max(1);
    let batch = |datas: &mut [Data]| {
        pool.install(|| {
            datas.par_chunks_mut(chunk).for_each(|chunk| {
                for d in chunk {
                    for _ in 0..opts.substeps {
                        pd.apply(robot, &targets, d);
                        d.step(model);
                    }
                }
            })
        })
    };
    for _ in 0..10 {
        batch(&mut datas);
    }
    let start = Instant::now();
    let mut batches = 0u64;
    while start.elapsed().as_secs_f64() < opts.seconds || batches < 3 {
        batch(&mut datas);
        batches += 1;
    }
    let elapsed = start.elapsed().as_secs_f64();
    let steps = batches * (opts.envs * opts.substeps) as u64;
    let unstable: u32 = datas
        .iter()
        .map(|d| d.warning_count(mj::Warning::BadQacc))
        .sum();
    Ok(json!({
        "bench": "sim_raw",
        "robot": robot.config.name,
        "envs": opts.envs,
        "threads": opts.threads,
        "substeps": opts.substeps,
        "physics_steps": steps,
        "seconds": elapsed,
        "physics_steps_per_s": steps as f64 / elapsed,
        "bytes_per_env": datas[0].bytes(),
        "arena_high_water_bytes": datas.iter().map(Data::arena_high_water).max().unwrap_or(0),
        "unstable_steps": unstable,
        "mujoco_version": mj::linked_version_string(),
    }))
}
