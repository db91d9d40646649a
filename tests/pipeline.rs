//! `gaitforge pipeline` with tiny stages: every stage runs into its folder; killed and run
//! again, it skips the stages that had finished and completes the rest.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use gaitforge::cli::pipeline::{
    PARTS_FILE, PipelineSummary, STAGE_FILE, STAGES, SUMMARY_FILE, add_stopped_part, earlier_parts,
};

/// A pipeline config whose stages each take seconds: the shipped configs shrunk by `set`.
fn tiny_pipeline(dir: &Path) -> PathBuf {
    let terrain = dir.join("terrain.toml");
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(
        &terrain,
        "levels = 2\ncolumns = 2\ntile_size = 4.0\nhorizontal_scale = 0.1\nborder = 1.0\n\
         platform_size = 2.0\n[proportions]\nslope = 1.0\nstairs_up = 1.0\n",
    )
    .unwrap();
    let small = r#""iterations=2", "threads=2", "checkpoint_every=1", "env.num_envs=8",
        "env.randomization.model_pool=2", "ppo.num_steps_per_env=8", "ppo.num_mini_batches=2",
        "ppo.num_learning_epochs=1", "policy.critic_hidden=[32, 16]""#;
    let text = format!(
        r#"[stage1]
config = "configs/hexapod_stage1.toml"
set = [{small}, "policy.actor_hidden=[32, 16, 8]"]

[record]
warmup_s = 0.2
allow_falls = true

[stage2]
config = "configs/hexapod_stage2.toml"
set = [{small}, 'terrain={terrain:?}', "policy.actor_hidden=[32, 16, 8]", "amp.hidden=[32, 16]",
       "amp.batch_size=32", "amp.updates_per_iteration=1", "amp.replay_capacity=100"]

[distill]
config = "configs/hexapod_student.toml"
set = ["iterations=2", "threads=2", "num_steps_per_env=8", "checkpoint_every=1",
       "student.memory_hidden=16", "student.memory_layers=1", "student.latent_hidden=[16]",
       "student.num_mini_batches=2", "student.num_learning_epochs=1", "student.grad_shards=2",
       "student.tile_sequences=2"]

[eval]
stairs_trials = 1
gait_seconds = 1.0
threads = 2
"#,
        terrain = terrain.display().to_string()
    );
    let path = dir.join("pipeline.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn pipeline(config: &Path, out: &Path) -> Command {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_gaitforge"));
    cmd.args(["pipeline", "--quiet", "--config"])
        .arg(config)
        .arg("--out")
        .arg(out);
    cmd
}

fn finished(out: &Path) -> Vec<&'static str> {
    STAGES
        .iter()
        .filter(|(_, folder)| out.join(folder).join(STAGE_FILE).is_file())
        .map(|(name, _)| *name)
        .collect()
}

#[test]
fn a_killed_pipeline_continues_where_it_stopped() {
    let dir = common::temp("pipeline");
    let config = tiny_pipeline(&dir.join("config"));
    let out = dir.join("run");

    // Kill the first run as soon as stage 1 has finished.
    let mut child = pipeline(&config, &out)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while !out.join("stage1").join(STAGE_FILE).is_file() {
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the pipeline ended before stage 1 finished: {status}");
        }
        assert!(
            started.elapsed() < Duration::from_secs(600),
            "stage 1 never finished"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    let before = finished(&out);
    assert!(before.contains(&"stage1"), "{before:?}");
    let stage1_checkpoint = std::fs::read(out.join("stage1/checkpoint.safetensors")).unwrap();

    let o = pipeline(&config, &out).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    for (name, _) in STAGES {
        let skipped = stderr.contains(&format!("pipeline: {name} complete"));
        assert_eq!(skipped, before.contains(&name), "{name}:\n{stderr}");
    }
    assert_eq!(finished(&out).len(), STAGES.len());
    // A skipped stage is left as it was.
    assert_eq!(
        std::fs::read(out.join("stage1/checkpoint.safetensors")).unwrap(),
        stage1_checkpoint
    );
    for file in [
        "record/experience.mcap",
        "stage2/checkpoint.safetensors",
        "student/checkpoint.safetensors",
        "eval_stairs/stairs.json",
        "eval_gait/gait.json",
    ] {
        assert!(out.join(file).is_file(), "no {file}");
    }
    let summary: PipelineSummary =
        serde_json::from_str(&std::fs::read_to_string(out.join(SUMMARY_FILE)).unwrap()).unwrap();
    let statuses: Vec<&str> = summary.stages.iter().map(|s| s.status.as_str()).collect();
    assert_eq!(statuses.len(), STAGES.len());
    assert_eq!(statuses[0], "skipped");
    assert!(summary.total_wall_s > 0.0);
    // Each stage ran in one part here, and its wall-clock is the sum of its parts.
    for s in &summary.stages {
        assert_eq!(s.record.parts_s.len(), 1, "{}", s.stage);
        assert_eq!(s.record.wall_s, s.record.parts_s.iter().sum::<f64>());
    }
    // The last line is the summary as JSON.
    let stdout = String::from_utf8_lossy(&o.stdout);
    let last: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    assert_eq!(last["stages"].as_array().unwrap().len(), STAGES.len());

    // A third run finds everything done.
    let o = pipeline(&config, &out).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert_eq!(
        stderr.matches(" complete (").count(),
        STAGES.len(),
        "{stderr}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_stage_stopped_twice_keeps_the_seconds_of_both_parts() {
    let dir = common::temp("pipeline_parts");
    std::fs::create_dir_all(&dir).unwrap();
    assert!(earlier_parts(&dir).unwrap().is_empty());
    assert_eq!(add_stopped_part(&dir, 12.5).unwrap(), vec![12.5]);
    assert_eq!(add_stopped_part(&dir, 3.0).unwrap(), vec![12.5, 3.0]);
    assert_eq!(earlier_parts(&dir).unwrap(), vec![12.5, 3.0]);
    // A damaged parts file is named, with what to do about it.
    std::fs::write(dir.join(PARTS_FILE), "[12.5,").unwrap();
    let e = format!("{:#}", earlier_parts(&dir).unwrap_err());
    assert!(e.contains(PARTS_FILE) && e.contains("delete it"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn an_unknown_robot_or_a_bad_key_is_refused_naming_it() {
    let dir = common::temp("pipeline-refused");
    let o = Command::new(env!("CARGO_BIN_EXE_gaitforge"))
        .args(["pipeline", "--robot", "tripod9000", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("tripod9000"),
        "{stderr}"
    );
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        "[stage1]\nconfig = \"configs/hexapod_stage1.toml\"\nset = [\"iterations\"]\n\
         [stage2]\nconfig = \"configs/hexapod_stage2.toml\"\n\
         [distill]\nconfig = \"configs/hexapod_student.toml\"\n",
    )
    .unwrap();
    let o = pipeline(&bad, &dir.join("run")).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && stderr.contains("stage1.set") && stderr.contains("bad.toml"),
        "{stderr}"
    );
    assert!(
        !dir.join("run").exists(),
        "a refused pipeline made its folder"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
