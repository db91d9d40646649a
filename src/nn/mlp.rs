//! Multi-layer perceptron: Linear, activation, ..., Linear, output activation
//! (`torch.nn.Sequential`, parameter names `{prefix}.{2k}.weight` / `.bias` as PyTorch numbers
//! the Linear modules between the activations).
//!
//! Forward and backward run on one tile of samples at a time, with every intermediate kept in
//! an [`MlpTape`] allocated once for the largest tile: the backward pass reuses the forward's
//! outputs (activation derivatives come from them) and allocates nothing.

use faer::{MatMut, MatRef};
use rand_chacha::ChaCha8Rng;

use super::activation::Activation;
use super::gemm::{cm, cm_mut};
use super::linear::Linear;
use super::params::ParamStore;

/// An MLP's layers and activations.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    layers: Vec<Linear>,
    hidden: Activation,
    output: Activation,
}

/// Per-tile buffers of an [`Mlp`]: each layer's output and the gradient with respect to it,
/// column-major `[width x batch]`, sized for `max_batch` samples.
#[derive(Clone, Debug)]
pub struct MlpTape {
    max_batch: usize,
    batch: usize,
    widths: Vec<usize>,
    outs: Vec<Vec<f32>>,
    grads: Vec<Vec<f32>>,
}

impl MlpTape {
    /// Samples in the last forward pass.
    pub fn batch(&self) -> usize {
        self.batch
    }

    /// Largest tile this tape holds.
    pub fn max_batch(&self) -> usize {
        self.max_batch
    }

    /// The network output of the last forward pass, `[out x batch]`.
    pub fn output(&self) -> &[f32] {
        let l = self.outs.len() - 1;
        &self.outs[l][..self.widths[l] * self.batch]
    }

    /// Output of layer `l` (after its activation), `[width_l x batch]`.
    pub fn layer_output(&self, l: usize) -> &[f32] {
        &self.outs[l][..self.widths[l] * self.batch]
    }

    /// Where the caller writes dL/d(output), `[out x batch]`, before `backward`.
    pub fn output_grad_mut(&mut self) -> &mut [f32] {
        let l = self.grads.len() - 1;
        &mut self.grads[l][..self.widths[l] * self.batch]
    }

    /// Output and output gradient together (losses read one and write the other).
    pub fn output_and_grad_mut(&mut self) -> (&[f32], &mut [f32]) {
        let l = self.outs.len() - 1;
        let n = self.widths[l] * self.batch;
        (&self.outs[l][..n], &mut self.grads[l][..n])
    }
}

impl Mlp {
    /// Allocates `in_dim -> hidden[0] -> ... -> out_dim` under `prefix` and returns the network
    /// (parameters zero; call [`Mlp::init`]).
    pub fn new(
        store: &mut ParamStore,
        prefix: &str,
        in_dim: usize,
        hidden: &[usize],
        out_dim: usize,
        hidden_activation: Activation,
        output_activation: Activation,
    ) -> Self {
        let dims: Vec<usize> = std::iter::once(in_dim)
            .chain(hidden.iter().copied())
            .chain(std::iter::once(out_dim))
            .collect();
        let layers = dims
            .windows(2)
            .enumerate()
            .map(|(k, d)| Linear::new(store, &format!("{prefix}.{}", 2 * k), d[0], d[1]))
            .collect();
        Self::from_layers(layers, hidden_activation, output_activation)
    }

    /// An MLP over layers allocated by the caller (their dims must chain).
    pub fn from_layers(layers: Vec<Linear>, hidden: Activation, output: Activation) -> Self {
        assert!(!layers.is_empty(), "mlp: no layers");
        for w in layers.windows(2) {
            assert_eq!(w[0].out_dim, w[1].in_dim, "mlp: layer dims do not chain");
        }
        Self {
            layers,
            hidden,
            output,
        }
    }

    /// PyTorch default initialization of every layer.
    pub fn init(&self, store: &mut ParamStore, rng: &mut ChaCha8Rng) {
        for l in &self.layers {
            l.init(store, rng);
        }
    }

    /// The layers, input side first.
    pub fn layers(&self) -> &[Linear] {
        &self.layers
    }

    /// Input features.
    pub fn in_dim(&self) -> usize {
        self.layers[0].in_dim
    }

    /// Output features.
    pub fn out_dim(&self) -> usize {
        self.layers[self.layers.len() - 1].out_dim
    }

    /// Hidden activation.
    pub fn hidden_activation(&self) -> Activation {
        self.hidden
    }

    /// Output activation.
    pub fn output_activation(&self) -> Activation {
        self.output
    }

    /// Activation after layer `l`.
    pub fn activation(&self, l: usize) -> Activation {
        if l + 1 == self.layers.len() {
            self.output
        } else {
            self.hidden
        }
    }

    /// Multiply-adds per sample of forward (backward costs about twice this).
    pub fn macs_per_sample(&self) -> usize {
        self.layers.iter().map(|l| l.in_dim * l.out_dim).sum()
    }

    /// Buffers for tiles of up to `max_batch` samples.
    pub fn tape(&self, max_batch: usize) -> MlpTape {
        let widths: Vec<usize> = self.layers.iter().map(|l| l.out_dim).collect();
        MlpTape {
            max_batch,
            batch: 0,
            outs: widths.iter().map(|&w| vec![0.0; w * max_batch]).collect(),
            grads: widths.iter().map(|&w| vec![0.0; w * max_batch]).collect(),
            widths,
        }
    }

