//! A success-rate heat map as a PNG: one row per terrain type, one column per level, each
//! cell coloured by its success fraction (red 0 through yellow to green 1) and labelled with
//! the percentage.

use std::path::Path;

use plotters::prelude::{Color, Rectangle, Text};
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::plot::{PlotError, Raster, Rgb, rgb, text_style};

const PAPER: Rgb = [255, 255, 255];
const INK: Rgb = [0, 0, 0];
const RULE: Rgb = [255, 255, 255];
const TITLE_SIZE: f64 = 20.0;
const LABEL_SIZE: f64 = 15.0;
const CELL_SIZE: f64 = 15.0;
const CELL_W: u32 = 86;
const CELL_H: u32 = 44;
const LEFT: u32 = 150;
const TOP: u32 = 56;
const BOTTOM: u32 = 64;
const RIGHT: u32 = 24;

/// The colour of a success fraction: red at 0, yellow at 0.5, green at 1 (clamped).
pub fn success_colour(fraction: f64) -> Rgb {
    let f = if fraction.is_finite() {
        fraction.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let lerp = |a: Rgb, b: Rgb, t: f64| -> Rgb {
        [0, 1, 2].map(|k| (a[k] as f64 + (b[k] as f64 - a[k] as f64) * t).round() as u8)
    };
    let (red, yellow, green) = ([215, 48, 39], [254, 224, 139], [26, 152, 80]);
    if f < 0.5 {
        lerp(red, yellow, 2.0 * f)
    } else {
        lerp(yellow, green, 2.0 * f - 1.0)
    }
}

/// Draws `values[row][column]` (success fractions) with `rows` labels on the left, `columns`
/// labels underneath and `x_label` under those, and writes the PNG to `path`. Returns the
/// image size.
pub fn success_heatmap_png(
    rows: &[String],
    columns: &[String],
    values: &[Vec<f64>],
    title: &str,
    x_label: &str,
    path: &Path,
) -> Result<(usize, usize), PlotError> {
    let (nr, nc) = (rows.len() as u32, columns.len() as u32);
    let title_w = (title.chars().count() as f64 * TITLE_SIZE * 0.55) as u32 + 32;
    let w = (LEFT + nc * CELL_W + RIGHT).max(title_w);
    let h = TOP + nr * CELL_H + BOTTOM;
    let mut raster = Raster::new(w, h, PAPER);
    raster.draw(path, |root| {
        root.draw(&Text::new(
            title.to_string(),
            (16, 14),
            text_style(TITLE_SIZE, INK),
        ))?;
        for (r, name) in rows.iter().enumerate() {
            let y0 = (TOP + r as u32 * CELL_H) as i32;
            root.draw(&Text::new(
                name.clone(),
                (LEFT as i32 - 10, y0 + CELL_H as i32 / 2),
                text_style(LABEL_SIZE, INK).pos(Pos::new(HPos::Right, VPos::Center)),
            ))?;
            for c in 0..nc as usize {
                let x0 = (LEFT + c as u32 * CELL_W) as i32;
                let v = values.get(r).and_then(|row| row.get(c)).copied();
                let fill = v.map_or([200, 200, 200], success_colour);
                root.draw(&Rectangle::new(
                    [(x0, y0), (x0 + CELL_W as i32, y0 + CELL_H as i32)],
                    rgb(fill).filled(),
                ))?;
                root.draw(&Rectangle::new(
                    [(x0, y0), (x0 + CELL_W as i32, y0 + CELL_H as i32)],
                    rgb(RULE).stroke_width(1),
                ))?;
                let text = v.map_or("-".to_string(), |f| format!("{:.0}%", 100.0 * f));
                root.draw(&Text::new(
                    text,
                    (x0 + CELL_W as i32 / 2, y0 + CELL_H as i32 / 2),
                    text_style(CELL_SIZE, INK).pos(Pos::new(HPos::Center, VPos::Center)),
                ))?;
            }
        }
        let y_cols = (TOP + nr * CELL_H + 8) as i32;
        for (c, name) in columns.iter().enumerate() {
            let x = (LEFT + c as u32 * CELL_W + CELL_W / 2) as i32;
            root.draw(&Text::new(
                name.clone(),
                (x, y_cols),
                text_style(LABEL_SIZE, INK).pos(Pos::new(HPos::Center, VPos::Top)),
            ))?;
        }
        root.draw(&Text::new(
            x_label.to_string(),
            ((LEFT + nc * CELL_W / 2) as i32, y_cols + 28),
            text_style(LABEL_SIZE, INK).pos(Pos::new(HPos::Center, VPos::Top)),
        ))?;
        Ok(())
    })?;
    raster.write_png(path)?;
    Ok((w as usize, h as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colours_run_red_yellow_green() {
        assert_eq!(success_colour(0.0), [215, 48, 39]);
        assert_eq!(success_colour(0.5), [254, 224, 139]);
        assert_eq!(success_colour(1.0), [26, 152, 80]);
        assert_eq!(success_colour(2.0), success_colour(1.0));
        assert_eq!(success_colour(f64::NAN), success_colour(0.0));
    }

    #[test]
    fn cells_take_their_colour() {
        let path = std::env::temp_dir().join(format!("gaitforge-heat-{}.png", std::process::id()));
        let rows = vec!["slope".to_string(), "waves".to_string()];
        let cols = vec!["0".to_string(), "1".to_string(), "2".to_string()];
        let values = vec![vec![1.0, 0.5, 0.0], vec![0.0, 0.0, 1.0]];
        let (w, h) = success_heatmap_png(&rows, &cols, &values, "t", "level", &path).unwrap();
        assert_eq!(h as u32, TOP + 2 * CELL_H + BOTTOM);
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        reader.next_frame(&mut buf).unwrap();
        // A pixel near the top-left corner of cell (row, column), clear of its label.
        let px = |r: u32, c: u32| {
            let (x, y) = (LEFT + c * CELL_W + 4, TOP + r * CELL_H + 4);
            let i = 3 * (y as usize * w + x as usize);
            [buf[i], buf[i + 1], buf[i + 2]]
        };
        assert_eq!(px(0, 0), success_colour(1.0));
        assert_eq!(px(0, 1), success_colour(0.5));
        assert_eq!(px(1, 1), success_colour(0.0));
        assert_eq!(px(1, 2), success_colour(1.0));
        std::fs::remove_file(&path).ok();
    }
}
