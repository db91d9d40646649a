//! `play`: a policy driven under a fixed command, every step logged to a rollout MCAP file.

use std::path::Path;

use super::{EvalError, Policy};
use crate::env::VecEnv;
use crate::log::{RolloutFrame, RolloutMeta, RolloutWriter};
use crate::video::{VideoRecorder, overlay_text};

use super::drive::Driver;
use super::measure::{contact_threshold, foot_contacts, measured_velocity};

/// What to play.
#[derive(Debug, Clone, PartialEq)]
pub struct PlayConfig {
    /// Length of the rollout, s.
    pub seconds: f64,
    /// vx, vy (m/s, yaw frame), yaw rate (rad/s), held throughout.
    pub command: [f64; 3],
    /// Foot force above which a foot is in contact, N; 0 = 2% of the robot's weight.
    pub contact_threshold_n: f64,
    /// For the metadata: where the actions come from, and the terrain preset (or "flat").
    pub policy_name: String,
    pub terrain_name: String,
}

impl Default for PlayConfig {
    fn default() -> Self {
        PlayConfig {
            seconds: 10.0,
            command: [0.5, 0.0, 0.0],
            contact_threshold_n: 0.0,
            policy_name: "unknown".into(),
            terrain_name: "flat".into(),
        }
    }
}

/// What a rollout did.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaySummary {
    pub steps: usize,
    pub falls: u32,
    /// Straight-line distance of the base from its start, m (over the last episode).
    pub distance: f64,
    /// Mean measured vx, vy (yaw frame), yaw rate.
    pub mean_velocity: [f64; 3],
}

/// One rollout frame from env 0's current state.
pub fn rollout_frame(
    env: &VecEnv,
    time: f64,
    episode_step: u32,
    command: [f64; 3],
    threshold: f64,
) -> RolloutFrame {
    let s = env.state(0);
    RolloutFrame {
        time,
        episode_step,
        base_pos: s.base_pos,
        base_quat: s.base_quat,
        roll: s.roll,
        pitch: s.pitch,
        yaw: s.yaw,
        q: s.q.clone(),
        qdot: s.qdot.clone(),
        torque: s.torques.clone(),
        foot_pos: s.foot_pos.clone(),
        foot_force: s.foot_force.clone(),
        contact: foot_contacts(s, threshold),
        command,
        measured: measured_velocity(s),
        base_lin_vel: s.lin_vel,
        base_ang_vel: s.ang_vel,
    }
}

/// Drives env 0 (build it with [`super::evaluation_config`]) for `cfg.seconds` and writes the
/// rollout to `out` (the initial state, then one frame per step); `video`, if given, films it.
pub fn play(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    cfg: &PlayConfig,
    out: &Path,
    mut video: Option<&mut VideoRecorder>,
) -> Result<PlaySummary, EvalError> {
    let dt = env.policy_dt();
    let robot = env.robot();
    let threshold = contact_threshold(cfg.contact_threshold_n, robot.model.total_mass());
    let [vx, vy, wz] = cfg.command;
    let meta = RolloutMeta {
        robot: robot.config.name.clone(),
        terrain: cfg.terrain_name.clone(),
        policy: cfg.policy_name.clone(),
        dt,
        command: format!("constant vx {vx} m/s, vy {vy} m/s, yaw rate {wz} rad/s"),
        contact_threshold_n: threshold,
        joints: robot.config.joints.clone(),
        feet: robot.config.feet.clone(),
        observation_slots: env
            .actor_layout
            .slot_names()
            .into_iter()
            .map(String::from)
            .collect(),
    };
    let mut driver = Driver::new(env, policy)?;
    let mut writer = RolloutWriter::create(out, meta)?;
    let steps = (cfg.seconds / dt).round() as usize;
    let first = rollout_frame(driver.env, 0.0, 0, cfg.command, threshold);
    if let Some(v) = video.as_deref_mut() {
        v.capture(
            driver.env,
            0.0,
            &overlay_text(0.0, cfg.command, first.measured),
        )?;
    }
    writer.write(&first)?;
    let mut start = driver.env.state(0).base_pos;
    let mut episode_step = 0u32;
    let mut sum = [0.0; 3];
    for k in 0..steps {
        let outcome = driver.step(cfg.command);
        writer.write_policy_step(
            k as f64 * dt,
            driver.last_observation(),
            driver.last_actions(),
        )?;
        episode_step = if outcome.done { 0 } else { episode_step + 1 };
        if outcome.done {
            start = driver.env.state(0).base_pos;
        }
        let frame = rollout_frame(
            driver.env,
            (k + 1) as f64 * dt,
            episode_step,
            cfg.command,
            threshold,
        );
        for (acc, v) in sum.iter_mut().zip(frame.measured) {
            *acc += v / steps.max(1) as f64;
        }
        if let Some(v) = video.as_deref_mut() {
            let overlay = overlay_text(frame.time, cfg.command, frame.measured);
            v.capture(driver.env, frame.time, &overlay)?;
        }
        writer.write(&frame)?;
    }
    let end = driver.env.state(0).base_pos;
    let falls = driver.falls;
    writer.finish(falls)?;
    Ok(PlaySummary {
        steps,
        falls,
        distance: ((end[0] - start[0]).powi(2) + (end[1] - start[1]).powi(2)).sqrt(),
        mean_velocity: sum,
    })
}
