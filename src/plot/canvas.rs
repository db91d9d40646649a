//! An RGB raster with the few drawing operations the figures need, written as an 8-bit PNG.

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use super::font::{draw_text, text_height, text_width};

/// An RGB colour.
pub type Rgb = [u8; 3];

/// Errors from writing a figure.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    #[error("{}: cannot write the PNG: {reason}", path.display())]
    Write { path: PathBuf, reason: String },
}

/// A `w x h` RGB image, row-major from the top-left corner. Drawing outside clips silently.
#[derive(Debug, Clone)]
pub struct Canvas {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

impl Canvas {
    pub fn new(w: usize, h: usize, fill: Rgb) -> Canvas {
        Canvas {
            w,
            h,
            rgb: fill.iter().copied().cycle().take(w * h * 3).collect(),
        }
    }

    pub fn width(&self) -> usize {
        self.w
    }

    pub fn height(&self) -> usize {
        self.h
    }

    /// The raw pixels, `[h, w, 3]`.
    pub fn pixels(&self) -> &[u8] {
        &self.rgb
    }

    pub fn get(&self, x: usize, y: usize) -> Option<Rgb> {
        (x < self.w && y < self.h).then(|| {
            let i = 3 * (y * self.w + x);
            [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
        })
    }

    pub fn set(&mut self, x: usize, y: usize, c: Rgb) {
        if x < self.w && y < self.h {
            let i = 3 * (y * self.w + x);
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Mixes `c` over the pixel with opacity `alpha` in [0, 1].
    pub fn blend(&mut self, x: usize, y: usize, c: Rgb, alpha: f64) {
        if x < self.w && y < self.h {
            let i = 3 * (y * self.w + x);
            for (k, &ck) in c.iter().enumerate() {
                let v = self.rgb[i + k] as f64 * (1.0 - alpha) + ck as f64 * alpha;
                self.rgb[i + k] = v.round() as u8;
            }
        }
    }

    /// Fills the rectangle with its top-left corner at (x, y).
    pub fn fill_rect(&mut self, x: usize, y: usize, w: usize, h: usize, c: Rgb) {
        for py in y..(y + h).min(self.h) {
            for px in x..(x + w).min(self.w) {
                self.set(px, py, c);
            }
        }
    }

    pub fn hline(&mut self, x0: usize, x1: usize, y: usize, c: Rgb) {
        for x in x0.min(x1)..=x0.max(x1) {
            self.set(x, y, c);
        }
    }

    pub fn vline(&mut self, x: usize, y0: usize, y1: usize, c: Rgb) {
        for y in y0.min(y1)..=y0.max(y1) {
            self.set(x, y, c);
        }
    }

    /// A dashed horizontal line: `on` pixels drawn, `off` skipped.
    pub fn dashed_hline(&mut self, x0: usize, x1: usize, y: usize, on: usize, off: usize, c: Rgb) {
        for (k, x) in (x0.min(x1)..=x0.max(x1)).enumerate() {
            if k % (on + off) < on {
                self.set(x, y, c);
            }
        }
    }

    /// A straight line between two points in pixel coordinates (may lie outside), `width`
    /// pixels thick.
    pub fn line(&mut self, from: (f64, f64), to: (f64, f64), width: usize, c: Rgb) {
        let (dx, dy) = (to.0 - from.0, to.1 - from.1);
        let steps = dx.abs().max(dy.abs()).ceil().max(1.0) as usize;
        let r = width.saturating_sub(1) as i64 / 2;
        let extra = (width.max(1) as i64 - 1) - r;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let (x, y) = (
                (from.0 + dx * t).round() as i64,
                (from.1 + dy * t).round() as i64,
            );
            for oy in -r..=extra {
                for ox in -r..=extra {
                    let (px, py) = (x + ox, y + oy);
                    if px >= 0 && py >= 0 {
                        self.set(px as usize, py as usize, c);
                    }
                }
            }
        }
    }

    /// Text with its top-left corner at (x, y).
    pub fn text(&mut self, s: &str, x: usize, y: usize, scale: usize, c: Rgb) {
        let mut pts = Vec::new();
        draw_text(s, x, y, scale, |px, py| pts.push((px, py)));
        for (px, py) in pts {
            self.set(px, py, c);
        }
    }

    /// Text whose right edge is at x.
    pub fn text_right(&mut self, s: &str, x: usize, y: usize, scale: usize, c: Rgb) {
        let w = text_width(s, scale);
        self.text(s, x.saturating_sub(w), y, scale, c);
    }

    /// Text centred on (x, y).
    pub fn text_centred(&mut self, s: &str, x: usize, y: usize, scale: usize, c: Rgb) {
        let (w, h) = (text_width(s, scale), text_height(scale));
        self.text(
            s,
            x.saturating_sub(w / 2),
            y.saturating_sub(h / 2),
            scale,
            c,
        );
    }

    /// White text on a translucent dark box, top-left corner at (x, y).
    pub fn label(&mut self, s: &str, x: usize, y: usize, scale: usize) {
        let (w, h) = (text_width(s, scale), text_height(scale));
        for py in y.saturating_sub(3)..y + h + 3 {
            for px in x.saturating_sub(3)..x + w + 3 {
                self.blend(px, py, [0, 0, 0], 0.55);
            }
        }
        self.text(s, x, y, scale, [255, 255, 255]);
    }

    /// Writes the image as an 8-bit RGB PNG: to a temporary file beside `path`, then renamed,
    /// so a reader never sees half an image.
    pub fn write_png(&self, path: &Path) -> Result<(), PlotError> {
        let fail = |reason: String| PlotError::Write {
            path: path.to_path_buf(),
            reason,
        };
        let tmp = temp_path(path);
        let result = (|| -> Result<(), String> {
            let file = std::fs::File::create(&tmp).map_err(|e| e.to_string())?;
            let mut enc = png::Encoder::new(BufWriter::new(file), self.w as u32, self.h as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().map_err(|e| e.to_string())?;
            writer
                .write_image_data(&self.rgb)
                .map_err(|e| e.to_string())?;
            writer.finish().map_err(|e| e.to_string())?;
            std::fs::rename(&tmp, path).map_err(|e| e.to_string())
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&tmp);
        }
        result.map_err(fail)
    }
}

/// `dir/.name.tmp-<pid>` beside `path`.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    path.with_file_name(format!(".{name}.tmp-{}", std::process::id()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lines_and_text_land_where_asked() {
        let mut c = Canvas::new(40, 20, [255; 3]);
        c.line((0.0, 0.0), (39.0, 19.0), 1, [0; 3]);
        assert_eq!(c.get(0, 0), Some([0; 3]));
        assert_eq!(c.get(39, 19), Some([0; 3]));
        assert_eq!(c.get(39, 0), Some([255; 3]));
        c.text("1", 10, 2, 1, [1, 2, 3]);
        // The digit 1's stem is the third column of its glyph.
        assert_eq!(c.get(12, 3), Some([1, 2, 3]));
        c.line((-5.0, 10.0), (100.0, 10.0), 3, [9; 3]);
        assert_eq!(c.get(20, 9), Some([9; 3]));
        assert_eq!(c.get(20, 11), Some([9; 3]));
        assert_eq!(c.get(20, 12), Some([255; 3]));
        assert_eq!(c.get(40, 10), None);
    }
}
