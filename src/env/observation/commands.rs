//! The velocity command vx, vy, yaw rate, scaled like the base velocities it asks for.

use super::{ObsInput, ObsShape, ObsWriter};

pub(super) const NAME: &str = "commands";

pub(super) fn slots(_shape: &ObsShape) -> Vec<String> {
    vec!["cmd_vx".into(), "cmd_vy".into(), "cmd_yaw_rate".into()]
}

pub(super) fn write(x: &ObsInput, w: &mut ObsWriter) {
    let [vx, vy, wz] = x.command;
    w.put(vx * x.cfg.lin_vel_scale, 0.0);
    w.put(vy * x.cfg.lin_vel_scale, 0.0);
    w.put(wz * x.cfg.ang_vel_scale, 0.0);
}
