//! Every config value is checked when the config loads: a bad value stops `gaitforge train`
//! with a message naming the file and the dotted key, before any env is built or any folder
//! is made; every shipped config and preset passes.

use std::path::{Path, PathBuf};
use std::process::Command;

use gaitforge::cli::pipeline::PipelineConfig;
use gaitforge::config::load_toml_with_overrides;
use gaitforge::terrain::TerrainConfig;
use gaitforge::train::TrainConfig;
use gaitforge::train::distill::DistillConfig;

const CONFIG: &str = "configs/hexapod_stage1.toml";

fn scratch(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!(
        "gaitforge-validation-{}-{name}",
        std::process::id()
    ))
}

/// Runs `gaitforge train` with `sets` into a fresh folder; asserts it failed cleanly before
/// training (no panic, no run folder) and returns its stderr.
fn refused(case: &str, sets: &[&str]) -> String {
    let out_dir = scratch(case);
    let _ = std::fs::remove_dir_all(&out_dir);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_gaitforge"));
    cmd.arg("train").arg("--quiet").arg("--out").arg(&out_dir);
    for set in sets {
        cmd.args(["--set", set]);
    }
    let out = cmd.output().expect("the binary runs");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    let code = out.status.code();
    assert!(
        code.is_some_and(|c| c != 0 && c != 101),
        "{sets:?}: exit {code:?}\n{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{sets:?}:\n{stderr}");
    assert!(
        !out_dir.exists(),
        "{sets:?}: the run folder was made, so training started:\n{stderr}"
    );
    assert!(
        stderr.contains(CONFIG),
        "{sets:?}: no file named:\n{stderr}"
    );
    stderr
}

/// Each case: the `--set`, the key the error must name, a fragment of the reason.
fn assert_refused(cases: &[(&str, &str, &str)]) {
    for (i, (set, key, reason)) in cases.iter().enumerate() {
        let stderr = refused(&format!("{key}-{i}"), &[set]);
        assert!(
            stderr.contains(&format!("key `{key}`: {reason}")),
            "--set {set}: expected key `{key}`: {reason}\n{stderr}"
        );
    }
}

#[test]
fn minibatches_steps_and_epochs_must_fit_the_rollout() {
    assert_refused(&[
        (
            "ppo.num_mini_batches=0",
            "ppo.num_mini_batches",
            "0 must be at least 1",
        ),
        // The shipped config collects 1024 envs x 24 steps = 24576 samples.
        (
            "ppo.num_mini_batches=24577",
            "ppo.num_mini_batches",
            "24577 is over the limit of 24576 (the rollout has",
        ),
        (
            "ppo.num_steps_per_env=0",
            "ppo.num_steps_per_env",
            "0 must be at least 1",
        ),
        (
            "ppo.num_learning_epochs=0",
            "ppo.num_learning_epochs",
            "0 must be at least 1",
        ),
    ]);
}

#[test]
fn counts_must_be_at_least_one() {
    assert_refused(&[
        ("env.num_envs=0", "env.num_envs", "0 must be at least 1"),
        ("iterations=0", "iterations", "0 must be at least 1"),
        ("env.decimation=0", "env.decimation", "0 must be at least 1"),
        (
            "ppo.grad_shards=0",
            "ppo.grad_shards",
            "0 must be at least 1",
        ),
        (
            "env.randomization.model_pool=0",
            "env.randomization.model_pool",
            "0 must be",
        ),
        (
            "checkpoint_every=0",
            "checkpoint_every",
            "0 must be at least 1 (for a final checkpoint only, set it to iterations = 600)",
        ),
    ]);
    // A negative count does not even parse as one; the parser names the key.
    for set in ["env.num_envs=-1", "env.decimation=-4"] {
        let key = set.split('=').next().unwrap();
        let stderr = refused(&format!("negative-{key}"), &[set]);
        assert!(stderr.contains(&format!("`{key}`")), "{stderr}");
    }
}

#[test]
fn threads_beyond_reason_are_refused() {
    assert_refused(&[(
        "threads=5000",
        "threads",
        "5000 is over the limit of 1024 (0 uses all cores)",
    )]);
}

#[test]
fn learning_rates_must_be_finite_and_positive() {
    assert_refused(&[
        (
            "ppo.learning_rate=nan",
            "ppo.learning_rate",
            "NaN is not a finite number",
        ),
        (
            "ppo.learning_rate=inf",
            "ppo.learning_rate",
            "inf is not a finite number",
        ),
        (
            "ppo.learning_rate=-1",
            "ppo.learning_rate",
            "-1 must be positive",
        ),
    ]);
}

