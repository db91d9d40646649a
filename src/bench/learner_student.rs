//! The `student` preset of `bench learner`: one supervised update (5 epochs x 4 minibatches
//! of 1,024 env sequences of 24 steps) of the paper's student on synthetic DAgger data.

use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

use super::learner::{ENVS, STEPS};
use super::stats::round;
use crate::nn::init::standard_normal;
use crate::rl::student::{DaggerStorage, StudentConfig, StudentPolicy, StudentTrainer};

/// Times one update after a one-minibatch warm-up.
pub fn bench_student() -> anyhow::Result<Value> {
    let cfg = StudentConfig::default();
    let (od, ad) = (63, 18);
    let policy = StudentPolicy::new(&cfg, od, ad);
    let mut data = DaggerStorage::new(STEPS, ENVS, od, ad, cfg.latent_dim, policy.state_dim());
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    for v in data
        .obs
        .iter_mut()
        .chain(data.teacher_actions.iter_mut())
        .chain(data.teacher_latents.iter_mut())
    {
        *v = standard_normal(&mut rng);
    }
    for v in data.h0.iter_mut().chain(data.c0.iter_mut()) {
        *v = 0.1 * standard_normal(&mut rng);
    }
    data.mark_full();
    // GEMM work per sample step: forward; backward = 2 x forward minus the first LSTM layer's
    // input gradient (not needed).
    let lstm = policy.memory.macs_per_step();
    let first_ih = 4 * cfg.memory_hidden * cfg.memory_input.len;
    let mlps = policy.latent.macs_per_sample() + policy.low_level.macs_per_sample();
    let per_sample = (lstm + mlps) + (2 * lstm - first_ih) + 2 * mlps;
    let mut tr = StudentTrainer::new(policy, STEPS);
    let (epochs, minibatches) = (cfg.num_learning_epochs, cfg.num_mini_batches);
    tr.cfg.num_learning_epochs = 1;
    tr.cfg.num_mini_batches = minibatches;
    tr.update(&data, &mut rng);
    tr.cfg.num_learning_epochs = epochs;
    let t = Instant::now();
    let st = tr.update(&data, &mut rng);
    let sec = t.elapsed().as_secs_f64();
    let samples = ENVS * STEPS;
    let macs = (per_sample * samples * epochs) as f64;
    Ok(json!({
        "samples": samples,
        "seconds_per_update": round(sec),
        "samples_per_s": (samples * epochs) as f64 / sec,
        "achieved_gflops": round(2.0 * macs / sec / 1e9),
        "update_seconds": [round(sec)],
        "epochs": epochs,
        "minibatches": minibatches,
        "sequence_steps": STEPS,
        "parameters": tr.policy.params.len(),
        "stats": st,
    }))
}
