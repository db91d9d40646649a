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

    /// Why a policy trained on `self` cannot read observations laid out as `other`, naming the
    /// first block or slot that differs; `None` when they are the same.
    pub fn mismatch(&self, other: &ObsLayout) -> Option<String> {
        let names = |l: &ObsLayout| l.blocks.iter().map(|b| b.block.name()).collect::<Vec<_>>();
        if names(self) != names(other) {
            return Some(format!(
                "blocks [{}] against [{}]",
                names(self).join(", "),
                names(other).join(", ")
            ));
        }
        for (a, b) in self.blocks.iter().zip(&other.blocks) {
            if a.slots.len() != b.slots.len() {
                return Some(format!(
                    "block `{}` has {} slots against {}",
                    a.block.name(),
                    a.slots.len(),
                    b.slots.len()
                ));
            }
            if let Some((x, y)) = a.slots.iter().zip(&b.slots).find(|(x, y)| x != y) {
                return Some(format!(
                    "block `{}`: slot `{x}` against `{y}`",
                    a.block.name()
                ));
            }
        }
        None
    }
}
