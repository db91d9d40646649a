//! Two MLPs that read the same input (PPO's actor and critic), with their first layers stacked
//! into one GEMM.
//!
//! The first layers `a.0` `[ha x in]` and `b.0` `[hb x in]` are allocated back to back (weights,
//! then biases), so the flat buffer holds the stacked `[(ha + hb) x in]` matrix and
//! `[(ha + hb)]` bias: one GEMM with a wider output computes both hidden layers (and, backward,
//! both weight gradients), which suits the GEMM kernel better than two skinny products, and
//! one bias+activation epilogue covers both. The tensors keep their own PyTorch names.

use faer::MatRef;
use rand_chacha::ChaCha8Rng;

use super::activation::Activation;
use super::gemm::{cm, cm_mut};
use super::linear::Linear;
use super::mlp::{Mlp, MlpTape};
use super::params::ParamStore;

/// Architecture of one member of a pair.
#[derive(Clone, Debug, PartialEq)]
pub struct MlpShape<'a> {
    /// Parameter-name prefix (`actor`, `critic`).
    pub prefix: &'a str,
    /// Hidden widths (at least one).
    pub hidden: &'a [usize],
    /// Output features.
    pub out_dim: usize,
    /// Output activation.
    pub output: Activation,
}

/// Two MLPs on one input, first layers stacked.
#[derive(Clone, Debug, PartialEq)]
pub struct MlpPair {
    /// First member (its layer 0 is the top rows of the stacked layer).
    pub a: Mlp,
    /// Second member.
    pub b: Mlp,
    stacked: Linear,
    hidden: Activation,
}

/// Tile buffers of an [`MlpPair`].
#[derive(Clone, Debug)]
pub struct MlpPairTape {
    /// Stacked first-layer output `[(ha + hb) x batch]`.
    h1: Vec<f32>,
    /// Gradient with respect to `h1`.
    dh1: Vec<f32>,
    /// Member `a`'s layers 1.. (its output is `a.output()`).
    pub a: MlpTape,
    /// Member `b`'s layers 1...
    pub b: MlpTape,
}

