//! Evaluation drivers on real physics: the experience recorder, `play`'s rollout log, the gait
//! evaluation and its figures, with fixed policies (standing still, open-loop marching).

use std::path::{Path, PathBuf};

use gaitforge::env::{EnvConfig, VecEnv};
use gaitforge::eval::{
    EXPERIENCE_SEQUENCE, GaitEvalConfig, PlayConfig, RecordConfig, eval_gait, evaluation_config,
    gait_diagram_png, play, record_experience, velocity_tracking_png,
};
use gaitforge::eval::{MarchPolicy, ZeroPolicy};
use gaitforge::log::{
    ROLLOUT_METADATA_NAME, ROLLOUT_TOPICS, TOPIC_POLICY, read_experience_for, read_mcap,
};
use gaitforge::robot::robot_config_path;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("gaitforge-eval-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

fn eval_env(robot: &str) -> VecEnv {
    let cfg = evaluation_config(&EnvConfig::default());
    VecEnv::new(&robot_config_path(robot), None, cfg, 1).unwrap_or_else(|e| panic!("{robot}: {e}"))
}

fn png_size(path: &Path) -> (u32, u32) {
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    (info.width, info.height)
}

/// A short evaluation: each command 2 s, the first 0.5 s discarded.
fn quick_eval() -> GaitEvalConfig {
    let mut cfg = GaitEvalConfig::default();
    for c in &mut cfg.commands {
        c.seconds = 2.0;
    }
    cfg.discard_s = 0.5;
    cfg
}

#[test]
fn recorder_drives_the_paper_sequence_and_the_dataset_round_trips() {
    let mut env = eval_env("hexapod");
    let cfg = RecordConfig {
        policy_name: "zero".into(),
        ..RecordConfig::default()
    };
    let exp = record_experience(&mut env, &mut ZeroPolicy, &cfg).unwrap();
    assert_eq!(exp.frames.len(), 480, "9.6 s at 50 Hz");
    assert_eq!(exp.dim(), 42);
    assert_eq!(exp.meta.resets, 0, "standing still never falls");
    assert!((exp.meta.dt - 0.02).abs() < 1e-12);
    // Commands follow the documented sequence, segment by segment.
    let mut k = 0;
    for (name, velocity, steps) in EXPERIENCE_SEQUENCE {
        for _ in 0..steps {
            assert_eq!(exp.frames[k].command, velocity, "frame {k} ({name})");
            k += 1;
        }
    }
    // And the env really received them.
    assert_eq!(env.command(0), [0.0, 0.0, -0.5]);
    let last = exp.frames.last().unwrap();
    assert_eq!(last.step, 479);
    assert!((last.time - 479.0 * 0.02).abs() < 1e-9);
    // The AMP state is the env's: q of a standing robot is its nominal pose.
    let q0 = &env.robot().config.nominal_pose;
    for (q, nominal) in last.amp_state[..18].iter().zip(q0) {
        assert!((*q as f64 - nominal).abs() < 0.1, "{q} vs {nominal}");
    }
    let path = scratch("experience.mcap");
    gaitforge::log::write_experience(&path, &exp.meta, &exp.frames).unwrap();
    let names = env.amp_layout.slot_names();
    let back = read_experience_for(&path, &names).unwrap();
    assert_eq!(back, exp);
    // Another robot's env refuses it.
    let go1 = eval_env("go1");
    let err = read_experience_for(&path, &go1.amp_layout.slot_names()).unwrap_err();
    assert!(err.to_string().contains("experience.mcap"), "{err}");
}

#[test]
fn play_writes_a_rollout_foxglove_can_open() {
    let mut env = eval_env("go1");
    let path = scratch("rollout.mcap");
    let cfg = PlayConfig {
        seconds: 1.0,
        command: [0.3, 0.0, 0.0],
        policy_name: "zero".into(),
        ..PlayConfig::default()
    };
    let summary = play(&mut env, &mut ZeroPolicy, &cfg, &path, None).unwrap();
    assert_eq!(summary.steps, 50);
    assert_eq!(summary.falls, 0);
    let contents = read_mcap(&path).unwrap();
    let counts = contents.topic_counts();
    assert_eq!(counts.len(), ROLLOUT_TOPICS.len() + 1);
    for topic in ROLLOUT_TOPICS {
        assert_eq!(
            counts[topic], 51,
            "{topic}: the initial state plus one per step"
        );
    }
    assert_eq!(counts[TOPIC_POLICY], 50, "one policy message per step");
    let md = contents.metadata_named(ROLLOUT_METADATA_NAME).unwrap();
    assert_eq!(md["robot"], "go1");
    let slots: Vec<String> = serde_json::from_str(&md["observation_slots"]).unwrap();
    assert_eq!(slots.len(), env.actor_layout.size);
    // The first policy message holds the observation of the reset state, as the env wrote it,
    // and the zero policy's actions.
    let first = contents
        .messages
        .iter()
        .find(|m| m.topic == TOPIC_POLICY)
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&first.data).unwrap();
    let obs: Vec<f64> = serde_json::from_value(v["observation"].clone()).unwrap();
    let action: Vec<f64> = serde_json::from_value(v["action"].clone()).unwrap();
    assert_eq!((obs.len(), action.len()), (slots.len(), 12));
    assert!(action.iter().all(|a| *a == 0.0));
    let gravity_z = slots
        .iter()
        .position(|s| s == "projected_gravity_z")
        .unwrap();
    assert!(
        obs[gravity_z] < -0.99,
        "a robot standing level: {}",
        obs[gravity_z]
    );
    assert_eq!(md["frames"], "51");
    assert_eq!(md["falls"], "0");
    // Schemas and encodings as Foxglove expects; payloads are JSON objects of that shape.
    for m in &contents.messages {
        assert_eq!(m.message_encoding, "json");
        assert_eq!(m.schema_encoding.as_deref(), Some("jsonschema"));
    }
    let pose = contents
        .messages
        .iter()
        .find(|m| m.topic == "/base_pose")
        .unwrap();
    assert_eq!(pose.schema_name.as_deref(), Some("foxglove.PoseInFrame"));
    let v: serde_json::Value = serde_json::from_slice(&pose.data).unwrap();
    assert_eq!(v["frame_id"], "world");
    assert!(v["pose"]["orientation"]["w"].as_f64().unwrap() > 0.99);
    let feet = contents
        .messages
        .iter()
        .rfind(|m| m.topic == "/foot_contacts")
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&feet.data).unwrap();
    let feet = v["feet"].as_array().unwrap();
    assert_eq!(feet.len(), 4);
    assert!(
        feet.iter().all(|f| f["contact"] == true),
        "a standing Go1: {feet:?}"
    );
    let weight: f64 = feet.iter().map(|f| f["force"]["z"].as_f64().unwrap()).sum();
    let expected = env.robot().model.total_mass() * 9.81;
    assert!(
        (weight - expected).abs() < 0.1 * expected,
        "{weight} vs {expected}"
    );
    let joints = contents
        .messages
        .iter()
        .find(|m| m.topic == "/joint_states")
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&joints.data).unwrap();
    assert_eq!(v["name"].as_array().unwrap().len(), 12);
    assert_eq!(v["effort"].as_array().unwrap().len(), 12);
}

