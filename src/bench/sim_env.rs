use std::path::Path;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

use super::collider_figures::{
    counting_warnings, distinct, exact_over_mujoco, stage_shares, warnings_by_kind,
};
use super::sim_raw::{RawStepper, robot_copy};
use super::stats::median;
use crate::env::{EnvConfig, ModelVariant, VecEnv};
use crate::mj::{self, Model, TerrainCollider};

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
    /// Terrain colliders to measure, each with its own envs, taking turns in every round.
    pub colliders: Vec<TerrainCollider>,
}

/// Timed totals of one collider's side of the run.
#[derive(Debug, Clone, Default)]
struct Tally {
    env: (usize, f64),
    raw: (u64, f64),
    round_ratios: Vec<f64>,
    prefilter_off: (u64, f64),
    one_thread_env: (usize, f64),
    one_thread_raw: (u64, f64),
    warning_messages: u64,
}

/// Steps the full env (PD, physics, state capture, rewards, resets, observations) and, in the
/// same run, raw MuJoCo stepping of the same models and states with the same substeps. With
/// several terrain colliders each gets its own envs and raw copies, and every round times all
/// of them in turn; the top-level figures are the first collider's, `per_collider` has each
/// one's.
pub fn env_sim_bench(
    robot_config: &Path,
    terrain: Option<&Path>,
    opts: &EnvSimOptions,
) -> anyhow::Result<serde_json::Value> {
    let colliders = distinct(&opts.colliders)?;
    let base = EnvConfig {
        num_envs: opts.envs,
        ..EnvConfig::default()
    };
    let cfg = crate::config::with_overrides(&base, &opts.overrides, "env config")?;
    let decimation = cfg.decimation;
    let mut envs = Vec::with_capacity(colliders.len());
    for &c in &colliders {
        let cfg = EnvConfig {
            terrain_collider: c.into(),
            ..cfg.clone()
        };
        envs.push(VecEnv::new(robot_config, terrain, cfg, opts.threads)?);
    }
    let len = envs[0].num_envs() * envs[0].num_actions();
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
    for env in &mut envs {
        for b in batches.iter().take(4) {
            env.step(b);
        }
    }

    // The raw side steps copies of the env's own MuJoCo states with the env's own (randomized)
    // models, so both sides simulate the same robots on the same ground: the ratio is the cost
    // of everything the env adds to MuJoCo (PD per substep, state capture, rewards, resets,
    // observations). The sides alternate in short slices, so a change in machine load hits
    // all alike.
    let pools: Vec<_> = envs.iter().map(|env| env.model_pool()).collect();
    // Each raw side resets a failed instance with its robot's model, so that is a copy of the
    // env's own (terrain, collider and arena included).
    let mut robots = Vec::with_capacity(envs.len());
    for env in &envs {
        robots.push(robot_copy(env.robot(), env.robot().model.clone())?);
    }
    let mut raws = Vec::with_capacity(envs.len());
    for ((env, pool), robot) in envs.iter().zip(&pools).zip(&robots) {
        let models: Vec<&Model> = pool.iter().map(|v| &v.model).collect();
        let instances = (0..env.num_envs())
            .map(|i| {
                let m = env.variant_index(i);
                (m, env.data(i).duplicate(models[m]))
            })
            .collect();
        let mut raw = RawStepper::new(robot, models, instances, opts.threads, decimation)?;
        for _ in 0..4 {
            raw.batch();
        }
        if opts.profile {
            raw.enable_profile();
        }
        raws.push(raw);
    }
    let rounds = opts.rounds.max(1);
    let slice = opts.seconds / rounds as f64;
    let prefilter = mj::hfield_prefilter_enabled();
    let one_thread = opts.compare_one_thread && opts.threads > 1;
    let mut tallies = vec![Tally::default(); colliders.len()];
    for _ in 0..rounds {
        for ((env, raw), t) in envs.iter_mut().zip(&mut raws).zip(&mut tallies) {
            let (timed, warned) = counting_warnings(|| -> anyhow::Result<()> {
                time_round(env, raw, t, &batches, slice, opts, one_thread, prefilter)
            });
            timed?;
            t.warning_messages += warned;
        }
    }
    let mut per_collider = serde_json::Map::new();
    let mut rates = Vec::new();
    for (k, &c) in colliders.iter().enumerate() {
        let figures = side_figures(&envs[k], &raws[k], &pools[k], &tallies[k], decimation, opts);
        rates.push((c, figures["env_steps_per_s"].as_f64().unwrap_or(f64::NAN)));
        per_collider.insert(c.name().into(), Value::Object(figures));
    }
    let env = &envs[0];
    let mut report = json!({
        "bench": "sim_env",
        "robot": env.robot().config.name,
        "terrain": terrain.map(|t| t.display().to_string()),
        "envs": opts.envs,
        "threads": env.threads(),
        "decimation": decimation,
        "random_actions": opts.random_actions,
        "rounds": rounds,
        "hfield_prefilter": prefilter,
        "env_overrides": opts.overrides,
        "terrain_colliders": colliders.iter().map(|c| c.name()).collect::<Vec<_>>(),
        "exact_over_mujoco_steps_per_s": exact_over_mujoco(&rates),
    });
    let top = report.as_object_mut().expect("a JSON object");
    if let Some(Value::Object(first)) = per_collider.get(colliders[0].name()) {
        top.extend(first.clone());
    }
    top.insert("per_collider".into(), Value::Object(per_collider));
    Ok(report)
}

