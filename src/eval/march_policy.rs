//! The built-in open-loop march: a fixed controller with a known contact pattern.

use super::Policy;
use crate::env::GaitClock;
use crate::mj::{Data, MjError};
use crate::robot::Robot;

/// Open-loop marching in place on the robot's own gait schedule: each foot lifts by about
/// `lift` metres during its swing (foot phase in [duty, 1), a half-sine bump), in stance it
/// holds the nominal pose. Each leg lifts along the joint-space gradient of its foot height at
/// the nominal pose (found by finite differences on the model), so it works for any robot
/// without knowing its joint conventions. It ignores observations: a stand-in with a known
/// contact pattern (tripod, trot) for testing the gait metrics on real physics.
pub struct MarchPolicy {
    clock: GaitClock,
    dt: f64,
    /// Per foot: (joint index, action per metre of lift).
    lift_dirs: Vec<Vec<(usize, f64)>>,
    lift: f64,
}

impl MarchPolicy {
    /// `dt` is the policy step, s; `lift` the swing height, m. Fails if MuJoCo cannot pose
    /// the robot's model at its nominal standing pose.
    pub fn new(robot: &Robot, dt: f64, lift: f64) -> Result<MarchPolicy, MjError> {
        let g = &robot.config.gait;
        let clock = GaitClock::new(
            g.frequency,
            g.duty,
            &robot.gait_groups,
            &g.offsets,
            robot.feet.len(),
        );
        Ok(MarchPolicy {
            clock,
            dt,
            lift_dirs: lift_directions(robot)?,
            lift,
        })
    }
}

/// Per foot, d(action)/d(foot height) along the steepest-ascent direction of the foot's height
/// over its leg's joints (those whose body is an ancestor of the foot's body).
fn lift_directions(robot: &Robot) -> Result<Vec<Vec<(usize, f64)>>, MjError> {
    let model = &robot.model;
    let parent = model.body_parentid();
    let jnt_body = model.jnt_bodyid();
    let mut data = Data::new(model);
    let base = [0.0, 0.0, robot.spawn_height];
    robot.place_at(&mut data, base);
    let height = |data: &Data, foot: usize| robot.foot_position(data, foot)[2];
    let eps = 1e-4;
    let mut out = Vec::new();
    for foot in 0..robot.feet.len() {
        let foot_body = robot.foot_bodies[foot];
        let in_leg = |joint_body: usize| {
            let mut b = foot_body;
            loop {
                if b == joint_body {
                    return true;
                }
                if b == 0 || b == robot.base_body {
                    return false;
                }
                b = parent[b] as usize;
            }
        };
        let z0 = height(&data, foot);
        let mut grad = Vec::new();
        for (j, slot) in robot.joints.iter().enumerate() {
            if !in_leg(jnt_body[slot.id] as usize) {
                continue;
            }
            let q0 = data.qpos()[slot.qpos_adr];
            data.qpos_mut()[slot.qpos_adr] = q0 + eps;
            data.forward(model)?;
            let dz = (height(&data, foot) - z0) / eps;
            data.qpos_mut()[slot.qpos_adr] = q0;
            data.forward(model)?;
            grad.push((j, dz));
        }
        // Steepest ascent: dq = grad / |grad|^2 per metre; in actions, / action_scale.
        let norm2: f64 = grad.iter().map(|(_, g)| g * g).sum();
        let scale = robot.config.action_scale;
        out.push(if norm2 > 1e-12 {
            grad.iter().map(|&(j, g)| (j, g / norm2 / scale)).collect()
        } else {
            Vec::new()
        });
    }
    Ok(out)
}

impl Policy for MarchPolicy {
    fn act(&mut self, _actor_obs: &[f32], actions: &mut [f32]) {
        actions.fill(0.0);
        let duty = self.clock.duty;
        for (foot, dirs) in self.lift_dirs.iter().enumerate() {
            let phi = self.clock.foot_phase(foot);
            if phi < duty {
                continue;
            }
            let s = (phi - duty) / (1.0 - duty);
            let h = self.lift * (std::f64::consts::PI * s).sin();
            for &(j, per_metre) in dirs {
                actions[j] += (h * per_metre) as f32;
            }
        }
        self.clock.advance(self.dt);
    }

    fn reset(&mut self) {
        self.clock.phase = 0.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn march_lifts_each_hexapod_leg_with_its_own_joints() {
        let robot = Robot::load(crate::robot::robot_config_path("hexapod")).unwrap();
        let p = MarchPolicy::new(&robot, 0.02, 0.04).unwrap();
        assert_eq!(p.lift_dirs.len(), 6);
        for (foot, dirs) in p.lift_dirs.iter().enumerate() {
            // Three joints per leg, consecutive in action order.
            let joints: Vec<usize> = dirs.iter().map(|d| d.0).collect();
            assert_eq!(
                joints,
                vec![3 * foot, 3 * foot + 1, 3 * foot + 2],
                "foot {foot}"
            );
        }
        // The lift direction really raises the foot by about the asked height.
        let mut data = Data::new(&robot.model);
        robot.place_at(&mut data, [0.0, 0.0, robot.spawn_height]);
        let z0 = robot.foot_position(&data, 0)[2];
        for &(j, per_metre) in &p.lift_dirs[0] {
            let slot = robot.joints[j];
            data.qpos_mut()[slot.qpos_adr] += 0.01 * per_metre * robot.config.action_scale;
        }
        data.forward(&robot.model).unwrap();
        let dz = robot.foot_position(&data, 0)[2] - z0;
        assert!((dz - 0.01).abs() < 1e-3, "dz {dz}");
    }
}