#[test]
fn standing_still_is_no_gait_but_no_fall_either() {
    let mut env = eval_env("hexapod");
    let report = eval_gait(&mut env, &mut ZeroPolicy, &quick_eval()).unwrap();
    assert_eq!(report.falls, 0);
    assert_eq!(report.duty_factor, vec![1.0; 6]);
    assert!(report.phase.iter().all(Option::is_none));
    assert_eq!(report.group_phase_spread, None);
    // Standing still under a 0.5 m/s command: the error is about the command.
    assert!(
        report.lin_vel_rms_error > 0.2,
        "{}",
        report.lin_vel_rms_error
    );
    assert_eq!(report.segments.len(), 4);
    assert!((report.measured_s - 4.0 * 1.5).abs() < 1e-9);
    let json = serde_json::to_value(&report).unwrap();
    for key in [
        "duty_factor",
        "phase",
        "group_phase_spread",
        "group_offset",
        "lin_vel_rms_error",
        "yaw_rate_rms_error",
        "falls",
    ] {
        assert!(json.get(key).is_some(), "{key} missing from {json}");
    }
    assert!(json["phase"][0].is_null());
}

#[test]
fn marching_hexapod_shows_a_tripod_and_the_figures_draw_it() {
    let mut env = eval_env("hexapod");
    let mut policy = MarchPolicy::new(env.robot(), env.policy_dt(), 0.05).unwrap();
    let report = eval_gait(&mut env, &mut policy, &quick_eval()).unwrap();
    eprintln!("{}", serde_json::to_string(&report).unwrap());
    assert_eq!(report.falls, 0);
    let spread = report.group_phase_spread.expect("the legs step");
    let offset = report.group_offset.expect("two tripods");
    assert!(spread <= 0.1, "spread {spread}");
    assert!((offset - 0.5).abs() <= 0.1, "offset {offset}");
    for d in &report.duty_factor {
        assert!((0.3..0.8).contains(d), "duty {d}");
    }
    let period = report.stride_period_s.unwrap();
    assert!((period - 0.5).abs() < 0.05, "the 2 Hz clock: {period}");

    let gait_png = scratch("gait.png");
    let groups = env.robot().gait_groups.clone();
    let names = ["tripod a".to_string(), "tripod b".to_string()];
    let title = format!("hexapod: open-loop march\n{}", report.summary_line());
    let (w, h) = gait_diagram_png(&report.trace, &groups, &names, &title, &gait_png).unwrap();
    assert_eq!(png_size(&gait_png), (w as u32, h as u32));
    let vel_png = scratch("velocity.png");
    let (w, h) = velocity_tracking_png(&report.trace, &title, &vel_png).unwrap();
    assert_eq!(png_size(&vel_png), (w as u32, h as u32));
    eprintln!("figures: {} {}", gait_png.display(), vel_png.display());
}

