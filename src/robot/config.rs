use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{Actuation, RobotError, TerrainContacts};

/// A robot description: which MJCF, which joints the policy drives and in what order, its feet,
/// nominal pose, PD gains and gait. One TOML per robot in `configs/robots/`; any MJCF plus such
/// a file is a valid robot (the model swap). `configs/robots/hexapod.toml` documents every key.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RobotConfig {
    /// Short name, used in logs and checkpoints.
    pub name: String,
    /// MJCF path. Relative paths resolve against the TOML's folder, then as
    /// `crate::shipped_files` looks up shipped files.
    pub mjcf: PathBuf,
    /// The floating base body (the one with the free joint).
    #[serde(default = "default_base_body")]
    pub base_body: String,
    /// Actuated joints in policy action order.
    pub joints: Vec<String>,
    /// Actuators driving `joints`, same order; empty = each joint's own (the one actuator
    /// whose transmission is that joint).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub actuators: Vec<String>,
    /// How joint targets become forces: `torque` (servos rebuilt as torque motors, the PD law
    /// computes torques) or `servo` (the model's own position servos get the targets).
    #[serde(default)]
    pub actuation: Actuation,
    /// Feet in the order the gait and the observations use: each a geom, a site or a body.
    pub feet: Vec<String>,
    /// Sites whose positions stand for the feet, same order as `feet`; empty = each foot's
    /// own point (its site, or its geom's centre).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub foot_sites: Vec<String>,
    /// Contact radius of a foot that is not a sphere or capsule, m; absent = its geom's
    /// bounding sphere.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub foot_radius: Option<f64>,
    /// Nominal joint angles q0, rad, one per joint.
    pub nominal_pose: Vec<f64>,
    /// Base height the robot stands at on flat ground, m.
    pub base_height_target: f64,
    /// Nominal proportional gain, N m / rad.
    pub kp: f64,
    /// Nominal derivative gain, N m s / rad.
    pub kd: f64,
    /// Torque limits, N m, one per joint.
    pub torque_limits: Vec<f64>,
    /// Joint-target offset per unit action, rad.
    pub action_scale: f64,
    /// Bodies whose contact with the ground is penalized.
    #[serde(default)]
    pub penalized_contact_bodies: Vec<String>,
    /// Bodies whose contact with the ground ends the episode.
    #[serde(default)]
    pub termination_contact_bodies: Vec<String>,
    /// The gait the stage-1 rewards shape.
    pub gait: GaitConfig,
    /// Which narrow phase the robot's geoms use against heightfields, and its arena.
    #[serde(default)]
    pub terrain_contacts: TerrainContacts,
}

fn default_base_body() -> String {
    "base".into()
}

/// The contact schedule the stage-1 gait rewards follow (Walk These Ways style clock).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct GaitConfig {
    /// Gait name, e.g. "tripod" or "trot".
    pub name: String,
    /// Stepping frequency, Hz.
    pub frequency: f64,
    /// Fraction of the cycle each foot is in stance.
    pub duty: f64,
    /// Feet (names from `feet`) that move in phase.
    pub groups: Vec<Vec<String>>,
    /// Phase offset of each group, cycles in [0, 1).
    pub offsets: Vec<f64>,
}

impl RobotConfig {
    /// Reads and parses a robot TOML; parse errors carry the file, line and key.
    pub fn from_path(path: &Path) -> Result<RobotConfig, RobotError> {
        let text = std::fs::read_to_string(path).map_err(|source| RobotError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        let config: RobotConfig = toml::from_str(&text).map_err(|e| RobotError::Parse {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        config
            .terrain_contacts
            .exact_arena_bytes()
            .map_err(|e| RobotError::Invalid {
                config: path.to_path_buf(),
                key: "terrain_contacts.exact_arena",
                reason: e.reason,
            })?;
        config
            .terrain_contacts
            .arena_setting()
            .map_err(|e| RobotError::Invalid {
                config: path.to_path_buf(),
                key: "terrain_contacts.arena",
                reason: e.reason,
            })?;
        Ok(config)
    }

    /// The MJCF file this config names, resolved as documented on [`RobotConfig::mjcf`].
    pub fn resolve_mjcf(&self, config_path: &Path) -> PathBuf {
        if self.mjcf.is_absolute() {
            return self.mjcf.clone();
        }
        let beside = config_path
            .parent()
            .unwrap_or(Path::new("."))
            .join(&self.mjcf);
        if beside.is_file() {
            return beside;
        }
        crate::shipped_files::shipped_path(&self.mjcf).unwrap_or(beside)
    }
}
