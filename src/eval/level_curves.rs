//! Terrain level against iteration, read from training runs' `metrics.csv` (the `level/*`
//! columns, docs/learning.md "Logging"): per terrain type for one run, the mean level of each
//! run for several (the paper's terrain-difficulty figure).

use std::path::{Path, PathBuf};

use plotters::prelude::{Color, LineSeries};

use super::figures::{
    AxesSpec, GROUP_COLOURS, INK, LEFT, LEGEND_H, LEGEND_SIZE, PAPER, WIDTH, X_DESC_H, band, chart,
    draw_title, frame, mesh, pixels, title_height,
};
use crate::plot::{LegendEntry, PlotError, Raster, Rgb, Swatch, draw_legend, rgb};

/// The prefix of the level columns; `level/mean` is the mean over every env.
pub const LEVEL_PREFIX: &str = "level/";

/// One run's level columns.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelCurves {
    pub label: String,
    pub iterations: Vec<f64>,
    /// (`mean` or a terrain type, one value per iteration), `mean` first.
    pub columns: Vec<(String, Vec<f64>)>,
}

/// Why a run's levels could not be read.
#[derive(Debug, thiserror::Error)]
pub enum LevelCurvesError {
    #[error("{}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{}: {reason}", path.display())]
    Format { path: PathBuf, reason: String },
}

impl LevelCurves {
    /// The column named `name` (`mean` or a terrain type).
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.columns
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| v.as_slice())
    }

    /// The last value of every column.
    pub fn last(&self) -> Vec<(String, f64)> {
        self.columns
            .iter()
            .map(|(n, v)| (n.clone(), v.last().copied().unwrap_or(f64::NAN)))
            .collect()
    }
}

/// Reads `metrics.csv` of the run folder (or the file) `run`.
pub fn read_level_curves(run: &Path, label: &str) -> Result<LevelCurves, LevelCurvesError> {
    let path = if run.is_dir() {
        run.join("metrics.csv")
    } else {
        run.to_path_buf()
    };
    let text = std::fs::read_to_string(&path).map_err(|source| LevelCurvesError::Read {
        path: path.clone(),
        source,
    })?;
    let fail = |reason: String| LevelCurvesError::Format {
        path: path.clone(),
        reason,
    };
    let mut lines = text.lines();
    let header: Vec<&str> = lines
        .next()
        .ok_or_else(|| fail("the file is empty".into()))?
        .split(',')
        .collect();
    let it_col = header
        .iter()
        .position(|h| *h == "iteration")
        .ok_or_else(|| fail("no `iteration` column".into()))?;
    let mut level_cols: Vec<(usize, String)> = header
        .iter()
        .enumerate()
        .filter_map(|(i, h)| h.strip_prefix(LEVEL_PREFIX).map(|n| (i, n.to_string())))
        .collect();
    if level_cols.is_empty() {
        return Err(fail(format!(
            "no `{LEVEL_PREFIX}*` columns: the run did not train on a terrain curriculum"
        )));
    }
    level_cols.sort_by_key(|(_, n)| n != "mean");
    let mut iterations = Vec::new();
    let mut columns: Vec<(String, Vec<f64>)> = level_cols
        .iter()
        .map(|(_, n)| (n.clone(), Vec::new()))
        .collect();
    for (k, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let cells: Vec<&str> = line.split(',').collect();
        let number = |i: usize| -> Result<f64, LevelCurvesError> {
            cells
                .get(i)
                .and_then(|c| c.trim().parse::<f64>().ok())
                .ok_or_else(|| {
                    fail(format!(
                        "line {}: column `{}` is not a number",
                        k + 2,
                        header[i]
                    ))
                })
        };
        iterations.push(number(it_col)?);
        for ((i, _), (_, values)) in level_cols.iter().zip(&mut columns) {
            values.push(number(*i)?);
        }
    }
    if iterations.is_empty() {
        return Err(fail("no rows".into()));
    }
    Ok(LevelCurves {
        label: label.to_string(),
        iterations,
        columns,
    })
}

const PANEL_H: u32 = 420;
const MEAN: Rgb = [0, 0, 0];
/// Colours of further curves, in order (types, or runs).
const CURVE_COLOURS: [Rgb; 8] = [
    GROUP_COLOURS[0],
    GROUP_COLOURS[1],
    GROUP_COLOURS[2],
    GROUP_COLOURS[3],
    [214, 39, 40],
    [140, 86, 75],
    [227, 119, 194],
    [23, 190, 207],
];

/// The curves to draw: (legend text, x, y, colour, width).
type Curve<'a> = (String, &'a [f64], &'a [f64], Rgb, u32);

