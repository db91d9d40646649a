//! The drawing backend every figure uses: plotters' bitmap backend for shapes, with text set by
//! our own glyph layout (`text.rs`), which places each glyph at its caret plus its left side
//! bearing; plotters' own ab_glyph text drops the bearing and spaces letters unevenly.

use plotters::backend::{BitMapBackend, DrawingBackend, RGBPixel};
use plotters_backend::{
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind, FontTransform,
};

use super::font::embedded_font;
use super::text::TextLayout;

/// The bitmap backend with text drawn in the embedded font whatever family a style names.
pub struct GlyphBackend<'a> {
    bitmap: BitMapBackend<'a, RGBPixel>,
}

type BackendError<'a> =
    DrawingErrorKind<<BitMapBackend<'a, RGBPixel> as DrawingBackend>::ErrorType>;

impl<'a> GlyphBackend<'a> {
    pub fn new(bitmap: BitMapBackend<'a, RGBPixel>) -> GlyphBackend<'a> {
        GlyphBackend { bitmap }
    }

    fn layout(
        text: &str,
        style: &impl BackendTextStyle,
    ) -> Result<TextLayout<'static>, BackendError<'a>> {
        let font = embedded_font().map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        Ok(TextLayout::new(font, text, style.size() as f32))
    }
}

/// Where the text-local pixel `(x, y)` lands after `rotation` about the anchor point, which is
/// a pixel corner: the cell `[x, x+1) x [y, y+1)` turns onto another whole cell.
fn rotate_cell(rotation: &FontTransform, x: i32, y: i32) -> (i32, i32) {
    match rotation {
        FontTransform::None => (x, y),
        FontTransform::Rotate90 => (-y - 1, x),
        FontTransform::Rotate180 => (-x - 1, -y - 1),
        FontTransform::Rotate270 => (y, -x - 1),
    }
}

impl<'a> DrawingBackend for GlyphBackend<'a> {
    type ErrorType = <BitMapBackend<'a, RGBPixel> as DrawingBackend>::ErrorType;

    fn get_size(&self) -> (u32, u32) {
        self.bitmap.get_size()
    }

    fn ensure_prepared(&mut self) -> Result<(), BackendError<'a>> {
        self.bitmap.ensure_prepared()
    }

