//! An RGB raster that plotters draws on (through `BitMapBackend::with_buffer_and_format`,
//! wrapped in [`GlyphBackend`] for text) and that is written as an 8-bit PNG through
//! `crate::atomic_write`.

use std::io::{BufWriter, Write};
use std::path::Path;

use plotters::backend::{BitMapBackend, DrawingBackend, RGBPixel};
use plotters::coord::Shift;
use plotters::drawing::{DrawingArea, DrawingAreaErrorKind, IntoDrawingArea};
use plotters::style::RGBColor;

use super::backend::GlyphBackend;
use super::error::PlotError;
use super::font::ensure_font;
use crate::atomic_write::AtomicFile;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// The plotters colour of `c`.
pub fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// The whole raster as a plotters drawing area, pixel coordinates from the top-left corner.
pub type Area<'a> = DrawingArea<GlyphBackend<'a>, Shift>;

/// What a drawing on an [`Area`] may fail with.
pub type DrawError = DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>;

/// A `w x h` RGB image, row-major from the top-left corner. Pixel access outside clips
/// silently.
#[derive(Debug, Clone)]
pub struct Raster {
    w: u32,
    h: u32,
    rgb: Vec<u8>,
}

impl Raster {
    pub fn new(w: u32, h: u32, fill: Rgb) -> Raster {
        Raster {
            w,
            h,
            rgb: fill
                .iter()
                .copied()
                .cycle()
                .take(w as usize * h as usize * 3)
                .collect(),
        }
    }

    pub fn width(&self) -> u32 {
        self.w
    }

    pub fn height(&self) -> u32 {
        self.h
    }

    /// The raw pixels, `[h, w, 3]`.
    pub fn pixels(&self) -> &[u8] {
        &self.rgb
    }

    fn index(&self, x: i64, y: i64) -> Option<usize> {
        (x >= 0 && y >= 0 && x < self.w as i64 && y < self.h as i64)
            .then(|| 3 * (y as usize * self.w as usize + x as usize))
    }

    pub fn get(&self, x: i64, y: i64) -> Option<Rgb> {
        self.index(x, y)
            .map(|i| [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]])
    }

    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if let Some(i) = self.index(x, y) {
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }

    /// Mixes `c` over the pixel with opacity `alpha` in [0, 1].
    pub fn blend(&mut self, x: i64, y: i64, c: Rgb, alpha: f64) {
        if let Some(i) = self.index(x, y) {
            for (k, &ck) in c.iter().enumerate() {
                let v = self.rgb[i + k] as f64 * (1.0 - alpha) + ck as f64 * alpha;
                self.rgb[i + k] = v.round() as u8;
            }
        }
    }

    /// Runs `draw` on the raster as a plotters drawing area with the embedded font registered;
    /// `path` names the figure in errors.
    pub fn draw<T>(
        &mut self,
        path: &Path,
        draw: impl FnOnce(&Area<'_>) -> Result<T, DrawError>,
    ) -> Result<T, PlotError> {
        ensure_font()?;
        let fail = |reason: String| PlotError::Draw {
            path: path.to_path_buf(),
            reason,
        };
        let backend =
            BitMapBackend::<RGBPixel>::with_buffer_and_format(&mut self.rgb, (self.w, self.h))
                .map_err(|e| fail(e.to_string()))?;
        let area = GlyphBackend::new(backend).into_drawing_area();
        let out = draw(&area).map_err(|e| fail(e.to_string()))?;
        area.present().map_err(|e| fail(e.to_string()))?;
        Ok(out)
    }

    /// Writes the image as an 8-bit RGB PNG; a reader never sees half an image.
    pub fn write_png(&self, path: &Path) -> Result<(), PlotError> {
        let fail = |reason: String| PlotError::Write {
            path: path.to_path_buf(),
            reason,
        };
        let mut file = AtomicFile::create(path).map_err(|e| fail(e.to_string()))?;
        {
            let mut out = BufWriter::new(&mut file);
            let mut enc = png::Encoder::new(&mut out, self.w, self.h);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().map_err(|e| fail(e.to_string()))?;
            writer
                .write_image_data(&self.rgb)
                .map_err(|e| fail(e.to_string()))?;
            writer.finish().map_err(|e| fail(e.to_string()))?;
            out.flush().map_err(|e| fail(e.to_string()))?;
        }
        file.commit().map_err(|e| fail(e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use plotters::element::Rectangle;
    use plotters::style::Color;

    #[test]
    fn plotters_draws_into_the_raster_and_the_png_round_trips() {
        let mut r = Raster::new(40, 20, [255; 3]);
        let path =
            std::env::temp_dir().join(format!("gaitforge-raster-{}.png", std::process::id()));
        r.draw(&path, |area| {
            area.draw(&Rectangle::new([(10, 5), (19, 9)], rgb([1, 2, 3]).filled()))
        })
        .unwrap();
        // The bitmap backend fills [10, 19) x [5, 9): the far corner is exclusive.
        assert_eq!(r.get(10, 5), Some([1, 2, 3]));
        assert_eq!(r.get(18, 8), Some([1, 2, 3]));
        assert_eq!(r.get(19, 8), Some([255; 3]));
        assert_eq!(r.get(18, 9), Some([255; 3]));
        assert_eq!(r.get(9, 5), Some([255; 3]));
        assert_eq!(r.get(40, 0), None);
        r.write_png(&path).unwrap();
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (40, 20));
        assert_eq!(&buf[..info.buffer_size()], r.pixels());
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn a_missing_folder_is_a_write_error_naming_the_file() {
        let path = Path::new("/nonexistent-gaitforge-dir/figure.png");
        let err = Raster::new(2, 2, [0; 3]).write_png(path).unwrap_err();
        assert!(matches!(err, PlotError::Write { .. }));
        assert!(err.to_string().contains("figure.png"), "{err}");
    }
}
