//! `eval sim2sim`: physics the policy never trained on. Each setting changes one thing of the
//! evaluation env (integrator step, contact model, friction, payload, motor strength,
//! observation latency); `docs/eval.md` lists them with the reasons.

use serde::Serialize;

use std::collections::VecDeque;

use super::{BatchPolicy, Policy, RecurrentState};
use crate::env::{ConeChoice, EnvConfig, ObsLayout, RandomizationConfig};

/// One physics setting.
#[derive(Debug, Clone, Copy)]
pub struct Sim2SimSetting {
    /// Short name, as in tables and JSON.
    pub name: &'static str,
    /// What differs from training.
    pub description: &'static str,
    /// Policy steps the observation arrives late (0: none).
    pub latency_steps: usize,
    adjust: fn(&mut EnvConfig),
}

impl Sim2SimSetting {
    /// The evaluation env config `base` (already [`super::evaluation_config`]) under this
    /// setting.
    pub fn env_config(&self, base: &EnvConfig) -> EnvConfig {
        let mut cfg = base.clone();
        (self.adjust)(&mut cfg);
        cfg
    }
}

/// Randomization switched on with every range at its nominal value, so that one quantity can
/// be set alone: friction 1.0 (the shipped ground's), no payload, unit gains and strength, the
/// nominal start pose, no pushes, one model.
fn nominal_randomization() -> RandomizationConfig {
    RandomizationConfig {
        enabled: true,
        link_mass: [1.0, 1.0],
        payload_mass: [0.0, 0.0],
        payload_offset: 0.0,
        friction: [1.0, 1.0],
        motor_strength: [1.0, 1.0],
        kp: [1.0, 1.0],
        kd: [1.0, 1.0],
        initial_joint_pos: [1.0, 1.0],
        initial_base_vel: 0.0,
        push_interval_s: 0.0,
        max_push_vel: 0.0,
        model_pool: 1,
    }
}

/// The settings, the training one first.
pub fn sim2sim_settings() -> Vec<Sim2SimSetting> {
    fn training(_: &mut EnvConfig) {}
    fn fine_step(c: &mut EnvConfig) {
        // The same 20 ms policy step from 2 ms integration steps.
        let policy_dt = c.sim_dt * c.decimation as f64;
        c.sim_dt = 0.002;
        c.decimation = (policy_dt / c.sim_dt).round().max(1.0) as usize;
    }
    fn elliptic(c: &mut EnvConfig) {
        c.solver.cone = ConeChoice::Elliptic;
        c.solver.tolerance = 1e-10;
    }
    fn slippery(c: &mut EnvConfig) {
        c.randomization = RandomizationConfig {
            friction: [0.3, 0.3],
            ..nominal_randomization()
        };
    }
    fn grippy(c: &mut EnvConfig) {
        c.randomization = RandomizationConfig {
            friction: [1.5, 1.5],
            ..nominal_randomization()
        };
    }
    fn payload(c: &mut EnvConfig) {
        c.randomization = RandomizationConfig {
            payload_mass: [3.0, 3.0],
            payload_offset: 0.05,
            ..nominal_randomization()
        };
    }
    fn weak_motors(c: &mut EnvConfig) {
        c.randomization = RandomizationConfig {
            motor_strength: [0.8, 0.8],
            ..nominal_randomization()
        };
    }
    let s = |name, description, latency_steps, adjust| Sim2SimSetting {
        name,
        description,
        latency_steps,
        adjust,
    };
    vec![
        s(
            "training",
            "the training physics",
            0,
            training as fn(&mut EnvConfig),
        ),
        s("dt_0.002", "sim dt 0.002 s x decimation 10", 0, fine_step),
        s(
            "elliptic",
            "elliptic friction cones, solver tolerance 1e-10",
            0,
            elliptic,
        ),
        s("friction_0.3", "ground friction 0.3", 0, slippery),
        s("friction_1.5", "ground friction 1.5", 0, grippy),
        s(
            "payload_3kg",
            "3 kg on the base, centre up to 5 cm off per axis",
            0,
            payload,
        ),
        s("motor_0.8", "motor strength 0.8", 0, weak_motors),
        s(
            "latency_20ms",
            "observation 20 ms (one policy step) late",
            1,
            training,
        ),
    ]
}

/// A policy that sees each observation `delay` steps late (the first observation of an episode
/// stands in for the ones before it).
pub struct DelayedObservation<'a> {
    inner: &'a mut dyn Policy,
    delay: usize,
    queue: VecDeque<Vec<f32>>,
}

