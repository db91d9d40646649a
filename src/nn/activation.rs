//! Elementwise activations: ELU, tanh, LeakyReLU, identity.
//!
//! Buffers are column-major `[features x batch]` and contiguous (one sample's features are
//! adjacent, PyTorch's row-major `[batch, features]`). Derivatives are computed from the
//! activation's *output* y, so the forward pass stores nothing but its outputs:
//!
//! | activation | f(z)                 | f'(z) from y      | f''(z) from y          |
//! |------------|----------------------|-------------------|------------------------|
//! | identity   | z                    | 1                 | 0                      |
//! | ELU (a=1)  | z > 0 ? z : e^z - 1  | y > 0 ? 1 : y + 1 | y > 0 ? 0 : y + 1      |
//! | tanh       | tanh z               | 1 - y^2           | -2 y (1 - y^2)         |
//! | LeakyReLU  | z > 0 ? z : 0.01 z   | y > 0 ? 1 : 0.01  | 0                      |

use serde::{Deserialize, Serialize};

use super::fastmath::{self, vectorized};

/// Negative-side slope of [`Activation::LeakyRelu`] (PyTorch's default).
pub const LEAKY_RELU_SLOPE: f32 = 0.01;

/// An elementwise nonlinearity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Activation {
    /// f(z) = z.
    Identity,
    /// Exponential linear unit with alpha = 1 (`torch.nn.ELU()`).
    Elu,
    /// Hyperbolic tangent.
    Tanh,
    /// Leaky rectifier with slope 0.01 below zero (`torch.nn.LeakyReLU()`).
    LeakyRelu,
}

#[inline(always)]
fn elu(z: f32) -> f32 {
    let e = fastmath::exp(z) - 1.0;
    if z > 0.0 { z } else { e }
}

#[inline(always)]
fn leaky(z: f32) -> f32 {
    if z > 0.0 { z } else { LEAKY_RELU_SLOPE * z }
}

/// y <- f(y + b[row]) over a contiguous column-major `[rows x cols]` buffer (loop body).
#[inline(always)]
fn bias_map_body(y: &mut [f32], bias: &[f32], f: impl Fn(f32) -> f32 + Copy) {
    let rows = bias.len();
    for col in y.chunks_exact_mut(rows) {
        for (v, &b) in col.iter_mut().zip(bias) {
            *v = f(*v + b);
        }
    }
}

/// [`bias_map_body`], vectorized.
#[inline(always)]
fn bias_map(y: &mut [f32], bias: &[f32], f: impl Fn(f32) -> f32 + Copy) {
    vectorized(|| bias_map_body(y, bias, f))
}

/// dy <- dy * g(y); db[row] += sum over columns of the result (loop body).
#[inline(always)]
fn grad_map_body(dy: &mut [f32], y: &[f32], db: &mut [f32], g: impl Fn(f32) -> f32 + Copy) {
    let rows = db.len();
    for (dcol, ycol) in dy.chunks_exact_mut(rows).zip(y.chunks_exact(rows)) {
        for ((d, &yv), acc) in dcol.iter_mut().zip(ycol).zip(db.iter_mut()) {
            *d *= g(yv);
            *acc += *d;
        }
    }
}

/// [`grad_map_body`], vectorized.
#[inline(always)]
fn grad_map(dy: &mut [f32], y: &[f32], db: &mut [f32], g: impl Fn(f32) -> f32 + Copy) {
    vectorized(|| grad_map_body(dy, y, db, g))
}

/// y <- f(y) (loop body).
#[inline(always)]
fn map_body(y: &mut [f32], f: impl Fn(f32) -> f32 + Copy) {
    for v in y.iter_mut() {
        *v = f(*v);
    }
}

/// Runs `$body` with `$d` and `$dd` bound to closures computing f'(z) and f''(z) from the
/// output y for the concrete activation, so loops in `$body` are monomorphized per variant
/// and vectorize (a `match` on the activation inside a loop keeps it scalar). The closures
/// compute exactly what [`Activation::derivative`] and [`Activation::second_derivative`] do.
macro_rules! with_derivatives {
    ($act:expr, $d:ident, $dd:ident, $body:block) => {
        match $act {
            $crate::nn::Activation::Identity => {
                let $d = |_: f32| 1.0f32;
                let $dd = |_: f32| 0.0f32;
                $body
            }
            $crate::nn::Activation::Elu => {
                let $d = |y: f32| if y > 0.0 { 1.0f32 } else { y + 1.0 };
                let $dd = |y: f32| if y > 0.0 { 0.0f32 } else { y + 1.0 };
                $body
            }
            $crate::nn::Activation::Tanh => {
                let $d = |y: f32| 1.0 - y * y;
                let $dd = |y: f32| -2.0 * y * (1.0 - y * y);
                $body
            }
            $crate::nn::Activation::LeakyRelu => {
                let $d = |y: f32| {
                    if y > 0.0 {
                        1.0f32
                    } else {
                        $crate::nn::activation::LEAKY_RELU_SLOPE
                    }
                };
                let $dd = |_: f32| 0.0f32;
                $body
            }
        }
    };
}
pub(crate) use with_derivatives;

impl Activation {
    /// f(z) for one value.
    #[inline(always)]
    pub fn apply(self, z: f32) -> f32 {
        match self {
            Activation::Identity => z,
            Activation::Elu => elu(z),
            Activation::Tanh => fastmath::tanh(z),
            Activation::LeakyRelu => leaky(z),
        }
    }

