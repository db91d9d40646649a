//! Figures as PNG files: `plotters` draws on an in-memory RGB raster with an embedded TrueType
//! font (the same pixels on every machine, no system fonts), and the raster is written as a PNG
//! that appears whole or not at all.

mod backend;
mod error;
mod font;
mod legend;
mod raster;
mod text;

pub use backend::GlyphBackend;
pub use error::PlotError;
pub use font::{FONT_FAMILY, ensure_font, text_size, text_style};
pub use legend::{LegendEntry, Swatch, draw_legend};
pub use raster::{Area, DrawError, Raster, Rgb, rgb};
