//! End to end: a tiny training run, its artifacts, resume and interruption.

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;

use gaitforge::config::load_toml_with_overrides;
use gaitforge::train::{
    CHECKPOINT_FILE, METRICS_FILE, RunOptions, TrainConfig, read_training_metadata, train,
};

fn tiny(iterations: usize) -> TrainConfig {
    let sets: Vec<String> = [
        format!("iterations={iterations}"),
        "env.num_envs=8".into(),
        "ppo.num_steps_per_env=8".into(),
        "ppo.num_mini_batches=2".into(),
        "ppo.num_learning_epochs=1".into(),
        "threads=2".into(),
        "checkpoint_every=1".into(),
    ]
    .to_vec();
    load_toml_with_overrides(&PathBuf::from("configs/hexapod_stage1.toml"), &sets).unwrap()
}

/// Options of a run without a progress bar; `resume` continues the run in its folder.
fn quiet(resume: bool) -> RunOptions {
    RunOptions {
        resume,
        progress: false,
    }
}

fn run_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-train-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn trains_checkpoints_and_resumes() {
    let dir = run_dir("resume");
    let stop = AtomicBool::new(false);
    let opts = quiet(false);
    let first = train(&tiny(2), &dir, &opts, &stop).unwrap();
    assert_eq!(first.iterations, 2);
    assert!(!first.interrupted);
    assert_eq!(first.policy_steps, 2 * 8 * 8);
    let meta = read_training_metadata(&dir.join(CHECKPOINT_FILE)).unwrap();
    assert_eq!(meta.iteration, 2);
    assert_eq!(meta.robot, "hexapod");
    let metrics = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    assert_eq!(metrics.lines().count(), 3, "{metrics}");
    assert!(
        metrics
            .lines()
            .next()
            .unwrap()
            .contains("reward/tracking_lin_vel")
    );

    let resumed = train(&tiny(3), &dir, &quiet(true), &stop).unwrap();
    assert_eq!(resumed.iterations, 3);
    assert_eq!(resumed.policy_steps, 8 * 8);
    let metrics = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    assert_eq!(metrics.lines().count(), 4, "resume appends: {metrics}");
    assert_eq!(
        read_training_metadata(&dir.join(CHECKPOINT_FILE))
            .unwrap()
            .iteration,
        3
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_interrupted_run_still_writes_a_checkpoint() {
    let dir = run_dir("stop");
    let stop = AtomicBool::new(true);
    let out = train(&tiny(5), &dir, &RunOptions::default(), &stop).unwrap();
    assert!(out.interrupted);
    assert_eq!(out.iterations, 0);
    assert!(dir.join(CHECKPOINT_FILE).is_file());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_config_with_an_unknown_key_names_it() {
    let err = load_toml_with_overrides::<TrainConfig>(
        &PathBuf::from("configs/hexapod_stage1.toml"),
        &["env.rewards.tracking_lin_velocity=1".into()],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("tracking_lin_velocity"), "{err}");
}

#[test]
fn same_seed_same_run_for_one_and_two_threads() {
    // Tensors and the non-timing metrics must match bit for bit (the metadata differs: it
    // records the thread count).
    let run = |threads: usize| {
        let dir = run_dir(&format!("det{threads}"));
        let mut cfg = tiny(2);
        cfg.threads = threads;
        train(&cfg, &dir, &RunOptions::default(), &AtomicBool::new(false)).unwrap();
        let bytes = std::fs::read(dir.join(CHECKPOINT_FILE)).unwrap();
        let file = safetensors::SafeTensors::deserialize(&bytes).unwrap();
        let mut tensors: Vec<(String, Vec<u8>)> = file
            .tensors()
            .into_iter()
            .map(|(name, view)| (name, view.data().to_vec()))
            .collect();
        tensors.sort();
        let metrics: Vec<Vec<String>> = std::fs::read_to_string(dir.join(METRICS_FILE))
            .unwrap()
            .lines()
            .map(|l| {
                l.split(',')
                    .enumerate()
                    .filter(|(i, _)| !(2..=4).contains(i))
                    .map(|(_, v)| v.to_string())
                    .collect()
            })
            .collect();
        std::fs::remove_dir_all(&dir).unwrap();
        (tensors, metrics)
    };
    let (t1, m1) = run(1);
    let (t2, m2) = run(2);
    assert_eq!(m1, m2, "metrics differ between 1 and 2 threads");
    assert!(t1 == t2, "tensors differ between 1 and 2 threads");
}

/// On resume a fixed learning rate is configuration (a `--set ppo.learning_rate` takes effect);
/// an adaptive one is state and continues from the checkpoint.
#[test]
fn resume_honours_a_fixed_learning_rate() {
    let dir = run_dir("fixed-lr");
    let stop = AtomicBool::new(false);
    let fresh = quiet(false);
    train(&tiny(1), &dir, &fresh, &stop).unwrap();
    let mut fixed = tiny(2);
    fixed.ppo.schedule = gaitforge::rl::LrSchedule::Fixed;
    fixed.ppo.learning_rate = 1.25e-4;
    let resume = quiet(true);
    train(&fixed, &dir, &resume, &stop).unwrap();
    let metrics = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    let header: Vec<&str> = metrics.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|c| *c == "learning_rate").unwrap();
    let last: Vec<&str> = metrics.lines().last().unwrap().split(',').collect();
    let lr: f64 = last[col].parse().unwrap();
    assert_eq!(lr, 1.25e-4f32 as f64, "{metrics}");
    std::fs::remove_dir_all(&dir).unwrap();
}
