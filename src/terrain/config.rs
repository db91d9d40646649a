use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{CurriculumConfig, ScanConfig, TerrainError, TerrainType};
use crate::config::check;

/// A terrain preset (`terrains/*.toml`): the tile grid, the generators' parameters, the
/// curriculum and the height scan. Every key has a default (the paper's curriculum at 0.05 m);
/// `terrains/curriculum.toml` documents them all.
///
/// Layout (legged_gym's): tile rows along +x are the difficulty levels (level 0 at the smallest
/// x), tile columns along +y are the terrain types, a flat border surrounds the grid. World
/// x = y = 0 is the grid's corner inside the border; the border extends to negative coordinates.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct TerrainConfig {
    /// Seed of the generators' random numbers (noise, blocks, slope signs); the CLI's `--seed`
    /// overrides it.
    pub seed: u64,
    /// Difficulty levels = tile rows along +x. Level 0 gets the range's minimum, the last level
    /// its maximum, linearly in between. 1 to 100.
    pub levels: usize,
    /// Tile columns along +y, shared among the types by `proportions`; 1 to 100.
    pub columns: usize,
    /// Edge of the square tiles, m, in [1, 100]; an even number of `horizontal_scale` cells.
    pub tile_size: f64,
    /// Spacing of the height samples, m (MuJoCo's heightfield cell). A stair riser becomes a
    /// ramp one cell wide in MuJoCo's triangulation: 0.05 m makes a 0.20 m riser 76 degrees
    /// (0.025 m: 83), and a finer grid costs collision time and memory. In [0.005, 0.5]; the
    /// whole grid may hold at most [`MAX_SAMPLES`] samples.
    pub horizontal_scale: f64,
    /// Flat margin around the grid, m; a multiple of `horizontal_scale`.
    pub border: f64,
    /// Side of the flat square the robots spawn on, m (slopes, stairs, discrete steps).
    pub platform_size: f64,
    /// Tread width of every stair type, m; a multiple of `horizontal_scale` (legged_gym's 0.31 m
    /// at its 0.1 m scale is an effective 0.30 m).
    pub step_width: f64,
    /// Depth of MuJoCo's heightfield box below the lowest terrain point, m, in [0.01, 100].
    pub base_thickness: f64,
    /// Relative share of the columns per type; types left out get none.
    #[serde(default = "Proportions::paper")]
    pub proportions: Proportions,
    /// Smooth pyramid slope.
    pub slope: SlopeParams,
    /// Pyramid slope with noise.
    pub rough_slope: RoughSlopeParams,
    /// Pyramid stairs, platform at the bottom.
    pub stairs_up: StairParams,
    /// Pyramid stairs, platform on top.
    pub stairs_down: StairParams,
    /// Straight stairs climbing away from a landing in +-x.
    pub stairs_straight: StraightStairParams,
    /// Egg-crate waves.
    pub waves: WaveParams,
    /// Random blocks.
    pub discrete: DiscreteParams,
    /// Level promotion at reset.
    pub curriculum: CurriculumConfig,
    /// The policy's height scan around the base.
    pub scan: ScanConfig,
}

impl Default for TerrainConfig {
    fn default() -> Self {
        TerrainConfig {
            seed: 0,
            levels: 10,
            columns: 6,
            tile_size: 8.0,
            horizontal_scale: 0.05,
            border: 3.0,
            platform_size: 3.0,
            step_width: 0.30,
            base_thickness: 1.0,
            proportions: Proportions::paper(),
            slope: SlopeParams::default(),
            rough_slope: RoughSlopeParams::default(),
            stairs_up: StairParams::default(),
            stairs_down: StairParams::default(),
            stairs_straight: StraightStairParams::default(),
            waves: WaveParams::default(),
            discrete: DiscreteParams::default(),
            curriculum: CurriculumConfig::default(),
            scan: ScanConfig::default(),
        }
    }
}

