use std::path::PathBuf;

/// Errors from loading or querying a MuJoCo model.
#[derive(Debug, thiserror::Error)]
pub enum MjError {
    /// MuJoCo's parser or compiler rejected the model; `message` is MuJoCo's own text.
    #[error("{}: MuJoCo could not load the model: {message}", path.display())]
    Load { path: PathBuf, message: String },
    /// The file could not be read at all.
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// A named element does not exist in the model.
    #[error("{}: no {kind} named {name:?} in the model", path.display())]
    UnknownName {
        path: PathBuf,
        kind: &'static str,
        name: String,
    },
    /// The linked library is not the version the bindings were generated from.
    #[error(
        "linked MuJoCo library is version {linked}, but gaitforge was built against headers {headers}"
    )]
    Version { linked: i32, headers: i32 },
    /// A state vector or array had the wrong length.
    #[error("{what}: expected {expected} values, got {got}")]
    Shape {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    /// Every slot of the exact terrain collider's model registry is taken.
    #[error(
        "{}: more than 4096 models at once use the exact terrain collider; drop some first",
        path.display()
    )]
    TooManyExactModels { path: PathBuf },
    /// MuJoCo raised a fatal error (`mju_error`) during a step or forward pass; the data block
    /// must be reset before it is used again.
    #[error("MuJoCo fatal error: {message}")]
    Fatal { message: String },
}
