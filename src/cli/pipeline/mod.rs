//! `gaitforge pipeline --robot hexapod [--out DIR]`: the whole method as one resumable command
//! (docs/pipeline.md): stage 1, the experience recording, stage 2, the student, then `eval
//! stairs` and `eval gait` on the student, each stage in its own folder under DIR. A stage
//! that finished left `stage.json` in its folder and is skipped; a training stage that was
//! interrupted continues from its checkpoint; so the same command after a kill or Ctrl-C goes
//! on where it stopped.

mod config;

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use serde::{Deserialize, Serialize};

pub use config::{EvalStage, PipelineConfig, RecordStage, StageConfig};

use super::args::{ClipArgs, ColliderArg, JsonArg, PolicyArgs, ThreadsArg};
use super::eval::gait::{self, GaitArgs};
use super::eval::stairs::{self, StairsArgs};
use super::record::{self, RecordArgs};
use super::stop::stop_flag;
use crate::atomic_write::write_atomic;
use crate::config::load_toml_with_overrides;
use crate::shipped_files::shipped_path;
use crate::train::distill::{DistillConfig, distill};
use crate::train::{CHECKPOINT_FILE, CONFIG_FILE, RunOptions, TrainConfig, train};

/// The file that marks a finished stage.
pub const STAGE_FILE: &str = "stage.json";
/// The pipeline's summary in DIR.
pub const SUMMARY_FILE: &str = "pipeline.json";
/// The seconds of a stage's invocations that were stopped before it finished, in its folder.
pub const PARTS_FILE: &str = "stage_parts.json";

#[derive(Debug, Args)]
pub struct PipelineArgs {
    /// The robot whose pipeline config to run (configs/pipeline/ROBOT.toml).
    #[arg(long, default_value = "hexapod", conflicts_with = "config")]
    pub robot: String,
    /// A pipeline config of your own instead (TOML; keys as in configs/pipeline/hexapod.toml).
    #[arg(long, value_name = "PATH.toml")]
    pub config: Option<PathBuf>,
    /// The pipeline's folder; run the same command again to continue it.
    #[arg(long, value_name = "DIR", default_value = "runs/pipeline")]
    pub out: PathBuf,
    /// No progress output from the training stages.
    #[arg(long)]
    pub quiet: bool,
}

/// What `stage.json` holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageRecord {
    pub stage: String,
    /// Seconds the stage took: the sum of `parts_s`.
    pub wall_s: f64,
    /// Seconds of each invocation that worked on the stage, in order; the last finished it.
    /// Empty in a record written before parts were kept (then `wall_s` is the last one's).
    #[serde(default)]
    pub parts_s: Vec<f64>,
    /// Whether the finishing invocation continued an interrupted run.
    pub resumed: bool,
    /// The stage's own headline figures.
    pub result: serde_json::Value,
}

/// One stage in the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StageStatus {
    pub stage: String,
    pub folder: String,
    /// "ran" (finished by this invocation) or "skipped" (finished before).
    pub status: String,
    pub record: StageRecord,
}

/// `pipeline.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PipelineSummary {
    pub config: String,
    pub stages: Vec<StageStatus>,
    /// Sum of the stages' wall-clock, s.
    pub total_wall_s: f64,
}

/// The stages in order: name and folder under DIR.
pub const STAGES: [(&str, &str); 6] = [
    ("stage1", "stage1"),
    ("record", "record"),
    ("stage2", "stage2"),
    ("distill", "student"),
    ("eval_stairs", "eval_stairs"),
    ("eval_gait", "eval_gait"),
];

/// How one stage ended in this invocation.
enum Ran {
    Done {
        resumed: bool,
        result: serde_json::Value,
    },
    /// Ctrl-C: the stage's checkpoint is written, no marker.
    Stopped,
}

fn read_record(folder: &Path) -> Option<StageRecord> {
    let text = std::fs::read_to_string(folder.join(STAGE_FILE)).ok()?;
    serde_json::from_str(&text).ok()
}