/// Column shares per terrain type (any non-negative numbers; normalized). A key absent from a
/// `[proportions]` table is 0; without the table the paper's six types get one share each.
#[derive(Debug, Clone, Default, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct Proportions {
    /// Flat ground.
    pub flat: f64,
    /// Smooth slope.
    pub slope: f64,
    /// Rough slope.
    pub rough_slope: f64,
    /// Stairs up.
    pub stairs_up: f64,
    /// Stairs down.
    pub stairs_down: f64,
    /// Discrete steps.
    pub discrete: f64,
    /// Waves.
    pub waves: f64,
    /// Straight stairs (eval).
    pub stairs_straight: f64,
}

impl Proportions {
    /// The paper's six types, equal shares.
    pub fn paper() -> Proportions {
        Proportions {
            slope: 1.0,
            rough_slope: 1.0,
            stairs_up: 1.0,
            stairs_down: 1.0,
            discrete: 1.0,
            waves: 1.0,
            ..Proportions::default()
        }
    }

    /// The share of `kind`.
    pub fn of(&self, kind: TerrainType) -> f64 {
        match kind {
            TerrainType::Flat => self.flat,
            TerrainType::Slope => self.slope,
            TerrainType::RoughSlope => self.rough_slope,
            TerrainType::StairsUp => self.stairs_up,
            TerrainType::StairsDown => self.stairs_down,
            TerrainType::Discrete => self.discrete,
            TerrainType::Waves => self.waves,
            TerrainType::StairsStraight => self.stairs_straight,
        }
    }
}

/// Smooth slope: the level property is the inclination.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct SlopeParams {
    /// Inclination at level 0 and at the top level, degrees (paper: 0..25). Each tile's faces
    /// rise toward the platform or fall toward it, chosen at random per tile.
    pub angle_deg: [f64; 2],
}

impl Default for SlopeParams {
    fn default() -> Self {
        SlopeParams {
            angle_deg: [0.0, 25.0],
        }
    }
}

/// Rough slope: a smooth slope plus uniform noise on a coarse grid, bilinearly interpolated.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct RoughSlopeParams {
    /// Inclination at level 0 and at the top level, degrees (paper: 0..25).
    pub angle_deg: [f64; 2],
    /// Noise is uniform in [-noise, +noise], m (legged_gym: 0.05); at most 0.5.
    pub noise: f64,
    /// Spacing of the noise grid, m; a multiple of `horizontal_scale` (legged_gym: 0.2).
    pub noise_step: f64,
}

impl Default for RoughSlopeParams {
    fn default() -> Self {
        RoughSlopeParams {
            angle_deg: [0.0, 25.0],
            noise: 0.05,
            noise_step: 0.2,
        }
    }
}

/// Stairs: the level property is the riser height; the tread is the preset's `step_width`.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct StairParams {
    /// Riser height at level 0 and at the top level, m (paper: 0.05..0.20).
    pub height: [f64; 2],
}

impl Default for StairParams {
    fn default() -> Self {
        StairParams {
            height: [0.05, 0.20],
        }
    }
}

/// Straight stairs: the riser height per level, and how wide the top of each flight is.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct StraightStairParams {
    /// Riser height at level 0 and at the top level, m.
    pub height: [f64; 2],
    /// Flat ground at the top of each flight, between its last riser and the tile's x edge, m,
    /// besides the top tread itself (0: the flight's last tread is its top, the tile edge right
    /// behind it). Risers fill what is left between the central platform and this landing.
    pub landing: f64,
}

impl Default for StraightStairParams {
    fn default() -> Self {
        StraightStairParams {
            height: [0.05, 0.20],
            landing: 0.0,
        }
    }
}

/// Waves `A sin(2 pi u / wavelength) sin(2 pi v / wavelength)` in tile coordinates (u, v):
/// zero on the tile edges, peaks +-A, a saddle at the tile centre.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct WaveParams {
    /// Amplitude A (half the peak-to-peak height) at level 0 and at the top level, m
    /// (paper: 0.2..0.5).
    pub amplitude: [f64; 2],
    /// Wavelength, m. `tile_size` must hold a whole number of half waves and a quarter wave
    /// must be a multiple of `horizontal_scale`, so the samples hit the peaks.
    pub wavelength: f64,
}

impl Default for WaveParams {
    fn default() -> Self {
        WaveParams {
            amplitude: [0.2, 0.5],
            wavelength: 8.0,
        }
    }
}

