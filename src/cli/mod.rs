//! Command-line interface: argument parsing and the verbs' glue. `main.rs` only calls [`run`].

mod bench;
mod bench_learner;
mod robots;
mod terrain;
mod train;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// gaitforge: natural, robust legged gaits on CPU (MuJoCo + PPO/AMP).
#[derive(Debug, Parser)]
#[command(name = "gaitforge", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the built-in robots and validate their configs, or check one config.
    Robots(robots::RobotsArgs),
    /// Measure speeds; the last line printed is a JSON object.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// Generate a terrain preset: summary, shaded PNG, MuJoCo ray-cast check.
    Terrain(terrain::TerrainArgs),
    /// Train a policy (default: the hexapod's stage 1 on flat ground).
    Train(train::TrainArgs),
    /// Record the experience dataset (AMP states) of a policy on flat ground, as MCAP.
    Record(crate::verbs::record::RecordArgs),
    /// Roll a policy out and log base pose, joints, contacts and velocities as MCAP.
    Play(crate::verbs::play::PlayArgs),
    /// Evaluate a policy; the last line is a JSON object.
    #[command(subcommand)]
    Eval(crate::verbs::eval_gait::EvalCommand),
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Robots(args) => robots::run(args),
        Command::Bench(cmd) => bench::run(cmd),
        Command::Terrain(args) => terrain::run(args),
        Command::Train(args) => train::run(args),
        Command::Record(args) => {
            let source = policy_source(&args.policy, &args.robot)?;
            crate::verbs::record::run(args, source)
        }
        Command::Play(args) => {
            let source = policy_source(&args.policy, &args.robot)?;
            crate::verbs::play::run(args, source)
        }
        Command::Eval(cmd) => {
            let source = policy_source(cmd.policy(), cmd.robot())?;
            crate::verbs::eval_gait::run(cmd, source)
        }
    }
}

/// `--policy`: a built-in controller's name, else a checkpoint file or run folder.
fn policy_source(policy: &str, robot: &str) -> anyhow::Result<crate::verbs::PolicySource> {
    if let Some(source) = crate::verbs::builtin_policy(policy, robot)? {
        return Ok(source);
    }
    crate::train::checkpoint_policy_source(std::path::Path::new(policy))
}
