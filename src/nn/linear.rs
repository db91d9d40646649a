//! Fully connected layer y = W x + b (`torch.nn.Linear`).
//!
//! Shapes: W `[out, in]` row-major (PyTorch), b `[out]`, x `[in x batch]` and
//! y `[out x batch]` column-major. The bias is added by the activation epilogue
//! ([`Activation::forward_bias_inplace`]) and its gradient is summed by the activation's
//! backward pass, so the layer itself only multiplies.

use faer::{MatMut, MatRef};
use rand_chacha::ChaCha8Rng;

use super::activation::Activation;
use super::gemm::{cm_mut, gemm, rm, rm_mut};
use super::init::uniform;
use super::params::{ParamStore, TensorId};

/// A linear layer's shape and where its tensors live.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Linear {
    /// Input features.
    pub in_dim: usize,
    /// Output features.
    pub out_dim: usize,
    /// `[out, in]` row-major.
    pub weight: TensorId,
    /// `[out]`.
    pub bias: TensorId,
}

impl Linear {
    /// Allocates `{prefix}.weight` `[out, in]` and `{prefix}.bias` `[out]` (zeros).
    pub fn new(store: &mut ParamStore, prefix: &str, in_dim: usize, out_dim: usize) -> Self {
        let weight = store.alloc(format!("{prefix}.weight"), &[out_dim, in_dim]);
        let bias = store.alloc(format!("{prefix}.bias"), &[out_dim]);
        Self::from_parts(in_dim, out_dim, weight, bias)
    }

    /// A layer over tensors allocated elsewhere (e.g. two layers stacked into one).
    pub fn from_parts(in_dim: usize, out_dim: usize, weight: TensorId, bias: TensorId) -> Self {
        assert_eq!(weight.len(), in_dim * out_dim, "linear: weight size");
        assert_eq!(bias.len(), out_dim, "linear: bias size");
        Self {
            in_dim,
            out_dim,
            weight,
            bias,
        }
    }

    /// PyTorch's default initialization: weight and bias U(-1/sqrt(in), 1/sqrt(in)).
    pub fn init(&self, store: &mut ParamStore, rng: &mut ChaCha8Rng) {
        let bound = 1.0 / (self.in_dim as f32).sqrt();
        uniform(rng, store.get_mut(self.weight), bound);
        uniform(rng, store.get_mut(self.bias), bound);
    }

    /// W as a faer `[out x in]` matrix.
    #[inline]
    pub fn w<'a>(&self, params: &'a [f32]) -> MatRef<'a, f32> {
        rm(self.weight.of(params), self.out_dim, self.in_dim)
    }

    /// `y = f(W x + b)`: x `[in x batch]`, y the first `out * batch` values of `y`, contiguous.
    #[track_caller]
    pub fn forward(
        &self,
        params: &[f32],
        x: MatRef<'_, f32>,
        y: &mut [f32],
        activation: Activation,
    ) {
        assert_eq!(x.nrows(), self.in_dim, "linear forward: input rows");
        let batch = x.ncols();
        gemm(cm_mut(y, self.out_dim, batch), false, self.w(params), x);
        activation.forward_bias_inplace(&mut y[..self.out_dim * batch], self.bias.of(params));
    }

    /// Weight gradient `dW += dz x^T` (dz = dL/d(Wx+b) `[out x batch]`, x `[in x batch]`).
    /// The bias gradient is accumulated by [`Activation::backward_inplace`].
    #[track_caller]
    pub fn backward_weight(&self, grads: &mut [f32], x: MatRef<'_, f32>, dz: MatRef<'_, f32>) {
        assert!(
            x.nrows() == self.in_dim && dz.nrows() == self.out_dim && x.ncols() == dz.ncols(),
            "linear backward: x [{} x {}], dz [{} x {}] for a {}->{} layer",
            x.nrows(),
            x.ncols(),
            dz.nrows(),
            dz.ncols(),
            self.in_dim,
            self.out_dim
        );
        let dw = rm_mut(self.weight.of_mut(grads), self.out_dim, self.in_dim);
        gemm(dw, true, dz, x.transpose());
    }

    /// Input gradient `dx = W^T dz` (`[in x batch]`, overwritten).
    #[track_caller]
    pub fn backward_input(&self, params: &[f32], dz: MatRef<'_, f32>, dx: MatMut<'_, f32>) {
        assert_eq!(dz.nrows(), self.out_dim, "linear backward: dz rows");
        gemm(dx, false, self.w(params).transpose(), dz);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::gemm::cm;
    use rand::SeedableRng;

    // Gradient check against central finite differences of an f64 reference loss
    // L = sum_{r,c} u[r,c] * f(W x + b)[r,c] with fixed random weights u, computed with plain
    // f64 loops (no faer), h = 1e-6.
    #[test]
    fn gradients_match_finite_differences() {
        let (i, o, b) = (5, 4, 7);
        let mut store = ParamStore::new();
        let lin = Linear::new(&mut store, "l", i, o);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        lin.init(&mut store, &mut rng);
        let mut x = vec![0f32; i * b];
        uniform(&mut rng, &mut x, 1.5);
        let mut u = vec![0f32; o * b];
        uniform(&mut rng, &mut u, 1.0);
        for act in [Activation::Elu, Activation::Tanh, Activation::Identity] {
            let reference = |p: &[f64], x: &[f64]| -> f64 {
                let mut l = 0.0;
                for c in 0..b {
                    for r in 0..o {
                        let mut z = p[lin.bias.offset() + r];
                        for k in 0..i {
                            z += p[lin.weight.offset() + r * i + k] * x[c * i + k];
                        }
                        let y = match act {
                            Activation::Elu => {
                                if z > 0.0 {
                                    z
                                } else {
                                    z.exp() - 1.0
                                }
                            }
                            Activation::Tanh => z.tanh(),
                            _ => z,
                        };
                        l += u[c * o + r] as f64 * y;
                    }
                }
                l
            };
            let p = store.values();
            let mut y = vec![0f32; o * b];
            lin.forward(p, cm(&x, i, b), &mut y, act);
            let mut grads = store.zeros_like();
            let mut dz = u.clone();
            act.backward_inplace(&mut dz, &y, lin.bias.of_mut(&mut grads));
            lin.backward_weight(&mut grads, cm(&x, i, b), cm(&dz, o, b));
            let mut dx = vec![0f32; i * b];
            lin.backward_input(p, cm(&dz, o, b), cm_mut(&mut dx, i, b));

            let p64: Vec<f64> = p.iter().map(|&v| v as f64).collect();
            let x64: Vec<f64> = x.iter().map(|&v| v as f64).collect();
            let h = 1e-6;
            for k in 0..p64.len() {
                let (mut a, mut c) = (p64.clone(), p64.clone());
                a[k] += h;
                c[k] -= h;
                let fd = (reference(&a, &x64) - reference(&c, &x64)) / (2.0 * h);
                assert!(
                    (grads[k] as f64 - fd).abs() < 1e-4 * (1.0 + fd.abs()),
                    "{act:?} p[{k}]"
                );
            }
            for k in 0..x64.len() {
                let (mut a, mut c) = (x64.clone(), x64.clone());
                a[k] += h;
                c[k] -= h;
                let fd = (reference(&p64, &a) - reference(&p64, &c)) / (2.0 * h);
                assert!(
                    (dx[k] as f64 - fd).abs() < 1e-4 * (1.0 + fd.abs()),
                    "{act:?} x[{k}]"
                );
            }
        }
    }
}
