//! The style reward of the paper (and AMP's LSGAN form): r = max(0, 1 - 0.25 (d - 1)^2),
//! d = D(s_t, s_t+1). It is 1 for d = 1 (expert-like), 0 for d <= -1 (policy-like).

/// Style reward of one discriminator score.
#[inline]
pub fn style_reward(d: f32) -> f32 {
    (1.0 - 0.25 * (d - 1.0) * (d - 1.0)).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reward_shape() {
        assert_eq!(style_reward(1.0), 1.0);
        assert_eq!(style_reward(-1.0), 0.0);
        assert_eq!(style_reward(-3.0), 0.0);
        assert!((style_reward(0.0) - 0.75).abs() < 1e-7);
        assert!((style_reward(2.0) - 0.75).abs() < 1e-7);
    }
}
