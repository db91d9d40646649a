//! o_p, the proprioception: base angular velocity 3, projected gravity 3, q - q0 n, qdot n,
//! previous action n (60 for the 18-joint hexapod, 42 for a 12-joint quadruped).

use super::{ObsInput, ObsShape, ObsWriter};

pub(super) const NAME: &str = "proprio";

pub(super) fn slots(shape: &ObsShape) -> Vec<String> {
    let joints = &shape.robot.joints;
    [
        xyz("base_ang_vel"),
        xyz("projected_gravity"),
        per(joints, "dof_pos"),
        per(joints, "dof_vel"),
        per(joints, "last_action"),
    ]
    .concat()
}

pub(super) fn write(x: &ObsInput, w: &mut ObsWriter) {
    let o = x.cfg;
    let s = x.state;
    for v in s.ang_vel {
        w.put(
            v * o.ang_vel_scale,
            x.noise_level * o.noise_ang_vel * o.ang_vel_scale,
        );
    }
    for g in s.projected_gravity {
        w.put(g, x.noise_level * o.noise_gravity);
    }
    for (q, q0) in s.q.iter().zip(&x.robot.config.nominal_pose) {
        w.put(
            (q - q0) * o.dof_pos_scale,
            x.noise_level * o.noise_dof_pos * o.dof_pos_scale,
        );
    }
    for qd in &s.qdot {
        w.put(
            qd * o.dof_vel_scale,
            x.noise_level * o.noise_dof_vel * o.dof_vel_scale,
        );
    }
    for a in x.actions {
        w.put(*a, 0.0);
    }
}

/// `prefix_x`, `prefix_y`, `prefix_z`.
pub(super) fn xyz(prefix: &str) -> Vec<String> {
    ["x", "y", "z"].map(|a| format!("{prefix}_{a}")).to_vec()
}

/// `what[item]` for each item.
pub(super) fn per(items: &[String], what: &str) -> Vec<String> {
    items.iter().map(|j| format!("{what}[{j}]")).collect()
}
