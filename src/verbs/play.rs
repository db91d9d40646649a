//! `gaitforge play --policy CKPT [--terrain PRESET] [--command vx,vy,wz] --seconds S --out
//! rollout.mcap`: a rollout log viewable in Foxglove.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::{PolicySource, parse_command, resolve_path};
use crate::env::VecEnv;
use crate::eval::{PlayConfig, evaluation_config, play};

#[derive(Debug, Args)]
pub struct PlayArgs {
    /// Policy checkpoint, or a built-in fixed policy: `zero` (stand still) or `march`
    /// (open-loop march in place).
    #[arg(long, value_name = "CKPT")]
    pub policy: String,
    /// Robot (name or TOML) for a built-in policy; a checkpoint knows its robot.
    #[arg(long, default_value = "hexapod")]
    pub robot: String,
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
}

pub fn execute(args: &PlayArgs, mut source: PolicySource) -> anyhow::Result<PlayOutcome> {
    let cfg = evaluation_config(&source.env);
    let terrain = args.terrain.as_deref().map(resolve_path);
    let mut env = VecEnv::new(&source.robot_config, terrain.as_deref(), cfg, 1)
        .with_context(|| format!("building the env for {}", source.name))?;
    let play_cfg = PlayConfig {
        seconds: args.seconds,
        command: args.command,
        contact_threshold_n: args.contact_threshold,
        policy_name: source.name.clone(),
        terrain_name: terrain
            .as_ref()
            .map_or("flat".into(), |t| t.display().to_string()),
    };
    let s = play(&mut env, source.policy.as_mut(), &play_cfg, &args.out)?;
    Ok(PlayOutcome {
        out: args.out.clone(),
        robot: env.robot().config.name.clone(),
        policy: source.name,
        steps: s.steps,
        seconds: s.steps as f64 * env.policy_dt(),
        falls: s.falls,
        distance_m: s.distance,
        mean_velocity: s.mean_velocity,
    })
}

/// Runs `play`; the last line printed is a JSON object.
pub fn run(args: PlayArgs, source: PolicySource) -> anyhow::Result<ExitCode> {
    let o = execute(&args, source)?;
    let [vx, vy, wz] = o.mean_velocity;
    println!(
        "played {} for {:.1} s ({} steps): {} fall(s), moved {:.2} m, mean velocity vx {vx:.3} \
         m/s, vy {vy:.3} m/s, yaw rate {wz:.3} rad/s",
        o.policy, o.seconds, o.steps, o.falls, o.distance_m
    );
    println!("wrote {} (open it in Foxglove)", o.out.display());
    println!("{}", serde_json::to_string(&o)?);
    Ok(ExitCode::SUCCESS)
}
