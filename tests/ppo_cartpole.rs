//! PPO balances a MuJoCo cart-pole (tests/assets/cartpole.xml) for its full episode.
//!
//! Policy at 50 Hz (2 physics steps of 0.01 s); observation [x, theta, xdot, thetadot];
//! action: the motor control, clipped to [-1, 1] (10 N per unit); reward 1 - theta^2 - 0.01 x^2
//! per step; the episode terminates when |theta| > 0.4 rad or |x| > 1.8 m and times out after
//! 250 steps (5 s, bootstrapped). Starts: x, theta, velocities uniform in +-0.1. After 40 PPO
//! iterations of 64 envs x 24 steps (rsl_rl defaults, actor/critic [32, 32], fixed seeds), every
//! one of 32 evaluation episodes with the deterministic policy must last all 250 steps.

use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use gaitforge::mj::{Data, Model};
use gaitforge::rl::{
    ActWorkspace, ActorCritic, ActorCriticConfig, PolicyOutput, Ppo, PpoConfig, RolloutStorage,
    StepRecord,
};

const HORIZON: usize = 250;
const SUBSTEPS: usize = 2;

struct CartPole<'m> {
    model: &'m Model,
    data: Vec<Data>,
    t: Vec<usize>,
    rng: ChaCha8Rng,
}

impl<'m> CartPole<'m> {
    fn new(model: &'m Model, envs: usize, seed: u64) -> Self {
        let mut s = Self {
            model,
            data: (0..envs).map(|_| Data::new(model)).collect(),
            t: vec![0; envs],
            rng: ChaCha8Rng::seed_from_u64(seed),
        };
        for e in 0..envs {
            s.reset(e);
        }
        s
    }
    fn reset(&mut self, e: usize) {
        let d = &mut self.data[e];
        d.reset(self.model);
        for q in d.qpos_mut() {
            *q = self.rng.random_range(-0.1..0.1);
        }
        for v in d.qvel_mut() {
            *v = self.rng.random_range(-0.1..0.1);
        }
        self.t[e] = 0;
    }
    fn obs(&self, out: &mut [f32]) {
        for (e, d) in self.data.iter().enumerate() {
            let (q, v) = (d.qpos(), d.qvel());
            out[4 * e..4 * e + 4].copy_from_slice(&[
                q[0] as f32,
                q[1] as f32,
                v[0] as f32,
                v[1] as f32,
            ]);
        }
    }
    /// Steps every env; done envs are reset. Returns the number of terminations (not time-outs).
    fn step(
        &mut self,
        actions: &[f32],
        rewards: &mut [f32],
        dones: &mut [bool],
        timeouts: &mut [bool],
    ) -> usize {
        let mut failures = 0;
        for e in 0..self.data.len() {
            let d = &mut self.data[e];
            d.ctrl_mut()[0] = actions[e].clamp(-1.0, 1.0) as f64;
            for _ in 0..SUBSTEPS {
                d.step(self.model).unwrap();
            }
            let (x, th) = (d.qpos()[0], d.qpos()[1]);
            rewards[e] = (1.0 - th * th - 0.01 * x * x) as f32;
            self.t[e] += 1;
            let failed = th.abs() > 0.4 || x.abs() > 1.8;
            timeouts[e] = !failed && self.t[e] == HORIZON;
            dones[e] = failed || timeouts[e];
            failures += failed as usize;
            if dones[e] {
                self.reset(e);
            }
        }
        failures
    }
}

/// Episodes (one per env) that end by failure within the horizon, deterministic policy.
fn evaluate(ac: &ActorCritic, model: &Model, envs: usize) -> usize {
    let mut env = CartPole::new(model, envs, 123);
    let mut ws = ActWorkspace::default();
    let (mut obs, mut mu, mut v) = (vec![0f32; 4 * envs], vec![0f32; envs], vec![0f32; envs]);
    let (mut r, mut d, mut to) = (vec![0f32; envs], vec![false; envs], vec![false; envs]);
    let mut alive = vec![true; envs];
    for _ in 0..HORIZON {
        env.obs(&mut obs);
        ac.evaluate(&obs, None, &mut ws, &mut mu, &mut v);
        env.step(&mu, &mut r, &mut d, &mut to);
        for e in 0..envs {
            if d[e] && !to[e] {
                alive[e] = false;
            }
        }
    }
    alive.iter().filter(|a| !**a).count()
}

#[test]
fn ppo_balances_a_mujoco_cartpole_for_the_full_episode() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/assets/cartpole.xml");
    let model = Model::from_xml_path(&path).unwrap();
    let envs = 64;
    let cfg = ActorCriticConfig {
        actor_hidden: vec![32, 32],
        critic_hidden: vec![32, 32],
        seed: 1,
        ..Default::default()
    };
    let mut ac = ActorCritic::new(&cfg, 4, None, 1);
    let pcfg = PpoConfig {
        tile: 128,
        grad_shards: 4,
        ..Default::default()
    };
    let steps = pcfg.num_steps_per_env;
    let mut ppo = Ppo::new(pcfg.clone(), &ac);
    let mut storage = RolloutStorage::new(steps, envs, 4, None, 1);
    let mut env = CartPole::new(&model, envs, 2);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let mut ws = ActWorkspace::default();
    let mut out = PolicyOutput::default();
    let (mut obs, mut r, mut d, mut to) = (
        vec![0f32; 4 * envs],
        vec![0f32; envs],
        vec![false; envs],
        vec![false; envs],
    );
    let before = evaluate(&ac, &model, 32);
    for _ in 0..40 {
        for _ in 0..steps {
            env.obs(&mut obs);
            ac.act(&obs, None, &mut rng, &mut ws, &mut out);
            env.step(&out.actions, &mut r, &mut d, &mut to);
            storage
                .add_step(StepRecord {
                    obs: &obs,
                    critic_obs: None,
                    actions: &out.actions,
                    log_probs: &out.log_probs,
                    values: &out.values,
                    mu: &out.mu,
                    log_std: &out.log_std,
                    rewards: &r,
                    dones: &d,
                    timeouts: &to,
                })
                .unwrap();
        }
        env.obs(&mut obs);
        let (mut mu, mut last) = (vec![0f32; envs], vec![0f32; envs]);
        ac.evaluate(&obs, None, &mut ws, &mut mu, &mut last);
        storage
            .compute_returns(&last, pcfg.gamma, pcfg.lam, true)
            .unwrap();
        ppo.update(&mut ac, &storage, &mut rng);
        storage.clear();
    }
    let after = evaluate(&ac, &model, 32);
    eprintln!("cart-pole: {before}/32 episodes failed before training, {after}/32 after");
    assert!(
        before > 16,
        "the untrained policy should drop the pole ({before}/32 failed)"
    );
    assert_eq!(after, 0, "{after} of 32 episodes dropped the pole");
}
