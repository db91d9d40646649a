//! A shaded height map of the grid as a PNG, with type and level labels, for people.

use std::path::Path;

use super::{HeightGrid, TerrainError, TerrainType};
use plotters::element::{Rectangle, Text};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{Color, RGBAColor};

use crate::plot::{PlotError, Raster, Rgb, text_size, text_style};

const BACKGROUND: Rgb = [28, 28, 32];
const TEXT: Rgb = [230, 230, 230];
const TITLE: Rgb = [255, 255, 255];
/// Label heights, px: type, level and scale labels; tile values on small tiles.
const TEXT_SIZE: f64 = 16.0;
const SMALL_TEXT_SIZE: f64 = 12.0;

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
    kind.name().replace('_', " ")
}

fn value_text(kind: TerrainType, value: f64) -> Option<String> {
    match kind {
        TerrainType::Flat => None,
        TerrainType::Slope | TerrainType::RoughSlope => Some(format!("{value:.1}\u{b0}")),
        TerrainType::Waves => Some(format!("amplitude {value:.3} m")),
        TerrainType::Discrete => Some(format!("height {value:.3} m")),
        _ => Some(format!("step {value:.3} m")),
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

    let size = |t: &str, px: f64| -> Result<usize, TerrainError> {
        Ok(text_size(t, px).map_err(|e| image_error(path, e))?.0 as usize)
    };
    let line = (TEXT_SIZE * 1.5).round() as usize;
    let mut left = 0;
    for &k in &grid.spec().column_types {
        left = left.max(size(&label_of(k), TEXT_SIZE)?);
    }
    let left = left + 24;
    let top = 2 * line + 8;
    let bottom = 2 * line + 16;
    let right = 16;
    let px_t = format!(
        "1 px = {:.3} m, cell {:.3} m, +x = level, +y = type",
        f as f64 * h,
        h
    );
    let bar_w = mw.min(400);
    let w = (left + mw + right).max(left + bar_w + 30 + size(&px_t, TEXT_SIZE)? + right);
    let ih = top + mh + bottom;
    let mut img = Raster::new(w as u32, ih as u32, BACKGROUND);
    let put = |img: &mut Raster, x: usize, y: usize, c: Rgb| img.set(x as i64, y as i64, c);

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
            put(&mut img, left + i, top + (mh - 1 - j), px);
        }
    }

    // Tile boundaries, spawn origins.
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
            img.blend(x as i64, y as i64, [0, 0, 0], 0.6);
        }
    }
    for column in 0..=spec.column_types.len() {
        let y = grid_y(b + column * n);
        for x in grid_x0..=grid_x1 {
            img.blend(x as i64, y as i64, [0, 0, 0], 0.6);
        }
    }
    let o = grid.origin();
    for t in grid.tiles() {
        let i = ((t.origin[0] - o[0]) / h).round() as usize / f;
        let j = ((t.origin[1] - o[1]) / h).round() as usize / f;
        let (cx, cy) = ((left + i) as i64, (top + mh - 1 - j) as i64);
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
                img.set(cx + dx, cy + dy, c);
            }
        }
    }
    // Colour bar.
    let bar_y = top + mh + 12;
    for x in 0..bar_w {
        let c = colour(x as f64 / (bar_w - 1).max(1) as f64).map(|v| (v * 255.0).round() as u8);
        for y in bar_y..bar_y + 12 {
            put(&mut img, left + x, y, c);
        }
    }

    // Text: tile values on translucent boxes, level and type labels, title, scale.
    let tile_size = if n / f >= 120 {
        TEXT_SIZE
    } else {
        SMALL_TEXT_SIZE
    };
    img.draw(path, |area| {
        let at = |x: usize, y: usize| (x as i32, y as i32);
        for t in grid.tiles() {
            let Some(text) = value_text(t.kind, t.value) else {
                continue;
            };
            let x = left + to_px(b + t.level * n) + 6;
            let y = grid_y(b + (t.column + 1) * n) + 6;
            let style = text_style(tile_size, TEXT);
            let (tw, th) = area.estimate_text_size(&text, &style)?;
            let (x0, y0) = at(x, y);
            area.draw(&Rectangle::new(
                [(x0 - 4, y0 - 3), (x0 + tw as i32 + 4, y0 + th as i32 + 3)],
                RGBAColor(0, 0, 0, 0.55).filled(),
            ))?;
            area.draw(&Text::new(text, (x0, y0), style))?;
        }
        let centred = text_style(TEXT_SIZE, TEXT).pos(Pos::new(HPos::Center, VPos::Center));
        for level in 0..spec.levels {
            let cx = left + to_px(b + level * n + n / 2);
            area.draw(&Text::new(
                format!("L{level}"),
                at(cx, line + 4 + line / 2),
                centred.clone(),
            ))?;
        }
        let right_aligned = text_style(TEXT_SIZE, TEXT).pos(Pos::new(HPos::Right, VPos::Center));
        for (column, &kind) in spec.column_types.iter().enumerate() {
            let cy = grid_y(b + column * n + n / 2);
            area.draw(&Text::new(
                label_of(kind),
                at(left - 12, cy),
                right_aligned.clone(),
            ))?;
        }
        area.draw(&Text::new(
            opts.title.clone(),
            (12, 8),
            text_style(TEXT_SIZE, TITLE),
        ))?;
        let plain = text_style(TEXT_SIZE, TEXT);
        area.draw(&Text::new(
            format!("{lo:.2} m"),
            at(left, bar_y + 18),
            plain.clone(),
        ))?;
        let right_top = plain.pos(Pos::new(HPos::Right, VPos::Top));
        area.draw(&Text::new(
            format!("{hi:.2} m"),
            at(left + bar_w, bar_y + 18),
            right_top,
        ))?;
        area.draw(&Text::new(
            px_t.clone(),
            at(left + bar_w + 30, bar_y),
            text_style(TEXT_SIZE, TEXT),
        ))
    })
    .map_err(|e| image_error(path, e))?;
    img.write_png(path).map_err(|e| image_error(path, e))?;
    Ok((w, ih))
}

/// A figure error as the terrain's own, naming the file.
fn image_error(path: &Path, e: PlotError) -> TerrainError {
    match e {
        PlotError::Write { path, reason } | PlotError::Draw { path, reason } => {
            TerrainError::Image { path, reason }
        }
        PlotError::Font { .. } => TerrainError::Image {
            path: path.to_path_buf(),
            reason: e.to_string(),
        },
    }
}
