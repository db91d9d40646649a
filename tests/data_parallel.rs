//! Data-parallel training (docs/cluster.md): K ranks (threads of this process, through the same
//! collectives an MPI job uses) give bitwise the parameters of one process with all the envs,
//! for stage 1, stage 2 with AMP and the student's distillation, on an even and an uneven
//! split, and a checkpoint of K ranks continues on another number of ranks. The same under `mpirun` is tests/mpi.rs.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

mod common;

use gaitforge::config::load_toml_with_overrides;
use gaitforge::dist::{Comm, thread_group};
use gaitforge::train::distill::{DistillConfig, distill, distill_as};
use gaitforge::train::{
    AMP_STATE_FILE, CHECKPOINT_FILE, METRICS_FILE, TrainConfig, train, train_as,
};

use common::{assert_same_tensors, quiet};

fn run_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-dp-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn stage1(iterations: usize) -> TrainConfig {
    let sets = common::rank_stage1_sets(iterations);
    load_toml_with_overrides(&PathBuf::from("configs/hexapod_stage1.toml"), &sets).unwrap()
}

fn stage2(iterations: usize, terrain: &Path) -> TrainConfig {
    let sets = common::rank_stage2_sets(iterations, terrain);
    load_toml_with_overrides(&PathBuf::from("configs/hexapod_stage2.toml"), &sets).unwrap()
}

