//! Whether a checkpoint's observation layouts are the env's, and if not, where they first part.

use std::path::Path;

use super::checkpoint::{TrainingCheckpoint, TrainingCheckpointError};
use crate::env::{ObsBlock, ObsLayout};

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
        if let Some(difference) = first_difference(saved, current) {
            return Err(TrainingCheckpointError::Layout {
                path: path.to_path_buf(),
                which,
                difference,
            });
        }
    }
    Ok(())
}

/// The block's name as configs spell it (`height_scan`).
fn name(block: ObsBlock) -> String {
    serde_json::to_value(block)
        .ok()
        .and_then(|v| v.as_str().map(str::to_string))
        .unwrap_or_else(|| format!("{block:?}"))
}

/// The first way `saved` (the checkpoint's) and `current` (this config's) differ, in words.
pub fn first_difference(saved: &ObsLayout, current: &ObsLayout) -> Option<String> {
    for (i, (a, b)) in saved.blocks.iter().zip(&current.blocks).enumerate() {
        let what = format!("block {i} (`{}`)", name(a.block));
        if a.block != b.block {
            return Some(format!(
                "block {i} is `{}` in the checkpoint, `{}` in this config",
                name(a.block),
                name(b.block)
            ));
        }
        if a.offset != b.offset {
            return Some(format!(
                "{what} starts at {} in the checkpoint, {} in this config",
                a.offset, b.offset
            ));
        }
        if a.slots.len() != b.slots.len() {
            return Some(format!(
                "{what} has {} slots in the checkpoint, {} in this config",
                a.slots.len(),
                b.slots.len()
            ));
        }
        if let Some((j, (x, y))) = a
            .slots
            .iter()
            .zip(&b.slots)
            .enumerate()
            .find(|(_, (x, y))| x != y)
        {
            return Some(format!(
                "{what} slot {j} is `{x}` in the checkpoint, `{y}` in this config"
            ));
        }
    }
    let (n, m) = (saved.blocks.len(), current.blocks.len());
    if n != m {
        let (extra, side) = if n > m {
            (&saved.blocks[m], "only the checkpoint")
        } else {
            (&current.blocks[n], "only this config")
        };
        return Some(format!(
            "{side} has block {} (`{}`): {n} blocks in the checkpoint, {m} in this config",
            n.min(m),
            name(extra.block)
        ));
    }
    (saved.size != current.size).then(|| {
        format!(
            "size {} in the checkpoint, {} in this config",
            saved.size, current.size
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::BlockSpan;

    fn layout(blocks: &[(ObsBlock, &[&str])]) -> ObsLayout {
        let mut offset = 0;
        let blocks: Vec<BlockSpan> = blocks
            .iter()
            .map(|(block, slots)| {
                let span = BlockSpan {
                    block: *block,
                    offset,
                    slots: slots.iter().map(|s| s.to_string()).collect(),
                };
                offset += slots.len();
                span
            })
            .collect();
        ObsLayout {
            blocks,
            size: offset,
        }
    }

    #[test]
    fn names_the_first_differing_block_slot_or_size() {
        let base = layout(&[
            (ObsBlock::Commands, &["vx", "vy", "wz"]),
            (ObsBlock::GaitClock, &["s0", "c0"]),
        ]);
        assert_eq!(first_difference(&base, &base.clone()), None);

        let swapped = layout(&[
            (ObsBlock::GaitClock, &["s0", "c0"]),
            (ObsBlock::Commands, &["vx", "vy", "wz"]),
        ]);
        assert_eq!(
            first_difference(&base, &swapped).unwrap(),
            "block 0 is `commands` in the checkpoint, `gait_clock` in this config"
        );

        let renamed = layout(&[
            (ObsBlock::Commands, &["vx", "vy", "yaw"]),
            (ObsBlock::GaitClock, &["s0", "c0"]),
        ]);
        assert_eq!(
            first_difference(&base, &renamed).unwrap(),
            "block 0 (`commands`) slot 2 is `wz` in the checkpoint, `yaw` in this config"
        );

        let longer = layout(&[
            (ObsBlock::Commands, &["vx", "vy", "wz"]),
            (ObsBlock::GaitClock, &["s0", "c0"]),
            (ObsBlock::HeightScan, &["h0"]),
        ]);
        assert_eq!(
            first_difference(&base, &longer).unwrap(),
            "only this config has block 2 (`height_scan`): 2 blocks in the checkpoint, 3 in this config"
        );

        let mut resized = base.clone();
        resized.size = 6;
        assert_eq!(
            first_difference(&base, &resized).unwrap(),
            "size 5 in the checkpoint, 6 in this config"
        );
    }
}
