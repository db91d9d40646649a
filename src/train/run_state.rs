//! Where a run stands between iterations.

use std::time::Instant;

/// The counters a run carries from one iteration to the next.
#[derive(Debug, Clone)]
pub struct RunState {
    /// Iterations completed in total (including those before a resume).
    pub iteration: usize,
    /// Policy steps collected in this invocation.
    pub policy_steps: u64,
    /// Mean episode reward and length over the last iteration's finished episodes.
    pub last_mean_reward: f64,
    pub last_mean_episode_length: f64,
    /// Mean curriculum level after the last iteration (`None` on flat ground).
    pub last_mean_level: Option<f64>,
    /// Stopped early by the stop flag.
    pub interrupted: bool,
    pub started: Instant,
}

impl RunState {
    pub fn new(start_iteration: usize) -> Self {
        RunState {
            iteration: start_iteration,
            policy_steps: 0,
            last_mean_reward: f64::NAN,
            last_mean_episode_length: f64::NAN,
            last_mean_level: None,
            interrupted: false,
            started: Instant::now(),
        }
    }
}