    fn present(&mut self) -> Result<(), BackendError<'a>> {
        self.bitmap.present()
    }

    fn draw_pixel(
        &mut self,
        point: BackendCoord,
        color: BackendColor,
    ) -> Result<(), BackendError<'a>> {
        self.bitmap.draw_pixel(point, color)
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Result<(), BackendError<'a>> {
        self.bitmap.draw_line(from, to, style)
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Result<(), BackendError<'a>> {
        self.bitmap.draw_rect(upper_left, bottom_right, style, fill)
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Result<(), BackendError<'a>> {
        self.bitmap.draw_path(path, style)
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Result<(), BackendError<'a>> {
        self.bitmap.draw_circle(center, radius, style, fill)
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        style: &S,
    ) -> Result<(), BackendError<'a>> {
        self.bitmap.fill_polygon(vert, style)
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        size: (u32, u32),
        src: &[u8],
    ) -> Result<(), BackendError<'a>> {
        self.bitmap.blit_bitmap(pos, size, src)
    }

    /// The unrotated text box, as plotters' layout code expects.
    fn estimate_text_size<S: BackendTextStyle>(
        &self,
        text: &str,
        style: &S,
    ) -> Result<(u32, u32), BackendError<'a>> {
        Ok(Self::layout(text, style)?.pixel_size())
    }

    /// Lays the box out around `pos` as the style's anchor says, then turns it about `pos` by
    /// the style's rotation, blending each pixel's coverage in the text colour.
    fn draw_text<S: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &S,
        pos: BackendCoord,
    ) -> Result<(), BackendError<'a>> {
        let colour = style.color();
        if colour.alpha == 0.0 {
            return Ok(());
        }
        let layout = Self::layout(text, style)?;
        let rotation = style.transform();
        for (x, y, coverage) in layout.coverage(layout.anchored_corner(style.anchor())) {
            let (dx, dy) = rotate_cell(&rotation, x, y);
            let ink = BackendColor {
                alpha: colour.alpha * coverage as f64,
                rgb: colour.rgb,
            };
            self.bitmap.draw_pixel((pos.0 + dx, pos.1 + dy), ink)?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use std::ops::Range;
    use std::path::Path;

    use ab_glyph::{Font, FontRef};
    use plotters::element::Text;
    use plotters::style::FontTransform;
    use plotters::style::text_anchor::{HPos, Pos, VPos};

    use super::super::font::{embedded_font, text_style};
    use super::super::raster::Raster;

    const W: u32 = 480;
    const H: u32 = 480;

    /// Darkness in [0, 1] per pixel of black `text` drawn on white, `size` pixels tall.
    fn render(text: &str, size: f64, at: (i32, i32), anchor: Pos, turn: FontTransform) -> Vec<f64> {
        let mut r = Raster::new(W, H, [255; 3]);
        let style = text_style(size, [0; 3]).pos(anchor).transform(turn);
        r.draw(Path::new("test.png"), |area| {
            area.draw(&Text::new(text.to_string(), at, style))
        })
        .unwrap();
        r.pixels()
            .chunks(3)
            .map(|p| 1.0 - p[0] as f64 / 255.0)
            .collect()
    }

    fn dark(ink: &[f64], x: usize, y: usize) -> f64 {
        ink[y * W as usize + x]
    }

    /// The box `(x0, y0, x1, y1)`, end exclusive, of pixels at least `level` dark.
    fn ink_box(ink: &[f64], level: f64) -> (usize, usize, usize, usize) {
        let (mut x0, mut y0, mut x1, mut y1) = (usize::MAX, usize::MAX, 0, 0);
        for y in 0..H as usize {
            for x in 0..W as usize {
                if dark(ink, x, y) >= level {
                    (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x + 1), y1.max(y + 1));
                }
            }
        }
        (x0, y0, x1, y1)
    }

    /// Font units to pixels for text `size` tall: the font spans ascent to descent.
    fn units_to_px(font: &FontRef<'_>, size: f64) -> f64 {
        size / (font.ascent_unscaled() - font.descent_unscaled()) as f64
    }

    /// A glyph's outline extent in font units, y up from the baseline: `(x0, x1, y0, y1)`.
    fn glyph_extent(font: &FontRef<'_>, c: char) -> (f64, f64, f64, f64) {
        let b = font.outline(font.glyph_id(c)).unwrap().bounds;
        let (ya, yb) = (b.min.y as f64, b.max.y as f64);
        (b.min.x as f64, b.max.x as f64, ya.min(yb), ya.max(yb))
    }

    #[test]
    fn letters_are_spaced_by_the_fonts_advances_and_bearings() {
        let font = embedded_font().unwrap();
        let size = 60.0;
        let px = units_to_px(font, size);
        let at = (20, 40);
        let ink = render("Turning", size, at, Pos::default(), FontTransform::None);
        let baseline = at.1 as f64 + font.ascent_unscaled() as f64 * px;
        let (_, t_max, _, _) = glyph_extent(font, 'T');
        let (u_min, _, _, u_top) = glyph_extent(font, 'u');
        let x_height = baseline - u_top * px;
        // The u tucks under the T's bar (they kern), so the bar's end is read from the rows
        // above the x-height and the u's stem from rows below it, right of the T's stem.
        let darkest = |x: usize, rows: Range<f64>| {
            (rows.start.ceil() as usize..rows.end as usize)
                .map(|y| dark(&ink, x, y))
                .fold(0.0, f64::max)
        };
        let bar = at.1 as f64..x_height - 2.0;
        let t_first = (0..W as usize)
            .find(|&x| darkest(x, bar.clone()) > 0.0)
            .unwrap();
        let t_end = (t_first..W as usize).find(|&x| darkest(x, bar.clone()) == 0.0);
        let t_last = t_end.unwrap() - 1;
        let stem = x_height + 2.0..(x_height + baseline) / 2.0;
        let t_stem = (0..W as usize)
            .find(|&x| darkest(x, stem.clone()) > 0.0)
            .unwrap();
        let after_stem = (t_stem..W as usize)
            .find(|&x| darkest(x, stem.clone()) == 0.0)
            .unwrap();
        let u_first = (after_stem..W as usize)
            .find(|&x| darkest(x, stem.clone()) > 0.0)
            .unwrap();
        // Sub-pixel edges from the edge columns' coverage: T's bar ends and u's stem are
        // vertical cuts, so the darkest pixel of an edge column is the covered fraction.
        let t_right = t_last as f64 + darkest(t_last, bar);
        let u_left = u_first as f64 + 1.0 - darkest(u_first, stem);
        let (t, u) = (font.glyph_id('T'), font.glyph_id('u'));
        let units =
            font.h_advance_unscaled(t) as f64 + font.kern_unscaled(t, u) as f64 - t_max + u_min;
        let want = units * px;
        let got = u_left - t_right;
        assert!(
            (got - want).abs() <= 1.0,
            "gap {got} px, want {want} px ({t_first} {t_last} {t_stem} {u_first})"
        );
    }

    #[test]
    fn anchored_text_sits_where_the_anchor_says() {
        let font = embedded_font().unwrap();
        let size = 40.0;
        let px = units_to_px(font, size);
        let id = font.glyph_id('H');
        let (gx0, gx1, gy0, gy1) = glyph_extent(font, 'H');
        let (w, h) = (font.h_advance_unscaled(id) as f64 * px, size);
        let ascent = font.ascent_unscaled() as f64 * px;
        let at = (240, 120);
        for (hp, hf) in [(HPos::Left, 0.0), (HPos::Center, 0.5), (HPos::Right, 1.0)] {
            for (vp, vf) in [(VPos::Top, 0.0), (VPos::Center, 0.5), (VPos::Bottom, 1.0)] {
                let ink = render("H", size, at, Pos::new(hp, vp), FontTransform::None);
                let (x0, y0, x1, y1) = ink_box(&ink, 0.5);
                let left = at.0 as f64 - hf * w;
                let top = at.1 as f64 - vf * h;
                let want = [
                    left + gx0 * px,
                    top + ascent - gy1 * px,
                    left + gx1 * px,
                    top + ascent - gy0 * px,
                ];
                let got = [x0, y0, x1, y1].map(|v| v as f64);
                for (g, e) in got.iter().zip(want) {
                    // Half a pixel from the 50 % threshold, half from snapping to pixels.
                    assert!(
                        (g - e).abs() <= 1.0 + 1e-9,
                        "{hf} {vf}: {got:?} vs {want:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn rotated_text_is_the_upright_text_turned() {
        let at = (240, 240);
        let upright = render("Turning", 40.0, at, Pos::default(), FontTransform::None);
        let (ux0, uy0, ux1, uy1) = ink_box(&upright, 1e-9);
        // Plotters' Rotate270 (what the mesh uses for a left axis label) reads bottom to top:
        // the upright image turned a quarter counter-clockwise, right of and above the anchor
        // (the T's left bearing is a little negative: one row below it).
        let up = render(
            "Turning",
            40.0,
            at,
            Pos::default(),
            FontTransform::Rotate270,
        );
        let (rx0, ry0, rx1, ry1) = ink_box(&up, 1e-9);
        assert_eq!((rx1 - rx0, ry1 - ry0), (uy1 - uy0, ux1 - ux0));
        assert!(
            rx0 >= at.0 as usize && ry1 <= at.1 as usize + 1,
            "{rx0} {ry1}"
        );
        let (bw, bh) = (ux1 - ux0, uy1 - uy0);
        for y in 0..bw {
            for x in 0..bh {
                let turned = dark(&upright, ux0 + bw - 1 - y, uy0 + x);
                assert_eq!(dark(&up, rx0 + x, ry0 + y), turned, "({x}, {y})");
            }
        }
        // Rotate90 reads top to bottom: a quarter clockwise, left of (but for the T's bearing)
        // and below the anchor.
        let down = render("Turning", 40.0, at, Pos::default(), FontTransform::Rotate90);
        let (dx0, dy0, dx1, _) = ink_box(&down, 1e-9);
        assert!(
            dx1 <= at.0 as usize + 1 && dy0 + 1 >= at.1 as usize,
            "{dx1} {dy0}"
        );
        for y in 0..bw {
            for x in 0..bh {
                let turned = dark(&upright, ux0 + y, uy0 + bh - 1 - x);
                assert_eq!(dark(&down, dx0 + x, dy0 + y), turned, "({x}, {y})");
            }
        }
    }
}
