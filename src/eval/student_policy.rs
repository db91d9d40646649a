//! The LSTM student as a [`Policy`] (the memory of one env carried from step to step, cleared
//! when an episode ends) and as a [`BatchPolicy`] (one memory per env of a batch).

use super::{BatchPolicy, Policy, RecurrentState};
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

    fn batch(&self, envs: usize) -> Option<Box<dyn BatchPolicy>> {
        Some(Box::new(StudentBatch {
            runner: StudentRunner::new(&self.student, envs),
            student: self.student.clone(),
            done: vec![false; envs],
        }))
    }
}

/// The student driving a batch of envs, one LSTM state each.
struct StudentBatch {
    student: StudentPolicy,
    runner: StudentRunner,
    /// Scratch: the env to clear.
    done: Vec<bool>,
}

impl BatchPolicy for StudentBatch {
    fn act_all(&mut self, actor_obs: &[f32], actions: &mut [f32]) {
        self.runner.act(&self.student, actor_obs, actions, None);
    }

    fn reset_env(&mut self, i: usize) {
        self.done[i] = true;
        self.runner.reset(&self.done);
        self.done[i] = false;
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

    /// A batch of three envs acts as three students one env each, a reset clearing one env's
    /// memory only. The batch runs one LSTM over all rows, so agreement is to rounding.
    #[test]
    fn a_batch_acts_as_one_student_per_env() {
        let student = StudentPolicy::new(&tiny_student_config(), 4, 2);
        let single = StudentActor::new(student, None);
        let mut batch = single.batch(3).unwrap();
        let mut alone: Vec<StudentActor> = (0..3)
            .map(|_| StudentActor::new(single.student.clone(), None))
            .collect();
        for step in 0..6 {
            if step == 3 {
                batch.reset_env(1);
                alone[1].reset();
            }
            let obs: Vec<f32> = (0..12)
                .map(|k| ((k * 7 + step * 3) % 11) as f32 / 11.0 - 0.5)
                .collect();
            let mut together = [0f32; 6];
            batch.act_all(&obs, &mut together);
            for (e, policy) in alone.iter_mut().enumerate() {
                let mut a = [0f32; 2];
                policy.act(&obs[4 * e..4 * e + 4], &mut a);
                for j in 0..2 {
                    let d = (a[j] - together[2 * e + j]).abs();
                    assert!(
                        d < 1e-6,
                        "step {step} env {e}: {} vs {}",
                        a[j],
                        together[2 * e + j]
                    );
                }
            }
        }
    }
}
