use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::finish::FinishConfig;
use crate::config::{InvalidValue, Validate, check};
use crate::env::{EnvConfig, ObsLayout, ObsShape};
use crate::rl::amp::AmpConfig;
use crate::rl::{ActorCriticConfig, PpoConfig};
use crate::robot::{RobotConfig, robot_config_path};
use crate::shipped_files::shipped_path;
use crate::terrain::{HeightScan, ScanConfig, TerrainConfig};

/// The most worker threads a config may ask for.
pub const MAX_THREADS: usize = 1024;

/// A training run: robot, terrain, iterations, and the env, PPO and network settings. Every key
/// has a default; `configs/hexapod_stage1.toml` documents each one.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Robot config (TOML) path or built-in name; must name an existing file or robot.
    pub robot: String,
    /// Terrain preset; empty = the robot's flat floor. The preset is read and validated with
    /// the config.
    pub terrain: String,
    /// PPO iterations (each collects `ppo.num_steps_per_env` steps of every env, then updates);
    /// at least 1.
    pub iterations: usize,
    /// Worker threads for the envs and the learner (0 = all cores; at most 1024).
    pub threads: usize,
    /// Seed of the policy's sampling, the minibatch shuffles and (via `env.seed`) the envs.
    pub seed: u64,
    /// Write a checkpoint every this many iterations (and at the end); at least 1. Set it to
    /// `iterations` for a final checkpoint only.
    pub checkpoint_every: usize,
    /// Start every env at a random point of its first episode (rsl_rl's
    /// `init_at_random_ep_len`), so resets spread over the iterations instead of every env
    /// timing out in the same step; each iteration then reports finished episodes.
    pub random_initial_episode_progress: bool,
    /// Stage 2: the experience dataset (an MCAP file from `gaitforge record`) the
    /// discriminator imitates; looked up like the terrain preset. Empty = no discriminator and
    /// no style reward (stage 1, or the basic-reward ablation).
    pub experience: String,
    /// Warm start: a stage-1 policy folder or checkpoint whose actor is copied into this run's
    /// actor where it maps (docs/learning.md, "Warm start"); empty = a fresh initialization.
    /// Ignored on `--resume`.
    pub init_from: String,
    pub env: EnvConfig,
    pub ppo: PpoConfig,
    pub policy: ActorCriticConfig,
    /// The discriminator and its update schedule (read when `experience` is set).
    pub amp: AmpConfig,
    /// The run's last iterations on another terrain preset (docs/learning.md, "Finishing on
    /// another terrain"); by default none.
    pub finish: FinishConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            robot: "hexapod".into(),
            terrain: String::new(),
            iterations: 300,
            threads: 0,
            seed: 1,
            checkpoint_every: 50,
            random_initial_episode_progress: true,
            experience: String::new(),
            init_from: String::new(),
            env: EnvConfig::default(),
            ppo: PpoConfig::default(),
            policy: ActorCriticConfig::default(),
            amp: AmpConfig::default(),
            finish: FinishConfig::default(),
        }
    }
}

impl TrainConfig {
    /// The terrain preset, when one is set: looked up as other shipped files are (as given,
    /// under `$GAITFORGE_HOME`, in the source tree), so `terrains/curriculum.toml` works from
    /// any folder. A preset found nowhere comes back as given, for the error to name it.
    pub fn terrain_path(&self) -> Option<PathBuf> {
        shipped_or_given(&self.terrain)
    }

    /// The experience dataset, when one is set (looked up like the terrain preset).
    pub fn experience_path(&self) -> Option<PathBuf> {
        shipped_or_given(&self.experience)
    }

    /// The terrain preset iteration `iteration` (counted from 0) trains on: `terrain`, or
    /// `finish.terrain` from `finish.from_iteration` on.
    pub fn terrain_at(&self, iteration: usize) -> &str {
        self.finish.terrain_at(&self.terrain, iteration)
    }

    /// The config of the iterations on `finish.terrain`: `finish.style`, when set, in
    /// `env.rewards.style`.
    pub fn at_finish(&self) -> TrainConfig {
        let mut cfg = self.clone();
        if let Some(style) = self.finish.style {
            cfg.env.rewards.style = style;
        }
        cfg
    }

    /// The warm-start policy, when one is set (looked up like the terrain preset).
    pub fn init_from_path(&self) -> Option<PathBuf> {
        shipped_or_given(&self.init_from)
    }
}

/// `path` looked up as shipped files are; as given when found nowhere (for the error to name
/// it); `None` when empty.
pub(super) fn shipped_or_given(path: &str) -> Option<PathBuf> {
    (!path.is_empty()).then(|| shipped_path(path).unwrap_or_else(|_| PathBuf::from(path)))
}

