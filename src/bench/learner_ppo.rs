//! The `stage1` and `stage2` presets of `bench learner`: one PPO update of the actor-critic
//! that `gaitforge train` builds for a config (the same call as src/train/trainer.rs).

use std::time::Instant;

use anyhow::Context;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::{Value, json};

use super::learner::{ENVS, REPEATS, STEPS};
use super::stats::{median, round};
use crate::env::{EnvConfig, ObsBlock, ObsLayout, ObsShape};
use crate::nn::gaussian::DiagGaussian;
use crate::nn::init::standard_normal;
use crate::rl::{ActWorkspace, ActorCritic, ActorCriticConfig, Ppo, RolloutStorage};
use crate::robot::{RobotConfig, find_robot_config};
use crate::terrain::{HeightScan, ScanConfig};
use crate::train::TrainConfig;

/// Stage 1 as `gaitforge train` runs it without overrides: the training config's defaults
/// (hexapod, actor and critic observations of [`EnvConfig::default`], separate actor
/// [128, 128, 64] and critic [128, 256, 128] MLPs).
pub fn stage1_config() -> TrainConfig {
    TrainConfig::default()
}

/// Stage 2 (the paper's teacher, [`ActorCriticConfig::stage2`]) on the hexapod: actor and
/// critic both see o_p, the command, s_p and the height scan, in the order the default
/// encoders read them (292 values).
pub fn stage2_config() -> TrainConfig {
    let blocks = vec![
        ObsBlock::Proprio,
        ObsBlock::Commands,
        ObsBlock::Privileged,
        ObsBlock::HeightScan,
    ];
    TrainConfig {
        env: EnvConfig {
            actor_obs: blocks.clone(),
            critic_obs: blocks,
            ..EnvConfig::default()
        },
        policy: ActorCriticConfig::stage2(),
        ..TrainConfig::default()
    }
}

/// The network training builds for `cfg`: `ActorCritic::new(&cfg.policy, actor obs,
/// Some(critic obs), dof)` with the robot's observation layouts.
pub fn training_network(cfg: &TrainConfig) -> anyhow::Result<ActorCritic> {
    let path = find_robot_config(&cfg.robot)?;
    let robot = RobotConfig::from_path(&path)
        .with_context(|| format!("bench learner: robot {}", cfg.robot))?;
    // The default scan grid: the presets have no terrain file.
    let scan = HeightScan::new(&ScanConfig::default());
    let shape = ObsShape {
        robot: &robot,
        scan: &scan,
    };
    let obs_dim = ObsLayout::new(&shape, &cfg.env.actor_obs).size;
    let critic_dim = ObsLayout::new(&shape, &cfg.env.critic_obs).size;
    cfg.policy
        .validate_inputs(obs_dim)
        .context("bench learner: the preset's encoders")?;
    Ok(ActorCritic::new(
        &cfg.policy,
        obs_dim,
        Some(critic_dim),
        robot.joints.len(),
    ))
}

/// Synthetic rollout as in the PyTorch reference: observations (actor and critic) and actions
/// N(0, 1), old mu / log-prob / value from the current policy, advantages N(0, 1), returns =
/// V_old + N(0, 1).
pub fn synthetic_rollout(ac: &ActorCritic, envs: usize, steps: usize, seed: u64) -> RolloutStorage {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (od, cd, ad) = (ac.obs_dim(), ac.critic_obs_dim(), ac.act_dim());
    let mut s = RolloutStorage::new(steps, envs, od, cd, ad);
    let n = s.len();
    s.obs
        .iter_mut()
        .chain(s.critic_obs.iter_mut())
        .chain(s.actions.iter_mut())
        .for_each(|v| *v = standard_normal(&mut rng));
    let mut ws = ActWorkspace::default();
    let critic_obs = cd.map(|_| &s.critic_obs[..]);
    ac.evaluate(&s.obs, critic_obs, &mut ws, &mut s.mu, &mut s.values);
    let ls = ac.head.log_std(ac.params.values()).to_vec();
    for i in 0..n {
        s.log_std[i * ad..(i + 1) * ad].copy_from_slice(&ls);
        s.log_probs[i] = DiagGaussian::log_prob(
            &s.mu[i * ad..(i + 1) * ad],
            &ls,
            &s.actions[i * ad..(i + 1) * ad],
        );
        s.advantages[i] = standard_normal(&mut rng);
        s.returns[i] = s.values[i] + standard_normal(&mut rng);
    }
    s.mark_full();
    s
}

