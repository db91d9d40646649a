//! Multi-layer LSTM (`torch.nn.LSTM`) with backpropagation through time, episode resets and
//! truncation.
//!
//! Per layer k with input x_t and state (h_{t-1}, c_{t-1}):
//!
//! ```text
//! [i; f; g; o] = W_ih x_t + b_ih + W_hh h_{t-1} + b_hh        (gates in PyTorch's order)
//! i, f, o = sigmoid(.)   g = tanh(.)
//! c_t = f * c_{t-1} + i * g          h_t = o * tanh(c_t)
//! ```
//!
//! Parameters `{prefix}.weight_ih_l{k}` `[4H, in_k]`, `weight_hh_l{k}` `[4H, H]`,
//! `bias_ih_l{k}`, `bias_hh_l{k}` `[4H]`: PyTorch's names and layouts.
//!
//! A tile is `batch` sequences of `steps` steps. Sequence tensors are column-major
//! `[features x (steps * batch)]` with column `t * batch + j` for step t of sequence j, so each
//! step is a contiguous `[features x batch]` block. States `h0`/`c0` are `[layers x H x batch]`
//! (layer-major blocks of `[H x batch]`). A mask `[steps * batch]` with 0 at (t, j) zeroes
//! sequence j's state before step t (an episode reset), both forward and backward.
//!
//! The input-to-hidden products of a layer run as one GEMM over all steps; only the
//! hidden-to-hidden product is per step. Backward mirrors this: one GEMM each for dW_ih, dW_hh
//! and the gradient sent to the layer below, per-step GEMMs only for the recurrent gradient.
//! Truncation k: the gradient does not flow from step t into step t-1 when t is a multiple of k
//! (the state is carried forward, its gradient is cut), i.e. truncated BPTT on chunks of k.

use faer::{MatMut, MatRef};
use rand_chacha::ChaCha8Rng;

use super::fastmath::{self, vectorized};
use super::gemm::{cm, cm_mut, gemm, rm, rm_mut};
use super::init::uniform;
use super::params::{ParamStore, TensorId};

/// One layer's tensors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LstmLayer {
    /// Input features of this layer.
    pub in_dim: usize,
    /// `[4H, in]`.
    pub w_ih: TensorId,
    /// `[4H, H]`.
    pub w_hh: TensorId,
    /// `[4H]`.
    pub b_ih: TensorId,
    /// `[4H]`.
    pub b_hh: TensorId,
}

/// A stack of LSTM layers.
#[derive(Clone, Debug, PartialEq)]
pub struct Lstm {
    hidden: usize,
    layers: Vec<LstmLayer>,
}

/// Per-layer forward record of a tile.
#[derive(Clone, Debug)]
struct LayerTape {
    /// Gate activations i, f, g, o `[4H x T*b]`.
    gates: Vec<f32>,
    /// Masked previous hidden state used at each step `[H x T*b]`.
    h_prev: Vec<f32>,
    /// Masked previous cell state `[H x T*b]`.
    c_prev: Vec<f32>,
    /// tanh(c_t) `[H x T*b]`.
    tanh_c: Vec<f32>,
    /// Outputs h_t `[H x T*b]`.
    h: Vec<f32>,
    /// Final cell state `[H x b]`.
    c_last: Vec<f32>,
}

/// Tile buffers of an [`Lstm`], sized for `max_batch` sequences of `max_steps` steps.
#[derive(Clone, Debug)]
pub struct LstmTape {
    hidden: usize,
    max_batch: usize,
    max_steps: usize,
    batch: usize,
    steps: usize,
    layers: Vec<LayerTape>,
    bias: Vec<f32>,
    /// dL/dh of the current layer for all steps `[H x T*b]`.
    dh: Vec<f32>,
    /// dL/dh of the layer below `[H x T*b]`.
    dh_below: Vec<f32>,
    /// dL/d(pre-activation gates) `[4H x T*b]`.
    dgates: Vec<f32>,
    dh_carry: Vec<f32>,
    dc_carry: Vec<f32>,
    dh_prev: Vec<f32>,
    dbias: Vec<f32>,
}

impl LstmTape {
    /// Sequences in the last forward.
    pub fn batch(&self) -> usize {
        self.batch
    }

    /// Steps in the last forward.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Top-layer outputs h_t of the last forward, `[H x steps*batch]`.
    pub fn output(&self) -> &[f32] {
        let n = self.hidden * self.steps * self.batch;
        &self.layers[self.layers.len() - 1].h[..n]
    }

