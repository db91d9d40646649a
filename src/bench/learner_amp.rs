//! The `amp` preset of `bench learner`: one discriminator update (5 epochs x 4 minibatches as
//! PPO, each 24,576 policy + 24,576 expert transitions of 42-dim AMP states).

use std::time::Instant;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

use super::learner::{ENVS, STEPS};
use super::stats::round;
use crate::nn::init::standard_normal;
use crate::rl::amp::{Amp, AmpConfig, ExpertDataset, ReplayBuffer};

/// Times one discriminator update after a one-minibatch warm-up.
pub fn bench_discriminator() -> anyhow::Result<Value> {
    let cfg = AmpConfig::default();
    let d = cfg.state_dim;
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let n = ENVS * STEPS;
    let mut replay = ReplayBuffer::new(d, n);
    let s: Vec<f32> = (0..n * d).map(|_| standard_normal(&mut rng)).collect();
    let s1: Vec<f32> = (0..n * d).map(|_| standard_normal(&mut rng)).collect();
    replay.insert(&s, &s1);
    let traj: Vec<Vec<f32>> = (0..8)
        .map(|_| {
            (0..480 * d)
                .map(|_| 0.5 * standard_normal(&mut rng) + 0.3)
                .collect()
        })
        .collect();
    let expert = ExpertDataset::new(d, &traj)?;
    let mut amp = Amp::new(cfg);
    let (epochs, minibatches) = (5, 4);
    let batch = n / minibatches;
    amp.update(&replay, &expert, 1, batch, 1e-3, &mut rng);
    let t = Instant::now();
    let st = amp.update(
        &replay,
        &expert,
        epochs * minibatches,
        batch,
        1e-3,
        &mut rng,
    );
    let sec = t.elapsed().as_secs_f64();
    // GEMM work per sample: policy = forward + weight/input backward; expert = forward,
    // input gradient, second-order pass and the stacked weight gradient (2b columns).
    let trunk = amp.disc.trunk();
    let fwd: usize = amp.disc.macs_per_sample();
    let first = trunk[0].in_dim * trunk[0].out_dim;
    let policy = fwd + 2 * fwd - first;
    let expert_macs = fwd + (fwd - first) + first + fwd + (fwd - first) + 2 * fwd;
    let samples = 2 * batch * epochs * minibatches;
    let macs = ((policy + expert_macs) * batch * epochs * minibatches) as f64;
    Ok(json!({
        "samples": n,
        "seconds_per_update": round(sec),
        "samples_per_s": samples as f64 / sec,
        "achieved_gflops": round(2.0 * macs / sec / 1e9),
        "update_seconds": [round(sec)],
        "minibatch": { "policy": batch, "expert": batch },
        "steps": epochs * minibatches,
        "parameters": amp.disc.params.len(),
        "stats": st,
    }))
}