#[test]
fn falls_are_counted_and_the_policy_is_reset() {
    use gaitforge::eval::FnPolicy;
    use std::cell::Cell;
    // Thrashing every joint to its extremes at 3 Hz topples the hexapod.
    let resets = Cell::new(0u32);
    let mut thrash = FnPolicy::new(|step, _obs: &[f32], act: &mut [f32]| {
        if step == 0 {
            resets.set(resets.get() + 1);
        }
        let phase = (step as f32 * 0.02 * 3.0 * std::f32::consts::TAU).sin();
        for (j, a) in act.iter_mut().enumerate() {
            *a = if j % 2 == 0 {
                8.0 * phase
            } else {
                -8.0 * phase
            };
        }
    });
    let mut env = eval_env("hexapod");
    let report = eval_gait(&mut env, &mut thrash, &quick_eval()).unwrap();
    eprintln!("falls {} resets {}", report.falls, resets.get());
    assert!(report.falls > 0, "{}", report.summary_line());
    assert_eq!(report.trace.falls.len() as u32, report.falls);
    let per_segment: u32 = report.segments.iter().map(|s| s.falls).sum();
    assert_eq!(per_segment, report.falls);
    assert_eq!(
        resets.get(),
        report.falls + 1,
        "the policy restarts with every episode"
    );
    let path = scratch("thrash_gait.png");
    let groups = env.robot().gait_groups.clone();
    gait_diagram_png(&report.trace, &groups, &[], "hexapod: thrashing", &path).unwrap();
    let path = scratch("thrash_velocity.png");
    velocity_tracking_png(&report.trace, "hexapod: thrashing", &path).unwrap();
    eprintln!("figures: {}", path.display());
}

#[test]
fn marching_go1_trots() {
    let mut env = eval_env("go1");
    let mut policy = MarchPolicy::new(env.robot(), env.policy_dt(), 0.05).unwrap();
    let report = eval_gait(&mut env, &mut policy, &quick_eval()).unwrap();
    let path = scratch("go1_gait.png");
    let groups = env.robot().gait_groups.clone();
    let title = format!("go1: open-loop march\n{}", report.summary_line());
    gait_diagram_png(&report.trace, &groups, &[], &title, &path).unwrap();
    eprintln!("figures: {}", path.display());
    assert_eq!(report.falls, 0, "{}", report.summary_line());
    // Open loop, the rear feet land about 0.13 cycles early (the base rocks back as the front
    // lifts): a rough trot, which the metrics report as such.
    assert!(
        report.group_phase_spread.unwrap() <= 0.2,
        "{}",
        report.summary_line()
    );
    assert!(
        (report.group_offset.unwrap() - 0.5).abs() <= 0.1,
        "{}",
        report.summary_line()
    );
}

