use std::path::Path;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;

use super::sim_raw::RawStepper;
use super::stats::median;
use crate::env::{EnvConfig, VecEnv};
use crate::mj::{self, Model};
use crate::robot::Robot;

/// Options of `gaitforge bench sim` (the full environment).
#[derive(Debug, Clone)]
pub struct EnvSimOptions {
    pub envs: usize,
    pub threads: usize,
    /// Measure each side for at least this long in all, s.
    pub seconds: f64,
    /// Alternate env and raw slices this many times (each side gets `seconds / rounds`).
    pub rounds: usize,
    /// Uniform random actions in [-1, 1] instead of zeros.
    pub random_actions: bool,
    /// `key=value` overrides of the env config (e.g. `randomization.enabled=false`).
    pub overrides: Vec<String>,
    /// Profile the raw side's MuJoCo steps (see [`RawStepper::profile`]).
    pub profile: bool,
    /// Also time raw slices with the heightfield pre-filter off, alternating with the others,
    /// and report the speed-up the filter gives in the same run.
    pub compare_prefilter: bool,
    /// With more than one thread: also time env and raw slices on one thread, alternating
    /// with the others in every round, and report the thread scaling measured in the same run.
    pub compare_one_thread: bool,
}

/// Steps the full env (PD, physics, state capture, rewards, resets, observations) and, in the
/// same run, raw MuJoCo stepping of the same models and states with the same substeps.
pub fn env_sim_bench(
    robot_config: &Path,
    terrain: Option<&Path>,
    opts: &EnvSimOptions,
) -> anyhow::Result<serde_json::Value> {
    let base = EnvConfig {
        num_envs: opts.envs,
        ..EnvConfig::default()
    };
    let cfg = crate::config::with_overrides(&base, &opts.overrides, "env config")?;
    let decimation = cfg.decimation;
    let mut env = VecEnv::new(robot_config, terrain, cfg, opts.threads)?;
    let len = env.num_envs() * env.num_actions();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    // A few batches generated up front, so the timing holds no random-number cost.
    let batches: Vec<Vec<f32>> = (0..8)
        .map(|_| {
            (0..len)
                .map(|_| {
                    if opts.random_actions {
                        rng.random_range(-1.0f32..1.0)
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    for b in batches.iter().take(4) {
        env.step(b);
    }

    // The raw side steps copies of the env's own MuJoCo states with the env's own (randomized)
    // models, so both sides simulate the same robots on the same ground: the ratio is the cost
    // of everything the env adds to MuJoCo (PD per substep, state capture, rewards, resets,
    // observations). The two sides alternate in short slices, so a change in machine load hits
    // both alike.
    let pool = env.model_pool();
    let models: Vec<&Model> = pool.iter().map(|v| &v.model).collect();
    let instances = (0..env.num_envs())
        .map(|i| {
            let m = env.variant_index(i);
            (m, env.data(i).duplicate(models[m]))
        })
        .collect();
    // The PD law needs only the robot's joint layout and gains, the same in every model.
    let robot = Robot::load(robot_config)?;
    let mut raw = RawStepper::new(&robot, models, instances, opts.threads, decimation)?;
    for _ in 0..4 {
        raw.batch();
    }
    if opts.profile {
        raw.enable_profile();
    }
    let rounds = opts.rounds.max(1);
    let slice = opts.seconds / rounds as f64;
    let (mut env_steps, mut env_time) = (0usize, 0.0f64);
    let (mut raw_steps, mut raw_time) = (0u64, 0.0f64);
    let mut round_ratios = Vec::with_capacity(rounds);
    let prefilter = mj::hfield_prefilter_enabled();
    let (mut off_steps, mut off_time) = (0u64, 0.0f64);
    let one_thread = opts.compare_one_thread && opts.threads > 1;
    let (mut single_env, mut single_raw) = ((0usize, 0.0f64), (0u64, 0.0f64));
    for _ in 0..rounds {
        let (steps, e_time) = env_slice(&mut env, &batches, slice);
        let (r_steps, r_time) = raw.run_for(slice);
        if opts.compare_prefilter {
            mj::set_hfield_prefilter(false);
            let (s, t) = raw.run_for(slice);
            mj::set_hfield_prefilter(prefilter);
            off_steps += s;
            off_time += t;
        }
        if one_thread {
            env.set_threads(1)?;
            raw.set_threads(1)?;
            let (steps, time) = env_slice(&mut env, &batches, slice);
            single_env.0 += steps;
            single_env.1 += time;
            let (s, t) = raw.run_for(slice);
            single_raw.0 += s;
            single_raw.1 += t;
            env.set_threads(opts.threads)?;
            raw.set_threads(opts.threads)?;
        }
        let e_rate = (steps * env.num_envs() * decimation) as f64 / e_time;
        round_ratios.push(e_rate / (r_steps as f64 / r_time));
        env_steps += steps;
        env_time += e_time;
        raw_steps += r_steps;
        raw_time += r_time;
    }
    let env_steps_per_s = (env_steps * env.num_envs()) as f64 / env_time;
    let env_physics_per_s = env_steps_per_s * decimation as f64;
    let raw_per_s = raw_steps as f64 / raw_time;
    let median_ratio = median(round_ratios.clone());
    let raw_off_per_s = opts.compare_prefilter.then(|| off_steps as f64 / off_time);
    let env_one_per_s = one_thread.then(|| (single_env.0 * env.num_envs()) as f64 / single_env.1);
    let raw_one_per_s = one_thread.then(|| single_raw.0 as f64 / single_raw.1);
    Ok(json!({
        "bench": "sim_env",
        "robot": env.robot().config.name,
        "terrain": terrain.map(|t| t.display().to_string()),
        "envs": opts.envs,
        "threads": env.threads(),
        "decimation": decimation,
        "random_actions": opts.random_actions,
        "policy_steps": env_steps * env.num_envs(),
        "seconds": env_time,
        "raw_seconds": raw_time,
        "rounds": rounds,
        "env_steps_per_s": env_steps_per_s,
        "env_physics_steps_per_s": env_physics_per_s,
        "raw_physics_steps_per_s": raw_per_s,
        "overhead_ratio": env_physics_per_s / raw_per_s,
        "overhead_ratio_median_round": median_ratio,
        "overhead_ratio_rounds": round_ratios,
        "bytes_per_env": env.bytes_per_env(),
        "raw_bytes_per_env": raw.bytes_per_instance(),
        "model_pool_bytes": pool.iter().map(|v| v.model.bytes()).sum::<usize>(),
        "episodes": env.counters.episodes,
        "physics_blowups": env.counters.physics_blowups,
        "raw_fatal_errors": raw.fatal_errors(),
        "raw_profile": raw.profile(),
        "hfield_prefilter": prefilter,
        "raw_physics_steps_per_s_prefilter_off": raw_off_per_s,
        "prefilter_speedup": raw_off_per_s.map(|r| raw_per_s / r),
        "env_steps_per_s_one_thread": env_one_per_s,
        "thread_scaling": env_one_per_s.map(|r| env_steps_per_s / r),
        "raw_physics_steps_per_s_one_thread": raw_one_per_s,
        "raw_thread_scaling": raw_one_per_s.map(|r| raw_per_s / r),
        "env_overrides": opts.overrides,
    }))
}

/// Env steps (cycling through `batches` of actions) for at least `seconds`, and at least one:
/// (steps, elapsed s).
fn env_slice(env: &mut VecEnv, batches: &[Vec<f32>], seconds: f64) -> (usize, f64) {
    let start = Instant::now();
    let mut steps = 0usize;
    while steps == 0 || start.elapsed().as_secs_f64() < seconds {
        env.step(&batches[steps % batches.len()]);
        steps += 1;
    }
    (steps, start.elapsed().as_secs_f64())
}
