use super::super::config::ObsConfig;
use super::super::gait::GaitClock;
use super::super::randomization::{GainDraw, ModelVariant};
use super::super::robot_state::RobotState;
use crate::robot::{Robot, RobotConfig};
use crate::terrain::{GroundHeight, HeightScan};

/// What block sizes and slot names depend on: the robot config's joint, foot and
/// penalized-body lists, and the height-scan grid of the terrain it walks on. Neither needs a
/// model, so a config is checked against its layout before anything is built.
#[derive(Clone, Copy)]
pub struct ObsShape<'a> {
    pub robot: &'a RobotConfig,
    pub scan: &'a HeightScan,
}

/// What the block writers read about one env after a step.
pub struct ObsInput<'a> {
    pub robot: &'a Robot,
    pub cfg: &'a ObsConfig,
    pub state: &'a RobotState,
    /// The action applied in the last step, clipped, unscaled.
    pub actions: &'a [f64],
    /// Velocity command vx, vy, yaw rate.
    pub command: [f64; 3],
    pub clock: &'a GaitClock,
    pub variant: &'a ModelVariant,
    pub gains: &'a GainDraw,
    /// Base xy velocity kick applied at this step, m/s.
    pub push: [f64; 2],
    /// Force that counts as one body weight, N (contact forces are observed in these units).
    pub max_contact_force: f64,
    pub ground: &'a dyn GroundHeight,
    pub scan: &'a HeightScan,
    /// Multiplies every noise amplitude (0 = noise-free).
    pub noise_level: f64,
}
