use std::path::Path;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::generate::fill_tile;
use super::{GridSpec, TerrainConfig, TerrainError, TerrainType};

/// One tile: its cell in the grid, type and level property, and where robots spawn on it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tile {
    /// Difficulty level = tile row along +x.
    pub level: usize,
    /// Type column along +y.
    pub column: usize,
    pub kind: TerrainType,
    /// The level property: degrees for slopes, metres otherwise.
    pub value: f64,
    /// World (x, y) of the tile's low corner, m.
    pub corner: [f64; 2],
    /// Spawn origin: the tile centre and the terrain height there, m.
    pub origin: [f64; 3],
}

/// The whole terrain as a regular height grid, in MuJoCo's heightfield order: `heights[r * nx
/// + c]` is the height of the sample at world (x0 + c h, y0 + r h), row r along +y.
///
/// World x = y = 0 is the inner corner of the border (legged_gym's layout).
#[derive(Debug, Clone, PartialEq)]
pub struct HeightGrid {
    spec: GridSpec,
    seed: u64,
    nx: usize,
    ny: usize,
    heights: Vec<f32>,
    tiles: Vec<Tile>,
}

/// The 32-byte ChaCha seed of tile (level, column): independent streams per tile, so the
/// heights never depend on the order or the thread tiles are generated on.
pub fn tile_seed(seed: u64, level: usize, column: usize) -> [u8; 32] {
    let mut s = [0u8; 32];
    s[0..8].copy_from_slice(&seed.to_le_bytes());
    s[8..16].copy_from_slice(&(level as u64).to_le_bytes());
    s[16..24].copy_from_slice(&(column as u64).to_le_bytes());
    s[24..32].copy_from_slice(b"gf-tile\0");
    s
}

impl HeightGrid {
    /// Generates the grid of a validated preset with `seed`. Tiles are generated in parallel
    /// (rayon), each from its own ChaCha stream.
    pub fn generate(config: &TerrainConfig, seed: u64) -> Result<HeightGrid, TerrainError> {
        let spec = config.spec(Path::new("<terrain config>"))?;
        Ok(Self::from_spec(spec, seed))
    }

    /// Generates the grid of an already validated spec.
    pub fn from_spec(spec: GridSpec, seed: u64) -> HeightGrid {
        let (nx, ny) = (spec.nx(), spec.ny());
        let n = spec.tile_cells;
        let b = spec.border_cells;
        let mut heights = vec![0.0f32; nx * ny];
        // Each column of tiles (one type) is a contiguous band of N grid rows.
        heights[b * nx..(b + spec.column_types.len() * n) * nx]
            .par_chunks_mut(n * nx)
            .enumerate()
            .for_each(|(column, band)| {
                let kind = spec.column_types[column];
                let mut tile = vec![0.0f32; n * n];
                for level in 0..spec.levels {
                    let mut rng = ChaCha8Rng::from_seed(tile_seed(seed, level, column));
                    fill_tile(&spec, kind, level, &mut rng, &mut tile);
                    let c0 = b + level * n;
                    for m in 0..n {
                        band[m * nx + c0..m * nx + c0 + n].copy_from_slice(&tile[m * n..m * n + n]);
                    }
                }
            });
        let h = spec.horizontal_scale;
        let mut tiles = Vec::with_capacity(spec.levels * spec.column_types.len());
        for (column, &kind) in spec.column_types.iter().enumerate() {
            for level in 0..spec.levels {
                let corner = [(level * n) as f64 * h, (column * n) as f64 * h];
                let (cc, cr) = (b + level * n + n / 2, b + column * n + n / 2);
                tiles.push(Tile {
                    level,
                    column,
                    kind,
                    value: spec.level_value(kind, level),
                    corner,
                    origin: [
                        corner[0] + (n / 2) as f64 * h,
                        corner[1] + (n / 2) as f64 * h,
                        heights[cr * nx + cc] as f64,
                    ],
                });
            }
        }
        HeightGrid {
            spec,
            seed,
            nx,
            ny,
            heights,
            tiles,
        }
    }

    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }
    pub fn seed(&self) -> u64 {
        self.seed
    }
    /// Samples along x (MuJoCo `ncol`).
    pub fn nx(&self) -> usize {
        self.nx
    }
    /// Samples along y (MuJoCo `nrow`).
    pub fn ny(&self) -> usize {
        self.ny
    }
    /// Sample spacing, m.
    pub fn scale(&self) -> f64 {
        self.spec.horizontal_scale
    }
    /// World (x, y) of sample (row 0, column 0).
    pub fn origin(&self) -> [f64; 2] {
        let b = -(self.spec.border_cells as f64) * self.scale();
        [b, b]
    }
    /// World (x, y) of the far corner sample (row ny-1, column nx-1).
    pub fn far_corner(&self) -> [f64; 2] {
        let o = self.origin();
        [
            o[0] + (self.nx - 1) as f64 * self.scale(),
            o[1] + (self.ny - 1) as f64 * self.scale(),
        ]
    }
    /// All heights, row-major (row = y), m.
    pub fn heights(&self) -> &[f32] {
        &self.heights
    }
    /// Height of sample (row r along y, column c along x), m.
    #[inline]
    pub fn at(&self, r: usize, c: usize) -> f32 {
        self.heights[r * self.nx + c]
    }
    /// Lowest and highest sample, m.
    pub fn range(&self) -> (f32, f32) {
        self.heights
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &z| {
                (lo.min(z), hi.max(z))
            })
    }
    /// Difficulty levels (tile rows along +x).
    pub fn levels(&self) -> usize {
        self.spec.levels
    }
    /// Type columns along +y.
    pub fn columns(&self) -> usize {
        self.spec.column_types.len()
    }
    /// Tile at (level, column).
    pub fn tile(&self, level: usize, column: usize) -> &Tile {
        assert!(level < self.levels() && column < self.columns());
        &self.tiles[column * self.levels() + level]
    }
    /// All tiles, column by column.
    pub fn tiles(&self) -> &[Tile] {
        &self.tiles
    }
    /// The samples of one tile as an N x N row-major copy (row = y), for measurements.
    pub fn tile_samples(&self, level: usize, column: usize) -> Vec<f32> {
        let n = self.spec.tile_cells;
        let b = self.spec.border_cells;
        let (c0, r0) = (b + level * n, b + column * n);
        let mut out = Vec::with_capacity(n * n);
        for m in 0..n {
            let row = (r0 + m) * self.nx;
            out.extend_from_slice(&self.heights[row + c0..row + c0 + n]);
        }
        out
    }
    /// Bytes the heights take.
    pub fn bytes(&self) -> usize {
        self.heights.len() * std::mem::size_of::<f32>()
    }
    /// FNV-1a 64 over the heights' bit patterns: equal iff the grids are bit-identical (up to
    /// hash collisions).
    pub fn checksum(&self) -> u64 {
        let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
        for z in &self.heights {
            for byte in z.to_bits().to_le_bytes() {
                hash ^= byte as u64;
                hash = hash.wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        hash
    }
}
