use crate::math::{quat_from_wxyz, rotate_inverse};
use crate::mj::Data;
use crate::robot::Robot;

/// Everything observations, rewards and terminations read about one env after a policy step,
/// gathered once from MuJoCo's data. Buffers are sized at construction and reused.
#[derive(Debug, Clone)]
pub struct RobotState {
    /// Base position, world, m.
    pub base_pos: [f64; 3],
    /// Base orientation (w, x, y, z).
    pub base_quat: [f64; 4],
    /// Base linear velocity in the base frame, m/s.
    pub lin_vel: [f64; 3],
    /// Base angular velocity in the base frame, rad/s.
    pub ang_vel: [f64; 3],
    /// Gravity direction in the base frame (unit).
    pub projected_gravity: [f64; 3],
    /// Heading, rad.
    pub yaw: f64,
    /// Roll and pitch, rad.
    pub roll: f64,
    pub pitch: f64,
    /// Joint positions and velocities in action order.
    pub q: Vec<f64>,
    pub qdot: Vec<f64>,
    /// Joint accelerations estimated over the policy step, rad/s^2.
    pub qddot: Vec<f64>,
    /// Torques applied on the last substep, N m.
    pub torques: Vec<f64>,
    /// Foot centre positions, world, m.
    pub foot_pos: Vec<[f64; 3]>,
    /// Foot centre velocities, world, m/s.
    pub foot_vel: Vec<[f64; 3]>,
    /// Ground reaction force on each foot, world, N.
    pub foot_force: Vec<[f64; 3]>,
    /// Whether each penalized body touches the ground.
    pub penalized_contact: Vec<bool>,
    /// Whether any termination body touches the ground.
    pub termination_contact: bool,
}

impl RobotState {
    pub fn new(robot: &Robot) -> RobotState {
        let n = robot.dof();
        let feet = robot.feet.len();
        RobotState {
            base_pos: [0.0; 3],
            base_quat: [1.0, 0.0, 0.0, 0.0],
            lin_vel: [0.0; 3],
            ang_vel: [0.0; 3],
            projected_gravity: [0.0, 0.0, -1.0],
            yaw: 0.0,
            roll: 0.0,
            pitch: 0.0,
            q: vec![0.0; n],
            qdot: vec![0.0; n],
            qddot: vec![0.0; n],
            torques: vec![0.0; n],
            foot_pos: vec![[0.0; 3]; feet],
            foot_vel: vec![[0.0; 3]; feet],
            foot_force: vec![[0.0; 3]; feet],
            penalized_contact: vec![false; robot.penalized_bodies.len()],
            termination_contact: false,
        }
    }

    /// Reads the state from `data` (after a step, so kinematics and contacts are current).
    /// `policy_dt` turns the change of qdot since the previous capture into qddot.
    pub fn capture(&mut self, robot: &Robot, data: &Data, policy_dt: f64) {
        let model = &robot.model;
        let qpos = data.qpos();
        let qvel = data.qvel();
        let r = robot.root_qpos_adr;
        let v = robot.root_dof_adr;
        self.base_pos = [qpos[r], qpos[r + 1], qpos[r + 2]];
        self.base_quat = [qpos[r + 3], qpos[r + 4], qpos[r + 5], qpos[r + 6]];
        // Free joint: linear velocity in the world frame, angular velocity in the body frame.
        self.lin_vel = rotate_inverse(self.base_quat, [qvel[v], qvel[v + 1], qvel[v + 2]]);
        self.ang_vel = [qvel[v + 3], qvel[v + 4], qvel[v + 5]];
        self.projected_gravity = rotate_inverse(self.base_quat, [0.0, 0.0, -1.0]);
        let (roll, pitch, yaw) = quat_from_wxyz(self.base_quat).euler_angles();
        (self.roll, self.pitch, self.yaw) = (roll, pitch, yaw);
        for (j, slot) in robot.joints.iter().enumerate() {
            let qd = qvel[slot.dof_adr];
            self.qddot[j] = (qd - self.qdot[j]) / policy_dt;
            self.q[j] = qpos[slot.qpos_adr];
            self.qdot[j] = qd;
            // The force the actuator applied after its clamps (gear 1: the joint torque).
            self.torques[j] = data.actuator_force()[robot.actuators[j]];
        }
        for i in 0..robot.feet.len() {
            self.foot_pos[i] = robot.foot_position(data, i);
            self.foot_vel[i] = robot.foot_velocity(data, i);
            self.foot_force[i] = [0.0; 3];
        }
        self.penalized_contact.fill(false);
        self.termination_contact = false;
        let geom_body = model.geom_bodyid();
        for (c, contact) in data.contacts().iter().enumerate() {
            let (g1, g2) = (contact.geom[0] as usize, contact.geom[1] as usize);
            for (geom, sign) in [(g1, -1.0), (g2, 1.0)] {
                let body = geom_body[geom] as usize;
                if let Some(foot) = robot.feet.iter().position(|&f| f == geom) {
                    // MuJoCo's contact force acts from geom1 on geom2 along the frame's rows.
                    let local = data.contact_force(model, c);
                    let frame = &contact.frame;
                    for (k, f) in self.foot_force[foot].iter_mut().enumerate() {
                        *f += sign
                            * (local[0] * frame[k]
                                + local[1] * frame[3 + k]
                                + local[2] * frame[6 + k]);
                    }
                }
                if let Some(p) = robot.penalized_bodies.iter().position(|&b| b == body) {
                    self.penalized_contact[p] = true;
                }
                if robot.termination_bodies.contains(&body) {
                    self.termination_contact = true;
                }
            }
        }
    }

    /// Resets the finite-difference memory (after an env reset).
    pub fn forget_history(&mut self, robot: &Robot, data: &Data) {
        for (j, slot) in robot.joints.iter().enumerate() {
            self.qdot[j] = data.qvel()[slot.dof_adr];
            self.qddot[j] = 0.0;
        }
    }

    /// Whether foot `i` touches anything (a contact force above 1 N).
    pub fn foot_in_contact(&self, i: usize) -> bool {
        let f = self.foot_force[i];
        f[0] * f[0] + f[1] * f[1] + f[2] * f[2] > 1.0
    }
}
