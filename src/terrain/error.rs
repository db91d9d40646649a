use std::path::PathBuf;

use crate::mj::MjError;

/// Errors from reading a terrain preset, building the grid, or putting it into MuJoCo.
#[derive(Debug, thiserror::Error)]
pub enum TerrainError {
    /// The preset file could not be read.
    #[error("{}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// TOML syntax, an unknown key or an unknown terrain type; `message` is the TOML parser's
    /// text, which names the key and line.
    #[error("{}: {message}", path.display())]
    Parse { path: PathBuf, message: String },
    /// A key parsed but its value is out of range or inconsistent with another key.
    #[error("{}: key `{key}`: {reason}", path.display())]
    Invalid {
        path: PathBuf,
        key: String,
        reason: String,
    },
    /// The robot MJCF could not be turned into a terrain scene.
    #[error("{}: {reason}", path.display())]
    Mjcf { path: PathBuf, reason: String },
    /// MuJoCo rejected the terrain scene or a name is missing from it.
    #[error("terrain scene: {0}")]
    Model(#[from] MjError),
    /// Heights do not fit the compiled heightfield (shape or elevation range).
    #[error("{}: heightfield `{hfield}`: {reason}", model.display())]
    Hfield {
        model: PathBuf,
        hfield: String,
        reason: String,
    },
    /// Writing the PNG failed.
    #[error("{}: {reason}", path.display())]
    Image { path: PathBuf, reason: String },
}
