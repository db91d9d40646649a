//! gaitforge: two-stage legged-locomotion RL on MuJoCo, trained on CPU.
//!
//! Stage 1 teaches a natural gait on flat ground (PPO with gait rewards); its rollouts become
//! an experience dataset; stage 2 crosses rough terrain with PPO plus an adversarial motion
//! prior that keeps the gait; a proprioceptive LSTM student is distilled from the teacher.
#![deny(unsafe_code)]

pub mod atomic_write;
pub mod bench;
pub mod checkpoint;
pub mod cli;
pub mod config;
pub mod control;
pub mod dist;
pub mod env;
pub mod eval;
pub mod export;
pub mod log;
pub mod math;
pub mod mj;
pub mod nn;
pub mod plot;
pub mod rl;
pub mod robot;
pub mod shipped_files;
pub mod terrain;
pub mod train;
pub mod video;
