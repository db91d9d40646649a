//! Rollout video: MuJoCo's renderer on a headless OpenGL context ([`crate::mj::Renderer`]),
//! encoded to H.264 MP4 or GIF by maintained crates (docs/video.md).

mod error;
mod format;
mod gif_writer;
mod mp4_writer;
mod recorder;
mod writer;

pub use error::VideoError;
pub use format::{VideoFormat, VideoSize, parse_size};
pub use recorder::{Overlay, VideoOptions, VideoRecorder, VideoStats, overlay_text};
pub use writer::VideoWriter;
