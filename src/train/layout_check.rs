//! Whether a checkpoint's observation layouts are the env's, and if not, where they first part.

use std::path::Path;

use super::checkpoint::{TrainingCheckpoint, TrainingCheckpointError};
use crate::env::ObsLayout;

/// Fails, naming the checkpoint and the first difference, unless the checkpoint was trained on
/// the `actor` and `critic` layouts.
pub fn check_layouts(
    path: &Path,
    checkpoint: &TrainingCheckpoint,
    actor: &ObsLayout,
    critic: &ObsLayout,
) -> Result<(), TrainingCheckpointError> {
    let pairs = [
        ("actor", &checkpoint.observation_layout, actor),
        ("critic", &checkpoint.critic_layout, critic),
    ];
    for (which, saved, current) in pairs {
        if let Some(difference) =
            saved.first_difference(current, ["in the checkpoint", "in this config"])
        {
            return Err(TrainingCheckpointError::Layout {
                path: path.to_path_buf(),
                which,
                difference,
            });
        }
    }
    Ok(())
}