#[test]
fn a_new_command_reaches_the_observation_at_once_and_only_its_slots() {
    use gaitforge::env::ObsBlock;
    use gaitforge::eval::Driver;
    use gaitforge::eval::FnPolicy;
    let mut env = eval_env("hexapod");
    let size = env.actor_layout.size;
    let before = env.buffers.actor_obs[..size].to_vec();
    let command = [0.4, -0.2, 0.7];
    env.set_command(0, command);
    let after = env.buffers.actor_obs[..size].to_vec();
    // The command block holds the command in the velocities' scales (docs/observations.md).
    let o = env.config().obs.clone();
    let expected = [
        (0.4 * o.lin_vel_scale) as f32,
        (-0.2 * o.lin_vel_scale) as f32,
        (0.7 * o.ang_vel_scale) as f32,
    ];
    let span = env.actor_layout.span(ObsBlock::Commands).unwrap().clone();
    assert_eq!(&after[span.range()], &expected[..]);
    for k in (0..size).filter(|k| !span.range().contains(k)) {
        assert_eq!(after[k].to_bits(), before[k].to_bits(), "slot {k} changed");
    }
    // The driver feeds the policy that row: the command it steps under, never the previous one.
    let seen = std::rc::Rc::new(std::cell::RefCell::new(Vec::new()));
    let log = std::rc::Rc::clone(&seen);
    let mut policy = FnPolicy::new(move |_, obs: &[f32], act: &mut [f32]| {
        log.borrow_mut().push(obs[span.range()].to_vec());
        act.fill(0.0);
    });
    let mut d = Driver::new(&mut env, &mut policy).unwrap();
    d.step(command);
    d.step([-0.3, 0.0, 0.0]);
    let seen = seen.borrow();
    assert_eq!(seen[0], expected.to_vec());
    assert_eq!(seen[1], vec![(-0.3 * o.lin_vel_scale) as f32, 0.0, 0.0]);
}

/// A policy that claims to have been trained on `layout`.
struct TrainedOn {
    layout: gaitforge::env::ObsLayout,
}

impl gaitforge::eval::Policy for TrainedOn {
    fn act(&mut self, _obs: &[f32], actions: &mut [f32]) {
        actions.fill(0.0);
    }
    fn observation_layout(&self) -> Option<&gaitforge::env::ObsLayout> {
        Some(&self.layout)
    }
}

#[test]
fn a_policy_trained_on_another_scan_grid_is_refused() {
    use gaitforge::env::ObsBlock;
    use gaitforge::eval::Driver;
    let observing_scan = EnvConfig {
        actor_obs: vec![ObsBlock::Proprio, ObsBlock::HeightScan],
        ..EnvConfig::default()
    };
    let cfg = evaluation_config(&observing_scan);
    let robot = robot_config_path("hexapod");
    // Trained on the default 17 x 11 grid of the robot's flat floor...
    let trained = VecEnv::new(&robot, None, cfg.clone(), 1).unwrap();
    let mut policy = TrainedOn {
        layout: trained.actor_layout.clone(),
    };
    let mut same = VecEnv::new(&robot, None, cfg.clone(), 1).unwrap();
    assert!(Driver::new(&mut same, &mut policy).is_ok());
    // ...and asked to walk on a preset that scans 9 x 13 points.
    let preset = scratch("flat_9x13.toml");
    let flat = std::fs::read_to_string("terrains/flat.toml").unwrap();
    let scan = "\n[scan]\nx_range = [-0.4, 0.4]\ny_range = [-0.6, 0.6]\nspacing = 0.1\n";
    std::fs::write(&preset, flat + scan).unwrap();
    let mut other = VecEnv::new(&robot, Some(&preset), cfg, 1).unwrap();
    let err = Driver::new(&mut other, &mut policy).err().expect("refused");
    let text = err.to_string();
    assert!(
        text.contains("height_scan") && text.contains("has 187 slots in training, 117 in this env"),
        "{text}"
    );
}
