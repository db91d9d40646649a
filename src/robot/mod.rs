//! Robot configs (`configs/robots/*.toml`) and their match against an MJCF model.

mod catalog;
mod config;
mod error;
mod resolve;
mod terrain_contacts;

pub use catalog::{ROBOT_CONFIG_DIR, builtin_robot_configs, find_robot_config, robot_config_path};
pub use config::{GaitConfig, RobotConfig};
pub use error::RobotError;
pub use resolve::{JointSlot, Robot};
pub use terrain_contacts::{TerrainContacts, parse_byte_size};