/// Times full PPO updates (`cfg.ppo`) of [`training_network`] after a one-epoch warm-up.
pub fn bench_ppo(cfg: &TrainConfig) -> anyhow::Result<Value> {
    let mut ac = training_network(cfg)?;
    let storage = synthetic_rollout(&ac, ENVS, STEPS, 1);
    let epochs = cfg.ppo.num_learning_epochs;
    let mut ppo = Ppo::new(cfg.ppo.clone(), &ac);
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    // Warm-up: one epoch (as the PyTorch reference does), then timed full updates.
    ppo.cfg.num_learning_epochs = 1;
    ppo.update(&mut ac, &storage, &mut rng);
    ppo.cfg.num_learning_epochs = epochs;
    let mut times = Vec::new();
    for _ in 0..REPEATS {
        let t = Instant::now();
        ppo.update(&mut ac, &storage, &mut rng);
        times.push(t.elapsed().as_secs_f64());
    }
    let sec = median(times.clone());
    let samples = storage.len();
    let macs =
        (ac.macs_per_sample() + ac.backward_macs_per_sample()) as f64 * (samples * epochs) as f64;
    Ok(json!({
        "samples": samples,
        "seconds_per_update": round(sec),
        "samples_per_s": (samples * epochs) as f64 / sec,
        "achieved_gflops": round(2.0 * macs / sec / 1e9),
        "update_seconds": times.iter().map(|&t| round(t)).collect::<Vec<_>>(),
        "epochs": epochs,
        "minibatches": ppo.cfg.num_mini_batches,
        "parameters": ac.params.len(),
        "robot": cfg.robot,
        "obs_dim": ac.obs_dim(),
        "critic_obs_dim": ac.critic_obs_dim(),
        "act_dim": ac.act_dim(),
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The presets build the networks the trainer builds: for the hexapod, stage 1 reads
    /// o_p 60 + command 3 + gait clock 12 (actor) and + s_p 42 (critic); stage 2 the paper's
    /// 292-value teacher observation. Parameter counts worked out by hand from the widths
    /// (weights + biases of every layer, plus one log-std per action).
    #[test]
    fn presets_build_the_training_networks() {
        let mlp = |sizes: &[usize]| -> usize { sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum() };
        let ac = training_network(&stage1_config()).unwrap();
        assert_eq!(
            (ac.obs_dim(), ac.critic_obs_dim(), ac.act_dim()),
            (75, Some(117), 18)
        );
        let stage1 = mlp(&[75, 128, 128, 64, 18]) + mlp(&[117, 128, 256, 128, 1]) + 18;
        assert_eq!(ac.params.len(), stage1);

        let ac = training_network(&stage2_config()).unwrap();
        assert_eq!(
            (ac.obs_dim(), ac.critic_obs_dim(), ac.act_dim()),
            (292, Some(292), 18)
        );
        let stage2 = mlp(&[187, 256, 128, 16])
            + mlp(&[42, 64, 32, 8])
            + mlp(&[16 + 8 + 63, 256, 128, 64, 18])
            + mlp(&[292, 512, 256, 128, 1])
            + 18;
        assert_eq!(ac.params.len(), stage2);
    }

    #[test]
    fn the_synthetic_rollout_fills_the_critic_observation() {
        let ac = training_network(&stage1_config()).unwrap();
        let s = synthetic_rollout(&ac, 4, 3, 7);
        assert_eq!(s.critic_obs.len(), 4 * 3 * 117);
        let mean = s.critic_obs.iter().map(|&v| v as f64).sum::<f64>() / s.critic_obs.len() as f64;
        assert!(mean.abs() < 0.3, "{mean}");
        assert!(s.critic_obs.iter().all(|v| v.is_finite() && *v != 0.0));
    }
}
