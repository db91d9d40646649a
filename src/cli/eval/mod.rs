//! `gaitforge eval ...`: evaluations of a policy; the last line each prints is a JSON object.

mod command;
pub mod gait;

pub use command::{EvalCommand, run};
