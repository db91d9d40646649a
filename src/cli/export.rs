//! `gaitforge export --policy CKPT --onnx OUT.onnx`: the actor as ONNX, then checked by running
//! the written file with tract beside gaitforge's own policy on a rollout. `--weights
//! OUT.safetensors` writes a student's checkpoint without its optimizer state, the file to
//! ship.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use super::policy_source::checkpoint_source;
use crate::eval::checkpoint_file;
use crate::export::{ExportableActor, JointTargets, compare_on_rollout};
use crate::robot::{Robot, robot_config_path};
use crate::train::distill::{
    StudentCheckpointError, load_student_policy, read_student_metadata, save_student_weights,
};

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Checkpoint file or run folder: stage 1, stage-2 teacher or student.
    #[arg(long, value_name = "CKPT")]
    pub policy: PathBuf,
    /// Where to write the ONNX model.
    #[arg(long, value_name = "OUT.onnx")]
    pub onnx: Option<PathBuf>,
    /// Where to write a student's weights without its optimizer state (a third of the
    /// checkpoint's size; `play`, `eval` and `export` read it, a resume does not).
    #[arg(long, value_name = "OUT.safetensors")]
    pub weights: Option<PathBuf>,
    /// Policy steps of the check rollout (0: no check).
    #[arg(long, default_value_t = 200, value_name = "N")]
    pub check_steps: u64,
    /// Terrain preset of the check rollout (default: the robot's flat floor).
    #[arg(long, value_name = "PATH.toml")]
    pub terrain: Option<PathBuf>,
    /// Largest action difference the check accepts, in action units.
    #[arg(long, default_value_t = 1e-4, value_name = "X")]
    pub tolerance: f32,
}

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    if args.onnx.is_none() && args.weights.is_none() {
        anyhow::bail!("nothing to write: give --onnx OUT.onnx, --weights OUT.safetensors or both");
    }
    for out in args.onnx.iter().chain(&args.weights) {
        if out.is_dir() {
            anyhow::bail!("{} is a folder; name the file to write", out.display());
        }
    }
    let mut summary = json!({
        "policy": checkpoint_file(&args.policy).display().to_string(),
        "onnx": null,
        "check": null,
        "weights": null,
    });
    if let Some(out) = &args.weights {
        let bytes = write_weights(&args.policy, out)?;
        eprintln!("wrote {} (student weights, {bytes} bytes)", out.display());
        summary["weights"] = json!({"file": out.display().to_string(), "bytes": bytes});
    }
    let ok = match &args.onnx {
        Some(onnx) => export_onnx(&args, onnx, &mut summary)?,
        None => true,
    };
    println!("{summary}");
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}

/// Writes the student checkpoint `policy` as weights only; returns the file's size.
fn write_weights(policy: &Path, out: &Path) -> anyhow::Result<u64> {
    let file = checkpoint_file(policy);
    let state = match read_student_metadata(&file) {
        Ok(state) => state,
        Err(StudentCheckpointError::Kind { found, .. }) => anyhow::bail!(
            "--weights: {} is a `{found}` checkpoint; weights-only files are written for \
             students",
            file.display()
        ),
        Err(e) => return Err(e.into()),
    };
    let dof = Robot::load(robot_config_path(&state.robot))
        .with_context(|| format!("{}: robot `{}`", file.display(), state.robot))?
        .dof();
    let (student, state) = load_student_policy(&file, dof)?;
    save_student_weights(out, &student, &state)
        .with_context(|| format!("writing {}", out.display()))?;
    Ok(std::fs::metadata(out)
        .with_context(|| format!("reading {}", out.display()))?
        .len())
}

/// Writes and checks the ONNX model; whether the check passed.
fn export_onnx(
    args: &ExportArgs,
    onnx: &Path,
    summary: &mut serde_json::Value,
) -> anyhow::Result<bool> {
    let actor = ExportableActor::load(&args.policy)?;
    let bytes = actor.write_onnx(onnx)?;
    let state = actor
        .shape
        .lstm()
        .map(|(l, h)| format!(", h_in / c_in [{l}, batch, {h}] -> h_out / c_out"))
        .unwrap_or_default();
    eprintln!(
        "wrote {} ({} actor, {bytes} bytes): obs [batch, {}]{state} -> actions, joint_targets \
         [batch, {}]",
        onnx.display(),
        actor.shape.name(),
        actor.obs_range.len(),
        actor.robot.dof(),
    );
    for (key, value) in [
        ("onnx", json!(onnx.display().to_string())),
        ("kind", json!(actor.shape.name())),
        ("bytes", json!(bytes)),
        ("obs_size", json!(actor.obs_range.len())),
        ("actions", json!(actor.robot.dof())),
    ] {
        summary[key] = value;
    }
    let mut ok = true;
    if args.check_steps > 0 {
        let mut source = checkpoint_source(&args.policy, None)?;
        let mut env = source.evaluation_env(args.terrain.as_deref())?;
        let mut runtime = actor.runtime(onnx)?;
        let r = &actor.robot.config;
        let targets = JointTargets {
            nominal_pose: &r.nominal_pose,
            action_scale: r.action_scale,
            clip_actions: actor.env.clip_actions,
        };
        let report = compare_on_rollout(
            &mut env,
            source.policy.as_mut(),
            &mut runtime,
            args.check_steps,
            targets,
        )
        .with_context(|| format!("checking {} with tract", onnx.display()))?;
        ok = report.max_action_diff <= args.tolerance;
        eprintln!(
            "checked with tract over {} steps ({} resets): max |action diff| {:.2e}, max |joint \
             target diff| {:.2e} rad: {}",
            report.steps,
            report.resets,
            report.max_action_diff,
            report.max_target_diff,
            if ok { "ok" } else { "ABOVE --tolerance" }
        );
        summary["check"] = serde_json::to_value(report)?;
    }
    Ok(ok)
}
