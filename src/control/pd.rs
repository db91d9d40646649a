use crate::mj::Data;
use crate::robot::Robot;

/// PD joint control: tau = strength * (Kp * (target - q) - Kd * qdot), clipped at the torque
/// limits, written to the actuators every substep. Gains are per joint so domain randomization
/// can scale them per env.
#[derive(Debug, Clone, PartialEq)]
pub struct PdController {
    pub kp: Vec<f64>,
    pub kd: Vec<f64>,
    /// Motor strength multiplier per joint (1 = nominal).
    pub strength: Vec<f64>,
    pub torque_limits: Vec<f64>,
}

impl PdController {
    /// The robot's nominal gains and limits.
    pub fn nominal(robot: &Robot) -> PdController {
        let n = robot.dof();
        PdController {
            kp: vec![robot.config.kp; n],
            kd: vec![robot.config.kd; n],
            strength: vec![1.0; n],
            torque_limits: robot.config.torque_limits.clone(),
        }
    }

    /// Torque for one joint.
    #[inline]
    pub fn torque(&self, joint: usize, target: f64, q: f64, qdot: f64) -> f64 {
        let tau = self.strength[joint] * (self.kp[joint] * (target - q) - self.kd[joint] * qdot);
        let limit = self.torque_limits[joint];
        tau.clamp(-limit, limit)
    }

    /// Writes the torques that drive the robot's joints toward `targets` (rad, action order)
    /// into `data`'s controls; with servo actuation, the targets themselves.
    #[inline]
    pub fn apply(&self, robot: &Robot, targets: &[f64], data: &mut Data) {
        debug_assert_eq!(targets.len(), robot.dof());
        if robot.drives_servos() {
            for (j, &a) in robot.actuators.iter().enumerate() {
                data.ctrl_mut()[a] = targets[j];
            }
            return;
        }
        for (j, slot) in robot.joints.iter().enumerate() {
            let q = data.qpos()[slot.qpos_adr];
            let qdot = data.qvel()[slot.dof_adr];
            let tau = self.torque(j, targets[j], q, qdot);
            data.ctrl_mut()[robot.actuators[j]] = tau;
        }
    }
}
