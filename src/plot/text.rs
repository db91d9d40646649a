//! A string laid out with the embedded font's own metrics (advance widths, kerning and each
//! glyph's bearings) and rasterized to a coverage mask, in text-local pixels: x right from the
//! text box's left edge, y down from its top (the font's ascent line).

use ab_glyph::{Font, FontRef, Glyph, PxScale, ScaleFont, point};
use plotters::style::text_anchor::{HPos, Pos, VPos};

/// A string set `size` pixels tall (ascent to descent), glyphs placed from the caret at x = 0.
pub struct TextLayout<'f> {
    font: &'f FontRef<'static>,
    glyphs: Vec<Glyph>,
    width: f32,
    height: f32,
    ascent: f32,
}

impl<'f> TextLayout<'f> {
    pub fn new(font: &'f FontRef<'static>, text: &str, size: f32) -> TextLayout<'f> {
        let scale = PxScale::from(size);
        let scaled = font.as_scaled(scale);
        let mut caret = 0.0f32;
        let mut prev = None;
        let mut glyphs = Vec::with_capacity(text.len());
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                caret += scaled.kern(p, id);
            }
            glyphs.push(id.with_scale_and_position(scale, point(caret, 0.0)));
            caret += scaled.h_advance(id);
            prev = Some(id);
        }
        TextLayout {
            font,
            glyphs,
            width: caret,
            height: scaled.ascent() - scaled.descent(),
            ascent: scaled.ascent(),
        }
    }

    /// The text box: the advances' sum by the font's height, in pixels.
    pub fn size(&self) -> (f32, f32) {
        (self.width, self.height)
    }

    /// The text box rounded up to whole pixels.
    pub fn pixel_size(&self) -> (u32, u32) {
        let (w, h) = self.size();
        (w.ceil() as u32, h.ceil() as u32)
    }

    /// Where the box's top-left corner goes relative to an anchor point, so that the point
    /// sits at the box's edge or middle that `anchor` names.
    pub fn anchored_corner(&self, anchor: Pos) -> (f32, f32) {
        let dx = match anchor.h_pos {
            HPos::Left => 0.0,
            HPos::Center => -self.width / 2.0,
            HPos::Right => -self.width,
        };
        let dy = match anchor.v_pos {
            VPos::Top => 0.0,
            VPos::Center => -self.height / 2.0,
            VPos::Bottom => -self.height,
        };
        (dx, dy)
    }

    /// Coverage in (0, 1] of every inked pixel `(x, y, coverage)`, row by row, with the box's
    /// top-left corner at `corner`. The start and the baseline snap to whole pixels so stems
    /// and baselines stay crisp; glyphs after the first keep their fractional caret.
    pub fn coverage(&self, corner: (f32, f32)) -> Vec<(i32, i32, f32)> {
        let origin = (corner.0.round(), (corner.1 + self.ascent).round());
        let outlines: Vec<_> = self
            .glyphs
            .iter()
            .filter_map(|g| {
                let mut g = g.clone();
                g.position = point(origin.0 + g.position.x, origin.1);
                self.font.outline_glyph(g)
            })
            .collect();
        let Some(first) = outlines.first() else {
            return Vec::new();
        };
        let mut bounds = first.px_bounds();
        for o in &outlines {
            let b = o.px_bounds();
            bounds.min.x = bounds.min.x.min(b.min.x);
            bounds.min.y = bounds.min.y.min(b.min.y);
            bounds.max.x = bounds.max.x.max(b.max.x);
            bounds.max.y = bounds.max.y.max(b.max.y);
        }
        let (left, top) = (bounds.min.x as i32, bounds.min.y as i32);
        let w = (bounds.max.x as i32 - left).max(0) as usize;
        let h = (bounds.max.y as i32 - top).max(0) as usize;
        let mut mask = vec![0.0f32; w * h];
        for o in &outlines {
            let b = o.px_bounds();
            let (gx, gy) = (b.min.x as i32 - left, b.min.y as i32 - top);
            o.draw(|x, y, c| {
                let (x, y) = (gx as usize + x as usize, gy as usize + y as usize);
                if x < w && y < h {
                    mask[y * w + x] += c;
                }
            });
        }
        mask.iter()
            .enumerate()
            .filter(|&(_, &c)| c > 0.0)
            .map(|(i, &c)| {
                let (x, y) = ((i % w) as i32, (i / w) as i32);
                (left + x, top + y, c.min(1.0))
            })
            .collect()
    }
}
