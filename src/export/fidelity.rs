//! Does the exported file act as the checkpoint does? Both drive the same rollout side by side:
//! gaitforge's policy chooses the actions that step the env, the ONNX model (run by tract) sees
//! the same observations and carries its own LSTM state, and the largest differences are kept.

use serde::Serialize;

use super::OnnxActor;
use crate::env::{ObsLayout, VecEnv};
use crate::eval::{Driver, Policy, RecurrentState};

/// The largest differences over a rollout.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct FidelityReport {
    /// Policy steps compared.
    pub steps: u64,
    /// Episodes that ended inside the rollout (both memories were cleared there).
    pub resets: u32,
    /// max |a_onnx - a_gaitforge| over every step and joint, action units.
    pub max_action_diff: f32,
    /// max |joint_targets_onnx - (q0 + action_scale x clip(a_gaitforge))|, rad.
    pub max_target_diff: f32,
}

/// The commands of the rollout, a quarter each: forward, sideways, turning, backward.
const COMMANDS: [[f64; 3]; 4] = [
    [0.4, 0.0, 0.0],
    [0.0, 0.3, 0.0],
    [0.2, 0.0, 0.5],
    [-0.3, 0.0, 0.0],
];

/// Drives `env` (one env, from a reset) for `steps` policy steps with `policy`, running `onnx`
/// on every observation, and reports the differences. `nominal_pose`, `action_scale` and
/// `clip_actions` give the joint targets gaitforge would send.
pub fn compare_on_rollout(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    onnx: &mut OnnxActor,
    steps: u64,
    targets: JointTargets<'_>,
) -> anyhow::Result<FidelityReport> {
    let mut tee = Tee {
        policy,
        onnx,
        targets,
        report: FidelityReport::default(),
        error: None,
    };
    {
        let mut driver = Driver::new(env, &mut tee)?;
        for t in 0..steps {
            let phase = (t * COMMANDS.len() as u64 / steps.max(1)) as usize;
            driver.step(COMMANDS[phase.min(COMMANDS.len() - 1)]);
        }
        tee.report.resets = driver.resets;
    }
    if let Some(e) = tee.error {
        return Err(e);
    }
    tee.report.steps = steps;
    Ok(tee.report)
}

/// How gaitforge turns an action into joint targets (`docs/checkpoint.md`).
#[derive(Debug, Clone, Copy)]
pub struct JointTargets<'a> {
    pub nominal_pose: &'a [f64],
    pub action_scale: f64,
    pub clip_actions: f64,
}

/// The policy the driver sees: gaitforge's, with the ONNX model run alongside.
struct Tee<'a> {
    policy: &'a mut dyn Policy,
    onnx: &'a mut OnnxActor,
    targets: JointTargets<'a>,
    report: FidelityReport,
    error: Option<anyhow::Error>,
}

impl Policy for Tee<'_> {
    fn act(&mut self, actor_obs: &[f32], actions: &mut [f32]) {
        self.policy.act(actor_obs, actions);
        if self.error.is_some() {
            return;
        }
        match self.onnx.step(actor_obs) {
            Err(e) => self.error = Some(e),
            Ok(step) => {
                let r = &mut self.report;
                let t = &self.targets;
                for (j, (&a, &b)) in actions.iter().zip(&step.actions).enumerate() {
                    r.max_action_diff = r.max_action_diff.max((a - b).abs());
                    let clip = t.clip_actions as f32;
                    let q = t.nominal_pose[j] as f32 + t.action_scale as f32 * a.clamp(-clip, clip);
                    r.max_target_diff = r.max_target_diff.max((q - step.joint_targets[j]).abs());
                }
            }
        }
    }

    fn reset(&mut self) {
        self.policy.reset();
        self.onnx.reset();
    }

    fn observation_layout(&self) -> Option<&ObsLayout> {
        self.policy.observation_layout()
    }

    fn recurrent_state(&self) -> Option<RecurrentState<'_>> {
        self.policy.recurrent_state()
    }
}