/// Draws `runs` as one panel: with one run its mean level (thick, black) and each type's;
/// with several, each run's mean level. Returns the image size.
pub fn level_curves_png(
    runs: &[LevelCurves],
    title: &str,
    path: &Path,
) -> Result<(usize, usize), PlotError> {
    let mut curves: Vec<Curve<'_>> = Vec::new();
    match runs {
        [one] => {
            for (k, (name, values)) in one.columns.iter().enumerate() {
                let (colour, width) = if name == "mean" {
                    (MEAN, 3)
                } else {
                    (CURVE_COLOURS[(k - 1) % CURVE_COLOURS.len()], 2)
                };
                curves.push((name.clone(), &one.iterations, values, colour, width));
            }
        }
        several => {
            for (k, run) in several.iter().enumerate() {
                if let Some(mean) = run.column("mean") {
                    let colour = CURVE_COLOURS[k % CURVE_COLOURS.len()];
                    curves.push((run.label.clone(), &run.iterations, mean, colour, 2));
                }
            }
        }
    }
    let x_max = curves
        .iter()
        .filter_map(|c| c.1.last().copied())
        .fold(1.0, f64::max);
    let y_max = curves
        .iter()
        .flat_map(|c| c.2.iter().copied())
        .filter(|v| v.is_finite())
        .fold(1.0, f64::max)
        .ceil();
    let top = title_height(title);
    let h = top + PANEL_H + X_DESC_H + LEGEND_H + 10;
    let mut raster = Raster::new(WIDTH, h, PAPER);
    raster.draw(path, |root| {
        draw_title(root, title)?;
        let area = band(root, top, PANEL_H + X_DESC_H);
        let spec = AxesSpec {
            x: (0.0, x_max),
            y: (0.0, y_max),
            x_desc: Some("Iteration"),
            y_desc: Some("Terrain level"),
            y_ticks: (y_max as usize).clamp(2, 10),
        };
        let mut chart = chart(&area, &spec)?;
        mesh(&mut chart, &spec)?;
        for (_, xs, ys, colour, width) in &curves {
            let points: Vec<(f64, f64)> = xs
                .iter()
                .zip(ys.iter())
                .filter(|(x, y)| x.is_finite() && y.is_finite())
                .map(|(x, y)| (*x, *y))
                .collect();
            chart.draw_series(LineSeries::new(points, rgb(*colour).stroke_width(*width)))?;
        }
        let p = pixels(&chart, &spec);
        frame(root, &p)?;
        let entries: Vec<LegendEntry> = curves
            .iter()
            .map(|(text, _, _, colour, width)| LegendEntry {
                swatch: Swatch::Line {
                    colour: *colour,
                    width: *width,
                },
                text: text.clone(),
            })
            .collect();
        let legend_y = (top + PANEL_H + X_DESC_H + 8) as i32;
        draw_legend(root, &entries, (LEFT as i32, legend_y), LEGEND_SIZE, INK)?;
        Ok(())
    })?;
    raster.write_png(path)?;
    Ok((raster.width() as usize, raster.height() as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(name: &str, text: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("gaitforge-levels-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("metrics.csv"), text).unwrap();
        dir
    }

    #[test]
    fn reads_the_level_columns_mean_first() {
        let dir = write(
            "ok",
            "iteration,level/slope,reward,level/mean,terrain_collider\n\
             1,0.5,3.0,0.25,exact\n2,1.0,3.5,0.75,exact\n",
        );
        let c = read_level_curves(&dir, "run").unwrap();
        assert_eq!(c.iterations, [1.0, 2.0]);
        assert_eq!(c.columns[0].0, "mean");
        assert_eq!(c.column("mean"), Some(&[0.25, 0.75][..]));
        assert_eq!(c.column("slope"), Some(&[0.5, 1.0][..]));
        assert_eq!(
            c.last(),
            [("mean".to_string(), 0.75), ("slope".to_string(), 1.0)]
        );
        // The figure draws (one run: every column; two runs: their means).
        let png = dir.join("levels.png");
        let (w, h) = level_curves_png(std::slice::from_ref(&c), "levels", &png).unwrap();
        assert!(w > 0 && h > 0 && png.is_file());
        level_curves_png(&[c.clone(), c], "two", &png).unwrap();
    }

    #[test]
    fn refuses_a_run_without_levels_or_with_a_bad_cell() {
        let dir = write("flat", "iteration,reward\n1,2.0\n");
        let e = read_level_curves(&dir, "flat").unwrap_err().to_string();
        assert!(e.contains("metrics.csv") && e.contains("level/"), "{e}");
        let dir = write("bad", "iteration,level/mean\n1,x\n");
        let e = read_level_curves(&dir, "bad").unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("level/mean"), "{e}");
    }
}
