//! The observation layout follows the live config: a terrain preset's `[scan]` grid sizes the
//! height-scan block, in the env, in training and in the checkpoint.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use gaitforge::config::load_toml_with_overrides;
use gaitforge::env::{EnvConfig, ObsBlock, ObsLayout, VecEnv};
use gaitforge::robot::robot_config_path;
use gaitforge::train::{CHECKPOINT_FILE, RunOptions, TrainConfig, read_training_metadata, train};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-obs-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The shipped flat preset with a 9 x 13 scan grid: x -0.4..0.4 and y -0.6..0.6 at 0.1 m.
fn preset_9x13(dir: &Path) -> PathBuf {
    let flat = std::fs::read_to_string("terrains/flat.toml").unwrap();
    let path = dir.join("flat_9x13.toml");
    let scan = "\n[scan]\nx_range = [-0.4, 0.4]\ny_range = [-0.6, 0.6]\nspacing = 0.1\n";
    std::fs::write(&path, flat + scan).unwrap();
    path
}

fn scan_span(layout: &ObsLayout) -> &gaitforge::env::BlockSpan {
    layout
        .span(ObsBlock::HeightScan)
        .expect("a height-scan block")
}

#[test]
fn a_9x13_scan_grid_sizes_the_block_and_reads_the_flat_ground() {
    let dir = scratch("env");
    let preset = preset_9x13(&dir);
    let cfg = EnvConfig {
        num_envs: 2,
        actor_obs: vec![ObsBlock::Proprio, ObsBlock::HeightScan],
        critic_obs: vec![ObsBlock::HeightScan, ObsBlock::Privileged],
        ..EnvConfig::default()
    };
    let cfg = EnvConfig {
        obs: gaitforge::env::ObsConfig {
            noise: false,
            ..cfg.obs.clone()
        },
        ..cfg
    };
    let env = VecEnv::new(&robot_config_path("hexapod"), Some(&preset), cfg, 1).unwrap();
    assert_eq!(env.actor_layout.size, 60 + 117);
    assert_eq!(env.critic_layout.size, 117 + 42);
    let span = scan_span(&env.actor_layout);
    assert_eq!(span.slots.len(), 117);
    // x-major, x outermost: the first 13 points share x = -0.4.
    assert_eq!(span.slots[0], "height[-0.4,-0.6]");
    assert_eq!(span.slots[12], "height[-0.4,0.6]");
    assert_eq!(span.slots[13], "height[-0.3,-0.6]");
    assert_eq!(span.slots[116], "height[0.4,0.6]");
    // On the flat tile every point is base_z - 0 below the base (relative mode), exactly the
    // base height the env reports.
    let base_z = env.state(0).base_pos[2];
    let row = &env.buffers.actor_obs[..env.actor_layout.size];
    for (k, v) in row[span.range()].iter().enumerate() {
        assert!(
            (*v as f64 - base_z).abs() < 1e-6,
            "point {k}: {v} against {base_z}"
        );
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn training_on_a_9x13_scan_grid_records_a_117_point_scan() {
    let dir = scratch("train");
    let preset = preset_9x13(&dir);
    let sets: Vec<String> = vec![
        "iterations=2".into(),
        format!("terrain={:?}", preset.display().to_string()),
        r#"env.actor_obs=["proprio", "commands", "gait_clock", "height_scan"]"#.into(),
        r#"env.critic_obs=["proprio", "commands", "gait_clock", "privileged", "height_scan"]"#
            .into(),
        "env.num_envs=8".into(),
        "ppo.num_steps_per_env=8".into(),
        "ppo.num_mini_batches=2".into(),
        "ppo.num_learning_epochs=1".into(),
        "threads=2".into(),
    ];
    let cfg: TrainConfig =
        load_toml_with_overrides(Path::new("configs/hexapod_stage1.toml"), &sets).unwrap();
    let run = dir.join("run");
    let opts = RunOptions {
        resume: false,
        progress: false,
        new_discriminator: false,
    };
    let out = train(&cfg, &run, &opts, &AtomicBool::new(false)).unwrap();
    assert_eq!(out.iterations, 2);
    let meta = read_training_metadata(&run.join(CHECKPOINT_FILE)).unwrap();
    let actor: ObsLayout =
        serde_json::from_value(serde_json::to_value(&meta.observation_layout).unwrap()).unwrap();
    let critic: ObsLayout =
        serde_json::from_value(serde_json::to_value(&meta.critic_layout).unwrap()).unwrap();
    assert_eq!(scan_span(&actor).slots.len(), 117);
    assert_eq!(scan_span(&critic).slots.len(), 117);
    assert_eq!(actor.size, 60 + 3 + 12 + 117);
    std::fs::remove_dir_all(&dir).unwrap();
}
