//! What the evaluation measures on a [`RobotState`]: planar velocity in the yaw frame (the
//! frame commands are given in), world yaw rate, foot contacts.

use nalgebra::Vector3;

use crate::env::{RobotState, pushes_into_a_face};
use crate::math::quat_from_wxyz;

/// Measured (vx, vy) in the yaw frame, m/s, and the yaw rate about world z, rad/s.
pub fn measured_velocity(s: &RobotState) -> [f64; 3] {
    let q = quat_from_wxyz(s.base_quat);
    let v = q * Vector3::new(s.lin_vel[0], s.lin_vel[1], s.lin_vel[2]);
    let w = q * Vector3::new(s.ang_vel[0], s.ang_vel[1], s.ang_vel[2]);
    let (sin, cos) = s.yaw.sin_cos();
    [cos * v.x + sin * v.y, -sin * v.x + cos * v.y, w.z]
}

/// Whether each foot's ground force exceeds `threshold` N.
pub fn foot_contacts(s: &RobotState, threshold: f64) -> Vec<bool> {
    s.foot_force
        .iter()
        .map(|f| (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt() > threshold)
        .collect()
}

/// Whether each foot pushes into a steep face such as a stair riser: its ground force above
/// `threshold` N with a horizontal part above `ratio` times the vertical one (the criterion of
/// the `feet_stumble` reward term, docs/rewards.md).
pub fn foot_face_pushes(s: &RobotState, threshold: f64, ratio: f64) -> Vec<bool> {
    s.foot_force
        .iter()
        .map(|f| pushes_into_a_face(f, ratio, threshold))
        .collect()
}

/// The default contact threshold: 2% of the robot's weight, N (hexapod 1.6 N, Go1 2.5 N).
pub fn default_contact_threshold(total_mass: f64) -> f64 {
    0.02 * total_mass * 9.81
}

/// The contact threshold a test uses: `configured` N when positive, else the default for a
/// robot of `total_mass` kg ([`default_contact_threshold`]).
pub fn contact_threshold(configured: f64, total_mass: f64) -> f64 {
    if configured > 0.0 {
        configured
    } else {
        default_contact_threshold(total_mass)
    }
}
