//! Figures as PNG files with no plotting crate: an RGB canvas, a built-in bitmap font, and
//! chart axes with nice ticks. Terrain maps, gait diagrams and tracking plots draw on these.

mod axes;
mod canvas;
mod font;

pub use axes::{Axes, nice_ticks};
pub use canvas::{Canvas, PlotError, Rgb, temp_path};
pub use font::{draw_text, text_height, text_width};
