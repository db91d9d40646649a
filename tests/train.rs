//! End to end: a tiny training run, its artifacts, resume and interruption.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gaitforge::config::load_toml_with_overrides;
use gaitforge::env::ColliderChoice;
use gaitforge::mj::TerrainCollider;
use gaitforge::train::{
    CHECKPOINT_FILE, METRICS_FILE, RunOptions, TrainConfig, check_layouts, read_training_metadata,
    train,
};

mod common;

/// `--set` overrides of a tiny run: few envs, few steps, a checkpoint every iteration.
fn tiny_sets(iterations: usize) -> Vec<String> {
    [
        format!("iterations={iterations}"),
        "env.num_envs=8".into(),
        "ppo.num_steps_per_env=8".into(),
        "ppo.num_mini_batches=2".into(),
        "ppo.num_learning_epochs=1".into(),
        "threads=2".into(),
        "checkpoint_every=1".into(),
    ]
    .to_vec()
}

fn tiny(iterations: usize) -> TrainConfig {
    load_toml_with_overrides(&PathBuf::from(STAGE1), &tiny_sets(iterations)).unwrap()
}

/// Options of a run without a progress bar; `resume` continues the run in its folder.
fn quiet(resume: bool) -> RunOptions {
    RunOptions {
        resume,
        progress: false,
        new_discriminator: false,
    }
}

const STAGE1: &str = "configs/hexapod_stage1.toml";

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
        &PathBuf::from(STAGE1),
        &["env.rewards.tracking_lin_velocity=1".into()],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("tracking_lin_velocity"), "{err}");
}

/// metrics.csv without the timing columns (steps_per_s, collect_s, learn_s).
fn untimed_metrics(dir: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(dir.join(METRICS_FILE))
        .unwrap()
        .lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| !(2..=4).contains(i))
                .map(|(_, v)| v.to_string())
                .collect()
        })
        .collect()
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
        let (tensors, metrics) = (
            common::tensors(&dir.join(CHECKPOINT_FILE)),
            untimed_metrics(&dir),
        );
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

