//! Robot configs (`configs/robots/*.toml`) and their match against an MJCF model.

mod actuation;
mod arena;
mod catalog;
mod config;
mod error;
mod feet;
mod import;
mod resolve;
mod stand_test;
mod terrain_contacts;

pub use actuation::{Actuation, ActuatorClass, Applied, classify, model_torque_limit};
pub use arena::{ArenaSize, ArenaSource};
pub use catalog::{ROBOT_CONFIG_DIR, builtin_robot_configs, find_robot_config, robot_config_path};
pub use config::{GaitConfig, RobotConfig};
pub use error::RobotError;
pub use feet::{Foot, FootPoint, RadiusSource, resolve_foot};
pub use import::{Draft, ImportError, draft_robot_toml, import_name};
pub use resolve::{ADDED_FLOOR_NAME, JointSlot, Robot, flat_scene, scene_spec};
pub use stand_test::{HEIGHT_TOLERANCE, MAX_TILT_DEG, SINK_FRACTION, StandResult};
pub use terrain_contacts::{ArenaSetting, TerrainContacts, parse_byte_size};
