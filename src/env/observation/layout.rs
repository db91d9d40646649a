use serde::{Deserialize, Serialize};

use super::{ObsBlock, ObsShape};

/// A named block sequence with offsets: the layout of one observation vector, as checkpoints
/// store it.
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

impl BlockSpan {
    /// The block's range in the vector.
    pub fn range(&self) -> std::ops::Range<usize> {
        self.offset..self.offset + self.slots.len()
    }
}

impl ObsLayout {
    /// `blocks` back to back, sized for `shape`.
    pub fn new(shape: &ObsShape, blocks: &[ObsBlock]) -> ObsLayout {
        let mut offset = 0;
        let blocks = blocks
            .iter()
            .map(|&block| {
                let span = BlockSpan {
                    block,
                    offset,
                    slots: block.slots(shape),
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

    /// Where `block` sits, if the layout has it.
    pub fn span(&self, block: ObsBlock) -> Option<&BlockSpan> {
        self.blocks.iter().find(|b| b.block == block)
    }

    /// The first way `self` and `other` differ, in words, or `None` when they are the same.
    /// `sides` names where each comes from, e.g. `["in the checkpoint", "in this config"]`.
    pub fn first_difference(&self, other: &ObsLayout, sides: [&str; 2]) -> Option<String> {
        let [ours, theirs] = sides;
        for (i, (a, b)) in self.blocks.iter().zip(&other.blocks).enumerate() {
            let what = format!("block {i} (`{}`)", a.block.name());
            if a.block != b.block {
                return Some(format!(
                    "block {i} is `{}` {ours}, `{}` {theirs}",
                    a.block.name(),
                    b.block.name()
                ));
            }
            if a.offset != b.offset {
                return Some(format!(
                    "{what} starts at {} {ours}, {} {theirs}",
                    a.offset, b.offset
                ));
            }
            if a.slots.len() != b.slots.len() {
                return Some(format!(
                    "{what} has {} slots {ours}, {} {theirs}",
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
                return Some(format!("{what} slot {j} is `{x}` {ours}, `{y}` {theirs}"));
            }
        }
        let (n, m) = (self.blocks.len(), other.blocks.len());
        if n != m {
            let (extra, side) = if n > m {
                (&self.blocks[m], ours)
            } else {
                (&other.blocks[n], theirs)
            };
            return Some(format!(
                "only {} has block {} (`{}`): {n} blocks {ours}, {m} {theirs}",
                side.trim_start_matches("in "),
                n.min(m),
                extra.block.name()
            ));
        }
        (self.size != other.size)
            .then(|| format!("size {} {ours}, {} {theirs}", self.size, other.size))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// As the training layer calls it.
    fn first_difference(saved: &ObsLayout, current: &ObsLayout) -> Option<String> {
        saved.first_difference(current, ["in the checkpoint", "in this config"])
    }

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