    /// Where the caller writes dL/dh_t of the top layer, `[H x steps*batch]`, before backward.
    pub fn output_grad_mut(&mut self) -> &mut [f32] {
        let n = self.hidden * self.steps * self.batch;
        &mut self.dh[..n]
    }

    /// Top-layer outputs and the buffer of their gradients, together.
    pub fn output_and_grad_mut(&mut self) -> (&[f32], &mut [f32]) {
        let n = self.hidden * self.steps * self.batch;
        let l = self.layers.len() - 1;
        (&self.layers[l].h[..n], &mut self.dh[..n])
    }

    /// Copies the final states (h_T, c_T) of every layer into `h` and `c`
    /// (`[layers x H x batch]`), to start the next segment from.
    pub fn final_state(&self, h: &mut [f32], c: &mut [f32]) {
        let hb = self.hidden * self.batch;
        assert!(
            h.len() == hb * self.layers.len() && c.len() == h.len(),
            "lstm final state: buffer size"
        );
        let t0 = (self.steps - 1) * hb;
        for (k, l) in self.layers.iter().enumerate() {
            h[k * hb..(k + 1) * hb].copy_from_slice(&l.h[t0..t0 + hb]);
            c[k * hb..(k + 1) * hb].copy_from_slice(&l.c_last[..hb]);
        }
    }
}

impl Lstm {
    /// Allocates `layers` layers of `hidden` units on `input_dim` features under `prefix`.
    pub fn new(
        store: &mut ParamStore,
        prefix: &str,
        input_dim: usize,
        hidden: usize,
        layers: usize,
    ) -> Self {
        assert!(layers > 0 && hidden > 0, "lstm: empty");
        let layers = (0..layers)
            .map(|k| {
                let in_dim = if k == 0 { input_dim } else { hidden };
                LstmLayer {
                    in_dim,
                    w_ih: store.alloc(format!("{prefix}.weight_ih_l{k}"), &[4 * hidden, in_dim]),
                    w_hh: store.alloc(format!("{prefix}.weight_hh_l{k}"), &[4 * hidden, hidden]),
                    b_ih: store.alloc(format!("{prefix}.bias_ih_l{k}"), &[4 * hidden]),
                    b_hh: store.alloc(format!("{prefix}.bias_hh_l{k}"), &[4 * hidden]),
                }
            })
            .collect();
        Self { hidden, layers }
    }

    /// PyTorch's initialization: everything U(-1/sqrt(H), 1/sqrt(H)).
    pub fn init(&self, store: &mut ParamStore, rng: &mut ChaCha8Rng) {
        let bound = 1.0 / (self.hidden as f32).sqrt();
        for l in &self.layers {
            for id in [l.w_ih, l.w_hh, l.b_ih, l.b_hh] {
                uniform(rng, store.get_mut(id), bound);
            }
        }
    }

    /// Hidden units per layer.
    pub fn hidden(&self) -> usize {
        self.hidden
    }

    /// Number of layers.
    pub fn num_layers(&self) -> usize {
        self.layers.len()
    }

    /// Input features.
    pub fn input_dim(&self) -> usize {
        self.layers[0].in_dim
    }

    /// The layers' tensors.
    pub fn layers(&self) -> &[LstmLayer] {
        &self.layers
    }

    /// Size of a state buffer (`h0` or `c0`) for `batch` sequences: layers x H x batch.
    pub fn state_len(&self, batch: usize) -> usize {
        self.layers.len() * self.hidden * batch
    }

    /// Multiply-adds per sequence step of forward.
    pub fn macs_per_step(&self) -> usize {
        self.layers
            .iter()
            .map(|l| 4 * self.hidden * (l.in_dim + self.hidden))
            .sum()
    }

    /// Buffers for tiles of up to `max_batch` sequences of up to `max_steps` steps.
    pub fn tape(&self, max_batch: usize, max_steps: usize) -> LstmTape {
        let h = self.hidden;
        let n = max_batch * max_steps;
        let layer = || LayerTape {
            gates: vec![0.0; 4 * h * n],
            h_prev: vec![0.0; h * n],
            c_prev: vec![0.0; h * n],
            tanh_c: vec![0.0; h * n],
            h: vec![0.0; h * n],
            c_last: vec![0.0; h * max_batch],
        };
        LstmTape {
            hidden: h,
            max_batch,
            max_steps,
            batch: 0,
            steps: 0,
            layers: (0..self.layers.len()).map(|_| layer()).collect(),
            bias: vec![0.0; 4 * h],
            dh: vec![0.0; h * n],
            dh_below: vec![0.0; h * n],
            dgates: vec![0.0; 4 * h * n],
            dh_carry: vec![0.0; h * max_batch],
            dc_carry: vec![0.0; h * max_batch],
            dh_prev: vec![0.0; h * max_batch],
            dbias: vec![0.0; 4 * h],
        }
    }

