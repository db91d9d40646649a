//! Rigid-body helpers on nalgebra.

mod rotation;

pub use rotation::{quat_from_wxyz, roll_pitch, rotate_inverse, yaw};
