//! Data-parallel training under a real MPI launcher (cargo feature `mpi`, docs/cluster.md):
//! `mpirun -np 2` and `-np 3` (an uneven split) give bitwise the checkpoint of one process, for
//! stage 1, stage 2 with AMP and the student's distillation; a rank that dies ends the job with
//! a message from rank 0 and leaves the last checkpoint whole; Ctrl-C on one rank stops them
//! all. Skipped, with the reason printed, where `mpirun` is missing.
#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

mod common;

use common::assert_same_tensors;

const BIN: &str = env!("CARGO_BIN_EXE_gaitforge");

fn mpirun_missing() -> Option<String> {
    match Command::new("mpirun").arg("--version").output() {
        Ok(out) if out.status.success() => None,
        Ok(out) => Some(format!("`mpirun --version` failed: {}", out.status)),
        Err(e) => Some(format!("no `mpirun` on PATH ({e})")),
    }
}

macro_rules! require_mpirun {
    () => {
        if let Some(reason) = mpirun_missing() {
            eprintln!("skipped: {reason}; install an MPI (apt-get install openmpi-bin)");
            return;
        }
    };
}

fn run_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-mpi-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

/// `mpirun -np K` with what a container and a 2-core machine need: root allowed, more ranks
/// than cores, no cross-memory-attach (often blocked by the container's ptrace policy).
fn mpirun(k: usize) -> Command {
    let mut cmd = Command::new("mpirun");
    cmd.args([
        "-np",
        &k.to_string(),
        "--oversubscribe",
        "--bind-to",
        "none",
    ])
    .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
    .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1")
    .env("OMPI_MCA_btl_vader_single_copy_mechanism", "none")
    .env("OMPI_MCA_rmaps_base_oversubscribe", "1");
    cmd
}

