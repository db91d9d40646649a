//! `gaitforge eval sim2sim --policy CKPT`: the stair test and the velocity-tracking test under
//! each physics setting of [`crate::eval::sim2sim_settings`], against the training physics.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use super::trial_env::trial_env_with;
use crate::atomic_write::write_atomic;
use crate::cli::args::{JsonArg, PolicyArgs, ThreadsArg};
use crate::env::VecEnv;
use crate::eval::{
    DelayedObservation, Direction, GaitEvalConfig, Policy, Sim2SimRow, StairsEvalConfig, eval_gait,
    eval_stairs, evaluation_config, sim2sim_settings,
};
use crate::shipped_files::shipped_path;

#[derive(Debug, Args)]
pub struct Sim2SimArgs {
    #[command(flatten)]
    pub source: PolicyArgs,
    /// Stair trials per riser height and direction, per setting.
    #[arg(
        long,
        default_value_t = 20,
        value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100_000)
    )]
    pub trials: usize,
    /// Seed of the stair test's randomized starts.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// The stair preset.
    #[arg(
        long,
        value_name = "PRESET.toml",
        default_value = "terrains/stairs_eval.toml"
    )]
    pub terrain: PathBuf,
    /// Only these settings (comma-separated names; default: all).
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub settings: Vec<String>,
    /// Folder for sim2sim.json.
    #[arg(long, value_name = "DIR", default_value = "runs/eval_sim2sim")]
    pub out: PathBuf,
    #[command(flatten)]
    pub threads: ThreadsArg,
    #[command(flatten)]
    pub json: JsonArg,
}

pub fn run(args: Sim2SimArgs) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let mut source = args.source.load()?;
    let terrain = shipped_path(&args.terrain)?;
    let all = sim2sim_settings();
    for name in &args.settings {
        anyhow::ensure!(
            all.iter().any(|s| s.name == name),
            "--settings: no setting `{name}`; the settings are {}",
            all.iter().map(|s| s.name).collect::<Vec<_>>().join(", ")
        );
    }
    let chosen: Vec<_> = all
        .into_iter()
        .filter(|s| args.settings.is_empty() || args.settings.iter().any(|n| n == s.name))
        .collect();
    let base = evaluation_config(&source.env);
    let mut rows = Vec::new();
    let mut heights = Vec::new();
    for setting in &chosen {
        let cfg = setting.env_config(&base);
        // A delayed observation is memory: batched only when the policy itself batches.
        let batchable = (source.policy.is_memoryless() && setting.latency_steps == 0)
            || source.policy.batch(1).is_some();
        let mut env = trial_env_with(
            &source.robot_config,
            &source.name,
            cfg.clone(),
            batchable,
            &terrain,
            args.trials,
            args.threads.threads,
        )?;
        let mut delayed;
        let policy: &mut dyn Policy = if setting.latency_steps > 0 {
            delayed = DelayedObservation::new(source.policy.as_mut(), setting.latency_steps);
            &mut delayed
        } else {
            source.policy.as_mut()
        };
        let stairs = eval_stairs(
            &mut env,
            policy,
            &StairsEvalConfig {
                trials: args.trials,
                seed: args.seed,
                ..StairsEvalConfig::default()
            },
        )
        .with_context(|| format!("the stair test under `{}`", setting.name))?;
        heights = stairs.heights_m.clone();
        let mut flat_cfg = cfg;
        flat_cfg.num_envs = 1;
        let mut flat = VecEnv::new(&source.robot_config, None, flat_cfg, 1)
            .with_context(|| format!("the flat env under `{}`", setting.name))?;
        let gait = eval_gait(&mut flat, policy, &GaitEvalConfig::default())
            .with_context(|| format!("the tracking test under `{}`", setting.name))?;
        let by = |d: Direction| -> Vec<f64> {
            stairs
                .cells
                .iter()
                .filter(|c| c.direction == d)
                .map(|c| c.success)
                .collect()
        };
        let row = Sim2SimRow {
            setting: setting.name.into(),
            description: setting.description.into(),
            stairs_up: by(Direction::Up),
            stairs_down: by(Direction::Down),
            lin_vel_rms_error: gait.lin_vel_rms_error,
            yaw_rate_rms_error: gait.yaw_rate_rms_error,
            tracking_falls: gait.falls,
        };
        if !args.json.json {
            eprintln!(
                "{:<14} up {} down {} | lin rms {:.3} m/s, yaw rms {:.3} rad/s, falls {}",
                row.setting,
                percents(&row.stairs_up),
                percents(&row.stairs_down),
                row.lin_vel_rms_error,
                row.yaw_rate_rms_error,
                row.tracking_falls
            );
        }
        rows.push(row);
    }
    let json = serde_json::json!({
        "policy": source.name,
        "terrain": terrain.display().to_string(),
        "heights_m": heights,
        "trials_per_cell": args.trials,
        "rows": rows,
        "wall_s": started.elapsed().as_secs_f64(),
    });
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let file = args.out.join("sim2sim.json");
    write_atomic(
        &file,
        (serde_json::to_string_pretty(&json)? + "\n").as_bytes(),
    )
    .with_context(|| format!("writing {}", file.display()))?;
    if !args.json.json {
        print_table(&rows, &heights);
    }
    println!("{json}");
    Ok(ExitCode::SUCCESS)
}

fn percents(v: &[f64]) -> String {
    v.iter()
        .map(|s| format!("{:.0}%", 100.0 * s))
        .collect::<Vec<_>>()
        .join("/")
}

fn print_table(rows: &[Sim2SimRow], heights: &[f64]) {
    let hs: Vec<String> = heights
        .iter()
        .map(|h| format!("{:.0}", 100.0 * h))
        .collect();
    println!(
        "{:<14} {:>16} {:>16} {:>9} {:>9} {:>6}   (stairs at {} cm)",
        "setting",
        "up",
        "down",
        "lin rms",
        "yaw rms",
        "falls",
        hs.join("/")
    );
    for r in rows {
        println!(
            "{:<14} {:>16} {:>16} {:>9.3} {:>9.3} {:>6}   {}",
            r.setting,
            percents(&r.stairs_up),
            percents(&r.stairs_down),
            r.lin_vel_rms_error,
            r.yaw_rate_rms_error,
            r.tracking_falls,
            r.description
        );
    }
}
