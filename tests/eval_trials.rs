//! Trials on many envs at once: placing an episode's start (`VecEnv::reset_at`), the trial
//! runner's success, fall and timeout criteria, the stair test's terrain, and the `eval stairs`
//! and `eval terrain` verbs end to end.

use std::path::{Path, PathBuf};
use std::process::Command;

use gaitforge::env::{EnvConfig, ObsBlock, VecEnv};
use gaitforge::eval::{
    Direction, Goal, StairsEvalConfig, Trial, TrialEnd, ZeroPolicy, eval_stairs, evaluation_config,
    run_trials,
};
use gaitforge::robot::robot_config_path;
use gaitforge::terrain::{HeightGrid, TerrainConfig};

const STAIRS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/terrains/stairs_eval.toml");
const CURRICULUM: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/terrains/curriculum.toml");

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-trials-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn stairs_env(robot: &str, envs: usize, actor_obs: Option<Vec<ObsBlock>>) -> VecEnv {
    let mut cfg = evaluation_config(&EnvConfig::default());
    cfg.num_envs = envs;
    if let Some(blocks) = actor_obs {
        cfg.actor_obs = blocks;
    }
    VecEnv::new(&robot_config_path(robot), Some(Path::new(STAIRS)), cfg, 1).unwrap()
}

/// Yaw of a (w, x, y, z) quaternion, from its rotation matrix: atan2(R10, R00).
fn quat_yaw(q: [f64; 4]) -> f64 {
    let [w, x, y, z] = q;
    (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z))
}

#[test]
fn reset_at_places_the_base_where_asked_facing_the_asked_yaw() {
    let blocks = vec![ObsBlock::Proprio, ObsBlock::Commands, ObsBlock::HeightScan];
    let mut env = stairs_env("hexapod", 2, Some(blocks));
    let grid =
        HeightGrid::generate(&TerrainConfig::from_path(Path::new(STAIRS)).unwrap(), 0).unwrap();
    let robot = env.robot();
    let (spawn, radius) = (robot.spawn_height, robot.foot_radii[0]);
    // Level 1 (15 cm risers, the tile from x = 10 m): on the -x flight's first tread below
    // its 1.3 m top landing, turned 0.7 rad left.
    let (x, y, yaw) = (10.0 + 1.45, 4.3, 0.7);
    let ground = grid.height(x, y);
    assert!(
        (ground - 9.0 * 0.15).abs() < 1e-5,
        "the tread below the top: {ground}"
    );
    env.reset_at(1, [x, y, ground], yaw);
    let s = env.state(1);
    assert!((s.base_pos[0] - x).abs() < 1e-9 && (s.base_pos[1] - y).abs() < 1e-9);
    assert!(
        (quat_yaw(s.base_quat) - yaw).abs() < 1e-9,
        "{:?}",
        s.base_quat
    );
    assert!((s.yaw - yaw).abs() < 1e-9);
    assert!(s.roll.abs() < 1e-9 && s.pitch.abs() < 1e-9);
    // Lifted like a reset: about the spawn height above the ground, the lowest foot 1 cm up.
    let lowest = s
        .foot_pos
        .iter()
        .map(|p| p[2] - radius - grid.height(p[0], p[1]))
        .fold(f64::INFINITY, f64::min);
    assert!(
        (lowest - 0.01).abs() < 2e-3,
        "lowest foot clearance {lowest}"
    );
    assert!(
        s.base_pos[2] > ground + 0.5 * spawn,
        "{} over {ground}",
        s.base_pos[2]
    );
    // The scan row was recomputed for the new pose: the point 0.8 m ahead, checked against the
    // grid (relative mode: base z - ground).
    let layout = &env.actor_layout;
    let span = layout.span(ObsBlock::HeightScan).unwrap();
    let ahead = span
        .slots
        .iter()
        .position(|n| n == "height[0.8,0.0]")
        .expect("a point straight ahead");
    let row = &env.buffers.actor_obs[layout.size..2 * layout.size];
    let (px, py) = (x + 0.8 * yaw.cos(), y + 0.8 * yaw.sin());
    let want = s.base_pos[2] - grid.height(px, py);
    let got = row[span.offset + ahead] as f64;
    assert!((got - want).abs() < 1e-4, "scan ahead {got} vs {want}");
    // Env 0 was left alone: still at its curriculum spawn (level 0's centre, x = 5 m), yaw 0.
    let s0 = env.state(0);
    assert!((s0.base_pos[0] - 5.0).abs() < 1e-9 && s0.yaw.abs() < 1e-9);
}

