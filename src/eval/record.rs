//! Recording the experience dataset: a stage-1 policy driven through the paper's command
//! sequence on flat ground, its AMP states kept.

use super::{EvalError, Policy};
use crate::env::VecEnv;
use crate::log::{CommandSegment, Experience, ExperienceFrame, ExperienceMeta};

use super::drive::Driver;

/// The paper's experience sequence (forward, backward, side steps left and right, turns left
/// and right), 9.6 s at 50 Hz = 480 policy steps: (name, [vx m/s, vy m/s, yaw rate rad/s],
/// steps). Forward walking, the gait stage 2 uses most, gets 2.4 s; every other segment
/// 1.44 s. Speeds match `eval gait`'s command set.
pub const EXPERIENCE_SEQUENCE: [(&str, [f64; 3], usize); 6] = [
    ("forward", [0.5, 0.0, 0.0], 120),
    ("backward", [-0.3, 0.0, 0.0], 72),
    ("side_left", [0.0, 0.3, 0.0], 72),
    ("side_right", [0.0, -0.3, 0.0], 72),
    ("turn_left", [0.0, 0.0, 0.5], 72),
    ("turn_right", [0.0, 0.0, -0.5], 72),
];

/// How to record.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordConfig {
    /// The command sequence.
    pub sequence: Vec<CommandSegment>,
    /// Steps driven under the first command before recording starts, so the gait is past
    /// its start-up transient (not recorded).
    pub warmup_steps: usize,
    /// Where the actions come from, for the metadata (a checkpoint path, ...).
    pub policy_name: String,
}

impl Default for RecordConfig {
    fn default() -> Self {
        RecordConfig {
            sequence: EXPERIENCE_SEQUENCE
                .iter()
                .map(|&(name, velocity, steps)| CommandSegment {
                    name: name.into(),
                    velocity,
                    steps,
                })
                .collect(),
            warmup_steps: 50,
            policy_name: "unknown".into(),
        }
    }
}

/// Drives env 0 (build it with [`super::evaluation_config`]: one env, flat ground, no
/// randomization, no heading mode) through `cfg.sequence` and returns one frame per step:
/// the AMP state the policy acted from, the step's command, the time since the first frame.
/// `meta.resets` counts episodes that ended while recording (a clean dataset has none).
pub fn record_experience(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    cfg: &RecordConfig,
) -> Result<Experience, EvalError> {
    let dt = env.policy_dt();
    let amp = env.amp_layout.size;
    let layout: Vec<String> = env
        .amp_layout
        .slot_names()
        .into_iter()
        .map(String::from)
        .collect();
    let robot = env.robot().config.name.clone();
    let total: usize = cfg.sequence.iter().map(|s| s.steps).sum();
    let mut frames = Vec::with_capacity(total);
    let mut driver = Driver::new(env, policy)?;
    if let Some(first) = cfg.sequence.first() {
        for _ in 0..cfg.warmup_steps {
            driver.step(first.velocity);
        }
    }
    let resets_before = driver.resets;
    for seg in &cfg.sequence {
        for _ in 0..seg.steps {
            let k = frames.len();
            frames.push(ExperienceFrame {
                step: k as u64,
                time: k as f64 * dt,
                command: seg.velocity,
                amp_state: driver.env.buffers.amp_obs[..amp].to_vec(),
            });
            driver.step(seg.velocity);
        }
    }
    let mut meta = ExperienceMeta::new(&robot, layout, dt, cfg.sequence.clone(), &cfg.policy_name);
    meta.resets = driver.resets - resets_before;
    Ok(Experience { meta, frames })
}
