use nalgebra::{Quaternion, UnitQuaternion, Vector3};

/// A unit quaternion from MuJoCo's (w, x, y, z) order.
#[inline]
pub fn quat_from_wxyz(q: [f64; 4]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]))
}

/// Roll and pitch (rad) of a (w, x, y, z) orientation, intrinsic x-y-z convention.
#[inline]
pub fn roll_pitch(q: [f64; 4]) -> (f64, f64) {
    let (roll, pitch, _) = quat_from_wxyz(q).euler_angles();
    (roll, pitch)
}

/// Heading (yaw, rad) of a (w, x, y, z) orientation.
#[inline]
pub fn yaw(q: [f64; 4]) -> f64 {
    quat_from_wxyz(q).euler_angles().2
}

/// Expresses a world-frame vector in the body frame of orientation `q`.
#[inline]
pub fn rotate_inverse(q: [f64; 4], v: [f64; 3]) -> [f64; 3] {
    let r = quat_from_wxyz(q).inverse_transform_vector(&Vector3::new(v[0], v[1], v[2]));
    [r.x, r.y, r.z]
}

#[cfg(test)]
mod tests {
    use super::*;

    // References: a rotation of angle t about axis u has quaternion (cos t/2, u sin t/2).
    #[test]
    fn roll_and_pitch_of_axis_rotations() {
        let t: f64 = 0.3;
        let about_x = [(t / 2.0).cos(), (t / 2.0).sin(), 0.0, 0.0];
        let (roll, pitch) = roll_pitch(about_x);
        assert!((roll - t).abs() < 1e-12 && pitch.abs() < 1e-12);
        let about_y = [(t / 2.0).cos(), 0.0, (t / 2.0).sin(), 0.0];
        let (roll, pitch) = roll_pitch(about_y);
        assert!(roll.abs() < 1e-12 && (pitch - t).abs() < 1e-12);
        let about_z = [(t / 2.0).cos(), 0.0, 0.0, (t / 2.0).sin()];
        assert!((yaw(about_z) - t).abs() < 1e-12);
    }

    #[test]
    fn world_gravity_in_a_rolled_body_frame() {
        // Rolled by +90 deg about x, world -z points along body -y... computed by hand:
        // R_x(90) maps body y to world z, so world (0,0,-1) is body (0,-1,0).
        let h = std::f64::consts::FRAC_PI_4;
        let g = rotate_inverse([h.cos(), h.sin(), 0.0, 0.0], [0.0, 0.0, -1.0]);
        assert!(g[0].abs() < 1e-12 && (g[1] + 1.0).abs() < 1e-12 && g[2].abs() < 1e-12);
    }
}