#[test]
fn the_stair_preset_scans_like_the_curriculum_so_stage2_policies_fit() {
    let stairs = TerrainConfig::from_path(Path::new(STAIRS)).unwrap();
    let curriculum = TerrainConfig::from_path(Path::new(CURRICULUM)).unwrap();
    assert_eq!(stairs.scan, curriculum.scan);
    let blocks = vec![ObsBlock::Proprio, ObsBlock::Commands, ObsBlock::HeightScan];
    let env = stairs_env("go1", 1, Some(blocks));
    let span = env.actor_layout.span(ObsBlock::HeightScan).unwrap();
    assert_eq!(span.slots.len(), 187, "17 x 11 points");
}

#[test]
fn trials_end_by_goal_fall_or_time() {
    let mut env = stairs_env("hexapod", 2, None);
    let dt = env.policy_dt();
    let centre = [4.0, 4.0];
    let origin = [centre[0], centre[1], 0.0];
    let trial = |goal, time_limit_s| Trial {
        origin,
        yaw: 0.0,
        command: [0.4, 0.0, 0.0],
        time_limit_s,
        goal,
    };
    let trials = [
        // Behind the start: reached at the first step.
        trial(Goal::PastX(3.0), 5.0),
        // Standing still never gets 1 m away: times out after exactly 1 s.
        trial(
            Goal::AwayFrom {
                centre,
                distance: 1.0,
            },
            1.0,
        ),
        trial(Goal::PastX(100.0), 0.5),
    ];
    let out = run_trials(&mut env, &mut ZeroPolicy, &trials, 1.6).unwrap();
    assert_eq!(out[0].end, TrialEnd::Success);
    assert_eq!(out[0].steps, 1);
    assert_eq!(out[1].end, TrialEnd::Timeout);
    assert_eq!(out[1].steps, (1.0 / dt).round() as usize);
    assert_eq!(out[2].end, TrialEnd::Timeout);
    assert_eq!(out[2].steps, (0.5 / dt).round() as usize);
    // Contacts sampled every step: a standing hexapod has all six feet down.
    assert!(out[1].contact.iter().all(|f| f.len() == out[1].steps));
    assert!(out[1].contact.iter().all(|f| f[f.len() - 1]));
}

