//! `gaitforge eval gait --policy CKPT [--json]`: the fixed command set, gait metrics, a gait
//! diagram and a velocity-tracking figure.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use crate::atomic_write::write_atomic;
use crate::cli::args::{ClipArgs, JsonArg, PolicyArgs};
use crate::cli::policy_source::PolicySource;
use crate::eval::{
    ClipInfo, GaitEvalConfig, GaitReport, eval_gait_filmed, gait_diagram_png, velocity_tracking_png,
};
use crate::shipped_files::shipped_path;

#[derive(Debug, Args)]
pub struct GaitArgs {
    #[command(flatten)]
    pub source: PolicyArgs,
    /// Terrain preset to walk on (default: the robot's flat floor), e.g. terrains/flat.toml
    /// for a flat heightfield, where `--collider` decides the foot contacts.
    #[arg(long, value_name = "PRESET.toml")]
    pub terrain: Option<PathBuf>,
    /// Folder for gait.png, velocity.png and gait.json.
    #[arg(long, value_name = "DIR", default_value = "eval")]
    pub out: PathBuf,
    /// Seconds each command is held.
    #[arg(long, default_value_t = 4.0)]
    pub seconds: f64,
    /// Seconds at the start of each command not measured (transients).
    #[arg(long, default_value_t = 1.0)]
    pub discard_s: f64,
    /// Foot force above which a foot counts as in contact, N (0 = 2% of the robot's weight).
    #[arg(long, default_value_t = 0.0)]
    pub contact_threshold: f64,
    #[command(flatten)]
    pub video: ClipArgs,
    #[command(flatten)]
    pub json: JsonArg,
}

/// Files `eval gait` wrote, with its report.
#[derive(Debug, Clone)]
pub struct GaitOutcome {
    pub report: GaitReport,
    /// The clips of `--video DIR`, one per command.
    pub clips: Vec<ClipInfo>,
    pub gait_png: PathBuf,
    pub velocity_png: PathBuf,
    pub json: PathBuf,
}

pub fn execute(args: &GaitArgs, mut source: PolicySource) -> anyhow::Result<GaitOutcome> {
    let terrain = args.terrain.as_deref().map(shipped_path).transpose()?;
    let mut env = source.evaluation_env(terrain.as_deref())?;
    let mut eval = GaitEvalConfig {
        discard_s: args.discard_s,
        contact_threshold_n: args.contact_threshold,
        ..GaitEvalConfig::default()
    };
    for c in &mut eval.commands {
        c.seconds = args.seconds;
    }
    let mut clips = args.video.open()?;
    let report = eval_gait_filmed(&mut env, source.policy.as_mut(), &eval, clips.as_mut())?;
    let clips: Vec<ClipInfo> = clips.map(|c| c.written().to_vec()).unwrap_or_default();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let title = format!(
        "{} ({} gait) driven by {}\n{}",
        report.robot,
        report.gait,
        source.name,
        report.summary_line()
    );
    let gait_png = args.out.join("gait.png");
    let group_names: Vec<String> = (0..report.groups.len())
        .map(|g| format!("{} {}", report.gait, (b'A' + g as u8) as char))
        .collect();
    gait_diagram_png(
        &report.trace,
        &env.robot().gait_groups,
        &group_names,
        &title,
        &gait_png,
    )?;
    let velocity_png = args.out.join("velocity.png");
    velocity_tracking_png(&report.trace, &title, &velocity_png)?;
    let json = args.out.join("gait.json");
    write_atomic(
        &json,
        (serde_json::to_string_pretty(&report)? + "\n").as_bytes(),
    )
    .with_context(|| format!("writing {}", json.display()))?;
    Ok(GaitOutcome {
        report,
        clips,
        gait_png,
        velocity_png,
        json,
    })
}

fn opt(v: Option<f64>) -> String {
    v.map_or("-".into(), |x| format!("{x:.3}"))
}

/// Runs `eval gait`; the last line printed is the report as one JSON object.
pub fn run(args: GaitArgs) -> anyhow::Result<ExitCode> {
    let o = execute(&args, args.source.load()?)?;
    let r = &o.report;
    if !args.json.json {
        println!(
            "{} ({} gait), {:.1} s measured, contact above {:.2} N",
            r.robot, r.gait, r.measured_s, r.contact_threshold_n
        );
        println!(
            "  {:<12} {:>6} {:>7} {:>7}",
            "foot", "duty", "phase", "conc."
        );
        for (i, foot) in r.feet.iter().enumerate() {
            println!(
                "  {:<12} {:>6.3} {:>7} {:>7}",
                foot,
                r.duty_factor[i],
                opt(r.phase[i]),
                opt(r.phase_concentration[i])
            );
        }
        println!(
            "  {:<10} {:>16} {:>6} {:>6} {:>9} {:>9} {:>5}",
            "command", "mean vx,vy,wz", "spread", "offset", "lin rms", "yaw rms", "falls"
        );
        for s in &r.segments {
            let [vx, vy, wz] = s.mean_velocity;
            println!(
                "  {:<10} {:>16} {:>6} {:>6} {:>9.3} {:>9.3} {:>5}",
                s.name,
                format!("{vx:.2},{vy:.2},{wz:.2}"),
                opt(s.group_phase_spread),
                opt(s.group_offset),
                s.lin_vel_rms_error,
                s.yaw_rate_rms_error,
                s.falls
            );
        }
        println!("  {}", r.summary_line());
        println!(
            "wrote {}, {}, {}",
            o.gait_png.display(),
            o.velocity_png.display(),
            o.json.display()
        );
        for c in &o.clips {
            println!(
                "wrote {} ({} frames at {:.1} frames/s)",
                c.path.display(),
                c.stats.frames,
                c.stats.frames_per_s()
            );
        }
    }
    println!("{}", serde_json::to_string(r)?);
    Ok(ExitCode::SUCCESS)
}
