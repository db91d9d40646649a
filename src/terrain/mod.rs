//! Procedural terrain: generators, the height grid, MuJoCo heightfield conversion, exact
//! height queries and scans, the level curriculum, and a PNG for people.
//!
//! Layout and conventions: [`TerrainConfig`] (tiles, levels along +x, types along +y) and
//! docs/terrain.md, "The MuJoCo heightfield" and "Terrain types".

mod check;
mod config;
mod curriculum;
mod error;
mod generate;
mod grid;
mod ground;
mod kind;
mod mujoco;
mod query;
mod render;
mod scan;

pub use check::{FLOOR_ONLY_MJCF, RayCheck, Riser, ray_check, riser_profile};
pub use config::{
    DiscreteParams, GridSpec, MAX_SAMPLES, Proportions, RoughSlopeParams, SlopeParams, StairParams,
    TerrainConfig, WaveParams,
};
pub use curriculum::{
    Cell, Curriculum, CurriculumConfig, CurriculumState, Move, PromotionRule, ResetStats,
    TypeLevel, progress_along_command,
};
pub use error::TerrainError;
pub use grid::{HeightGrid, Tile, tile_seed};
pub use ground::{FlatGround, GroundHeight};
pub use kind::TerrainType;
pub use mujoco::{
    FLOOR_NAME, MIN_ELEVATION, Placement, TERRAIN_NAME, TerrainHandle, choose_floor,
    terrain_handle, terrain_model, terrain_model_from_path, terrain_model_from_spec, terrain_scene,
    write_heights,
};
pub use query::cell_height;
pub use render::{PngOptions, render_png};
pub use scan::{HeightScan, ScanConfig, ScanMode};
