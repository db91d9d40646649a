//! `gaitforge export`: the written ONNX file, run by tract (a Rust ONNX runtime independent of
//! gaitforge's networks), acts as the checkpoint does over a 200-step rollout, with the
//! student's LSTM state fed back from step to step; and it opens in onnxruntime.

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::atomic::AtomicBool;

use common::{quiet, temp, tiny_student, tiny_teacher};
use gaitforge::cli::checkpoint_source;
use gaitforge::export::{ExportableActor, FidelityReport, JointTargets, compare_on_rollout};
use gaitforge::train::distill::distill;
use tract_onnx::prelude::Framework;

/// gaitforge's float32 networks against tract's: the bound.
const TOLERANCE: f32 = 1e-5;

/// Exports `policy` into `dir` and drives both side by side for 200 steps on flat ground.
fn export_and_compare(policy: &Path, dir: &Path) -> (PathBuf, ExportableActor, FidelityReport) {
    std::fs::create_dir_all(dir).unwrap();
    let onnx = dir.join("policy.onnx");
    let actor = ExportableActor::load(policy).unwrap();
    actor.write_onnx(&onnx).unwrap();
    let mut source = checkpoint_source(policy, None).unwrap();
    let mut env = source.evaluation_env(None).unwrap();
    let mut runtime = actor.runtime(&onnx).unwrap();
    let r = &actor.robot.config;
    let targets = JointTargets {
        nominal_pose: &r.nominal_pose,
        action_scale: r.action_scale,
        clip_actions: actor.env.clip_actions,
    };
    let report =
        compare_on_rollout(&mut env, source.policy.as_mut(), &mut runtime, 200, targets).unwrap();
    (onnx, actor, report)
}

fn metadata(onnx: &Path) -> Vec<(String, String)> {
    let proto = tract_onnx::onnx().proto_model_for_path(onnx).unwrap();
    proto
        .metadata_props
        .iter()
        .map(|p| (p.key.clone(), p.value.clone()))
        .collect()
}

fn meta<'a>(m: &'a [(String, String)], key: &str) -> &'a str {
    m.iter()
        .find(|(k, _)| k == &format!("gaitforge.{key}"))
        .map(|(_, v)| v.as_str())
        .unwrap_or_else(|| panic!("no metadata key gaitforge.{key}"))
}

#[test]
fn the_stage1_policy_exports_and_tract_matches_it() {
    let dir = temp("export-stage1");
    let (onnx, actor, report) = export_and_compare(Path::new("policies/hexapod_stage1"), &dir);
    eprintln!("stage 1: {report:?}");
    assert_eq!(report.steps, 200);
    assert!(
        report.max_action_diff <= TOLERANCE && report.max_target_diff <= TOLERANCE,
        "{report:?}"
    );
    let m = metadata(&onnx);
    assert_eq!(meta(&m, "kind"), "mlp");
    assert_eq!(meta(&m, "observation_size"), "75");
    assert_eq!(meta(&m, "action_scale"), "0.25");
    let joints: Vec<String> = serde_json::from_str(meta(&m, "joints")).unwrap();
    assert_eq!(joints, actor.robot.config.joints);
    let slots: Vec<String> = serde_json::from_str(meta(&m, "observation_slots")).unwrap();
    assert_eq!(slots[0], "base_ang_vel_x");
    assert_eq!(slots.len(), 75);
    assert_eq!(meta(&m, "policy_dt"), "0.02");
    python_example(&onnx, &dir);
    std::fs::remove_dir_all(dir).unwrap();
}

