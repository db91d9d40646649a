//! Fixtures shared by the integration tests: temporary folders and tiny stage-2 teachers and
//! students that train in seconds. Each test binary uses some of them.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gaitforge::config::load_toml_with_overrides;
use gaitforge::train::distill::DistillConfig;
use gaitforge::train::{RunOptions, TrainConfig, train};

const STAGE2: &str = "configs/hexapod_stage2.toml";
const STUDENT: &str = "configs/hexapod_student.toml";

pub fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-test-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

pub fn quiet(resume: bool) -> RunOptions {
    RunOptions {
        resume,
        progress: false,
        new_discriminator: false,
    }
}

/// A 2 x 2 tile curriculum (slopes, stairs up) of 4 m tiles at 0.1 m, plus `extra` TOML,
/// written once per test.
pub fn tiny_terrain(name: &str, extra: &str) -> PathBuf {
    let terrain = std::env::temp_dir().join(format!(
        "gaitforge-test-terrain-{name}-{}.toml",
        std::process::id()
    ));
    std::fs::write(
        &terrain,
        format!(
            "levels = 2\ncolumns = 2\ntile_size = 4.0\nhorizontal_scale = 0.1\nborder = 1.0\n\
             platform_size = 2.0\n[proportions]\nslope = 1.0\nstairs_up = 1.0\n{extra}"
        ),
    )
    .unwrap();
    terrain
}

/// A one-iteration stage-2 teacher on a 2 x 2 tile curriculum, trained once per test.
pub fn tiny_teacher(name: &str) -> PathBuf {
    tiny_teacher_on(name, &tiny_terrain(name, ""))
}

/// [`tiny_teacher`] on the preset `terrain`.
pub fn tiny_teacher_on(name: &str, terrain: &Path) -> PathBuf {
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
pub fn tiny_student(teacher: &Path, iterations: usize, threads: usize) -> DistillConfig {
    let sets = tiny_student_sets(teacher, iterations, threads);
    load_toml_with_overrides(Path::new(STUDENT), &sets).unwrap()
}

/// The `--set` overrides of [`tiny_student`].
pub fn tiny_student_sets(teacher: &Path, iterations: usize, threads: usize) -> Vec<String> {
    vec![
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
    ]
}

/// Every tensor of a safetensors file, by name, as raw bytes.
pub fn tensors(path: &Path) -> Vec<(String, Vec<u8>)> {
    let bytes = std::fs::read(path).unwrap();
    let file = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let mut out: Vec<(String, Vec<u8>)> = file
        .tensors()
        .into_iter()
        .map(|(name, view)| (name, view.data().to_vec()))
        .collect();
    out.sort();
    out
}

/// Panics unless the two safetensors files hold the same tensors, bit for bit.
pub fn assert_same_tensors(a: &Path, b: &Path) {
    let (ta, tb) = (tensors(a), tensors(b));
    assert_eq!(ta.len(), tb.len(), "{} and {}", a.display(), b.display());
    for ((na, da), (nb, db)) in ta.iter().zip(&tb) {
        assert_eq!(na, nb);
        assert!(
            da == db,
            "tensor `{na}` differs between {} and {}",
            a.display(),
            b.display()
        );
    }
}

/// `--set` overrides that shrink the stage-1 config to seconds for the multi-rank tests: 8 envs
/// in forward tiles of 2 (2 ranks: 4 + 4; 3 ranks: 2 + 2 + 4), one thread per rank.
pub fn rank_stage1_sets(iterations: usize) -> Vec<String> {
    vec![
        format!("iterations={iterations}"),
        "env.num_envs=8".into(),
        "ppo.num_steps_per_env=8".into(),
        "ppo.num_mini_batches=2".into(),
        "ppo.num_learning_epochs=2".into(),
        "ppo.tile=2".into(),
        "threads=1".into(),
        "checkpoint_every=1".into(),
    ]
}

/// The same for stage 2 with AMP on the curriculum `terrain` (see [`tiny_terrain`]).
pub fn rank_stage2_sets(iterations: usize, terrain: &Path) -> Vec<String> {
    vec![
        format!("iterations={iterations}"),
        format!("terrain={:?}", terrain.display().to_string()),
        "threads=1".into(),
        "checkpoint_every=1".into(),
        "env.num_envs=8".into(),
        "env.randomization.model_pool=2".into(),
        "ppo.num_steps_per_env=8".into(),
        "ppo.num_mini_batches=2".into(),
        "ppo.num_learning_epochs=1".into(),
        "ppo.tile=2".into(),
        "amp.tile=2".into(),
        "policy.critic_hidden=[64, 32]".into(),
        "amp.hidden=[64, 32]".into(),
        "amp.batch_size=32".into(),
        "amp.updates_per_iteration=2".into(),
        "amp.replay_capacity=100".into(),
    ]
}