/// The seconds of the stage's earlier, stopped invocations (none when it has no parts file).
pub fn earlier_parts(folder: &Path) -> anyhow::Result<Vec<f64>> {
    let file = folder.join(PARTS_FILE);
    match std::fs::read_to_string(&file) {
        Ok(text) => serde_json::from_str(&text).with_context(|| {
            format!(
                "reading {} (a list of seconds; delete it to forget the earlier parts)",
                file.display()
            )
        }),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(e).with_context(|| format!("reading {}", file.display())),
    }
}

/// Adds the seconds of an invocation that stopped before the stage finished to its parts file;
/// returns all parts so far. A stage folder that was cleared (a fresh start) has none.
pub fn add_stopped_part(folder: &Path, seconds: f64) -> anyhow::Result<Vec<f64>> {
    let mut parts = earlier_parts(folder)?;
    parts.push(seconds);
    let file = folder.join(PARTS_FILE);
    write_atomic(&file, (serde_json::to_string(&parts)? + "\n").as_bytes())
        .with_context(|| format!("writing {}", file.display()))?;
    Ok(parts)
}

/// Loads the pipeline config of `args`, naming the file in errors.
fn load_config(args: &PipelineArgs) -> anyhow::Result<(PathBuf, PipelineConfig)> {
    let path = match &args.config {
        Some(p) => shipped_path(p)?,
        None => {
            let name = PathBuf::from(format!("configs/pipeline/{}.toml", args.robot));
            shipped_path(&name).with_context(|| {
                format!(
                    "no pipeline config for robot `{}` (configs/pipeline/ has one per robot; \
                     pass --config for your own)",
                    args.robot
                )
            })?
        }
    };
    let cfg: PipelineConfig = load_toml_with_overrides(&path, &[])?;
    Ok((path, cfg))
}

/// A training stage's config: the file plus its `set`, plus the pipeline's own keys.
fn stage_overrides(stage: &StageConfig, extra: Vec<String>) -> Vec<String> {
    let mut sets = stage.set.clone();
    sets.extend(extra);
    sets
}

fn quoted(p: &Path) -> String {
    format!("{:?}", p.display().to_string())
}

/// Where a training stage's config comes from: the config it resolved when it started, to
/// continue from its checkpoint, or (clearing what an unfinished start left) the stage's file
/// with its overrides and `extra`. Returns the file, the overrides and whether it resumes.
fn stage_source(
    stage: &StageConfig,
    extra: Vec<String>,
    folder: &Path,
) -> anyhow::Result<(PathBuf, Vec<String>, bool)> {
    if folder.join(CHECKPOINT_FILE).is_file() {
        return Ok((folder.join(CONFIG_FILE), Vec::new(), true));
    }
    clear(folder)?;
    Ok((
        shipped_path(&stage.config)?,
        stage_overrides(stage, extra),
        false,
    ))
}

/// Runs a training stage into `folder`: fresh, or continued from its checkpoint.
fn run_train(
    stage: &StageConfig,
    extra: Vec<String>,
    folder: &Path,
    quiet: bool,
) -> anyhow::Result<Ran> {
    let (path, sets, resumed) = stage_source(stage, extra, folder)?;
    let cfg: TrainConfig = load_toml_with_overrides(&path, &sets)?;
    let opts = RunOptions {
        resume: resumed,
        progress: !quiet,
        new_discriminator: false,
    };
    let o = train(&cfg, folder, &opts, stop_flag())
        .with_context(|| format!("training with {}", path.display()))?;
    if o.interrupted {
        return Ok(Ran::Stopped);
    }
    Ok(Ran::Done {
        resumed,
        result: serde_json::json!({
            "iterations": o.iterations,
            "policy_steps_this_invocation": o.policy_steps,
            "mean_episode_reward": o.last_mean_reward,
        }),
    })
}

