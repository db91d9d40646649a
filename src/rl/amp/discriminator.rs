//! The AMP discriminator D(s_t, s_t+1): an MLP trunk (the paper's [1024, 512], ELU) and a
//! linear head, trained with the LSGAN loss and an exact gradient penalty on expert samples.
//!
//! Objective per minibatch (the paper's eq. for L1 + L2, docs/learning.md, "AMP"):
//!
//! ```text
//! L = c_ls ( E_D[(D - 1)^2] + E_pi[(D + 1)^2] ) + (alpha / 2) E_D ||grad_x D||^2
//! ```
//!
//! Exact penalty gradient. With h_l = f(W_l h_{l-1} + b_l) (h_{-1} = x, layers 0..L-1) and
//! D = w . h_{L-1} + c, the input gradient is the backward pass seeded with 1:
//!
//! ```text
//! u_{L-1} = f'(h_{L-1}) * w,   v_{l-1} = W_l^T u_l,   u_{l-1} = f'(h_{l-1}) * v_{l-1},   g = W_0^T u_0
//! ```
//!
//! and the penalty's gradient with respect to the weights is the reverse pass through that
//! computation (second-order backprop), with gbar = alpha / B * g:
//!
//! ```text
//! W_0bar += u_0 gbar^T                 ubar_0 = W_0 gbar
//! for l < L-1:  vbar_l = f'(h_l) * ubar_l     zbar_l  = f''(h_l) * v_l * ubar_l
//!               W_{l+1}bar += u_{l+1} vbar_l^T     ubar_{l+1} = W_{l+1} vbar_l
//! top:          wbar += sum f'(h_{L-1}) * ubar_{L-1}     zbar_{L-1} = f''(h_{L-1}) * w * ubar_{L-1}
//! ```
//!
//! followed by an ordinary backward of the forward graph from the pre-activation gradients zbar
//! (to which the LSGAN term adds u_{L-1} dL/dD). Both weight gradients of a layer,
//! u_l vbar_{l-1}^T and zbar_l h_{l-1}^T, are one GEMM over stacked columns `[u | zbar]` and
//! `[vbar | h]` (inner dimension 2b); the buffers are laid out so the stacking costs nothing.
//!
//! Shapes: a tile of b transitions is column-major `[2 state_dim x b]` (normalized s_t then
//! s_t+1 per column). Parameter names: `trunk.{2k}.weight/bias`, `amp_linear.weight/bias`
//! (AMP_for_hardware's).

use faer::MatRef;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::config::AmpConfig;
use crate::nn::activation::with_derivatives;
use crate::nn::fastmath::vectorized;
use crate::nn::gemm::{cm, cm_mut, gemm, rm_mut};
use crate::nn::{Activation, Linear, ParamStore};

/// Network of the discriminator.
#[derive(Clone, Debug)]
pub struct Discriminator {
    /// Trunk and head parameters.
    pub params: ParamStore,
    trunk: Vec<Linear>,
    head: Linear,
    act: Activation,
}

/// Tile buffers (see the module documentation for the stacked layout).
#[derive(Clone, Debug)]
pub struct DiscTape {
    tile: usize,
    batch: usize,
    /// `right[l]`: `[n_l x 2b]` = [gbar or vbar_{l-1} | input of layer l]; `right[L]` holds
    /// h_{L-1} in its second half.
    right: Vec<Vec<f32>>,
    /// `left[l]`: `[n_{l+1} x 2b]` = [u_l | zbar_l].
    left: Vec<Vec<f32>>,
    /// `v[l]` = W_{l+1}^T u_{l+1}, `[n_{l+1} x b]`, l < L-1.
    v: Vec<Vec<f32>>,
    ubar: Vec<f32>,
    ubar_next: Vec<f32>,
    tmp: Vec<f32>,
    g: Vec<f32>,
    scores: Vec<f32>,
    dscores: Vec<f32>,
}

/// Loss sums of a tile.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DiscSums {
    /// Sum of (D - 1)^2 over expert samples.
    pub expert_loss: f64,
    /// Sum of (D + 1)^2 over policy samples.
    pub policy_loss: f64,
    /// Sum of ||grad_x D||^2 over expert samples.
    pub grad_sq: f64,
    /// Sum of D over expert samples.
    pub expert_d: f64,
    /// Sum of D over policy samples.
    pub policy_d: f64,
}