#[test]
fn discount_and_gae_lambda_lie_in_the_unit_interval() {
    assert_refused(&[
        ("ppo.gamma=2", "ppo.gamma", "2 is outside [0, 1]"),
        ("ppo.lam=-0.5", "ppo.lam", "-0.5 is outside [0, 1]"),
    ]);
}

#[test]
fn clip_noise_kl_and_grad_norm_must_be_positive() {
    assert_refused(&[
        (
            "ppo.clip_param=nan",
            "ppo.clip_param",
            "NaN is not a finite number",
        ),
        ("ppo.clip_param=0", "ppo.clip_param", "0 must be positive"),
        (
            "policy.init_noise_std=-1",
            "policy.init_noise_std",
            "-1 must be positive",
        ),
        (
            "policy.init_noise_std=nan",
            "policy.init_noise_std",
            "NaN is not",
        ),
        (
            "ppo.desired_kl=0",
            "ppo.desired_kl",
            "0 must be positive (schedule = \"adaptive\")",
        ),
        (
            "ppo.max_grad_norm=0",
            "ppo.max_grad_norm",
            "0 must be positive",
        ),
    ]);
}

#[test]
fn coefficients_must_not_be_negative() {
    assert_refused(&[
        (
            "ppo.entropy_coef=-0.01",
            "ppo.entropy_coef",
            "-0.01 must not be negative",
        ),
        (
            "ppo.value_loss_coef=-1",
            "ppo.value_loss_coef",
            "-1 must not be negative",
        ),
    ]);
}

#[test]
fn hidden_layers_need_at_least_one_nonzero_width() {
    assert_refused(&[
        (
            "policy.actor_hidden=[]",
            "policy.actor_hidden",
            "lists no layer",
        ),
        (
            "policy.critic_hidden=[128, 0]",
            "policy.critic_hidden",
            "layer 1 has width 0",
        ),
    ]);
}

#[test]
fn nan_is_refused_wherever_a_float_is_read() {
    assert_refused(&[
        (
            "env.rewards.tracking_lin_vel=nan",
            "env.rewards.tracking_lin_vel",
            "NaN is not a finite number",
        ),
        (
            "env.gait.kappa=nan",
            "env.gait.kappa",
            "NaN is not a finite number",
        ),
        (
            "env.commands.lin_vel_x=[nan, 1.0]",
            "env.commands.lin_vel_x",
            "NaN is not a finite number",
        ),
        (
            "ppo.adam.eps=nan",
            "ppo.adam.eps",
            "NaN is not a finite number",
        ),
    ]);
}

#[test]
fn the_terrain_preset_is_checked_with_the_config() {
    let preset = |name: &str, text: &str| {
        let path = scratch(name).with_extension("toml");
        std::fs::write(&path, text).unwrap();
        path
    };
    let no_rows = preset("rows", "levels = 0\n");
    let no_columns = preset("columns", "columns = 0\n");
    let coarse_scan = preset("scan", "[scan]\nspacing = 0.2\n");
    for (i, (path, inner)) in [
        (&no_rows, "key `levels`: 0 must be at least 1"),
        (&no_columns, "key `columns`: 0 must be at least 1"),
    ]
    .into_iter()
    .enumerate()
    {
        let set = format!("terrain={}", path.display());
        let stderr = refused(&format!("terrain-{i}"), &[&set]);
        assert!(stderr.contains("key `terrain`"), "{stderr}");
        assert!(
            stderr.contains(&format!("{}: {inner}", path.display())),
            "{stderr}"
        );
    }
    // The preset is fine on its own, but the stage-2 encoders read the hexapod's default
    // layout (the terrain encoder at 105..292) and its 0.2 m scan has 9 x 6 = 54 points, so
    // the actor observation proprio 60 + commands 3 + privileged 42 + scan 54 ends at 159.
    let blocks = r#"env.actor_obs=["proprio", "commands", "privileged", "height_scan"]"#;
    let set = format!("terrain={}", coarse_scan.display());
    let stderr = refused("scan", &[&set, blocks, "policy.encoders={}"]);
    assert!(
        stderr.contains(
            "key `policy.encoders.terrain.input`: values 105..292 lie outside the actor \
             observation of 159 values"
        ) && stderr.contains("height_scan 105..159"),
        "{stderr}"
    );
    // On the default 17 x 11 grid the same blocks end exactly where the encoder does.
    let sets = [blocks.to_string(), "policy.encoders={}".to_string()];
    load_toml_with_overrides::<TrainConfig>(Path::new(CONFIG), &sets).unwrap();
    for path in [no_rows, no_columns, coarse_scan] {
        std::fs::remove_file(path).unwrap();
    }
}

