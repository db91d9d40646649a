//! The `eval` subcommands: each is one file in this folder, one variant here and one arm in
//! [`run`].

use std::process::ExitCode;

use clap::Subcommand;

use super::gait::{self, GaitArgs};

/// `eval` verbs.
#[derive(Debug, Subcommand)]
pub enum EvalCommand {
    /// Gait metrics (duty factor, phases, group spread and offset), velocity tracking and
    /// falls under forward 0.5 m/s, backward 0.3 m/s, sideways 0.3 m/s and turning 0.5 rad/s;
    /// writes a gait diagram and a velocity-tracking PNG. The last line is a JSON object.
    Gait(GaitArgs),
}

/// Runs an `eval` verb.
pub fn run(cmd: EvalCommand) -> anyhow::Result<ExitCode> {
    match cmd {
        EvalCommand::Gait(args) => gait::run(args),
    }
}
