use std::path::PathBuf;

use crate::mj::MjError;

/// Errors from reading a robot config or matching it against its model.
#[derive(Debug, thiserror::Error)]
pub enum RobotError {
    #[error("{}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: {message}", path.display())]
    Parse { path: PathBuf, message: String },
    #[error("{}: robot model: {source}", config.display())]
    Model {
        config: PathBuf,
        #[source]
        source: MjError,
    },
    #[error("{}: key `{key}`: no {kind} named {name:?} in {}", config.display(), mjcf.display())]
    UnknownName {
        config: PathBuf,
        mjcf: PathBuf,
        key: &'static str,
        kind: &'static str,
        name: String,
    },
    #[error("{}: key `{key}`: {reason}", config.display())]
    Invalid {
        config: PathBuf,
        key: &'static str,
        reason: String,
    },
}
