//! `gaitforge distill` end to end on a tiny stage-2 teacher: the DAgger loop, its metrics,
//! checkpoint and resume, determinism across thread counts, and the student as an eval policy.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gaitforge::cli::checkpoint_source;
use gaitforge::config::load_toml_with_overrides;
use gaitforge::train::distill::{DistillConfig, STUDENT_KIND, distill, read_student_metadata};
use gaitforge::train::{CHECKPOINT_FILE, METRICS_FILE, RunOptions, TrainConfig, train};

const STAGE2: &str = "configs/hexapod_stage2.toml";
const STUDENT: &str = "configs/hexapod_student.toml";

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-distill-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn quiet(resume: bool) -> RunOptions {
    RunOptions {
        resume,
        progress: false,
    }
}

/// A one-iteration stage-2 teacher on a 2 x 2 tile curriculum, trained once per test.
fn tiny_teacher(name: &str) -> PathBuf {
    let terrain = std::env::temp_dir().join(format!(
        "gaitforge-distill-terrain-{name}-{}.toml",
        std::process::id()
    ));
    std::fs::write(
        &terrain,
        "levels = 2\ncolumns = 2\ntile_size = 4.0\nhorizontal_scale = 0.1\nborder = 1.0\n\
         platform_size = 2.0\n[proportions]\nslope = 1.0\nstairs_up = 1.0\n",
    )
    .unwrap();
    let sets: Vec<String> = vec![
        "iterations=1".into(),
        format!("terrain={:?}", terrain.display().to_string()),
        "threads=2".into(),
        "init_from=\"\"".into(),
        "env.num_envs=8".into(),
        "env.randomization.model_pool=2".into(),
        "ppo.num_steps_per_env=8".into(),
        "ppo.num_mini_batches=2".into(),
        "ppo.num_learning_epochs=1".into(),
        "policy.actor_hidden=[32, 16]".into(),
        "policy.critic_hidden=[32, 16]".into(),
        "amp.hidden=[32, 16]".into(),
        "amp.batch_size=32".into(),
        "amp.updates_per_iteration=1".into(),
        "amp.replay_capacity=100".into(),
    ];
    let cfg: TrainConfig = load_toml_with_overrides(Path::new(STAGE2), &sets).unwrap();
    let dir = temp(&format!("teacher-{name}"));
    train(&cfg, &dir, &quiet(false), &AtomicBool::new(false)).unwrap();
    dir
}

/// The shipped student config shrunk to seconds on `teacher`.
fn tiny(teacher: &Path, iterations: usize, threads: usize) -> DistillConfig {
    let sets: Vec<String> = vec![
        format!("teacher={:?}", teacher.display().to_string()),
        format!("iterations={iterations}"),
        format!("threads={threads}"),
        "num_steps_per_env=8".into(),
        "checkpoint_every=1".into(),
        "teacher_share.start=0.5".into(),
        "teacher_share.end_iteration=2".into(),
        "student.memory_hidden=16".into(),
        "student.memory_layers=2".into(),
        "student.latent_hidden=[16]".into(),
        "student.num_mini_batches=2".into(),
        "student.num_learning_epochs=2".into(),
        "student.grad_shards=2".into(),
        "student.tile_sequences=2".into(),
    ];
    load_toml_with_overrides(Path::new(STUDENT), &sets).unwrap()
}

fn metrics(dir: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    (header, rows)
}

fn column(header: &[String], rows: &[Vec<String>], name: &str) -> Vec<f64> {
    let i = header
        .iter()
        .position(|h| h == name)
        .unwrap_or_else(|| panic!("no column {name}: {header:?}"));
    rows.iter().map(|r| r[i].parse().unwrap()).collect()
}

