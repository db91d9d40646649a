//! Parameter initialization, PyTorch's defaults, from a seeded ChaCha8 generator.
//!
//! - `torch.nn.Linear`: weight `kaiming_uniform_(a = sqrt(5))`, i.e. U(-1/sqrt(in), 1/sqrt(in)),
//!   bias U(-1/sqrt(in), 1/sqrt(in)).
//! - `torch.nn.LSTM`: every weight and bias U(-1/sqrt(hidden), 1/sqrt(hidden)).

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Fills `values` with U(-bound, bound).
pub fn uniform(rng: &mut ChaCha8Rng, values: &mut [f32], bound: f32) {
    for v in values {
        *v = rng.random_range(-bound..bound);
    }
}

/// One standard-normal sample (Box-Muller).
pub fn standard_normal(rng: &mut ChaCha8Rng) -> f32 {
    let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]
    let u2: f64 = rng.random::<f64>();
    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()) as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn normal_moments() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let n = 200_000;
        let xs: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng) as f64).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n as f64;
        assert!(
            mean.abs() < 0.01 && (var - 1.0).abs() < 0.02,
            "{mean} {var}"
        );
    }

    #[test]
    fn uniform_bounds() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut v = vec![0f32; 1000];
        uniform(&mut rng, &mut v, 0.25);
        assert!(v.iter().all(|x| x.abs() <= 0.25));
        assert!(v.iter().any(|&x| x > 0.2) && v.iter().any(|&x| x < -0.2));
    }
}