impl crate::nn::shards::FlatSums for DiscSums {
    const LEN: usize = 5;
    fn write(&self, out: &mut Vec<f64>) {
        out.extend([
            self.expert_loss,
            self.policy_loss,
            self.grad_sq,
            self.expert_d,
            self.policy_d,
        ]);
    }
    fn read(v: &[f64]) -> Self {
        DiscSums {
            expert_loss: v[0],
            policy_loss: v[1],
            grad_sq: v[2],
            expert_d: v[3],
            policy_d: v[4],
        }
    }
}

impl DiscSums {
    /// Adds another partial sum.
    pub fn add(&mut self, o: &DiscSums) {
        self.expert_loss += o.expert_loss;
        self.policy_loss += o.policy_loss;
        self.grad_sq += o.grad_sq;
        self.expert_d += o.expert_d;
        self.policy_d += o.policy_d;
    }
}

/// db[r] += sum over columns of z[r, c] (loop body).
#[inline(always)]
fn rowsum_body(z: &[f32], db: &mut [f32]) {
    let n = db.len();
    for col in z.chunks_exact(n) {
        for (d, &x) in db.iter_mut().zip(col) {
            *d += x;
        }
    }
}

/// out <- f(out, a, b) elementwise (loop body).
#[inline(always)]
fn zip3_body(out: &mut [f32], a: &[f32], b: &[f32], f: impl Fn(f32, f32, f32) -> f32 + Copy) {
    for ((o, &x), &y) in out.iter_mut().zip(a).zip(b) {
        *o = f(*o, x, y);
    }
}

/// [`zip3_body`], vectorized.
#[inline(always)]
fn zip3(out: &mut [f32], a: &[f32], b: &[f32], f: impl Fn(f32, f32, f32) -> f32 + Copy) {
    vectorized(|| zip3_body(out, a, b, f))
}

/// out <- f(a, b, c) elementwise (loop body).
#[inline(always)]
fn map3_body(
    out: &mut [f32],
    a: &[f32],
    b: &[f32],
    c: &[f32],
    f: impl Fn(f32, f32, f32) -> f32 + Copy,
) {
    for (((o, &x), &y), &z) in out.iter_mut().zip(a).zip(b).zip(c) {
        *o = f(x, y, z);
    }
}

impl Discriminator {
    /// Builds and initializes the network for `cfg` (PyTorch default init, weight decays set on
    /// the tensors).
    pub fn new(cfg: &AmpConfig) -> Self {
        assert!(!cfg.hidden.is_empty(), "discriminator: no hidden layer");
        let mut params = ParamStore::new();
        let mut dims = vec![2 * cfg.state_dim];
        dims.extend_from_slice(&cfg.hidden);
        let trunk: Vec<Linear> = dims
            .windows(2)
            .enumerate()
            .map(|(k, d)| Linear::new(&mut params, &format!("trunk.{}", 2 * k), d[0], d[1]))
            .collect();
        let head = Linear::new(&mut params, "amp_linear", *dims.last().unwrap(), 1);
        let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
        for l in trunk.iter().chain([&head]) {
            l.init(&mut params, &mut rng);
        }
        params.set_weight_decay("trunk.", cfg.trunk_weight_decay);
        params.set_weight_decay("amp_linear.", cfg.head_weight_decay);
        Self {
            params,
            trunk,
            head,
            act: cfg.activation,
        }
    }

    /// Input features (2 x state_dim).
    pub fn input_dim(&self) -> usize {
        self.trunk[0].in_dim
    }

    /// The trunk layers.
    pub fn trunk(&self) -> &[Linear] {
        &self.trunk
    }

    /// The output layer.
    pub fn head(&self) -> &Linear {
        &self.head
    }

    /// Hidden activation.
    pub fn activation(&self) -> Activation {
        self.act
    }

    /// Forward multiply-adds per sample.
    pub fn macs_per_sample(&self) -> usize {
        self.trunk
            .iter()
            .chain([&self.head])
            .map(|l| l.in_dim * l.out_dim)
            .sum()
    }

    /// Buffers for tiles of up to `tile` samples.
    pub fn tape(&self, tile: usize) -> DiscTape {
        let widths: Vec<usize> = std::iter::once(self.input_dim())
            .chain(self.trunk.iter().map(|l| l.out_dim))
            .collect();
        let wmax = *widths.iter().max().unwrap();
        let nl = self.trunk.len();
        DiscTape {
            tile,
            batch: 0,
            right: widths.iter().map(|&w| vec![0.0; 2 * w * tile]).collect(),
            left: widths[1..]
                .iter()
                .map(|&w| vec![0.0; 2 * w * tile])
                .collect(),
            v: widths[1..nl].iter().map(|&w| vec![0.0; w * tile]).collect(),
            ubar: vec![0.0; wmax * tile],
            ubar_next: vec![0.0; wmax * tile],
            tmp: vec![0.0; wmax * tile],
            g: vec![0.0; widths[0] * tile],
            scores: vec![0.0; tile],
            dscores: vec![0.0; tile],
        }
    }

