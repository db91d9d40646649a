//! `gaitforge play --policy CKPT [--terrain PRESET] [--command vx,vy,wz] --seconds S --out
//! rollout.mcap`: a rollout log viewable in Foxglove.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::args::{FrameArgs, PolicyArgs};
use super::policy_source::PolicySource;
use crate::eval::{PlayConfig, play};
use crate::shipped_files::shipped_path;
use crate::video::{VideoRecorder, VideoStats};

#[derive(Debug, Args)]
pub struct PlayArgs {
    #[command(flatten)]
    pub source: PolicyArgs,
    /// Terrain preset (TOML); the robot's flat floor if not given.
    #[arg(long, value_name = "PRESET.toml")]
    pub terrain: Option<PathBuf>,
    /// Velocity command held throughout: vx,vy,yaw_rate (m/s, m/s, rad/s).
    #[arg(long, value_name = "VX,VY,WZ", default_value = "0.5,0,0",
          value_parser = parse_command, allow_hyphen_values = true)]
    pub command: [f64; 3],
    /// Length of the rollout, s.
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Where to write the log (MCAP).
    #[arg(long, value_name = "PATH.mcap", default_value = "rollout.mcap")]
    pub out: PathBuf,
    /// Foot force above which a foot counts as in contact, N (0 = 2% of the robot's weight).
    #[arg(long, default_value_t = 0.0)]
    pub contact_threshold: f64,
    #[command(flatten)]
    pub video: VideoArgs,
}

/// Filming a rollout (docs/video.md).
#[derive(Debug, Clone, Args)]
pub struct VideoArgs {
    /// Also film the rollout: .mp4 (H.264) or .gif, rendered headless by MuJoCo.
    #[arg(long, value_name = "OUT.mp4|OUT.gif")]
    pub video: Option<PathBuf>,
    #[command(flatten)]
    pub frames: FrameArgs,
}

/// What `play` did.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct PlayOutcome {
    pub out: PathBuf,
    pub robot: String,
    pub policy: String,
    pub steps: usize,
    pub seconds: f64,
    pub falls: u32,
    pub distance_m: f64,
    pub mean_velocity: [f64; 3],
    /// The video, if one was made, and what filming cost.
    pub video: Option<PathBuf>,
    pub video_stats: Option<VideoStats>,
}

pub fn execute(args: &PlayArgs, mut source: PolicySource) -> anyhow::Result<PlayOutcome> {
    let terrain = args.terrain.as_deref().map(shipped_path).transpose()?;
    let mut env = source.evaluation_env(terrain.as_deref())?;
    let play_cfg = PlayConfig {
        seconds: args.seconds,
        command: args.command,
        contact_threshold_n: args.contact_threshold,
        policy_name: source.name.clone(),
        terrain_name: terrain
            .as_ref()
            .map_or("flat".into(), |t| t.display().to_string()),
    };
    // Opened before the rollout, so that a bad path or a missing GL library fails at once.
    let mut recorder = args
        .video
        .video
        .as_deref()
        .map(|path| VideoRecorder::create(path, &env, 0, &args.video.frames.options()))
        .transpose()?;
    let s = play(
        &mut env,
        source.policy.as_mut(),
        &play_cfg,
        &args.out,
        recorder.as_mut(),
    )?;
    let (video, video_stats) = match recorder {
        Some(r) => {
            let (path, stats) = r.finish()?;
            (Some(path), Some(stats))
        }
        None => (None, None),
    };
    Ok(PlayOutcome {
        out: args.out.clone(),
        robot: env.robot().config.name.clone(),
        policy: source.name,
        steps: s.steps,
        seconds: s.steps as f64 * env.policy_dt(),
        falls: s.falls,
        distance_m: s.distance,
        mean_velocity: s.mean_velocity,
        video,
        video_stats,
    })
}

/// Runs `play`; the last line printed is a JSON object.
pub fn run(args: PlayArgs) -> anyhow::Result<ExitCode> {
    let o = execute(&args, args.source.load()?)?;
    let [vx, vy, wz] = o.mean_velocity;
    println!(
        "played {} for {:.1} s ({} steps): {} fall(s), moved {:.2} m, mean velocity vx {vx:.3} \
         m/s, vy {vy:.3} m/s, yaw rate {wz:.3} rad/s",
        o.policy, o.seconds, o.steps, o.falls, o.distance_m
    );
    println!("wrote {} (open it in Foxglove)", o.out.display());
    if let (Some(path), Some(stats)) = (&o.video, &o.video_stats) {
        println!(
            "wrote {}: {} frames, rendered and encoded at {:.1} frames/s (render {:.1} s, \
             encode {:.1} s)",
            path.display(),
            stats.frames,
            stats.frames_per_s(),
            stats.render_s,
            stats.encode_s
        );
    }
    println!("{}", serde_json::to_string(&o)?);
    Ok(ExitCode::SUCCESS)
}

/// Parses `vx,vy,wz` (m/s, m/s, rad/s).
pub fn parse_command(s: &str) -> Result<[f64; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected vx,vy,wz (three numbers), got {s:?}"));
    }
    let mut out = [0.0; 3];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .map_err(|e| format!("{p:?} in {s:?}: {e}"))?;
        if !o.is_finite() {
            return Err(format!("{p:?} in {s:?} is not finite"));
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commands_parse_with_signs_and_spaces() {
        assert_eq!(parse_command("0.5,0,0"), Ok([0.5, 0.0, 0.0]));
        assert_eq!(parse_command("-0.3, 0.1 ,-1"), Ok([-0.3, 0.1, -1.0]));
        assert!(parse_command("1,2").is_err());
        assert!(parse_command("a,0,0").is_err());
        assert!(parse_command("nan,0,0").is_err());
    }
}
