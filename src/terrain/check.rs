//! Checks of the grid against MuJoCo's own ray casts: used by the tests and by
//! `gaitforge terrain --check-mujoco`.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{HeightGrid, TerrainError, TerrainHandle, TerrainType};
use crate::mj::{Data, Model};

/// A scene with nothing but a floor plane: enough to check the terrain alone.
pub const FLOOR_ONLY_MJCF: &str = r#"<mujoco model="terrain_only">
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.1"/>
  </worldbody>
</mujoco>
"#;

/// Result of [`ray_check`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayCheck {
    /// Rays cast per method.
    pub rays: usize,
    /// Largest |h(x, y) - MuJoCo's hit height| over `mj_rayHfield`, m.
    pub max_diff_hfield: f64,
    /// The same over `mj_ray` (all geoms; rays that hit another geom are skipped).
    pub max_diff_ray: f64,
    /// Rays of `mj_ray` that hit another geom or nothing.
    pub skipped: usize,
}

/// Casts `rays` vertical rays at uniformly random (x, y) over the grid (seeded) with both
/// `mj_rayHfield` and `mj_ray`, and compares the hit heights with [`HeightGrid::height`].
pub fn ray_check(
    model: &Model,
    handle: TerrainHandle,
    grid: &HeightGrid,
    rays: usize,
    seed: u64,
) -> Result<RayCheck, TerrainError> {
    let mut data = Data::new(model);
    data.forward(model)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (o, f) = (grid.origin(), grid.far_corner());
    let z0 = grid.range().1 as f64 + 1.0;
    let mut out = RayCheck {
        rays,
        max_diff_hfield: 0.0,
        max_diff_ray: 0.0,
        skipped: 0,
    };
    for _ in 0..rays {
        let x = rng.random_range(o[0]..f[0]);
        let y = rng.random_range(o[1]..f[1]);
        let want = grid.height(x, y);
        let pnt = [x, y, z0];
        let vec = [0.0, 0.0, -1.0];
        match data.ray_hfield(model, handle.geom, pnt, vec) {
            Some(d) => out.max_diff_hfield = out.max_diff_hfield.max((z0 - d - want).abs()),
            None => out.max_diff_hfield = f64::INFINITY,
        }
        match data.ray(model, pnt, vec, None, true, None) {
            Some((d, g)) if g == handle.geom => {
                out.max_diff_ray = out.max_diff_ray.max((z0 - d - want).abs())
            }
            _ => out.skipped += 1,
        }
    }
    Ok(out)
}

/// A stair riser as MuJoCo's triangulated surface renders it (from [`riser_profile`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Riser {
    pub kind: TerrainType,
    pub level: usize,
    /// The level's riser height, m.
    pub step: f64,
    /// Height change across the edge measured by rays, m.
    pub measured_step: f64,
    /// Horizontal run over which the surface climbs the riser (10% to 90%, scaled to 100%), m.
    pub run: f64,
    /// atan(measured_step / run), degrees (90 = vertical).
    pub steepness_deg: f64,
    /// Steepest slope between neighbouring rays, degrees.
    pub max_slope_deg: f64,
}

/// Measures the first riser of the tile (level, column) (a stairs type) by vertical
/// `mj_rayHfield` casts every `resolution` m across the edge, along the tile's centre line.
/// `None` for another type, or where a ray misses the heightfield.
pub fn riser_profile(
    model: &Model,
    handle: TerrainHandle,
    grid: &HeightGrid,
    level: usize,
    column: usize,
    resolution: f64,
) -> Result<Option<Riser>, TerrainError> {
    let tile = *grid.tile(level, column);
    let h = grid.scale();
    let w = grid.spec().step_cells as f64 * h;
    let (x_edge, y) = match tile.kind {
        // Pyramid stairs: the first riser is one tread in from the tile's -x edge; straight
        // stairs add their top landing.
        TerrainType::StairsUp | TerrainType::StairsDown => {
            (tile.corner[0] + w, tile.origin[1] + 0.37 * h)
        }
        TerrainType::StairsStraight => (
            tile.corner[0] + w + grid.spec().landing_cells as f64 * h,
            tile.origin[1] + 0.37 * h,
        ),
        _ => return Ok(None),
    };
    let mut data = Data::new(model);
    data.forward(model)?;
    let z0 = grid.range().1 as f64 + 1.0;
    let (x_start, x_end) = (x_edge - 2.0 * h, x_edge + h);
    let count = ((x_end - x_start) / resolution).round() as usize;
    let mut prof = Vec::with_capacity(count + 1);
    for i in 0..=count {
        let x = x_start + i as f64 * resolution;
        let Some(d) = data.ray_hfield(model, handle.geom, [x, y, z0], [0.0, 0.0, -1.0]) else {
            return Ok(None);
        };
        prof.push((x, z0 - d));
    }
    let (z_lo, z_hi) = (prof[0].1, prof[prof.len() - 1].1);
    let dz = z_hi - z_lo;
    let cross = |frac: f64| {
        let target = z_lo + frac * dz;
        prof.windows(2).find_map(|p| {
            let ((x0, a), (x1, b)) = (p[0], p[1]);
            ((a - target) * (b - target) <= 0.0 && a != b)
                .then(|| x0 + (target - a) / (b - a) * (x1 - x0))
        })
    };
    let (Some(x_hi), Some(x_lo)) = (cross(0.9), cross(0.1)) else {
        return Ok(None);
    };
    let run = (x_hi - x_lo).abs() / 0.8;
    let max_slope = prof
        .windows(2)
        .map(|p| {
            ((p[1].1 - p[0].1).abs() / (p[1].0 - p[0].0))
                .atan()
                .to_degrees()
        })
        .fold(0.0, f64::max);
    Ok(Some(Riser {
        kind: tile.kind,
        level,
        step: tile.value,
        measured_step: dz.abs(),
        run,
        steepness_deg: (dz.abs() / run).atan().to_degrees(),
        max_slope_deg: max_slope,
    }))
}
