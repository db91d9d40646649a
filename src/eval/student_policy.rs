//! The LSTM student as a [`Policy`]: the memory of one env carried from step to step, cleared
//! when an episode ends.

use super::{Policy, RecurrentState};
use crate::env::ObsLayout;
use crate::rl::student::{StudentPolicy, StudentRunner};

/// A student network driving one env.
pub struct StudentActor {
    student: StudentPolicy,
    runner: StudentRunner,
    layout: Option<ObsLayout>,
}

impl StudentActor {
    /// Starts with zero memory. `layout` is the observation layout the student was trained
    /// on, when known.
    pub fn new(student: StudentPolicy, layout: Option<ObsLayout>) -> StudentActor {
        let runner = StudentRunner::new(&student, 1);
        StudentActor {
            student,
            runner,
            layout,
        }
    }
}

impl Policy for StudentActor {
    fn act(&mut self, actor_obs: &[f32], actions: &mut [f32]) {
        self.runner.act(&self.student, actor_obs, actions, None);
    }

    fn reset(&mut self) {
        self.runner.reset(&[true]);
    }

    fn observation_layout(&self) -> Option<&ObsLayout> {
        self.layout.as_ref()
    }

    fn recurrent_state(&self) -> Option<RecurrentState<'_>> {
        let (h, c) = self.runner.state();
        Some(RecurrentState { h, c })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::student::policy::tiny_student_config;

    #[test]
    fn memory_changes_the_action_and_reset_forgets_it() {
        let mut p = StudentActor::new(StudentPolicy::new(&tiny_student_config(), 4, 2), None);
        let obs = [0.3f32, -0.2, 0.5, 0.7];
        let state_len = 2 * 4;
        let state = p.recurrent_state().unwrap();
        assert_eq!((state.h.len(), state.c.len()), (state_len, state_len));
        assert!(state.h.iter().chain(state.c).all(|v| *v == 0.0));

        let (mut first, mut second) = ([0f32; 2], [0f32; 2]);
        p.act(&obs, &mut first);
        assert!(p.recurrent_state().unwrap().c.iter().any(|v| *v != 0.0));
        p.act(&obs, &mut second);
        assert_ne!(
            first, second,
            "the same observation after a step acts on memory"
        );

        p.reset();
        let state = p.recurrent_state().unwrap();
        assert!(state.h.iter().chain(state.c).all(|v| *v == 0.0));
        let mut again = [0f32; 2];
        p.act(&obs, &mut again);
        assert_eq!(again.map(f32::to_bits), first.map(f32::to_bits));
    }
}
