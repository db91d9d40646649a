//! The sine test's signals for several runs in one figure: the base's z velocity, the joint
//! torque norm and the joint speed norm against time, one colour per run (the paper's
//! comparison of how much each policy shakes while it tracks).

use std::path::Path;

use plotters::prelude::{Color, LineSeries};

use super::figures::{
    AxesSpec, INK, LEFT, LEGEND_SIZE, PAPER, WIDTH, X_DESC_H, band, chart, draw_title, frame, mesh,
    pixels, title_height,
};
use super::sine_tracking::SineTrace;
use crate::plot::{LegendEntry, PlotError, Raster, Rgb, Swatch, draw_legend, rgb};

const PANEL_H: u32 = 200;
const GAP: u32 = 26;
const LEGEND_H: u32 = 40;
/// One per run, in order (colour-blind-safe, the first three far apart).
const RUN_COLOURS: [Rgb; 6] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [204, 121, 167],
    [230, 159, 0],
    [86, 180, 233],
];

/// The y range of `values` with a 5 % margin (the finite values; [-1, 1] without any).
fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if lo > hi {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-6);
    (lo - pad, hi + pad)
}

/// Draws `runs` (label, trace) as three panels. Returns the image size.
pub fn sine_signals_png(
    runs: &[(String, &SineTrace)],
    title: &str,
    path: &Path,
) -> Result<(usize, usize), PlotError> {
    type Signal = fn(&SineTrace) -> &[f64];
    let panels: [(&str, Signal); 3] = [
        ("z velocity [m/s]", |t| t.z_velocity.as_slice()),
        ("|joint torque| [N m]", |t| t.torque_norm.as_slice()),
        ("|joint velocity| [rad/s]", |t| {
            t.joint_speed_norm.as_slice()
        }),
    ];
    let x_max = runs
        .iter()
        .filter_map(|(_, t)| t.gait.time.last().copied())
        .fold(1.0, f64::max);
    let top = title_height(title);
    let h = top + 3 * (PANEL_H + GAP) + X_DESC_H + LEGEND_H;
    let mut raster = Raster::new(WIDTH, h, PAPER);
    raster.draw(path, |root| {
        draw_title(root, title)?;
        let mut y = top;
        for (k, (desc, signal)) in panels.iter().enumerate() {
            let last = k + 1 == panels.len();
            let height = PANEL_H + if last { X_DESC_H } else { 0 };
            let area = band(root, y, height);
            let spec = AxesSpec {
                x: (0.0, x_max),
                y: range(runs.iter().flat_map(|(_, t)| signal(t).iter().copied())),
                x_desc: last.then_some("Time [s]"),
                y_desc: Some(desc),
                y_ticks: 5,
            };
            let mut c = chart(&area, &spec)?;
            mesh(&mut c, &spec)?;
            for (r, (_, trace)) in runs.iter().enumerate() {
                let colour = RUN_COLOURS[r % RUN_COLOURS.len()];
                let points: Vec<(f64, f64)> = trace
                    .gait
                    .time
                    .iter()
                    .zip(signal(trace))
                    .filter(|(_, v)| v.is_finite())
                    .map(|(t, v)| (*t, *v))
                    .collect();
                c.draw_series(LineSeries::new(points, rgb(colour).stroke_width(1)))?;
            }
            frame(root, &pixels(&c, &spec))?;
            y += height + GAP;
        }
        let entries: Vec<LegendEntry> = runs
            .iter()
            .enumerate()
            .map(|(r, (label, _))| LegendEntry {
                swatch: Swatch::Line {
                    colour: RUN_COLOURS[r % RUN_COLOURS.len()],
                    width: 3,
                },
                text: label.clone(),
            })
            .collect();
        draw_legend(
            root,
            &entries,
            (LEFT as i32, (y - GAP + 8) as i32),
            LEGEND_SIZE,
            INK,
        )?;
        Ok(())
    })?;
    raster.write_png(path)?;
    Ok((raster.width() as usize, raster.height() as usize))
}
