use std::path::PathBuf;

use crate::mj::RenderError;

/// Why a video could not be made.
#[derive(Debug, thiserror::Error)]
pub enum VideoError {
    #[error(
        "{}: unknown video format {ext:?}; use .mp4 (H.264) or .gif",
        path.display()
    )]
    UnknownFormat { path: PathBuf, ext: String },
    #[error("{}: cannot write the video there: {source}", path.display())]
    Unwritable {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: encoding failed: {message}", path.display())]
    Encode { path: PathBuf, message: String },
    #[error("{what}: {why}")]
    Options { what: &'static str, why: String },
    #[error("rendering failed: {0}")]
    Render(#[from] RenderError),
}
