//! Benchmarks behind `gaitforge bench ...`: each returns a JSON object that the CLI prints as
//! its last line.

mod sim_env;
mod sim_raw;

pub use sim_env::{EnvSimOptions, env_sim_bench};
pub use sim_raw::{RawSimOptions, RawStepper, raw_sim_bench};
