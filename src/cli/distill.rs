//! `gaitforge distill`: a student from a stage-2 teacher, or the continuation of one.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::job::{Job, exit_code};
use super::stop::stop_flag;
use super::train::run_folder;
use crate::config::load_toml_with_overrides;
use crate::train::RunOptions;
use crate::train::distill::{DistillConfig, distill_as};

/// The config `gaitforge distill` uses without `--config`.
pub const DEFAULT_DISTILL_CONFIG: &str = "configs/hexapod_student.toml";

#[derive(Debug, Args)]
pub struct DistillArgs {
    /// The stage-2 teacher (run folder or checkpoint); overrides the config's `teacher`.
    #[arg(long, value_name = "DIR")]
    pub teacher: Option<PathBuf>,
    /// Distillation config (TOML). Default: the hexapod's student, sized for a 2-core machine.
    #[arg(long, value_name = "PATH.toml")]
    pub config: Option<PathBuf>,
    /// Override a config key, e.g. `--set iterations=50 --set student.learning_rate=5e-4`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Run folder for the checkpoint, metrics.csv and the resolved config (default:
    /// runs/<config name>, numbered if it exists).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Continue the run in DIR from its checkpoint and config (plus any --set).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["config", "out", "teacher"])]
    pub resume: Option<PathBuf>,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
}

pub fn run(args: DistillArgs) -> anyhow::Result<ExitCode> {
    let job = Job::connect()?;
    let (config_path, out_dir, resume) = run_folder(
        args.resume.as_deref(),
        args.config.as_deref(),
        DEFAULT_DISTILL_CONFIG,
        args.out.as_deref(),
    )?;
    let mut overrides = args.overrides.clone();
    if let Some(teacher) = &args.teacher {
        overrides.push(format!("teacher={:?}", teacher.display().to_string()));
    }
    let out_dir = job.same_folder(out_dir);
    let cfg: DistillConfig = load_toml_with_overrides(&config_path, &overrides)?;
    let stop = stop_flag();
    job.arm_stop_note("distill", &out_dir);
    if job.is_root() {
        eprintln!(
            "distilling {} for {} iterations{} into {}",
            cfg.teacher,
            cfg.iterations,
            job.describe(cfg.threads),
            out_dir.display()
        );
    }
    let opts = RunOptions {
        resume,
        progress: !args.quiet && job.is_root(),
        new_discriminator: false,
    };
    let outcome = distill_as(job.comm.clone(), &cfg, &out_dir, &opts, stop)
        .with_context(|| format!("distilling with {}", config_path.display()))?;
    job.report_traffic(outcome.iterations);
    if !job.is_root() {
        return Ok(exit_code(outcome.interrupted));
    }
    eprintln!(
        "{} after {} iterations, {} policy steps in {:.0} s (imitation {:.5}, reconstruction \
         {:.5}); checkpoint {}",
        if outcome.interrupted {
            "stopped"
        } else {
            "done"
        },
        outcome.iterations,
        outcome.policy_steps,
        outcome.wall_seconds,
        outcome.last.imitation_loss,
        outcome.last.reconstruction_loss,
        outcome.checkpoint.display()
    );
    Ok(exit_code(outcome.interrupted))
}
