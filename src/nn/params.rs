//! Named parameter tensors in one flat f32 buffer.
//!
//! Every network's parameters live in a [`ParamStore`]: one contiguous `Vec<f32>` plus a list of
//! named tensors (PyTorch state-dict names such as `actor.0.weight`) with shapes and offsets.
//! Gradients, Adam moments and per-thread gradient shards are flat buffers of the same length,
//! indexed by the same [`TensorId`]s, so the optimizer, the global gradient-norm clip and the
//! shard reduction are loops over one slice, and a checkpoint is a walk over the tensor list.
//!
//! Tensors are stored row-major in PyTorch's layout: a `torch.nn.Linear` weight is
//! `[out, in]`; allocation order is the buffer order, which lets two layers that read the same
//! input be allocated back to back and multiplied as one stacked matrix (see `MlpPair`).

use std::ops::Range;

/// Where a tensor lives inside a [`ParamStore`]'s flat buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct TensorId {
    offset: usize,
    len: usize,
}

impl TensorId {
    /// The tensor's element range in the flat buffer.
    #[inline]
    pub fn range(self) -> Range<usize> {
        self.offset..self.offset + self.len
    }

    /// Number of elements.
    #[inline]
    pub fn len(self) -> usize {
        self.len
    }

    /// True for a tensor with no elements.
    #[inline]
    pub fn is_empty(self) -> bool {
        self.len == 0
    }

    /// First element's index in the flat buffer.
    #[inline]
    pub fn offset(self) -> usize {
        self.offset
    }

    /// An id covering `self` and the tensor allocated right after it (a stacked matrix).
    /// Panics if `next` does not start where `self` ends.
    pub fn join(self, next: TensorId) -> TensorId {
        assert_eq!(
            self.offset + self.len,
            next.offset,
            "tensor join: tensors are not adjacent"
        );
        TensorId {
            offset: self.offset,
            len: self.len + next.len,
        }
    }

    /// The tensor's slice of a flat buffer (parameters, gradients, moments).
    #[inline]
    pub fn of(self, flat: &[f32]) -> &[f32] {
        &flat[self.range()]
    }

    /// The tensor's mutable slice of a flat buffer.
    #[inline]
    pub fn of_mut(self, flat: &mut [f32]) -> &mut [f32] {
        &mut flat[self.range()]
    }
}

/// A named tensor: PyTorch state-dict name, row-major shape, place in the buffer.
#[derive(Clone, Debug, PartialEq)]
pub struct TensorSpec {
    /// State-dict name, e.g. `actor.0.weight` or `memory.weight_hh_l2`.
    pub name: String,
    /// Row-major shape (PyTorch's).
    pub shape: Vec<usize>,
    /// Where the values are.
    pub id: TensorId,
    /// L2 weight decay applied by Adam to this tensor (PyTorch `Adam(weight_decay=...)`).
    pub weight_decay: f32,
}

/// Flat storage of named parameter tensors.
#[derive(Clone, Debug, Default)]
pub struct ParamStore {
    specs: Vec<TensorSpec>,
    values: Vec<f32>,
}

impl ParamStore {
    /// An empty store.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends a zero tensor. Panics if `name` is already taken or the shape is empty.
    pub fn alloc(&mut self, name: impl Into<String>, shape: &[usize]) -> TensorId {
        let name = name.into();
        assert!(
            self.find(&name).is_none(),
            "parameter store: tensor `{name}` allocated twice"
        );
        assert!(
            !shape.is_empty(),
            "parameter store: tensor `{name}` has no shape"
        );
        let len = shape.iter().product();
        let id = TensorId {
            offset: self.values.len(),
            len,
        };
        self.values.resize(self.values.len() + len, 0.0);
        self.specs.push(TensorSpec {
            name,
            shape: shape.to_vec(),
            id,
            weight_decay: 0.0,
        });
        id
    }

    /// Number of scalar parameters.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True when no tensor was allocated.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// All values, in allocation order.
    pub fn values(&self) -> &[f32] {
        &self.values
    }

    /// All values, mutable.
    pub fn values_mut(&mut self) -> &mut [f32] {
        &mut self.values
    }

    /// One tensor's values.
    pub fn get(&self, id: TensorId) -> &[f32] {
        id.of(&self.values)
    }

    /// One tensor's values, mutable.
    pub fn get_mut(&mut self, id: TensorId) -> &mut [f32] {
        id.of_mut(&mut self.values)
    }

    /// The tensor list, in allocation order.
    pub fn specs(&self) -> &[TensorSpec] {
        &self.specs
    }

    /// Looks a tensor up by name.
    pub fn find(&self, name: &str) -> Option<&TensorSpec> {
        self.specs.iter().find(|s| s.name == name)
    }

    /// Sets the Adam weight decay of every tensor whose name starts with `prefix`.
    pub fn set_weight_decay(&mut self, prefix: &str, weight_decay: f32) {
        for s in self.specs.iter_mut().filter(|s| s.name.starts_with(prefix)) {
            s.weight_decay = weight_decay;
        }
    }

    /// A zero buffer the size of the store (a gradient or a moment).
    pub fn zeros_like(&self) -> Vec<f32> {
        vec![0.0; self.values.len()]
    }

    /// Copies every tensor of `src` whose name, after replacing the prefix `from` by `to`,
    /// exists here with the same shape (e.g. the teacher's `actor.` low-level net into the
    /// student's `low_level.`). Returns how many tensors were copied; panics on a shape mismatch.
    pub fn copy_prefixed(&mut self, src: &ParamStore, from: &str, to: &str) -> usize {
        let mut copied = 0;
        for s in src.specs.iter().filter(|s| s.name.starts_with(from)) {
            let name = format!("{to}{}", &s.name[from.len()..]);
            let Some(d) = self.find(&name).cloned() else {
                continue;
            };
            assert_eq!(
                d.shape, s.shape,
                "copy `{}` -> `{name}`: shapes differ",
                s.name
            );
            self.get_mut(d.id).copy_from_slice(src.get(s.id));
            copied += 1;
        }
        copied
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn alloc_is_contiguous_in_order() {
        let mut p = ParamStore::new();
        let a = p.alloc("a.weight", &[3, 2]);
        let b = p.alloc("b.weight", &[4, 2]);
        assert_eq!(a.range(), 0..6);
        assert_eq!(b.range(), 6..14);
        assert_eq!(p.len(), 14);
        p.get_mut(b)[0] = 2.0;
        assert_eq!(p.values()[6], 2.0);
        p.set_weight_decay("b.", 0.1);
        assert_eq!(p.find("b.weight").unwrap().weight_decay, 0.1);
        assert_eq!(p.find("a.weight").unwrap().weight_decay, 0.0);
    }

    #[test]
    #[should_panic(expected = "allocated twice")]
    fn duplicate_names_are_refused() {
        let mut p = ParamStore::new();
        p.alloc("x", &[1]);
        p.alloc("x", &[1]);
    }
}
