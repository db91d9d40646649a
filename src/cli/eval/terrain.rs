//! `gaitforge eval terrain --policy CKPT [--trials N] [--terrain PRESET] [--json]`: success per
//! terrain type and level of a preset, as a table and a heat map. Criteria: docs/eval.md,
//! "eval terrain".

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;

use super::trial_env::trial_env;
use crate::atomic_write::write_atomic;
use crate::cli::args::{JsonArg, PolicyArgs, ThreadsArg};
use crate::cli::policy_source::PolicySource;
use crate::eval::{TerrainEvalConfig, TerrainReport, eval_terrain, success_heatmap_png};
use crate::shipped_files::shipped_path;

#[derive(Debug, Args)]
pub struct TerrainEvalArgs {
    #[command(flatten)]
    pub source: PolicyArgs,
    /// Trials per tile.
    #[arg(
        long,
        default_value_t = 10,
        value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=100_000)
    )]
    pub trials: usize,
    /// Seed of the random headings and commands.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Terrain preset whose tiles are tested (its [scan] must match the policy's).
    #[arg(
        long,
        value_name = "PRESET.toml",
        default_value = "terrains/curriculum.toml"
    )]
    pub terrain: PathBuf,
    /// Folder for terrain_success.png and terrain.json.
    #[arg(long, value_name = "DIR", default_value = "runs/eval_terrain")]
    pub out: PathBuf,
    /// Foot force above which a foot counts as in contact, N (0 = 2% of the robot's weight).
    #[arg(long, default_value_t = 0.0)]
    pub contact_threshold: f64,
    #[command(flatten)]
    pub threads: ThreadsArg,
    #[command(flatten)]
    pub json: JsonArg,
}

/// What `eval terrain` measured and wrote.
#[derive(Debug, Clone)]
pub struct TerrainEvalOutcome {
    pub report: TerrainReport,
    /// The report with the run's own keys (policy, terrain, files, wall_s).
    pub json: serde_json::Value,
    pub heatmap_png: PathBuf,
    pub json_file: PathBuf,
}

pub fn execute(
    args: &TerrainEvalArgs,
    mut source: PolicySource,
) -> anyhow::Result<TerrainEvalOutcome> {
    let started = Instant::now();
    let terrain = shipped_path(&args.terrain)?;
    // One batch holds a trial of every tile (up to the batch limit).
    let tiles = crate::terrain::TerrainConfig::from_path(&terrain)
        .map(|c| c.levels * c.columns)
        .unwrap_or(1);
    let mut env = trial_env(&source, &terrain, tiles * args.trials, args.threads.threads)?;
    let cfg = TerrainEvalConfig {
        trials: args.trials,
        seed: args.seed,
        contact_threshold_n: args.contact_threshold,
        ..TerrainEvalConfig::default()
    };
    let report = eval_terrain(&mut env, source.policy.as_mut(), &cfg)
        .with_context(|| format!("the terrain test on {}", terrain.display()))?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let heatmap_png = args.out.join("terrain_success.png");
    let columns: Vec<String> = (0..report.levels).map(|l| l.to_string()).collect();
    let title = format!(
        "{} driven by {}: success over {} trials per tile ({:.0}% overall)",
        report.robot,
        source.name,
        report.trials_per_tile,
        100.0 * report.overall
    );
    success_heatmap_png(
        &report.types,
        &columns,
        &report.success,
        &title,
        "Level",
        &heatmap_png,
    )?;
    let mut json = serde_json::to_value(&report)?;
    let extra = [
        ("policy", serde_json::json!(source.name)),
        ("terrain", serde_json::json!(terrain.display().to_string())),
        (
            "heatmap_png",
            serde_json::json!(heatmap_png.display().to_string()),
        ),
        ("wall_s", serde_json::json!(started.elapsed().as_secs_f64())),
    ];
    if let Some(map) = json.as_object_mut() {
        for (k, v) in extra {
            map.insert(k.into(), v);
        }
    }
    let json_file = args.out.join("terrain.json");
    write_atomic(
        &json_file,
        (serde_json::to_string_pretty(&json)? + "\n").as_bytes(),
    )
    .with_context(|| format!("writing {}", json_file.display()))?;
    Ok(TerrainEvalOutcome {
        report,
        json,
        heatmap_png,
        json_file,
    })
}

/// Runs `eval terrain`; the last line printed is the report as one JSON object.
pub fn run(args: TerrainEvalArgs) -> anyhow::Result<ExitCode> {
    let o = execute(&args, args.source.load()?)?;
    let r = &o.report;
    if !args.json.json {
        println!(
            "{} on {}, {} trials per tile, vx {:.1}-{:.1} m/s, random heading; success = {:.1} m \
             from the tile centre within {:.1} s",
            r.robot,
            args.terrain.display(),
            r.trials_per_tile,
            r.speed_mps[0],
            r.speed_mps[1],
            r.goal_distance_m,
            r.time_limit_s
        );
        print!("  {:<16}", "type \\ level");
        for l in 0..r.levels {
            print!(" {l:>5}");
        }
        println!();
        for (name, row) in r.types.iter().zip(&r.success) {
            print!("  {name:<16}");
            for f in row {
                print!(" {:>5}", format!("{:.0}%", 100.0 * f));
            }
            println!();
        }
        println!("  overall {:.1}%", 100.0 * r.overall);
        println!(
            "wrote {}, {}",
            o.heatmap_png.display(),
            o.json_file.display()
        );
    }
    println!("{}", serde_json::to_string(&o.json)?);
    Ok(ExitCode::SUCCESS)
}
