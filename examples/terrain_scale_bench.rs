//! How the heightfield's horizontal scale affects MuJoCo's stepping cost: a 0.2 m box (the
//! wrapper tests' scene) resting on a stairs-down platform and overhanging a 0.20 m riser, at
//! 0.1, 0.05 and 0.025 m cells. `cargo run --example terrain_scale_bench` (indicative only:
//! one env, one thread, on whatever else the machine runs).

use std::path::Path;
use std::time::Instant;

use gaitforge::mj::Data;
use gaitforge::terrain::{HeightGrid, TerrainConfig, TerrainType, terrain_model};

fn main() {
    let xml = std::fs::read_to_string("tests/assets/box_on_plane.xml").unwrap();
    for scale in ["0.1", "0.05", "0.025"] {
        let cfg = TerrainConfig::from_path_with(
            Path::new("terrains/curriculum.toml"),
            &[
                format!("horizontal_scale={scale}"),
                "step_width=0.3".into(),
                "levels=2".into(),
            ],
        )
        .unwrap();
        let g = HeightGrid::generate(&cfg, 0).unwrap();
        let (model, _) = terrain_model(&xml, &g, Path::new("bench")).unwrap();
        let col = (0..g.columns())
            .find(|&c| g.spec().column_types[c] == TerrainType::StairsDown)
            .unwrap();
        let t = *g.tile(1, col);
        for (what, x, z) in [
            ("platform", t.origin[0], t.origin[2]),
            ("riser edge", t.corner[0] + 0.3 * 4.0 + 0.05, 4.0 * 0.2),
        ] {
            let mut d = Data::new(&model);
            d.qpos_mut()[0] = x;
            d.qpos_mut()[1] = t.origin[1];
            d.qpos_mut()[2] = z + 0.1;
            for _ in 0..500 {
                d.step(&model).unwrap();
            }
            let n = 20000;
            let s = Instant::now();
            for _ in 0..n {
                d.step(&model).unwrap();
            }
            let dt = s.elapsed().as_secs_f64();
            println!(
                "scale {scale}: box on {what}: {:.0} steps/s, {} contacts, z {:.3}",
                n as f64 / dt,
                d.contacts().len(),
                d.qpos()[2]
            );
        }
    }
}
