//! Trials in parallel: every env of one [`VecEnv`] runs one trial at a time, placed at the
//! trial's start ([`VecEnv::reset_at`]), held to its command, and driven until its base
//! reaches the goal, it falls, or its time runs out; then the env takes the next trial. The
//! shared loop of `eval stairs` and `eval terrain` (docs/eval.md).

use super::clips::{ClipId, Clips};
use super::{EvalError, Policy};
use crate::env::VecEnv;

use super::measure::{foot_contacts, foot_face_pushes};

/// Where a trial succeeds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Goal {
    /// The base's world x at or beyond this, m.
    PastX(f64),
    /// The base's world xy at least `distance` m from `centre`.
    AwayFrom { centre: [f64; 2], distance: f64 },
}

impl Goal {
    /// Whether a base at world `base` has reached the goal.
    pub fn reached(&self, base: [f64; 3]) -> bool {
        match *self {
            Goal::PastX(x) => base[0] >= x,
            Goal::AwayFrom { centre, distance } => {
                (base[0] - centre[0]).hypot(base[1] - centre[1]) >= distance
            }
        }
    }
}

/// One trial: a start pose, a command held throughout, a time limit and a goal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trial {
    /// World x, y of the base and the ground height there (see [`VecEnv::reset_at`]).
    pub origin: [f64; 3],
    /// Base yaw at the start, rad.
    pub yaw: f64,
    /// vx, vy (m/s, yaw frame), yaw rate (rad/s).
    pub command: [f64; 3],
    pub time_limit_s: f64,
    pub goal: Goal,
}

/// How a trial ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TrialEnd {
    /// The base reached the goal.
    Success,
    /// The episode ended first: a termination (tilt, base contact) or a physics blow-up.
    Fall,
    /// Neither within the time limit.
    Timeout,
}

impl TrialEnd {
    /// `success`, `fall` or `timeout`, as reports and CSV files spell it.
    pub fn name(self) -> &'static str {
        match self {
            TrialEnd::Success => "success",
            TrialEnd::Fall => "fall",
            TrialEnd::Timeout => "timeout",
        }
    }
}

/// What one trial did, one sample per policy step after the step (the falling step is not
/// sampled: the env has already reset).
#[derive(Debug, Clone, PartialEq)]
pub struct TrialOutcome {
    pub end: TrialEnd,
    /// Policy steps the trial ran.
    pub steps: usize,
    /// `[feet][samples]`: foot force above the contact threshold.
    pub contact: Vec<Vec<bool>>,
    /// Base position, world, per sample.
    pub base: Vec<[f64; 3]>,
    /// `[feet][samples]`: the foot pushes into a riser or another steep face (its contact force
    /// more than [`FACE_PUSH_RATIO`] times as horizontal as vertical).
    pub face_push: Vec<Vec<bool>>,
}

/// A foot in contact whose horizontal force exceeds this many times its vertical one pushes
/// into a steep face: on flat ground the friction cone keeps the ratio at most the friction
/// coefficient (1 on the shipped robots' ground), while the face of a 0.10 m riser on a 0.025 m
/// grid rises at 4 to 1 (docs/eval.md, "eval stairs").
pub const FACE_PUSH_RATIO: f64 = 2.0;

/// Runs `trials` on every env of `env` (built with [`super::evaluation_config`] and the
/// batch size as `num_envs`) and returns their outcomes in order. Each step the policy acts
/// for every busy env in turn, so one policy serves the whole batch: that needs a policy
/// without memory ([`Policy::is_memoryless`]), or one that acts as a batch with a memory per
/// env ([`Policy::batch`]), unless the env has a single env. Refuses a
/// policy trained on another observation layout. `contact_threshold` is in N. The outcomes do
/// not depend on the env's thread count.
pub fn run_trials(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    trials: &[Trial],
    contact_threshold: f64,
) -> Result<Vec<TrialOutcome>, EvalError> {
    run_trials_filmed(env, policy, trials, contact_threshold, None)
}

/// Trials to film: the trial's index in the list, and its clip's name.
pub type FilmedTrials<'a> = (&'a mut Clips, &'a [(usize, String)]);

