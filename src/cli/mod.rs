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
}

/// Runs one parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Robots(args) => robots::run(args),
        Command::Bench(cmd) => bench::run(cmd),
        Command::Terrain(args) => terrain::run(args),
        Command::Train(args) => train::run(args),
    }
}
