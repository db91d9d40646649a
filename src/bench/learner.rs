//! `gaitforge bench learner`: one learner update on synthetic data of the paper's sizes, on
//! the networks training builds. What each preset times: `docs/bench.md`.
//!
//! All presets use a 4096 envs x 24 steps batch (98,304 samples) and 5 epochs x 4 minibatches.
//! The result reports the achieved GFLOP/s (GEMM multiply-adds x 2 per second, counted from
//! the shapes) next to faer's GEMM peak measured in the same run and pool.

use anyhow::{Context, bail};
use serde_json::{Value, json};

use super::gemm_peak::gemm_peak_gflops;
use super::learner_amp::bench_discriminator;
use super::learner_ppo::{bench_ppo, stage1_config, stage2_config};
use super::learner_student::bench_student;
use super::stats::round;

/// Envs of every preset.
pub const ENVS: usize = 4096;
/// Steps per env of every preset.
pub const STEPS: usize = 24;
/// Timed updates (the median is reported).
pub const REPEATS: usize = 3;

/// The presets `--preset` accepts.
pub const LEARNER_PRESETS: [&str; 4] = ["stage1", "stage2", "amp", "student"];

/// Runs preset `preset` on a dedicated rayon pool of `threads` threads and returns the JSON
/// record (`preset`, `threads`, `samples`, `seconds_per_update`, `samples_per_s`,
/// `achieved_gflops`, `gemm_peak_gflops`, and details).
pub fn learner_bench(preset: &str, threads: usize) -> anyhow::Result<Value> {
    if threads == 0 {
        bail!("bench learner: --threads must be at least 1");
    }
    if !LEARNER_PRESETS.contains(&preset) {
        bail!(
            "bench learner: unknown preset `{preset}` ({})",
            LEARNER_PRESETS.join(", ")
        );
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("bench learner: building the thread pool")?;
    pool.install(|| {
        let peak = gemm_peak_gflops(threads);
        let mut v = match preset {
            "stage1" => bench_ppo(&stage1_config())?,
            "stage2" => bench_ppo(&stage2_config())?,
            "amp" => bench_discriminator()?,
            _ => bench_student()?,
        };
        let obj = v.as_object_mut().context("bench record is an object")?;
        obj.insert("preset".into(), json!(preset));
        obj.insert("threads".into(), json!(threads));
        obj.insert("gemm_peak_gflops".into(), json!(round(peak)));
        Ok(v)
    })
}
