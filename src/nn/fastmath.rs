//! Branch-free `exp`, `tanh` and `sigmoid` for f32 that the compiler can vectorize, and
//! [`vectorized`], which runs a closure compiled for the best instruction set of the running CPU
//! (AVX2+FMA on x86-64 where present, through `pulp`).
//!
//! Every elementwise pass of the learner (bias + activation, activation derivatives, LSTM gates,
//! Adam) runs inside [`vectorized`] with these functions inlined, so it becomes 8-lane SIMD
//! instead of a call to libm per element. The functions use only IEEE add/mul (no fused
//! multiply-add), so scalar and vector code produce bitwise-identical results.
//!
//! Accuracy: `exp` has a relative error below 3e-7 (about 2 ulp) on [-87, 88]; outside it the
//! argument is clamped (exp(-87) ~ 1.6e-38, the smallest normal f32 is 1.2e-38).

use faer::traits::pulp::Arch;

/// Runs `f` compiled for the widest instruction set the CPU supports. `f` must be small and
/// `#[inline(always)]`-friendly (a loop over slices): its body is inlined into a function with
/// the target features enabled, which is what lets the loop vectorize.
#[inline(always)]
pub fn vectorized<R>(f: impl FnOnce() -> R) -> R {
    Arch::new().dispatch(f)
}

/// e^x, branch-free (Cody-Waite range reduction, degree-6 Taylor polynomial on |g| <= ln2/2).
#[inline(always)]
pub fn exp(x: f32) -> f32 {
    // 1.5 * 2^23: adding it rounds to the nearest integer and leaves that integer in the low
    // mantissa bits.
    const MAGIC: f32 = 12_582_912.0;
    const LN2_HI: f32 = 0.693_145_75;
    const LN2_LO: f32 = 1.428_606_8e-6;
    let x = x.clamp(-87.0, 88.0);
    let t = x * std::f32::consts::LOG2_E + MAGIC;
    let n = t - MAGIC;
    let g = x - n * LN2_HI - n * LN2_LO;
    let p = 1.0
        + g * (1.0
            + g * (0.5
                + g * (1.0 / 6.0 + g * (1.0 / 24.0 + g * (1.0 / 120.0 + g * (1.0 / 720.0))))));
    // 2^n built from its bits: the integer n sits in the low bits of `t`.
    let bits = t.to_bits().wrapping_sub(0x4B40_0000).wrapping_add(127) << 23;
    p * f32::from_bits(bits)
}

/// tanh(x) = 1 - 2 / (e^{2x} + 1), branch-free; absolute error below 4e-7.
#[inline(always)]
pub fn tanh(x: f32) -> f32 {
    let x = x.clamp(-15.0, 15.0);
    1.0 - 2.0 / (exp(2.0 * x) + 1.0)
}

/// The logistic function 1 / (1 + e^{-x}), branch-free.
#[inline(always)]
pub fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + exp(-x))
}

#[cfg(test)]
mod tests {
    use super::*;

    // Reference: Rust's std f64 functions (correctly rounded to within an ulp of f64).
    #[test]
    fn exp_tanh_sigmoid_match_std_f64() {
        let mut max_exp = 0f64;
        let mut max_tanh = 0f64;
        let mut max_sig = 0f64;
        for i in 0..=40_000 {
            let x = ((-86.0 + i as f64 * (174.0 / 40_000.0)) as f32) as f64;
            let e = x.exp();
            max_exp = max_exp.max(((exp(x as f32) as f64) - e).abs() / e);
            let xs = (x / 8.0) as f32;
            max_tanh = max_tanh.max((tanh(xs) as f64 - (xs as f64).tanh()).abs());
            let s = 1.0 / (1.0 + (-(xs as f64)).exp());
            max_sig = max_sig.max((sigmoid(xs) as f64 - s).abs());
        }
        assert!(max_exp < 3e-7, "exp rel err {max_exp}");
        assert!(max_tanh < 4e-7, "tanh abs err {max_tanh}");
        assert!(max_sig < 2e-7, "sigmoid abs err {max_sig}");
        assert_eq!(exp(-1000.0), exp(-87.0));
        assert!(exp(1000.0).is_finite());
        assert_eq!(tanh(100.0), 1.0);
    }

    #[test]
    fn vectorized_equals_scalar_bitwise() {
        let xs: Vec<f32> = (0..1000).map(|i| (i as f32 - 500.0) * 0.037).collect();
        let mut v = vec![0f32; xs.len()];
        vectorized(|| {
            for (o, &x) in v.iter_mut().zip(&xs) {
                *o = exp(x) + tanh(x) + sigmoid(x);
            }
        });
        for (o, &x) in v.iter().zip(&xs) {
            assert_eq!(o.to_bits(), (exp(x) + tanh(x) + sigmoid(x)).to_bits());
        }
    }
}
