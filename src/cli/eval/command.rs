//! The `eval` subcommands: each is one file in this folder, one variant here and one arm in
//! [`run`].

use std::process::ExitCode;

use clap::Subcommand;

use super::gait::{self, GaitArgs};
use super::levels::{self, LevelsArgs};
use super::paper::{self, PaperArgs};
use super::sim2sim::{self, Sim2SimArgs};
use super::stairs::{self, StairsArgs};
use super::terrain::{self, TerrainEvalArgs};

/// `eval` verbs.
#[derive(Debug, Subcommand)]
pub enum EvalCommand {
    /// Gait metrics (duty factor, phases, group spread and offset), velocity tracking and
    /// falls under forward 0.5 m/s, backward 0.3 m/s, sideways 0.3 m/s and turning 0.5 rad/s;
    /// writes a gait diagram and a velocity-tracking PNG. The last line is a JSON object.
    Gait(GaitArgs),
    /// The stair test on terrains/stairs_eval.toml: success up and down 10, 15 and 20 cm
    /// risers from randomized starts, the gait measured on the stairs and a contact diagram of
    /// one 20 cm climb. The last line is a JSON object.
    Stairs(StairsArgs),
    /// Success per terrain type and level of a preset (default terrains/curriculum.toml):
    /// trials from every tile centre, a table and a heat map. The last line is a JSON object.
    Terrain(TerrainEvalArgs),
    /// The stair test and velocity tracking under physics the policy never trained on (sim dt
    /// 0.002 s, elliptic cones, friction 0.3 and 1.5, a 3 kg payload, motor strength 0.8,
    /// 20 ms observation latency) against the training physics. The last line is a JSON
    /// object.
    Sim2sim(Sim2SimArgs),
    /// Terrain level against iteration from training runs' metrics.csv: per type for one run,
    /// each run's mean for several; a table and a PNG. The last line is a JSON object.
    Levels(LevelsArgs),
    /// The paper's reward ablation from trained runs (--run BR=DIR --run BR+GR=DIR --run
    /// BR+ER=DIR): terrain-level curves, the stair table with 95 % intervals, sine tracking on
    /// the stairs, contact diagrams, the paper's claims checked; report.md and summary.json.
    /// The last line is a JSON object.
    Paper(PaperArgs),
}

/// Runs an `eval` verb.
pub fn run(cmd: EvalCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        EvalCommand::Gait(args) => gait::run(args),
        EvalCommand::Stairs(args) => stairs::run(args),
        EvalCommand::Terrain(args) => terrain::run(args),
        EvalCommand::Levels(args) => levels::run(args),
        EvalCommand::Sim2sim(args) => sim2sim::run(args),
        EvalCommand::Paper(args) => paper::run(args),
    }
}
