use serde::{Deserialize, Serialize};

use super::{
    ObsInput, ObsShape, ObsWriter, amp_state, commands, gait_clock, height_scan, privileged,
    proprio,
};

/// An observation block; its file in `src/env/observation/` says what it holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObsBlock {
    /// o_p: base angular velocity, projected gravity, q - q0, qdot, previous action.
    Proprio,
    /// Velocity command vx, vy, yaw rate.
    Commands,
    /// sin and cos of each foot's gait phase (stage 1).
    GaitClock,
    /// s_p: what only the simulator knows (velocity, friction, forces, pushes, payload, gains).
    Privileged,
    /// i_e: the terrain height scan.
    HeightScan,
    /// The AMP state: q, qdot, base linear and angular velocity, unscaled.
    AmpState,
}

impl ObsBlock {
    pub const ALL: [ObsBlock; 6] = [
        ObsBlock::Proprio,
        ObsBlock::Commands,
        ObsBlock::GaitClock,
        ObsBlock::Privileged,
        ObsBlock::HeightScan,
        ObsBlock::AmpState,
    ];

    /// The block's name, as in configs and checkpoints.
    pub fn name(self) -> &'static str {
        match self {
            ObsBlock::Proprio => proprio::NAME,
            ObsBlock::Commands => commands::NAME,
            ObsBlock::GaitClock => gait_clock::NAME,
            ObsBlock::Privileged => privileged::NAME,
            ObsBlock::HeightScan => height_scan::NAME,
            ObsBlock::AmpState => amp_state::NAME,
        }
    }

    /// Slot names, in order; the block's size is their count.
    pub fn slots(self, shape: &ObsShape) -> Vec<String> {
        match self {
            ObsBlock::Proprio => proprio::slots(shape),
            ObsBlock::Commands => commands::slots(shape),
            ObsBlock::GaitClock => gait_clock::slots(shape),
            ObsBlock::Privileged => privileged::slots(shape),
            ObsBlock::HeightScan => height_scan::slots(shape),
            ObsBlock::AmpState => amp_state::slots(shape),
        }
    }

    /// Writes the block's values, in slot order.
    pub fn write(self, input: &ObsInput, w: &mut ObsWriter) {
        match self {
            ObsBlock::Proprio => proprio::write(input, w),
            ObsBlock::Commands => commands::write(input, w),
            ObsBlock::GaitClock => gait_clock::write(input, w),
            ObsBlock::Privileged => privileged::write(input, w),
            ObsBlock::HeightScan => height_scan::write(input, w),
            ObsBlock::AmpState => amp_state::write(input, w),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_the_serialized_names() {
        for block in ObsBlock::ALL {
            let json = serde_json::to_string(&block).unwrap();
            assert_eq!(json, format!("\"{}\"", block.name()));
        }
    }
}
