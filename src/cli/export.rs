//! `gaitforge export --policy CKPT --onnx OUT.onnx`: the actor as ONNX, then checked by running
//! the written file with tract beside gaitforge's own policy on a rollout.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use serde_json::json;

use super::policy_source::checkpoint_source;
use crate::export::{ExportableActor, JointTargets, compare_on_rollout};

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// Checkpoint file or run folder: stage 1, stage-2 teacher or student.
    #[arg(long, value_name = "CKPT")]
    pub policy: PathBuf,
    /// Where to write the ONNX model.
    #[arg(long, value_name = "OUT.onnx")]
    pub onnx: PathBuf,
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
    if args.onnx.is_dir() {
        anyhow::bail!(
            "--onnx {} is a folder; name the file to write",
            args.onnx.display()
        );
    }
    let actor = ExportableActor::load(&args.policy)?;
    let bytes = actor.write_onnx(&args.onnx)?;
    let state = actor
        .shape
        .lstm()
        .map(|(l, h)| format!(", h_in / c_in [{l}, batch, {h}] -> h_out / c_out"))
        .unwrap_or_default();
    eprintln!(
        "wrote {} ({} actor, {bytes} bytes): obs [batch, {}]{state} -> actions, joint_targets \
         [batch, {}]",
        args.onnx.display(),
        actor.shape.name(),
        actor.obs_range.len(),
        actor.robot.dof(),
    );
    let mut summary = json!({
        "onnx": args.onnx.display().to_string(),
        "policy": actor.file.display().to_string(),
        "kind": actor.shape.name(),
        "bytes": bytes,
        "obs_size": actor.obs_range.len(),
        "actions": actor.robot.dof(),
        "check": null,
    });
    let mut ok = true;
    if args.check_steps > 0 {
        let mut source = checkpoint_source(&args.policy, None)?;
        let mut env = source.evaluation_env(args.terrain.as_deref())?;
        let mut onnx = actor.runtime(&args.onnx)?;
        let r = &actor.robot.config;
        let targets = JointTargets {
            nominal_pose: &r.nominal_pose,
            action_scale: r.action_scale,
            clip_actions: actor.env.clip_actions,
        };
        let report = compare_on_rollout(
            &mut env,
            source.policy.as_mut(),
            &mut onnx,
            args.check_steps,
            targets,
        )
        .with_context(|| format!("checking {} with tract", args.onnx.display()))?;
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
    println!("{summary}");
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    })
}
