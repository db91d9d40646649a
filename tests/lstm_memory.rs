//! An LSTM learns a task that needs memory: output the input from k = 5 steps back.
//!
//! Inputs x_t are random signs (+-1), sequences of 16 steps; the target at step t >= 5 is
//! x_{t-5}. A model without memory cannot beat the MSE of predicting 0, which is 1.0. After 300
//! Adam steps on batches of 32 sequences (LSTM 1 x 24 and a linear head, BPTT over the whole
//! sequence, fixed seeds) the test requires an MSE below 0.05 on fresh sequences.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use gaitforge::nn::gemm::{cm, cm_mut};
use gaitforge::nn::{Activation, Adam, AdamConfig, Lstm, Mlp, ParamStore};

const STEPS: usize = 16;
const K: usize = 5;
const BATCH: usize = 32;
const HIDDEN: usize = 24;

fn batch(rng: &mut ChaCha8Rng) -> Vec<f32> {
    // Column t * BATCH + j is step t of sequence j.
    (0..STEPS * BATCH)
        .map(|_| if rng.random::<bool>() { 1.0 } else { -1.0 })
        .collect()
}

/// Forward (and, with `grads`, backward) on a batch; returns the MSE over steps >= K.
fn run(lstm: &Lstm, head: &Mlp, store: &ParamStore, x: &[f32], grads: Option<&mut [f32]>) -> f32 {
    let n = STEPS * BATCH;
    let p = store.values();
    let z = vec![0f32; lstm.state_len(BATCH)];
    let mut lt = lstm.tape(BATCH, STEPS);
    let mut ht = head.tape(n);
    lstm.forward(p, cm(x, 1, n), STEPS, &z, &z, None, &mut lt);
    head.forward(p, cm(lt.output(), HIDDEN, n), &mut ht);
    let counted = ((STEPS - K) * BATCH) as f32;
    let mut mse = 0.0;
    {
        let (y, dy) = ht.output_and_grad_mut();
        for c in 0..n {
            let t = c / BATCH;
            if t < K {
                dy[c] = 0.0;
                continue;
            }
            let e = y[c] - x[c - K * BATCH];
            mse += e * e / counted;
            dy[c] = 2.0 * e / counted;
        }
    }
    if let Some(g) = grads {
        let (h, dh) = lt.output_and_grad_mut();
        head.backward(p, g, cm(h, HIDDEN, n), &mut ht, Some(cm_mut(dh, HIDDEN, n)));
        lstm.backward(p, g, cm(x, 1, n), None, None, &mut lt, None);
    }
    mse
}

#[test]
fn lstm_recalls_an_input_from_k_steps_back() {
    let mut store = ParamStore::new();
    let lstm = Lstm::new(&mut store, "memory", 1, HIDDEN, 1);
    let head = Mlp::new(
        &mut store,
        "head",
        HIDDEN,
        &[],
        1,
        Activation::Identity,
        Activation::Identity,
    );
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    lstm.init(&mut store, &mut rng);
    head.init(&mut store, &mut rng);
    let mut adam = Adam::new(&store, AdamConfig::default());
    let mut grads = store.zeros_like();
    let test_x = batch(&mut ChaCha8Rng::seed_from_u64(77));
    let before = run(&lstm, &head, &store, &test_x, None);
    for _ in 0..300 {
        let x = batch(&mut rng);
        grads.fill(0.0);
        run(&lstm, &head, &store, &x, Some(&mut grads));
        gaitforge::nn::clip_grad_norm(&mut grads, 1.0);
        adam.step(store.values_mut(), &mut grads, 1e-2);
    }
    let after = run(&lstm, &head, &store, &test_x, None);
    eprintln!("recall k={K}: MSE {before:.3} before, {after:.4} after training");
    assert!(
        after < 0.05,
        "MSE {after} (before {before}); a memoryless model scores 1.0"
    );
}