/// As [`run_trials`], filming the listed trials, each from its start to its end, in the env
/// that runs it.
pub fn run_trials_filmed(
    env: &mut VecEnv,
    policy: &mut dyn Policy,
    trials: &[Trial],
    contact_threshold: f64,
    mut film: Option<FilmedTrials<'_>>,
) -> Result<Vec<TrialOutcome>, EvalError> {
    if let Some(reason) = policy.observation_layout().and_then(|trained| {
        trained.first_difference(&env.actor_layout, ["in training", "in this env"])
    }) {
        return Err(EvalError::Layout { reason });
    }
    let n = env.num_envs();
    // A policy with memory acts for many envs as a batch, one memory per env.
    let mut batch = if n > 1 && !policy.is_memoryless() {
        Some(policy.batch(n).ok_or(EvalError::SharedMemory { envs: n })?)
    } else {
        None
    };
    let (na, size) = (env.num_actions(), env.actor_layout.size);
    let feet = env.robot().feet.len();
    let dt = env.policy_dt();
    let mut outcomes: Vec<Option<TrialOutcome>> = vec![None; trials.len()];
    // Per env: the trial it runs and what it has recorded so far.
    let mut busy: Vec<Option<(usize, TrialOutcome)>> = vec![None; n];
    let mut filming: Vec<Option<ClipId>> = vec![None; n];
    let mut next = 0;
    let mut actions = vec![0.0f32; n * na];
    loop {
        for (i, slot) in busy.iter_mut().enumerate() {
            if slot.is_none() && next < trials.len() {
                let t = &trials[next];
                env.reset_at(i, t.origin, t.yaw);
                env.set_command(i, t.command);
                if n == 1 {
                    policy.reset();
                } else if let Some(b) = batch.as_mut() {
                    b.reset_env(i);
                }
                *slot = Some((
                    next,
                    TrialOutcome {
                        end: TrialEnd::Timeout,
                        steps: 0,
                        contact: vec![Vec::new(); feet],
                        base: Vec::new(),
                        face_push: vec![Vec::new(); feet],
                    },
                ));
                if let Some((clips, list)) = film.as_mut()
                    && let Some((_, name)) = list.iter().find(|(t, _)| *t == next)
                {
                    filming[i] = Some(clips.begin(env, i, name)?);
                }
                next += 1;
            }
        }
        if busy.iter().all(Option::is_none) {
            break;
        }
        if let Some(b) = batch.as_mut() {
            b.act_all(&env.buffers.actor_obs[..n * size], &mut actions);
        }
        for (i, slot) in busy.iter().enumerate() {
            let act = &mut actions[i * na..(i + 1) * na];
            if slot.is_none() {
                // Idle after the last trials: stand.
                act.fill(0.0);
            } else if batch.is_none() {
                policy.act(&env.buffers.actor_obs[i * size..(i + 1) * size], act);
            }
        }
        env.step(&actions);
        if let Some((clips, _)) = film.as_mut() {
            for id in filming.iter().flatten() {
                clips.step(*id, env, dt)?;
            }
        }
        for (i, slot) in busy.iter_mut().enumerate() {
            let Some((index, record)) = slot else {
                continue;
            };
            let t = &trials[*index];
            record.steps += 1;
            let end = if env.buffers.dones[i] {
                // Evaluation episodes never time out in practice (`evaluation_config`).
                Some(if env.buffers.timeouts[i] {
                    TrialEnd::Timeout
                } else {
                    TrialEnd::Fall
                })
            } else {
                let s = env.state(i);
                for (series, on) in record
                    .contact
                    .iter_mut()
                    .zip(foot_contacts(s, contact_threshold))
                {
                    series.push(on);
                }
                for (series, on) in record.face_push.iter_mut().zip(foot_face_pushes(
                    s,
                    contact_threshold,
                    FACE_PUSH_RATIO,
                )) {
                    series.push(on);
                }
                record.base.push(s.base_pos);
                if t.goal.reached(s.base_pos) {
                    Some(TrialEnd::Success)
                } else if record.steps as f64 * dt >= t.time_limit_s - 1e-9 {
                    Some(TrialEnd::Timeout)
                } else {
                    None
                }
            };
            if let Some(end) = end {
                if let (Some((clips, _)), Some(id)) = (film.as_mut(), filming[i].take()) {
                    clips.end(id)?;
                }
                let (index, mut record) = slot.take().expect("a busy env");
                record.end = end;
                outcomes[index] = Some(record);
            }
        }
    }
    Ok(outcomes
        .into_iter()
        .map(|o| o.expect("every trial ran"))
        .collect())
}

/// The fraction of `outcomes` that succeeded (0 for none).
pub fn success_fraction(outcomes: &[&TrialOutcome]) -> f64 {
    let wins = outcomes
        .iter()
        .filter(|o| o.end == TrialEnd::Success)
        .count();
    wins as f64 / outcomes.len().max(1) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn goals_are_half_planes_and_circles() {
        assert!(Goal::PastX(2.0).reached([2.0, -5.0, 0.0]));
        assert!(!Goal::PastX(2.0).reached([1.999, 0.0, 9.0]));
        let away = Goal::AwayFrom {
            centre: [1.0, 1.0],
            distance: 5.0,
        };
        // A 3-4-5 triangle: exactly on the circle.
        assert!(away.reached([4.0, 5.0, 0.0]));
        assert!(!away.reached([4.0, 4.9, 0.0]));
    }
}
