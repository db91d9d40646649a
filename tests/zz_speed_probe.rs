use gaitforge::mj::{Data, Stage, TerrainCollider, enable_timers};
use gaitforge::robot::{Robot, robot_config_path};
use gaitforge::terrain::{HeightGrid, TerrainConfig, terrain_model};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;
use std::time::Instant;

#[test]
fn probe_speed() {
    for name in ["hexapod", "go1"] {
        let robot = Robot::load(robot_config_path(name)).unwrap();
        let cfg = TerrainConfig::from_path(
            &PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("terrains/curriculum.toml"),
        )
        .unwrap();
        let grid = HeightGrid::generate(&cfg, cfg.seed).unwrap();
        let xml = std::fs::read_to_string(&robot.mjcf_path).unwrap();
        let (model, _) = terrain_model(&xml, &grid, &robot.mjcf_path).unwrap();
        let base = Robot::from_parts(
            robot.config.clone(),
            robot.config_path.clone(),
            robot.mjcf_path.clone(),
            model,
        )
        .unwrap();
        for round in 0..2 {
            for collider in TerrainCollider::ALL {
                if std::env::var("GF_ONLY").map_or(false, |o| o != collider.name()) {
                    continue;
                }
                let mut model = base.model.clone();
                model.set_terrain_collider(collider).unwrap();
                let mut rng = ChaCha8Rng::seed_from_u64(1);
                let mut datas: Vec<Data> = (0..128)
                    .map(|i| {
                        let mut d = Data::new(&model);
                        let t = grid.tiles()[i % grid.tiles().len()];
                        base.place_standing(&mut d, [t.origin[0], t.origin[1]], t.origin[2]);
                        d
                    })
                    .collect();
                let steps = 200;
                let mut high = 0usize;
                let t0 = Instant::now();
                for _ in 0..steps {
                    for d in datas.iter_mut() {
                        for u in d.ctrl_mut() {
                            *u = rng.random_range(-1.0..1.0) * 5.0;
                        }
                        if d.step(&model).is_err() || d.needs_reset() {
                            d.reset(&model);
                        }
                    }
                }
                let dt = t0.elapsed().as_secs_f64();
                for d in &datas {
                    high = high.max(d.arena_high_water());
                }
                let ncon: usize = datas.iter().map(|d| d.contacts().len()).sum();
                println!(
                    "{name} round {round} {collider}: {:.0} steps/s, arena high water {} KB, contacts now {}",
                    (steps * datas.len()) as f64 / dt,
                    high / 1024,
                    ncon
                );
            }
        }
    }
    let _ = (enable_timers, Stage::Collision);
}
