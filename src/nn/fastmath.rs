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

use faer::traits::pulp::{Arch, Simd, WithSimd};

/// Runs `f` compiled for the widest instruction set the CPU supports.
///
/// Pattern: `f` is a tiny closure that calls one `#[inline(always)] fn` holding the loop,
/// e.g. `vectorized(|| scale_body(xs, c))`. The closure is then inlined into pulp's
/// target-feature function and the `inline(always)` body with it, so the loop is compiled with
/// AVX2 and vectorizes; a closure with a large body of its own may stay out of line and run
/// scalar.
#[inline(always)]
pub fn vectorized<R>(f: impl FnOnce() -> R) -> R {
    Arch::new().dispatch(f)
}

/// A loop to run under [`run_kernel`]: implement `run` with `#[inline(always)]`.
///
/// For loops whose body is large (the LSTM cell), a struct implementing this trait is the
/// reliable way to get SIMD code: every call between pulp's target-feature function and the
/// loop is `inline(always)`, whereas a closure may be compiled out of line, without the target
/// features, and run scalar.
pub trait Kernel {
    /// What the loop returns.
    type Output;
    /// The loop.
    fn run(self) -> Self::Output;
}

struct KernelOp<K>(K);

impl<K: Kernel> WithSimd for KernelOp<K> {
    type Output = K::Output;

    #[inline(always)]
    fn with_simd<S: Simd>(self, _simd: S) -> K::Output {
        self.0.run()
    }
}

/// Runs `kernel` compiled for the widest instruction set the CPU supports.
#[inline(always)]
pub fn run_kernel<K: Kernel>(kernel: K) -> K::Output {
    Arch::new().dispatch(KernelOp(kernel))
}

/// A loop written with explicit SIMD values (`S::f32s`) to run under [`run_simd_kernel`];
/// implement `run` with `#[inline(always)]`. Used where autovectorization is not reliable
/// (the LSTM cell: a dozen streams per loop).
pub trait SimdKernel {
    /// What the loop returns.
    type Output;
    /// The loop, given the instruction set's token.
    fn run<S: Simd>(self, simd: S) -> Self::Output;
}

struct SimdKernelOp<K>(K);

impl<K: SimdKernel> WithSimd for SimdKernelOp<K> {
    type Output = K::Output;

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) -> K::Output {
        self.0.run(simd)
    }
}

/// Runs `kernel` with the widest SIMD type the CPU supports.
#[inline(always)]
pub fn run_simd_kernel<K: SimdKernel>(kernel: K) -> K::Output {
    Arch::new().dispatch(SimdKernelOp(kernel))
}

/// [`exp`] on a SIMD vector: the same operations in the same order, so the results are
/// bitwise equal to the scalar function's.
#[inline(always)]
pub fn exp_s<S: Simd>(s: S, x: S::f32s) -> S::f32s {
    const MAGIC: f32 = 12_582_912.0;
    let x = s.max_f32s(s.min_f32s(x, s.splat_f32s(88.0)), s.splat_f32s(-87.0));
    let t = s.add_f32s(
        s.mul_f32s(x, s.splat_f32s(std::f32::consts::LOG2_E)),
        s.splat_f32s(MAGIC),
    );
    let n = s.sub_f32s(t, s.splat_f32s(MAGIC));
    let g = s.sub_f32s(
        s.sub_f32s(x, s.mul_f32s(n, s.splat_f32s(0.693_145_75))),
        s.mul_f32s(n, s.splat_f32s(1.428_606_8e-6)),
    );
    let c = |v: f32| s.splat_f32s(v);
    let mut p = s.add_f32s(c(1.0 / 120.0), s.mul_f32s(g, c(1.0 / 720.0)));
    p = s.add_f32s(c(1.0 / 24.0), s.mul_f32s(g, p));
    p = s.add_f32s(c(1.0 / 6.0), s.mul_f32s(g, p));
    p = s.add_f32s(c(0.5), s.mul_f32s(g, p));
    p = s.add_f32s(c(1.0), s.mul_f32s(g, p));
    p = s.add_f32s(c(1.0), s.mul_f32s(g, p));
    let bits = s.transmute_u32s_f32s(t);
    let bits = s.add_u32s(
        s.sub_u32s(bits, s.splat_u32s(0x4B40_0000)),
        s.splat_u32s(127),
    );
    let bits = s.wrapping_dyn_shl_u32s(bits, s.splat_u32s(23));
    s.mul_f32s(p, s.transmute_f32s_u32s(bits))
}

/// [`sigmoid`] on a SIMD vector (bitwise equal to the scalar function).
#[inline(always)]
pub fn sigmoid_s<S: Simd>(s: S, x: S::f32s) -> S::f32s {
    let one = s.splat_f32s(1.0);
    s.div_f32s(
        one,
        s.add_f32s(one, exp_s(s, s.sub_f32s(s.splat_f32s(0.0), x))),
    )
}

/// [`tanh`] on a SIMD vector (bitwise equal to the scalar function).
#[inline(always)]
pub fn tanh_s<S: Simd>(s: S, x: S::f32s) -> S::f32s {
    let x = s.max_f32s(s.min_f32s(x, s.splat_f32s(15.0)), s.splat_f32s(-15.0));
    let one = s.splat_f32s(1.0);
    let e = exp_s(s, s.mul_f32s(s.splat_f32s(2.0), x));
    s.sub_f32s(one, s.div_f32s(s.splat_f32s(2.0), s.add_f32s(e, one)))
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
    let mut p = 1.0 / 120.0 + g * (1.0 / 720.0);
    p = 1.0 / 24.0 + g * p;
    p = 1.0 / 6.0 + g * p;
    p = 0.5 + g * p;
    p = 1.0 + g * p;
    p = 1.0 + g * p;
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
    1.0 / (1.0 + exp(0.0 - x))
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

    struct Probe<'a>(&'a [f32], &'a mut [f32]);
    impl SimdKernel for Probe<'_> {
        type Output = ();
        #[inline(always)]
        fn run<S: Simd>(self, s: S) {
            let (xs, _) = S::as_simd_f32s(self.0);
            let (out, _) = S::as_mut_simd_f32s(self.1);
            for (o, &x) in out.iter_mut().zip(xs) {
                *o = s.add_f32s(s.add_f32s(exp_s(s, x), tanh_s(s, x)), sigmoid_s(s, x));
            }
        }
    }

    #[test]
    fn simd_functions_equal_scalar_bitwise() {
        let xs: Vec<f32> = (0..1024).map(|i| (i as f32 - 512.0) * 0.173).collect();
        let mut v = vec![f32::NAN; xs.len()];
        run_simd_kernel(Probe(&xs, &mut v));
        let lanes = v.iter().take_while(|x| !x.is_nan()).count();
        assert!(lanes >= 512, "the SIMD part covers {lanes} of 1024");
        for (o, &x) in v.iter().zip(&xs).take(lanes) {
            assert_eq!(
                o.to_bits(),
                (exp(x) + tanh(x) + sigmoid(x)).to_bits(),
                "x = {x}"
            );
        }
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
