//! Whether a checkpoint's observation layouts are the env's, and if not, where they first part.

use std::path::Path;

use super::checkpoint::{TrainingCheckpoint, TrainingCheckpointError};
use crate::env::ObsLayout;
use crate::mj::TerrainCollider;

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

/// Fails, naming the checkpoint and both colliders, unless the checkpoint was trained with
/// `current` (a run continues on the contacts it started with).
pub fn check_collider(
    path: &Path,
    checkpoint: &TrainingCheckpoint,
    current: TerrainCollider,
) -> Result<(), TrainingCheckpointError> {
    if checkpoint.terrain_collider == current {
        return Ok(());
    }
    Err(TrainingCheckpointError::Collider {
        path: path.to_path_buf(),
        saved: checkpoint.terrain_collider,
        current,
    })
}
