//! The experience dataset D: trajectories of AMP states recorded from the stage-1 policy
//! (9.6 s of forward/backward/side/turn walking). Expert transitions (s_t, s_t+1) are
//! consecutive frames of one trajectory.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use thiserror::Error;

/// A malformed dataset.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum ExpertError {
    /// A trajectory's length is not a whole number of states.
    #[error("expert trajectory {index}: {values} values are not [frames x {state_dim}]")]
    Shape {
        /// Trajectory index.
        index: usize,
        /// Values given.
        values: usize,
        /// State size.
        state_dim: usize,
    },
    /// No trajectory has two frames.
    #[error("expert dataset has no transition (every trajectory needs at least 2 frames)")]
    Empty,
}

/// Expert trajectories, each `[frames, state_dim]` row-major.
#[derive(Clone, Debug)]
pub struct ExpertDataset {
    state_dim: usize,
    frames: Vec<f32>,
    /// Index of every frame that has a successor in its trajectory.
    starts: Vec<u32>,
}

impl ExpertDataset {
    /// Builds the dataset; errors on a malformed trajectory or when there is no transition.
    pub fn new(state_dim: usize, trajectories: &[Vec<f32>]) -> Result<Self, ExpertError> {
        let mut frames = Vec::new();
        let mut starts = Vec::new();
        for (index, t) in trajectories.iter().enumerate() {
            if !t.len().is_multiple_of(state_dim) {
                return Err(ExpertError::Shape {
                    index,
                    values: t.len(),
                    state_dim,
                });
            }
            let base = frames.len() / state_dim;
            let n = t.len() / state_dim;
            starts.extend((base..base + n.saturating_sub(1)).map(|i| i as u32));
            frames.extend_from_slice(t);
        }
        if starts.is_empty() {
            return Err(ExpertError::Empty);
        }
        Ok(Self {
            state_dim,
            frames,
            starts,
        })
    }

    /// State size.
    pub fn state_dim(&self) -> usize {
        self.state_dim
    }

    /// Number of transitions.
    pub fn len(&self) -> usize {
        self.starts.len()
    }

    /// Always false (construction refuses an empty dataset).
    pub fn is_empty(&self) -> bool {
        self.starts.is_empty()
    }

    /// Fills `idx` with uniform random transition indices.
    pub fn sample_indices(&self, rng: &mut ChaCha8Rng, idx: &mut [u32]) {
        for i in idx {
            *i = rng.random_range(0..self.starts.len() as u32);
        }
    }

    /// Transition `i` as (s_t, s_t+1).
    pub fn get(&self, i: usize) -> (&[f32], &[f32]) {
        let d = self.state_dim;
        let f = self.starts[i] as usize;
        (
            &self.frames[f * d..(f + 1) * d],
            &self.frames[(f + 1) * d..(f + 2) * d],
        )
    }

    /// All frames `[frames, state_dim]` (for initializing the normalizer).
    pub fn frames(&self) -> &[f32] {
        &self.frames
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn transitions_stay_inside_trajectories() {
        let d = ExpertDataset::new(
            2,
            &[
                vec![0.0, 0.0, 1.0, 1.0, 2.0, 2.0],
                vec![5.0, 5.0],
                vec![7.0, 7.0, 8.0, 8.0],
            ],
        )
        .unwrap();
        assert_eq!(d.len(), 3);
        assert_eq!(d.get(2), (&[7.0f32, 7.0][..], &[8.0f32, 8.0][..]));
        assert_eq!(
            ExpertDataset::new(2, &[vec![1.0]]).unwrap_err(),
            ExpertError::Shape {
                index: 0,
                values: 1,
                state_dim: 2
            }
        );
        assert_eq!(
            ExpertDataset::new(2, &[vec![1.0, 2.0]]).unwrap_err(),
            ExpertError::Empty
        );
    }
}
