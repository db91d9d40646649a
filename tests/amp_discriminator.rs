//! The AMP discriminator learns to tell expert transitions from policy transitions, and its
//! style reward ranks a distribution between the two in between.
//!
//! States are 4-dimensional; expert transitions (s, s') have s ~ N(+0.5, 0.3^2) per feature and
//! s' = s + 0.1; policy transitions have s ~ N(-0.5, 0.3^2) and s' = s - 0.1 (moving the other
//! way). After 150 minibatch steps (256 + 256 transitions, discriminator [64, 32], fixed seeds)
//! the mean style reward must exceed 0.7 on fresh expert samples, stay below 0.3 on fresh policy
//! samples, and a half-way distribution (s ~ N(0, 0.3^2), s' = s) must score in between.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use gaitforge::nn::init::standard_normal;
use gaitforge::rl::amp::{Amp, AmpConfig, ExpertDataset, ReplayBuffer};

const D: usize = 4;

fn transitions(rng: &mut ChaCha8Rng, n: usize, center: f32, drift: f32) -> (Vec<f32>, Vec<f32>) {
    let s: Vec<f32> = (0..n * D)
        .map(|_| center + 0.3 * standard_normal(rng))
        .collect();
    let s1: Vec<f32> = s.iter().map(|x| x + drift).collect();
    (s, s1)
}

fn mean_reward(amp: &mut Amp, s: &[f32], s1: &[f32]) -> f32 {
    let mut r = vec![0f32; s.len() / D];
    amp.style_rewards(s, s1, &mut r);
    r.iter().sum::<f32>() / r.len() as f32
}

#[test]
fn discriminator_separates_and_ranks_distributions() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    // Expert trajectories: s_{t+1} = s_t + 0.1 inside each trajectory of 2 frames.
    let trajectories: Vec<Vec<f32>> = (0..2000)
        .map(|_| {
            let (s, s1) = transitions(&mut rng, 1, 0.5, 0.1);
            s.into_iter().chain(s1).collect()
        })
        .collect();
    let expert = ExpertDataset::new(D, &trajectories).unwrap();
    let mut replay = ReplayBuffer::new(D, 10_000);
    let (ps, ps1) = transitions(&mut rng, 10_000, -0.5, -0.1);
    replay.insert(&ps, &ps1);

    let cfg = AmpConfig {
        state_dim: D,
        hidden: vec![64, 32],
        grad_shards: 4,
        tile: 64,
        seed: 2,
        ..Default::default()
    };
    let mut amp = Amp::new(cfg);
    amp.normalizer.update(expert.frames());
    amp.normalizer.update(&ps);
    let (es, es1) = transitions(&mut rng, 1000, 0.5, 0.1);
    let (qs, qs1) = transitions(&mut rng, 1000, -0.5, -0.1);
    let (ms, ms1) = transitions(&mut rng, 1000, 0.0, 0.0);
    let before = (
        mean_reward(&mut amp, &es, &es1),
        mean_reward(&mut amp, &qs, &qs1),
    );
    let stats = amp.update(&replay, &expert, 150, 256, 1e-3, &mut rng);
    let (re, rp, rm) = (
        mean_reward(&mut amp, &es, &es1),
        mean_reward(&mut amp, &qs, &qs1),
        mean_reward(&mut amp, &ms, &ms1),
    );
    eprintln!(
        "style reward before {before:?}; after: expert {re:.3}, half-way {rm:.3}, policy {rp:.3}; {stats:?}"
    );
    assert!(re > 0.7, "expert reward {re}");
    assert!(rp < 0.3, "policy reward {rp}");
    assert!(
        re > rm && rm > rp,
        "ranking expert {re} > half-way {rm} > policy {rp}"
    );
}
