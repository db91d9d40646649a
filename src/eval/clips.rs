//! `--video DIR` of `eval gait` and `eval stairs`: one clip per test, each filming the env that
//! runs it (docs/video.md, "Evaluation clips").

use std::path::{Path, PathBuf};

use crate::env::VecEnv;
use crate::video::{VideoError, VideoOptions, VideoRecorder, VideoStats, overlay_text};

use super::measure::measured_velocity;

/// A clip that was written.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ClipInfo {
    pub name: String,
    pub path: PathBuf,
    #[serde(flatten)]
    pub stats: VideoStats,
}

/// The clips of one evaluation, in a folder.
#[derive(Debug)]
pub struct Clips {
    dir: PathBuf,
    opts: VideoOptions,
    extension: &'static str,
    open: Vec<Option<OpenClip>>,
    written: Vec<ClipInfo>,
}

#[derive(Debug)]
struct OpenClip {
    name: String,
    env_index: usize,
    recorder: VideoRecorder,
    /// Simulated time of the clip's next frame, s.
    time: f64,
}

/// A handle to an open clip.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ClipId(usize);

impl Clips {
    /// Clips go to `dir` (created if missing) as `<test>.mp4`, or `.gif` with `gif`.
    pub fn new(dir: &Path, opts: VideoOptions, gif: bool) -> Result<Clips, VideoError> {
        std::fs::create_dir_all(dir).map_err(|source| VideoError::Unwritable {
            path: dir.to_path_buf(),
            source,
        })?;
        Ok(Clips {
            dir: dir.to_path_buf(),
            opts,
            extension: if gif { "gif" } else { "mp4" },
            open: Vec::new(),
            written: Vec::new(),
        })
    }

    /// Starts filming env `env_index` of `env` as clip `name` (a file stem), with its first
    /// frame: the state now.
    pub fn begin(
        &mut self,
        env: &VecEnv,
        env_index: usize,
        name: &str,
    ) -> Result<ClipId, VideoError> {
        let path = self.dir.join(format!("{name}.{}", self.extension));
        let recorder = VideoRecorder::create(&path, env, env_index, &self.opts)?;
        let id = ClipId(self.open.len());
        self.open.push(Some(OpenClip {
            name: name.to_string(),
            env_index,
            recorder,
            time: 0.0,
        }));
        self.frame(id, env, 0.0)?;
        Ok(id)
    }

    /// Films the clip's env after a policy step of `dt` s.
    pub fn step(&mut self, id: ClipId, env: &VecEnv, dt: f64) -> Result<(), VideoError> {
        self.frame(id, env, dt)
    }

    fn frame(&mut self, id: ClipId, env: &VecEnv, dt: f64) -> Result<(), VideoError> {
        let Some(Some(clip)) = self.open.get_mut(id.0) else {
            return Ok(());
        };
        clip.time += dt;
        let i = clip.env_index;
        let overlay = overlay_text(clip.time, env.command(i), measured_velocity(env.state(i)));
        clip.recorder.capture(env, clip.time, &overlay)
    }

    /// Closes the clip under its name.
    pub fn end(&mut self, id: ClipId) -> Result<(), VideoError> {
        if let Some(clip) = self.open.get_mut(id.0).and_then(Option::take) {
            let (path, stats) = clip.recorder.finish()?;
            self.written.push(ClipInfo {
                name: clip.name,
                path,
                stats,
            });
        }
        Ok(())
    }

    /// The clips written so far, in the order they ended.
    pub fn written(&self) -> &[ClipInfo] {
        &self.written
    }
}
