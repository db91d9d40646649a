//! Command-line interface: one file per verb, the argument groups they share, and the policy a
//! verb drives. `main.rs` only parses a [`Cli`] and calls [`run`].

pub mod args;
pub mod bench;
mod command;
pub mod distill;
pub mod eval;
pub mod export;
mod job;
pub mod pipeline;
pub mod play;
mod policy_source;
pub mod record;
pub mod robots;
mod stop;
pub mod terrain;
pub mod train;

pub use args::{DEFAULT_ROBOT, JsonArg, MAX_THREADS, PolicyArgs, ThreadsArg};
pub use command::{Cli, Command, run};
pub use policy_source::{BUILTIN_POLICIES, PolicySource, builtin_policy, checkpoint_source};
