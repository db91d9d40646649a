//! `gaitforge bench learner`: time one learner update on synthetic data of the paper's sizes.
//!
//! Presets (all on a 4096 envs x 24 steps batch = 98,304 samples, 5 epochs x 4 minibatches):
//! - `stage1`: PPO, obs 66, actions 18, actor [128, 128, 64], critic [128, 256, 128], ELU;
//! - `stage2`: PPO with the paper's teacher: obs 292 (o_p + command 63, s_p 42, i_e 187),
//!   g_e [256, 128] -> 16, g_p [64, 32] -> 8, low-level [256, 128, 64] tanh, critic
//!   [512, 256, 128];
//! - `amp`: the discriminator update alone: D [1024, 512] on (s_t, s_t+1) of 42-dim AMP
//!   states, each minibatch 24,576 policy + 24,576 expert transitions, LSGAN loss, exact
//!   gradient penalty, weight decay;
//! - `student`: the student's supervised update: LSTM 3 x 256 on o_p (60), g_m [256, 128] ->
//!   24, low-level [256, 128, 64] on [latent, o_p + command], imitation + reconstruction,
//!   BPTT over the 24-step sequences; minibatches of 1,024 sequences.
//!
//! The result reports the achieved GFLOP/s (GEMM multiply-adds x 2 per second, counted from
//! the shapes) next to faer's GEMM peak measured in the same run and pool.

use std::time::Instant;

use anyhow::{Context, bail};
use faer::{Mat, Par};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

use super::actor_critic::{ActWorkspace, ActorCritic};
use super::config::{ActorCriticConfig, PpoConfig};
use super::ppo::Ppo;
use super::storage::RolloutStorage;
use crate::nn::gaussian::DiagGaussian;
use crate::nn::gemm::gemm_par;
use crate::nn::init::standard_normal;

/// Envs of every preset.
pub const ENVS: usize = 4096;
/// Steps per env of every preset.
pub const STEPS: usize = 24;
/// Timed updates (the median is reported).
pub const REPEATS: usize = 3;

/// Runs preset `preset` on a dedicated rayon pool of `threads` threads and returns the JSON
/// record (`preset`, `threads`, `samples`, `seconds_per_update`, `samples_per_s`,
/// `achieved_gflops`, `gemm_peak_gflops`, and details).
pub fn learner_bench(preset: &str, threads: usize) -> anyhow::Result<Value> {
    if threads == 0 {
        bail!("bench learner: --threads must be at least 1");
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("bench learner: building the thread pool")?;
    pool.install(|| {
        let peak = gemm_peak_gflops(threads);
        let mut v = match preset {
            "stage1" => bench_ppo(ActorCriticConfig::default(), 66)?,
            "stage2" => bench_ppo(ActorCriticConfig::stage2(), 292)?,
            "amp" => super::amp::bench::bench_discriminator()?,
            "student" => super::student::bench::bench_student()?,
            other => {
                bail!("bench learner: unknown preset `{other}` (stage1, stage2, amp, student)")
            }
        };
        let obj = v.as_object_mut().expect("bench record is an object");
        obj.insert("preset".into(), json!(preset));
        obj.insert("threads".into(), json!(threads));
        obj.insert("gemm_peak_gflops".into(), json!(round(peak)));
        Ok(v)
    })
}

/// Median of a few timings.
pub fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

/// Rounds for display (3 significant decimals).
pub fn round(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// faer's f32 GEMM rate on a large square product, best of 5, on the current pool.
pub fn gemm_peak_gflops(threads: usize) -> f64 {
    let n = 1536;
    let a = Mat::<f32>::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f32 * 0.01);
    let b = Mat::<f32>::from_fn(n, n, |i, j| ((i * 5 + j) % 13) as f32 * 0.01);
    let mut c = Mat::<f32>::zeros(n, n);
    let par = if threads == 1 {
        Par::Seq
    } else {
        Par::rayon(threads)
    };
    let mut best = f64::MAX;
    for _ in 0..6 {
        let t = Instant::now();
        gemm_par(c.as_mut(), false, a.as_ref(), b.as_ref(), par);
        best = best.min(t.elapsed().as_secs_f64());
    }
    2.0 * (n * n * n) as f64 / best / 1e9
}

/// Synthetic rollout as in the PyTorch reference: obs and actions N(0, 1), old mu / log-prob /
/// value from the current policy, advantages N(0, 1), returns = V_old + N(0, 1).
pub fn synthetic_rollout(ac: &ActorCritic, envs: usize, steps: usize, seed: u64) -> RolloutStorage {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (od, ad) = (ac.obs_dim(), ac.act_dim());
    let mut s = RolloutStorage::new(steps, envs, od, None, ad);
    let n = s.len();
    s.obs
        .iter_mut()
        .for_each(|v| *v = standard_normal(&mut rng));
    s.actions
        .iter_mut()
        .for_each(|v| *v = standard_normal(&mut rng));
    let mut ws = ActWorkspace::default();
    ac.evaluate(&s.obs, None, &mut ws, &mut s.mu, &mut s.values);
    let ls = ac.head.log_std(ac.params.values()).to_vec();
    for i in 0..n {
        s.log_std[i * ad..(i + 1) * ad].copy_from_slice(&ls);
        s.log_probs[i] = DiagGaussian::log_prob(
            &s.mu[i * ad..(i + 1) * ad],
            &ls,
            &s.actions[i * ad..(i + 1) * ad],
        );
        s.advantages[i] = standard_normal(&mut rng);
        s.returns[i] = s.values[i] + standard_normal(&mut rng);
    }
    s.mark_full();
    s
}

fn bench_ppo(cfg: ActorCriticConfig, obs_dim: usize) -> anyhow::Result<Value> {
    let act_dim = 18;
    let mut ac = ActorCritic::new(&cfg, obs_dim, None, act_dim);
    let storage = synthetic_rollout(&ac, ENVS, STEPS, 1);
    let pcfg = PpoConfig::default();
    let epochs = pcfg.num_learning_epochs;
    let mut ppo = Ppo::new(pcfg, &ac);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    // Warm-up: one epoch (as the PyTorch reference does), then timed full updates.
    ppo.cfg.num_learning_epochs = 1;
    ppo.update(&mut ac, &storage, &mut rng);
    ppo.cfg.num_learning_epochs = epochs;
    let mut times = Vec::new();
    for _ in 0..REPEATS {
        let t = Instant::now();
        ppo.update(&mut ac, &storage, &mut rng);
        times.push(t.elapsed().as_secs_f64());
    }
    let sec = median(times.clone());
    let samples = storage.len();
    let macs =
        (ac.macs_per_sample() + ac.backward_macs_per_sample()) as f64 * (samples * epochs) as f64;
    Ok(json!({
        "samples": samples,
        "seconds_per_update": round(sec),
        "samples_per_s": (samples * epochs) as f64 / sec,
        "achieved_gflops": round(2.0 * macs / sec / 1e9),
        "update_seconds": times.iter().map(|&t| round(t)).collect::<Vec<_>>(),
        "epochs": epochs,
        "minibatches": ppo.cfg.num_mini_batches,
        "parameters": ac.params.len(),
    }))
}