impl Validate for TrainConfig {
    /// Checks every key, the sub-tables and the keys that depend on each other; reads the
    /// terrain preset (and validates it) and checks that the robot config exists, so that a
    /// run fails here rather than after its folder is made.
    fn validate(&self) -> Result<(), InvalidValue> {
        check::at_least_one("iterations", self.iterations)?;
        check::count("threads", self.threads, 0..=MAX_THREADS)
            .map_err(|e| e.hint("0 uses all cores"))?;
        check::at_least_one("checkpoint_every", self.checkpoint_every).map_err(|e| {
            e.hint(format_args!(
                "for a final checkpoint only, set it to iterations = {}",
                self.iterations
            ))
        })?;
        self.env.validate_within("env")?;
        self.ppo.validate_within("ppo")?;
        self.policy.validate_within("policy")?;
        self.amp.validate_within("amp")?;
        for (key, path) in [
            ("experience", self.experience_path()),
            ("init_from", self.init_from_path()),
        ] {
            if let Some(path) = path
                && !path.exists()
            {
                return Err(InvalidValue::new(
                    key,
                    format!("{} does not exist", path.display()),
                ));
            }
        }
        self.ppo
            .validate_rollout(self.env.num_envs)
            .map_err(|e| e.within("ppo"))?;
        let robot_path = robot_config_path(&self.robot);
        if !robot_path.is_file() {
            return Err(InvalidValue::new(
                "robot",
                format!(
                    "{:?} is neither a robot config file nor a built-in robot (see `gaitforge robots`)",
                    self.robot
                ),
            ));
        }
        let robot = RobotConfig::from_path(&robot_path)
            .map_err(|e| InvalidValue::new("robot", e.to_string()))?;
        let terrain = self
            .terrain_path()
            .map(|preset| TerrainConfig::from_path(&preset))
            .transpose()
            .map_err(|e| InvalidValue::new("terrain", e.to_string()))?;
        // A run that never reaches its finish (a short run of a config, as tests make) does
        // not read it.
        if self.finish.from_iteration < self.iterations {
            self.finish.validate_against(terrain.as_ref())?;
            if self.finish.is_set() && self.finish.new_discriminator && self.experience.is_empty() {
                return Err(InvalidValue::new(
                    "finish.new_discriminator",
                    "this run has no discriminator (its config sets no `experience`)",
                ));
            }
        }
        let scan = terrain.map_or_else(ScanConfig::default, |t| t.scan);
        let scan = HeightScan::new(&scan);
        let shape = ObsShape {
            robot: &robot,
            scan: &scan,
        };
        let actor = ObsLayout::new(&shape, &self.env.actor_obs);
        self.policy
            .validate_inputs(actor.size)
            .map_err(|e| e.within("policy").hint(describe_layout(&actor)))?;
        Ok(())
    }
}

/// `proprio 0..60, commands 60..63, ...`: where each block of a layout sits.
fn describe_layout(layout: &ObsLayout) -> String {
    let spans: Vec<String> = layout
        .blocks
        .iter()
        .map(|b| format!("{} {}..{}", b.block.name(), b.offset, b.range().end))
        .collect();
    format!("the actor observation is {}", spans.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::invalid_after;

    #[test]
    fn run_keys_and_sub_tables_are_checked_with_their_prefix() {
        assert_eq!(TrainConfig::default().validate(), Ok(()));
        type Edit = fn(&mut TrainConfig);
        let cases: [(Edit, &str, &str); 6] = [
            (|c| c.iterations = 0, "iterations", "0 must be at least 1"),
            (
                |c| c.checkpoint_every = 0,
                "checkpoint_every",
                "0 must be at least 1 (for a final checkpoint only, set it to iterations = 300)",
            ),
            (
                |c| c.threads = MAX_THREADS + 1,
                "threads",
                "1025 is over the limit of 1024 (0 uses all cores)",
            ),
            (
                |c| c.env.decimation = 0,
                "env.decimation",
                "0 must be at least 1",
            ),
            (|c| c.ppo.gamma = 1.5, "ppo.gamma", "1.5 is outside [0, 1]"),
            (
                |c| c.policy.init_noise_std = 0.0,
                "policy.init_noise_std",
                "0 must be positive",
            ),
        ];
        for (edit, key, reason) in cases {
            let e = invalid_after(edit);
            assert_eq!((e.key.as_str(), e.reason.as_str()), (key, reason));
        }
        let e = invalid_after::<TrainConfig>(|c| {
            c.env.num_envs = 2;
            c.ppo.num_steps_per_env = 3;
            c.ppo.num_mini_batches = 7;
        });
        assert_eq!(e.key, "ppo.num_mini_batches");
        assert!(e.reason.contains("2 x 3 = 6 samples"), "{e}");
    }

    #[test]
    fn the_robot_and_the_terrain_preset_are_checked_with_the_config() {
        assert_eq!(
            invalid_after::<TrainConfig>(|c| c.robot = "hexapode".into()).key,
            "robot"
        );
        let e = invalid_after::<TrainConfig>(|c| c.terrain = "terrains/missing.toml".into());
        assert_eq!(e.key, "terrain");
        assert!(e.reason.starts_with("terrains/missing.toml"), "{e}");
        let preset =
            std::env::temp_dir().join(format!("gaitforge-bad-preset-{}.toml", std::process::id()));
        std::fs::write(&preset, "levels = 0\n").unwrap();
        let e = invalid_after::<TrainConfig>(|c| c.terrain = preset.display().to_string());
        assert_eq!(e.key, "terrain");
        assert!(
            e.reason.contains("key `levels`: 0 must be at least 1"),
            "{e}"
        );
        std::fs::remove_file(&preset).unwrap();
        let ok = TrainConfig {
            terrain: "terrains/curriculum.toml".into(),
            ..TrainConfig::default()
        };
        assert_eq!(ok.validate(), Ok(()));
    }
}