/// Trains `cfg` into `dir` as `k` ranks, one thread each; returns rank 0's iterations.
fn train_ranks(k: usize, cfg: &TrainConfig, dir: &Path, resume: bool) -> usize {
    let stop = AtomicBool::new(false);
    let outcomes: Vec<usize> = std::thread::scope(|s| {
        let handles: Vec<_> = thread_group(k)
            .into_iter()
            .map(|rank| {
                let comm: Arc<dyn Comm> = Arc::new(rank);
                let stop = &stop;
                s.spawn(move || {
                    train_as(comm, cfg, dir, &quiet(resume), stop)
                        .unwrap()
                        .iterations
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(outcomes.iter().all(|&i| i == outcomes[0]));
    outcomes[0]
}

/// A column of metrics.csv as numbers.
fn column(dir: &Path, name: &str) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn stage1_ranks_match_one_process_bitwise() {
    let cfg = stage1(3);
    let one = run_dir("s1-one");
    train(&cfg, &one, &quiet(false), &AtomicBool::new(false)).unwrap();
    for k in [2, 3] {
        let dir = run_dir(&format!("s1-{k}"));
        assert_eq!(train_ranks(k, &cfg, &dir, false), 3);
        assert_same_tensors(&one.join(CHECKPOINT_FILE), &dir.join(CHECKPOINT_FILE));
        // The logged episodes are the whole run's, not rank 0's.
        assert_eq!(column(&one, "episodes"), column(&dir, "episodes"));
        assert_eq!(column(&one, "value_loss"), column(&dir, "value_loss"));
    }
}

#[test]
fn stage2_ranks_match_one_process_bitwise_and_resume_on_other_counts() {
    let terrain = common::tiny_terrain("dp", "");
    let cfg = stage2(3, &terrain);
    let one = run_dir("s2-one");
    train(&cfg, &one, &quiet(false), &AtomicBool::new(false)).unwrap();
    let three = run_dir("s2-3");
    assert_eq!(train_ranks(3, &cfg, &three, false), 3);
    for file in [CHECKPOINT_FILE, AMP_STATE_FILE] {
        assert_same_tensors(&one.join(file), &three.join(file));
    }
    assert_eq!(column(&one, "level/mean"), column(&three, "level/mean"));
    assert_eq!(
        column(&one, "amp/expert_score"),
        column(&three, "amp/expert_score")
    );
    // A resumed run starts new episodes where the checkpoint left the curriculum, so it is
    // compared with a resumed single process: two iterations on 2 ranks, then the third on 3
    // ranks, and 3 ranks then one process.
    let resumed = run_dir("s2-resumed");
    let stop = AtomicBool::new(false);
    train(&stage2(2, &terrain), &resumed, &quiet(false), &stop).unwrap();
    train(&cfg, &resumed, &quiet(true), &stop).unwrap();
    let mixed = run_dir("s2-mixed");
    assert_eq!(train_ranks(2, &stage2(2, &terrain), &mixed, false), 2);
    assert_eq!(train_ranks(3, &cfg, &mixed, true), 3);
    let back = run_dir("s2-back");
    assert_eq!(train_ranks(3, &stage2(2, &terrain), &back, false), 2);
    train(&cfg, &back, &quiet(true), &stop).unwrap();
    for dir in [&mixed, &back] {
        for file in [CHECKPOINT_FILE, AMP_STATE_FILE] {
            assert_same_tensors(&resumed.join(file), &dir.join(file));
        }
    }
}

/// Distills `cfg` into `dir` as `k` ranks, one thread each.
fn distill_ranks(k: usize, cfg: &DistillConfig, dir: &Path, resume: bool) {
    let stop = AtomicBool::new(false);
    std::thread::scope(|s| {
        let handles: Vec<_> = thread_group(k)
            .into_iter()
            .map(|rank| {
                let comm: Arc<dyn Comm> = Arc::new(rank);
                let stop = &stop;
                s.spawn(move || distill_as(comm, cfg, dir, &quiet(resume), stop).unwrap())
            })
            .collect();
        for h in handles {
            h.join().unwrap();
        }
    });
}

#[test]
fn distillation_ranks_match_one_process_bitwise() {
    let teacher = common::tiny_teacher("dp");
    let tiny = |iterations: usize| {
        let mut cfg = common::tiny_student(&teacher, iterations, 1);
        cfg.forward_tile = 2;
        cfg.student.grad_shards = 4;
        cfg
    };
    let one = run_dir("st-one");
    distill(&tiny(3), &one, &quiet(false), &AtomicBool::new(false)).unwrap();
    let three = run_dir("st-3");
    distill_ranks(3, &tiny(3), &three, false);
    assert_same_tensors(&one.join(CHECKPOINT_FILE), &three.join(CHECKPOINT_FILE));
    assert_eq!(
        column(&one, "imitation_loss"),
        column(&three, "imitation_loss")
    );
    // Resumed on 2 ranks, against a resumed single process.
    let resumed = run_dir("st-resumed");
    let stop = AtomicBool::new(false);
    distill(&tiny(2), &resumed, &quiet(false), &stop).unwrap();
    distill(&tiny(3), &resumed, &quiet(true), &stop).unwrap();
    let mixed = run_dir("st-mixed");
    distill_ranks(3, &tiny(2), &mixed, false);
    distill_ranks(2, &tiny(3), &mixed, true);
    assert_same_tensors(&resumed.join(CHECKPOINT_FILE), &mixed.join(CHECKPOINT_FILE));
}

#[test]
fn too_many_ranks_for_the_envs_is_refused_on_every_rank() {
    let cfg = load_toml_with_overrides(
        &PathBuf::from("configs/hexapod_stage1.toml"),
        &["env.num_envs=2".into(), "threads=1".into()],
    )
    .unwrap();
    let dir = run_dir("refused");
    let errors: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = thread_group(3)
            .into_iter()
            .map(|rank| {
                let comm: Arc<dyn Comm> = Arc::new(rank);
                let (cfg, dir) = (&cfg, &dir);
                s.spawn(move || {
                    let stop = AtomicBool::new(false);
                    format!(
                        "{:#}",
                        train_as(comm, cfg, dir, &quiet(false), &stop).unwrap_err()
                    )
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for e in errors {
        assert!(
            e.contains("env.num_envs = 2") && e.contains("3 ranks"),
            "{e}"
        );
    }
    assert!(!dir.exists(), "nothing is written for a refused split");
}

/// A multi-rank launch seen in the environment, as `mpirun -np 2` would set it for rank 0.
fn as_rank_zero_of_two(args: &[&str]) -> std::process::Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_gaitforge"))
        .args(args)
        .env("OMPI_COMM_WORLD_SIZE", "2")
        .env("OMPI_COMM_WORLD_RANK", "0")
        .output()
        .unwrap()
}

#[cfg(not(feature = "mpi"))]
#[test]
fn a_multi_rank_launch_of_a_build_without_mpi_says_how_to_build_one() {
    let out = as_rank_zero_of_two(&["train", "--set", "iterations=1"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("built without MPI") && err.contains("--features mpi"),
        "{err}"
    );
}

#[test]
fn only_train_and_distill_run_across_ranks() {
    let out = as_rank_zero_of_two(&[
        "eval",
        "stairs",
        "--policy",
        "policies/hexapod_stage1",
        "--trials",
        "1",
    ]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("only `gaitforge train` and `distill` run across ranks"),
        "{err}"
    );
}
