//! gaitforge: two-stage legged-locomotion RL on MuJoCo, trained on CPU.
#![deny(unsafe_code)]

pub mod checkpoint;
pub mod mj;
pub mod nn;
pub mod rl;
