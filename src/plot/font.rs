//! The figures' typeface: DejaVu Sans (Bitstream Vera licence, see `fonts/LICENSE`), embedded
//! in the binary, so text renders the same everywhere. It is registered with plotters (whose
//! text styles name it) and parsed here for our own glyph layout, which sets every string.

use std::sync::OnceLock;

use ab_glyph::FontRef;
use plotters::style::{FontDesc, FontFamily, FontStyle, IntoFont, RGBColor, TextStyle};

use super::error::PlotError;
use super::raster::Rgb;
use super::text::TextLayout;

/// The family every figure's text uses. Registered as plotters' `sans-serif`, so even a style
/// left at plotters' default finds the embedded font.
pub const FONT_FAMILY: FontFamily<'static> = FontFamily::SansSerif;

const FONT_FILE: &str = "DejaVuSans.ttf";
static FONT_BYTES: &[u8] = include_bytes!("fonts/DejaVuSans.ttf");

/// Registers the embedded font with plotters (the first call does the work).
pub fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY.as_str(), FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font { name: FONT_FILE })
    }
}

/// The embedded font, parsed once.
pub fn embedded_font() -> Result<&'static FontRef<'static>, PlotError> {
    static FONT: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FONT.get_or_init(|| FontRef::try_from_slice(FONT_BYTES).ok())
        .as_ref()
        .ok_or(PlotError::Font { name: FONT_FILE })
}

fn font(size: f64) -> FontDesc<'static> {
    (FONT_FAMILY, size).into_font()
}

/// Text `size` pixels tall in `colour`.
pub fn text_style(size: f64, colour: Rgb) -> TextStyle<'static> {
    font(size).color(&RGBColor(colour[0], colour[1], colour[2]))
}

/// Width and height in pixels of `text` set `size` pixels tall.
pub fn text_size(text: &str, size: f64) -> Result<(u32, u32), PlotError> {
    Ok(TextLayout::new(embedded_font()?, text, size as f32).pixel_size())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_embedded_font_measures_text() {
        let (w1, h1) = text_size("m", 20.0).unwrap();
        let (w3, h3) = text_size("mmm", 20.0).unwrap();
        // The font is scaled so that ascent + descent spans `size` pixels. DejaVu Sans's
        // hhea table: ascent 1901, descent 483 units; hmtx: "m" advances 1995 units (read
        // from the TTF's tables with Python's struct). At 20 px: 1995 / 2384 * 20 = 16.7 px.
        assert!((16..=17).contains(&w1), "{w1}");
        assert!(w3.abs_diff(3 * w1) <= 2, "{w1} {w3}");
        assert_eq!(h1, h3);
        assert_eq!(h1, 20);
        let (w_small, _) = text_size("mmm", 10.0).unwrap();
        assert!(w_small.abs_diff(w3 / 2) <= 2, "{w_small} {w3}");
    }
}