/// One round of one collider's side: env and raw slices, and the comparison slices asked for.
#[allow(clippy::too_many_arguments)]
fn time_round(
    env: &mut VecEnv,
    raw: &mut RawStepper,
    t: &mut Tally,
    batches: &[Vec<f32>],
    slice: f64,
    opts: &EnvSimOptions,
    one_thread: bool,
    prefilter: bool,
) -> anyhow::Result<()> {
    let decimation = env.config().decimation;
    let (steps, e_time) = env_slice(env, batches, slice);
    let (r_steps, r_time) = raw.run_for(slice);
    if opts.compare_prefilter {
        mj::set_hfield_prefilter(false);
        let (s, time) = raw.run_for(slice);
        mj::set_hfield_prefilter(prefilter);
        t.prefilter_off.0 += s;
        t.prefilter_off.1 += time;
    }
    if one_thread {
        env.set_threads(1)?;
        raw.set_threads(1)?;
        let (steps, time) = env_slice(env, batches, slice);
        t.one_thread_env.0 += steps;
        t.one_thread_env.1 += time;
        let (s, time) = raw.run_for(slice);
        t.one_thread_raw.0 += s;
        t.one_thread_raw.1 += time;
        env.set_threads(opts.threads)?;
        raw.set_threads(opts.threads)?;
    }
    let e_rate = (steps * env.num_envs() * decimation) as f64 / e_time;
    t.round_ratios.push(e_rate / (r_steps as f64 / r_time));
    t.env.0 += steps;
    t.env.1 += e_time;
    t.raw.0 += r_steps;
    t.raw.1 += r_time;
    Ok(())
}

/// The figures of one collider's side.
fn side_figures(
    env: &VecEnv,
    raw: &RawStepper,
    pool: &[ModelVariant],
    t: &Tally,
    decimation: usize,
    opts: &EnvSimOptions,
) -> serde_json::Map<String, Value> {
    let n = env.num_envs();
    let env_steps_per_s = (t.env.0 * n) as f64 / t.env.1;
    let env_physics_per_s = env_steps_per_s * decimation as f64;
    let raw_per_s = t.raw.0 as f64 / t.raw.1;
    let raw_off_per_s = opts
        .compare_prefilter
        .then(|| t.prefilter_off.0 as f64 / t.prefilter_off.1);
    let one_thread = t.one_thread_env.1 > 0.0;
    let env_one_per_s = one_thread.then(|| (t.one_thread_env.0 * n) as f64 / t.one_thread_env.1);
    let raw_one_per_s = one_thread.then(|| t.one_thread_raw.0 as f64 / t.one_thread_raw.1);
    let env_data = (0..n).map(|i| env.data(i));
    let arena_high_water = env_data
        .clone()
        .map(|d| d.arena_high_water())
        .max()
        .unwrap_or(0)
        .max(raw.arena_high_water());
    let profile = raw.profile();
    let figures = json!({
        "policy_steps": t.env.0 * n,
        "seconds": t.env.1,
        "raw_seconds": t.raw.1,
        "env_steps_per_s": env_steps_per_s,
        "env_physics_steps_per_s": env_physics_per_s,
        "raw_physics_steps_per_s": raw_per_s,
        "overhead_ratio": env_physics_per_s / raw_per_s,
        "overhead_ratio_median_round": median(t.round_ratios.clone()),
        "overhead_ratio_rounds": t.round_ratios,
        "bytes_per_env": env.bytes_per_env(),
        "raw_bytes_per_env": raw.bytes_per_instance(),
        "model_pool_bytes": pool.iter().map(|v| v.model.bytes()).sum::<usize>(),
        "arena_bytes": env.robot().model.arena_bytes(),
        "arena_high_water": arena_high_water,
        "warnings": warnings_by_kind(env_data.chain(raw.datas())),
        "warning_messages": t.warning_messages,
        "episodes": env.counters.episodes,
        "physics_blowups": env.counters.physics_blowups,
        "raw_fatal_errors": raw.fatal_errors(),
        "raw_stage_shares": stage_shares(&profile),
        "raw_profile": profile,
        "raw_physics_steps_per_s_prefilter_off": raw_off_per_s,
        "prefilter_speedup": raw_off_per_s.map(|r| raw_per_s / r),
        "env_steps_per_s_one_thread": env_one_per_s,
        "thread_scaling": env_one_per_s.map(|r| env_steps_per_s / r),
        "raw_physics_steps_per_s_one_thread": raw_one_per_s,
        "raw_thread_scaling": raw_one_per_s.map(|r| raw_per_s / r),
    });
    match figures {
        Value::Object(map) => map,
        _ => unreachable!("json! of an object"),
    }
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