    /// Forward over a tile: x `[in x steps*batch]`, initial states `h0`, `c0`
    /// `[layers x H x batch]`, optional reset mask `[steps*batch]` (0 = zero the state before
    /// this step). The top layer's outputs are `tape.output()`.
    #[allow(clippy::too_many_arguments)]
    pub fn forward(
        &self,
        params: &[f32],
        x: MatRef<'_, f32>,
        steps: usize,
        h0: &[f32],
        c0: &[f32],
        mask: Option<&[f32]>,
        tape: &mut LstmTape,
    ) {
        let hd = self.hidden;
        assert!(
            steps > 0 && x.ncols().is_multiple_of(steps),
            "lstm forward: {} columns for {steps} steps",
            x.ncols()
        );
        let batch = x.ncols() / steps;
        assert!(
            batch <= tape.max_batch && steps <= tape.max_steps,
            "lstm forward: tile {batch} x {steps} exceeds the tape's {} x {}",
            tape.max_batch,
            tape.max_steps
        );
        assert_eq!(x.nrows(), self.input_dim(), "lstm forward: input rows");
        assert!(
            h0.len() == self.state_len(batch) && c0.len() == h0.len(),
            "lstm forward: state size"
        );
        if let Some(m) = mask {
            assert_eq!(m.len(), steps * batch, "lstm forward: mask size");
        }
        tape.batch = batch;
        tape.steps = steps;
        let hb = hd * batch;
        let n = steps * batch;
        for (k, layer) in self.layers.iter().enumerate() {
            let (below, rest) = tape.layers.split_at_mut(k);
            let lt = &mut rest[0];
            let input = if k == 0 {
                x
            } else {
                cm(&below[k - 1].h, hd, n)
            };
            // Input-to-hidden for every step at once.
            gemm(
                cm_mut(&mut lt.gates, 4 * hd, n),
                false,
                rm(layer.w_ih.of(params), 4 * hd, layer.in_dim),
                input,
            );
            for ((b, &bi), &bh) in tape
                .bias
                .iter_mut()
                .zip(layer.b_ih.of(params))
                .zip(layer.b_hh.of(params))
            {
                *b = bi + bh;
            }
            let w_hh = rm(layer.w_hh.of(params), 4 * hd, hd);
            for t in 0..steps {
                let cols = t * batch..(t + 1) * batch;
                // Previous state, masked at resets.
                {
                    let (hp, cp) = (
                        &mut lt.h_prev[t * hb..(t + 1) * hb],
                        &mut lt.c_prev[t * hb..(t + 1) * hb],
                    );
                    if t == 0 {
                        hp.copy_from_slice(&h0[k * hb..(k + 1) * hb]);
                        cp.copy_from_slice(&c0[k * hb..(k + 1) * hb]);
                    } else {
                        hp.copy_from_slice(&lt.h[(t - 1) * hb..t * hb]);
                        cp.copy_from_slice(&lt.c_last[..hb]);
                    }
                    if let Some(m) = mask {
                        for (j, &mj) in m[cols.clone()].iter().enumerate() {
                            if mj == 0.0 {
                                hp[j * hd..(j + 1) * hd].fill(0.0);
                                cp[j * hd..(j + 1) * hd].fill(0.0);
                            }
                        }
                    }
                }
                let g = &mut lt.gates[4 * t * hb..4 * (t + 1) * hb];
                gemm(
                    cm_mut(g, 4 * hd, batch),
                    true,
                    w_hh,
                    cm(&lt.h_prev[t * hb..(t + 1) * hb], hd, batch),
                );
                gates_forward(
                    g,
                    &tape.bias,
                    &lt.c_prev[t * hb..(t + 1) * hb],
                    &mut lt.c_last[..hb],
                    &mut lt.tanh_c[t * hb..(t + 1) * hb],
                    &mut lt.h[t * hb..(t + 1) * hb],
                    hd,
                );
            }
        }
    }