#[test]
fn standing_still_never_climbs_the_stairs() {
    let mut env = stairs_env("hexapod", 3, None);
    let cfg = StairsEvalConfig {
        trials: 1,
        ..StairsEvalConfig::default()
    };
    let r = eval_stairs(&mut env, &mut ZeroPolicy, &cfg).unwrap();
    assert_eq!(r.heights_m.len(), 3);
    assert_eq!(r.cells.len(), 6);
    for c in &r.cells {
        assert_eq!(c.successes, 0, "{c:?}");
        assert_eq!(c.trials, 1);
        if c.direction == Direction::Up {
            // It stands on the platform until its time runs out: one stall of the whole trial.
            assert_eq!(c.timeouts, 1, "{c:?}");
            assert_eq!(c.stalled_timeouts, 1, "{c:?}");
            // It never reaches the first riser, so nothing of its feet is measured there.
            assert!(c.feet.is_none(), "{c:?}");
        } else {
            // A down trial starts on the stairs' top landing, so the whole trial counts: a robot
            // standing on flat ground has every foot down (but in the first steps, while it
            // settles from the reset's 1 cm lift) and none pushes into a face.
            let f = c.feet.as_ref().expect("a down trial starts on the stairs");
            assert_eq!(f.duty.len(), 6);
            assert!(f.duty.iter().all(|&d| d > 0.95 && d <= 1.0), "{f:?}");
            assert_eq!(f.face_push, vec![0.0; 6], "{f:?}");
        }
    }
    assert_eq!(r.trials.len(), 6);
    let dt = env.policy_dt();
    for (t, c) in r.trials.iter().zip(&r.cells) {
        assert_eq!(
            (t.direction, t.height_m, t.index),
            (c.direction, c.height_m, 0)
        );
        assert!((0.3..0.6).contains(&t.command_vx), "{t:?}");
        assert!(t.progress < 0.05, "{t:?}");
        if t.end == "timeout" {
            // Settling moves the base by millimetres, so after the first sample no step
            // gets it 5 cm farther.
            assert!((t.time_s - c.time_limit_s).abs() < dt, "{t:?}");
            assert!((t.longest_stall_s - (t.time_s - dt)).abs() < 1e-9, "{t:?}");
        }
    }
    assert!(r.gait.is_none());
    let d = r.diagram.expect("the longest 20 cm attempt");
    assert_eq!(d.end, "timeout");
    assert!((d.height_m - 0.20).abs() < 1e-12);
}

