//! The safe MuJoCo wrapper against MuJoCo's own numbers and simple analytic physics.

use gaitforge::mj::{self, Data, MjError, Model, ObjKind, StateSpec};

const BOX_XML: &str = "tests/assets/box_on_plane.xml";

fn box_model() -> Model {
    Model::from_xml_path(BOX_XML).expect("box scene loads")
}

#[test]
fn linked_library_matches_the_headers() {
    assert_eq!(mj::linked_version(), mj::HEADER_VERSION);
    assert_eq!(mj::linked_version(), 3017000);
    assert_eq!(mj::linked_version_string(), "3.17.0");
    mj::check_version().unwrap();
}

#[test]
fn loads_from_a_path_and_from_a_string_alike() {
    let from_path = box_model();
    let xml = std::fs::read_to_string(BOX_XML).unwrap();
    let from_str = Model::from_xml_str(&xml, "inline.xml").unwrap();
    assert_eq!(from_path.nq(), 14);
    assert_eq!(from_path.nv(), 12);
    assert_eq!(from_str.nq(), from_path.nq());
    assert_eq!(from_str.body_mass(), from_path.body_mass());
    assert_eq!(from_path.total_mass(), 2.5);
    assert_eq!(from_path.id(ObjKind::Body, "box").unwrap(), 1);
    assert_eq!(from_path.name(ObjKind::Geom, 0), Some("floor"));
}

#[test]
fn clone_is_a_deep_copy() {
    let original = box_model();
    let mut copy = original.clone();
    copy.body_mass_mut()[1] = 7.0;
    copy.geom_friction_mut()[0] = 0.1;
    assert_eq!(original.body_mass()[1], 2.0);
    assert_eq!(original.geom_friction()[0], 1.0);
    assert_eq!(copy.body_mass()[1], 7.0);
}

#[test]
fn missing_file_names_the_file() {
    let err = Model::from_xml_path("tests/assets/no_such_robot.xml").unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, MjError::Io { .. }), "{text}");
    assert!(text.contains("no_such_robot.xml"), "{text}");
}

#[test]
fn malformed_mjcf_carries_mujocos_message_and_the_file() {
    let err = Model::from_xml_path("tests/assets/malformed.xml").unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, MjError::Load { .. }), "{text}");
    assert!(text.contains("malformed.xml"), "{text}");
    // MuJoCo's XML parser reports the mismatched tag; keep its words, not ours.
    assert!(text.to_lowercase().contains("error"), "{text}");
    let err = Model::from_xml_str(
        "<mujoco><worldbody><geom type='nope'/></worldbody></mujoco>",
        "inline.xml",
    )
    .unwrap_err();
    assert!(err.to_string().contains("inline.xml"), "{err}");
}

#[test]
fn unknown_names_are_errors_not_panics() {
    let m = box_model();
    let err = m.id(ObjKind::Joint, "knee").unwrap_err();
    assert!(err.to_string().contains("knee"), "{err}");
    assert!(err.to_string().contains("joint"), "{err}");
    assert_eq!(m.name(ObjKind::Body, 99), None);
}

/// Free fall is exact for a semi-implicit Euler integrator up to O(dt): z(t) = z0 - g t^2 / 2.
#[test]
fn free_fall_follows_the_analytic_parabola() {
    let m = box_model();
    let mut d = Data::new(&m);
    d.forward(&m).unwrap();
    let ball = m.id(ObjKind::Body, "ball").unwrap();
    let z0 = d.xpos()[ball][2];
    let steps = 250;
    for _ in 0..steps {
        d.step(&m).unwrap();
    }
    d.forward(&m).unwrap();
    let t = steps as f64 * m.timestep();
    let expected = z0 - 0.5 * 9.81 * t * t;
    // Semi-implicit Euler overshoots by g*dt*t/2 at most.
    let tolerance = 9.81 * m.timestep() * t;
    assert!(
        (d.xpos()[ball][2] - expected).abs() < tolerance,
        "z {} vs {expected}",
        d.xpos()[ball][2]
    );
    assert!((d.time() - t).abs() < 1e-12);
}

/// At rest, the contact normal forces on the box sum to its weight m g = 2 * 9.81 N.
#[test]
fn resting_contact_forces_balance_gravity() {
    let m = box_model();
    let mut d = Data::new(&m);
    for _ in 0..1000 {
        d.step(&m).unwrap();
    }
    d.forward(&m).unwrap();
    let box_geom = m.id(ObjKind::Geom, "box_geom").unwrap();
    let mut normal = 0.0;
    let mut deepest: f64 = 0.0;
    for (i, c) in d.contacts().iter().enumerate() {
        if c.geom1 as usize == box_geom || c.geom2 as usize == box_geom {
            normal += d.contact_force(&m, i)[0];
            deepest = deepest.min(c.dist);
        }
    }
    assert!(
        (normal - 2.0 * 9.81).abs() < 0.01 * 2.0 * 9.81,
        "normal force {normal}"
    );
    assert!(deepest > -0.002, "penetration {deepest}");
    let body = m.id(ObjKind::Body, "box").unwrap();
    assert!((d.xpos()[body][2] - 0.1).abs() < 0.002);
}

