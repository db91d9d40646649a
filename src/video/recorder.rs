use std::path::{Path, PathBuf};
use std::time::Instant;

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
    /// Multisampling (anti-aliasing) samples per pixel; 0 turns it off. The software
    /// rasterizer's cost grows with it.
    pub samples: u32,
}

impl Default for VideoOptions {
    fn default() -> Self {
        VideoOptions {
            size: VideoSize::default(),
            fps: 50,
            contacts: false,
            azimuth_deg: 120.0,
            elevation_deg: -20.0,
            samples: 4,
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
/// that, so that the 0.23 m hexapod and the 0.52 m B2 fill the frame alike.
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
            samples: opts.samples,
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
    pub fn capture(
        &mut self,
        env: &VecEnv,
        time: f64,
        overlay: &Overlay,
    ) -> Result<(), VideoError> {
        // Frame k shows time k/fps; a frame is due once the simulation has reached it.
        let due = (time * self.fps as f64 + 1e-6).floor() as u64 + 1;
        if due <= self.frames_due {
            return Ok(());
        }
        let t0 = Instant::now();
        let rgb =
            self.renderer
                .render(env.data(self.env_index), &overlay.labels, &overlay.values)?;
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
        let mut stats = self.stats;
        let t = Instant::now();
        let path = self.writer.finish()?;
        stats.encode_s += t.elapsed().as_secs_f64();
        Ok((path, stats))
    }
}

/// Text in the frame's top-left corner: a column of labels and a column of values, one line
/// each.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Overlay {
    pub labels: String,
    pub values: String,
}

/// The overlay of a rollout: simulated time, the command and the measured velocity (vx, vy in
/// m/s in the yaw frame, yaw rate wz in rad/s).
pub fn overlay_text(time: f64, command: [f64; 3], measured: [f64; 3]) -> Overlay {
    let v = |x: [f64; 3]| format!("{:+.2} {:+.2} {:+.2}", x[0], x[1], x[2]);
    Overlay {
        labels: "time\ncommand\nmeasured".into(),
        values: format!(
            "{time:.2} s\n{}  vx vy m/s, wz rad/s\n{}",
            v(command),
            v(measured)
        ),
    }
}
