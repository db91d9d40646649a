//! `gaitforge train`: a training run from a config, or the continuation of one.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::job::{Job, exit_code};
use super::stop::stop_flag;
use crate::config::load_toml_with_overrides;
use crate::shipped_files::shipped_path;
use crate::train::{CONFIG_FILE, RunOptions, TrainConfig, train_as};

/// The config `gaitforge train` uses without `--config`.
pub const DEFAULT_TRAIN_CONFIG: &str = "configs/hexapod_stage1.toml";

#[derive(Debug, Args)]
pub struct TrainArgs {
    /// Training config (TOML). Default: the hexapod's stage 1, sized for a 2-core machine.
    #[arg(long, value_name = "PATH.toml")]
    pub config: Option<PathBuf>,
    /// Override a config key, e.g. `--set iterations=50 --set env.num_envs=256`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Run folder for checkpoints, metrics.csv and the resolved config (default:
    /// runs/<config name>, numbered if it exists).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the run in DIR from its checkpoint and config (plus any --set).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "out"])]
    pub resume: Option<PathBuf>,
    /// With --resume: start the discriminator, its normalizer and its replay buffer afresh,
    /// for a run folder without `amp_state.safetensors` (a shipped stage-2 policy); the
    /// policy, critic, optimizer and normalizers still continue from the checkpoint.
    #[arg(long, requires = "resume")]
    pub new_discriminator: bool,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: TrainArgs) -> anyhow::Result<ExitCode> {
    let job = Job::connect()?;
    let (config_path, out_dir, resume) = run_folder(
        args.resume.as_deref(),
        args.config.as_deref(),
        DEFAULT_TRAIN_CONFIG,
        args.out.as_deref(),
    )?;
    let out_dir = job.same_folder(out_dir);
    let cfg: TrainConfig = load_toml_with_overrides(&config_path, &args.overrides)?;
    let stop = stop_flag();
    job.arm_stop_note("train", &out_dir);
    if job.is_root() {
        eprintln!(
            "training {} for {} iterations ({} envs x {} steps{}) into {}",
            cfg.robot,
            cfg.iterations,
            cfg.env.num_envs,
            cfg.ppo.num_steps_per_env,
            job.describe(cfg.threads),
            out_dir.display()
        );
    }
    let opts = RunOptions {
        resume,
        progress: !args.quiet && job.is_root(),
        new_discriminator: args.new_discriminator,
    };
    let outcome = train_as(job.comm.clone(), &cfg, &out_dir, &opts, stop)
        .with_context(|| format!("training with {}", config_path.display()))?;
    job.report_traffic(outcome.iterations);
    if job.is_root() {
        eprintln!(
            "{} after {} iterations, {} policy steps in {:.0} s; checkpoint {}",
            if outcome.interrupted {
                "stopped"
            } else {
                "done"
            },
            outcome.iterations,
            outcome.policy_steps,
            outcome.wall_seconds,
            outcome.checkpoint.display()
        );
    }
    Ok(exit_code(outcome.interrupted))
}

/// The config to read, the run folder and whether to resume: `resume`'s folder and its
/// config, or `config` (default `default_config`, looked up like shipped files) into `out`
/// (default runs/<config name>, numbered if it exists).
pub(super) fn run_folder(
    resume: Option<&Path>,
    config: Option<&Path>,
    default_config: &str,
    out: Option<&Path>,
) -> anyhow::Result<(PathBuf, PathBuf, bool)> {
    Ok(match resume {
        Some(dir) => (dir.join(CONFIG_FILE), dir.to_path_buf(), true),
        None => {
            let path = shipped_path(config.unwrap_or(Path::new(default_config)))?;
            let out = out.map_or_else(|| fresh_run_dir(&path), Path::to_path_buf);
            (path, out, false)
        }
    })
}

fn fresh_run_dir(config: &Path) -> PathBuf {
    let stem = config.file_stem().and_then(|s| s.to_str()).unwrap_or("run");
    let base = PathBuf::from("runs").join(stem);
    if !base.exists() {
        return base;
    }
    (2..)
        .map(|i| PathBuf::from("runs").join(format!("{stem}-{i}")))
        .find(|p| !p.exists())
        .expect("some numbered folder is free")
}
