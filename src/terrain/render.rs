//! A shaded height map of the grid as a PNG, with type and level labels, for people.

use std::path::Path;

use super::{HeightGrid, TerrainError, TerrainType};
use crate::plot::{Canvas, PlotError, text_height, text_width};

/// PNG options.
#[derive(Debug, Clone)]
pub struct PngOptions {
    /// Ground size of one pixel, m (rounded to a whole number of grid cells).
    pub metres_per_pixel: f64,
    /// Title line at the top.
    pub title: String,
}

/// Elevation colours, low to high.
fn colour(t: f64) -> [f64; 3] {
    const STOPS: [(f64, [f64; 3]); 6] = [
        (0.0, [0.13, 0.22, 0.52]),
        (0.25, [0.18, 0.52, 0.58]),
        (0.45, [0.36, 0.66, 0.33]),
        (0.65, [0.88, 0.83, 0.42]),
        (0.85, [0.62, 0.42, 0.26]),
        (1.0, [0.96, 0.96, 0.96]),
    ];
    let t = t.clamp(0.0, 1.0);
    for w in STOPS.windows(2) {
        let ((t0, c0), (t1, c1)) = (w[0], w[1]);
        if t <= t1 {
            let f = (t - t0) / (t1 - t0);
            return [0, 1, 2].map(|k| c0[k] + (c1[k] - c0[k]) * f);
        }
    }
    STOPS[5].1
}

fn label_of(kind: TerrainType) -> String {
    kind.name().replace('_', " ").to_uppercase()
}

fn value_text(kind: TerrainType, value: f64) -> Option<String> {
    match kind {
        TerrainType::Flat => None,
        TerrainType::Slope | TerrainType::RoughSlope => Some(format!("{value:.1}\u{b0}")),
        TerrainType::Waves => Some(format!("A {value:.3} M")),
        TerrainType::Discrete => Some(format!("H {value:.3} M")),
        _ => Some(format!("STEP {value:.3} M")),
    }
}