/// Discrete steps (legged_gym's discrete obstacles): `count` axis-aligned blocks of random
/// size, each raised or lowered by one of {-h, -h/2, +h/2, +h}, then the platform is cleared.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct DiscreteParams {
    /// Block height h at level 0 and at the top level, m (paper: 0.05..0.15).
    pub height: [f64; 2],
    /// Blocks per tile, at most 1000.
    pub count: usize,
    /// Smallest block side, m.
    pub min_size: f64,
    /// Largest block side, m.
    pub max_size: f64,
}

impl Default for DiscreteParams {
    fn default() -> Self {
        DiscreteParams {
            height: [0.05, 0.15],
            count: 20,
            min_size: 1.0,
            max_size: 2.0,
        }
    }
}

/// The most height samples a grid may have (4 bytes each in the grid, again in MuJoCo).
pub const MAX_SAMPLES: usize = 25_000_000;

/// A validated preset in grid cells, ready for the generators.
#[derive(Debug, Clone, PartialEq)]
pub struct GridSpec {
    pub horizontal_scale: f64,
    pub levels: usize,
    /// The type of each column, +y order.
    pub column_types: Vec<TerrainType>,
    pub tile_cells: usize,
    pub border_cells: usize,
    pub platform_cells: usize,
    pub step_cells: usize,
    /// The straight stairs' top landing, cells (besides the top tread).
    pub landing_cells: usize,
    pub noise_step_cells: usize,
    pub rough_noise: f64,
    pub wavelength: f64,
    pub discrete_count: usize,
    pub discrete_min_cells: usize,
    pub discrete_max_cells: usize,
    pub base_thickness: f64,
    /// Level values per type and level (degrees for slopes, metres otherwise).
    level_ranges: [[f64; 2]; TerrainType::ALL.len()],
}

impl GridSpec {
    /// The level property of `kind` at `level` (degrees for slopes, metres otherwise).
    pub fn level_value(&self, kind: TerrainType, level: usize) -> f64 {
        let i = TerrainType::ALL.iter().position(|&k| k == kind).unwrap();
        let [lo, hi] = self.level_ranges[i];
        if self.levels <= 1 {
            return hi;
        }
        lo + (hi - lo) * level as f64 / (self.levels - 1) as f64
    }

    /// Samples along x (MuJoCo `ncol`).
    pub fn nx(&self) -> usize {
        self.levels * self.tile_cells + 2 * self.border_cells
    }
    /// Samples along y (MuJoCo `nrow`).
    pub fn ny(&self) -> usize {
        self.column_types.len() * self.tile_cells + 2 * self.border_cells
    }
    pub fn tile_size(&self) -> f64 {
        self.tile_cells as f64 * self.horizontal_scale
    }
}

impl TerrainConfig {
    /// Reads a preset; unknown keys and types are errors naming the key and line.
    pub fn from_path(path: &Path) -> Result<TerrainConfig, TerrainError> {
        Self::from_path_with(path, &[])
    }