/// `gaitforge train --config CONFIG --set ... --out DIR --quiet`, under `launcher` or alone.
fn train(launcher: Option<Command>, config: &str, sets: &[String], dir: &Path) -> Output {
    let mut cmd = match launcher {
        Some(mut launcher) => {
            launcher.arg(BIN);
            launcher
        }
        None => Command::new(BIN),
    };
    cmd.args(["train", "--config", config, "--quiet", "--out"])
        .arg(dir);
    for s in sets {
        cmd.args(["--set", s]);
    }
    let out = cmd.output().expect("starting the run");
    assert!(
        out.status.success(),
        "{:?} failed: {}\n{}",
        cmd,
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

#[test]
fn two_and_three_ranks_give_the_checkpoint_of_one_process() {
    require_mpirun!();
    let config = "configs/hexapod_stage1.toml";
    let sets = common::rank_stage1_sets(3);
    let one = run_dir("s1-one");
    train(None, config, &sets, &one);
    for k in [2, 3] {
        let dir = run_dir(&format!("s1-{k}"));
        let out = train(Some(mpirun(k)), config, &sets, &dir);
        let log = String::from_utf8_lossy(&out.stderr);
        assert!(log.contains("communication"), "{log}");
        assert_same_tensors(
            &one.join("checkpoint.safetensors"),
            &dir.join("checkpoint.safetensors"),
        );
    }
    // Stage 2 with AMP, 3 ranks.
    let terrain = common::tiny_terrain("mpi", "");
    let config = "configs/hexapod_stage2.toml";
    let sets = common::rank_stage2_sets(3, &terrain);
    let one = run_dir("s2-one");
    train(None, config, &sets, &one);
    let three = run_dir("s2-3");
    train(Some(mpirun(3)), config, &sets, &three);
    for file in ["checkpoint.safetensors", "amp_state.safetensors"] {
        assert_same_tensors(&one.join(file), &three.join(file));
    }
}

#[test]
fn a_student_distilled_on_two_ranks_is_the_one_of_one_process() {
    require_mpirun!();
    let teacher = common::tiny_teacher("mpi");
    let mut sets = common::tiny_student_sets(&teacher, 3, 1);
    sets.extend(["forward_tile=2".into(), "student.grad_shards=4".into()]);
    let distill = |launcher: Option<Command>, dir: &Path| {
        let mut cmd = match launcher {
            Some(mut launcher) => {
                launcher.arg(BIN);
                launcher
            }
            None => Command::new(BIN),
        };
        cmd.args(["distill", "--quiet", "--out"]).arg(dir);
        for s in &sets {
            cmd.args(["--set", s]);
        }
        let out = cmd.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    let one = run_dir("student-one");
    distill(None, &one);
    let two = run_dir("student-2");
    distill(Some(mpirun(2)), &two);
    assert_same_tensors(
        &one.join("checkpoint.safetensors"),
        &two.join("checkpoint.safetensors"),
    );
}

/// The pid of the rank `rank` of the job whose ranks carry `marker` in their environment.
fn rank_pid(marker: &str, rank: usize) -> Option<u32> {
    let want_rank = format!("OMPI_COMM_WORLD_RANK={rank}");
    for entry in std::fs::read_dir("/proc").ok()?.flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(env) = std::fs::read(entry.path().join("environ")) else {
            continue;
        };
        let vars: Vec<&[u8]> = env.split(|&b| b == 0).collect();
        let has = |v: &str| vars.contains(&v.as_bytes());
        if has(marker) && has(&want_rank) {
            return Some(pid);
        }
    }
    None
}

/// Starts a long `mpirun -np 2` stage-1 run into `dir` whose ranks carry a marker; returns it
/// once its first checkpoint exists, with the marker.
fn long_run(dir: &Path, tag: &str) -> (std::process::Child, String) {
    let value = format!("{}-{tag}", std::process::id());
    let mut cmd = mpirun(2);
    cmd.args(["-x", "GAITFORGE_MPI_TEST"])
        .env("GAITFORGE_MPI_TEST", &value)
        .arg(BIN)
        .args(["train", "--quiet", "--out"])
        .arg(dir);
    for s in common::rank_stage1_sets(100_000) {
        cmd.args(["--set", &s]);
    }
    let child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let checkpoint = dir.join("checkpoint.safetensors");
    let started = Instant::now();
    while !checkpoint.is_file() {
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no checkpoint"
        );
        std::thread::sleep(Duration::from_millis(100));
    }
    (child, format!("GAITFORGE_MPI_TEST={value}"))
}

fn signal(pid: u32, sig: &str) {
    let ok = Command::new("kill")
        .args([sig, &pid.to_string()])
        .status()
        .unwrap()
        .success();
    assert!(ok, "kill {sig} {pid}");
}

#[test]
fn a_rank_that_dies_ends_the_job_with_a_message_and_an_intact_checkpoint() {
    require_mpirun!();
    let dir = run_dir("dies");
    let (child, marker) = long_run(&dir, "dies");
    signal(rank_pid(&marker, 1).expect("rank 1 is running"), "-9");
    let out = child.wait_with_output().unwrap();
    assert!(!out.status.success(), "the job ends with an error");
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(
        log.contains("rank 0 of 2: the job is ending") && log.contains("--resume"),
        "rank 0 says what happened and how to continue:\n{log}"
    );
    let meta = gaitforge::train::read_training_metadata(&dir.join("checkpoint.safetensors"))
        .expect("the last checkpoint is whole");
    assert!(meta.iteration >= 1);
}

#[test]
fn ctrl_c_on_one_rank_stops_every_rank_with_a_checkpoint_and_resume_continues() {
    require_mpirun!();
    let dir = run_dir("ctrl-c");
    let (child, marker) = long_run(&dir, "ctrl-c");
    signal(rank_pid(&marker, 1).expect("rank 1 is running"), "-INT");
    let out = child.wait_with_output().unwrap();
    let log = String::from_utf8_lossy(&out.stderr);
    assert!(
        log.contains("stopped after"),
        "rank 0 wrote its summary:\n{log}"
    );
    let checkpoint = dir.join("checkpoint.safetensors");
    let stopped = gaitforge::train::read_training_metadata(&checkpoint)
        .unwrap()
        .iteration;
    // Continue on 3 ranks for two more iterations.
    let mut cmd = mpirun(3);
    cmd.arg(BIN)
        .args(["train", "--quiet", "--resume"])
        .arg(&dir)
        .args(["--set", &format!("iterations={}", stopped + 2)]);
    let out = cmd.output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let resumed = gaitforge::train::read_training_metadata(&checkpoint)
        .unwrap()
        .iteration;
    assert_eq!(resumed, stopped + 2);
}