fn files_in(dir: &str, ext: &str) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == ext))
        .collect();
    files.sort();
    files
}

#[test]
fn every_shipped_config_and_preset_passes() {
    let mut configs = files_in("configs", "toml");
    configs.extend(files_in("configs/ablation", "toml"));
    for policy in std::fs::read_dir("policies").unwrap() {
        let resolved = policy.unwrap().path().join("config.toml");
        if resolved.is_file() {
            configs.push(resolved);
        }
    }
    assert!(configs.len() >= 4, "{configs:?}");
    for path in &configs {
        // `*_student.toml` and the resolved config of a `*_student` policy configure
        // `gaitforge distill`; the others `gaitforge train`.
        let student = path.to_string_lossy().ends_with("_student.toml")
            || path
                .parent()
                .and_then(|d| d.file_name())
                .is_some_and(|d| d.to_string_lossy().ends_with("_student"));
        let checked = if student {
            load_toml_with_overrides::<DistillConfig>(path, &[]).map(drop)
        } else {
            load_toml_with_overrides::<TrainConfig>(path, &[]).map(drop)
        };
        assert!(
            checked.is_ok(),
            "{}: {}",
            path.display(),
            checked.unwrap_err()
        );
    }
    // The pipeline configs, and the stage configs they name.
    let pipelines = files_in("configs/pipeline", "toml");
    assert!(!pipelines.is_empty());
    for path in &pipelines {
        let p: PipelineConfig = load_toml_with_overrides(path, &[])
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        for stage in [&p.stage1, &p.stage2, &p.distill] {
            assert!(
                Path::new(&stage.config).is_file(),
                "{}: {}",
                path.display(),
                stage.config
            );
        }
    }
    let presets = files_in("terrains", "toml");
    assert!(presets.len() >= 3, "{presets:?}");
    for path in &presets {
        let preset = TerrainConfig::from_path(path);
        assert!(
            preset.is_ok(),
            "{}: {}",
            path.display(),
            preset.unwrap_err()
        );
        // Each preset also passes as the terrain of the shipped training config.
        let set = format!("terrain={}", path.display());
        let cfg: Result<TrainConfig, _> = load_toml_with_overrides(Path::new(CONFIG), &[set]);
        assert!(cfg.is_ok(), "{}: {}", path.display(), cfg.unwrap_err());
    }
}

#[test]
fn terrain_contacts_of_the_robot_and_the_env_are_checked() {
    let hexapod = std::fs::read_to_string("configs/robots/hexapod.toml").unwrap();
    let robot = |name: &str, from: &str, to: &str| {
        assert!(hexapod.contains(from), "{from}");
        let path = scratch(name).with_extension("toml");
        std::fs::write(&path, hexapod.replace(from, to)).unwrap();
        path
    };
    let bad_collider = robot("collider", "collider = \"exact\"", "collider = \"prisms\"");
    let bad_arena = robot("arena", "exact_arena = \"1M\"", "exact_arena = \"1.5Q\"");
    let zero_arena = robot("zero-arena", "exact_arena = \"1M\"", "exact_arena = \"0K\"");
    for (i, (path, inner)) in [
        (&bad_collider, "collider = \"prisms\""),
        (
            &bad_arena,
            "key `terrain_contacts.exact_arena`: \"1.5Q\" is not a size",
        ),
        (
            &zero_arena,
            "key `terrain_contacts.exact_arena`: \"0K\" must be positive",
        ),
    ]
    .into_iter()
    .enumerate()
    {
        let set = format!("robot={}", path.display());
        let stderr = refused(&format!("robot-contacts-{i}"), &[&set]);
        assert!(stderr.contains("key `robot`"), "{stderr}");
        assert!(stderr.contains(&path.display().to_string()), "{stderr}");
        assert!(stderr.contains(inner), "{stderr}");
    }
    assert!(
        refused(
            "collider-variant",
            &[&format!("robot={}", bad_collider.display())]
        )
        .contains("expected `mujoco` or `exact`")
    );
    let stderr = refused("env-collider", &["env.terrain_collider=prisms"]);
    assert!(
        stderr.contains("env.terrain_collider")
            && stderr.contains("expected one of `robot`, `mujoco`, `exact`"),
        "{stderr}"
    );
    for value in ["robot", "mujoco", "exact"] {
        let set = format!("env.terrain_collider={value}");
        load_toml_with_overrides::<TrainConfig>(Path::new(CONFIG), &[set]).unwrap();
    }
    for path in [bad_collider, bad_arena, zero_arena] {
        std::fs::remove_file(path).unwrap();
    }
}