/// A ray straight down from 1 m above the plane hits it at distance 1 (MuJoCo's mj_ray).
#[test]
fn rays_hit_the_floor_at_the_analytic_distance() {
    let m = box_model();
    let mut d = Data::new(&m);
    d.forward(&m).unwrap();
    let floor = m.id(ObjKind::Geom, "floor").unwrap();
    let (dist, geom) = d
        .ray(&m, [2.0, 1.0, 1.0], [0.0, 0.0, -1.0], None, true, None)
        .expect("hits the floor");
    assert_eq!(geom, floor);
    assert!((dist - 1.0).abs() < 1e-12);
    assert!(
        d.ray(&m, [2.0, 1.0, 1.0], [0.0, 0.0, 1.0], None, true, None)
            .is_none()
    );
}

#[test]
fn state_round_trip_reproduces_the_trajectory_bit_for_bit() {
    let m = box_model();
    let mut d = Data::new(&m);
    d.qvel_mut()[0] = 0.7;
    d.qvel_mut()[5] = 3.0;
    for _ in 0..50 {
        d.step(&m).unwrap();
    }
    let n = Data::state_size(&m, StateSpec::Integration);
    let mut saved = vec![0.0; n];
    d.state(&m, StateSpec::Integration, &mut saved).unwrap();
    for _ in 0..200 {
        d.step(&m).unwrap();
    }
    let first: Vec<f64> = d.qpos().to_vec();
    let mut replay = Data::new(&m);
    replay
        .set_state(&m, StateSpec::Integration, &saved)
        .unwrap();
    for _ in 0..200 {
        replay.step(&m).unwrap();
    }
    assert_eq!(bits(replay.qpos()), bits(&first));
    let err = replay
        .set_state(&m, StateSpec::Integration, &saved[..3])
        .unwrap_err();
    assert!(matches!(err, MjError::Shape { .. }));
}

#[test]
fn data_is_send_and_model_is_sync() {
    fn send<T: Send>() {}
    fn sync<T: Sync + Send>() {}
    send::<Data>();
    sync::<Model>();
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Many boxes created inside one another: hundreds of contacts in a tiny arena. MuJoCo's
/// solver then cannot allocate its stack, a fatal `mju_error` that by default exits the process.
fn overflowing_pile() -> Model {
    let mut xml =
        String::from("<mujoco><size memory='64K'/><worldbody><geom type='plane' size='5 5 0.1'/>");
    for i in 0..40 {
        xml += &format!(
            "<body pos='{} 0 0.1'><freejoint/><geom type='box' size='0.1 0.1 0.1'/></body>",
            0.001 * i as f64
        );
    }
    xml += "</worldbody></mujoco>";
    Model::from_xml_str(&xml, "pile.xml").expect("pile loads")
}

#[test]
fn a_fatal_mujoco_error_is_an_error_not_an_exit() {
    let m = overflowing_pile();
    let mut d = Data::new(&m);
    let err = (0..10)
        .find_map(|_| d.step(&m).err())
        .expect("the pile overflows MuJoCo's arena");
    assert!(matches!(err, MjError::Fatal { .. }), "{err}");
    // MuJoCo's own words, e.g. "mj_stackAlloc: out of memory, stack overflow (...)".
    let text = err.to_string().to_lowercase();
    assert!(text.contains("stack") || text.contains("memory"), "{err}");
    assert!(d.needs_reset());
    // Until a reset the block refuses to step (its stack marks are unbalanced).
    assert!(matches!(d.step(&m), Err(MjError::Fatal { .. })));
    d.reset(&m);
    assert!(!d.needs_reset());
    // The process goes on, and other data blocks step normally.
    let b = box_model();
    let mut healthy = Data::new(&b);
    for _ in 0..100 {
        healthy.step(&b).unwrap();
    }
}

#[test]
fn fatal_errors_on_parallel_threads_unwind_only_their_own_step() {
    let pile = overflowing_pile();
    let b = box_model();
    std::thread::scope(|s| {
        for _ in 0..2 {
            s.spawn(|| {
                let mut bad = Data::new(&pile);
                let mut good = Data::new(&b);
                for _ in 0..50 {
                    if bad.step(&pile).is_err() {
                        bad.reset(&pile);
                    }
                    good.step(&b).unwrap();
                }
                assert!(good.time() > 0.0);
            });
        }
    });
}
