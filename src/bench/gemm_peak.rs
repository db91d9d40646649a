//! faer's GEMM rate on this machine: the peak the learner bench's achieved GFLOP/s is read
//! against.

use std::time::Instant;

use faer::{Mat, Par};

use crate::nn::gemm::gemm_par;

/// faer's f32 GEMM rate on a large square product, best of 6, on the current rayon pool.
pub fn gemm_peak_gflops(threads: usize) -> f64 {
    let n = 1536;
    let a = Mat::<f32>::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f32 * 0.01);
    let b = Mat::<f32>::from_fn(n, n, |i, j| ((i * 5 + j) % 13) as f32 * 0.01);
    let mut c = Mat::<f32>::zeros(n, n);
    let par = if threads == 1 {
        Par::Seq
    } else {
        Par::rayon(threads)
    };
    let mut best = f64::MAX;
    for _ in 0..6 {
        let t = Instant::now();
        gemm_par(c.as_mut(), false, a.as_ref(), b.as_ref(), par);
        best = best.min(t.elapsed().as_secs_f64());
    }
    2.0 * (n * n * n) as f64 / best / 1e9
}
