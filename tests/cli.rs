//! The binary as a user runs it.

use std::path::Path;
use std::process::Command;

fn gaitforge(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gaitforge"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs the binary in `dir` (outside the source tree), with `GAITFORGE_HOME` set to `home` or
/// unset.
fn gaitforge_in(dir: &Path, home: Option<&Path>, args: &[&str]) -> std::process::Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_gaitforge"));
    cmd.current_dir(dir).args(args);
    match home {
        Some(h) => cmd.env("GAITFORGE_HOME", h),
        None => cmd.env_remove("GAITFORGE_HOME"),
    };
    cmd.output().expect("the binary runs")
}

/// Runs a verb that must succeed and parses the JSON object it prints as its last line.
fn json_report(args: &[&str]) -> serde_json::Value {
    let out = gaitforge(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(stdout.lines().last().expect("some output")).expect("a JSON last line")
}

#[test]
fn robots_lists_and_validates_every_builtin_robot() {
    let out = gaitforge(&["robots"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for name in ["hexapod", "go1", "go2", "b2"] {
        assert!(
            stdout.lines().any(|l| l.starts_with(name)),
            "{name} missing:\n{stdout}"
        );
    }
}

#[test]
fn robots_check_rejects_a_config_with_a_missing_joint() {
    let dir = std::env::temp_dir().join(format!("gaitforge-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mjcf = std::path::Path::new("mjcf/hexapod.xml")
        .canonicalize()
        .unwrap();
    let text = std::fs::read_to_string("configs/robots/hexapod.toml")
        .unwrap()
        .replacen("mjcf/hexapod.xml", &mjcf.display().to_string(), 1);
    let first_joint = "LF_yaw_joint";
    assert!(text.contains(first_joint));
    let path = dir.join("bad_hexapod.toml");
    std::fs::write(
        &path,
        text.replacen(&format!("\"{first_joint}\""), "\"no_such_joint\"", 1),
    )
    .unwrap();
    let out = gaitforge(&["robots", "--check", path.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("bad_hexapod.toml") && stderr.contains("no_such_joint"),
        "{stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn threads_beyond_reason_are_refused_by_every_verb_that_takes_them() {
    for verb in [&["bench", "sim", "--raw"][..], &["bench", "learner"]] {
        for bad in ["0", "1025", "100000"] {
            let args = [verb, &["--threads", bad]].concat();
            let out = gaitforge(&args);
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(!out.status.success(), "{args:?}");
            assert!(
                stderr.contains(&format!("invalid value '{bad}' for '--threads"))
                    && stderr.contains("1..=1024"),
                "{args:?}: {stderr}"
            );
        }
    }
}

#[test]
fn shipped_presets_are_found_from_any_folder_and_under_gaitforge_home() {
    let dir = std::env::temp_dir().join(format!("gaitforge-home-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let (home, work) = (dir.join("home"), dir.join("work"));
    std::fs::create_dir_all(home.join("terrains")).unwrap();
    std::fs::create_dir_all(&work).unwrap();
    std::fs::copy(
        "terrains/stairs_eval.toml",
        home.join("terrains/home_only.toml"),
    )
    .unwrap();

    // From a folder without the shipped files: the source tree's preset, checked in MuJoCo.
    let out = gaitforge_in(
        &work,
        None,
        &[
            "terrain",
            "--preset",
            "terrains/stairs_eval.toml",
            "--check-mujoco",
            "200",
        ],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let source_tree = Path::new(env!("CARGO_MANIFEST_DIR")).join("terrains/stairs_eval.toml");
    assert!(
        stdout.contains(&format!("preset {}", source_tree.display())),
        "{stdout}"
    );
    assert!(
        stdout.contains("mujoco: stairs_straight level 2 riser 0.200 m"),
        "{stdout}"
    );

    // A preset only under $GAITFORGE_HOME.
    let out = gaitforge_in(
        &work,
        Some(&home),
        &["terrain", "--preset", "terrains/home_only.toml"],
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let in_home = home.join("terrains/home_only.toml");
    assert!(
        stdout.contains(&format!("preset {}", in_home.display())),
        "{stdout}"
    );

    // A preset nowhere: the error names the file and every place looked in.
    let out = gaitforge_in(
        &work,
        Some(&home),
        &["terrain", "--preset", "terrains/none.toml"],
    );
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    let missing = |root: &Path| root.join("terrains/none.toml").display().to_string();
    for part in [
        "terrains/none.toml: not found; looked in terrains/none.toml (as given)".to_string(),
        format!("{} ($GAITFORGE_HOME)", missing(&home)),
        format!(
            "{} (the source tree)",
            missing(Path::new(env!("CARGO_MANIFEST_DIR")))
        ),
    ] {
        assert!(stderr.contains(&part), "{part} missing in {stderr}");
    }
    assert!(!stderr.contains("panicked"), "{stderr}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn terrain_scale_bench_rests_a_box_on_the_stairs() {
    let report = json_report(&[
        "bench",
        "terrain-scale",
        "--scales",
        "0.1,0.05",
        "--steps",
        "50",
        "--set",
        "levels=2",
    ]);
    let cases = report["cases"].as_array().unwrap();
    assert_eq!(cases.len(), 4, "{report}");
    for c in cases {
        assert!(c["steps_per_s"].as_f64().unwrap() > 0.0, "{c}");
        assert!(c["contacts"].as_u64().unwrap() > 0, "{c}");
        // The 0.2 m box settles with its centre half an edge above the ground under it.
        let (z, ground) = (
            c["box_z"].as_f64().unwrap(),
            c["ground_z"].as_f64().unwrap(),
        );
        assert!((z - ground - 0.1).abs() < 2e-3, "{c}");
    }
}

#[test]
fn raw_sim_bench_ends_with_a_json_object() {
    let report = json_report(&[
        "bench",
        "sim",
        "--raw",
        "--robot",
        "go1",
        "--envs",
        "4",
        "--threads",
        "2",
        "--seconds",
        "0.05",
    ]);
    for key in [
        "robot",
        "envs",
        "threads",
        "physics_steps_per_s",
        "mujoco_version",
    ] {
        assert!(report.get(key).is_some(), "{key} missing in {report}");
    }
    assert_eq!(report["robot"], "go1");
    assert_eq!(report["threads"], 2);
    assert_eq!(report["mujoco_version"], "3.17.0");
    assert!(report["physics_steps_per_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn a_missing_robot_is_an_error_not_a_panic() {
    let out = gaitforge(&["bench", "sim", "--raw", "--robot", "no_such_robot"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("no_such_robot"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

#[test]
fn env_sim_bench_reports_the_overhead_against_raw_stepping() {
    let report = json_report(&[
        "bench",
        "sim",
        "--robot",
        "hexapod",
        "--envs",
        "4",
        "--threads",
        "2",
        "--seconds",
        "0.05",
        "--terrain",
        "terrains/curriculum.toml",
        "--random-actions",
        "--rounds",
        "3",
    ]);
    for key in [
        "env_steps_per_s",
        "raw_physics_steps_per_s",
        "overhead_ratio",
        "overhead_ratio_median_round",
        "threads",
        "envs",
        "bytes_per_env",
        "model_pool_bytes",
    ] {
        assert!(report.get(key).is_some(), "{key} missing in {report}");
    }
    assert!(report["overhead_ratio"].as_f64().unwrap() > 0.0);
    assert_eq!(report["overhead_ratio_rounds"].as_array().unwrap().len(), 3);
    // Each env's share of the randomized model pool counts: every pool model holds its own copy
    // of the curriculum heightfield (1720 x 1080 f32 = 7.4 MB at 0.05 m), shared by 4 envs here.
    let hfield = 1720.0 * 1080.0 * 4.0;
    let per_env = report["bytes_per_env"].as_f64().unwrap();
    let raw = report["raw_bytes_per_env"].as_f64().unwrap();
    let pool = report["model_pool_bytes"].as_f64().unwrap();
    assert!(pool >= hfield, "{report}");
    assert!((per_env - raw - pool / 4.0).abs() < 1e4, "{report}");
    assert_eq!(report["hfield_prefilter"], true);
    assert!(report["raw_profile"].is_null() && report["prefilter_speedup"].is_null());
}

#[test]
fn env_sim_bench_profiles_mujoco_and_compares_the_prefilter_and_one_thread() {
    let report = json_report(&[
        "bench",
        "sim",
        "--robot",
        "go1",
        "--envs",
        "4",
        "--seconds",
        "0.05",
        "--rounds",
        "2",
        "--terrain",
        "terrains/curriculum.toml",
        "--profile",
        "--compare-prefilter",
        "--threads",
        "2",
        "--compare-one-thread",
    ]);
    let p = &report["raw_profile"];
    let fractions = p["stage_fractions"].as_object().unwrap();
    let mut parts = 0.0;
    for (stage, f) in fractions {
        let f = f.as_f64().unwrap();
        if stage != "other" {
            assert!((0.0..=1.0).contains(&f), "{stage}: {f} in {p}");
            parts += f;
        }
    }
    // The timed stages are disjoint parts of MuJoCo's step timer, so they cover at most all of
    // it (the rest, "other", is bookkeeping between them).
    assert!(parts <= 1.0 + 1e-9, "{p}");
    assert!(fractions["collision"].as_f64().unwrap() > 0.0, "{p}");
    assert!(p["step_us"].as_f64().unwrap() > 0.0, "{p}");
    // Four Go1s standing on the terrain: every step has foot contacts and solves them.
    assert!(p["mean_contacts"].as_f64().unwrap() >= 4.0, "{p}");
    assert!(p["mean_solver_iterations"].as_f64().unwrap() >= 1.0, "{p}");
    assert!(
        report["prefilter_speedup"].as_f64().unwrap() > 0.0,
        "{report}"
    );
    assert!(
        report["raw_physics_steps_per_s_prefilter_off"]
            .as_f64()
            .unwrap()
            > 0.0
    );
    for key in [
        "env_steps_per_s_one_thread",
        "thread_scaling",
        "raw_physics_steps_per_s_one_thread",
        "raw_thread_scaling",
    ] {
        assert!(report[key].as_f64().unwrap() > 0.0, "{key} in {report}");
    }
    // `threads` is the env's own pool size after the run: back on 2 after the 1-thread slices.
    assert_eq!(report["threads"], 2);
}

/// Issue 6's fast end-to-end check through the binary: train 2 iterations of a tiny config,
/// resume for a third, then record, play and evaluate the checkpoint; every artifact opens.
#[test]
fn train_resume_record_play_eval_end_to_end() {
    let dir = std::env::temp_dir().join(format!("gaitforge-e2e-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let run = dir.join("run");
    let tiny = [
        "--set",
        "env.num_envs=8",
        "--set",
        "ppo.num_steps_per_env=8",
        "--set",
        "ppo.num_mini_batches=2",
        "--set",
        "ppo.num_learning_epochs=1",
        "--set",
        "threads=2",
    ];
    let train = |mode: &str, iterations: &str| {
        let mut args = vec![
            "train",
            "--quiet",
            mode,
            run.to_str().unwrap(),
            "--set",
            iterations,
        ];
        args.extend(tiny);
        let out = gaitforge(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    };
    train("--out", "iterations=2");
    train("--resume", "iterations=3");
    let metrics = std::fs::read_to_string(run.join("metrics.csv")).unwrap();
    assert_eq!(metrics.lines().count(), 4, "{metrics}");

    let policy = run.to_str().unwrap();
    let experience = dir.join("experience.mcap");
    let out = gaitforge(&[
        "record",
        "--policy",
        policy,
        "--out",
        experience.to_str().unwrap(),
        "--allow-falls",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let data = gaitforge::log::read_experience(&experience).unwrap();
    assert_eq!(data.frames.len(), 480);

    let rollout = dir.join("rollout.mcap");
    let out = gaitforge(&[
        "play",
        "--policy",
        policy,
        "--seconds",
        "1",
        "--command",
        "0.3,0,0",
        "--out",
        rollout.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let bytes = std::fs::read(&rollout).unwrap();
    assert!(mcap::MessageStream::new(&bytes).unwrap().count() > 0);

    let eval = dir.join("eval");
    let report = json_report(&[
        "eval",
        "gait",
        "--policy",
        policy,
        "--seconds",
        "2",
        "--discard-s",
        "0.5",
        "--json",
        "--out",
        eval.to_str().unwrap(),
    ]);
    for key in [
        "duty_factor",
        "phase",
        "group_phase_spread",
        "group_offset",
        "lin_vel_rms_error",
        "yaw_rate_rms_error",
        "falls",
    ] {
        assert!(report.get(key).is_some(), "{key} missing");
    }
    for png in ["gait.png", "velocity.png"] {
        let file = std::fs::File::open(eval.join(png)).unwrap();
        png::Decoder::new(std::io::BufReader::new(file))
            .read_info()
            .unwrap();
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_checkpoint_refuses_another_robot_naming_both() {
    let out = gaitforge(&[
        "play",
        "--policy",
        "policies/hexapod_stage1",
        "--robot",
        "go1",
        "--seconds",
        "0.1",
        "--out",
        std::env::temp_dir()
            .join("gaitforge-never.mcap")
            .to_str()
            .unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("trained on robot `hexapod`") && stderr.contains("not on `go1`"),
        "{stderr}"
    );
    // Naming the robot it was trained on is fine.
    let ok = gaitforge(&[
        "play",
        "--policy",
        "policies/hexapod_stage1",
        "--robot",
        "hexapod",
        "--seconds",
        "0.1",
        "--out",
        std::env::temp_dir()
            .join("gaitforge-robot-ok.mcap")
            .to_str()
            .unwrap(),
    ]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
}

#[test]
fn sim_bench_alternates_terrain_colliders() {
    let figures = |report: &serde_json::Value, rate: &str| {
        assert_eq!(
            report["terrain_colliders"],
            serde_json::json!(["mujoco", "exact"]),
            "{report}"
        );
        let per = &report["per_collider"];
        let mut rates = Vec::new();
        for c in ["mujoco", "exact"] {
            let f = &per[c];
            rates.push(f[rate].as_f64().unwrap());
            assert!(rates.last().unwrap() > &0.0, "{c}: {f}");
            assert!(f["bytes_per_env"].as_u64().unwrap() > 0, "{c}: {f}");
            assert!(f["arena_high_water"].as_u64().unwrap() > 0, "{c}: {f}");
            for kind in ["contact_full", "constraint_full", "bad_qacc"] {
                assert!(f["warnings"][kind].is_u64(), "{c}: {kind} in {f}");
            }
            assert!(f["warning_messages"].is_u64(), "{c}: {f}");
        }
        let ratio = report["exact_over_mujoco_steps_per_s"].as_f64().unwrap();
        assert!(
            (ratio - rates[1] / rates[0]).abs() < 1e-9 * ratio,
            "{report}"
        );
        // The top level repeats the first collider's figures.
        assert_eq!(report[rate], per["mujoco"][rate], "{report}");
        per.clone()
    };
    // Two instances, two short rounds of each collider.
    let tiny = |mode: &[&'static str]| {
        let mut args = vec![
            "bench",
            "sim",
            "--envs",
            "2",
            "--seconds",
            "0.04",
            "--rounds",
            "2",
        ];
        args.extend_from_slice(&["--collider", "mujoco,exact"]);
        args.extend_from_slice(mode);
        json_report(&args)
    };
    let env = tiny(&["--terrain", "terrains/curriculum.toml", "--profile"]);
    let per = figures(&env, "env_steps_per_s");
    for c in ["mujoco", "exact"] {
        let shares = &per[c]["raw_stage_shares"];
        assert!(shares["collision"].as_f64().unwrap() > 0.0, "{c}: {shares}");
        assert!(shares["solver"].as_f64().unwrap() > 0.0, "{c}: {shares}");
        assert_eq!(per[c]["overhead_ratio_rounds"].as_array().unwrap().len(), 2);
    }
    // The hexapod's exact arena is 1 MiB; MuJoCo's collider keeps the MJCF's 4 MiB.
    assert_eq!(per["exact"]["arena_bytes"], 1 << 20, "{per}");
    assert_eq!(per["mujoco"]["arena_bytes"], 4 << 20, "{per}");
    let raw = tiny(&["--raw"]);
    let per = figures(&raw, "physics_steps_per_s");
    let arena = per["mujoco"]["bytes_per_env"].as_u64().unwrap()
        - per["exact"]["bytes_per_env"].as_u64().unwrap();
    assert_eq!(arena, (4 << 20) - (1 << 20), "{per}");

    for bad in ["bogus", "mujoco,bogus"] {
        let out = gaitforge(&["bench", "sim", "--raw", "--collider", bad]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{stderr}");
        assert!(
            stderr.contains("unknown terrain collider `bogus` (expected mujoco or exact)"),
            "{stderr}"
        );
    }
    let out = gaitforge(&["eval", "gait", "--policy", "zero", "--collider", "prisms"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !out.status.success() && stderr.contains("--collider"),
        "{stderr}"
    );
}