/// The shipped policies' checkpoints still load, their recorded layouts are the ones the env
/// builds today, and a run of their config writes metrics.csv with their header.
#[test]
fn shipped_checkpoints_load_and_metrics_keep_their_header() {
    for policy in ["hexapod_stage1", "go1_stage1"] {
        let shipped = Path::new("policies").join(policy);
        let file = shipped.join(CHECKPOINT_FILE);
        let meta = read_training_metadata(&file).unwrap();
        assert_eq!(meta.robot, meta.config.robot, "{policy}");
        assert!(meta.iteration > 0, "{policy}");
        gaitforge::cli::checkpoint_source(&file, None).unwrap();

        let dir = run_dir(&format!("shipped-{policy}"));
        let mut cfg = meta.config.clone();
        (cfg.iterations, cfg.env.num_envs, cfg.threads) = (1, 2, 1);
        train(&cfg, &dir, &quiet(false), &AtomicBool::new(false)).unwrap();
        let fresh = read_training_metadata(&dir.join(CHECKPOINT_FILE)).unwrap();
        check_layouts(
            &file,
            &meta,
            &fresh.observation_layout,
            &fresh.critic_layout,
        )
        .unwrap();
        let header = |dir: &Path| {
            let text = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
            text.lines().next().unwrap().to_string()
        };
        // Rows now end with the run's terrain collider; the shipped runs predate the column
        // and were all trained with MuJoCo's collider, which their checkpoints read back as.
        // Their configs say `robot`, so a fresh run takes the robot TOML's choice, `exact`.
        assert_eq!(
            header(&dir),
            format!("{},terrain_collider", header(&shipped)),
            "{policy}"
        );
        assert_eq!(meta.terrain_collider, TerrainCollider::Mujoco, "{policy}");
        assert_eq!(fresh.terrain_collider, TerrainCollider::Exact, "{policy}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

#[test]
fn resume_names_the_first_difference_of_the_observation_layout() {
    let dir = run_dir("layout");
    let stop = AtomicBool::new(false);
    train(&tiny(1), &dir, &quiet(false), &stop).unwrap();
    let mut other = tiny(2);
    other.env.actor_obs.swap(1, 2);
    let err = format!(
        "{:#}",
        train(&other, &dir, &quiet(true), &stop).unwrap_err()
    );
    assert!(err.contains(CHECKPOINT_FILE), "{err}");
    assert!(
        err.contains("actor observation layout")
            && err.contains("block 1 is `commands` in the checkpoint, `gait_clock` in this config"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Rewrites the gaitforge metadata of a checkpoint file with `edit`.
fn edit_metadata(path: &Path, edit: impl FnOnce(&mut serde_json::Value)) {
    let bytes = std::fs::read(path).unwrap();
    let n = u64::from_le_bytes(bytes[..8].try_into().unwrap()) as usize;
    let mut header: serde_json::Value = serde_json::from_slice(&bytes[8..8 + n]).unwrap();
    let slot = &mut header["__metadata__"]["gaitforge"];
    let mut meta: serde_json::Value = serde_json::from_str(slot.as_str().unwrap()).unwrap();
    edit(&mut meta);
    *slot = serde_json::Value::String(meta.to_string());
    let mut text = header.to_string();
    while !text.len().is_multiple_of(8) {
        text.push(' ');
    }
    let mut out = (text.len() as u64).to_le_bytes().to_vec();
    out.extend_from_slice(text.as_bytes());
    out.extend_from_slice(&bytes[8 + n..]);
    std::fs::write(path, out).unwrap();
}

#[test]
fn a_bad_metadata_value_is_named_with_its_file_and_key() {
    let dir = run_dir("bad-meta");
    train(&tiny(1), &dir, &quiet(false), &AtomicBool::new(false)).unwrap();
    let file = dir.join(CHECKPOINT_FILE);
    assert_eq!(read_training_metadata(&file).unwrap().iteration, 1);
    type Edit = fn(&mut serde_json::Value);
    let cases: [(&str, Edit); 3] = [
        ("config", |m| m["config"]["iterations"] = "many".into()),
        ("observation_layout", |m| {
            m["observation_layout"]["size"] = (-1).into()
        }),
        ("extra.critic_layout", |m| {
            m["extra"]["critic_layout"] = 3.into()
        }),
    ];
    for (key, edit) in cases {
        let copy = dir.join(format!("{key}.safetensors"));
        std::fs::copy(&file, &copy).unwrap();
        edit_metadata(&copy, edit);
        let err = read_training_metadata(&copy).unwrap_err().to_string();
        assert!(
            err.contains(&copy.display().to_string()) && err.contains(&format!("`{key}`")),
            "{err}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

fn copy_run(from: &Path, to: &Path) {
    let _ = std::fs::remove_dir_all(to);
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
    }
}

/// A run killed after writing rows past its checkpoint resumes to bitwise the same parameters
/// and metrics as one resumed from the same checkpoint with nothing past it. (Neither equals
/// an uninterrupted run: the envs' physics state is not checkpointed, a resume restarts the
/// episodes.)
#[test]
fn resume_after_rows_past_the_checkpoint_equals_a_clean_resume() {
    let stop = AtomicBool::new(false);
    let clean = run_dir("cut-clean");
    let mut cfg = tiny(2);
    cfg.checkpoint_every = 2;
    train(&cfg, &clean, &quiet(false), &stop).unwrap();
    let killed = run_dir("cut-killed");
    copy_run(&clean, &killed);

    // Iteration 3's row gets written, then the process dies before its checkpoint, halfway
    // through iteration 4's row: the folder holds the iteration-2 checkpoint and more rows.
    cfg.iterations = 3;
    let at_two = std::fs::read(killed.join(CHECKPOINT_FILE)).unwrap();
    train(&cfg, &killed, &quiet(true), &stop).unwrap();
    std::fs::write(killed.join(CHECKPOINT_FILE), at_two).unwrap();
    let metrics = killed.join(METRICS_FILE);
    let mut text = std::fs::read_to_string(&metrics).unwrap();
    assert_eq!(text.lines().count(), 4, "{text}");
    text.push_str("4,256,1");
    std::fs::write(&metrics, text).unwrap();

    cfg.iterations = 5;
    for dir in [&clean, &killed] {
        let out = train(&cfg, dir, &quiet(true), &stop).unwrap();
        assert_eq!((out.iterations, out.policy_steps), (5, 3 * 8 * 8));
    }
    let (m_clean, m_killed) = (untimed_metrics(&clean), untimed_metrics(&killed));
    let iterations: Vec<&str> = m_killed.iter().skip(1).map(|r| r[0].as_str()).collect();
    assert_eq!(iterations, ["1", "2", "3", "4", "5"]);
    assert_eq!(m_clean, m_killed);
    assert!(
        common::tensors(&clean.join(CHECKPOINT_FILE))
            == common::tensors(&killed.join(CHECKPOINT_FILE)),
        "tensors differ"
    );
    for dir in [clean, killed] {
        std::fs::remove_dir_all(dir).unwrap();
    }
}

/// Complete rows of metrics.csv (a row being written has no newline yet).
fn complete_rows(dir: &Path) -> usize {
    let text = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap_or_default();
    text.matches('\n').count().saturating_sub(1)
}

/// `gaitforge train` with `args`, its stderr captured.
fn train_process(args: &[String]) -> std::process::Child {
    std::process::Command::new(env!("CARGO_BIN_EXE_gaitforge"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("train")
        .arg("--quiet")
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap()
}

/// SIGKILLs `child` once metrics.csv has rows past the last scheduled checkpoint; returns its
/// stderr.
fn kill_between_checkpoints(mut child: std::process::Child, dir: &Path, every: usize) -> String {
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(300);
    loop {
        let rows = complete_rows(dir);
        if rows > every && !rows.is_multiple_of(every) {
            break;
        }
        assert!(child.try_wait().unwrap().is_none(), "the run ended first");
        assert!(std::time::Instant::now() < deadline, "no rows after {rows}");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    child.kill().unwrap();
    let out = child.wait_with_output().unwrap();
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_killed_run_resumes_with_each_iteration_once() {
    let dir = run_dir("kill");
    let (iterations, every) = (60, 3);
    let mut args = vec!["--config".to_string(), STAGE1.into()];
    for set in tiny_sets(iterations)
        .into_iter()
        .chain([format!("checkpoint_every={every}"), "threads=1".into()])
    {
        args.extend(["--set".to_string(), set]);
    }
    args.extend(["--out".to_string(), dir.display().to_string()]);
    let resume = vec!["--resume".to_string(), dir.display().to_string()];

    // Kill until a kill lands with rows past the checkpoint (a kill can also land just after a
    // checkpoint was written); every resume in between must cut back too.
    let mut child = train_process(&args);
    let mut cut = 0;
    for _ in 0..5 {
        let stderr = kill_between_checkpoints(child, &dir, every);
        let checkpoint = read_training_metadata(&dir.join(CHECKPOINT_FILE))
            .unwrap()
            .iteration;
        if complete_rows(&dir) > checkpoint {
            cut += 1;
            break;
        }
        assert!(!stderr.contains("error"), "{stderr}");
        child = train_process(&resume);
    }
    assert!(cut > 0, "no kill left rows past the checkpoint");
    let stale = dir.join(".checkpoint.safetensors.tmp-xyz");
    std::fs::write(&stale, b"partial").unwrap();

    let out = train_process(&resume).wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains(".checkpoint.safetensors.tmp-xyz"),
        "{stderr}"
    );
    assert!(stderr.contains("dropped"), "{stderr}");

    let text = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    let iterations_logged: Vec<usize> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(iterations_logged, (1..=iterations).collect::<Vec<_>>());
    let leftovers: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name.contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_collider_is_recorded_and_a_resume_with_another_is_refused() {
    let dir = run_dir("collider");
    let stop = AtomicBool::new(false);
    let mut cfg = tiny(1);
    cfg.env.terrain_collider = ColliderChoice::Exact;
    train(&cfg, &dir, &quiet(false), &stop).unwrap();
    let meta = read_training_metadata(&dir.join(CHECKPOINT_FILE)).unwrap();
    assert_eq!(meta.terrain_collider, TerrainCollider::Exact);
    let metrics = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    let lines: Vec<&str> = metrics.lines().collect();
    assert_eq!(lines.len(), 2, "{metrics}");
    assert!(lines[0].ends_with(",terrain_collider"), "{metrics}");
    assert!(lines[1].ends_with(",exact"), "{metrics}");

    // Resuming with MuJoCo's collider is another collider.
    let mut other = tiny(2);
    other.env.terrain_collider = ColliderChoice::Mujoco;
    let err = format!(
        "{:#}",
        train(&other, &dir, &quiet(true), &stop).unwrap_err()
    );
    assert!(
        err.contains("terrain collider `exact`") && err.contains("`mujoco`"),
        "{err}"
    );
    assert!(err.contains(CHECKPOINT_FILE), "{err}");
    assert_eq!(
        std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap(),
        metrics
    );
    // With the same collider it continues.
    cfg.iterations = 2;
    assert_eq!(
        train(&cfg, &dir, &quiet(true), &stop).unwrap().iterations,
        2
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
