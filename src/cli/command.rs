//! The verbs of the command line and their dispatch.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

use super::{bench, distill, eval, export, pipeline, play, record, robots, terrain, train};

/// gaitforge: natural, robust legged gaits on CPU (MuJoCo + PPO/AMP).
#[derive(Debug, Parser)]
#[command(name = "gaitforge", version, about)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// List the built-in robots and validate their configs, check one, or draft one from an MJCF.
    Robots(robots::RobotsArgs),
    /// Measure speeds; the last line printed is a JSON object.
    #[command(subcommand)]
    Bench(bench::BenchCommand),
    /// Generate a terrain preset: summary, shaded PNG, MuJoCo ray-cast check.
    Terrain(terrain::TerrainArgs),
    /// Train a policy (default: the hexapod's stage 1 on flat ground).
    Train(train::TrainArgs),
    /// Distill a stage-2 teacher into the blind LSTM student by DAgger (default: the hexapod's).
    Distill(distill::DistillArgs),
    /// Record the experience dataset (AMP states) of a policy on flat ground, as MCAP.
    Record(record::RecordArgs),
    /// Roll a policy out and log base pose, joints, contacts and velocities as MCAP.
    Play(play::PlayArgs),
    /// Write a policy as ONNX (normalization, LSTM state, deployment metadata) and check the
    /// file with a runtime; the last line is a JSON object.
    Export(export::ExportArgs),
    /// Evaluate a policy; the last line is a JSON object.
    #[command(subcommand)]
    Eval(eval::EvalCommand),
    /// The whole method in one resumable command: stage 1, record, stage 2, distill, then
    /// eval stairs and eval gait on the student, each stage in its own folder (default: the
    /// hexapod's). The last line is a JSON object.
    Pipeline(pipeline::PipelineArgs),
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    if let Some(launch) = crate::dist::detect().filter(|l| l.size > 1)
        && !matches!(cli.command, Command::Train(_) | Command::Distill(_))
    {
        anyhow::bail!(
            "started as rank {} of {}: only `gaitforge train` and `distill` run across ranks \
             (docs/cluster.md); run this verb as one process",
            launch.rank,
            launch.size
        );
    }
    match cli.command {
        Command::Robots(args) => robots::run(args),
        Command::Bench(cmd) => bench::run(cmd),
        Command::Terrain(args) => terrain::run(args),
        Command::Train(args) => train::run(args),
        Command::Distill(args) => distill::run(args),
        Command::Record(args) => record::run(args),
        Command::Play(args) => play::run(args),
        Command::Export(args) => export::run(args),
        Command::Eval(cmd) => eval::run(cmd),
        Command::Pipeline(args) => pipeline::run(args),
    }
}
