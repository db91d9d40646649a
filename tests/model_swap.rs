//! Model swaps with models as they are published: actuator conversion, scenes that include
//! their robot, feet as sites, geoms or bodies, the judging standing test, the draft TOML, the
//! config's timestep and the measured arena. The model is `tests/assets/swap/robot/bot.xml`,
//! written for these tests (one kind of actuator per leg).

use std::path::{Path, PathBuf};
use std::process::Command;

use gaitforge::control::PdController;
use gaitforge::env::{EnvConfig, VecEnv};
use gaitforge::mj::{Data, ObjKind};
use gaitforge::robot::{ActuatorClass, Applied, ArenaSource, Robot, RobotConfig, draft_robot_toml};

fn assets() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/assets/swap")
}

fn bot_xml() -> String {
    std::fs::read_to_string(assets().join("robot/bot.xml")).unwrap()
}

/// A fresh folder for one test's files.
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-swap-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

const JOINTS: [&str; 8] = [
    "FL_hip", "FL_knee", "FR_hip", "FR_knee", "RL_hip", "RL_knee", "RR_hip", "RR_knee",
];

/// A robot TOML for the bot; `extra` lines replace the defaults they name (by key).
fn bot_toml(mjcf: &Path, extra: &[(&str, &str)]) -> String {
    let mut keys: Vec<(String, String)> = vec![
        ("name".into(), "\"bot\"".into()),
        ("mjcf".into(), format!("{:?}", mjcf.to_str().unwrap())),
        ("base_body".into(), "\"torso\"".into()),
        (
            "joints".into(),
            format!("[{}]", JOINTS.map(|j| format!("\"{j}\"")).join(", ")),
        ),
        (
            "feet".into(),
            "[\"FL_foot\", \"FR_foot\", \"RL_foot\", \"RR_foot\"]".into(),
        ),
        (
            "nominal_pose".into(),
            "[0.6, -1.2, 0.6, -1.2, 0.6, -1.2, 0.6, -1.2]".into(),
        ),
        ("base_height_target".into(), "0.265".into()),
        ("kp".into(), "40.0".into()),
        ("kd".into(), "1.0".into()),
        (
            "torque_limits".into(),
            "[10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0]".into(),
        ),
        ("action_scale".into(), "0.25".into()),
        ("termination_contact_bodies".into(), "[\"torso\"]".into()),
    ];
    for (k, v) in extra {
        match keys.iter_mut().find(|(key, _)| key == k) {
            Some(slot) => slot.1 = v.to_string(),
            None => keys.push((k.to_string(), v.to_string())),
        }
    }
    let mut text: String = keys.iter().map(|(k, v)| format!("{k} = {v}\n")).collect();
    text.push_str(
        "[gait]\nname = \"trot\"\nfrequency = 2.0\nduty = 0.55\n\
         groups = [[\"FL_foot\", \"RR_foot\"], [\"FR_foot\", \"RL_foot\"]]\noffsets = [0.0, 0.5]\n",
    );
    text
}

/// Writes `mjcf_text` (when given) and a TOML for it into `dir`; returns the TOML's path.
fn write_robot(dir: &Path, mjcf_text: Option<&str>, extra: &[(&str, &str)]) -> PathBuf {
    let mjcf = match mjcf_text {
        Some(text) => {
            let p = dir.join("bot.xml");
            std::fs::write(&p, text).unwrap();
            p
        }
        None => assets().join("robot/bot.xml"),
    };
    let toml = dir.join("bot.toml");
    std::fs::write(&toml, bot_toml(&mjcf, extra)).unwrap();
    toml
}

#[test]
fn every_actuator_kind_gives_the_torque_the_pd_law_asks_for() {
    let dir = scratch("pd");
    let robot = Robot::load(write_robot(&dir, None, &[])).unwrap();
    // One leg of each kind: a unit motor is kept; a <position>, a <general> servo and a motor
    // with gear 2 are rebuilt as unit torque motors.
    let servo = ActuatorClass::PositionServo { kp: 40.0, kv: 1.0 };
    let expected = [
        Applied::Kept,
        Applied::Kept,
        Applied::Converted(servo),
        Applied::Converted(servo),
        Applied::Converted(servo),
        Applied::Converted(servo),
        Applied::Converted(ActuatorClass::Motor { gain: 1.0 }),
        Applied::Converted(ActuatorClass::Motor { gain: 1.0 }),
    ];
    assert_eq!(robot.actuation, expected);

    let model = &robot.model;
    let pd = PdController::nominal(&robot);
    let mut data = Data::new(model);
    robot.place_standing(&mut data, [0.0, 0.0], 0.0);
    // Arbitrary joint state and targets, some far enough off to hit the 10 N m clip.
    for (k, slot) in robot.joints.iter().enumerate() {
        data.qpos_mut()[slot.qpos_adr] += 0.05 * (k as f64 - 3.5);
        data.qvel_mut()[slot.dof_adr] = 0.7 * (k as f64).sin();
    }
    let targets: Vec<f64> = (0..8).map(|k| 0.4 * (k as f64).cos()).collect();
    let mut far = targets.clone();
    far[1] += 2.0;
    far[6] -= 2.0;
    for targets in [targets, far] {
        pd.apply(&robot, &targets, &mut data);
        data.forward(model).unwrap();
        for (j, slot) in robot.joints.iter().enumerate() {
            // The reference: the PD law evaluated here from the state, independent of MuJoCo.
            let q = data.qpos()[slot.qpos_adr];
            let qd = data.qvel()[slot.dof_adr];
            let want = (40.0 * (targets[j] - q) - 1.0 * qd).clamp(-10.0, 10.0);
            let got = data.qfrc_actuator()[slot.dof_adr];
            assert!(
                (got - want).abs() <= 1e-9,
                "{}: MuJoCo applied {got} N m, the PD law asks {want}",
                JOINTS[j]
            );
        }
    }
}

