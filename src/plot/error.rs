//! What can go wrong when a figure is drawn or written.

use std::path::PathBuf;

/// Errors from drawing or writing a figure; each names the PNG it was for.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{}: cannot write the PNG: {reason}", path.display())]
    Write { path: PathBuf, reason: String },
    #[error("{}: cannot draw the figure: {reason}", path.display())]
    Draw { path: PathBuf, reason: String },
    #[error("the embedded font {name} does not parse as a TrueType font")]
    Font { name: &'static str },
}
