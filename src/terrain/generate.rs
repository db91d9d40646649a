//! Tile generators. Each writes one square tile of `N = tile_cells` samples per side into
//! `out[m * N + k]` (k along +x, m along +y, sample (k, m) at tile coordinates (k h, m h)).
//!
//! The tile's height function is defined on [0, L]^2 and is 0 on its boundary for every type
//! except noise and blocks; the sample at u = L belongs to the next tile (its u = 0), so the
//! cell joining two tiles interpolates between two zeros and the grid stays continuous.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;

use super::{GridSpec, TerrainType};

/// Distance in cells from sample `k` to the nearer tile edge (0 at k = 0, 1 at k = N - 1).
#[inline]
fn edge_distance(k: usize, n: usize) -> usize {
    k.min(n - k)
}

/// Fills one tile of type `kind` at `level`. `rng` is the tile's own stream.
pub(crate) fn fill_tile(
    spec: &GridSpec,
    kind: TerrainType,
    level: usize,
    rng: &mut ChaCha8Rng,
    out: &mut [f32],
) {
    let n = spec.tile_cells;
    assert_eq!(out.len(), n * n, "tile buffer must hold N x N samples");
    let value = spec.level_value(kind, level);
    match kind {
        TerrainType::Flat => out.fill(0.0),
        TerrainType::Slope => {
            let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            pyramid_slope(spec, sign * value.to_radians().tan(), out);
        }
        TerrainType::RoughSlope => {
            let sign = if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            pyramid_slope(spec, sign * value.to_radians().tan(), out);
            add_noise(spec, rng, out);
        }
        TerrainType::StairsUp => pyramid_stairs(spec, -value, out),
        TerrainType::StairsDown => pyramid_stairs(spec, value, out),
        TerrainType::StairsStraight => straight_stairs(spec, value, out),
        TerrainType::Waves => waves(spec, value, out),
        TerrainType::Discrete => discrete(spec, value, rng, out),
    }
}

/// Flat run from the tile edge to the platform edge, in cells.
fn ramp_cells(spec: &GridSpec) -> usize {
    (spec.tile_cells - spec.platform_cells) / 2
}

/// `h = grade * min(d, d_platform) * h_cell` with d the distance to the nearest tile edge:
/// four planar faces of constant grade around a flat square platform (grade > 0: platform on
/// top).
fn pyramid_slope(spec: &GridSpec, grade: f64, out: &mut [f32]) {
    let n = spec.tile_cells;
    let top = ramp_cells(spec);
    let h = spec.horizontal_scale;
    for m in 0..n {
        for k in 0..n {
            let d = edge_distance(k, n).min(edge_distance(m, n)).min(top);
            out[m * n + k] = (grade * d as f64 * h) as f32;
        }
    }
}

/// Uniform noise in [-a, a] on a grid of `noise_step_cells`, bilinearly interpolated, added.
fn add_noise(spec: &GridSpec, rng: &mut ChaCha8Rng, out: &mut [f32]) {
    let n = spec.tile_cells;
    let s = spec.noise_step_cells;
    let a = spec.rough_noise;
    let nc = n / s + 1;
    let coarse: Vec<f64> = (0..nc * nc)
        .map(|_| {
            if a > 0.0 {
                rng.random_range(-a..=a)
            } else {
                0.0
            }
        })
        .collect();
    for m in 0..n {
        let (mi, fm) = (m / s, (m % s) as f64 / s as f64);
        for k in 0..n {
            let (ki, fk) = (k / s, (k % s) as f64 / s as f64);
            let c00 = coarse[mi * nc + ki];
            let c10 = coarse[mi * nc + ki + 1];
            let c01 = coarse[(mi + 1) * nc + ki];
            let c11 = coarse[(mi + 1) * nc + ki + 1];
            let v = (c00 * (1.0 - fk) + c10 * fk) * (1.0 - fm) + (c01 * (1.0 - fk) + c11 * fk) * fm;
            out[m * n + k] = (out[m * n + k] as f64 + v) as f32;
        }
    }
}

/// Square rings of `step_cells` from the tile edge inward, ring i at height `i * step`; the
/// ring that would cut into the platform and everything inside it is the platform. `step > 0`:
/// platform on top (the robot descends leaving it); `step < 0`: a pit (it climbs).
fn pyramid_stairs(spec: &GridSpec, step: f64, out: &mut [f32]) {
    let n = spec.tile_cells;
    let w = spec.step_cells;
    let rings = ramp_cells(spec) / w;
    for m in 0..n {
        for k in 0..n {
            let d = edge_distance(k, n).min(edge_distance(m, n));
            let ring = (d / w).min(rings);
            out[m * n + k] = (ring as f64 * step) as f32;
        }
    }
}

/// Stairs along x only: a landing at height 0 in the middle, risers of `step` climbing toward
/// both x edges every `step_cells`, constant along y; the top tread of each flight is
/// `step_cells + landing_cells` wide.
fn straight_stairs(spec: &GridSpec, step: f64, out: &mut [f32]) {
    let n = spec.tile_cells;
    let w = spec.step_cells;
    let landing = spec.landing_cells;
    let rings = (ramp_cells(spec) - landing) / w;
    for k in 0..n {
        let ring = (edge_distance(k, n).saturating_sub(landing) / w).min(rings);
        let z = ((rings - ring) as f64 * step) as f32;
        for m in 0..n {
            out[m * n + k] = z;
        }
    }
}

/// `A sin(2 pi u / lambda) sin(2 pi v / lambda)`.
fn waves(spec: &GridSpec, amplitude: f64, out: &mut [f32]) {
    let n = spec.tile_cells;
    let h = spec.horizontal_scale;
    let kw = std::f64::consts::TAU / spec.wavelength;
    let sx: Vec<f64> = (0..n).map(|k| (kw * k as f64 * h).sin()).collect();
    for m in 0..n {
        for k in 0..n {
            out[m * n + k] = (amplitude * sx[m] * sx[k]) as f32;
        }
    }
}

/// legged_gym's discrete obstacles: blocks of random side in [min, max] cells at random
/// places, each set to one of {-h, -h/2, h/2, h} (later blocks overwrite), platform cleared.
fn discrete(spec: &GridSpec, height: f64, rng: &mut ChaCha8Rng, out: &mut [f32]) {
    let n = spec.tile_cells;
    out.fill(0.0);
    let levels = [-height, -height / 2.0, height / 2.0, height];
    let (lo, hi) = (
        spec.discrete_min_cells as u32,
        spec.discrete_max_cells as u32,
    );
    for _ in 0..spec.discrete_count {
        let wx = rng.random_range(lo..=hi) as usize;
        let wy = rng.random_range(lo..=hi) as usize;
        let x0 = rng.random_range(0..=(n - wx) as u32) as usize;
        let y0 = rng.random_range(0..=(n - wy) as u32) as usize;
        let z = levels[rng.random_range(0..4u32) as usize] as f32;
        for m in y0..y0 + wy {
            out[m * n + x0..m * n + x0 + wx].fill(z);
        }
    }
    let p0 = (n - spec.platform_cells) / 2;
    for m in p0..p0 + spec.platform_cells {
        out[m * n + p0..m * n + p0 + spec.platform_cells].fill(0.0);
    }
}
