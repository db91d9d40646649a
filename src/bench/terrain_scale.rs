//! `gaitforge bench terrain-scale`: how the heightfield's cell size changes MuJoCo's step
//! cost. A 0.2 m, 2 kg box rests on the platform of a stairs-down tile, then overhangs one of
//! its risers, on the preset regenerated at each horizontal scale (one instance, one thread).

use std::path::Path;
use std::time::Instant;

use anyhow::Context;
use serde_json::{Value, json};

use crate::mj::Data;
use crate::terrain::{HeightGrid, TerrainConfig, TerrainType, terrain_model};

/// The box scene: a 0.2 m cube of 2 kg on a floor plane that the terrain replaces.
const BOX_MJCF: &str = r#"<mujoco model="box_on_terrain">
  <option timestep="0.002" gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="box" pos="0 0 0.1">
      <freejoint name="root"/>
      <geom name="box_geom" type="box" size="0.1 0.1 0.1" mass="2"/>
    </body>
  </worldbody>
</mujoco>
"#;

/// Half the box's edge, m.
const HALF: f64 = 0.1;
/// Steps the box settles before the timing.
const SETTLE_STEPS: usize = 500;

/// Options of `gaitforge bench terrain-scale`.
#[derive(Debug, Clone)]
pub struct TerrainScaleOptions {
    /// Horizontal scales (cell sizes) to compare, m.
    pub scales: Vec<f64>,
    /// Timed physics steps per case.
    pub steps: usize,
    /// `key=value` overrides of the preset, applied before each scale.
    pub overrides: Vec<String>,
}

/// Steps the box on each scale and place, printing one line per case on stderr; the JSON
/// record lists steps/s, contacts and the box's final height per case.
pub fn terrain_scale_bench(preset: &Path, opts: &TerrainScaleOptions) -> anyhow::Result<Value> {
    let mut cases = Vec::new();
    for &scale in &opts.scales {
        let mut overrides = opts.overrides.clone();
        overrides.push(format!("horizontal_scale={scale}"));
        let cfg = TerrainConfig::from_path_with(preset, &overrides)?;
        let grid = HeightGrid::generate(&cfg, cfg.seed)?;
        let (model, _) = terrain_model(BOX_MJCF, &grid, preset)?;
        let column = grid
            .spec()
            .column_types
            .iter()
            .position(|&k| k == TerrainType::StairsDown)
            .with_context(|| format!("{}: no stairs-down column", preset.display()))?;
        let tile = *grid.tile(grid.levels() - 1, column);
        let tread = grid.spec().step_cells as f64 * grid.scale();
        // Half a box past the fourth riser from the tile's edge: the box hangs over it.
        let edge_x = tile.corner[0] + 4.0 * tread + 0.5 * HALF;
        let y = tile.origin[1];
        for (place, x) in [("platform", tile.origin[0]), ("riser edge", edge_x)] {
            let ground = [x - HALF, x, x + HALF]
                .map(|xs| grid.height(xs, y))
                .into_iter()
                .fold(f64::NEG_INFINITY, f64::max);
            let mut d = Data::new(&model);
            d.qpos_mut()[..3].copy_from_slice(&[x, y, ground + HALF + 0.001]);
            for _ in 0..SETTLE_STEPS {
                d.step(&model)?;
            }
            let t = Instant::now();
            for _ in 0..opts.steps {
                d.step(&model)?;
            }
            let seconds = t.elapsed().as_secs_f64();
            let case = json!({
                "horizontal_scale": scale,
                "place": place,
                "steps_per_s": opts.steps as f64 / seconds,
                "contacts": d.contacts().len(),
                "box_z": d.qpos()[2],
                "ground_z": ground,
            });
            eprintln!(
                "scale {scale} m: box on {place}: {:.0} steps/s, {} contacts, z {:.3} m",
                case["steps_per_s"].as_f64().unwrap_or(0.0),
                d.contacts().len(),
                d.qpos()[2]
            );
            cases.push(case);
        }
    }
    Ok(json!({
        "bench": "terrain_scale",
        "preset": preset.display().to_string(),
        "steps": opts.steps,
        "cases": cases,
    }))
}