    /// f'(z), given y = f(z).
    #[inline(always)]
    pub fn derivative(self, y: f32) -> f32 {
        match self {
            Activation::Identity => 1.0,
            Activation::Elu => {
                if y > 0.0 {
                    1.0
                } else {
                    y + 1.0
                }
            }
            Activation::Tanh => 1.0 - y * y,
            Activation::LeakyRelu => {
                if y > 0.0 {
                    1.0
                } else {
                    LEAKY_RELU_SLOPE
                }
            }
        }
    }

    /// f''(z), given y = f(z) (used by the exact gradient-penalty backward pass).
    #[inline(always)]
    pub fn second_derivative(self, y: f32) -> f32 {
        match self {
            Activation::Identity | Activation::LeakyRelu => 0.0,
            Activation::Elu => {
                if y > 0.0 {
                    0.0
                } else {
                    y + 1.0
                }
            }
            Activation::Tanh => -2.0 * y * (1.0 - y * y),
        }
    }

    /// Adds the bias and applies the activation in place: `y[r, c] <- f(y[r, c] + bias[r])`.
    ///
    /// `y` is a contiguous column-major `[bias.len() x cols]` buffer (the output of a GEMM);
    /// this is the GEMM's epilogue, run while the tile is still in cache.
    pub fn forward_bias_inplace(self, y: &mut [f32], bias: &[f32]) {
        assert!(
            !bias.is_empty() && y.len().is_multiple_of(bias.len()),
            "activation: buffer of {} values is not [{} x cols]",
            y.len(),
            bias.len()
        );
        match self {
            Activation::Identity => bias_map(y, bias, |z| z),
            Activation::Elu => bias_map(y, bias, elu),
            Activation::Tanh => bias_map(y, bias, fastmath::tanh),
            Activation::LeakyRelu => bias_map(y, bias, leaky),
        }
    }

    /// Applies the activation in place without a bias.
    pub fn forward_inplace(self, y: &mut [f32]) {
        match self {
            Activation::Identity => {}
            Activation::Elu => vectorized(|| map_body(y, elu)),
            Activation::Tanh => vectorized(|| map_body(y, fastmath::tanh)),
            Activation::LeakyRelu => vectorized(|| map_body(y, leaky)),
        }
    }

    /// Backward through the activation and the bias of the layer that produced `y`:
    /// `dy <- dy * f'(z)` (dy becomes dL/dz) and `db[r] += sum_c dL/dz[r, c]`.
    ///
    /// `dy` and `y` are contiguous column-major `[db.len() x cols]` buffers.
    pub fn backward_inplace(self, dy: &mut [f32], y: &[f32], db: &mut [f32]) {
        assert!(
            dy.len() == y.len() && !db.is_empty() && y.len().is_multiple_of(db.len()),
            "activation backward: dy {} / y {} values do not match [{} x cols]",
            dy.len(),
            y.len(),
            db.len()
        );
        match self {
            Activation::Identity => grad_map(dy, y, db, |_| 1.0),
            Activation::Elu => grad_map(dy, y, db, |y| if y > 0.0 { 1.0 } else { y + 1.0 }),
            Activation::Tanh => grad_map(dy, y, db, |y| 1.0 - y * y),
            Activation::LeakyRelu => {
                grad_map(dy, y, db, |y| if y > 0.0 { 1.0 } else { LEAKY_RELU_SLOPE })
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ALL: [Activation; 4] = [
        Activation::Identity,
        Activation::Elu,
        Activation::Tanh,
        Activation::LeakyRelu,
    ];

    // f64 reference of each activation, from its textbook definition.
    use crate::nn::gradcheck::reference_activation as reference;

    // Gradient check: f' and f'' (from the output) against central differences of the f64
    // reference with h = 1e-5 (f') and of the f64 first difference (f''), away from the kink at 0.
    #[test]
    fn derivatives_match_finite_differences() {
        let h = 1e-5;
        for a in ALL {
            for i in 0..200 {
                let z = -4.0 + i as f64 * 0.0401 + 0.003;
                if z.abs() < 1e-3 {
                    continue;
                }
                let y = a.apply(z as f32);
                assert!((y as f64 - reference(a, z)).abs() < 1e-6, "{a:?} f({z})");
                let d1 = (reference(a, z + h) - reference(a, z - h)) / (2.0 * h);
                let d2 =
                    (reference(a, z + h) - 2.0 * reference(a, z) + reference(a, z - h)) / (h * h);
                assert!((a.derivative(y) as f64 - d1).abs() < 1e-5, "{a:?} f'({z})");
                assert!(
                    (a.second_derivative(y) as f64 - d2).abs() < 2e-3,
                    "{a:?} f''({z})"
                );
            }
        }
    }

    #[test]
    fn bias_forward_and_backward_passes() {
        let rows = 3;
        let bias = [0.5f32, -1.0, 0.0];
        let z: Vec<f32> = (0..12).map(|i| i as f32 * 0.3 - 1.7).collect();
        for a in ALL {
            let mut y = z.clone();
            a.forward_bias_inplace(&mut y, &bias);
            for (i, (&yv, &zv)) in y.iter().zip(&z).enumerate() {
                assert!((yv - a.apply(zv + bias[i % rows])).abs() < 1e-6);
            }
            let mut dy = vec![1.0f32; 12];
            let mut db = vec![0.0f32; rows];
            a.backward_inplace(&mut dy, &y, &mut db);
            for r in 0..rows {
                let s: f32 = (0..4).map(|c| a.derivative(y[c * rows + r])).sum();
                assert!((db[r] - s).abs() < 1e-5);
            }
        }
    }
}