impl<'a> DelayedObservation<'a> {
    pub fn new(inner: &'a mut dyn Policy, delay: usize) -> Self {
        DelayedObservation {
            inner,
            delay,
            queue: Default::default(),
        }
    }
}

impl Policy for DelayedObservation<'_> {
    fn act(&mut self, actor_obs: &[f32], actions: &mut [f32]) {
        while self.queue.len() < self.delay {
            self.queue.push_back(actor_obs.to_vec());
        }
        self.queue.push_back(actor_obs.to_vec());
        let seen = self
            .queue
            .pop_front()
            .expect("the queue holds delay + 1 observations");
        self.inner.act(&seen, actions);
    }

    fn reset(&mut self) {
        self.queue.clear();
        self.inner.reset();
    }

    fn observation_layout(&self) -> Option<&ObsLayout> {
        self.inner.observation_layout()
    }

    fn recurrent_state(&self) -> Option<RecurrentState<'_>> {
        self.inner.recurrent_state()
    }

    /// Holds observations from step to step: never memoryless, even when `delay` is 0.
    fn is_memoryless(&self) -> bool {
        false
    }

    /// Batched when the inner policy is.
    fn batch(&self, envs: usize) -> Option<Box<dyn BatchPolicy>> {
        let inner = self.inner.batch(envs)?;
        Some(Box::new(DelayedBatch {
            inner,
            delay: self.delay,
            queues: vec![VecDeque::new(); envs],
            seen: Vec::new(),
        }))
    }
}

/// [`DelayedObservation`] over a batch: one queue of observations per env.
struct DelayedBatch {
    inner: Box<dyn BatchPolicy>,
    delay: usize,
    queues: Vec<VecDeque<Vec<f32>>>,
    /// Scratch: the observations the inner batch sees.
    seen: Vec<f32>,
}

impl BatchPolicy for DelayedBatch {
    fn act_all(&mut self, actor_obs: &[f32], actions: &mut [f32]) {
        let size = actor_obs.len() / self.queues.len().max(1);
        self.seen.clear();
        for (queue, obs) in self.queues.iter_mut().zip(actor_obs.chunks(size)) {
            while queue.len() < self.delay {
                queue.push_back(obs.to_vec());
            }
            queue.push_back(obs.to_vec());
            let seen = queue
                .pop_front()
                .expect("the queue holds delay + 1 observations");
            self.seen.extend_from_slice(&seen);
        }
        self.inner.act_all(&self.seen, actions);
    }

    fn reset_env(&mut self, i: usize) {
        self.queues[i].clear();
        self.inner.reset_env(i);
    }
}

/// One setting's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sim2SimRow {
    pub setting: String,
    pub description: String,
    /// Stair success up and down per height (the stair test's heights).
    pub stairs_up: Vec<f64>,
    pub stairs_down: Vec<f64>,
    /// RMS velocity-tracking errors over the measured part of `eval gait`'s commands on flat
    /// ground: planar velocity (m/s) and yaw rate (rad/s).
    pub lin_vel_rms_error: f64,
    pub yaw_rate_rms_error: f64,
    /// Falls during the tracking test.
    pub tracking_falls: u32,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::eval::FnPolicy;

    #[test]
    fn settings_change_one_thing_each() {
        let base = EnvConfig::default();
        let settings = sim2sim_settings();
        assert_eq!(settings[0].env_config(&base), base);
        let fine = settings[1].env_config(&base);
        assert_eq!((fine.sim_dt, fine.decimation), (0.002, 10));
        let slippery = settings[3].env_config(&base);
        assert_eq!(slippery.randomization.friction, [0.3, 0.3]);
        assert_eq!(slippery.randomization.motor_strength, [1.0, 1.0]);
        assert_eq!(settings[7].latency_steps, 1);
        let names: std::collections::BTreeSet<_> = settings.iter().map(|s| s.name).collect();
        assert_eq!(names.len(), settings.len());
    }

    #[test]
    fn a_delayed_policy_acts_on_the_previous_observation() {
        let mut seen = Vec::new();
        let mut inner = FnPolicy::new(|_, obs: &[f32], act: &mut [f32]| act[0] = obs[0]);
        let mut delayed = DelayedObservation::new(&mut inner, 1);
        let mut a = [0f32];
        for x in [1.0, 2.0, 3.0] {
            delayed.act(&[x], &mut a);
            seen.push(a[0]);
        }
        assert_eq!(seen, [1.0, 1.0, 2.0]);
        delayed.reset();
        delayed.act(&[7.0], &mut a);
        assert_eq!(a[0], 7.0);
    }
}