    /// Forward pass of a tile: x `[in x batch]` column-major; the result is `tape.output()`.
    pub fn forward(&self, params: &[f32], x: MatRef<'_, f32>, tape: &mut MlpTape) {
        self.forward_from(0, params, x, tape)
    }

    /// Forward from layer `start` on, x being that layer's input `[in_start x batch]` (used when
    /// the first layer was computed elsewhere, stacked with another network's).
    pub fn forward_from(
        &self,
        start: usize,
        params: &[f32],
        x: MatRef<'_, f32>,
        tape: &mut MlpTape,
    ) {
        let batch = x.ncols();
        assert!(
            batch <= tape.max_batch,
            "mlp forward: tile of {batch} samples, tape holds {}",
            tape.max_batch
        );
        assert_eq!(
            x.nrows(),
            self.layers[start].in_dim,
            "mlp forward: input rows"
        );
        tape.batch = batch;
        for l in start..self.layers.len() {
            let (before, rest) = tape.outs.split_at_mut(l);
            let input = if l == start {
                x
            } else {
                cm(&before[l - 1], self.layers[l].in_dim, batch)
            };
            self.layers[l].forward(params, input, &mut rest[0], self.activation(l));
        }
    }

    /// Backward pass of the tile of the last forward: reads dL/d(output) from
    /// `tape.output_grad_mut()`, accumulates parameter gradients into `grads` (a flat buffer laid
    /// out like the parameter store), and writes dL/dx into `dx` when given.
    pub fn backward(
        &self,
        params: &[f32],
        grads: &mut [f32],
        x: MatRef<'_, f32>,
        tape: &mut MlpTape,
        dx: Option<MatMut<'_, f32>>,
    ) {
        self.backward_to(0, params, grads, x, tape, dx)
    }

    /// Backward down to layer `start` (whose input was `x`); `dx` receives dL/dx.
    pub fn backward_to(
        &self,
        start: usize,
        params: &[f32],
        grads: &mut [f32],
        x: MatRef<'_, f32>,
        tape: &mut MlpTape,
        mut dx: Option<MatMut<'_, f32>>,
    ) {
        let batch = tape.batch;
        assert_eq!(
            x.ncols(),
            batch,
            "mlp backward: input is not the forward's tile"
        );
        for l in (start..self.layers.len()).rev() {
            let layer = &self.layers[l];
            let n = layer.out_dim * batch;
            let (g_before, g_rest) = tape.grads.split_at_mut(l);
            let dz = &mut g_rest[0][..n];
            self.activation(l)
                .backward_inplace(dz, &tape.outs[l][..n], layer.bias.of_mut(grads));
            let input = if l == start {
                x
            } else {
                cm(&tape.outs[l - 1], layer.in_dim, batch)
            };
            layer.backward_weight(grads, input, cm(dz, layer.out_dim, batch));
            if l > start {
                layer.backward_input(
                    params,
                    cm(dz, layer.out_dim, batch),
                    cm_mut(&mut g_before[l - 1], layer.in_dim, batch),
                );
            } else if let Some(dx) = dx.take() {
                layer.backward_input(params, cm(dz, layer.out_dim, batch), dx);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::gradcheck::{assert_grads_match, reference_mlp};
    use crate::nn::init::uniform;
    use rand::SeedableRng;

    // Gradient check: L = sum u * mlp(x) against central differences (h = 1e-6) of
    // `reference_mlp`, a plain-f64 loop implementation of the same network.
    #[test]
    fn mlp_gradients_match_finite_differences() {
        let (i, b) = (6, 9);
        for (hidden, out_act) in [
            (Activation::Elu, Activation::Tanh),
            (Activation::LeakyRelu, Activation::Identity),
        ] {
            let mut store = ParamStore::new();
            let mlp = Mlp::new(&mut store, "m", i, &[8, 5], 3, hidden, out_act);
            let mut rng = ChaCha8Rng::seed_from_u64(4);
            mlp.init(&mut store, &mut rng);
            let mut x = vec![0f32; i * b];
            uniform(&mut rng, &mut x, 2.0);
            let mut u = vec![0f32; 3 * b];
            uniform(&mut rng, &mut u, 1.0);

            let mut tape = mlp.tape(16);
            let p = store.values();
            mlp.forward(p, cm(&x, i, b), &mut tape);
            let x64: Vec<f64> = x.iter().map(|&v| v as f64).collect();
            let p64: Vec<f64> = p.iter().map(|&v| v as f64).collect();
            let y_ref = reference_mlp(&mlp, &p64, &x64, b);
            for (a, r) in tape.output().iter().zip(&y_ref) {
                assert!((*a as f64 - r).abs() < 1e-5);
            }
            tape.output_grad_mut().copy_from_slice(&u);
            let mut grads = store.zeros_like();
            let mut dx = vec![0f32; i * b];
            mlp.backward(
                p,
                &mut grads,
                cm(&x, i, b),
                &mut tape,
                Some(cm_mut(&mut dx, i, b)),
            );
            let loss = |p: &[f64], x: &[f64]| -> f64 {
                reference_mlp(&mlp, p, x, b)
                    .iter()
                    .zip(&u)
                    .map(|(y, &u)| y * u as f64)
                    .sum()
            };
            assert_grads_match("mlp params", &grads, &p64, |p| loss(p, &x64), None);
            assert_grads_match("mlp input", &dx, &x64, |x| loss(&p64, x), None);
        }
    }
}
