//! PPO learns a small continuous-control task: a 2-D point mass steered to a random goal.
//!
//! Env: position p, goal g in [-1, 1]^2; action a in R^2 is a velocity command clipped to
//! [-1, 1]^2; p <- p + 0.1 a; reward -||p - g|| per step; observation p - g; episodes of 40
//! steps end by time-out (bootstrapped). The initial policy scores about -45 per episode;
//! the optimum is about -4 (trained: about -5.3). The test requires a deterministic-policy return above -8 after 60
//! PPO iterations of 64 envs x 24 steps (rsl_rl defaults otherwise), with fixed seeds.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use gaitforge::rl::{
    ActWorkspace, ActorCritic, ActorCriticConfig, PolicyOutput, Ppo, PpoConfig, RolloutStorage,
    StepRecord,
};

const ENVS: usize = 64;
const HORIZON: usize = 40;

struct PointMass {
    p: Vec<f32>,
    g: Vec<f32>,
    t: Vec<usize>,
    rng: ChaCha8Rng,
}

impl PointMass {
    fn new(seed: u64) -> Self {
        let mut s = Self {
            p: vec![0.0; 2 * ENVS],
            g: vec![0.0; 2 * ENVS],
            t: vec![0; ENVS],
            rng: ChaCha8Rng::seed_from_u64(seed),
        };
        for e in 0..ENVS {
            s.reset(e);
        }
        s
    }
    fn reset(&mut self, e: usize) {
        for k in 0..2 {
            self.p[2 * e + k] = self.rng.random_range(-1.0..1.0);
            self.g[2 * e + k] = self.rng.random_range(-1.0..1.0);
        }
        self.t[e] = 0;
    }
    fn obs(&self, out: &mut [f32]) {
        for ((o, p), g) in out.iter_mut().zip(&self.p).zip(&self.g) {
            *o = p - g;
        }
    }
    /// Steps all envs; returns (rewards, dones, timeouts); done envs are reset.
    fn step(&mut self, actions: &[f32], rewards: &mut [f32], dones: &mut [bool]) {
        for e in 0..ENVS {
            for k in 0..2 {
                self.p[2 * e + k] += 0.1 * actions[2 * e + k].clamp(-1.0, 1.0);
            }
            let dx = self.p[2 * e] - self.g[2 * e];
            let dy = self.p[2 * e + 1] - self.g[2 * e + 1];
            rewards[e] = -(dx * dx + dy * dy).sqrt();
            self.t[e] += 1;
            dones[e] = self.t[e] == HORIZON;
            if dones[e] {
                self.reset(e);
            }
        }
    }
}

fn evaluate(ac: &ActorCritic, seed: u64) -> f32 {
    let mut env = PointMass::new(seed);
    let mut ws = ActWorkspace::default();
    let (mut obs, mut mu, mut v) = (vec![0f32; 2 * ENVS], vec![0f32; 2 * ENVS], vec![0f32; ENVS]);
    let (mut r, mut d) = (vec![0f32; ENVS], vec![false; ENVS]);
    let mut total = 0.0;
    for _ in 0..HORIZON {
        env.obs(&mut obs);
        ac.evaluate(&obs, None, &mut ws, &mut mu, &mut v);
        env.step(&mu, &mut r, &mut d);
        total += r.iter().sum::<f32>();
    }
    total / ENVS as f32
}

#[test]
fn ppo_steers_a_point_mass_to_its_goal() {
    let cfg = ActorCriticConfig {
        actor_hidden: vec![32, 32],
        critic_hidden: vec![32, 32],
        seed: 1,
        ..Default::default()
    };
    let mut ac = ActorCritic::new(&cfg, 2, None, 2);
    let pcfg = PpoConfig {
        tile: 128,
        grad_shards: 4,
        ..Default::default()
    };
    let steps = pcfg.num_steps_per_env;
    let mut ppo = Ppo::new(pcfg.clone(), &ac);
    let mut storage = RolloutStorage::new(steps, ENVS, 2, None, 2);
    let mut env = PointMass::new(2);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut ws = ActWorkspace::default();
    let mut out = PolicyOutput::default();
    let (mut obs, mut r, mut d) = (vec![0f32; 2 * ENVS], vec![0f32; ENVS], vec![false; ENVS]);
    let before = evaluate(&ac, 99);
    for _ in 0..60 {
        for _ in 0..steps {
            env.obs(&mut obs);
            ac.act(&obs, None, &mut rng, &mut ws, &mut out);
            env.step(&out.actions, &mut r, &mut d);
            let rec = StepRecord {
                obs: &obs,
                critic_obs: None,
                actions: &out.actions,
                log_probs: &out.log_probs,
                values: &out.values,
                mu: &out.mu,
                log_std: &out.log_std,
                rewards: &r,
                dones: &d,
                timeouts: &d,
            };
            storage.add_step(rec).unwrap();
        }
        env.obs(&mut obs);
        let (mut mu, mut last) = (vec![0f32; 2 * ENVS], vec![0f32; ENVS]);
        ac.evaluate(&obs, None, &mut ws, &mut mu, &mut last);
        storage
            .compute_returns(&last, pcfg.gamma, pcfg.lam, true)
            .unwrap();
        ppo.update(&mut ac, &storage, &mut rng);
        storage.clear();
    }
    let after = evaluate(&ac, 99);
    eprintln!("point mass: return {before:.2} before, {after:.2} after training");
    assert!(
        after > -8.0,
        "return {after} (before training {before}); expected > -8"
    );
    assert!(before < -15.0, "untrained return {before} should be poor");
}
