//! Velocity commands: sampled per env, resampled on a timer, heading mode.

use rand_chacha::ChaCha8Rng;

use super::CommandConfig;
use super::randomization::draw as uniform;

/// One env's command: desired base velocity in its yaw frame and yaw rate.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Command {
    /// vx, vy (m/s, yaw frame), yaw rate (rad/s).
    pub velocity: [f64; 3],
    /// Heading target (heading mode), rad.
    pub heading: f64,
}

impl Command {
    /// Draws a new command from the configured ranges; xy commands shorter than
    /// `zero_below` become zero so standing still is trained too.
    pub fn sample(cfg: &CommandConfig, rng: &mut ChaCha8Rng) -> Command {
        let vx = uniform(rng, cfg.lin_vel_x);
        let vy = uniform(rng, cfg.lin_vel_y);
        let wz = uniform(rng, cfg.ang_vel_yaw);
        let heading = uniform(rng, cfg.heading);
        let small = (vx * vx + vy * vy).sqrt() < cfg.zero_below;
        Command {
            velocity: if small { [0.0, 0.0, wz] } else { [vx, vy, wz] },
            heading,
        }
    }

    /// Heading mode: yaw rate = clip(0.5 * wrapped heading error, -1, 1).
    pub fn track_heading(&mut self, yaw: f64) {
        let error = wrap_angle(self.heading - yaw);
        self.velocity[2] = (0.5 * error).clamp(-1.0, 1.0);
    }
}

/// Wraps an angle to (-pi, pi].
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI { w + TAU } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn samples_stay_in_range_and_small_ones_are_zeroed() {
        let cfg = CommandConfig::default();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut zeroed = 0;
        for _ in 0..10_000 {
            let c = Command::sample(&cfg, &mut rng);
            let [vx, vy, wz] = c.velocity;
            assert!((-1.0..=1.0).contains(&vx) && (-1.0..=1.0).contains(&vy));
            assert!((-1.0..=1.0).contains(&wz));
            let norm = (vx * vx + vy * vy).sqrt();
            assert!(norm == 0.0 || norm >= cfg.zero_below);
            zeroed += (norm == 0.0) as usize;
        }
        // P(|v| < 0.2) for v uniform on [-1,1]^2 is pi 0.2^2 / 4 = 3.1%.
        assert!((200..450).contains(&zeroed), "{zeroed}");
    }

    #[test]
    fn heading_mode_turns_toward_the_target_the_short_way() {
        let mut c = Command {
            velocity: [0.5, 0.0, 0.0],
            heading: 3.0,
        };
        c.track_heading(-3.0);
        // The error 6 rad wraps to 6 - 2 pi = -0.283 rad: turn right, slowly.
        assert!((c.velocity[2] - 0.5 * (6.0 - std::f64::consts::TAU)).abs() < 1e-12);
        c.heading = 2.0;
        c.track_heading(0.0);
        assert_eq!(c.velocity[2], 1.0);
    }
}
