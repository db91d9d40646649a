//! Observation blocks: each block's file owns its name, its slot names (and so its size, from
//! the robot and the scan grid) and the code that writes its values. The layout built from
//! them is what checkpoints store, so a policy is never fed a differently ordered vector.
//! Every block and slot is described in `docs/observations.md`.

mod amp_state;
mod block;
mod commands;
mod gait_clock;
mod height_scan;
mod input;
mod layout;
mod privileged;
mod proprio;
mod writer;

pub use block::ObsBlock;
pub use input::{ObsInput, ObsShape};
pub use layout::{BlockSpan, ObsLayout};
pub use writer::ObsWriter;
