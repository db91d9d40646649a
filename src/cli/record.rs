//! `gaitforge record --policy CKPT --out experience.mcap`: drives the policy through the
//! paper's experience sequence on flat ground and writes the AMP states to MCAP.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::args::PolicyArgs;
use super::policy_source::PolicySource;
use crate::eval::{RecordConfig, record_experience};
use crate::log::write_experience;

#[derive(Debug, Args)]
pub struct RecordArgs {
    #[command(flatten)]
    pub source: PolicyArgs,
    /// Where to write the dataset (MCAP).
    #[arg(long, value_name = "PATH.mcap", default_value = "experience.mcap")]
    pub out: PathBuf,
    /// Seconds driven under the first command before recording starts (not recorded).
    #[arg(long, default_value_t = 1.0)]
    pub warmup_s: f64,
    /// Write the dataset even if an episode ended (a fall) while recording.
    #[arg(long)]
    pub allow_falls: bool,
}

/// What `record` wrote.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RecordOutcome {
    pub out: PathBuf,
    pub robot: String,
    pub policy: String,
    pub frames: usize,
    pub seconds: f64,
    pub amp_dim: usize,
    pub resets: u32,
}

/// Records and writes the dataset; errors (nothing written) if the robot fell, unless
/// `--allow-falls`.
pub fn execute(args: &RecordArgs, mut source: PolicySource) -> anyhow::Result<RecordOutcome> {
    let mut env = source.evaluation_env(None)?;
    let rec = RecordConfig {
        warmup_steps: (args.warmup_s.max(0.0) / env.policy_dt()).round() as usize,
        policy_name: source.name.clone(),
        ..RecordConfig::default()
    };
    let exp = record_experience(&mut env, source.policy.as_mut(), &rec)?;
    if exp.meta.resets > 0 && !args.allow_falls {
        anyhow::bail!(
            "{} fell {} time(s) while recording; nothing written to {} (pass --allow-falls to \
             keep such a dataset)",
            source.name,
            exp.meta.resets,
            args.out.display()
        );
    }
    write_experience(&args.out, &exp.meta, &exp.frames)?;
    Ok(RecordOutcome {
        out: args.out.clone(),
        robot: exp.meta.robot.clone(),
        policy: source.name,
        frames: exp.frames.len(),
        seconds: exp.frames.len() as f64 * exp.meta.dt,
        amp_dim: exp.dim(),
        resets: exp.meta.resets,
    })
}

/// Runs `record`; the last line printed is a JSON object.
pub fn run(args: RecordArgs) -> anyhow::Result<ExitCode> {
    let out = execute(&args, args.source.load()?)?;
    let segments: Vec<String> = RecordConfig::default()
        .sequence
        .iter()
        .map(|s| {
            let [vx, vy, wz] = s.velocity;
            format!("{} ({vx}, {vy}, {wz}) x {}", s.name, s.steps)
        })
        .collect();
    println!(
        "recorded {} frames ({:.2} s, AMP state {}) of {} driven by {}: {}",
        out.frames,
        out.seconds,
        out.amp_dim,
        out.robot,
        out.policy,
        segments.join(", ")
    );
    println!("wrote {}", out.out.display());
    println!("{}", serde_json::to_string(&out)?);
    Ok(ExitCode::SUCCESS)
}
