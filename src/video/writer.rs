use std::io::BufWriter;
use std::path::{Path, PathBuf};

use crate::atomic_write::AtomicFile;

use super::gif_writer::GifWriter;
use super::mp4_writer::Mp4Writer;
use super::{VideoError, VideoFormat, VideoSize};

/// A video being written: frames go into a temporary file beside the output
/// ([`AtomicFile`]), which takes the output's name only when [`VideoWriter::finish`]
/// succeeds, so a failed or interrupted run leaves no half-written video.
pub struct VideoWriter {
    path: PathBuf,
    encoder: Encoder,
    frames: usize,
}

enum Encoder {
    Mp4(Box<Mp4Writer<BufWriter<AtomicFile>>>),
    Gif(Box<GifWriter<BufWriter<AtomicFile>>>),
}

impl std::fmt::Debug for VideoWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VideoWriter")
            .field("path", &self.path)
            .field("frames", &self.frames)
            .finish_non_exhaustive()
    }
}

impl VideoWriter {
    /// Checks the format and that the output's folder takes a file, before any frame exists.
    pub fn create(path: &Path, size: VideoSize, fps: u32) -> Result<VideoWriter, VideoError> {
        let format = VideoFormat::from_path(path)?;
        if !(1..=120).contains(&fps) {
            return Err(VideoError::Options {
                what: "--fps",
                why: format!("{fps} frames per second; use 1 to 120"),
            });
        }
        let unwritable = |source| VideoError::Unwritable {
            path: path.to_path_buf(),
            source,
        };
        if path.is_dir() {
            return Err(unwritable(std::io::Error::new(
                std::io::ErrorKind::IsADirectory,
                "it is a folder",
            )));
        }
        let out = BufWriter::new(AtomicFile::create(path).map_err(unwritable)?);
        let encoder = match format {
            VideoFormat::Mp4 => Encoder::Mp4(Box::new(
                Mp4Writer::new(out, size, fps).map_err(|m| encode_error(path, m))?,
            )),
            VideoFormat::Gif => Encoder::Gif(Box::new(
                GifWriter::new(out, size, fps).map_err(|m| encode_error(path, m))?,
            )),
        };
        Ok(VideoWriter {
            path: path.to_path_buf(),
            encoder,
            frames: 0,
        })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Appends one frame: RGB, 3 bytes a pixel, rows from the top, of the writer's size.
    pub fn push(&mut self, rgb: &[u8]) -> Result<(), VideoError> {
        let r = match &mut self.encoder {
            Encoder::Mp4(w) => w.push(rgb),
            Encoder::Gif(w) => w.push(rgb),
        };
        r.map_err(|m| encode_error(&self.path, m))?;
        self.frames += 1;
        Ok(())
    }

    /// Ends the stream and moves the file to its name.
    pub fn finish(self) -> Result<PathBuf, VideoError> {
        let path = self.path;
        let out = match self.encoder {
            Encoder::Mp4(w) => w.finish(),
            Encoder::Gif(w) => w.finish(),
        }
        .map_err(|m| encode_error(&path, m))?;
        let unwritable = |source| VideoError::Unwritable {
            path: path.clone(),
            source,
        };
        out.into_inner()
            .map_err(|e| unwritable(e.into_error()))?
            .commit()
            .map_err(unwritable)?;
        Ok(path)
    }
}

fn encode_error(path: &Path, message: String) -> VideoError {
    VideoError::Encode {
        path: path.to_path_buf(),
        message,
    }
}
