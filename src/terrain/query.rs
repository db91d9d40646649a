//! Exact height queries on MuJoCo's triangulated heightfield.
//!
//! MuJoCo 3.17 splits grid cell (r, c) (x from column c to c+1, y from row r to r+1) along
//! the diagonal from sample (r, c) to sample (r+1, c+1), i.e. the line u = v in the cell's
//! fractional coordinates (u along x, v along y). Triangle A (u >= v) has the corners (r, c),
//! (r, c+1), (r+1, c+1); triangle B (u < v) has (r, c), (r+1, c), (r+1, c+1). Found by ray casts
//! on a random heightfield (tests/terrain.rs `triangulation_rule_matches_mujoco`): the other
//! diagonal disagrees with `mj_rayHfield` by centimetres, this one by float rounding.

use super::HeightGrid;

/// Height of the triangulated surface over one cell with corner heights z[row][col]
/// (z00 at (u, v) = (0, 0), z10 at (1, 0), z01 at (0, 1), z11 at (1, 1)).
#[inline]
pub fn cell_height(z00: f64, z10: f64, z01: f64, z11: f64, u: f64, v: f64) -> f64 {
    if u >= v {
        z00 + (z10 - z00) * u + (z11 - z10) * v
    } else {
        z00 + (z01 - z00) * v + (z11 - z01) * u
    }
}

impl HeightGrid {
    /// Terrain height at world (x, y), m, interpolated exactly as MuJoCo's triangulated
    /// heightfield. Outside the grid the nearest edge sample's height is returned (MuJoCo has
    /// no surface there).
    #[inline]
    pub fn height(&self, x: f64, y: f64) -> f64 {
        let [ox, oy] = self.origin();
        let inv = 1.0 / self.scale();
        let (nx, ny) = (self.nx(), self.ny());
        let fx = ((x - ox) * inv).clamp(0.0, (nx - 1) as f64);
        let fy = ((y - oy) * inv).clamp(0.0, (ny - 1) as f64);
        let c = (fx as usize).min(nx - 2);
        let r = (fy as usize).min(ny - 2);
        let (u, v) = (fx - c as f64, fy - r as f64);
        cell_height(
            self.at(r, c) as f64,
            self.at(r, c + 1) as f64,
            self.at(r + 1, c) as f64,
            self.at(r + 1, c + 1) as f64,
            u,
            v,
        )
    }
}
