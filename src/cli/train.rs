//! `gaitforge train`: a training run from a config, or the continuation of one.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::stop::{set_stop_note, stop_flag};
use crate::config::load_toml_with_overrides;
use crate::dist::Comm;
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
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: TrainArgs) -> anyhow::Result<ExitCode> {
    // Under mpirun/srun: this rank's communicator (an error without the `mpi` feature).
    let comm = crate::dist::connect()?;
    let root = comm.rank() == 0;
    let (config_path, out_dir, resume) = run_folder(
        args.resume.as_deref(),
        args.config.as_deref(),
        DEFAULT_TRAIN_CONFIG,
        args.out.as_deref(),
    )?;
    // A fresh folder is numbered by what exists; every rank takes rank 0's choice.
    let out_dir = same_on_every_rank(&*comm, out_dir);
    let cfg: TrainConfig = load_toml_with_overrides(&config_path, &args.overrides)?;
    let stop = stop_flag();
    let ranks = comm.size();
    if ranks > 1 {
        set_stop_note(format!(
            "rank {} of {ranks}: the job is ending (Ctrl-C, or the launcher stopping it after a              rank exited); every checkpoint in {} is written whole (temp file, then rename), so              the last one is intact: continue with `gaitforge train --resume {}`",
            comm.rank(),
            out_dir.display(),
            out_dir.display()
        ));
    }
    if root {
        eprintln!(
            "training {} for {} iterations ({} envs x {} steps{}) into {}",
            cfg.robot,
            cfg.iterations,
            cfg.env.num_envs,
            cfg.ppo.num_steps_per_env,
            if ranks > 1 {
                format!(", {ranks} ranks x {} threads", cfg.threads)
            } else {
                String::new()
            },
            out_dir.display()
        );
    }
    let opts = RunOptions {
        resume,
        progress: !args.quiet && root,
    };
    let outcome = train_as(comm.clone(), &cfg, &out_dir, &opts, stop)
        .with_context(|| format!("training with {}", config_path.display()))?;
    if ranks > 1 {
        let traffic = comm.stats();
        let per = outcome.iterations.max(1) as f64;
        eprintln!(
            "rank {}: communication {:.1} MB in {:.2} s ({:.2} MB, {:.3} s per iteration)",
            comm.rank(),
            traffic.bytes as f64 / 1e6,
            traffic.seconds,
            traffic.bytes as f64 / 1e6 / per,
            traffic.seconds / per
        );
    }
    if !root {
        return Ok(if outcome.interrupted {
            ExitCode::from(130)
        } else {
            ExitCode::SUCCESS
        });
    }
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
    Ok(if outcome.interrupted {
        ExitCode::from(130)
    } else {
        ExitCode::SUCCESS
    })
}

/// Rank 0's `path` on every rank.
fn same_on_every_rank(comm: &dyn Comm, path: PathBuf) -> PathBuf {
    if comm.size() == 1 {
        return path;
    }
    let text = path.to_string_lossy().into_owned();
    let all = comm.all_gather_bytes(text.as_bytes());
    PathBuf::from(String::from_utf8_lossy(&all[0]).into_owned())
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