#[test]
fn a_student_exports_with_its_memory_as_inputs_and_outputs() {
    let teacher = tiny_teacher("export");
    let student = temp("export-student-run");
    distill(
        &tiny_student(&teacher, 2, 2),
        &student,
        &quiet(false),
        &AtomicBool::new(false),
    )
    .unwrap();
    let dir = temp("export-student");

    let (onnx, actor, report) = export_and_compare(&student, &dir);
    eprintln!("student: {report:?}");
    assert!(
        report.max_action_diff <= TOLERANCE && report.max_target_diff <= TOLERANCE,
        "{report:?}"
    );
    // The tiny student reads proprioception and the command, not the teacher's whole input.
    assert_eq!(actor.obs_range, 0..63);
    let m = metadata(&onnx);
    assert_eq!(meta(&m, "kind"), "student");
    assert_eq!(
        (meta(&m, "lstm_layers"), meta(&m, "lstm_hidden")),
        ("2", "16")
    );
    let proto = tract_onnx::onnx().proto_model_for_path(&onnx).unwrap();
    let graph = proto.graph.unwrap();
    let names = |v: &[tract_onnx::pb::ValueInfoProto]| -> Vec<String> {
        v.iter().map(|i| i.name.clone()).collect()
    };
    assert_eq!(names(&graph.input), ["obs", "h_in", "c_in"]);
    assert_eq!(
        names(&graph.output),
        ["actions", "joint_targets", "h_out", "c_out"]
    );

    // The memory is what the comparison exercised: without feeding the state back, tract's
    // actions part from gaitforge's after the first step.
    let mut source = checkpoint_source(&student, None).unwrap();
    let mut env = source.evaluation_env(None).unwrap();
    let mut forgetful = actor.runtime(&onnx).unwrap();
    let mut actions = vec![0f32; env.num_actions()];
    let mut largest = 0f32;
    for _ in 0..20 {
        let obs = env.buffers.actor_obs.clone();
        source.policy.act(&obs, &mut actions);
        forgetful.reset();
        let step = forgetful.step(&obs).unwrap();
        for (a, b) in actions.iter().zip(&step.actions) {
            largest = largest.max((a - b).abs());
        }
        env.step(&actions);
    }
    assert!(
        largest > 100.0 * TOLERANCE,
        "memory had no effect: {largest}"
    );

    // The tiny teacher exports too (encoders on their slices of the observation).
    let teacher_dir = temp("export-teacher");
    let (_, teacher_actor, report) = export_and_compare(&teacher, &teacher_dir);
    eprintln!("teacher: {report:?}");
    assert_eq!(teacher_actor.obs_range, 0..292);
    assert!(report.max_action_diff <= TOLERANCE, "{report:?}");
    weights_only_student(&student, &teacher, &dir);
    for d in [dir, student, teacher, teacher_dir] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// `export --weights`: the student without Adam's moments, a third of the checkpoint, acts
/// bit for bit as the checkpoint; a resume from it and a teacher's `--weights` are refused.
fn weights_only_student(student: &Path, teacher: &Path, dir: &Path) {
    let export = |policy: &Path, out: &Path| {
        Command::new(env!("CARGO_BIN_EXE_gaitforge"))
            .args(["export", "--policy"])
            .arg(policy)
            .arg("--weights")
            .arg(out)
            .output()
            .unwrap()
    };
    let run = temp("export-weights-run");
    std::fs::create_dir_all(&run).unwrap();
    let weights = run.join("checkpoint.safetensors");
    let o = export(student, &weights);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let full = std::fs::metadata(student.join("checkpoint.safetensors"))
        .unwrap()
        .len();
    let slim_bytes = std::fs::read(&weights).unwrap();
    let slim = slim_bytes.len() as u64;
    // The two moments are as large as the weights, so dropping them saves at least twice the
    // weights' bytes (their names and shapes in the header as well).
    let weight_bytes: u64 = safetensors::SafeTensors::deserialize(&slim_bytes)
        .unwrap()
        .tensors()
        .iter()
        .map(|(_, t)| t.data().len() as u64)
        .sum();
    assert!(full - slim >= 2 * weight_bytes, "{slim} bytes of {full}");

    let mut a = checkpoint_source(student, None).unwrap();
    let mut b = checkpoint_source(&weights, None).unwrap();
    let mut env = a.evaluation_env(None).unwrap();
    let n = env.num_actions();
    let (mut x, mut y) = (vec![0f32; n], vec![0f32; n]);
    for _ in 0..10 {
        let obs = env.buffers.actor_obs.clone();
        a.policy.act(&obs, &mut x);
        b.policy.act(&obs, &mut y);
        assert_eq!(
            x.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            y.iter().map(|v| v.to_bits()).collect::<Vec<_>>()
        );
        env.step(&x);
    }

    for file in ["config.toml", "metrics.csv"] {
        std::fs::copy(student.join(file), run.join(file)).unwrap();
    }
    let err = distill(
        &tiny_student(teacher, 3, 2),
        &run,
        &quiet(true),
        &AtomicBool::new(false),
    )
    .unwrap_err();
    let err = format!("{err:#}");
    assert!(
        err.contains("weights only") && err.contains("checkpoint.safetensors"),
        "{err}"
    );

    let o = export(teacher, &dir.join("teacher_weights.safetensors"));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("students"),
        "{stderr}"
    );
    std::fs::remove_dir_all(run).unwrap();
}

/// Runs `docs/deploy_example.py` on the exported file when onnxruntime is importable: it
/// prints the metadata and the first actions, and must agree with tract.
fn python_example(onnx: &Path, dir: &Path) {
    let probe = Command::new("python3")
        .args(["-c", "import onnxruntime, numpy"])
        .output();
    match probe {
        Ok(out) if out.status.success() => {}
        Ok(out) => {
            eprintln!(
                "skipping the onnxruntime example: python3 cannot import onnxruntime and numpy \
                 ({}); `pip install onnxruntime numpy` enables it",
                String::from_utf8_lossy(&out.stderr)
                    .lines()
                    .last()
                    .unwrap_or("")
            );
            return;
        }
        Err(e) => {
            eprintln!("skipping the onnxruntime example: no python3 ({e})");
            return;
        }
    }
    // Reference: tract on the zero-state observation the example builds (level, standing).
    let actor = ExportableActor::load(Path::new("policies/hexapod_stage1")).unwrap();
    let mut runtime = actor.runtime(onnx).unwrap();
    let mut obs = vec![0f32; 75];
    obs[5] = -1.0;
    let reference = runtime.step(&obs).unwrap().actions;
    let expected = dir.join("expected.json");
    std::fs::write(&expected, serde_json::to_string(&reference).unwrap()).unwrap();
    let out = Command::new("python3")
        .arg("docs/deploy_example.py")
        .arg(onnx)
        .arg("--expect")
        .arg(&expected)
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{text}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(text.contains("actions match"), "{text}");
}

#[test]
fn a_folder_or_a_missing_checkpoint_is_refused_by_name() {
    let err = ExportableActor::load(Path::new("no/such/run"))
        .err()
        .unwrap();
    assert!(format!("{err:#}").contains("no/such/run"), "{err:#}");
}
