//! Checkpoints: safetensors with PyTorch-compatible names and layouts plus JSON metadata,
//! written atomically.

pub mod error;
pub mod file;
pub mod metadata;

pub use error::CheckpointError;
pub use file::{load, load_metadata, save};
pub use metadata::CheckpointMeta;