    /// BPTT over the tile of the last forward. Reads dL/dh_t of the top layer from
    /// `tape.output_grad_mut()` (the gradient with respect to the final state is taken as zero),
    /// accumulates parameter gradients into `grads`, writes dL/dx `[in x steps*batch]` into `dx`
    /// when given. `truncation`: see the module documentation.
    #[allow(clippy::too_many_arguments)]
    pub fn backward(
        &self,
        params: &[f32],
        grads: &mut [f32],
        x: MatRef<'_, f32>,
        mask: Option<&[f32]>,
        truncation: Option<usize>,
        tape: &mut LstmTape,
        mut dx: Option<MatMut<'_, f32>>,
    ) {
        let hd = self.hidden;
        let (batch, steps) = (tape.batch, tape.steps);
        let (hb, n) = (hd * batch, steps * batch);
        assert_eq!(
            x.ncols(),
            n,
            "lstm backward: input is not the forward's tile"
        );
        let trunc = truncation.unwrap_or(usize::MAX).max(1);
        for k in (0..self.layers.len()).rev() {
            let layer = &self.layers[k];
            let lt = &tape.layers[k];
            let w_hh = rm(layer.w_hh.of(params), 4 * hd, hd);
            tape.dh_carry[..hb].fill(0.0);
            tape.dc_carry[..hb].fill(0.0);
            tape.dbias.fill(0.0);
            for t in (0..steps).rev() {
                let s = t * hb..(t + 1) * hb;
                let dg = &mut tape.dgates[4 * t * hb..4 * (t + 1) * hb];
                gates_backward(
                    GateBackward {
                        gates: &lt.gates[4 * t * hb..4 * (t + 1) * hb],
                        c_prev: &lt.c_prev[s.clone()],
                        tanh_c: &lt.tanh_c[s.clone()],
                        dh: &tape.dh[s.clone()],
                        dh_carry: &tape.dh_carry[..hb],
                        dc_carry: &mut tape.dc_carry[..hb],
                        dgates: dg,
                        dbias: &mut tape.dbias,
                    },
                    hd,
                );
                if t > 0 && t % trunc != 0 {
                    gemm(
                        cm_mut(&mut tape.dh_prev, hd, batch),
                        false,
                        w_hh.transpose(),
                        cm(dg, 4 * hd, batch),
                    );
                    tape.dh_carry[..hb].copy_from_slice(&tape.dh_prev[..hb]);
                    if let Some(m) = mask {
                        for (j, &mj) in m[t * batch..(t + 1) * batch].iter().enumerate() {
                            if mj == 0.0 {
                                tape.dh_carry[j * hd..(j + 1) * hd].fill(0.0);
                                tape.dc_carry[j * hd..(j + 1) * hd].fill(0.0);
                            }
                        }
                    }
                } else {
                    tape.dh_carry[..hb].fill(0.0);
                    tape.dc_carry[..hb].fill(0.0);
                }
            }
            let dgm = cm(&tape.dgates, 4 * hd, n);
            gemm(
                rm_mut(layer.w_hh.of_mut(grads), 4 * hd, hd),
                true,
                dgm,
                cm(&lt.h_prev, hd, n).transpose(),
            );
            let input = if k == 0 {
                x
            } else {
                cm(&tape.layers[k - 1].h, hd, n)
            };
            gemm(
                rm_mut(layer.w_ih.of_mut(grads), 4 * hd, layer.in_dim),
                true,
                dgm,
                input.transpose(),
            );
            for (g, &d) in layer.b_ih.of_mut(grads).iter_mut().zip(&tape.dbias) {
                *g += d;
            }
            for (g, &d) in layer.b_hh.of_mut(grads).iter_mut().zip(&tape.dbias) {
                *g += d;
            }
            let w_ih = rm(layer.w_ih.of(params), 4 * hd, layer.in_dim);
            if k > 0 {
                gemm(
                    cm_mut(&mut tape.dh_below, hd, n),
                    false,
                    w_ih.transpose(),
                    dgm,
                );
                std::mem::swap(&mut tape.dh, &mut tape.dh_below);
            } else if let Some(dx) = dx.take() {
                gemm(dx, false, w_ih.transpose(), dgm);
            }
        }
    }
}

