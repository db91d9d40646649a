use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{GroundHeight, TerrainError};

/// What a scan value means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ScanMode {
    /// `base_z - h`, m: how far below the base the terrain is.
    Relative,
    /// legged_gym's observation: `clip(base_z - offset - h, -clip, clip) * scale`.
    LeggedGym,
}

/// The policy's terrain scan: a grid of points around the base, in the base's yaw frame
/// (x forward, y left), 17 x 11 = 187 points at 0.1 m by default (the paper's i_e).
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
#[serde(deny_unknown_fields, default)]
pub struct ScanConfig {
    /// First and last x of the points, m (legged_gym: -0.8, 0.8).
    pub x_range: [f64; 2],
    /// First and last y of the points, m (legged_gym: -0.5, 0.5).
    pub y_range: [f64; 2],
    /// Spacing of the points in x and y, m.
    pub spacing: f64,
    /// `relative` (m below the base) or `legged_gym` (offset, clipped, scaled).
    pub mode: ScanMode,
    /// legged_gym mode: subtracted from base_z - h, m (legged_gym: 0.5).
    pub offset: f64,
    /// legged_gym mode: clip bound before scaling, m (legged_gym: 1).
    pub clip: f64,
    /// legged_gym mode: scale after clipping (legged_gym: 5).
    pub scale: f64,
}

impl Default for ScanConfig {
    fn default() -> Self {
        ScanConfig {
            x_range: [-0.8, 0.8],
            y_range: [-0.5, 0.5],
            spacing: 0.1,
            mode: ScanMode::Relative,
            offset: 0.5,
            clip: 1.0,
            scale: 5.0,
        }
    }
}

impl ScanConfig {
    /// Checks the keys; errors name them.
    pub fn validate(&self, path: &Path) -> Result<(), TerrainError> {
        let bad = |key: &str, reason: String| TerrainError::Invalid {
            path: path.to_path_buf(),
            key: format!("scan.{key}"),
            reason,
        };
        if !(self.spacing.is_finite() && self.spacing > 0.0) {
            return Err(bad(
                "spacing",
                format!("{} m must be positive", self.spacing),
            ));
        }
        for (key, r) in [("x_range", self.x_range), ("y_range", self.y_range)] {
            if !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1] && r[1] - r[0] <= 20.0) {
                return Err(bad(
                    key,
                    format!("[{}, {}] must be ordered, at most 20 m", r[0], r[1]),
                ));
            }
            let n = (r[1] - r[0]) / self.spacing;
            if (n - n.round()).abs() > 1e-6 || n.round() > 1000.0 {
                return Err(bad(
                    key,
                    format!(
                        "the range is not a whole number (<= 1000) of spacing {}",
                        self.spacing
                    ),
                ));
            }
        }
        if !(self.clip.is_finite() && self.clip > 0.0) {
            return Err(bad("clip", format!("{} must be positive", self.clip)));
        }
        if !(self.scale.is_finite() && self.offset.is_finite()) {
            return Err(bad("scale", "scale and offset must be finite".into()));
        }
        Ok(())
    }
}

/// The scan's points, precomputed. [`HeightScan::scan`] allocates nothing.
#[derive(Debug, Clone)]
pub struct HeightScan {
    config: ScanConfig,
    /// (x, y) in the yaw frame, x-major: point i*ny + j is (x_i, y_j) (legged_gym's order).
    points: Vec<[f64; 2]>,
}

impl HeightScan {
    pub fn new(config: &ScanConfig) -> HeightScan {
        let count = |r: [f64; 2]| ((r[1] - r[0]) / config.spacing).round() as usize + 1;
        let (nx, ny) = (count(config.x_range), count(config.y_range));
        let mut points = Vec::with_capacity(nx * ny);
        for i in 0..nx {
            for j in 0..ny {
                points.push([
                    config.x_range[0] + i as f64 * config.spacing,
                    config.y_range[0] + j as f64 * config.spacing,
                ]);
            }
        }
        HeightScan {
            config: config.clone(),
            points,
        }
    }

    /// Number of values a scan writes (187 by default).
    pub fn len(&self) -> usize {
        self.points.len()
    }
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
    /// The points in the yaw frame, x-major.
    pub fn points(&self) -> &[[f64; 2]] {
        &self.points
    }

    /// Scans around a base at world `base` = (x, y, z) with heading `yaw` (rad) into `out`
    /// (length [`HeightScan::len`]), in the order of [`HeightScan::points`].
    pub fn scan(&self, ground: &dyn GroundHeight, base: [f64; 3], yaw: f64, out: &mut [f32]) {
        assert_eq!(out.len(), self.points.len(), "scan output length");
        let (s, c) = yaw.sin_cos();
        let cfg = &self.config;
        for (o, p) in out.iter_mut().zip(&self.points) {
            let x = base[0] + c * p[0] - s * p[1];
            let y = base[1] + s * p[0] + c * p[1];
            let rel = base[2] - ground.height(x, y);
            *o = match cfg.mode {
                ScanMode::Relative => rel,
                ScanMode::LeggedGym => (rel - cfg.offset).clamp(-cfg.clip, cfg.clip) * cfg.scale,
            } as f32;
        }
    }
}
