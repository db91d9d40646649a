//! The reward ablation's three configs (configs/ablation/): the same run in everything but the
//! reward, and each one trains.

mod common;

use std::path::Path;
use std::sync::atomic::AtomicBool;

use gaitforge::config::load_toml_with_overrides;
use gaitforge::train::{AMP_STATE_FILE, METRICS_FILE, RunOptions, TrainConfig, train};

const BR: &str = "configs/ablation/hexapod_br.toml";
const BR_GR: &str = "configs/ablation/hexapod_br_gr.toml";
const BR_ER: &str = "configs/ablation/hexapod_br_er.toml";

/// The reward terms the ablation switches: the four gait terms of stage 1, the style scale.
const GAIT_TERMS: [&str; 4] = [
    "swing_force_tracking",
    "stance_velocity_tracking",
    "raibert_footswing",
    "swing_height",
];

fn resolved(path: &str, sets: &[String]) -> TrainConfig {
    load_toml_with_overrides(Path::new(path), sets).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The resolved config as a TOML table without the keys the ablation may change.
fn without_reward(cfg: &TrainConfig) -> toml::Table {
    let mut table = toml::Table::try_from(cfg).unwrap();
    table.remove("experience");
    let rewards = table["env"]["rewards"].as_table().unwrap().clone();
    let env = table.get_mut("env").unwrap().as_table_mut().unwrap();
    let mut kept = rewards;
    for key in GAIT_TERMS.iter().chain(&["style"]) {
        assert!(kept.remove(*key).is_some(), "no env.rewards.{key}");
    }
    env.insert("rewards".into(), toml::Value::Table(kept));
    table
}

#[test]
fn the_three_runs_differ_only_in_the_reward() {
    let [br, br_gr, br_er] = [BR, BR_GR, BR_ER].map(|p| resolved(p, &[]));
    assert_eq!(without_reward(&br), without_reward(&br_gr), "BR vs BR+GR");
    assert_eq!(without_reward(&br), without_reward(&br_er), "BR vs BR+ER");

    let gait = |c: &TrainConfig| {
        let r = &c.env.rewards;
        [
            r.swing_force_tracking,
            r.stance_velocity_tracking,
            r.raibert_footswing,
            r.swing_height,
        ]
    };
    // BR: neither gait rewards nor an experience.
    assert_eq!(gait(&br), [0.0; 4]);
    assert!(br.experience_path().is_none() && br.env.rewards.style == 0.0);
    // BR+GR: stage 1's gait rewards (configs/hexapod_stage1.toml takes the defaults), no
    // experience.
    let stage1 = resolved("configs/hexapod_stage1.toml", &[]);
    assert_eq!(gait(&br_gr), gait(&stage1));
    assert!(gait(&br_gr).iter().all(|&s| s != 0.0));
    assert!(br_gr.experience_path().is_none() && br_gr.env.rewards.style == 0.0);
    // BR+ER: the stage-1 experience and the style reward, no gait rewards.
    assert_eq!(gait(&br_er), [0.0; 4]);
    assert!(br_er.experience_path().is_some() && br_er.env.rewards.style > 0.0);
    // The stage-1 clock is the one the gait rewards were learned with.
    assert_eq!(br_gr.env.gait, stage1.env.gait);
}

/// One column of the first row of metrics.csv.
fn first_row_value(dir: &Path, column: &str) -> f64 {
    let text = std::fs::read_to_string(dir.join(METRICS_FILE)).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row: Vec<&str> = lines.next().unwrap().split(',').collect();
    let k = header.iter().position(|h| *h == column).unwrap();
    row[k].parse().unwrap()
}

#[test]
fn each_ablation_run_trains_with_its_own_reward() {
    let terrain = common::tiny_terrain("ablation", "");
    let sets: Vec<String> = vec![
        "iterations=1".into(),
        format!("terrain={:?}", terrain.display().to_string()),
        "threads=2".into(),
        "env.num_envs=8".into(),
        "env.randomization.model_pool=2".into(),
        "ppo.num_steps_per_env=8".into(),
        "ppo.num_mini_batches=2".into(),
        "ppo.num_learning_epochs=1".into(),
        "policy.critic_hidden=[64, 32]".into(),
        "amp.hidden=[64, 32]".into(),
        "amp.batch_size=32".into(),
        "amp.updates_per_iteration=1".into(),
        "amp.replay_capacity=100".into(),
        // Episodes of 5 steps, so metrics.csv has finished episodes' reward terms.
        "env.episode_length_s=0.1".into(),
        "random_initial_episode_progress=false".into(),
    ];
    let stop = AtomicBool::new(false);
    let opts = RunOptions {
        resume: false,
        progress: false,
        new_discriminator: false,
    };
    for (path, discriminator, gait_reward) in [
        (BR, false, false),
        (BR_GR, false, true),
        (BR_ER, true, false),
    ] {
        let dir = std::env::temp_dir().join(format!(
            "gaitforge-ablation-{}-{}",
            Path::new(path).file_stem().unwrap().to_string_lossy(),
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&dir);
        let outcome = train(&resolved(path, &sets), &dir, &opts, &stop)
            .unwrap_or_else(|e| panic!("{path}: {e:#}"));
        assert_eq!(outcome.iterations, 1, "{path}");
        assert_eq!(dir.join(AMP_STATE_FILE).is_file(), discriminator, "{path}");
        // The swing-height penalty is below zero whenever a foot swings below its target, so
        // over the first iteration's finished episodes it is negative exactly when the term
        // is on (and 0 when it is off).
        let swing = first_row_value(&dir, "reward/swing_height");
        assert_eq!(
            swing < 0.0,
            gait_reward,
            "{path}: reward/swing_height {swing}"
        );
        assert!(
            gait_reward || swing == 0.0,
            "{path}: reward/swing_height {swing}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
    std::fs::remove_file(terrain).unwrap();
}
