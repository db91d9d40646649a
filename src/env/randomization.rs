//! Domain randomization (the paper's table). Masses, payload and friction live in mjModel, so
//! they come from a pool of randomized model copies that envs draw from at reset; gains,
//! motor strength and the initial state are per env.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::RandomizationConfig;
use crate::mj::Model;
use crate::robot::Robot;

/// One randomized copy of the model and the values it was drawn with (they go into the
/// privileged observation).
#[derive(Debug)]
pub struct ModelVariant {
    pub model: Model,
    /// Ground friction coefficient.
    pub friction: f64,
    /// Payload on the base, kg.
    pub payload: f64,
    /// Payload position relative to the base's centre of mass, m.
    pub payload_offset: [f64; 3],
}

fn uniform(rng: &mut ChaCha8Rng, range: [f64; 2]) -> f64 {
    if range[1] > range[0] {
        rng.random_range(range[0]..range[1])
    } else {
        range[0]
    }
}

/// World-body geoms (floor, terrain): the ground whose friction is randomized.
pub fn ground_geoms(model: &Model) -> Vec<usize> {
    (0..model.ngeom())
        .filter(|&g| model.geom_bodyid()[g] == 0)
        .collect()
}

/// Builds `cfg.model_pool` randomized copies of `robot.model` (one unchanged copy when
/// randomization is off). Each copy's draws come from its own stream of `seed`.
pub fn build_model_pool(robot: &Robot, cfg: &RandomizationConfig, seed: u64) -> Vec<ModelVariant> {
    let ground = ground_geoms(&robot.model);
    let nominal_friction = ground
        .first()
        .map_or(1.0, |&g| robot.model.geom_friction()[3 * g]);
    if !cfg.enabled {
        return vec![ModelVariant {
            model: robot.model.clone(),
            friction: nominal_friction,
            payload: 0.0,
            payload_offset: [0.0; 3],
        }];
    }
    (0..cfg.model_pool.max(1))
        .map(|i| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x6d6f_6465_6c00_0000 ^ i as u64);
            randomized_copy(robot, cfg, &ground, &mut rng)
        })
        .collect()
}

fn randomized_copy(
    robot: &Robot,
    cfg: &RandomizationConfig,
    ground: &[usize],
    rng: &mut ChaCha8Rng,
) -> ModelVariant {
    let mut model = robot.model.clone();
    // Link masses (every robot body); inertia scales with mass at fixed geometry.
    let robot_bodies: Vec<usize> = (1..model.nbody())
        .filter(|&b| model.body_rootid()[b] as usize == robot.base_body)
        .collect();
    for &b in &robot_bodies {
        let s = uniform(rng, cfg.link_mass);
        model.body_mass_mut()[b] *= s;
        for k in 0..3 {
            model.body_inertia_mut()[3 * b + k] *= s;
        }
    }
    // Payload: a point mass near the base's centre of mass. The centre of mass moves toward
    // it; the principal inertia gains the point mass's parallel-axis terms (off-diagonal
    // terms are neglected: offsets are small against the trunk).
    let payload = uniform(rng, cfg.payload_mass);
    let offset = [0, 1, 2].map(|_| uniform(rng, [-cfg.payload_offset, cfg.payload_offset]));
    let b = robot.base_body;
    let m = model.body_mass()[b];
    let share = payload / (m + payload);
    for (k, x) in offset.iter().enumerate() {
        model.body_ipos_mut()[3 * b + k] += share * x;
    }
    let d2: f64 = offset.iter().map(|x| x * x).sum();
    let reduced = m * payload / (m + payload);
    for (k, x) in offset.iter().enumerate() {
        model.body_inertia_mut()[3 * b + k] += reduced * (d2 - x * x);
    }
    model.body_mass_mut()[b] = m + payload;
    // Ground friction: the ground geoms have priority, so their coefficient is the contact's.
    let friction = uniform(rng, cfg.friction);
    for &g in ground {
        model.geom_friction_mut()[3 * g] = friction;
    }
    model.recompute_constants();
    ModelVariant {
        model,
        friction,
        payload,
        payload_offset: offset,
    }
}

/// Per-env actuator randomization.
#[derive(Debug, Clone, PartialEq)]
pub struct GainDraw {
    pub kp_scale: f64,
    pub kd_scale: f64,
    /// Per joint.
    pub motor_strength: Vec<f64>,
}

impl GainDraw {
    pub fn nominal(dof: usize) -> GainDraw {
        GainDraw {
            kp_scale: 1.0,
            kd_scale: 1.0,
            motor_strength: vec![1.0; dof],
        }
    }

    /// Draws into `self` without allocating.
    pub fn sample(&mut self, cfg: &RandomizationConfig, rng: &mut ChaCha8Rng) {
        if !cfg.enabled {
            self.kp_scale = 1.0;
            self.kd_scale = 1.0;
            self.motor_strength.fill(1.0);
            return;
        }
        self.kp_scale = uniform(rng, cfg.kp);
        self.kd_scale = uniform(rng, cfg.kd);
        for s in self.motor_strength.iter_mut() {
            *s = uniform(rng, cfg.motor_strength);
        }
    }
}

/// A uniform draw in [-a, a] (0 when a is 0).
pub fn symmetric(rng: &mut ChaCha8Rng, a: f64) -> f64 {
    if a > 0.0 {
        rng.random_range(-a..a)
    } else {
        0.0
    }
}

/// A uniform draw in `range`.
pub fn draw(rng: &mut ChaCha8Rng, range: [f64; 2]) -> f64 {
    uniform(rng, range)
}
