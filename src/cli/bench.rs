use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Subcommand};

use crate::bench::{RawSimOptions, raw_sim_bench};
use crate::robot::{Robot, robot_config_path};

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Physics stepping speed.
    Sim(SimArgs),
}

#[derive(Debug, Args)]
pub struct SimArgs {
    /// Step raw MuJoCo data instances under a PD stand controller (no env logic).
    #[arg(long)]
    pub raw: bool,
    /// Robot name (configs/robots/NAME.toml) or a path to a robot TOML.
    #[arg(long, default_value = "hexapod")]
    pub robot: String,
    /// Number of simulated instances.
    #[arg(long, default_value_t = 512)]
    pub envs: usize,
    /// Worker threads.
    #[arg(long, default_value_t = 1)]
    pub threads: usize,
    /// Physics substeps per batch (the env's decimation).
    #[arg(long, default_value_t = 4)]
    pub substeps: usize,
    /// Minimum measuring time, s.
    #[arg(long, default_value_t = 3.0)]
    pub seconds: f64,
}

pub fn run(cmd: BenchCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        BenchCommand::Sim(args) => {
            anyhow::ensure!(
                args.raw,
                "`bench sim` without --raw needs the environment, which is not built yet; use --raw"
            );
            let path = robot_config_path(&args.robot);
            let robot =
                Robot::load(&path).with_context(|| format!("loading robot {}", args.robot))?;
            let opts = RawSimOptions {
                envs: args.envs,
                threads: args.threads,
                substeps: args.substeps,
                seconds: args.seconds,
            };
            eprintln!(
                "stepping {} x {} for {:.1} s with {} thread(s)...",
                opts.envs, robot.config.name, opts.seconds, opts.threads
            );
            let report = raw_sim_bench(&robot, &opts)?;
            println!("{report}");
            Ok(ExitCode::SUCCESS)
        }
    }
}
