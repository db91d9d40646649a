//! The policy a verb drives (a built-in fixed controller or a loaded checkpoint) with what it
//! was trained for. `--policy zero` and `--policy march` name the built-ins, which need no
//! checkpoint.

use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::env::{EnvConfig, VecEnv};
use crate::eval::{
    CheckpointPolicy, MarchPolicy, Policy, StudentActor, ZeroPolicy, checkpoint_file,
    evaluation_config,
};
use crate::robot::{Robot, find_robot_config};
use crate::train::distill::{STUDENT_KIND, load_student_policy, read_student_metadata};

/// A policy ready to drive, with what it was trained for.
pub struct PolicySource {
    pub policy: Box<dyn Policy>,
    /// The robot TOML the policy drives.
    pub robot_config: PathBuf,
    /// The env config it was trained with: its observation layout and scales are the ones the
    /// policy expects. The verbs derive their single-env settings from it
    /// ([`crate::eval::evaluation_config`]).
    pub env: EnvConfig,
    /// A label for logs and file metadata (the checkpoint path, or the built-in's name).
    pub name: String,
}

impl PolicySource {
    /// The one-env, noise-free env the policy is driven in (see
    /// [`crate::eval::evaluation_config`]), on `terrain` or the robot's flat floor.
    pub fn evaluation_env(&self, terrain: Option<&Path>) -> anyhow::Result<VecEnv> {
        let cfg = evaluation_config(&self.env);
        VecEnv::new(&self.robot_config, terrain, cfg, 1)
            .with_context(|| format!("building the evaluation env for {}", self.name))
    }
}

/// Names `--policy` accepts besides a checkpoint.
pub const BUILTIN_POLICIES: [&str; 2] = ["zero", "march"];

/// A built-in fixed controller for `robot` (a name or a TOML path): `zero` stands still at
/// the nominal pose, `march` marches in place on the robot's gait clock (5 cm foot lift).
/// `None` for any other name (a checkpoint path, for the caller to load).
pub fn builtin_policy(name: &str, robot: &str) -> anyhow::Result<Option<PolicySource>> {
    if !BUILTIN_POLICIES.contains(&name) {
        return Ok(None);
    }
    let robot_config = find_robot_config(robot)
        .with_context(|| format!("built-in policy `{name}` for robot `{robot}`"))?;
    let env = EnvConfig::default();
    let policy: Box<dyn Policy> = match name {
        "zero" => Box::new(ZeroPolicy),
        _ => {
            let r = Robot::load(&robot_config)
                .with_context(|| format!("built-in policy `{name}` for robot `{robot}`"))?;
            let dt = r.model.timestep() * env.decimation as f64;
            Box::new(
                MarchPolicy::new(&r, dt, 0.05)
                    .with_context(|| format!("posing robot `{robot}` for the march"))?,
            )
        }
    };
    Ok(Some(PolicySource {
        policy,
        robot_config,
        env,
        name: name.into(),
    }))
}

/// A checkpoint file or run folder as a [`PolicySource`], driving the robot it was trained on:
/// a training checkpoint's actor, or a student (`gaitforge distill`) with its memory.
/// `robot`, when the user named one, must be that robot.
pub fn checkpoint_source(path: &Path, robot: Option<&str>) -> anyhow::Result<PolicySource> {
    let file = checkpoint_file(path);
    let is_student = crate::checkpoint::load_metadata(&file).is_ok_and(|m| m.kind == STUDENT_KIND);
    if is_student {
        return student_source(&file, robot);
    }
    let policy = CheckpointPolicy::load(path)?;
    let robot_config = trained_robot(policy.file(), &policy.config().robot, robot)?;
    // Driven on the contacts it was trained on, unless the verb's --collider says otherwise.
    let mut env = policy.config().env.clone();
    env.terrain_collider = policy.terrain_collider().into();
    Ok(PolicySource {
        robot_config,
        env,
        name: policy.file().display().to_string(),
        policy: Box::new(policy),
    })
}

/// A student checkpoint, in the env settings it was distilled in.
fn student_source(file: &Path, robot: Option<&str>) -> anyhow::Result<PolicySource> {
    let state = read_student_metadata(file)?;
    let robot_config = trained_robot(file, &state.robot, robot)?;
    let actions = Robot::load(&robot_config)
        .with_context(|| format!("{}: the robot it was trained on", file.display()))?
        .dof();
    let (student, state) = load_student_policy(file, actions)?;
    let mut env = state.env.clone();
    env.terrain_collider = state.terrain_collider.into();
    Ok(PolicySource {
        robot_config,
        env,
        name: file.display().to_string(),
        policy: Box::new(StudentActor::new(student, Some(state.observation_layout))),
    })
}

/// The config of the robot `trained` that `file` drives; refuses another robot the user asked
/// for.
fn trained_robot(file: &Path, trained: &str, asked: Option<&str>) -> anyhow::Result<PathBuf> {
    let robot_config = find_robot_config(trained)
        .with_context(|| format!("{}: the robot it was trained on", file.display()))?;
    if let Some(asked) = asked {
        let asked_config = find_robot_config(asked)?;
        let same = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
        anyhow::ensure!(
            same(&asked_config) == same(&robot_config),
            "{} was trained on robot `{trained}` ({}), not on `{asked}` ({}); leave --robot out \
             for a checkpoint",
            file.display(),
            robot_config.display(),
            asked_config.display()
        );
    }
    Ok(robot_config)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtins_and_others() {
        assert!(
            builtin_policy("runs/x/ckpt.safetensors", "hexapod")
                .unwrap()
                .is_none()
        );
        let s = builtin_policy("march", "go1").unwrap().unwrap();
        assert_eq!(s.name, "march");
        assert!(s.robot_config.ends_with("go1.toml"));
    }
}
