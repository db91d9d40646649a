//! Test support: plain-f64 reference implementations of the layers and a finite-difference
//! gradient comparison.
//!
//! The references are written from the textbook definitions with scalar loops in f64 and share
//! no code with the f32 kernels (no faer, no fast exp), so a gradient check compares the
//! optimized f32 backward pass against central differences of an independent f64 forward:
//! dL/dp ~ (L(p + h) - L(p - h)) / 2h with h = 1e-6, whose error (~1e-10 relative) is far below
//! the f32 tolerance used.

use super::activation::Activation;
use super::lstm::Lstm;
use super::mlp::Mlp;

/// f(z) in f64 from the definition.
pub fn reference_activation(a: Activation, z: f64) -> f64 {
    match a {
        Activation::Identity => z,
        Activation::Elu => {
            if z > 0.0 {
                z
            } else {
                z.exp() - 1.0
            }
        }
        Activation::Tanh => z.tanh(),
        Activation::LeakyRelu => {
            if z > 0.0 {
                z
            } else {
                0.01 * z
            }
        }
    }
}

/// `mlp(x)` in f64: `params` laid out like the store, x column-major `[in x batch]`;
/// returns `[out x batch]`.
pub fn reference_mlp(mlp: &Mlp, params: &[f64], x: &[f64], batch: usize) -> Vec<f64> {
    let mut cur = x.to_vec();
    for (l, layer) in mlp.layers().iter().enumerate() {
        let (i, o) = (layer.in_dim, layer.out_dim);
        let w = &params[layer.weight.range()];
        let b = &params[layer.bias.range()];
        let mut next = vec![0.0; o * batch];
        for c in 0..batch {
            for r in 0..o {
                let mut z = b[r];
                for k in 0..i {
                    z += w[r * i + k] * cur[c * i + k];
                }
                next[c * o + r] = reference_activation(mlp.activation(l), z);
            }
        }
        cur = next;
    }
    cur
}

/// Asserts that `analytic[k]` ~ dL/dp_k at `at` by central differences of `loss` (f64), for
/// every k, or for `subset` evenly spaced indices. Tolerance: 2e-3 relative plus 1e-4 of the
/// largest gradient (f32 accumulation error).
pub fn assert_grads_match(
    what: &str,
    analytic: &[f32],
    at: &[f64],
    loss: impl Fn(&[f64]) -> f64,
    subset: Option<usize>,
) {
    assert_eq!(analytic.len(), at.len(), "{what}: gradient length");
    let n = at.len();
    let indices: Vec<usize> = match subset {
        Some(m) if m < n => (0..m)
            .map(|j| (j * n) / m + (j * 7919) % (n / m).max(1))
            .collect(),
        _ => (0..n).collect(),
    };
    let h = 1e-6;
    let mut p = at.to_vec();
    let mut fds = Vec::with_capacity(indices.len());
    for &k in &indices {
        let orig = p[k];
        p[k] = orig + h;
        let lp = loss(&p);
        p[k] = orig - h;
        let lm = loss(&p);
        p[k] = orig;
        fds.push((lp - lm) / (2.0 * h));
    }
    let scale = fds.iter().fold(0f64, |m, v| m.max(v.abs()));
    let mut worst = (0.0, 0usize);
    for (&k, &fd) in indices.iter().zip(&fds) {
        let err = (analytic[k] as f64 - fd).abs();
        let tol = 2e-3 * fd.abs() + 1e-4 * (scale + 1e-3);
        if err / tol > worst.0 {
            worst = (err / tol, k);
        }
        assert!(
            err <= tol,
            "{what}: d/dp[{k}] analytic {} vs finite difference {fd} (scale {scale})",
            analytic[k]
        );
    }
    assert!(
        scale > 0.0,
        "{what}: all finite differences are zero; the check checks nothing"
    );
}

/// States after each step: `states[t][layer] = (h_t, c_t)`, each `[H x batch]`.
pub type LstmStates = Vec<Vec<(Vec<f64>, Vec<f64>)>>;

