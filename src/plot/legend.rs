//! A one-row figure legend: a swatch and a label per entry, left to right.

use plotters::element::{PathElement, Rectangle, Text};
use plotters::style::{Color, IntoTextStyle};

use super::font::text_style;
use super::raster::{Area, DrawError, Rgb, rgb};

/// How an entry's sample looks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Swatch {
    /// A short line `width` pixels thick (a curve).
    Line { colour: Rgb, width: u32 },
    /// A filled box with a thin outline (a bar or a shaded span).
    Block { fill: Rgb, outline: Rgb },
}

#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    pub swatch: Swatch,
    pub text: String,
}

const SWATCH_W: i32 = 22;
const SWATCH_GAP: i32 = 6;
const ENTRY_GAP: i32 = 22;

/// Draws `entries` in one row with its top-left corner at `at`, text `size` pixels tall in
/// `ink`; returns the row's pixel box `(x0, y0, x1, y1)`.
pub fn draw_legend(
    area: &Area<'_>,
    entries: &[LegendEntry],
    at: (i32, i32),
    size: f64,
    ink: Rgb,
) -> Result<(i32, i32, i32, i32), DrawError> {
    let style = text_style(size, ink).into_text_style(area);
    let row_h = size.round() as i32;
    let mid = at.1 + row_h / 2;
    let mut x = at.0;
    for entry in entries {
        match entry.swatch {
            Swatch::Line { colour, width } => area.draw(&PathElement::new(
                [(x, mid), (x + SWATCH_W, mid)],
                rgb(colour).stroke_width(width),
            ))?,
            Swatch::Block { fill, outline } => {
                let corners = [(x, mid - row_h / 3), (x + SWATCH_W, mid + row_h / 3)];
                area.draw(&Rectangle::new(corners, rgb(fill).filled()))?;
                area.draw(&Rectangle::new(corners, rgb(outline).stroke_width(1)))?;
            }
        }
        x += SWATCH_W + SWATCH_GAP;
        area.draw(&Text::new(entry.text.clone(), (x, at.1), style.clone()))?;
        let (w, _) = area.estimate_text_size(&entry.text, &style)?;
        x += w as i32 + ENTRY_GAP;
    }
    Ok((at.0, at.1, x - ENTRY_GAP, at.1 + row_h))
}
