//! The four robots on heightfield ground with both terrain colliders: standing, a 0.3 m drop
//! and a step onto a 20 cm stair, each judged by the same tolerances as the flat-floor
//! regressions in `tests/robot_physics.rs`.

use std::path::PathBuf;

use gaitforge::control::PdController;
use gaitforge::math::roll_pitch;
use gaitforge::mj::{Data, TerrainCollider, Warning};
use gaitforge::robot::{Robot, robot_config_path};
use gaitforge::terrain::{HeightGrid, TerrainConfig, terrain_model_from_path};

const ROBOTS: [&str; 4] = ["hexapod", "go1", "go2", "b2"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The robot on a terrain preset, with the given collider.
fn on_terrain(name: &str, preset: &str, collider: TerrainCollider) -> (Robot, HeightGrid, f64) {
    let robot = Robot::load(robot_config_path(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
    let cfg = TerrainConfig::from_path(&root().join("terrains").join(preset)).unwrap();
    let grid = HeightGrid::generate(&cfg, cfg.seed).unwrap();
    let (mut model, _) = terrain_model_from_path(&robot.mjcf_path, &grid).unwrap();
    model.set_terrain_collider(collider).unwrap();
    let robot = Robot::from_parts(robot.config, robot.config_path, robot.mjcf_path, model).unwrap();
    (robot, grid, cfg.tile_size)
}

fn deepest_penetration(data: &Data) -> f64 {
    data.contacts().iter().map(|c| c.dist).fold(0.0, f64::min)
}

fn base_speed(robot: &Robot, data: &Data) -> f64 {
    data.qvel()[robot.root_dof_adr..robot.root_dof_adr + 3]
        .iter()
        .map(|v| v * v)
        .sum::<f64>()
        .sqrt()
}

/// How far ahead of the base (along x) the foremost foot stands at the nominal pose.
fn foremost_foot(robot: &Robot) -> f64 {
    let mut data = Data::new(&robot.model);
    // High above the terrain: only the offsets matter.
    robot.place_standing(&mut data, [0.0, 0.0], 10.0);
    (0..robot.feet.len())
        .map(|i| robot.foot_position(&data, i)[0])
        .fold(f64::NEG_INFINITY, f64::max)
}

struct Run {
    worst_height: f64,
    worst_tilt: f64,
    deepest: f64,
    final_speed: f64,
    final_height: f64,
}

/// `seconds` at the nominal pose under PD control from the robot placed at `xy` with its
/// feet `drop` above ground height `ground`.
fn run(robot: &Robot, xy: [f64; 2], ground: f64, drop: f64, seconds: f64) -> Run {
    let model = &robot.model;
    let pd = PdController::nominal(robot);
    let mut data = Data::new(model);
    robot.place_standing(&mut data, xy, ground + drop);
    let steps = (seconds / model.timestep()).round() as usize;
    let settle = (1.0 / model.timestep()).round() as usize;
    let target = robot.config.base_height_target;
    let mut r = Run {
        worst_height: 0.0,
        worst_tilt: 0.0,
        deepest: 0.0,
        final_speed: 0.0,
        final_height: 0.0,
    };
    for step in 0..steps {
        pd.apply(robot, &robot.config.nominal_pose, &mut data);
        data.step(model).unwrap();
        assert!(
            data.qpos().iter().chain(data.qvel()).all(|x| x.is_finite()),
            "non-finite state"
        );
        r.deepest = r.deepest.min(deepest_penetration(&data));
        let (roll, pitch) = roll_pitch(robot.base_quat(&data));
        r.worst_tilt = r.worst_tilt.max(roll.abs().max(pitch.abs()).to_degrees());
        if step >= settle {
            let z = robot.base_position(&data)[2] - ground;
            r.worst_height = r.worst_height.max((z - target).abs() / target);
        }
    }
    assert_eq!(data.warning_count(Warning::BadQacc), 0, "unstable");
    r.final_speed = base_speed(robot, &data);
    r.final_height = robot.base_position(&data)[2] - ground;
    r
}

/// Standing 5 s on the flat heightfield, and a 0.3 m drop onto it.
#[test]
fn every_robot_stands_and_lands_on_a_heightfield_with_either_collider() {
    for name in ROBOTS {
        for collider in TerrainCollider::ALL {
            let (robot, grid, _) = on_terrain(name, "flat.toml", collider);
            let centre = grid.tile(0, 0).origin;
            let ground = grid.height(centre[0], centre[1]);
            let xy = [centre[0] + 1.0, centre[1] + 1.0];
            let stand = run(&robot, xy, ground, 0.0, 5.0);
            println!(
                "{name} {collider} stand: height off {:.2}%, tilt {:.2} deg, deepest {:.1} mm",
                stand.worst_height * 100.0,
                stand.worst_tilt,
                -stand.deepest * 1e3
            );
            assert!(stand.worst_height < 0.05, "{name} {collider}: height");
            assert!(stand.worst_tilt < 3.0, "{name} {collider}: tilt");
            let drop = run(&robot, xy, ground, 0.3, 3.0);
            println!(
                "{name} {collider} drop: deepest {:.1} mm, speed after 3 s {:.4} m/s",
                -drop.deepest * 1e3,
                drop.final_speed
            );
            assert!(drop.deepest > -0.01, "{name} {collider}: penetrated");
            assert!(drop.final_speed < 0.05, "{name} {collider}: still moving");
        }
    }
}

/// The first riser up from the platform of the 20 cm eval stairs, the robot's front feet
/// above the middle of the first tread and its other feet above the platform, dropped from
/// just above the tread: it settles across the step without blowing up or sinking in, and
/// both colliders agree on where its base ends up.
#[test]
fn every_robot_settles_across_a_stair_step_with_either_collider() {
    for name in ROBOTS {
        let mut heights = Vec::new();
        let mut runs = Vec::new();
        for collider in TerrainCollider::ALL {
            let (robot, grid, size) = on_terrain(name, "stairs_eval.toml", collider);
            let tile = *grid.tile(grid.levels() - 1, 0);
            let y = tile.origin[1];
            // Walk along +x from the platform at the tile's centre to the first riser up.
            let mut x = tile.origin[0];
            let step = grid.scale() / 2.0;
            let (low, riser) = loop {
                let (a, b) = (grid.height(x, y), grid.height(x + 2.0 * grid.scale(), y));
                if b - a > 0.15 || x > tile.corner[0] + size {
                    break (a, x + grid.scale());
                }
                x += step;
            };
            assert!(riser < tile.corner[0] + size, "{name}: no riser found");
            let high = grid.height(riser + 0.1, y);
            assert!(
                (high - low - 0.2).abs() < 1e-3,
                "{name}: riser {low} -> {high}"
            );
            // Front feet in the middle of the 0.30 m tread, the others on the platform.
            let front = foremost_foot(&robot);
            let base_x = riser + 0.15 - front;
            let r = run(&robot, [base_x, y], high, 0.01, 3.0);
            println!(
                "{name} {collider} stair: tilt {:.1} deg, deepest {:.1} mm, speed {:.4} m/s, base {:.3} m over the upper tread",
                r.worst_tilt,
                -r.deepest * 1e3,
                r.final_speed,
                r.final_height
            );
            heights.push(r.final_height);
            runs.push((name, collider, r));
        }
        for (name, collider, r) in &runs {
            assert!(r.deepest > -0.02, "{name} {collider}: penetrated");
            assert!(r.final_speed < 0.05, "{name} {collider}: still moving");
            assert!(r.worst_tilt < 60.0, "{name} {collider}: fell over");
        }
        assert!(
            (heights[0] - heights[1]).abs() < 0.02,
            "{name}: base heights {heights:?} differ"
        );
    }
}