    /// Where the caller writes a tile's (normalized) inputs, `[input_dim x batch]`.
    pub fn input_mut<'a>(&self, tape: &'a mut DiscTape, batch: usize) -> &'a mut [f32] {
        assert!(
            batch <= tape.tile,
            "discriminator: tile of {batch} > tape's {}",
            tape.tile
        );
        tape.batch = batch;
        let n0 = self.input_dim();
        &mut tape.right[0][n0 * batch..2 * n0 * batch]
    }

    /// Scores of the last forward, `[batch]`.
    pub fn scores<'a>(&self, tape: &'a DiscTape) -> &'a [f32] {
        &tape.scores[..tape.batch]
    }

    /// Forward of the tile in `input_mut`: hidden outputs into the second halves of `right`,
    /// scores into `scores`.
    pub fn forward(&self, p: &[f32], tape: &mut DiscTape) {
        let b = tape.batch;
        for (l, layer) in self.trunk.iter().enumerate() {
            let (lo, hi) = tape.right.split_at_mut(l + 1);
            let x = cm(&lo[l][layer.in_dim * b..], layer.in_dim, b);
            layer.forward(p, x, &mut hi[0][layer.out_dim * b..], self.act);
        }
        let nl = self.trunk.len();
        let h = &tape.right[nl][self.head.in_dim * b..];
        self.head.forward(
            p,
            cm(h, self.head.in_dim, b),
            &mut tape.scores,
            Activation::Identity,
        );
    }

    /// Ordinary backward from `dscores` through head and trunk, starting from the
    /// pre-activation gradients already in the second halves of `left` (`seeded` = true: the
    /// penalty pass put its zbar there; false: they start at zero). Ends with the stacked
    /// weight-gradient GEMMs over `2b` (penalty) or `b` (LSGAN only) columns.
    fn backward_forward_graph(&self, p: &[f32], g: &mut [f32], tape: &mut DiscTape, seeded: bool) {
        with_derivatives!(self.act, d, _dd, {
            self.backward_forward_graph_with(p, g, tape, seeded, d)
        })
    }

    /// [`Discriminator::backward_forward_graph`] with f' given as a concrete closure.
    fn backward_forward_graph_with(
        &self,
        p: &[f32],
        g: &mut [f32],
        tape: &mut DiscTape,
        seeded: bool,
        df: impl Fn(f32) -> f32 + Copy,
    ) {
        let b = tape.batch;
        let nl = self.trunk.len();
        // Head: wbar += h dD, cbar += sum dD, zbar_{L-1} += f'(h) w dD.
        let top = self.trunk[nl - 1].out_dim;
        {
            let w = self.head.weight.of(p);
            let h = &tape.right[nl][top * b..2 * top * b];
            let dd = &tape.dscores[..b];
            let gw = self.head.weight.of_mut(g);
            for j in 0..b {
                for (gk, &hk) in gw.iter_mut().zip(&h[j * top..(j + 1) * top]) {
                    *gk += hk * dd[j];
                }
            }
            self.head.bias.of_mut(g)[0] += dd.iter().sum::<f32>();
            let zb = &mut tape.left[nl - 1][top * b..2 * top * b];
            for j in 0..b {
                let d = dd[j];
                let (zc, hc) = (&mut zb[j * top..(j + 1) * top], &h[j * top..(j + 1) * top]);
                if seeded {
                    zip3(zc, hc, w, |o, h, w| o + df(h) * w * d);
                } else {
                    zip3(zc, hc, w, |_, h, w| df(h) * w * d);
                }
            }
        }
        for l in (0..nl).rev() {
            let layer = &self.trunk[l];
            let (n_out, n_in) = (layer.out_dim, layer.in_dim);
            {
                let zb = &tape.left[l][n_out * b..2 * n_out * b];
                let db = layer.bias.of_mut(g);
                vectorized(|| rowsum_body(zb, db));
            }
            if l > 0 {
                gemm(
                    cm_mut(&mut tape.tmp, n_in, b),
                    false,
                    layer.w(p).transpose(),
                    cm(&tape.left[l][n_out * b..], n_out, b),
                );
                let h = &tape.right[l][n_in * b..2 * n_in * b];
                let (lo, _) = tape.left.split_at_mut(l);
                let zb = &mut lo[l - 1][n_in * b..2 * n_in * b];
                if seeded {
                    zip3(zb, h, &tape.tmp[..n_in * b], |o, h, t| o + df(h) * t);
                } else {
                    zip3(zb, h, &tape.tmp[..n_in * b], |_, h, t| df(h) * t);
                }
            }
        }
        for (l, layer) in self.trunk.iter().enumerate() {
            let (n_out, n_in) = (layer.out_dim, layer.in_dim);
            let dw = rm_mut(layer.weight.of_mut(g), n_out, n_in);
            if seeded {
                gemm(
                    dw,
                    true,
                    cm(&tape.left[l], n_out, 2 * b),
                    cm(&tape.right[l], n_in, 2 * b).transpose(),
                );
            } else {
                gemm(
                    dw,
                    true,
                    cm(&tape.left[l][n_out * b..], n_out, b),
                    cm(&tape.right[l][n_in * b..], n_in, b).transpose(),
                );
            }
        }
    }

    /// Gradient of the policy-sample LSGAN term `lsgan_scale * sum (D + 1)^2` for the tile in
    /// `input_mut` (forward included), accumulated into `g`.
    pub fn policy_tile_grad(
        &self,
        p: &[f32],
        g: &mut [f32],
        tape: &mut DiscTape,
        lsgan_scale: f32,
        sums: &mut DiscSums,
    ) {
        self.forward(p, tape);
        let b = tape.batch;
        for j in 0..b {
            let d = tape.scores[j];
            sums.policy_loss += ((d + 1.0) * (d + 1.0)) as f64;
            sums.policy_d += d as f64;
            tape.dscores[j] = lsgan_scale * 2.0 * (d + 1.0);
        }
        self.backward_forward_graph(p, g, tape, false);
    }

    /// Gradient of `lsgan_scale * sum (D - 1)^2 + gp_scale / 2 * sum ||grad_x D||^2` for the
    /// expert tile in `input_mut` (forward included), accumulated into `g`; the penalty part
    /// through the exact second-order pass of the module documentation.
    pub fn expert_tile_grad(
        &self,
        p: &[f32],
        g: &mut [f32],
        tape: &mut DiscTape,
        lsgan_scale: f32,
        gp_scale: f32,
        sums: &mut DiscSums,
    ) {
        with_derivatives!(self.act, d, dd, {
            self.expert_tile_grad_with(p, g, tape, lsgan_scale, gp_scale, sums, d, dd)
        })
    }

    /// [`Discriminator::expert_tile_grad`] with f' and f'' given as concrete closures.
    #[allow(clippy::too_many_arguments)]
    fn expert_tile_grad_with(
        &self,
        p: &[f32],
        g: &mut [f32],
        tape: &mut DiscTape,
        lsgan_scale: f32,
        gp_scale: f32,
        sums: &mut DiscSums,
        df: impl Fn(f32) -> f32 + Copy,
        ddf: impl Fn(f32) -> f32 + Copy,
    ) {
        self.forward(p, tape);
        let b = tape.batch;
        let nl = self.trunk.len();
        for j in 0..b {
            let d = tape.scores[j];
            sums.expert_loss += ((d - 1.0) * (d - 1.0)) as f64;
            sums.expert_d += d as f64;
            tape.dscores[j] = lsgan_scale * 2.0 * (d - 1.0);
        }
        // First-order input gradient: u_l into the first halves of `left`, v_l kept.
        let top = self.trunk[nl - 1].out_dim;
        let w = self.head.weight.of(p);
        {
            let h = &tape.right[nl][top * b..2 * top * b];
            let u = &mut tape.left[nl - 1][..top * b];
            for j in 0..b {
                zip3(
                    &mut u[j * top..(j + 1) * top],
                    &h[j * top..(j + 1) * top],
                    w,
                    |_, h, w| df(h) * w,
                );
            }
        }
        for l in (1..nl).rev() {
            let layer = &self.trunk[l];
            let (n_out, n_in) = (layer.out_dim, layer.in_dim);
            gemm(
                cm_mut(&mut tape.v[l - 1], n_in, b),
                false,
                layer.w(p).transpose(),
                cm(&tape.left[l][..n_out * b], n_out, b),
            );
            let h = &tape.right[l][n_in * b..2 * n_in * b];
            zip3(
                &mut tape.left[l - 1][..n_in * b],
                h,
                &tape.v[l - 1][..n_in * b],
                |_, h, v| df(h) * v,
            );
        }
        let l0 = &self.trunk[0];
        let n0 = l0.in_dim;
        gemm(
            cm_mut(&mut tape.g, n0, b),
            false,
            l0.w(p).transpose(),
            cm(&tape.left[0][..l0.out_dim * b], l0.out_dim, b),
        );
        let gsq: f64 = tape.g[..n0 * b]
            .iter()
            .map(|&x| (x as f64) * (x as f64))
            .sum();
        sums.grad_sq += gsq;
        // Second-order pass.
        for (dst, &src) in tape.right[0][..n0 * b].iter_mut().zip(&tape.g[..n0 * b]) {
            *dst = gp_scale * src;
        }
        gemm(
            cm_mut(&mut tape.ubar, l0.out_dim, b),
            false,
            l0.w(p),
            cm(&tape.right[0][..n0 * b], n0, b),
        );
        for l in 0..nl {
            let n = self.trunk[l].out_dim;
            let (vbar, h) = tape.right[l + 1].split_at_mut(n * b);
            let h = &h[..n * b];
            if l + 1 < nl {
                // vbar_l into the first half of right[l+1]; zbar_l into the second half of left[l].
                let ub = &tape.ubar[..n * b];
                zip3(vbar, h, ub, |_, h, u| df(h) * u);
                let v = &tape.v[l][..n * b];
                let zb = &mut tape.left[l][n * b..2 * n * b];
                vectorized(|| map3_body(zb, h, v, ub, |hv, vv, uv| ddf(hv) * vv * uv));
                let next = &self.trunk[l + 1];
                gemm(
                    cm_mut(&mut tape.ubar_next, next.out_dim, b),
                    false,
                    next.w(p),
                    cm(&tape.right[l + 1][..n * b], n, b),
                );
                std::mem::swap(&mut tape.ubar, &mut tape.ubar_next);
            } else {
                let ub = &tape.ubar[..n * b];
                let gw = self.head.weight.of_mut(g);
                for j in 0..b {
                    let r = j * n..(j + 1) * n;
                    zip3(gw, &h[r.clone()], &ub[r], |g, hv, uv| g + df(hv) * uv);
                }
                let zb = &mut tape.left[l][n * b..2 * n * b];
                for j in 0..b {
                    let r = j * n..(j + 1) * n;
                    vectorized(|| {
                        map3_body(
                            &mut zb[r.clone()],
                            &h[r.clone()],
                            &ub[r.clone()],
                            w,
                            |hv, uv, wk| ddf(hv) * wk * uv,
                        )
                    });
                }
            }
        }
        self.backward_forward_graph(p, g, tape, true);
    }

    /// Scores D for inputs `x` `[input_dim x b]` (already normalized), one tile.
    pub fn score_tile(&self, p: &[f32], x: MatRef<'_, f32>, tape: &mut DiscTape) {
        let b = x.ncols();
        let n0 = self.input_dim();
        let dst = self.input_mut(tape, b);
        for j in 0..b {
            for k in 0..n0 {
                dst[j * n0 + k] = x[(k, j)];
            }
        }
        self.forward(p, tape);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::gradcheck::{assert_grads_match, reference_activation};
    use crate::nn::init::uniform;

    /// f64 reference: D(x) and grad_x D by a scalar forward and a scalar first-order backward.
    fn reference(d: &Discriminator, p: &[f64], x: &[f64]) -> (f64, Vec<f64>) {
        let act = d.activation();
        let mut hs = vec![x.to_vec()];
        for l in d.trunk() {
            let prev = hs.last().unwrap();
            let (w, b) = (&p[l.weight.range()], &p[l.bias.range()]);
            let h: Vec<f64> = (0..l.out_dim)
                .map(|r| {
                    reference_activation(
                        act,
                        b[r] + (0..l.in_dim)
                            .map(|k| w[r * l.in_dim + k] * prev[k])
                            .sum::<f64>(),
                    )
                })
                .collect();
            hs.push(h);
        }
        let hw = &p[d.head().weight.range()];
        let top = hs.last().unwrap();
        let score =
            p[d.head().bias.range()][0] + top.iter().zip(hw).map(|(h, w)| h * w).sum::<f64>();
        // d f / dz from the output, in f64: ELU: y > 0 ? 1 : y + 1; tanh: 1 - y^2.
        let df = |y: f64| match act {
            Activation::Elu => {
                if y > 0.0 {
                    1.0
                } else {
                    y + 1.0
                }
            }
            Activation::Tanh => 1.0 - y * y,
            other => panic!("the f64 reference covers ELU and tanh, not {other:?}"),
        };
        let mut u: Vec<f64> = top.iter().zip(hw).map(|(&h, &w)| df(h) * w).collect();
        for (li, l) in d.trunk().iter().enumerate().rev() {
            let w = &p[l.weight.range()];
            let v: Vec<f64> = (0..l.in_dim)
                .map(|k| (0..l.out_dim).map(|r| w[r * l.in_dim + k] * u[r]).sum())
                .collect();
            u = if li == 0 {
                v
            } else {
                v.iter().zip(&hs[li]).map(|(&v, &h)| df(h) * v).collect()
            };
        }
        (score, u)
    }

    // Gradient check of the LSGAN + exact gradient-penalty loss. Reference: `reference` (scalar
    // f64 forward and input gradient, itself checked against finite differences in x), the loss
    // c (sum_e (D-1)^2 + sum_p (D+1)^2) + gp/2 sum_e ||grad_x D||^2, and central differences over
    // every weight. Two and three hidden layers, ELU and tanh.
    #[test]
    fn lsgan_and_gradient_penalty_match_finite_differences() {
        for (hidden, act) in [
            (vec![6, 5], Activation::Elu),
            (vec![5, 4, 3], Activation::Tanh),
        ] {
            let cfg = AmpConfig {
                state_dim: 2,
                hidden,
                activation: act,
                seed: 5,
                ..Default::default()
            };
            let disc = Discriminator::new(&cfg);
            let n0 = disc.input_dim();
            let (be, bp) = (4, 3);
            let mut rng = ChaCha8Rng::seed_from_u64(8);
            let mut xe = vec![0f32; n0 * be];
            let mut xp = vec![0f32; n0 * bp];
            uniform(&mut rng, &mut xe, 1.5);
            uniform(&mut rng, &mut xp, 1.5);
            let (c, gp) = (0.7f32, 3.0f32);
            let p = disc.params.values();
            let mut g = disc.params.zeros_like();
            let mut tape = disc.tape(8);
            let mut sums = DiscSums::default();
            disc.input_mut(&mut tape, be).copy_from_slice(&xe);
            disc.expert_tile_grad(p, &mut g, &mut tape, c, gp, &mut sums);
            disc.input_mut(&mut tape, bp).copy_from_slice(&xp);
            disc.policy_tile_grad(p, &mut g, &mut tape, c, &mut sums);

            let p64: Vec<f64> = p.iter().map(|&v| v as f64).collect();
            let xe64: Vec<f64> = xe.iter().map(|&v| v as f64).collect();
            let xp64: Vec<f64> = xp.iter().map(|&v| v as f64).collect();
            // The reference input gradient agrees with finite differences of the reference D.
            let (_, gx) = reference(&disc, &p64, &xe64[..n0]);
            for k in 0..n0 {
                let mut a = xe64[..n0].to_vec();
                a[k] += 1e-6;
                let mut m = xe64[..n0].to_vec();
                m[k] -= 1e-6;
                let fd = (reference(&disc, &p64, &a).0 - reference(&disc, &p64, &m).0) / 2e-6;
                assert!((fd - gx[k]).abs() < 1e-6);
            }
            let loss = |q: &[f64]| -> f64 {
                let mut l = 0.0;
                for j in 0..be {
                    let (d, gx) = reference(&disc, q, &xe64[j * n0..(j + 1) * n0]);
                    l += c as f64 * (d - 1.0).powi(2)
                        + gp as f64 / 2.0 * gx.iter().map(|v| v * v).sum::<f64>();
                }
                for j in 0..bp {
                    let (d, _) = reference(&disc, q, &xp64[j * n0..(j + 1) * n0]);
                    l += c as f64 * (d + 1.0).powi(2);
                }
                l
            };
            assert_grads_match(
                "discriminator lsgan + gradient penalty",
                &g,
                &p64,
                loss,
                None,
            );
            let gsq: f64 = (0..be)
                .map(|j| {
                    reference(&disc, &p64, &xe64[j * n0..(j + 1) * n0])
                        .1
                        .iter()
                        .map(|v| v * v)
                        .sum::<f64>()
                })
                .sum();
            assert!((sums.grad_sq - gsq).abs() < 1e-4 * (1.0 + gsq));
        }
    }
}