/// Empties a stage folder that holds no checkpoint (what an interrupted stage left).
fn clear(folder: &Path) -> anyhow::Result<()> {
    if folder.exists() {
        std::fs::remove_dir_all(folder)
            .with_context(|| format!("clearing the unfinished stage {}", folder.display()))?;
    }
    Ok(())
}

fn policy(dir: &Path) -> PolicyArgs {
    PolicyArgs {
        policy: dir.display().to_string(),
        robot: None,
        collider: ColliderArg { collider: None },
    }
}

/// Runs stage `name` with its folder `folder` under `dir`.
fn run_stage(
    name: &str,
    dir: &Path,
    folder: &Path,
    cfg: &PipelineConfig,
    quiet: bool,
) -> anyhow::Result<Ran> {
    let stage1 = dir.join("stage1");
    let experience = dir.join("record").join("experience.mcap");
    let stage2 = dir.join("stage2");
    let student = dir.join("student");
    match name {
        "stage1" => run_train(&cfg.stage1, Vec::new(), folder, quiet),
        "record" => {
            clear(folder)?;
            std::fs::create_dir_all(folder)
                .with_context(|| format!("creating {}", folder.display()))?;
            let args = RecordArgs {
                source: policy(&stage1),
                out: experience.clone(),
                warmup_s: cfg.record.warmup_s,
                allow_falls: cfg.record.allow_falls,
            };
            let o = record::execute(&args, args.source.load()?)?;
            Ok(Ran::Done {
                resumed: false,
                result: serde_json::to_value(&o)?,
            })
        }
        "stage2" => {
            let mut extra = vec![format!("experience={}", quoted(&experience))];
            let base: TrainConfig =
                load_toml_with_overrides(&shipped_path(&cfg.stage2.config)?, &cfg.stage2.set)?;
            if !base.init_from.is_empty() {
                extra.push(format!("init_from={}", quoted(&stage1)));
            }
            run_train(&cfg.stage2, extra, folder, quiet)
        }
        "distill" => {
            let teacher = vec![format!("teacher={}", quoted(&stage2))];
            let (path, sets, resumed) = stage_source(&cfg.distill, teacher, folder)?;
            let dc: DistillConfig = load_toml_with_overrides(&path, &sets)?;
            let opts = RunOptions {
                resume: resumed,
                progress: !quiet,
                new_discriminator: false,
            };
            let o = distill(&dc, folder, &opts, stop_flag())
                .with_context(|| format!("distilling with {}", path.display()))?;
            if o.interrupted {
                return Ok(Ran::Stopped);
            }
            Ok(Ran::Done {
                resumed,
                result: serde_json::json!({
                    "iterations": o.iterations,
                    "imitation_loss": o.last.imitation_loss,
                    "reconstruction_loss": o.last.reconstruction_loss,
                }),
            })
        }
        "eval_stairs" => {
            let args = StairsArgs {
                source: policy(&student),
                trials: cfg.eval.stairs_trials,
                seed: 0,
                terrain: PathBuf::from("terrains/stairs_eval.toml"),
                out: folder.to_path_buf(),
                contact_threshold: 0.0,
                threads: ThreadsArg {
                    threads: cfg.eval.threads,
                },
                video: ClipArgs::none(),
                json: JsonArg { json: true },
            };
            let o = stairs::execute(&args, args.source.load()?)?;
            Ok(Ran::Done {
                resumed: false,
                result: serde_json::json!({
                    "success": o.report.success,
                    "heights_m": o.report.heights_m,
                    "gait": o.report.gait,
                }),
            })
        }
        "eval_gait" => {
            let args = GaitArgs {
                source: policy(&student),
                terrain: None,
                out: folder.to_path_buf(),
                seconds: cfg.eval.gait_seconds,
                discard_s: 1.0,
                contact_threshold: 0.0,
                video: ClipArgs::none(),
                json: JsonArg { json: true },
            };
            let o = gait::execute(&args, args.source.load()?)?;
            Ok(Ran::Done {
                resumed: false,
                result: serde_json::json!({
                    "group_phase_spread": o.report.group_phase_spread,
                    "group_offset": o.report.group_offset,
                    "duty_factor": o.report.duty_factor,
                    "lin_vel_rms_error": o.report.lin_vel_rms_error,
                    "falls": o.report.falls,
                }),
            })
        }
        other => unreachable!("no stage `{other}`"),
    }
}