    /// Reads a preset and applies `key=value` overrides (dotted keys, TOML values; a value
    /// that is not TOML is taken as a string), then validates.
    pub fn from_path_with(
        path: &Path,
        overrides: &[String],
    ) -> Result<TerrainConfig, TerrainError> {
        let text = std::fs::read_to_string(path).map_err(|source| TerrainError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::from_toml_str(&text, path, overrides)
    }

    /// Parses preset text; `path` names it in errors.
    pub fn from_toml_str(
        text: &str,
        path: &Path,
        overrides: &[String],
    ) -> Result<TerrainConfig, TerrainError> {
        let parse = |message: String| TerrainError::Parse {
            path: path.to_path_buf(),
            message,
        };
        let mut table: toml::Table = toml::from_str(text).map_err(|e| parse(e.to_string()))?;
        for item in overrides {
            crate::config::apply_override(&mut table, item).map_err(|e| parse(e.to_string()))?;
        }
        let config: TerrainConfig = toml::Value::Table(table)
            .try_into()
            .map_err(|e: toml::de::Error| parse(e.to_string()))?;
        config.spec(path)?;
        Ok(config)
    }

    /// Validates every key and converts lengths to cells. Errors name the key.
    pub fn spec(&self, path: &Path) -> Result<GridSpec, TerrainError> {
        let bad = |key: &str, reason: String| TerrainError::Invalid {
            path: path.to_path_buf(),
            key: key.to_string(),
            reason,
        };
        // The shared range checks, with this preset's path on their errors.
        let checked = |r: check::Checked| r.map_err(|e| bad(&e.key, e.reason));
        let h = self.horizontal_scale;
        checked(check::in_range("horizontal_scale", h, 0.005..=0.5))?;
        let cells = |key: &str, value: f64, min_cells: usize| -> Result<usize, TerrainError> {
            if !value.is_finite() || value < 0.0 {
                return Err(bad(key, format!("{value} m must be a non-negative length")));
            }
            let n = (value / h).round();
            if (n * h - value).abs() > 1e-6 * value.max(1.0) {
                return Err(bad(
                    key,
                    format!(
                        "{value} m is not a multiple of horizontal_scale {h} m (nearest: {} or {})",
                        (value / h).floor() * h,
                        (value / h).ceil() * h
                    ),
                ));
            }
            let n = n as usize;
            if n < min_cells {
                return Err(bad(
                    key,
                    format!("{value} m is under {min_cells} cells of {h} m"),
                ));
            }
            Ok(n)
        };
        checked(check::count("levels", self.levels, 1..=100))?;
        checked(check::count("columns", self.columns, 1..=100))?;
        checked(check::in_range("tile_size", self.tile_size, 1.0..=100.0))?;
        let tile_cells = cells("tile_size", self.tile_size, 8)?;
        if tile_cells % 2 != 0 {
            return Err(bad(
                "tile_size",
                "must be an even number of cells, so the tile has a centre sample".into(),
            ));
        }
        let border_cells = cells("border", self.border, 0)?;
        let platform_cells = cells("platform_size", self.platform_size, 0)?;
        if platform_cells >= tile_cells {
            return Err(bad(
                "platform_size",
                format!("{} m must be smaller than tile_size", self.platform_size),
            ));
        }
        let step_cells = cells("step_width", self.step_width, 1)?;
        if (tile_cells - platform_cells) / 2 < step_cells {
            return Err(bad(
                "step_width",
                format!(
                    "{} m leaves no room for one step between the platform and the tile edge",
                    self.step_width
                ),
            ));
        }
        let landing_cells = cells("stairs_straight.landing", self.stairs_straight.landing, 0)?;
        if (tile_cells - platform_cells) / 2 < landing_cells + step_cells {
            return Err(bad(
                "stairs_straight.landing",
                format!(
                    "{} m leaves no room for one step between the platform and the landing",
                    self.stairs_straight.landing
                ),
            ));
        }
        checked(check::in_range(
            "base_thickness",
            self.base_thickness,
            0.01..=100.0,
        ))?;

        // Columns by largest remainder over the normalized proportions.
        let mut total = 0.0;
        for kind in TerrainType::ALL {
            let p = self.proportions.of(kind);
            checked(check::non_negative(&format!("proportions.{kind}"), p))?;
            total += p;
        }
        if total <= 0.0 {
            return Err(bad("proportions", "all shares are zero".into()));
        }
        let quotas: Vec<f64> = TerrainType::ALL
            .iter()
            .map(|&k| self.proportions.of(k) / total * self.columns as f64)
            .collect();
        let mut counts: Vec<usize> = quotas.iter().map(|q| q.floor() as usize).collect();
        let mut left = self.columns - counts.iter().sum::<usize>();
        let mut order: Vec<usize> = (0..quotas.len()).collect();
        // Largest remainder first; ties go to the earlier type, so the split is reproducible.
        order.sort_by(|&a, &b| {
            let (ra, rb) = (quotas[a] - quotas[a].floor(), quotas[b] - quotas[b].floor());
            rb.total_cmp(&ra).then(a.cmp(&b))
        });
        for &i in &order {
            if left == 0 {
                break;
            }
            if quotas[i] > 0.0 {
                counts[i] += 1;
                left -= 1;
            }
        }
        for (i, kind) in TerrainType::ALL.into_iter().enumerate() {
            if quotas[i] > 0.0 && counts[i] == 0 {
                return Err(bad(
                    &format!("proportions.{kind}"),
                    format!(
                        "share {} gets no column out of {} (raise `columns`)",
                        self.proportions.of(kind),
                        self.columns
                    ),
                ));
            }
        }
        let column_types: Vec<TerrainType> = TerrainType::ALL
            .iter()
            .zip(&counts)
            .flat_map(|(&k, &n)| std::iter::repeat_n(k, n))
            .collect();

        let range = |key: &str, r: [f64; 2], lo: f64, hi: f64| -> Result<[f64; 2], TerrainError> {
            checked(check::pair_in(key, r, lo..=hi)).map(|()| r)
        };
        let slope = range("slope.angle_deg", self.slope.angle_deg, 0.0, 60.0)?;
        let rough = range(
            "rough_slope.angle_deg",
            self.rough_slope.angle_deg,
            0.0,
            60.0,
        )?;
        let up = range("stairs_up.height", self.stairs_up.height, 0.001, 1.0)?;
        let down = range("stairs_down.height", self.stairs_down.height, 0.001, 1.0)?;
        let straight = range(
            "stairs_straight.height",
            self.stairs_straight.height,
            0.001,
            1.0,
        )?;
        let waves = range("waves.amplitude", self.waves.amplitude, 0.0, 2.0)?;
        let discrete = range("discrete.height", self.discrete.height, 0.0, 1.0)?;
        checked(check::in_range(
            "rough_slope.noise",
            self.rough_slope.noise,
            0.0..=0.5,
        ))?;
        let noise_step_cells = cells("rough_slope.noise_step", self.rough_slope.noise_step, 1)?;
        if tile_cells % noise_step_cells != 0 {
            return Err(bad(
                "rough_slope.noise_step",
                "must divide tile_size".into(),
            ));
        }
        let wl = self.waves.wavelength;
        let half_waves = 2.0 * self.tile_size / wl;
        if !wl.is_finite() || wl <= 0.0 || (half_waves - half_waves.round()).abs() > 1e-6 {
            return Err(bad(
                "waves.wavelength",
                format!(
                    "{wl} m: tile_size {} m must hold a whole number of half waves",
                    self.tile_size
                ),
            ));
        }
        cells("waves.wavelength", wl / 4.0, 1).map_err(|_| {
            bad(
                "waves.wavelength",
                format!("a quarter of {wl} m must be a multiple of horizontal_scale {h} m"),
            )
        })?;
        let d = &self.discrete;
        checked(check::count("discrete.count", d.count, 0..=1000))?;
        let min_cells = (d.min_size / h).round();
        let max_cells = (d.max_size / h).round();
        if !(d.min_size.is_finite() && min_cells >= 1.0) {
            return Err(bad(
                "discrete.min_size",
                format!("{} m is under one cell", d.min_size),
            ));
        }
        if !(d.max_size >= d.min_size && d.max_size <= self.tile_size) {
            return Err(bad(
                "discrete.max_size",
                format!(
                    "{} m must lie in [min_size, tile_size] = [{}, {}]",
                    d.max_size, d.min_size, self.tile_size
                ),
            ));
        }
        self.curriculum.validate(path, self.levels)?;
        self.scan.validate(path)?;

        let mut level_ranges = [[0.0; 2]; TerrainType::ALL.len()];
        for (i, kind) in TerrainType::ALL.into_iter().enumerate() {
            level_ranges[i] = match kind {
                TerrainType::Flat => [0.0, 0.0],
                TerrainType::Slope => slope,
                TerrainType::RoughSlope => rough,
                TerrainType::StairsUp => up,
                TerrainType::StairsDown => down,
                TerrainType::StairsStraight => straight,
                TerrainType::Waves => waves,
                TerrainType::Discrete => discrete,
            };
        }
        let spec = GridSpec {
            horizontal_scale: h,
            levels: self.levels,
            column_types,
            tile_cells,
            border_cells,
            platform_cells,
            step_cells,
            landing_cells,
            noise_step_cells,
            rough_noise: self.rough_slope.noise,
            wavelength: wl,
            discrete_count: d.count,
            discrete_min_cells: min_cells as usize,
            discrete_max_cells: max_cells as usize,
            base_thickness: self.base_thickness,
            level_ranges,
        };
        let samples = spec.nx() * spec.ny();
        if samples > MAX_SAMPLES {
            return Err(bad(
                "horizontal_scale",
                format!(
                    "the grid would have {} x {} = {samples} samples ({} MB of f32), over the \
                     {MAX_SAMPLES} allowed: coarsen the scale or shrink the grid",
                    spec.nx(),
                    spec.ny(),
                    samples * 4 / 1_000_000
                ),
            ));
        }
        Ok(spec)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<TerrainConfig, TerrainError> {
        TerrainConfig::from_toml_str(text, Path::new("t.toml"), &[])
    }

    #[test]
    fn defaults_are_valid_and_paper_sized() {
        let c = TerrainConfig::default();
        let s = c.spec(Path::new("default")).unwrap();
        assert_eq!(s.column_types.len(), 6);
        assert_eq!(s.tile_cells, 160, "8 m tiles of 0.05 m cells");
        assert!((s.level_value(TerrainType::StairsUp, 9) - 0.20).abs() < 1e-12);
        assert!((s.level_value(TerrainType::Slope, 0)).abs() < 1e-12);
        // (10 x 8 + 2 x 3) / 0.05 = 1720 by (6 x 8 + 2 x 3) / 0.05 = 1080 samples: 7.4 MB of f32.
        assert_eq!((s.nx(), s.ny()), (1720, 1080));
    }

    #[test]
    fn unknown_key_and_type_name_the_key() {
        let e = parse("tile_sise = 8.0").unwrap_err().to_string();
        assert!(e.contains("t.toml") && e.contains("tile_sise"), "{e}");
        let e = parse("[proportions]\nlava = 1.0").unwrap_err().to_string();
        assert!(e.contains("lava"), "{e}");
        let e = parse("[waves]\namplitude = [0.2, 0.5]\nperiod = 3")
            .unwrap_err()
            .to_string();
        assert!(e.contains("period"), "{e}");
    }

    #[test]
    fn out_of_range_values_name_the_key() {
        let cases = [
            ("step_width = 0.31", "step_width"),
            ("[slope]\nangle_deg = [0.0, 75.0]", "slope.angle_deg"),
            ("[stairs_up]\nheight = [0.2, 0.1]", "stairs_up.height"),
            ("levels = 0", "levels"),
            ("platform_size = 9.0", "platform_size"),
            ("[proportions]\nwaves = -1.0", "proportions.waves"),
            (
                "columns = 1\n[proportions]\nslope = 1.0\nwaves = 0.1",
                "proportions.waves",
            ),
            ("[waves]\nwavelength = 3.0", "waves.wavelength"),
            ("horizontal_scale = 0.005", "horizontal_scale"),
            ("[curriculum]\ntracking_up = 1.5", "curriculum.tracking_up"),
            ("[scan]\nspacing = 0.0", "scan.spacing"),
            ("columns = 0", "columns"),
            ("tile_size = nan", "tile_size"),
            ("base_thickness = inf", "base_thickness"),
            ("[rough_slope]\nnoise = nan", "rough_slope.noise"),
            ("[discrete]\ncount = 1001", "discrete.count"),
            ("[waves]\namplitude = [nan, 0.5]", "waves.amplitude"),
        ];
        for (text, key) in cases {
            let e = parse(text).unwrap_err().to_string();
            assert!(e.contains(&format!("`{key}`")), "{text:?} -> {e}");
        }
    }

    #[test]
    fn proportions_split_columns() {
        let c = parse("columns = 4\n[proportions]\nslope = 3.0\nflat = 1.0").unwrap();
        let s = c.spec(Path::new("t")).unwrap();
        assert_eq!(
            s.column_types,
            vec![
                TerrainType::Flat,
                TerrainType::Slope,
                TerrainType::Slope,
                TerrainType::Slope
            ]
        );
    }

    #[test]
    fn overrides_merge_over_the_file() {
        let c = TerrainConfig::from_toml_str(
            "levels = 10",
            Path::new("t"),
            &["levels=3".into(), "stairs_up.height=[0.1, 0.2]".into()],
        )
        .unwrap();
        assert_eq!(c.levels, 3);
        assert_eq!(c.stairs_up.height, [0.1, 0.2]);
    }
}