#[test]
fn servo_actuation_drives_the_models_own_servos() {
    let dir = scratch("servo");
    // Every leg a <position> servo.
    let xml = bot_xml()
        .replace(
            "<motor name=\"FL_hip\" joint=\"FL_hip\" ctrlrange=\"-10 10\"/>",
            "<position name=\"FL_hip\" joint=\"FL_hip\" kp=\"40\" kv=\"1\" forcerange=\"-10 10\"/>",
        )
        .replace(
            "<motor name=\"FL_knee\" joint=\"FL_knee\" ctrlrange=\"-10 10\"/>",
            "<position name=\"FL_knee\" joint=\"FL_knee\" kp=\"40\" kv=\"1\" forcerange=\"-10 10\"/>",
        )
        .replace(
            "<motor name=\"RR_hip\" joint=\"RR_hip\" gear=\"2\" ctrlrange=\"-5 5\"/>",
            "<position name=\"RR_hip\" joint=\"RR_hip\" kp=\"40\" kv=\"1\" forcerange=\"-10 10\"/>",
        )
        .replace(
            "<motor name=\"RR_knee\" joint=\"RR_knee\" gear=\"2\" ctrlrange=\"-5 5\"/>",
            "<position name=\"RR_knee\" joint=\"RR_knee\" kp=\"40\" kv=\"1\" forcerange=\"-10 10\"/>",
        );
    let robot = Robot::load(write_robot(&dir, Some(&xml), &[("actuation", "\"servo\"")])).unwrap();
    assert!(robot.drives_servos());
    let model = &robot.model;
    let pd = PdController::nominal(&robot);
    let mut data = Data::new(model);
    robot.place_standing(&mut data, [0.0, 0.0], 0.0);
    let targets: Vec<f64> = (0..8).map(|k| 0.6 - 0.1 * k as f64).collect();
    pd.apply(&robot, &targets, &mut data);
    data.forward(model).unwrap();
    for (j, slot) in robot.joints.iter().enumerate() {
        assert_eq!(data.ctrl()[robot.actuators[j]], targets[j]);
        let (q, qd) = (data.qpos()[slot.qpos_adr], data.qvel()[slot.dof_adr]);
        let want = (40.0 * (targets[j] - q) - qd).clamp(-10.0, 10.0);
        assert!((data.qfrc_actuator()[slot.dof_adr] - want).abs() < 1e-9);
    }

    // Servo actuation on the mixed model: the unit motor cannot take a target.
    let mixed = scratch("servo-mixed");
    let e = Robot::load(write_robot(&mixed, None, &[("actuation", "\"servo\"")]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("\"FL_hip\"") && e.contains("motor") && e.contains("bot.toml"),
        "{e}"
    );
}

#[test]
fn unusable_actuators_are_refused_with_the_reason() {
    let dir = scratch("velocity");
    let xml = bot_xml().replace(
        "<position name=\"FR_hip\" joint=\"FR_hip\" kp=\"40\" kv=\"1\" forcerange=\"-10 10\"/>",
        "<velocity name=\"FR_hip\" joint=\"FR_hip\" kv=\"3\"/>",
    );
    let e = Robot::load(write_robot(&dir, Some(&xml), &[]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("\"FR_hip\"") && e.contains("velocity servo"),
        "{e}"
    );
}

#[test]
fn a_scene_that_includes_its_robot_from_a_subfolder_loads_on_terrain() {
    let dir = scratch("scene");
    let toml = dir.join("bot.toml");
    std::fs::write(&toml, bot_toml(&assets().join("scene.xml"), &[])).unwrap();
    let cfg = EnvConfig {
        num_envs: 2,
        ..EnvConfig::default()
    };
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut env = VecEnv::new(&toml, Some(&root.join("terrains/stairs_eval.toml")), cfg, 1)
        .unwrap_or_else(|e| panic!("{e:#}"));
    // The unnamed floor plane became the terrain (no plane is left), and the env steps.
    let model = &env.robot().model;
    assert!((0..model.ngeom()).all(|g| model.geom_kind(g) != gaitforge::mj::GeomKind::Plane));
    assert!(model.id(ObjKind::Hfield, "terrain").is_ok());
    let actions = vec![0.0f32; 2 * env.num_actions()];
    for _ in 0..20 {
        env.step(&actions);
    }
    assert_eq!(env.counters.physics_blowups, 0);
    // The MJCF's 0.002 s timestep gave way to the config's 0.005 s.
    assert_eq!(env.robot().model.timestep(), 0.005);
    // No <size memory> anywhere: the arena was measured, with room to spare, far below
    // MuJoCo's default for the model.
    let arena = env.arena();
    match arena.source {
        ArenaSource::Probe { high_water } => {
            assert!(high_water > 0 && arena.bytes >= 2 * high_water, "{arena:?}")
        }
        other => panic!("expected a probe, got {other:?}"),
    }
    // The env's own data block (the model pool's share depends on the env count: with two
    // envs each carries half of 16 terrain copies).
    assert!(env.data(0).bytes() < 1 << 20, "{} B", env.data(0).bytes());
}

#[test]
fn feet_may_be_geoms_sites_or_bodies() {
    let by_geom = Robot::load(write_robot(&scratch("feet-geom"), None, &[])).unwrap();
    let sites = "[\"FL_tip\", \"FR_tip\", \"RL_tip\", \"RR_tip\"]";
    let text = |feet: &str, names: [&str; 4]| {
        bot_toml(&assets().join("robot/bot.xml"), &[("feet", feet)]).replace(
            "groups = [[\"FL_foot\", \"RR_foot\"], [\"FR_foot\", \"RL_foot\"]]",
            &format!(
                "groups = [[\"{}\", \"{}\"], [\"{}\", \"{}\"]]",
                names[0], names[3], names[1], names[2]
            ),
        )
    };
    let load = |name: &str, body: String| {
        let dir = scratch(name);
        let p = dir.join("bot.toml");
        std::fs::write(&p, body).unwrap();
        Robot::load(&p).unwrap_or_else(|e| panic!("{name}: {e}"))
    };
    let by_site = load(
        "feet-site",
        text(sites, ["FL_tip", "FR_tip", "RL_tip", "RR_tip"]),
    );
    let by_body = load(
        "feet-body",
        text(
            "[\"FL_shin\", \"FR_shin\", \"RL_shin\", \"RR_shin\"]",
            ["FL_shin", "FR_shin", "RL_shin", "RR_shin"],
        ),
    );
    for r in [&by_site, &by_body] {
        assert_eq!(r.feet, by_geom.feet, "the same collision geoms");
        assert_eq!(r.foot_radii, by_geom.foot_radii);
        assert_eq!(r.spawn_height, by_geom.spawn_height);
    }
    assert!(by_geom.foot_radii.iter().all(|&r| r == 0.02));
    // The site sits at the sphere's centre: the same positions from either point.
    let mut d1 = Data::new(&by_geom.model);
    let mut d2 = Data::new(&by_site.model);
    by_geom.place_standing(&mut d1, [0.0, 0.0], 0.0);
    by_site.place_standing(&mut d2, [0.0, 0.0], 0.0);
    for i in 0..4 {
        let (a, b) = (by_geom.foot_position(&d1, i), by_site.foot_position(&d2, i));
        assert!((0..3).all(|k| (a[k] - b[k]).abs() < 1e-12), "{a:?} {b:?}");
    }
    assert_eq!(by_site.foot_details[0].point.kind, ObjKind::Site);
}

#[test]
fn the_standing_test_passes_a_standing_robot_and_fails_a_fall() {
    let good = Robot::load(write_robot(&scratch("stand"), None, &[])).unwrap();
    let mut good = good;
    good.set_timestep(0.005);
    let r = good.hold_stand(2.0).unwrap();
    assert!(r.verdict().is_ok(), "{r:?}: {:?}", r.verdict());
    assert!(r.max_tilt_deg < 5.0, "{r:?}");

    // Torque limits far below the robot's weight: it collapses.
    let weak_toml = write_robot(
        &scratch("weak"),
        None,
        &[(
            "torque_limits",
            "[0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05, 0.05]",
        )],
    );
    let mut weak = Robot::load(&weak_toml).unwrap();
    weak.set_timestep(0.005);
    let r = weak.hold_stand(2.0).unwrap();
    assert!(r.verdict().is_err(), "{r:?}");

    // The binary exits non-zero and says why.
    let out = Command::new(env!("CARGO_BIN_EXE_gaitforge"))
        .args([
            "robots",
            "--check",
            weak_toml.to_str().unwrap(),
            "--simulate",
            "2",
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(!out.status.success(), "{stdout}");
    assert!(stdout.contains("FAILED"), "{stdout}");
}

#[test]
fn bad_models_and_configs_are_refused_naming_the_file_and_the_element() {
    // A driven joint without an actuator.
    let dir = scratch("no-actuator");
    let xml = bot_xml().replace(
        "<motor name=\"RR_knee\" joint=\"RR_knee\" gear=\"2\" ctrlrange=\"-5 5\"/>",
        "",
    );
    let e = Robot::load(write_robot(&dir, Some(&xml), &[]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bot.toml") && e.contains("\"RR_knee\"") && e.contains("no actuator"),
        "{e}"
    );
    // A foot that names nothing.
    let e = Robot::load(write_robot(
        &scratch("no-foot"),
        None,
        &[("feet", "[\"FL_foot\", \"FR_foot\", \"RL_foot\", \"nope\"]")],
    ))
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("bot.toml") && e.contains("\"nope\"") && e.contains("feet"),
        "{e}"
    );
    // A keyframe of the wrong size.
    let dir = scratch("bad-key");
    let xml = bot_xml().replace(
        "qpos=\"0 0 0.27 1 0 0 0  0.6 -1.2  0.6 -1.2  0.6 -1.2  0.6 -1.2\"",
        "qpos=\"0 0 0.27 1 0 0 0\"",
    );
    let e = Robot::load(write_robot(&dir, Some(&xml), &[]))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("bot.xml") && e.to_lowercase().contains("key"),
        "{e}"
    );
}

#[test]
fn import_drafts_a_config_that_loads_and_stands() {
    let mjcf = assets().join("scene.xml");
    let draft = draft_robot_toml(&mjcf, &mjcf, None).unwrap();
    let c = &draft.config;
    assert_eq!(c.name, "swap", "the scene's folder names it");
    assert_eq!(c.base_body, "torso");
    assert_eq!(c.joints, JOINTS);
    assert_eq!(c.feet, ["FL_foot", "FR_foot", "RL_foot", "RR_foot"]);
    assert_eq!(c.nominal_pose, [0.6, -1.2, 0.6, -1.2, 0.6, -1.2, 0.6, -1.2]);
    // The MJCF's force ranges (and gear x ctrl range for the geared motor) as limits.
    assert_eq!(c.torque_limits, [10.0; 8]);
    assert_eq!(
        c.gait.groups,
        [["FL_foot", "RR_foot"], ["FR_foot", "RL_foot"]]
    );
    assert!(
        c.penalized_contact_bodies.contains(&"FL_thigh".to_string())
            && !c.penalized_contact_bodies.contains(&"FL_shin".to_string()),
        "{:?}",
        c.penalized_contact_bodies
    );
    // Motors and servos mixed: the gains are a guess, said so in the text.
    assert!(draft.text.contains("GUESS"));
    assert!(draft.guesses.iter().any(|g| g.starts_with("kp, kd")));
    // The text is a valid robot TOML that loads and stands within the judged bounds.
    let dir = scratch("import");
    let path = dir.join("swap.toml");
    std::fs::write(&path, &draft.text).unwrap();
    let parsed = RobotConfig::from_path(&path).unwrap();
    assert_eq!(parsed.joints, c.joints);
    let mut robot = Robot::load(&path).unwrap();
    robot.set_timestep(0.005);
    let stand = robot.hold_stand(2.0).unwrap();
    assert!(stand.verdict().is_ok(), "{stand:?}");
}

#[test]
fn visual_only_geoms_that_add_no_mass_are_left_out() {
    // The torso's visual sphere adds volume mass until the torso states its inertia.
    let plain = Robot::load(write_robot(&scratch("visual-kept"), None, &[])).unwrap();
    let full = gaitforge::mj::Model::from_xml_path(assets().join("robot/bot.xml")).unwrap();
    assert_eq!(
        plain.model.ngeom(),
        full.ngeom() + 1,
        "only the added floor differs"
    );
    let xml = bot_xml().replace(
        "<geom name=\"torso\" type=\"box\" size=\"0.2 0.1 0.04\" mass=\"4\"/>",
        "<inertial pos=\"0 0 0\" mass=\"4\" diaginertia=\"0.02 0.05 0.06\"/>\n      <geom name=\"torso\" type=\"box\" size=\"0.2 0.1 0.04\" mass=\"4\"/>",
    );
    let stripped = Robot::load(write_robot(&scratch("visual-gone"), Some(&xml), &[])).unwrap();
    assert_eq!(stripped.model.ngeom(), plain.model.ngeom() - 1);
    assert!((stripped.model.total_mass() - plain.model.total_mass()).abs() < 1e-12);
}