/// Gate nonlinearities and the state update for one step: `g` holds the pre-activations
/// `[4H x b]` (bias not yet added) and receives the activations i, f, g, o; `c_prev` is
/// c_{t-1}; `c`, `tanh_c` and `h` receive c_t, tanh(c_t) and h_t.
#[inline(always)]
fn gates_forward(
    g: &mut [f32],
    bias: &[f32],
    c_prev: &[f32],
    c: &mut [f32],
    tanh_c: &mut [f32],
    h: &mut [f32],
    hd: usize,
) {
    vectorized(
        #[inline(always)]
        || {
            let (bi, rest) = bias.split_at(hd);
            let (bf, rest) = rest.split_at(hd);
            let (bg, bo) = rest.split_at(hd);
            for ((((gc, cp), cc), tc), hc) in g
                .chunks_exact_mut(4 * hd)
                .zip(c_prev.chunks_exact(hd))
                .zip(c.chunks_exact_mut(hd))
                .zip(tanh_c.chunks_exact_mut(hd))
                .zip(h.chunks_exact_mut(hd))
            {
                let (gi, rest) = gc.split_at_mut(hd);
                let (gf, rest) = rest.split_at_mut(hd);
                let (gg, go) = rest.split_at_mut(hd);
                for u in 0..hd {
                    let i = fastmath::sigmoid(gi[u] + bi[u]);
                    let f = fastmath::sigmoid(gf[u] + bf[u]);
                    let gv = fastmath::tanh(gg[u] + bg[u]);
                    let o = fastmath::sigmoid(go[u] + bo[u]);
                    let cn = f * cp[u] + i * gv;
                    let t = fastmath::tanh(cn);
                    gi[u] = i;
                    gf[u] = f;
                    gg[u] = gv;
                    go[u] = o;
                    cc[u] = cn;
                    tc[u] = t;
                    hc[u] = o * t;
                }
            }
        },
    )
}

struct GateBackward<'a> {
    gates: &'a [f32],
    c_prev: &'a [f32],
    tanh_c: &'a [f32],
    dh: &'a [f32],
    dh_carry: &'a [f32],
    dc_carry: &'a mut [f32],
    dgates: &'a mut [f32],
    dbias: &'a mut [f32],
}

