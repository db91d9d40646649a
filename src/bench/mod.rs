//! Benchmarks behind `gaitforge bench ...`: each returns a JSON object that the CLI prints as
//! its last line. What each measures: `docs/bench.md`.

mod collider_figures;
mod gemm_peak;
mod learner;
mod learner_amp;
mod learner_ppo;
mod learner_student;
mod sim_env;
mod sim_raw;
mod stats;
mod terrain_scale;

pub use gemm_peak::gemm_peak_gflops;
pub use learner::{ENVS, LEARNER_PRESETS, REPEATS, STEPS, learner_bench};
pub use learner_ppo::{stage1_config, stage2_config, synthetic_rollout, training_network};
pub use sim_env::{EnvSimOptions, env_sim_bench};
pub use sim_raw::{RawSimOptions, RawStepper, raw_sim_bench};
pub use stats::{median, round};
pub use terrain_scale::{TerrainScaleOptions, terrain_scale_bench};