impl MlpPair {
    /// Allocates `a.0.weight`, `b.0.weight`, `a.0.bias`, `b.0.bias` adjacently, then the rest of
    /// each network.
    pub fn new(
        store: &mut ParamStore,
        in_dim: usize,
        a: MlpShape<'_>,
        b: MlpShape<'_>,
        hidden: Activation,
    ) -> Self {
        assert!(
            !a.hidden.is_empty() && !b.hidden.is_empty(),
            "mlp pair: no hidden layer"
        );
        let (ha, hb) = (a.hidden[0], b.hidden[0]);
        let wa = store.alloc(format!("{}.0.weight", a.prefix), &[ha, in_dim]);
        let wb = store.alloc(format!("{}.0.weight", b.prefix), &[hb, in_dim]);
        let ba = store.alloc(format!("{}.0.bias", a.prefix), &[ha]);
        let bb = store.alloc(format!("{}.0.bias", b.prefix), &[hb]);
        let stacked = Linear::from_parts(in_dim, ha + hb, wa.join(wb), ba.join(bb));
        let build = |store: &mut ParamStore, s: &MlpShape<'_>, w, bias| {
            let mut layers = vec![Linear::from_parts(in_dim, s.hidden[0], w, bias)];
            let dims: Vec<usize> = s.hidden.iter().copied().chain([s.out_dim]).collect();
            for (k, d) in dims.windows(2).enumerate() {
                layers.push(Linear::new(
                    store,
                    &format!("{}.{}", s.prefix, 2 * (k + 1)),
                    d[0],
                    d[1],
                ));
            }
            Mlp::from_layers(layers, hidden, s.output)
        };
        let a_net = build(store, &a, wa, ba);
        let b_net = build(store, &b, wb, bb);
        Self {
            a: a_net,
            b: b_net,
            stacked,
            hidden,
        }
    }

    /// PyTorch default initialization (each member's first layer with its own fan-in bound).
    pub fn init(&self, store: &mut ParamStore, rng: &mut ChaCha8Rng) {
        self.a.init(store, rng);
        self.b.init(store, rng);
    }

    /// Input features.
    pub fn in_dim(&self) -> usize {
        self.stacked.in_dim
    }

    /// Buffers for tiles of up to `max_batch` samples.
    pub fn tape(&self, max_batch: usize) -> MlpPairTape {
        let h = self.stacked.out_dim;
        MlpPairTape {
            h1: vec![0.0; h * max_batch],
            dh1: vec![0.0; h * max_batch],
            a: self.a.tape(max_batch),
            b: self.b.tape(max_batch),
        }
    }

    /// Forward of both members on x `[in x batch]`; outputs in `tape.a.output()` and
    /// `tape.b.output()`.
    pub fn forward(&self, params: &[f32], x: MatRef<'_, f32>, tape: &mut MlpPairTape) {
        let batch = x.ncols();
        let h = self.stacked.out_dim;
        let ha = self.a.layers()[0].out_dim;
        self.stacked.forward(params, x, &mut tape.h1, self.hidden);
        let h1 = cm(&tape.h1, h, batch);
        self.a
            .forward_from(1, params, h1.subrows(0, ha), &mut tape.a);
        self.b
            .forward_from(1, params, h1.subrows(ha, h - ha), &mut tape.b);
    }

    /// Backward of both members (dL/d(output) written into `tape.a.output_grad_mut()` and
    /// `tape.b.output_grad_mut()`), gradients accumulated into `grads`.
    pub fn backward(
        &self,
        params: &[f32],
        grads: &mut [f32],
        x: MatRef<'_, f32>,
        tape: &mut MlpPairTape,
    ) {
        let batch = x.ncols();
        let h = self.stacked.out_dim;
        let ha = self.a.layers()[0].out_dim;
        {
            let h1 = cm(&tape.h1, h, batch);
            let (da, db) = cm_mut(&mut tape.dh1, h, batch).split_at_row_mut(ha);
            self.a
                .backward_to(1, params, grads, h1.subrows(0, ha), &mut tape.a, Some(da));
            self.b.backward_to(
                1,
                params,
                grads,
                h1.subrows(ha, h - ha),
                &mut tape.b,
                Some(db),
            );
        }
        let dz = &mut tape.dh1[..h * batch];
        self.hidden
            .backward_inplace(dz, &tape.h1[..h * batch], self.stacked.bias.of_mut(grads));
        self.stacked.backward_weight(grads, x, cm(dz, h, batch));
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::gradcheck::{assert_grads_match, reference_mlp};
    use crate::nn::init::uniform;
    use rand::SeedableRng;

    // Gradient check: L = sum ua * a(x) + sum ub * b(x) against central differences of the
    // plain-f64 `reference_mlp` of each member; also checks the stacked forward equals the
    // members' separate forwards.
    #[test]
    fn pair_gradients_match_finite_differences() {
        let (i, bsz) = (5, 6);
        let mut store = ParamStore::new();
        let pair = MlpPair::new(
            &mut store,
            i,
            MlpShape {
                prefix: "actor",
                hidden: &[7, 4],
                out_dim: 3,
                output: Activation::Identity,
            },
            MlpShape {
                prefix: "critic",
                hidden: &[6, 8],
                out_dim: 1,
                output: Activation::Identity,
            },
            Activation::Elu,
        );
        assert_eq!(store.specs()[0].name, "actor.0.weight");
        assert_eq!(store.specs()[1].name, "critic.0.weight");
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        pair.init(&mut store, &mut rng);
        let mut x = vec![0f32; i * bsz];
        uniform(&mut rng, &mut x, 2.0);
        let mut ua = vec![0f32; 3 * bsz];
        let mut ub = vec![0f32; bsz];
        uniform(&mut rng, &mut ua, 1.0);
        uniform(&mut rng, &mut ub, 1.0);

        let p = store.values();
        let mut tape = pair.tape(8);
        pair.forward(p, cm(&x, i, bsz), &mut tape);
        let p64: Vec<f64> = p.iter().map(|&v| v as f64).collect();
        let x64: Vec<f64> = x.iter().map(|&v| v as f64).collect();
        for (a, r) in tape
            .a
            .output()
            .iter()
            .zip(reference_mlp(&pair.a, &p64, &x64, bsz))
        {
            assert!((*a as f64 - r).abs() < 1e-5);
        }
        for (a, r) in tape
            .b
            .output()
            .iter()
            .zip(reference_mlp(&pair.b, &p64, &x64, bsz))
        {
            assert!((*a as f64 - r).abs() < 1e-5);
        }
        tape.a.output_grad_mut().copy_from_slice(&ua);
        tape.b.output_grad_mut().copy_from_slice(&ub);
        let mut grads = store.zeros_like();
        pair.backward(p, &mut grads, cm(&x, i, bsz), &mut tape);
        let loss = |p: &[f64]| -> f64 {
            let ya = reference_mlp(&pair.a, p, &x64, bsz);
            let yb = reference_mlp(&pair.b, p, &x64, bsz);
            ya.iter().zip(&ua).map(|(y, &u)| y * u as f64).sum::<f64>()
                + yb.iter().zip(&ub).map(|(y, &u)| y * u as f64).sum::<f64>()
        };
        assert_grads_match("mlp pair", &grads, &p64, loss, None);
    }
}
