//! The policy interface of evaluation, recording and playing: [`Policy`] maps one env's actor
//! observation to its action. Checkpoints, the LSTM student and the built-in controllers
//! implement it; [`ZeroPolicy`] and [`FnPolicy`] are fixed controllers for tests.

use crate::env::ObsLayout;

/// A controller for one env: observation in, action out.
///
/// Shapes: `actor_obs` is one row of [`crate::env::EnvBuffers::actor_obs`]
/// (`[actor_layout.size]`, the layout the policy was trained with); `actions` is
/// `[num_actions]`, in the robot's joint order, unscaled (the env multiplies by the action
/// scale and adds the nominal pose). A recurrent policy keeps its memory inside, shows it
/// through [`Policy::recurrent_state`], and clears it in [`Policy::reset`], which drivers call
/// whenever the env starts a new episode.
pub trait Policy {
    /// One step: reads the observation, writes the action, advances any memory.
    fn act(&mut self, actor_obs: &[f32], actions: &mut [f32]);

    /// Forgets the memory of the episode that ended (no-op for a feed-forward policy).
    fn reset(&mut self) {}

    /// The observation layout the policy was trained on, when it was trained (checkpoints);
    /// drivers refuse an env that observes anything else. `None` for fixed controllers.
    fn observation_layout(&self) -> Option<&ObsLayout> {
        None
    }

    /// The memory carried between steps, for a recurrent policy (the LSTM student).
    fn recurrent_state(&self) -> Option<RecurrentState<'_>> {
        None
    }

    /// Whether each action depends on its observation alone (no memory, no clock): such a
    /// policy may act for many envs in turn. `false` unless a policy says so.
    fn is_memoryless(&self) -> bool {
        false
    }

    /// For a policy with memory that can act for many envs at once: `envs` copies of it, each
    /// with its own memory, starting cleared ([`BatchPolicy`]). `None` (the default) when it
    /// cannot; a driver then runs its envs one at a time.
    fn batch(&self, _envs: usize) -> Option<Box<dyn BatchPolicy>> {
        None
    }
}

/// A policy with memory acting for every env of a batch in one call, one memory per env: how
/// trials on many envs drive the LSTM student ([`Policy::batch`]).
pub trait BatchPolicy {
    /// `actor_obs` `[envs, size]` -> `actions` `[envs, num_actions]`; advances every env's
    /// memory.
    fn act_all(&mut self, actor_obs: &[f32], actions: &mut [f32]);

    /// Clears env `i`'s memory: a new episode or trial starts there.
    fn reset_env(&mut self, i: usize);
}

/// A recurrent policy's memory between steps: an LSTM's hidden and cell states, each
/// `[layers * hidden]`, layer-major.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RecurrentState<'a> {
    pub h: &'a [f32],
    pub c: &'a [f32],
}

/// All-zero actions: the PD controllers hold the nominal pose, the robot stands still.
#[derive(Debug, Clone, Copy, Default)]
pub struct ZeroPolicy;

impl Policy for ZeroPolicy {
    fn act(&mut self, _actor_obs: &[f32], actions: &mut [f32]) {
        actions.fill(0.0);
    }
    fn is_memoryless(&self) -> bool {
        true
    }
}

/// A closure as a policy: `f(step, actor_obs, actions)`, `step` counting from 0 since the last
/// reset.
pub struct FnPolicy<F: FnMut(u64, &[f32], &mut [f32])> {
    f: F,
    step: u64,
}

impl<F: FnMut(u64, &[f32], &mut [f32])> FnPolicy<F> {
    pub fn new(f: F) -> FnPolicy<F> {
        FnPolicy { f, step: 0 }
    }
}

impl<F: FnMut(u64, &[f32], &mut [f32])> Policy for FnPolicy<F> {
    fn act(&mut self, actor_obs: &[f32], actions: &mut [f32]) {
        (self.f)(self.step, actor_obs, actions);
        self.step += 1;
    }
    fn reset(&mut self) {
        self.step = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn zero_and_closure_policies() {
        let mut z = ZeroPolicy;
        let mut a = vec![1.0f32; 4];
        z.act(&[0.0; 3], &mut a);
        assert_eq!(a, vec![0.0; 4]);
        let mut f = FnPolicy::new(|step, _obs: &[f32], act: &mut [f32]| act.fill(step as f32));
        f.act(&[], &mut a);
        f.act(&[], &mut a);
        assert_eq!(a[0], 1.0);
        f.reset();
        f.act(&[], &mut a);
        assert_eq!(a[0], 0.0);
    }
}
