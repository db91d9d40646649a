//! Physics regressions for every shipped robot: mass, standing, dropping, joint limits,
//! determinism across thread counts. Each robot's reference figures live in its MJCF header.

use std::path::PathBuf;

use gaitforge::control::PdController;
use gaitforge::math::roll_pitch;
use gaitforge::mj::{Data, Warning};
use gaitforge::robot::{Robot, robot_config_path};
use rayon::prelude::*;

const ROBOTS: [&str; 4] = ["hexapod", "go1", "go2", "b2"];

fn load(name: &str) -> Robot {
    Robot::load(robot_config_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The `total mass: X kg` figure written in the MJCF header comment (docs/robots.md: the source's,
/// or ours for the hexapod).
fn header_mass(robot: &Robot) -> f64 {
    let text = std::fs::read_to_string(&robot.mjcf_path).unwrap();
    let line = text
        .lines()
        .find(|l| l.to_lowercase().contains("total mass"))
        .unwrap_or_else(|| panic!("{}: no 'total mass' line", robot.mjcf_path.display()));
    let after = &line[line.to_lowercase().find("total mass").unwrap() + "total mass".len()..];
    let number: String = after
        .chars()
        .skip_while(|c| !c.is_ascii_digit())
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    number.parse().unwrap_or_else(|_| {
        panic!(
            "{}: cannot read the mass in {line:?}",
            robot.mjcf_path.display()
        )
    })
}

#[test]
fn every_robot_loads_with_the_mass_in_its_header() {
    for name in ROBOTS {
        let robot = load(name);
        let expected = header_mass(&robot);
        let mass = robot.model.total_mass();
        assert!(
            (mass - expected).abs() <= 0.02 * expected,
            "{name}: model mass {mass:.3} kg, header says {expected} kg"
        );
        assert_eq!(
            robot.dof(),
            if name == "hexapod" { 18 } else { 12 },
            "{name}"
        );
        assert_eq!(
            robot.feet.len(),
            if name == "hexapod" { 6 } else { 4 },
            "{name}"
        );
    }
}

/// Thousands of envs must fit in memory: each model caps MuJoCo's per-data arena (1 MB for the
/// quadrupeds, 4 MB for the hexapod, whose legs can make ~400 contacts on rough cells). The
/// arena is address space: pages MuJoCo never touches stay unallocated (512 hexapod datas held
/// 129 MB resident, `/usr/bin/time -v gaitforge bench sim --raw --robot hexapod --envs 512`).
#[test]
fn every_robot_data_block_stays_small() {
    for name in ROBOTS {
        let robot = load(name);
        let bytes = Data::new(&robot.model).bytes();
        assert!(bytes < 5 << 20, "{name}: {bytes} bytes per mjData");
    }
}

fn deepest_penetration(data: &Data) -> f64 {
    data.contacts().iter().map(|c| c.dist).fold(0.0, f64::min)
}

/// 5 s at the nominal pose under PD control on the flat floor.
#[test]
fn every_robot_stands_for_five_seconds() {
    for name in ROBOTS {
        let robot = load(name);
        let model = &robot.model;
        let pd = PdController::nominal(&robot);
        let mut data = Data::new(model);
        robot.place_standing(&mut data, [0.0, 0.0], 0.0);
        let target = robot.config.base_height_target;
        let steps = (5.0 / model.timestep()).round() as usize;
        let settle = (0.5 / model.timestep()).round() as usize;
        let (mut worst_height, mut worst_tilt) = (0.0f64, 0.0f64);
        for step in 0..steps {
            pd.apply(&robot, &robot.config.nominal_pose, &mut data);
            data.step(model).unwrap();
            let (roll, pitch) = roll_pitch(robot.base_quat(&data));
            worst_tilt = worst_tilt.max(roll.abs().max(pitch.abs()).to_degrees());
            if step >= settle {
                let z = robot.base_position(&data)[2];
                worst_height = worst_height.max((z - target).abs() / target);
            }
        }
        assert!(
            worst_height < 0.05,
            "{name}: base height off by {:.1}%",
            worst_height * 100.0
        );
        assert!(worst_tilt < 3.0, "{name}: tilted {worst_tilt:.2} deg");
        assert_eq!(data.warning_count(Warning::BadQacc), 0, "{name}: unstable");
    }
}

/// Dropped from 0.3 m above standing height: no NaN, no deep penetration, comes to rest.
#[test]
fn every_robot_survives_a_drop() {
    for name in ROBOTS {
        let robot = load(name);
        let model = &robot.model;
        let pd = PdController::nominal(&robot);
        let mut data = Data::new(model);
        robot.place_standing(&mut data, [0.0, 0.0], 0.3);
        let steps = (3.0 / model.timestep()).round() as usize;
        let mut deepest: f64 = 0.0;
        for _ in 0..steps {
            pd.apply(&robot, &robot.config.nominal_pose, &mut data);
            data.step(model).unwrap();
            assert!(
                data.qpos().iter().chain(data.qvel()).all(|x| x.is_finite()),
                "{name}: non-finite state"
            );
            deepest = deepest.min(deepest_penetration(&data));
        }
        assert!(
            deepest > -0.01,
            "{name}: penetrated {:.1} mm",
            -deepest * 1000.0
        );
        let speed: f64 = data.qvel()[robot.root_dof_adr..robot.root_dof_adr + 3]
            .iter()
            .map(|v| v * v)
            .sum::<f64>()
            .sqrt();
        assert!(
            speed < 0.05,
            "{name}: still moving at {speed:.3} m/s after 3 s"
        );
        assert_eq!(data.warning_count(Warning::BadQacc), 0, "{name}: unstable");
    }
}

/// Targets 3 rad past each side of the nominal pose, base pinned in the air: once the joints have hit their stops
/// (after 0.5 s), every joint stays inside its range within 0.05 rad. During the first impact
/// a joint arriving at speed v overshoots by about v * dt, because MuJoCo activates a limit
/// constraint on the step after the crossing (measured in MuJoCo 3.17: 0.2-0.4 rad for a 3 rad
/// jump at dt 0.005), so that transient gets its own, physical bound: max |qdot| * dt + 0.05.
#[test]
fn joint_limits_hold_against_out_of_range_targets() {
    for name in ROBOTS {
        let robot = load(name);
        let model = &robot.model;
        let pd = PdController::nominal(&robot);
        for push in [3.0, -3.0] {
            let mut data = Data::new(model);
            // On a test stand: base pinned 0.5 m up, so only the stops (not ground impacts)
            // limit the joints.
            robot.place_standing(&mut data, [0.0, 0.0], 0.5);
            let r = robot.root_qpos_adr;
            let pinned: Vec<f64> = data.qpos()[r..r + 7].to_vec();
            let targets: Vec<f64> = robot.config.nominal_pose.iter().map(|q| q + push).collect();
            let settle = (0.5 / model.timestep()).round() as usize;
            let (mut held, mut transient, mut fastest) = (0.0f64, 0.0f64, 0.0f64);
            for step in 0..(2.0 / model.timestep()).round() as usize {
                pd.apply(&robot, &targets, &mut data);
                data.step(model).unwrap();
                data.qpos_mut()[r..r + 7].copy_from_slice(&pinned);
                let v = robot.root_dof_adr;
                data.qvel_mut()[v..v + 6].fill(0.0);
                for slot in &robot.joints {
                    let (lo, hi) = slot.range.expect("every robot joint is limited");
                    let q = data.qpos()[slot.qpos_adr];
                    let over = (lo - q).max(q - hi);
                    fastest = fastest.max(data.qvel()[slot.dof_adr].abs());
                    if step < settle {
                        transient = transient.max(over);
                    } else {
                        held = held.max(over);
                    }
                }
            }
            assert!(
                held < 0.05,
                "{name}: joint held {held:.3} rad past its limit (push {push})"
            );
            let bound = fastest * model.timestep() + 0.05;
            assert!(
                transient < bound,
                "{name}: limit overshoot {transient:.3} rad exceeds {bound:.3} (push {push})"
            );
        }
    }
}

fn run_batch(robot: &Robot, threads: usize, envs: usize, steps: usize) -> Vec<u64> {
    let model = &robot.model;
    let pd = PdController::nominal(robot);
    let mut datas: Vec<Data> = (0..envs)
        .map(|i| {
            let mut d = Data::new(model);
            robot.place_standing(&mut d, [0.0, 0.0], 0.02 * i as f64);
            d.qvel_mut()[robot.root_dof_adr] = 0.1 * i as f64;
            d
        })
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        datas.par_iter_mut().enumerate().for_each(|(i, d)| {
            let targets: Vec<f64> = robot
                .config
                .nominal_pose
                .iter()
                .enumerate()
                .map(|(j, q)| q + 0.2 * ((i + j) as f64).sin())
                .collect();
            for _ in 0..steps {
                pd.apply(robot, &targets, d);
                d.step(model).unwrap();
            }
        })
    });
    datas
        .iter()
        .flat_map(|d| {
            d.qpos()
                .iter()
                .chain(d.qvel())
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn stepping_is_bitwise_identical_for_one_and_two_threads() {
    for name in ROBOTS {
        let robot = load(name);
        let one = run_batch(&robot, 1, 8, 1000);
        let two = run_batch(&robot, 2, 8, 1000);
        assert_eq!(one, two, "{name}: results depend on the thread count");
    }
}

#[test]
fn a_config_naming_a_missing_joint_is_a_clear_error() {
    let source = robot_config_path("go1");
    let text = std::fs::read_to_string(&source).unwrap();
    assert!(text.contains("\"FL_calf_joint\""));
    let broken = text.replacen("\"FL_calf_joint\"", "\"FL_ankle_joint\"", 1);
    let dir = std::env::temp_dir().join(format!("gaitforge-robot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: PathBuf = dir.join("broken_go1.toml");
    // Absolute MJCF path so the copy resolves the same model from the temp folder.
    let mjcf = load("go1").mjcf_path.canonicalize().unwrap();
    let broken = broken.replacen("mjcf/go1.xml", &mjcf.display().to_string(), 1);
    std::fs::write(&path, broken).unwrap();
    let err = Robot::load(&path).unwrap_err().to_string();
    assert!(err.contains("broken_go1.toml"), "{err}");
    assert!(err.contains("joints"), "{err}");
    assert!(err.contains("FL_ankle_joint"), "{err}");
    std::fs::remove_dir_all(&dir).unwrap();
}
