//! `gaitforge bench ...`: the arguments of each benchmark in `crate::bench`, which measures;
//! each prints its JSON record as the last line. What they measure: `docs/bench.md`.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Subcommand};

use super::args::ThreadsArg;
use crate::bench::{
    EnvSimOptions, RawSimOptions, TerrainScaleOptions, env_sim_bench, learner_bench, raw_sim_bench,
    terrain_scale_bench,
};
use crate::mj::TerrainCollider;
use crate::robot::{Robot, find_robot_config};
use crate::shipped_files::shipped_path;

#[derive(Debug, Subcommand)]
pub enum BenchCommand {
    /// Physics stepping speed.
    Sim(SimArgs),
    /// One learner update (PPO, AMP or student) against faer's GEMM peak.
    Learner(LearnerArgs),
    /// MuJoCo's step cost for a box on a heightfield at several cell sizes.
    TerrainScale(TerrainScaleArgs),
}

/// Arguments of `bench learner`.
#[derive(Debug, Clone, Args)]
pub struct LearnerArgs {
    /// stage1 | stage2 | amp | student.
    #[arg(long, default_value = "stage1")]
    pub preset: String,
    #[command(flatten)]
    pub threads: ThreadsArg,
}

/// Arguments of `bench terrain-scale`.
#[derive(Debug, Clone, Args)]
pub struct TerrainScaleArgs {
    /// Terrain preset (TOML) with a stairs-down column.
    #[arg(
        long,
        value_name = "PRESET.toml",
        default_value = "terrains/curriculum.toml"
    )]
    pub preset: PathBuf,
    /// Horizontal scales (heightfield cell sizes) to compare, m.
    #[arg(long, value_delimiter = ',', default_value = "0.1,0.05,0.025")]
    pub scales: Vec<f64>,
    /// Timed physics steps per scale and place.
    #[arg(long, default_value_t = 20000)]
    pub steps: usize,
    /// Override a preset key, e.g. `--set levels=2` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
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
    #[command(flatten)]
    pub threads: ThreadsArg,
    /// Physics substeps per batch (the env's decimation).
    #[arg(long, default_value_t = 4)]
    pub substeps: usize,
    /// Minimum measuring time, s.
    #[arg(long, default_value_t = 3.0)]
    pub seconds: f64,
    /// Alternate env and raw measuring slices this many times (the env bench; the raw bench
    /// too when --collider names several), so load changes on a shared machine hit all sides
    /// alike.
    #[arg(long, default_value_t = 6)]
    pub rounds: usize,
    /// Terrain preset (the env bench; default: the robot's flat floor).
    #[arg(long, value_name = "PRESET.toml")]
    pub terrain: Option<PathBuf>,
    /// Random actions in [-1, 1] instead of zeros (the env bench).
    #[arg(long)]
    pub random_actions: bool,
    /// Override an env config key (the env bench), e.g. `--set randomization.enabled=false`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub overrides: Vec<String>,
    /// Report where MuJoCo spends its step (stage timers; the env bench profiles its raw side)
    /// and the mean contacts, constraint rows and solver iterations per step.
    #[arg(long)]
    pub profile: bool,
    /// Turn off the heightfield pre-filter (MuJoCo's contacts are the same either way; this
    /// measures what the filter saves).
    #[arg(long)]
    pub no_prefilter: bool,
    /// Env bench: also time raw slices with the pre-filter off, in the same rounds, and report
    /// `prefilter_speedup`.
    #[arg(long, conflicts_with = "no_prefilter")]
    pub compare_prefilter: bool,
    /// Env bench with --threads above 1: also time env and raw slices on one thread in the
    /// same rounds, and report `thread_scaling` and `raw_thread_scaling`.
    #[arg(long)]
    pub compare_one_thread: bool,
    /// Terrain colliders, a comma list of mujoco and exact; with several, each is timed in
    /// turn in every round and the report adds `per_collider` and
    /// `exact_over_mujoco_steps_per_s`.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "mujoco",
        value_name = "mujoco,exact"
    )]
    pub collider: Vec<TerrainCollider>,
}

pub fn run(cmd: BenchCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        BenchCommand::Learner(args) => {
            println!("{}", learner_bench(&args.preset, args.threads.threads)?);
            Ok(ExitCode::SUCCESS)
        }
        BenchCommand::TerrainScale(args) => {
            let preset = shipped_path(&args.preset)?;
            let opts = TerrainScaleOptions {
                scales: args.scales,
                steps: args.steps,
                overrides: args.overrides,
            };
            let report = terrain_scale_bench(&preset, &opts)
                .with_context(|| format!("benchmarking {}", preset.display()))?;
            println!("{report}");
            Ok(ExitCode::SUCCESS)
        }
        BenchCommand::Sim(args) => {
            crate::mj::set_hfield_prefilter(!args.no_prefilter);
            let path = find_robot_config(&args.robot)
                .with_context(|| format!("loading robot {}", args.robot))?;
            let threads = args.threads.threads;
            let report = if args.raw {
                anyhow::ensure!(
                    args.terrain.is_none(),
                    "--raw steps the robot's own MJCF; drop --terrain or --raw"
                );
                let robot =
                    Robot::load(&path).with_context(|| format!("loading robot {}", args.robot))?;
                let opts = RawSimOptions {
                    envs: args.envs,
                    threads,
                    substeps: args.substeps,
                    seconds: args.seconds,
                    profile: args.profile,
                    colliders: args.collider.clone(),
                    rounds: args.rounds,
                };
                eprintln!(
                    "stepping {} x {} raw for {:.1} s with {} thread(s)...",
                    opts.envs, robot.config.name, opts.seconds, opts.threads
                );
                raw_sim_bench(&robot, &opts)?
            } else {
                let opts = EnvSimOptions {
                    envs: args.envs,
                    threads,
                    seconds: args.seconds,
                    rounds: args.rounds,
                    random_actions: args.random_actions,
                    overrides: args.overrides.clone(),
                    profile: args.profile,
                    compare_prefilter: args.compare_prefilter,
                    compare_one_thread: args.compare_one_thread,
                    colliders: args.collider.clone(),
                };
                eprintln!(
                    "stepping {} envs of {} and raw MuJoCo, {:.1} s each in alternating slices, with {} thread(s)...",
                    opts.envs, args.robot, opts.seconds, opts.threads
                );
                let terrain = args.terrain.as_deref().map(shipped_path).transpose()?;
                env_sim_bench(&path, terrain.as_deref(), &opts)
                    .with_context(|| format!("benchmarking {}", args.robot))?
            };
            println!("{report}");
            Ok(ExitCode::SUCCESS)
        }
    }
}