/// Result of [`reference_lstm`].
pub struct LstmReference {
    /// Top-layer outputs `[H x steps*batch]`.
    pub top: Vec<f64>,
    /// Every layer's state after every step.
    pub states: LstmStates,
}

fn sigmoid64(x: f64) -> f64 {
    1.0 / (1.0 + (-x).exp())
}

/// The PyTorch LSTM equations in f64, time-major scalar loops. `mask[t*batch + j] == 0` zeroes
/// sequence j's state before step t. `frozen = Some((k, states))`: at steps t > 0 with
/// t % k == 0 the previous state is taken from `states[t - 1]` (a constant), which models the
/// truncation of BPTT.
#[allow(clippy::too_many_arguments)]
pub fn reference_lstm(
    lstm: &Lstm,
    p: &[f64],
    x: &[f64],
    steps: usize,
    batch: usize,
    h0: &[f64],
    c0: &[f64],
    mask: &[f32],
    frozen: Option<(usize, &LstmStates)>,
) -> LstmReference {
    let hd = lstm.hidden();
    let nl = lstm.num_layers();
    let hb = hd * batch;
    let mut h: Vec<Vec<f64>> = (0..nl).map(|k| h0[k * hb..(k + 1) * hb].to_vec()).collect();
    let mut c: Vec<Vec<f64>> = (0..nl).map(|k| c0[k * hb..(k + 1) * hb].to_vec()).collect();
    let mut top = vec![0.0; hd * steps * batch];
    let mut states = Vec::with_capacity(steps);
    for t in 0..steps {
        if let Some((k, fs)) = frozen
            && t > 0
            && t % k == 0
        {
            for l in 0..nl {
                h[l] = fs[t - 1][l].0.clone();
                c[l] = fs[t - 1][l].1.clone();
            }
        }
        for j in 0..batch {
            if mask[t * batch + j] == 0.0 {
                for l in 0..nl {
                    h[l][j * hd..(j + 1) * hd].fill(0.0);
                    c[l][j * hd..(j + 1) * hd].fill(0.0);
                }
            }
        }
        let mut step_states: Vec<(Vec<f64>, Vec<f64>)> = Vec::with_capacity(nl);
        for (l, layer) in lstm.layers().iter().enumerate() {
            let ind = layer.in_dim;
            let w_ih = &p[layer.w_ih.range()];
            let w_hh = &p[layer.w_hh.range()];
            let b_ih = &p[layer.b_ih.range()];
            let b_hh = &p[layer.b_hh.range()];
            let mut hn = vec![0.0; hb];
            let mut cn = vec![0.0; hb];
            for j in 0..batch {
                let inp: Vec<f64> = if l == 0 {
                    x[(t * batch + j) * ind..(t * batch + j + 1) * ind].to_vec()
                } else {
                    step_states[l - 1].0[j * hd..(j + 1) * hd].to_vec()
                };
                let pre = |r: usize| -> f64 {
                    let mut z = b_ih[r] + b_hh[r];
                    for q in 0..ind {
                        z += w_ih[r * ind + q] * inp[q];
                    }
                    for q in 0..hd {
                        z += w_hh[r * hd + q] * h[l][j * hd + q];
                    }
                    z
                };
                for u in 0..hd {
                    let i = sigmoid64(pre(u));
                    let f = sigmoid64(pre(hd + u));
                    let g = pre(2 * hd + u).tanh();
                    let o = sigmoid64(pre(3 * hd + u));
                    let cv = f * c[l][j * hd + u] + i * g;
                    cn[j * hd + u] = cv;
                    hn[j * hd + u] = o * cv.tanh();
                }
            }
            step_states.push((hn, cn));
        }
        for l in 0..nl {
            h[l] = step_states[l].0.clone();
            c[l] = step_states[l].1.clone();
        }
        top[t * hb..(t + 1) * hb].copy_from_slice(&h[nl - 1]);
        states.push(step_states);
    }
    LstmReference { top, states }
}
