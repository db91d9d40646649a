//! The stage-1 gait clock: sin, then cos, of each foot's phase (2 per foot).

use std::f64::consts::TAU;

use super::proprio::per;
use super::{ObsInput, ObsShape, ObsWriter};

pub(super) const NAME: &str = "gait_clock";

pub(super) fn slots(shape: &ObsShape) -> Vec<String> {
    let feet = &shape.robot.feet;
    [per(feet, "clock_sin"), per(feet, "clock_cos")].concat()
}

pub(super) fn write(x: &ObsInput, w: &mut ObsWriter) {
    let feet = x.clock.foot_offsets.len();
    for k in 0..feet {
        w.put((TAU * x.clock.foot_phase(k)).sin(), 0.0);
    }
    for k in 0..feet {
        w.put((TAU * x.clock.foot_phase(k)).cos(), 0.0);
    }
}
