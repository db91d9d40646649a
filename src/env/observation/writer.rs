use rand_chacha::ChaCha8Rng;

use super::super::randomization::symmetric;

/// Writes one block's values in slot order: each value gets its uniform sensor noise (drawn
/// from the env's own stream, only where the amplitude is positive) and is clipped to the
/// observation bound.
pub struct ObsWriter<'a> {
    out: &'a mut [f32],
    next: usize,
    clip: f64,
    rng: &'a mut ChaCha8Rng,
}

impl<'a> ObsWriter<'a> {
    pub fn new(out: &'a mut [f32], clip: f64, rng: &'a mut ChaCha8Rng) -> ObsWriter<'a> {
        ObsWriter {
            out,
            next: 0,
            clip,
            rng,
        }
    }

    /// The next slot: `value` plus noise in [-noise, noise), clipped.
    pub fn put(&mut self, value: f64, noise: f64) {
        // Noise-free slots keep their value exactly (a -0.0 stays -0.0).
        let noisy = if noise > 0.0 {
            value + symmetric(self.rng, noise)
        } else {
            value
        };
        self.out[self.next] = noisy.clamp(-self.clip, self.clip) as f32;
        self.next += 1;
    }

    /// Lets `fill` write the next `n` slots directly, then adds noise to each and clips them.
    pub fn put_filled(&mut self, n: usize, noise: f64, fill: impl FnOnce(&mut [f32])) {
        let range = self.next..self.next + n;
        fill(&mut self.out[range.clone()]);
        for v in &mut self.out[range] {
            let noisy = *v as f64 + symmetric(self.rng, noise);
            *v = noisy.clamp(-self.clip, self.clip) as f32;
        }
        self.next += n;
    }

    /// Slots written so far.
    pub fn written(&self) -> usize {
        self.next
    }
}
