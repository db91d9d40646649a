//! Observation blocks and their documented layout. Every slot has a name; the layout is what
//! checkpoints store so a policy is never fed a differently ordered vector.

use serde::{Deserialize, Serialize};

use crate::robot::Robot;

/// The 187-point height scan: x -0.8..0.8 (17), y -0.5..0.5 (11), 0.1 m apart.
pub const SCAN_X: usize = 17;
pub const SCAN_Y: usize = 11;
pub const SCAN_POINTS: usize = SCAN_X * SCAN_Y;

/// An observation block. Sizes for a robot with n joints and k feet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObsBlock {
    /// o_p: base angular velocity 3, projected gravity 3, q - q0 n, qdot n, previous action n
    /// (60 for the hexapod, 42 for a quadruped).
    Proprio,
    /// Velocity command vx, vy, yaw rate (scaled like the velocities).
    Commands,
    /// sin and cos of each foot's gait phase (2k); stage 1.
    GaitClock,
    /// s_p: base linear velocity 3, friction 1, foot contact forces 3k, push velocity 2,
    /// penalized-body contact states, payload mass 1, payload offset 3, Kp and Kd scales 2
    /// (42 for the hexapod).
    Privileged,
    /// i_e: the 187-point terrain scan, clip(base_z - 0.5 - h, -1, 1) * height_scale.
    HeightScan,
    /// AMP state: q n, qdot n, base linear velocity 3, base angular velocity 3 (42 hexapod,
    /// 30 quadruped), unscaled and noise-free.
    AmpState,
}

impl ObsBlock {
    pub fn name(self) -> &'static str {
        match self {
            ObsBlock::Proprio => "proprio",
            ObsBlock::Commands => "commands",
            ObsBlock::GaitClock => "gait_clock",
            ObsBlock::Privileged => "privileged",
            ObsBlock::HeightScan => "height_scan",
            ObsBlock::AmpState => "amp_state",
        }
    }

    /// Slot names, in order.
    pub fn slots(self, robot: &Robot) -> Vec<String> {
        let joints = &robot.config.joints;
        let feet = &robot.config.feet;
        let xyz = |prefix: &str| ["x", "y", "z"].map(|a| format!("{prefix}_{a}")).to_vec();
        let per = |list: &[String], what: &str| -> Vec<String> {
            list.iter().map(|j| format!("{what}[{j}]")).collect()
        };
        match self {
            ObsBlock::Proprio => [
                xyz("base_ang_vel"),
                xyz("projected_gravity"),
                per(joints, "dof_pos"),
                per(joints, "dof_vel"),
                per(joints, "last_action"),
            ]
            .concat(),
            ObsBlock::Commands => vec!["cmd_vx".into(), "cmd_vy".into(), "cmd_yaw_rate".into()],
            ObsBlock::GaitClock => [per(feet, "clock_sin"), per(feet, "clock_cos")].concat(),
            ObsBlock::Privileged => [
                xyz("base_lin_vel"),
                vec!["friction".into()],
                feet.iter()
                    .flat_map(|f| xyz(&format!("foot_force[{f}]")))
                    .collect(),
                vec!["push_vx".into(), "push_vy".into()],
                robot
                    .config
                    .penalized_contact_bodies
                    .iter()
                    .map(|b| format!("collision[{b}]"))
                    .collect(),
                vec!["payload_mass".into()],
                xyz("payload_offset"),
                vec!["kp_scale".into(), "kd_scale".into()],
            ]
            .concat(),
            ObsBlock::HeightScan => (0..SCAN_X)
                .flat_map(|i| {
                    (0..SCAN_Y).map(move |j| {
                        format!(
                            "height[{:.1},{:.1}]",
                            -0.8 + 0.1 * i as f64,
                            -0.5 + 0.1 * j as f64
                        )
                    })
                })
                .collect(),
            ObsBlock::AmpState => [
                per(joints, "q"),
                per(joints, "qdot"),
                xyz("base_lin_vel"),
                xyz("base_ang_vel"),
            ]
            .concat(),
        }
    }

    pub fn size(self, robot: &Robot) -> usize {
        let n = robot.dof();
        let k = robot.feet.len();
        match self {
            ObsBlock::Proprio => 6 + 3 * n,
            ObsBlock::Commands => 3,
            ObsBlock::GaitClock => 2 * k,
            ObsBlock::Privileged => 3 + 1 + 3 * k + 2 + robot.penalized_bodies.len() + 1 + 3 + 2,
            ObsBlock::HeightScan => SCAN_POINTS,
            ObsBlock::AmpState => 2 * n + 6,
        }
    }
}

/// A named block sequence with offsets: the layout of one observation vector.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ObsLayout {
    pub blocks: Vec<BlockSpan>,
    pub size: usize,
}

/// Where a block sits in the vector and what its slots are called.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlockSpan {
    pub block: ObsBlock,
    pub offset: usize,
    pub slots: Vec<String>,
}

impl ObsLayout {
    pub fn new(robot: &Robot, blocks: &[ObsBlock]) -> ObsLayout {
        let mut offset = 0;
        let blocks = blocks
            .iter()
            .map(|&block| {
                let slots = block.slots(robot);
                debug_assert_eq!(slots.len(), block.size(robot));
                let span = BlockSpan {
                    block,
                    offset,
                    slots,
                };
                offset += span.slots.len();
                span
            })
            .collect();
        ObsLayout {
            blocks,
            size: offset,
        }
    }

    /// All slot names in order.
    pub fn slot_names(&self) -> Vec<&str> {
        self.blocks
            .iter()
            .flat_map(|b| b.slots.iter().map(String::as_str))
            .collect()
    }
}
