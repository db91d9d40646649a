//! Argument groups several verbs share, defined once and flattened into each verb's arguments.

use clap::Args;

use crate::env::EnvConfig;
use crate::mj::TerrainCollider;
use crate::video::{VideoOptions, VideoSize, parse_size};

use super::policy_source::{PolicySource, builtin_policy, checkpoint_source};

/// The robot a built-in policy drives when `--robot` is not given.
pub const DEFAULT_ROBOT: &str = "hexapod";

/// The most worker threads a verb accepts: as many as a training config may ask for.
pub const MAX_THREADS: u64 = crate::train::MAX_THREADS as u64;

/// `--policy` and `--robot`: the policy a verb drives.
#[derive(Debug, Clone, Args)]
pub struct PolicyArgs {
    /// Policy checkpoint, or a built-in fixed policy: `zero` (stand still) or `march`
    /// (open-loop march in place).
    #[arg(long, value_name = "CKPT")]
    pub policy: String,
    /// Robot (name or TOML) for a built-in policy (default: hexapod); a checkpoint knows its
    /// robot and refuses another.
    #[arg(long)]
    pub robot: Option<String>,
    #[command(flatten)]
    pub collider: ColliderArg,
}

impl PolicyArgs {
    /// A built-in controller by its name, else the checkpoint file or run folder `--policy`
    /// names.
    pub fn load(&self) -> anyhow::Result<PolicySource> {
        let robot = self.robot.as_deref().unwrap_or(DEFAULT_ROBOT);
        let mut source = match builtin_policy(&self.policy, robot)? {
            Some(source) => source,
            None => checkpoint_source(std::path::Path::new(&self.policy), self.robot.as_deref())?,
        };
        self.collider.apply(&mut source.env);
        Ok(source)
    }
}

/// `--collider`: the narrow phase the verb's envs use against heightfields.
#[derive(Debug, Clone, Copy, Args)]
pub struct ColliderArg {
    /// Terrain collider, mujoco or exact (default: what the checkpoint recorded, else the
    /// robot TOML's `[terrain_contacts] collider`).
    #[arg(long, value_name = "mujoco|exact")]
    pub collider: Option<TerrainCollider>,
}

impl ColliderArg {
    /// Sets `env.terrain_collider` when the flag was given.
    pub fn apply(&self, env: &mut EnvConfig) {
        if let Some(c) = self.collider {
            env.terrain_collider = c.into();
        }
    }

    /// The flag's collider, else the robot's.
    pub fn resolve(&self, robot: &crate::robot::Robot) -> TerrainCollider {
        self.collider
            .unwrap_or(robot.config.terrain_contacts.collider)
    }
}

/// `--threads`: the size of the verb's worker pool.
#[derive(Debug, Clone, Copy, Args)]
pub struct ThreadsArg {
    /// Worker threads (a dedicated rayon pool; 1 to 1024).
    #[arg(
        long,
        default_value_t = 1,
        value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=MAX_THREADS)
    )]
    pub threads: usize,
}

/// `--json`: print only the JSON report.
#[derive(Debug, Clone, Copy, Args)]
pub struct JsonArg {
    /// Print only the JSON object (still the last line).
    #[arg(long)]
    pub json: bool,
}

/// How videos are filmed (docs/video.md), for `play --video` and the evaluations' `--video`.
#[derive(Debug, Clone, Copy, Args)]
pub struct FrameArgs {
    /// Frame size of the video.
    #[arg(long, value_name = "WxH", default_value = "1280x720", value_parser = parse_size)]
    pub size: VideoSize,
    /// Frames per second of the video.
    #[arg(long, default_value_t = 50)]
    pub fps: u32,
    /// Draw contact points and contact force arrows.
    #[arg(long)]
    pub contacts: bool,
    /// Anti-aliasing samples per pixel (0 = off; fewer render faster).
    #[arg(long, default_value_t = 4, value_parser = clap::value_parser!(u32).range(0..=16))]
    pub samples: u32,
    /// Camera azimuth, degrees: 90 films the robot's right side as it walks along +x (stairs
    /// in profile), 120 from ahead and to its right.
    #[arg(long, default_value_t = 120.0, allow_hyphen_values = true)]
    pub azimuth: f64,
    /// Camera elevation, degrees (negative looks down).
    #[arg(long, default_value_t = -20.0, allow_hyphen_values = true)]
    pub elevation: f64,
}

impl FrameArgs {
    pub fn options(&self) -> VideoOptions {
        VideoOptions {
            size: self.size,
            fps: self.fps,
            contacts: self.contacts,
            samples: self.samples,
            azimuth_deg: self.azimuth,
            elevation_deg: self.elevation,
        }
    }
}

/// `--video DIR` of an evaluation: one clip per test.
#[derive(Debug, Clone, Args)]
pub struct ClipArgs {
    /// Film each test into DIR (one H.264 MP4 per test, or GIF with --gif), rendered headless
    /// by MuJoCo.
    #[arg(long = "video", value_name = "DIR")]
    pub dir: Option<std::path::PathBuf>,
    /// Clips as GIF instead of MP4.
    #[arg(long, requires = "dir")]
    pub gif: bool,
    #[command(flatten)]
    pub frames: FrameArgs,
}

impl ClipArgs {
    /// No clips (for callers that build the arguments in code).
    pub fn none() -> ClipArgs {
        ClipArgs {
            dir: None,
            gif: false,
            frames: FrameArgs {
                size: VideoSize::default(),
                fps: VideoOptions::default().fps,
                contacts: false,
                samples: VideoOptions::default().samples,
                azimuth: VideoOptions::default().azimuth_deg,
                elevation: VideoOptions::default().elevation_deg,
            },
        }
    }

    /// The clip folder, opened (created, checked) before the evaluation runs.
    pub fn open(&self) -> anyhow::Result<Option<crate::eval::Clips>> {
        Ok(match &self.dir {
            Some(dir) => Some(crate::eval::Clips::new(
                dir,
                self.frames.options(),
                self.gif,
            )?),
            None => None,
        })
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(Parser)]
    struct Threads {
        #[command(flatten)]
        threads: ThreadsArg,
    }

    fn parse(args: &[&str]) -> Result<usize, clap::Error> {
        Threads::try_parse_from(std::iter::once("t").chain(args.iter().copied()))
            .map(|t| t.threads.threads)
    }

    #[test]
    fn threads_default_to_one_and_stay_within_bounds() {
        assert_eq!(parse(&[]).unwrap(), 1);
        assert_eq!(parse(&["--threads", "1"]).unwrap(), 1);
        assert_eq!(parse(&["--threads", "1024"]).unwrap(), 1024);
        for bad in ["0", "1025", "two"] {
            let err = parse(&["--threads", bad]).unwrap_err();
            assert_eq!(err.kind(), clap::error::ErrorKind::ValueValidation, "{bad}");
        }
    }
}
