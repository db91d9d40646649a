//! The blind student policy (LSTM memory encoder, g_m, the teacher's low-level net), DAgger
//! data and the supervised update.

pub mod config;
pub mod dagger;
pub mod policy;
pub mod runner;
pub mod trainer;

pub use config::StudentConfig;
pub use dagger::{DaggerError, DaggerStorage};
pub use policy::{StudentPolicy, StudentTape};
pub use runner::{RUNNER_TILE, StudentRunner};
pub use trainer::{StudentStats, StudentTrainer};
