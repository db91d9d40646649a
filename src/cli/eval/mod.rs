//! `gaitforge eval ...`: evaluations of a policy; the last line each prints is a JSON object.

mod command;
pub mod gait;
pub mod levels;
pub mod paper;
pub mod sim2sim;
pub mod stairs;
pub mod terrain;
mod trial_env;

pub use command::{EvalCommand, run};
