//! Global gradient-norm clipping (`torch.nn.utils.clip_grad_norm_`): if ||g||_2 > max_norm,
//! g <- g * max_norm / (||g||_2 + 1e-6).

use super::fastmath::vectorized;

/// Sum of squares with 16 independent f32 accumulators (vectorizes), finished in f64.
pub fn sum_of_squares(g: &[f32]) -> f64 {
    let mut acc = [0f32; 16];
    let chunks = g.chunks_exact(16);
    let tail: f64 = chunks
        .remainder()
        .iter()
        .map(|&x| (x as f64) * (x as f64))
        .sum();
    vectorized(
        #[inline(always)]
        || {
            for c in chunks {
                for (a, &x) in acc.iter_mut().zip(c) {
                    *a += x * x;
                }
            }
        },
    );
    acc.iter().map(|&a| a as f64).sum::<f64>() + tail
}

/// Clips `grads` in place to global norm `max_norm`; returns the norm before clipping.
pub fn clip_grad_norm(grads: &mut [f32], max_norm: f32) -> f32 {
    let norm = sum_of_squares(grads).sqrt() as f32;
    let coef = max_norm / (norm + 1e-6);
    if coef < 1.0 {
        vectorized(|| {
            for g in grads.iter_mut() {
                *g *= coef;
            }
        });
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clips_to_max_norm() {
        let mut g: Vec<f32> = (0..37).map(|i| i as f32 * 0.1 - 1.0).collect();
        let n0 = g.iter().map(|x| (x * x) as f64).sum::<f64>().sqrt();
        let n = clip_grad_norm(&mut g, 1.0);
        assert!((n as f64 - n0).abs() < 1e-5);
        let n1 = g.iter().map(|x| (x * x) as f64).sum::<f64>().sqrt();
        assert!((n1 - 1.0).abs() < 1e-5);
        let mut small = vec![0.1f32, 0.1];
        clip_grad_norm(&mut small, 1.0);
        assert_eq!(small, vec![0.1, 0.1]);
    }
}
