//! Observation latency during distillation: the student acts on an observation some policy
//! steps old while the teacher labels the current one, so the deployed student learns to act
//! through the delay a real robot's sensing and bus add (docs/learning.md, "Observation
//! delay"). `eval sim2sim`'s latency setting delays the same way: at an episode's start the
//! first observation stands in for the ones before it.

use std::collections::VecDeque;
use std::ops::Range;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Per-env observation delays, redrawn every iteration, and the recent observations they
/// read from.
#[derive(Debug)]
pub struct ObservationDelay {
    max_steps: usize,
    obs_dim: usize,
    /// This iteration's delay of each local env, 0 ..= `max_steps`.
    delays: Vec<usize>,
    /// Steps since each local env's episode started, capped at `max_steps`.
    since_reset: Vec<usize>,
    /// The last observations of every local env, newest first, at most `max_steps + 1`.
    recent: VecDeque<Vec<f32>>,
}

impl ObservationDelay {
    /// `envs` local envs of `obs_dim` observations, delays up to `max_steps` (0: none).
    pub fn new(max_steps: usize, envs: usize, obs_dim: usize) -> Self {
        ObservationDelay {
            max_steps,
            obs_dim,
            delays: vec![0; envs],
            since_reset: vec![0; envs],
            recent: VecDeque::with_capacity(max_steps + 1),
        }
    }

    pub fn is_off(&self) -> bool {
        self.max_steps == 0
    }

    /// This iteration's delays: uniform in 0 ..= `max_steps` for each of the run's `total`
    /// envs from a stream of (`seed`, `iteration`) alone, so every rank and thread count draws
    /// the same; this rank keeps those of its envs `own`.
    pub fn draw(&mut self, seed: u64, iteration: usize, total: usize, own: Range<usize>) {
        if self.is_off() {
            return;
        }
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(0x0b5d_e1a7 ^ iteration as u64);
        let all: Vec<usize> = (0..total)
            .map(|_| rng.random_range(0..=self.max_steps as u32) as usize)
            .collect();
        self.delays.copy_from_slice(&all[own]);
    }

    /// Stores the current observations `obs` (`[envs, obs_dim]`) and writes into `seen` what
    /// each env's student observes this step: its observation `delay` steps ago, or its
    /// episode's first when the episode is younger than that.
    pub fn view(&mut self, obs: &[f32], seen: &mut [f32]) {
        if self.recent.len() > self.max_steps {
            let mut oldest = self.recent.pop_back().expect("holds max_steps + 1 rows");
            oldest.copy_from_slice(obs);
            self.recent.push_front(oldest);
        } else {
            self.recent.push_front(obs.to_vec());
        }
        let d = self.obs_dim;
        for (e, row) in seen.chunks_exact_mut(d).enumerate() {
            let back = self.delays[e]
                .min(self.since_reset[e])
                .min(self.recent.len() - 1);
            row.copy_from_slice(&self.recent[back][e * d..(e + 1) * d]);
        }
    }

    /// After the env step: an env that was reset starts its count again.
    pub fn after_step(&mut self, dones: &[bool]) {
        for (count, &done) in self.since_reset.iter_mut().zip(dones) {
            *count = if done {
                0
            } else {
                (*count + 1).min(self.max_steps)
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two envs of one observation each; env e's observation at step t is 10 e + t.
    fn obs(t: usize) -> Vec<f32> {
        vec![t as f32, 10.0 + t as f32]
    }

    #[test]
    fn each_env_sees_its_own_delay_and_an_episode_never_sees_the_one_before() {
        let mut delay = ObservationDelay::new(2, 2, 1);
        delay.delays = vec![0, 2];
        let mut seen = vec![0.0; 2];
        let mut log = Vec::new();
        for t in 0..5 {
            delay.view(&obs(t), &mut seen);
            log.push(seen.clone());
            // Env 1's episode ends after step 2: its step-3 observation starts a new one.
            delay.after_step(&[false, t == 2]);
        }
        // Env 0: no delay. Env 1: two steps, its episode's first observation standing in
        // while the episode is younger than that, at the start and after the reset.
        assert_eq!(
            log,
            [
                [0.0, 10.0],
                [1.0, 10.0],
                [2.0, 10.0],
                [3.0, 13.0],
                [4.0, 13.0]
            ]
        );
    }

    #[test]
    fn draws_are_the_runs_and_off_changes_nothing() {
        let mut whole = ObservationDelay::new(1, 8, 1);
        whole.draw(3, 7, 8, 0..8);
        let mut part = ObservationDelay::new(1, 3, 1);
        part.draw(3, 7, 8, 5..8);
        assert_eq!(part.delays, whole.delays[5..8]);
        assert!(whole.delays.contains(&0) && whole.delays.contains(&1));
        let mut off = ObservationDelay::new(0, 2, 1);
        off.draw(3, 7, 2, 0..2);
        let mut seen = vec![0.0; 2];
        for t in 0..3 {
            off.view(&obs(t), &mut seen);
            assert_eq!(seen, obs(t));
            off.after_step(&[false, false]);
        }
    }
}
