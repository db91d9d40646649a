//! Replay buffer of policy transitions (s_t, s_t+1) for the discriminator: a ring of fixed
//! capacity, sampled uniformly with replacement (AMP_for_hardware's `ReplayBuffer`).
//!
//! Shapes: `insert` takes `[n, state_dim]` row-major for s_t and for s_t+1 (for envs that
//! reset, s_t+1 is the terminal state captured before the reset).

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

/// Ring buffer of transitions.
#[derive(Clone, Debug)]
pub struct ReplayBuffer {
    state_dim: usize,
    capacity: usize,
    len: usize,
    next: usize,
    states: Vec<f32>,
    next_states: Vec<f32>,
}

impl ReplayBuffer {
    /// Empty buffer of `capacity` transitions.
    pub fn new(state_dim: usize, capacity: usize) -> Self {
        assert!(state_dim > 0 && capacity > 0, "replay buffer: empty shape");
        Self {
            state_dim,
            capacity,
            len: 0,
            next: 0,
            states: vec![0.0; capacity * state_dim],
            next_states: vec![0.0; capacity * state_dim],
        }
    }

    /// Transitions stored.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True before the first insert.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// State size.
    pub fn state_dim(&self) -> usize {
        self.state_dim
    }

    /// Appends `n` transitions, overwriting the oldest when full.
    pub fn insert(&mut self, states: &[f32], next_states: &[f32]) {
        let d = self.state_dim;
        assert!(
            states.len() == next_states.len() && states.len().is_multiple_of(d),
            "replay buffer: {} / {} values are not two [n x {d}] arrays",
            states.len(),
            next_states.len()
        );
        for (s, s1) in states.chunks_exact(d).zip(next_states.chunks_exact(d)) {
            let k = self.next;
            self.states[k * d..(k + 1) * d].copy_from_slice(s);
            self.next_states[k * d..(k + 1) * d].copy_from_slice(s1);
            self.next = (k + 1) % self.capacity;
            self.len = (self.len + 1).min(self.capacity);
        }
    }

    /// Capacity in transitions.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The ring slot the next insert writes.
    pub fn next_slot(&self) -> usize {
        self.next
    }

    /// The stored transitions, `[len, state_dim]` each for s_t and s_t+1 (ring order).
    pub fn stored(&self) -> (&[f32], &[f32]) {
        let n = self.len * self.state_dim;
        (&self.states[..n], &self.next_states[..n])
    }

    /// Puts back what [`ReplayBuffer::stored`] and [`ReplayBuffer::next_slot`] gave (a
    /// checkpoint's buffer); refuses contents that do not fit this buffer.
    pub fn restore(
        &mut self,
        states: &[f32],
        next_states: &[f32],
        next: usize,
    ) -> Result<(), String> {
        let d = self.state_dim;
        let len = states.len() / d;
        if states.len() != next_states.len() || !states.len().is_multiple_of(d) {
            return Err(format!(
                "{} / {} values are not two [n x {d}] arrays",
                states.len(),
                next_states.len()
            ));
        }
        if len > self.capacity || next >= self.capacity || (len < self.capacity && next != len) {
            return Err(format!(
                "{len} transitions with the next slot at {next} do not fit a buffer of {}",
                self.capacity
            ));
        }
        self.states[..len * d].copy_from_slice(states);
        self.next_states[..len * d].copy_from_slice(next_states);
        self.len = len;
        self.next = next;
        Ok(())
    }

    /// Fills `idx` with uniform random transition indices.
    pub fn sample_indices(&self, rng: &mut ChaCha8Rng, idx: &mut [u32]) {
        assert!(self.len > 0, "replay buffer: sampling an empty buffer");
        for i in idx {
            *i = rng.random_range(0..self.len as u32);
        }
    }

    /// Transition `i` as (s_t, s_t+1).
    pub fn get(&self, i: usize) -> (&[f32], &[f32]) {
        let d = self.state_dim;
        (
            &self.states[i * d..(i + 1) * d],
            &self.next_states[i * d..(i + 1) * d],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn ring_overwrites_oldest() {
        let mut r = ReplayBuffer::new(1, 3);
        r.insert(&[1.0, 2.0], &[10.0, 20.0]);
        r.insert(&[3.0, 4.0], &[30.0, 40.0]);
        assert_eq!(r.len(), 3);
        assert_eq!(r.get(0), (&[4.0f32][..], &[40.0f32][..]));
        let (s, s1) = r.stored();
        let mut back = ReplayBuffer::new(1, 3);
        back.restore(s, s1, r.next_slot()).unwrap();
        assert_eq!((back.stored(), back.next_slot()), (r.stored(), 1));
        assert!(back.restore(&[1.0; 4], &[1.0; 4], 0).is_err());
        let mut idx = [0u32; 100];
        r.sample_indices(&mut ChaCha8Rng::seed_from_u64(0), &mut idx);
        assert!(idx.iter().all(|&i| i < 3));
    }
}
