//! The binary as a user runs it.

use std::process::Command;

fn gaitforge(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_gaitforge"))
        .args(args)
        .output()
        .expect("the binary runs")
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
fn raw_sim_bench_ends_with_a_json_object() {
    let out = gaitforge(&[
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
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let last = stdout.lines().last().expect("prints something");
    let report: serde_json::Value = serde_json::from_str(last).expect("last line is JSON");
    for key in [
        "robot",
        "envs",
        "threads",
        "physics_steps_per_s",
        "mujoco_version",
    ] {
        assert!(report.get(key).is_some(), "{key} missing in {last}");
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
    let out = gaitforge(&[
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
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    let report: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    for key in [
        "env_steps_per_s",
        "raw_physics_steps_per_s",
        "overhead_ratio",
        "threads",
        "envs",
        "bytes_per_env",
    ] {
        assert!(report.get(key).is_some(), "{key} missing in {report}");
    }
    assert!(report["overhead_ratio"].as_f64().unwrap() > 0.0);
}
