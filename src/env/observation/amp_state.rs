//! The AMP state the discriminator compares: q n, qdot n, base linear velocity 3, base angular
//! velocity 3 (42 for the hexapod, 30 for a quadruped), unscaled and noise-free.

use super::proprio::{per, xyz};
use super::{ObsInput, ObsShape, ObsWriter};

pub(super) const NAME: &str = "amp_state";

pub(super) fn slots(shape: &ObsShape) -> Vec<String> {
    let joints = &shape.robot.joints;
    [
        per(joints, "q"),
        per(joints, "qdot"),
        xyz("base_lin_vel"),
        xyz("base_ang_vel"),
    ]
    .concat()
}

pub(super) fn write(x: &ObsInput, w: &mut ObsWriter) {
    let s = x.state;
    for q in &s.q {
        w.put(*q, 0.0);
    }
    for qd in &s.qdot {
        w.put(*qd, 0.0);
    }
    for v in s.lin_vel {
        w.put(v, 0.0);
    }
    for v in s.ang_vel {
        w.put(v, 0.0);
    }
}
