//! s_p, what only the simulator knows: base linear velocity 3, ground friction 1, foot contact
//! forces 3 per foot (in body weights), push velocity 2, one contact flag per penalized body,
//! payload mass 1 and offset 3, Kp and Kd scales 2 (42 for the hexapod).

use super::proprio::xyz;
use super::{ObsInput, ObsShape, ObsWriter};

pub(super) const NAME: &str = "privileged";

pub(super) fn slots(shape: &ObsShape) -> Vec<String> {
    let config = shape.robot;
    [
        xyz("base_lin_vel"),
        vec!["friction".into()],
        config
            .feet
            .iter()
            .flat_map(|f| xyz(&format!("foot_force[{f}]")))
            .collect(),
        vec!["push_vx".into(), "push_vy".into()],
        config
            .penalized_contact_bodies
            .iter()
            .map(|b| format!("collision[{b}]"))
            .collect(),
        vec!["payload_mass".into()],
        xyz("payload_offset"),
        vec!["kp_scale".into(), "kd_scale".into()],
    ]
    .concat()
}

pub(super) fn write(x: &ObsInput, w: &mut ObsWriter) {
    let s = x.state;
    for v in s.lin_vel {
        w.put(v * x.cfg.lin_vel_scale, 0.0);
    }
    w.put(x.variant.friction, 0.0);
    // Newtons are large next to the other slots: express forces in body weights.
    let weight = x.max_contact_force.max(1e-6);
    for f in &s.foot_force {
        for c in f {
            w.put(c / weight, 0.0);
        }
    }
    w.put(x.push[0], 0.0);
    w.put(x.push[1], 0.0);
    for c in &s.penalized_contact {
        w.put(*c as u8 as f64, 0.0);
    }
    w.put(x.variant.payload, 0.0);
    for p in x.variant.payload_offset {
        w.put(p, 0.0);
    }
    w.put(x.gains.kp_scale, 0.0);
    w.put(x.gains.kd_scale, 0.0);
}
