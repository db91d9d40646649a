//! The command-line verbs that run a policy: `record` (the experience dataset), `play` (a
//! rollout log) and `eval gait` (gait metrics and figures). Each exposes clap arguments and a
//! `run(args, source)` taking the policy to drive as a [`PolicySource`]; `crate::cli` wires
//! them in and loads checkpoints into a `PolicySource`. `--policy zero` and `--policy march`
//! name built-in fixed controllers ([`builtin_policy`]) that need no checkpoint.

pub mod eval_gait;
pub mod play;
pub mod record;
mod source;

pub use source::{BUILTIN_POLICIES, PolicySource, builtin_policy, parse_command, resolve_path};