#[test]
fn distills_checkpoints_resumes_and_evaluates() {
    let teacher = tiny_teacher("main");
    let dir = temp("main");
    let stop = AtomicBool::new(false);
    let out = distill(&tiny(&teacher, 6, 2), &dir, &quiet(false), &stop).unwrap();
    assert_eq!((out.iterations, out.policy_steps), (6, 6 * 8 * 8));
    let (header, rows) = metrics(&dir);
    assert_eq!(rows.len(), 6);
    let share = column(&header, &rows, "teacher_share");
    assert_eq!(share, [0.5, 0.25, 0.0, 0.0, 0.0, 0.0]);
    let imitation = column(&header, &rows, "imitation_loss");
    let reconstruction = column(&header, &rows, "reconstruction_loss");
    assert!(
        imitation
            .iter()
            .chain(&reconstruction)
            .all(|v| v.is_finite() && *v >= 0.0)
    );
    // The student fits its teacher: fresh g_m and LSTM, so the latent error falls fastest.
    assert!(
        reconstruction[5] < reconstruction[0],
        "reconstruction {reconstruction:?}"
    );
    for name in [
        "level/mean",
        "level/stairs_up",
        "collect_s",
        "learn_s",
        "steps_per_s",
    ] {
        assert!(header.iter().any(|h| h == name), "no column {name}");
    }

    let meta = read_student_metadata(&dir.join(CHECKPOINT_FILE)).unwrap();
    assert_eq!(meta.iteration, 6);
    assert_eq!(meta.robot, "hexapod");
    // Taken from the teacher: its latent [l_e, l_p] and its low-level widths.
    assert_eq!(meta.config.student.latent_dim, 24);
    assert_eq!(meta.config.student.low_level_hidden, [32, 16]);
    let kind = gaitforge::checkpoint::load_metadata(&dir.join(CHECKPOINT_FILE))
        .unwrap()
        .kind;
    assert_eq!(kind, STUDENT_KIND);

    let resumed = distill(&tiny(&teacher, 7, 2), &dir, &quiet(true), &stop).unwrap();
    assert_eq!((resumed.iterations, resumed.policy_steps), (7, 8 * 8));
    let (_, rows) = metrics(&dir);
    let iterations: Vec<&str> = rows.iter().map(|r| r[0].as_str()).collect();
    assert_eq!(iterations, ["1", "2", "3", "4", "5", "6", "7"]);

    // The student drives like any policy; its memory makes it recurrent.
    let mut source = checkpoint_source(&dir, None).unwrap();
    assert!(source.policy.recurrent_state().is_some());
    let mut env = source.evaluation_env(None).unwrap();
    let mut actions = vec![0.0f32; env.num_actions()];
    for _ in 0..5 {
        let obs = env.buffers.actor_obs.clone();
        source.policy.act(&obs, &mut actions);
        assert!(actions.iter().all(|a| a.is_finite() && a.abs() <= 1.0));
        env.step(&actions);
    }
    for d in [dir, teacher] {
        std::fs::remove_dir_all(d).unwrap();
    }
}

/// Every tensor's bytes, in name order.
fn tensor_bytes(file: &[u8]) -> Vec<u8> {
    let st = safetensors::SafeTensors::deserialize(file).unwrap();
    let mut names = st.names();
    names.sort();
    names
        .iter()
        .flat_map(|n| st.tensor(n).unwrap().data().to_vec())
        .collect()
}

#[test]
fn one_and_two_threads_distill_the_same_student() {
    let teacher = tiny_teacher("threads");
    let stop = AtomicBool::new(false);
    let runs: Vec<Vec<u8>> = [1, 2]
        .iter()
        .map(|&threads| {
            let dir = temp(&format!("threads-{threads}"));
            distill(&tiny(&teacher, 3, threads), &dir, &quiet(false), &stop).unwrap();
            let bytes = std::fs::read(dir.join(CHECKPOINT_FILE)).unwrap();
            std::fs::remove_dir_all(&dir).unwrap();
            tensor_bytes(&bytes)
        })
        .collect();
    // The metadata records the thread count; the tensors must not depend on it.
    assert!(runs[0] == runs[1], "the student tensors differ");
    std::fs::remove_dir_all(teacher).unwrap();
}

#[test]
fn a_stage1_policy_is_refused_as_teacher() {
    let dir = temp("stage1");
    let cfg = tiny(Path::new("policies/hexapod_stage1"), 1, 1);
    let err = format!(
        "{:#}",
        distill(&cfg, &dir, &quiet(false), &AtomicBool::new(false)).unwrap_err()
    );
    assert!(err.contains("hexapod_stage1"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
