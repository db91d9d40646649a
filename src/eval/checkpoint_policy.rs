//! A training checkpoint as a [`Policy`]: the actor's mean action, deterministic, without
//! running the critic.

use std::path::{Path, PathBuf};

use super::Policy;
use crate::env::ObsLayout;
use crate::rl::{AcTape, ActorCritic};
use crate::robot::{Robot, RobotError, robot_config_path};
use crate::train::{
    CHECKPOINT_FILE, TrainConfig, TrainingCheckpointError, load_policy_checkpoint,
    read_training_metadata,
};

/// Why a checkpoint could not become a policy.
#[derive(Debug, thiserror::Error)]
pub enum CheckpointPolicyError {
    #[error(transparent)]
    Checkpoint(#[from] Box<TrainingCheckpointError>),
    #[error("{}: the checkpoint's robot `{robot}`: {source}", file.display())]
    Robot {
        file: PathBuf,
        robot: String,
        #[source]
        source: Box<RobotError>,
    },
}

/// The deterministic policy of a training checkpoint.
pub struct CheckpointPolicy {
    ac: ActorCritic,
    tape: AcTape,
    layout: ObsLayout,
    config: TrainConfig,
    terrain_collider: crate::mj::TerrainCollider,
    file: PathBuf,
}

/// A checkpoint file, or a run folder holding `checkpoint.safetensors`.
pub fn checkpoint_file(path: &Path) -> PathBuf {
    if path.is_dir() {
        path.join(CHECKPOINT_FILE)
    } else {
        path.to_path_buf()
    }
}

impl CheckpointPolicy {
    /// Loads the actor-critic of a checkpoint file or run folder.
    pub fn load(path: &Path) -> Result<CheckpointPolicy, CheckpointPolicyError> {
        let file = checkpoint_file(path);
        let meta = read_training_metadata(&file).map_err(Box::new)?;
        let robot = &meta.config.robot;
        let actions = Robot::load(robot_config_path(robot))
            .map_err(|source| CheckpointPolicyError::Robot {
                file: file.clone(),
                robot: robot.clone(),
                source: Box::new(source),
            })?
            .dof();
        let (actor, critic) = (&meta.observation_layout, &meta.critic_layout);
        let mut ac = ActorCritic::new(&meta.config.policy, actor.size, Some(critic.size), actions);
        load_policy_checkpoint(&file, &mut ac).map_err(Box::new)?;
        Ok(CheckpointPolicy {
            tape: ac.tape(1),
            ac,
            layout: meta.observation_layout,
            config: meta.config,
            terrain_collider: meta.terrain_collider,
            file,
        })
    }

    /// The config the checkpoint was trained with (robot, env, networks).
    pub fn config(&self) -> &TrainConfig {
        &self.config
    }

    /// The terrain collider its training envs used (as the checkpoint recorded it).
    pub fn terrain_collider(&self) -> crate::mj::TerrainCollider {
        self.terrain_collider
    }

    /// The checkpoint file it was loaded from.
    pub fn file(&self) -> &Path {
        &self.file
    }

    /// The networks, as loaded.
    pub fn actor_critic(&self) -> &ActorCritic {
        &self.ac
    }

    /// The actor's observation layout.
    pub fn layout(&self) -> &ObsLayout {
        &self.layout
    }
}

impl Policy for CheckpointPolicy {
    fn act(&mut self, actor_obs: &[f32], actions: &mut [f32]) {
        self.ac.actor_mean(actor_obs, &mut self.tape, actions);
    }

    fn observation_layout(&self) -> Option<&ObsLayout> {
        Some(&self.layout)
    }

    /// The actor is a feed-forward network: its mean action depends on the observation only.
    fn is_memoryless(&self) -> bool {
        true
    }
}