/// Writes the shaded map to `path`; returns the image size in pixels.
pub fn render_png(
    grid: &HeightGrid,
    path: &Path,
    opts: &PngOptions,
) -> Result<(usize, usize), TerrainError> {
    let h = grid.scale();
    let f = ((opts.metres_per_pixel / h).round() as usize).max(1);
    let (nx, ny) = (grid.nx(), grid.ny());
    let (mw, mh) = (nx.div_ceil(f), ny.div_ceil(f));
    // Block means, map row j = world y increasing.
    let mut z = vec![0.0f64; mw * mh];
    for j in 0..mh {
        for i in 0..mw {
            let (mut s, mut n) = (0.0, 0);
            for r in j * f..((j + 1) * f).min(ny) {
                for c in i * f..((i + 1) * f).min(nx) {
                    s += grid.at(r, c) as f64;
                    n += 1;
                }
            }
            z[j * mw + i] = s / n as f64;
        }
    }
    let (lo, hi) = grid.range();
    let (lo, hi) = (lo as f64, hi as f64);
    let span = (hi - lo).max(1e-6);

    let scale = 2;
    let line = text_height(scale) + 8;
    let left = grid
        .spec()
        .column_types
        .iter()
        .map(|&k| text_width(&label_of(k), scale))
        .max()
        .unwrap_or(0)
        + 24;
    let top = 2 * line + 8;
    let bottom = 2 * line + 16;
    let right = 16;
    let px_t = format!(
        "1 PX = {:.3} M, CELL {:.3} M, +X = LEVEL, +Y = TYPE",
        f as f64 * h,
        h
    );
    let bar_w = mw.min(400);
    let w = (left + mw + right).max(left + bar_w + 30 + text_width(&px_t, scale) + right);
    let ih = top + mh + bottom;
    let mut img = Canvas::new(w, ih, [28, 28, 32]);

    // Shaded relief: Lambert light from the upper left of the image (-x, +y), 45 degrees up.
    let light = {
        let l = [-1.0, 1.0, std::f64::consts::SQRT_2];
        let n = (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]).sqrt();
        [l[0] / n, l[1] / n, l[2] / n]
    };
    let d = 2.0 * f as f64 * h;
    for j in 0..mh {
        for i in 0..mw {
            let zx = (z[j * mw + (i + 1).min(mw - 1)] - z[j * mw + i.saturating_sub(1)]) / d;
            let zy = (z[(j + 1).min(mh - 1) * mw + i] - z[j.saturating_sub(1) * mw + i]) / d;
            let n = (zx * zx + zy * zy + 1.0).sqrt();
            let shade = ((-zx * light[0] - zy * light[1] + light[2]) / n).max(0.0);
            let c = colour((z[j * mw + i] - lo) / span);
            let k = 0.30 + 0.85 * shade;
            let px = c.map(|v| ((v * k).clamp(0.0, 1.0) * 255.0).round() as u8);
            img.set(left + i, top + (mh - 1 - j), px);
        }
    }

    // Tile boundaries, spawn origins, labels.
    let spec = grid.spec();
    let (n, b) = (spec.tile_cells, spec.border_cells);
    let to_px = |cells: usize| cells / f;
    let grid_x0 = left + to_px(b);
    let grid_x1 = left + to_px(b + spec.levels * n);
    let grid_y = |cells: usize| top + mh - 1 - to_px(cells).min(mh - 1);
    let (gy_lo, gy_hi) = (grid_y(b + spec.column_types.len() * n), grid_y(b));
    for level in 0..=spec.levels {
        let x = left + to_px(b + level * n);
        for y in gy_lo..=gy_hi {
            img.blend(x, y, [0, 0, 0], 0.6);
        }
    }
    for column in 0..=spec.column_types.len() {
        let y = grid_y(b + column * n);
        for x in grid_x0..=grid_x1 {
            img.blend(x, y, [0, 0, 0], 0.6);
        }
    }
    let o = grid.origin();
    for t in grid.tiles() {
        let i = ((t.origin[0] - o[0]) / h).round() as usize / f;
        let j = ((t.origin[1] - o[1]) / h).round() as usize / f;
        let (cx, cy) = (left + i, top + mh - 1 - j);
        for dy in -3i64..=3 {
            for dx in -3i64..=3 {
                let r2 = dx * dx + dy * dy;
                let c = if r2 <= 4 {
                    [255, 255, 255]
                } else if r2 <= 10 {
                    [0, 0, 0]
                } else {
                    continue;
                };
                img.set((cx as i64 + dx) as usize, (cy as i64 + dy) as usize, c);
            }
        }
        if let Some(text) = value_text(t.kind, t.value) {
            let x = left + to_px(b + t.level * n) + 6;
            let y = grid_y(b + (t.column + 1) * n) + 6;
            img.label(&text, x, y, 1 + (n / f >= 120) as usize);
        }
    }
    for level in 0..spec.levels {
        let text = format!("L{level}");
        let cx = left + to_px(b + level * n + n / 2);
        img.text(
            &text,
            cx - text_width(&text, scale) / 2,
            line + 4,
            scale,
            [230, 230, 230],
        );
    }
    for (column, &kind) in spec.column_types.iter().enumerate() {
        let text = label_of(kind);
        let cy = grid_y(b + column * n + n / 2);
        let x = left - 12 - text_width(&text, scale);
        img.text(
            &text,
            x,
            cy - text_height(scale) / 2,
            scale,
            [230, 230, 230],
        );
    }
    img.text(&opts.title.to_uppercase(), 12, 6, scale, [255, 255, 255]);
    // Legend: colour bar and scale.
    let bar_y = top + mh + 12;
    for x in 0..bar_w {
        let c = colour(x as f64 / (bar_w - 1).max(1) as f64).map(|v| (v * 255.0).round() as u8);
        for y in bar_y..bar_y + 12 {
            img.set(left + x, y, c);
        }
    }
    let lo_t = format!("{lo:.2} M");
    let hi_t = format!("{hi:.2} M");
    img.text(&lo_t, left, bar_y + 18, scale, [230, 230, 230]);
    img.text(
        &hi_t,
        left + bar_w - text_width(&hi_t, scale),
        bar_y + 18,
        scale,
        [230, 230, 230],
    );
    img.text(&px_t, left + bar_w + 30, bar_y + 2, scale, [230, 230, 230]);

    img.write_png(path).map_err(|e| match e {
        PlotError::Write { path, reason } => TerrainError::Image { path, reason },
    })?;
    Ok((w, ih))
}
