use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crate::env::VecEnv;
use crate::mj::{RenderSettings, Renderer, TrackingCamera};

use super::{VideoError, VideoSize, VideoWriter};

/// How a clip is filmed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VideoOptions {
    pub size: VideoSize,
    pub fps: u32,
    /// Draw contact points and force arrows.
    pub contacts: bool,
    /// Camera azimuth and elevation, degrees (the distance follows the robot's size).
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
}

impl Default for VideoOptions {
    fn default() -> Self {
        VideoOptions {
            size: VideoSize::default(),
            fps: 50,
            contacts: false,
            azimuth_deg: 120.0,
            elevation_deg: -20.0,
        }
    }
}

/// What filming cost.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct VideoStats {
    pub frames: usize,
    /// Seconds spent rendering (scene, draw, read-back) and encoding.
    pub render_s: f64,
    pub encode_s: f64,
}

impl VideoStats {
    /// Frames rendered and encoded per second of the time those two took.
    pub fn frames_per_s(&self) -> f64 {
        self.frames as f64 / (self.render_s + self.encode_s).max(1e-9)
    }
}

/// Films env `env_index` of a [`VecEnv`]: call [`VideoRecorder::capture`] after every policy
/// step with the simulated time; it emits the frames due by then at the video's rate.
pub struct VideoRecorder {
    renderer: Renderer,
    writer: VideoWriter,
    env_index: usize,
    fps: u32,
    frames_due: u64,
    stats: VideoStats,
}

impl std::fmt::Debug for VideoRecorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VideoRecorder")
            .field("writer", &self.writer)
            .field("stats", &self.stats)
            .finish_non_exhaustive()
    }
}

/// The camera distance for a robot whose base stands `base_height` m high: about 5.5 times
/// that, so that a 0.2 m hexapod and a 0.55 m B2 fill the frame alike.
pub fn camera_distance(base_height: f64) -> f64 {
    (5.5 * base_height).clamp(0.8, 6.0)
}

impl VideoRecorder {
    /// Opens the output (format and folder are checked now) and the renderer for `env`'s
    /// model. Make it before the rollout so that a bad path fails early.
    pub fn create(
        path: &Path,
        env: &VecEnv,
        env_index: usize,
        opts: &VideoOptions,
    ) -> Result<VideoRecorder, VideoError> {
        let writer = VideoWriter::create(path, opts.size, opts.fps)?;
        let robot = env.robot();
        let pool = env.model_pool();
        let model = &pool[env.variant_index(env_index)].model;
        let settings = RenderSettings {
            width: opts.size.width,
            height: opts.size.height,
            camera: TrackingCamera {
                body: robot.base_body,
                distance: camera_distance(robot.config.base_height_target),
                azimuth_deg: opts.azimuth_deg,
                elevation_deg: opts.elevation_deg,
            },
            contacts: opts.contacts,
        };
        let renderer = Renderer::new(model, settings)?;
        Ok(VideoRecorder {
            renderer,
            writer,
            env_index,
            fps: opts.fps,
            frames_due: 0,
            stats: VideoStats::default(),
        })
    }

    /// Emits the frames due up to simulated time `time` (s since the clip began), each showing
    /// the env's current state with `overlay` on top.
    pub fn capture(&mut self, env: &VecEnv, time: f64, overlay: &str) -> Result<(), VideoError> {
        // Frame k shows time k/fps; a frame is due once the simulation has reached it.
        let due = (time * self.fps as f64 + 1e-6).floor() as u64 + 1;
        if due <= self.frames_due {
            return Ok(());
        }
        let t0 = Instant::now();
        let rgb = self.renderer.render(env.data(self.env_index), overlay)?;
        let t1 = Instant::now();
        let repeats = due - self.frames_due;
        for _ in 0..repeats {
            self.writer.push(rgb)?;
        }
        self.stats.render_s += (t1 - t0).as_secs_f64();
        self.stats.encode_s += t1.elapsed().as_secs_f64();
        self.stats.frames += repeats as usize;
        self.frames_due = due;
        Ok(())
    }

    pub fn renderer(&self) -> &Renderer {
        &self.renderer
    }

    /// Closes the file under its name.
    pub fn finish(self) -> Result<(PathBuf, VideoStats), VideoError> {
        let stats = self.stats;
        let t = Instant::now();
        let path = self.writer.finish()?;
        let mut stats = stats;
        stats.encode_s += Duration::as_secs_f64(&t.elapsed());
        Ok((path, stats))
    }
}

/// The overlay line: simulated time, the command and the measured velocity (yaw frame).
pub fn overlay_line(time: f64, command: [f64; 3], measured: [f64; 3]) -> String {
    format!(
        "t {time:5.2} s   command vx {:+.2} vy {:+.2} m/s, yaw {:+.2} rad/s   measured vx {:+.2} \
         vy {:+.2} m/s, yaw {:+.2} rad/s",
        command[0], command[1], command[2], measured[0], measured[1], measured[2]
    )
}