fn gaitforge(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_gaitforge"))
        .args(args)
        .output()
        .expect("the binary runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(stdout.lines().last().expect("some output")).expect("a JSON last line")
}

fn png_size(path: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let info = decoder.read_info().unwrap();
    let i = info.info();
    (i.width, i.height)
}

#[test]
fn eval_stairs_runs_a_checkpoint_end_to_end() {
    let dir = scratch("stairs");
    let policy = concat!(env!("CARGO_MANIFEST_DIR"), "/policies/hexapod_stage1");
    let r = gaitforge(&[
        "eval",
        "stairs",
        "--policy",
        policy,
        "--trials",
        "2",
        "--threads",
        "2",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ]);
    let heights: Vec<f64> = serde_json::from_value(r["heights_m"].clone()).unwrap();
    assert_eq!(heights.len(), 3);
    for (h, want) in heights.iter().zip([0.10, 0.15, 0.20]) {
        assert!((h - want).abs() < 1e-12);
    }
    for d in ["up", "down"] {
        let s = r["success"][d].as_array().unwrap();
        assert_eq!(s.len(), 3);
        assert!(s.iter().all(|f| (0.0..=1.0).contains(&f.as_f64().unwrap())));
    }
    let cells = r["cells"].as_array().unwrap();
    assert_eq!(cells.len(), 6);
    for c in cells {
        let n = |k: &str| c[k].as_u64().unwrap();
        assert_eq!(n("trials"), 2);
        assert_eq!(n("successes") + n("falls") + n("timeouts"), 2, "{c}");
        let frac = c["success"].as_f64().unwrap();
        assert!((frac - n("successes") as f64 / 2.0).abs() < 1e-12);
    }
    assert!(r.get("gait").is_some(), "gait key (null without a climb)");
    if !r["gait"].is_null() {
        assert_eq!(r["gait"]["duty_factor"].as_array().unwrap().len(), 6);
    }
    assert_eq!(r["robot"], "hexapod");
    let png = PathBuf::from(r["diagram_png"].as_str().unwrap());
    assert!(png.starts_with(&dir));
    let (w, h) = png_size(&png);
    assert!(w > 100 && h > 100);
    assert!(dir.join("stairs.json").is_file());
    // One row per trial under the header, in cell order.
    let csv = std::fs::read_to_string(dir.join("trials.csv")).unwrap();
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(
        csv.lines().next().unwrap(),
        gaitforge::eval::TRIALS_CSV_HEADER
    );
    assert_eq!(rows.len(), 12);
    for (k, row) in rows.iter().enumerate() {
        let c = &cells[k / 2];
        assert_eq!(row[0], c["direction"].as_str().unwrap());
        assert_eq!(row[2], (k % 2).to_string());
        assert!(["success", "fall", "timeout"].contains(&row[7]), "{row:?}");
    }
    for c in cells {
        assert!(c["stalled_timeouts"].as_u64().unwrap() <= c["timeouts"].as_u64().unwrap());
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn eval_terrain_runs_a_checkpoint_end_to_end_on_a_small_preset() {
    let dir = scratch("terrain");
    let preset = dir.join("small.toml");
    std::fs::write(
        &preset,
        "levels = 2\ncolumns = 2\ntile_size = 4.0\nhorizontal_scale = 0.1\nborder = 1.0\n\
         platform_size = 1.0\n[proportions]\nflat = 1.0\nstairs_up = 1.0\n",
    )
    .unwrap();
    let policy = concat!(env!("CARGO_MANIFEST_DIR"), "/policies/go1_stage1");
    let out = dir.join("out");
    let r = gaitforge(&[
        "eval",
        "terrain",
        "--policy",
        policy,
        "--trials",
        "1",
        "--terrain",
        preset.to_str().unwrap(),
        "--json",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(r["types"], serde_json::json!(["flat", "stairs_up"]));
    assert_eq!(r["levels"], 2);
    let success = r["success"].as_array().unwrap();
    assert_eq!(success.len(), 2);
    assert!(success.iter().all(|row| row.as_array().unwrap().len() == 2));
    assert_eq!(r["cells"].as_array().unwrap().len(), 4);
    assert!((r["goal_distance_m"].as_f64().unwrap() - 2.0).abs() < 1e-12);
    let png = PathBuf::from(r["heatmap_png"].as_str().unwrap());
    let (w, h) = png_size(&png);
    assert!(w > 100 && h > 100);
    std::fs::remove_dir_all(&dir).ok();
}

/// A stage-2 actor (height scan, encoders) trained for one iteration on the curriculum
/// terrain: the stair test takes it, and refuses it on a preset whose scan grid differs.
#[test]
fn eval_stairs_takes_a_stage2_policy_trained_on_the_curriculum() {
    let dir = scratch("stage2");
    let config = dir.join("stage2.toml");
    std::fs::write(
        &config,
        format!(
            "robot = \"hexapod\"\nterrain = \"{CURRICULUM}\"\niterations = 1\nthreads = 2\n\
             [env]\nnum_envs = 4\n\
             actor_obs = [\"proprio\", \"commands\", \"privileged\", \"height_scan\"]\n\
             critic_obs = [\"proprio\", \"commands\", \"privileged\", \"height_scan\"]\n\
             [ppo]\nnum_steps_per_env = 4\nnum_mini_batches = 1\nnum_learning_epochs = 1\n\
             [policy.encoders]\n"
        ),
    )
    .unwrap();
    let run = dir.join("run");
    let out = Command::new(env!("CARGO_BIN_EXE_gaitforge"))
        .args([
            "train",
            "--quiet",
            "--config",
            config.to_str().unwrap(),
            "--out",
        ])
        .arg(&run)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let eval_out = dir.join("eval");
    let r = gaitforge(&[
        "eval",
        "stairs",
        "--policy",
        run.to_str().unwrap(),
        "--trials",
        "1",
        "--json",
        "--out",
        eval_out.to_str().unwrap(),
    ]);
    assert_eq!(r["cells"].as_array().unwrap().len(), 6);
    // Another scan grid (0.2 m instead of 0.1 m) gives another layout: refused, named.
    let coarse = dir.join("coarse_scan.toml");
    let text = std::fs::read_to_string(STAIRS)
        .unwrap()
        .replace("spacing = 0.1", "spacing = 0.2");
    std::fs::write(&coarse, text).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_gaitforge"))
        .args([
            "eval",
            "stairs",
            "--policy",
            run.to_str().unwrap(),
            "--trials",
            "1",
        ])
        .args([
            "--terrain",
            coarse.to_str().unwrap(),
            "--out",
            eval_out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("observation layout"), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}
