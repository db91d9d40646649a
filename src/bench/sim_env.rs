use std::path::Path;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;

use super::{RawSimOptions, raw_sim_bench};
use crate::env::{EnvConfig, VecEnv};

/// Options of `gaitforge bench sim` (the full environment).
#[derive(Debug, Clone)]
pub struct EnvSimOptions {
    pub envs: usize,
    pub threads: usize,
    /// Measure each side for at least this long, s.
    pub seconds: f64,
    /// Uniform random actions in [-1, 1] instead of zeros.
    pub random_actions: bool,
    /// `key=value` overrides of the env config (e.g. `randomization.enabled=false`).
    pub overrides: Vec<String>,
}

/// Steps the full env (PD, physics, state capture, rewards, resets, observations) and, in the
/// same run, raw MuJoCo stepping of the same model with the same substeps.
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
    let start = Instant::now();
    let mut steps = 0usize;
    while start.elapsed().as_secs_f64() < opts.seconds || steps < 3 {
        env.step(&batches[steps % batches.len()]);
        steps += 1;
    }
    let elapsed = start.elapsed().as_secs_f64();
    let env_steps_per_s = (steps * env.num_envs()) as f64 / elapsed;
    let env_physics_per_s = env_steps_per_s * decimation as f64;

    let raw = raw_sim_bench(
        env.robot(),
        &RawSimOptions {
            envs: opts.envs,
            threads: opts.threads,
            substeps: decimation,
            seconds: opts.seconds,
            origins: (0..env.num_envs()).map(|i| env.spawn_origin(i)).collect(),
        },
    )?;
    let raw_per_s = raw["physics_steps_per_s"].as_f64().unwrap_or(f64::NAN);
    Ok(json!({
        "bench": "sim_env",
        "robot": env.robot().config.name,
        "terrain": terrain.map(|t| t.display().to_string()),
        "envs": opts.envs,
        "threads": opts.threads,
        "decimation": decimation,
        "random_actions": opts.random_actions,
        "policy_steps": steps * env.num_envs(),
        "seconds": elapsed,
        "env_steps_per_s": env_steps_per_s,
        "env_physics_steps_per_s": env_physics_per_s,
        "raw_physics_steps_per_s": raw_per_s,
        "overhead_ratio": env_physics_per_s / raw_per_s,
        "bytes_per_env": env.bytes_per_env(),
        "episodes": env.counters.episodes,
        "physics_blowups": env.counters.physics_blowups,
        "env_overrides": opts.overrides,
    }))
}
