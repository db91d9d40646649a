//! Running mean / variance normalizer (AMP's state normalizer, rsl_rl's empirical observation
//! normalization): y = clip((x - mean) / sqrt(var + eps), -clip, clip), with mean and var
//! merged batch by batch (Chan et al.'s parallel update) in f64.

use serde::{Deserialize, Serialize};

/// Running statistics of `dim` features.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Normalizer {
    /// Per-feature running mean.
    pub mean: Vec<f64>,
    /// Per-feature running (population) variance.
    pub var: Vec<f64>,
    /// Samples seen.
    pub count: f64,
    /// Added to the variance before the square root.
    pub eps: f64,
    /// Normalized values are clipped to [-clip, clip].
    pub clip: f32,
}

impl Normalizer {
    /// Identity statistics (mean 0, var 1, no samples seen).
    pub fn new(dim: usize, eps: f64, clip: f32) -> Self {
        Self {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 0.0,
            eps,
            clip,
        }
    }

    /// Feature count.
    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Merges a batch `[n x dim]` (row-major, one sample per row) into the statistics.
    pub fn update(&mut self, batch: &[f32]) {
        let d = self.dim();
        assert!(
            d > 0 && batch.len().is_multiple_of(d),
            "normalizer: batch of {} values is not [n x {d}]",
            batch.len()
        );
        let n = (batch.len() / d) as f64;
        if n == 0.0 {
            return;
        }
        let mut bm = vec![0f64; d];
        for row in batch.chunks_exact(d) {
            for (m, &x) in bm.iter_mut().zip(row) {
                *m += x as f64;
            }
        }
        bm.iter_mut().for_each(|m| *m /= n);
        let mut bv = vec![0f64; d];
        for row in batch.chunks_exact(d) {
            for ((v, &x), &m) in bv.iter_mut().zip(row).zip(&bm) {
                *v += (x as f64 - m).powi(2);
            }
        }
        bv.iter_mut().for_each(|v| *v /= n);
        let total = self.count + n;
        for k in 0..d {
            let delta = bm[k] - self.mean[k];
            let m2 = self.var[k] * self.count + bv[k] * n + delta * delta * self.count * n / total;
            self.mean[k] += delta * n / total;
            self.var[k] = m2 / total;
        }
        self.count = total;
    }

    /// Normalizes `[n x dim]` in place.
    pub fn normalize(&self, x: &mut [f32]) {
        let d = self.dim();
        assert!(
            x.len().is_multiple_of(d),
            "normalizer: {} values are not [n x {d}]",
            x.len()
        );
        let mean: Vec<f32> = self.mean.iter().map(|&m| m as f32).collect();
        let inv: Vec<f32> = self
            .var
            .iter()
            .map(|&v| (1.0 / (v + self.eps).sqrt()) as f32)
            .collect();
        let c = self.clip;
        for row in x.chunks_exact_mut(d) {
            for ((v, &m), &s) in row.iter_mut().zip(&mean).zip(&inv) {
                *v = ((*v - m) * s).clamp(-c, c);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batched_updates_equal_one_pass_statistics() {
        let data: Vec<f32> = (0..300)
            .map(|i| ((i * 37) % 101) as f32 * 0.1 + (i % 3) as f32)
            .collect();
        let mut n = Normalizer::new(3, 1e-8, 10.0);
        n.update(&data[..90]);
        n.update(&data[90..]);
        for k in 0..3 {
            let col: Vec<f64> = data.iter().skip(k).step_by(3).map(|&x| x as f64).collect();
            let m = col.iter().sum::<f64>() / col.len() as f64;
            let v = col.iter().map(|x| (x - m).powi(2)).sum::<f64>() / col.len() as f64;
            assert!((n.mean[k] - m).abs() < 1e-9 && (n.var[k] - v).abs() < 1e-9);
        }
        let mut x = data.clone();
        n.normalize(&mut x);
        let m0: f32 = x.iter().step_by(3).sum::<f32>() / 100.0;
        assert!(m0.abs() < 1e-4);
        let mut far = vec![1e6f32, 0.0, 0.0];
        n.normalize(&mut far);
        assert_eq!(far[0], 10.0);
    }
}
