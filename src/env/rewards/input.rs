use crate::env::RobotState;

/// What the reward terms read about one env at one policy step.
#[derive(Debug, Clone, Copy)]
pub struct RewardInput<'a> {
    pub state: &'a RobotState,
    /// vx, vy (yaw frame), yaw rate.
    pub command: [f64; 3],
    pub actions: &'a [f64],
    pub last_actions: &'a [f64],
    pub torque_limits: &'a [f64],
    /// Target base height above the ground, m.
    pub base_height_target: f64,
    /// Ground height under the base, m.
    pub ground_under_base: f64,
    /// Ground height under each foot, m.
    pub ground_under_feet: &'a [f64],
    /// Contact radius of each foot, m.
    pub foot_radii: &'a [f64],
    /// Desired contact C_i of each foot (gait clock).
    pub desired_contact: &'a [f64],
    /// Swing-height bump in [0, 1] of each foot (0 in stance, 1 mid-swing).
    pub swing_bump: &'a [f64],
    /// Raibert-heuristic foot targets, xy in the base's yaw frame relative to the base.
    pub raibert_targets: &'a [[f64; 2]],
    pub tracking_sigma: f64,
    pub sigma_force: f64,
    pub sigma_velocity: f64,
    pub swing_height: f64,
    pub joint_velocity_limit: f64,
    pub soft_torque_limit: f64,
    pub max_contact_force: f64,
    /// Horizontal over vertical foot force above which a foot stumbles.
    pub stumble_ratio: f64,
}
