//! A trained actor-critic as a [`Policy`]: the Gaussian's mean action, no sampling.

use std::path::{Path, PathBuf};

use anyhow::Context;

use super::{CHECKPOINT_FILE, load_policy_checkpoint, read_training_metadata};
use crate::policy::Policy;
use crate::rl::{ActWorkspace, ActorCritic};
use crate::robot::robot_config_path;
use crate::verbs::PolicySource;

/// The deterministic policy of a training checkpoint.
pub struct CheckpointPolicy {
    ac: ActorCritic,
    ws: ActWorkspace,
    critic_zeros: Vec<f32>,
    mu: Vec<f32>,
    value: Vec<f32>,
}

impl Policy for CheckpointPolicy {
    fn act(&mut self, actor_obs: &[f32], actions: &mut [f32]) {
        // The critic's value is not needed to act; it reads zeros.
        self.ac.evaluate(
            actor_obs,
            Some(&self.critic_zeros),
            &mut self.ws,
            &mut self.mu,
            &mut self.value,
        );
        actions.copy_from_slice(&self.mu);
    }
}

/// A checkpoint file, or a run folder holding `checkpoint.safetensors`.
pub fn checkpoint_file(path: &Path) -> PathBuf {
    if path.is_dir() {
        path.join(CHECKPOINT_FILE)
    } else {
        path.to_path_buf()
    }
}

/// Loads a checkpoint into a [`PolicySource`]: the policy plus the robot and env config it
/// was trained with.
pub fn checkpoint_policy_source(path: &Path) -> anyhow::Result<PolicySource> {
    let file = checkpoint_file(path);
    let meta = read_training_metadata(&file)?;
    let (cfg, actor, critic) = (meta.config, meta.observation_layout, meta.critic_layout);
    let robot_config = robot_config_path(&cfg.robot);
    let actions = crate::robot::Robot::load(&robot_config)
        .with_context(|| format!("the checkpoint's robot {}", cfg.robot))?
        .dof();
    let mut ac = ActorCritic::new(&cfg.policy, actor.size, Some(critic.size), actions);
    load_policy_checkpoint(&file, &mut ac)?;
    Ok(PolicySource {
        policy: Box::new(CheckpointPolicy {
            ac,
            ws: ActWorkspace::default(),
            critic_zeros: vec![0.0; critic.size],
            mu: vec![0.0; actions],
            value: vec![0.0; 1],
        }),
        robot_config,
        env: cfg.env,
        name: file.display().to_string(),
    })
}
