use super::RewardInput;
use crate::env::RewardScales;

/// A named reward term and where its scale lives in the config.
pub struct RewardTerm {
    pub name: &'static str,
    pub scale: fn(&RewardScales) -> f64,
    pub value: fn(&RewardInput) -> f64,
}

/// Every term, in the order metrics report them.
pub const REWARD_TERMS: &[RewardTerm] = &[
    RewardTerm { name: "tracking_lin_vel", scale: |s| s.tracking_lin_vel, value: tracking_lin_vel },
    RewardTerm { name: "tracking_ang_vel", scale: |s| s.tracking_ang_vel, value: tracking_ang_vel },
    RewardTerm { name: "lin_vel_z", scale: |s| s.lin_vel_z, value: lin_vel_z },
    RewardTerm { name: "ang_vel_xy", scale: |s| s.ang_vel_xy, value: ang_vel_xy },
    RewardTerm { name: "base_height", scale: |s| s.base_height, value: base_height },
    RewardTerm { name: "torques", scale: |s| s.torques, value: torques },
    RewardTerm { name: "dof_acc", scale: |s| s.dof_acc, value: dof_acc },
    RewardTerm { name: "action_rate", scale: |s| s.action_rate, value: action_rate },
    RewardTerm { name: "collision", scale: |s| s.collision, value: collision },
    RewardTerm { name: "torque_limits", scale: |s| s.torque_limits, value: torque_limits },
    RewardTerm { name: "dof_vel_limits", scale: |s| s.dof_vel_limits, value: dof_vel_limits },
    RewardTerm { name: "feet_contact_forces", scale: |s| s.feet_contact_forces, value: feet_contact_forces },
    RewardTerm { name: "swing_force_tracking", scale: |s| s.swing_force_tracking, value: swing_force_tracking },
    RewardTerm { name: "stance_velocity_tracking", scale: |s| s.stance_velocity_tracking, value: stance_velocity_tracking },
    RewardTerm { name: "raibert_footswing", scale: |s| s.raibert_footswing, value: raibert_footswing },
    RewardTerm { name: "swing_height", scale: |s| s.swing_height, value: swing_height },
];

fn sq(x: f64) -> f64 {
    x * x
}

fn norm_sq(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum()
}

/// exp(-|v_cmd,xy - v_xy|^2 / sigma), base-frame velocity against the yaw-frame command
/// (legged_gym's approximation for a nearly level base).
pub fn tracking_lin_vel(r: &RewardInput) -> f64 {
    let e = sq(r.command[0] - r.state.lin_vel[0]) + sq(r.command[1] - r.state.lin_vel[1]);
    (-e / r.tracking_sigma).exp()
}

/// exp(-(w_cmd - w_z)^2 / sigma).
pub fn tracking_ang_vel(r: &RewardInput) -> f64 {
    (-sq(r.command[2] - r.state.ang_vel[2]) / r.tracking_sigma).exp()
}

/// v_z^2.
pub fn lin_vel_z(r: &RewardInput) -> f64 {
    sq(r.state.lin_vel[2])
}

/// w_x^2 + w_y^2.
pub fn ang_vel_xy(r: &RewardInput) -> f64 {
    sq(r.state.ang_vel[0]) + sq(r.state.ang_vel[1])
}

/// (base height above the ground - target)^2.
pub fn base_height(r: &RewardInput) -> f64 {
    sq(r.state.base_pos[2] - r.ground_under_base - r.base_height_target)
}

/// |tau|^2.
pub fn torques(r: &RewardInput) -> f64 {
    norm_sq(&r.state.torques)
}

/// |qddot|^2.
pub fn dof_acc(r: &RewardInput) -> f64 {
    norm_sq(&r.state.qddot)
}

/// |a_t - a_{t-1}|^2.
pub fn action_rate(r: &RewardInput) -> f64 {
    r.actions
        .iter()
        .zip(r.last_actions)
        .map(|(a, b)| sq(a - b))
        .sum()
}

/// Number of penalized bodies in contact.
pub fn collision(r: &RewardInput) -> f64 {
    r.state.penalized_contact.iter().filter(|c| **c).count() as f64
}

/// sum max(|tau| - soft * limit, 0).
pub fn torque_limits(r: &RewardInput) -> f64 {
    r.state
        .torques
        .iter()
        .zip(r.torque_limits)
        .map(|(t, l)| (t.abs() - r.soft_torque_limit * l).max(0.0))
        .sum()
}

/// sum max(|qdot| - limit, 0).
pub fn dof_vel_limits(r: &RewardInput) -> f64 {
    r.state
        .qdot
        .iter()
        .map(|v| (v.abs() - r.joint_velocity_limit).max(0.0))
        .sum()
}

/// sum over feet max(|f| - f_limit, 0).
pub fn feet_contact_forces(r: &RewardInput) -> f64 {
    r.state
        .foot_force
        .iter()
        .map(|f| (norm_sq(f).sqrt() - r.max_contact_force).max(0.0))
        .sum()
}

/// sum (1 - C_i) exp(-|F_i|^2 / sigma_cf): feet meant to swing carry no force.
pub fn swing_force_tracking(r: &RewardInput) -> f64 {
    r.state
        .foot_force
        .iter()
        .zip(r.desired_contact)
        .map(|(f, c)| (1.0 - c) * (-norm_sq(f) / r.sigma_force).exp())
        .sum()
}

/// sum C_i exp(-|v_xy,i|^2 / sigma_cv): feet meant to stand do not slide.
pub fn stance_velocity_tracking(r: &RewardInput) -> f64 {
    r.state
        .foot_vel
        .iter()
        .zip(r.desired_contact)
        .map(|(v, c)| c * (-(sq(v[0]) + sq(v[1])) / r.sigma_velocity).exp())
        .sum()
}

/// sum |p_des - p|^2 over feet, xy in the base's yaw frame relative to the base.
pub fn raibert_footswing(r: &RewardInput) -> f64 {
    let (s, c) = r.state.yaw.sin_cos();
    r.state
        .foot_pos
        .iter()
        .zip(r.raibert_targets)
        .map(|(p, target)| {
            let dx = p[0] - r.state.base_pos[0];
            let dy = p[1] - r.state.base_pos[1];
            let local = [c * dx + s * dy, -s * dx + c * dy];
            sq(target[0] - local[0]) + sq(target[1] - local[1])
        })
        .sum()
}

/// sum (h_target - h_foot)^2 (1 - C_i), foot height above the ground under it; the target is
/// the swing bump times the commanded height plus the foot radius.
pub fn swing_height(r: &RewardInput) -> f64 {
    (0..r.state.foot_pos.len())
        .map(|i| {
            let target = r.swing_height * r.swing_bump[i] + r.foot_radii[i];
            let h = r.state.foot_pos[i][2] - r.ground_under_feet[i];
            sq(target - h) * (1.0 - r.desired_contact[i])
        })
        .sum()
}
