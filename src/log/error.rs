use std::path::PathBuf;

/// Errors from writing or reading gaitforge's MCAP logs (experience datasets, rollouts). Every
/// variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: cannot write the MCAP file: {source}", path.display())]
    Write {
        path: PathBuf,
        #[source]
        source: mcap::McapError,
    },
    #[error("{}: not an MCAP file (it does not start with the MCAP magic bytes)", path.display())]
    NotMcap { path: PathBuf },
    #[error(
        "{}: damaged or truncated MCAP file (was its writer interrupted?): {source}",
        path.display()
    )]
    Corrupt {
        path: PathBuf,
        #[source]
        source: mcap::McapError,
    },
    #[error("{}: not a gaitforge {what}: {reason}", path.display())]
    Foreign {
        path: PathBuf,
        what: &'static str,
        reason: String,
    },
    #[error(
        "{}: {what} format version {found}; this gaitforge ({}) reads version {expected}",
        path.display(),
        env!("CARGO_PKG_VERSION")
    )]
    Version {
        path: PathBuf,
        what: &'static str,
        found: String,
        expected: u32,
    },
    #[error("{}: metadata `{key}`: {reason}", path.display())]
    Metadata {
        path: PathBuf,
        key: String,
        reason: String,
    },
    #[error("{}: message {index} on {topic}: {reason}", path.display())]
    Message {
        path: PathBuf,
        topic: String,
        index: usize,
        reason: String,
    },
    #[error("{}: AMP layout mismatch: {reason}", path.display())]
    Layout { path: PathBuf, reason: String },
    #[error("{}: incomplete dataset: {reason}", path.display())]
    Incomplete { path: PathBuf, reason: String },
}