/// Runs or continues the pipeline; `None` when Ctrl-C stopped it.
pub fn execute(args: &PipelineArgs) -> anyhow::Result<Option<PipelineSummary>> {
    let (path, cfg) = load_config(args)?;
    let dir = &args.out;
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    let mut stages = Vec::new();
    for (name, sub) in STAGES {
        let folder = dir.join(sub);
        if let Some(record) = read_record(&folder) {
            eprintln!(
                "pipeline: {name} complete ({:.0} s), skipped",
                record.wall_s
            );
            stages.push(StageStatus {
                stage: name.into(),
                folder: folder.display().to_string(),
                status: "skipped".into(),
                record,
            });
            continue;
        }
        eprintln!("pipeline: {name} into {}", folder.display());
        let started = Instant::now();
        match run_stage(name, dir, &folder, &cfg, args.quiet)
            .with_context(|| format!("pipeline stage {name} ({})", folder.display()))?
        {
            Ran::Stopped => {
                let parts = add_stopped_part(&folder, started.elapsed().as_secs_f64())?;
                eprintln!(
                    "pipeline: stopped in {name} after {:.0} s in {} part(s); its checkpoint is \
                     written, the same command continues",
                    parts.iter().sum::<f64>(),
                    parts.len()
                );
                return Ok(None);
            }
            Ran::Done { resumed, result } => {
                // A stage that started afresh cleared its folder, parts file included.
                let mut parts_s = earlier_parts(&folder)?;
                parts_s.push(started.elapsed().as_secs_f64());
                let record = StageRecord {
                    stage: name.into(),
                    wall_s: parts_s.iter().sum(),
                    parts_s,
                    resumed,
                    result,
                };
                let file = folder.join(STAGE_FILE);
                write_atomic(
                    &file,
                    (serde_json::to_string_pretty(&record)? + "\n").as_bytes(),
                )
                .with_context(|| format!("writing {}", file.display()))?;
                eprintln!(
                    "pipeline: {name} done in {:.0} s ({} part(s))",
                    record.wall_s,
                    record.parts_s.len()
                );
                stages.push(StageStatus {
                    stage: name.into(),
                    folder: folder.display().to_string(),
                    status: "ran".into(),
                    record,
                });
            }
        }
    }
    let summary = PipelineSummary {
        config: path.display().to_string(),
        total_wall_s: stages.iter().map(|s| s.record.wall_s).sum(),
        stages,
    };
    let file = dir.join(SUMMARY_FILE);
    write_atomic(
        &file,
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )
    .with_context(|| format!("writing {}", file.display()))?;
    Ok(Some(summary))
}

/// Runs `pipeline`; the last line printed is the summary as one JSON object.
pub fn run(args: PipelineArgs) -> anyhow::Result<ExitCode> {
    let Some(summary) = execute(&args)? else {
        return Ok(ExitCode::from(130));
    };
    println!("{:<12} {:<8} {:>10}  folder", "stage", "status", "wall (s)");
    for s in &summary.stages {
        println!(
            "{:<12} {:<8} {:>10.0}  {}",
            s.stage, s.status, s.record.wall_s, s.folder
        );
    }
    println!(
        "total {:.0} s; wrote {}",
        summary.total_wall_s,
        args.out.join(SUMMARY_FILE).display()
    );
    println!("{}", serde_json::to_string(&summary)?);
    Ok(ExitCode::SUCCESS)
}
