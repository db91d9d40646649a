//! A rectangular plot area mapping data coordinates to pixels, with a frame, ticks, grid lines
//! and polylines clipped to the area.

use super::canvas::{Canvas, Rgb};
use super::font::{text_height, text_width};

/// Round tick values covering [lo, hi]: steps of 1, 2 or 5 times a power of ten, at most about
/// `max_ticks` of them, all inside the range.
pub fn nice_ticks(lo: f64, hi: f64, max_ticks: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || max_ticks == 0 {
        return Vec::new();
    }
    let raw = (hi - lo) / max_ticks as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    (first..=last)
        .map(|k| {
            let v = k as f64 * step;
            // Avoid "-0" and 0.30000000000000004.
            if v.abs() < step * 1e-9 { 0.0 } else { v }
        })
        .collect()
}

/// Decimals enough to tell ticks `step` apart.
fn decimals(ticks: &[f64]) -> usize {
    if ticks.len() < 2 {
        return 1;
    }
    let step = (ticks[1] - ticks[0]).abs();
    if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    }
}

/// The plot area at pixels (left, top) of size (w, h) showing `x` by `y` data ranges.
#[derive(Debug, Clone, Copy)]
pub struct Axes {
    pub left: usize,
    pub top: usize,
    pub w: usize,
    pub h: usize,
    pub x: (f64, f64),
    pub y: (f64, f64),
}

impl Axes {
    /// Pixel column of data x (may lie outside the area).
    pub fn px(&self, x: f64) -> f64 {
        self.left as f64 + (x - self.x.0) / (self.x.1 - self.x.0) * (self.w as f64 - 1.0)
    }

    /// Pixel row of data y (may lie outside the area).
    pub fn py(&self, y: f64) -> f64 {
        self.top as f64 + (self.y.1 - y) / (self.y.1 - self.y.0) * (self.h as f64 - 1.0)
    }

    pub fn right(&self) -> usize {
        self.left + self.w - 1
    }

    pub fn bottom(&self) -> usize {
        self.top + self.h - 1
    }

    /// Fills the area and draws its frame.
    pub fn frame(&self, c: &mut Canvas, background: Rgb, border: Rgb) {
        c.fill_rect(self.left, self.top, self.w, self.h, background);
        c.hline(self.left, self.right(), self.top, border);
        c.hline(self.left, self.right(), self.bottom(), border);
        c.vline(self.left, self.top, self.bottom(), border);
        c.vline(self.right(), self.top, self.bottom(), border);
    }

    /// Ticks and labels under the area, optional vertical grid lines.
    pub fn x_ticks(&self, c: &mut Canvas, max_ticks: usize, grid: Option<Rgb>, ink: Rgb) {
        let ticks = nice_ticks(self.x.0, self.x.1, max_ticks);
        let d = decimals(&ticks);
        for &t in &ticks {
            let x = self.px(t).round() as usize;
            if let Some(g) = grid {
                c.vline(x, self.top + 1, self.bottom() - 1, g);
            }
            c.vline(x, self.bottom(), self.bottom() + 4, ink);
            c.text_centred(
                &format!("{t:.d$}"),
                x,
                self.bottom() + 8 + text_height(1),
                1,
                ink,
            );
        }
    }

    /// Ticks and labels left of the area, optional horizontal grid lines.
    pub fn y_ticks(&self, c: &mut Canvas, max_ticks: usize, grid: Option<Rgb>, ink: Rgb) {
        let ticks = nice_ticks(self.y.0, self.y.1, max_ticks);
        let d = decimals(&ticks);
        for &t in &ticks {
            let y = self.py(t).round() as usize;
            if let Some(g) = grid {
                c.hline(self.left + 1, self.right() - 1, y, g);
            }
            c.hline(self.left.saturating_sub(4), self.left, y, ink);
            let s = format!("{t:.d$}");
            c.text(
                &s,
                self.left.saturating_sub(7 + text_width(&s, 1)),
                y.saturating_sub(text_height(1) / 2),
                1,
                ink,
            );
        }
    }

    /// A polyline through (xs[i], ys[i]); points outside the y range are clamped to the
    /// area's edge, non-finite points break the line.
    pub fn polyline(&self, c: &mut Canvas, xs: &[f64], ys: &[f64], width: usize, colour: Rgb) {
        let clamp_y = |y: f64| {
            self.py(y)
                .clamp(self.top as f64 + 1.0, self.bottom() as f64 - 1.0)
        };
        let mut prev: Option<(f64, f64)> = None;
        for (&x, &y) in xs.iter().zip(ys) {
            if !(x.is_finite() && y.is_finite()) || x < self.x.0 || x > self.x.1 {
                prev = None;
                continue;
            }
            let p = (self.px(x), clamp_y(y));
            if let Some(q) = prev {
                c.line(q, p, width, colour);
            }
            prev = Some(p);
        }
    }

    /// A staircase: ys[i] holds from xs[i] to xs[i + 1] (commands, which change in steps).
    pub fn steps(&self, c: &mut Canvas, xs: &[f64], ys: &[f64], width: usize, colour: Rgb) {
        let mut sx = Vec::with_capacity(2 * xs.len());
        let mut sy = Vec::with_capacity(2 * xs.len());
        for i in 0..xs.len().min(ys.len()) {
            if i > 0 {
                sx.push(xs[i]);
                sy.push(ys[i - 1]);
            }
            sx.push(xs[i]);
            sy.push(ys[i]);
        }
        self.polyline(c, &sx, &sy, width, colour);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_and_inside() {
        assert_eq!(
            nice_ticks(0.0, 10.0, 5),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        assert_eq!(nice_ticks(-0.55, 0.55, 4), vec![-0.5, 0.0, 0.5]);
        let t = nice_ticks(0.0, 16.0, 8);
        assert_eq!(t, vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0, 14.0, 16.0]);
        assert!(nice_ticks(1.0, 1.0, 5).is_empty());
        assert_eq!(decimals(&nice_ticks(-0.3, 0.3, 6)), 1);
    }

    #[test]
    fn data_corners_map_to_area_corners() {
        let a = Axes {
            left: 10,
            top: 20,
            w: 101,
            h: 51,
            x: (0.0, 10.0),
            y: (-1.0, 1.0),
        };
        assert_eq!(a.px(0.0), 10.0);
        assert_eq!(a.px(10.0), 110.0);
        assert_eq!(a.py(1.0), 20.0);
        assert_eq!(a.py(-1.0), 70.0);
    }
}
