//! Checkpoint errors: each names the file and the tensor or metadata key at fault.

use std::path::PathBuf;

use thiserror::Error;

/// Why a checkpoint could not be written or read.
#[derive(Debug, Error)]
pub enum CheckpointError {
    /// Reading, writing or renaming failed.
    #[error("checkpoint {path}: {op}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What was attempted.
        op: &'static str,
        /// The OS error.
        source: std::io::Error,
    },
    /// The file is something else: its first 8 bytes do not give a plausible header length, or
    /// the header is not a JSON object.
    #[error("checkpoint {path}: not a safetensors file: {reason}")]
    NotSafetensors {
        /// The file.
        path: PathBuf,
        /// What gave it away.
        reason: String,
    },
    /// The file ends before the header does.
    #[error("checkpoint {path}: truncated: the header needs {needed} bytes, the file has {len}")]
    TruncatedHeader {
        /// The file.
        path: PathBuf,
        /// Bytes the header claims (8 + length).
        needed: u64,
        /// File length.
        len: u64,
    },
    /// The file ends inside a tensor's data.
    #[error(
        "checkpoint {path}: truncated inside tensor `{name}`: its data ends at byte {end} of the data section, which has {available}"
    )]
    TruncatedTensor {
        /// The file.
        path: PathBuf,
        /// The tensor.
        name: String,
        /// End offset declared in the header.
        end: u64,
        /// Bytes of tensor data present.
        available: u64,
    },
    /// The header is not valid safetensors JSON.
    #[error("checkpoint {path}: bad header: {detail}")]
    BadHeader {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        detail: String,
    },
    /// The safetensors library refused the file.
    #[error("checkpoint {path}: {source}")]
    Format {
        /// The file.
        path: PathBuf,
        /// The library's error.
        source: safetensors::SafeTensorError,
    },
    /// A tensor the network needs is not in the file.
    #[error("checkpoint {path}: missing tensor `{name}`")]
    MissingTensor {
        /// The file.
        path: PathBuf,
        /// The tensor.
        name: String,
    },
    /// A tensor in the file is not one of the network's.
    #[error("checkpoint {path}: unexpected tensor `{name}` (not part of this network)")]
    UnexpectedTensor {
        /// The file.
        path: PathBuf,
        /// The tensor.
        name: String,
    },
    /// A tensor has another shape than the network's.
    #[error(
        "checkpoint {path}: tensor `{name}` has shape {found:?}, the network needs {expected:?}"
    )]
    Shape {
        /// The file.
        path: PathBuf,
        /// The tensor.
        name: String,
        /// The network's shape.
        expected: Vec<usize>,
        /// The file's shape.
        found: Vec<usize>,
    },
    /// A tensor is not f32.
    #[error("checkpoint {path}: tensor `{name}` is {found}, expected F32")]
    Dtype {
        /// The file.
        path: PathBuf,
        /// The tensor.
        name: String,
        /// The file's dtype.
        found: String,
    },
    /// The gaitforge metadata key is absent.
    #[error("checkpoint {path}: metadata key `{key}` missing")]
    MissingMetadata {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
    },
    /// The gaitforge metadata does not parse.
    #[error("checkpoint {path}: metadata key `{key}`: {source}")]
    BadMetadata {
        /// The file.
        path: PathBuf,
        /// The key.
        key: String,
        /// The JSON error.
        source: serde_json::Error,
    },
}