/// One step backward through the gates: from dL/dh_t (from above plus from step t+1) and
/// dL/dc_t (from step t+1) to dL/d(pre-activation gates), and dc_carry <- dL/dc_{t-1}.
#[inline(always)]
fn gates_backward(a: GateBackward<'_>, hd: usize) {
    vectorized(
        #[inline(always)]
        || {
            let (dbi, rest) = a.dbias.split_at_mut(hd);
            let (dbf, rest) = rest.split_at_mut(hd);
            let (dbg, dbo) = rest.split_at_mut(hd);
            for ((((((gc, cp), tc), dh), dhc), dcc), dgc) in a
                .gates
                .chunks_exact(4 * hd)
                .zip(a.c_prev.chunks_exact(hd))
                .zip(a.tanh_c.chunks_exact(hd))
                .zip(a.dh.chunks_exact(hd))
                .zip(a.dh_carry.chunks_exact(hd))
                .zip(a.dc_carry.chunks_exact_mut(hd))
                .zip(a.dgates.chunks_exact_mut(4 * hd))
            {
                let (gi, rest) = gc.split_at(hd);
                let (gf, rest) = rest.split_at(hd);
                let (gg, go) = rest.split_at(hd);
                let (di, rest) = dgc.split_at_mut(hd);
                let (df, rest) = rest.split_at_mut(hd);
                let (dgg, dgo) = rest.split_at_mut(hd);
                for u in 0..hd {
                    let (i, f, g, o) = (gi[u], gf[u], gg[u], go[u]);
                    let t = tc[u];
                    let dhv = dh[u] + dhc[u];
                    let dc = dcc[u] + dhv * o * (1.0 - t * t);
                    let vo = dhv * t * o * (1.0 - o);
                    let vi = dc * g * i * (1.0 - i);
                    let vf = dc * cp[u] * f * (1.0 - f);
                    let vg = dc * i * (1.0 - g * g);
                    di[u] = vi;
                    df[u] = vf;
                    dgg[u] = vg;
                    dgo[u] = vo;
                    dbi[u] += vi;
                    dbf[u] += vf;
                    dbg[u] += vg;
                    dbo[u] += vo;
                    dcc[u] = dc * f;
                }
            }
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::gradcheck::{assert_grads_match, reference_lstm};
    use rand::SeedableRng;

    // Gradient check of BPTT with resets and truncation. Reference: `reference_lstm`, a scalar
    // f64 implementation of the PyTorch equations. The loss is L = sum u * h_top. For truncation
    // the reference is run once to record the states at the chunk boundaries, and the
    // finite-difference evaluations feed those recorded states in as constants at each
    // boundary: that is exactly the function whose gradient truncated BPTT computes.
    #[test]
    fn bptt_matches_finite_differences() {
        let (input, hd, layers, batch, steps) = (3, 4, 2, 2, 6);
        let mut store = ParamStore::new();
        let lstm = Lstm::new(&mut store, "memory", input, hd, layers);
        let mut rng = ChaCha8Rng::seed_from_u64(6);
        lstm.init(&mut store, &mut rng);
        let n = steps * batch;
        let mut x = vec![0f32; input * n];
        uniform(&mut rng, &mut x, 1.5);
        let mut h0 = vec![0f32; lstm.state_len(batch)];
        let mut c0 = h0.clone();
        uniform(&mut rng, &mut h0, 0.5);
        uniform(&mut rng, &mut c0, 0.5);
        let mut u = vec![0f32; hd * n];
        uniform(&mut rng, &mut u, 1.0);
        let mut mask = vec![1f32; n];
        mask[3 * batch + 1] = 0.0; // sequence 1 resets before step 3
        for trunc in [None, Some(4)] {
            let mut tape = lstm.tape(batch, steps);
            let p = store.values();
            lstm.forward(p, cm(&x, input, n), steps, &h0, &c0, Some(&mask), &mut tape);
            let p64: Vec<f64> = p.iter().map(|&v| v as f64).collect();
            let x64: Vec<f64> = x.iter().map(|&v| v as f64).collect();
            let (h64, c64) = (
                h0.iter().map(|&v| v as f64).collect::<Vec<_>>(),
                c0.iter().map(|&v| v as f64).collect::<Vec<_>>(),
            );
            let base = reference_lstm(&lstm, &p64, &x64, steps, batch, &h64, &c64, &mask, None);
            for (a, r) in tape.output().iter().zip(&base.top) {
                assert!((*a as f64 - r).abs() < 1e-5, "lstm forward {a} vs {r}");
            }
            tape.output_grad_mut().copy_from_slice(&u);
            let mut grads = store.zeros_like();
            let mut dx = vec![0f32; input * n];
            lstm.backward(
                p,
                &mut grads,
                cm(&x, input, n),
                Some(&mask),
                trunc,
                &mut tape,
                Some(cm_mut(&mut dx, input, n)),
            );
            let frozen = trunc.map(|k| (k, &base.states));
            let loss = |p: &[f64], x: &[f64]| -> f64 {
                let r = reference_lstm(&lstm, p, x, steps, batch, &h64, &c64, &mask, frozen);
                r.top.iter().zip(&u).map(|(h, &u)| h * u as f64).sum()
            };
            assert_grads_match("lstm params", &grads, &p64, |p| loss(p, &x64), None);
            assert_grads_match("lstm input", &dx, &x64, |x| loss(&p64, x), None);
        }
    }

    #[test]
    fn final_state_continues_a_sequence() {
        // Running 6 steps at once equals running 4 then 2 from the carried state.
        let (input, hd, batch) = (2, 3, 2);
        let mut store = ParamStore::new();
        let lstm = Lstm::new(&mut store, "m", input, hd, 2);
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        lstm.init(&mut store, &mut rng);
        let mut x = vec![0f32; input * 6 * batch];
        uniform(&mut rng, &mut x, 1.0);
        let z = vec![0f32; lstm.state_len(batch)];
        let mut tape = lstm.tape(batch, 6);
        lstm.forward(
            store.values(),
            cm(&x, input, 6 * batch),
            6,
            &z,
            &z,
            None,
            &mut tape,
        );
        let full = tape.output().to_vec();
        lstm.forward(
            store.values(),
            cm(&x, input, 4 * batch),
            4,
            &z,
            &z,
            None,
            &mut tape,
        );
        let (mut h, mut c) = (z.clone(), z.clone());
        tape.final_state(&mut h, &mut c);
        let split = 4 * batch * input;
        lstm.forward(
            store.values(),
            cm(&x[split..], input, 2 * batch),
            2,
            &h,
            &c,
            None,
            &mut tape,
        );
        for (a, b) in tape.output().iter().zip(&full[4 * batch * hd..]) {
            assert!((a - b).abs() < 1e-6);
        }
    }
}
