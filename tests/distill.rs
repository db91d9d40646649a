//! `gaitforge distill` end to end on a tiny stage-2 teacher: the DAgger loop, its metrics,
//! checkpoint and resume, determinism across thread counts, and the student as an eval policy.

use std::path::Path;
use std::sync::atomic::AtomicBool;

mod common;

use common::{quiet, temp, tiny_student as tiny, tiny_teacher};
use gaitforge::cli::checkpoint_source;
use gaitforge::train::distill::{STUDENT_KIND, distill, read_student_metadata};
use gaitforge::train::{CHECKPOINT_FILE, METRICS_FILE};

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

/// `configs/hexapod_student.toml` trains through a delay of up to one step; the tiny runs of
/// this file (and the multi-rank ones of data_parallel.rs) take it from there, so their
/// determinism covers the delayed path. Here: the delay is wired to the student's input.
#[test]
fn the_observation_delay_changes_what_the_student_learns() {
    let teacher = tiny_teacher("delay");
    let stop = AtomicBool::new(false);
    let runs: Vec<Vec<u8>> = [0, 1]
        .iter()
        .map(|&delay| {
            let dir = temp(&format!("delay-{delay}"));
            let mut cfg = tiny(&teacher, 2, 1);
            assert_eq!(cfg.max_observation_delay, 1, "the shipped config's");
            cfg.max_observation_delay = delay;
            distill(&cfg, &dir, &quiet(false), &stop).unwrap();
            let bytes = std::fs::read(dir.join(CHECKPOINT_FILE)).unwrap();
            std::fs::remove_dir_all(&dir).unwrap();
            tensor_bytes(&bytes)
        })
        .collect();
    assert!(runs[0] != runs[1], "a delay left the student unchanged");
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

/// `start_levels = "teacher"`: the student's envs begin at the levels the teacher's envs had
/// reached, mapped by position when the env counts differ (student env j takes teacher env
/// j x 8 / 4).
#[test]
fn a_student_starts_where_its_teacher_left_the_curriculum() {
    use gaitforge::train::read_training_metadata;

    // A teacher whose 8 envs start at random levels 0 or 1.
    let terrain = common::tiny_terrain("levels", "[curriculum]\nmax_initial_level = 1\n");
    let teacher = common::tiny_teacher_on("levels", &terrain);
    let taught = read_training_metadata(&teacher.join(CHECKPOINT_FILE))
        .unwrap()
        .curriculum
        .unwrap();
    assert!(
        taught.levels.contains(&0) && taught.levels.contains(&1),
        "the test needs both levels: {:?}",
        taught.levels
    );

    let mut student = tiny(&teacher, 1, 2);
    student.start_levels = gaitforge::train::distill::StartLevels::Teacher;
    student.num_envs = 4;
    // No episode ends within the iteration, so no env changes level during it.
    student.random_initial_episode_progress = false;
    let dir = temp("levels-student");
    distill(&student, &dir, &quiet(false), &AtomicBool::new(false)).unwrap();
    let started = read_student_metadata(&dir.join(CHECKPOINT_FILE))
        .unwrap()
        .curriculum
        .unwrap();
    let expected: Vec<u16> = (0..4).map(|j| taught.levels[j * 8 / 4]).collect();
    assert_eq!(started.levels, expected);
    for d in [dir, teacher] {
        std::fs::remove_dir_all(d).unwrap();
    }
    std::fs::remove_file(terrain).unwrap();
}
