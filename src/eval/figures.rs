//! The evaluation's figures as PNGs drawn with plotters: a gait diagram (stance bars per foot
//! over time, feet grouped by gait group, like the paper's contact diagrams) and
//! commanded-versus-measured velocity tracking.

use std::ops::Range;
use std::path::Path;

use plotters::coord::ranged1d::{BoldPoints, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::{
    Cartesian2d, ChartBuilder, ChartContext, Color, LineSeries, PathElement, Rectangle,
    TRANSPARENT, Text,
};
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::gait_eval::GaitTrace;
use crate::plot::{
    Area, DrawError, GlyphBackend, LegendEntry, PlotError, Raster, Rgb, Swatch, draw_legend, rgb,
    text_style,
};

pub(super) const PAPER: Rgb = [255, 255, 255];
pub(super) const INK: Rgb = [0, 0, 0];
pub(super) const GRID: Rgb = [226, 226, 226];
const ROW_RULE: Rgb = [236, 236, 236];
const GROUP_RULE: Rgb = [150, 150, 150];
const BOUNDARY: Rgb = [150, 150, 150];
const DISCARDED: Rgb = [234, 234, 234];
const FALL: Rgb = [214, 39, 40];
/// Stance colour per gait group (distinct, print-safe); feet outside every group use the last.
pub(super) const GROUP_COLOURS: [Rgb; 5] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [148, 103, 189],
    [110, 110, 110],
];
const COMMAND: Rgb = [0, 0, 0];
const MEASURED: Rgb = [31, 119, 180];

/// Figure width, px.
pub(super) const WIDTH: u32 = 1200;
const TITLE_SIZE: f64 = 20.0;
const SUBTITLE_SIZE: f64 = 14.0;
const LABEL_SIZE: f64 = 15.0;
const TICK_SIZE: f64 = 13.0;
pub(super) const LEGEND_SIZE: f64 = 14.0;
const FOOT_SIZE: f64 = 14.0;
/// Left of the plotting area: tick labels and the y-axis label.
pub(super) const LEFT: u32 = 90;
const RIGHT: u32 = 24;
/// Room left of the rotated y-axis label.
const MARGIN_LEFT: u32 = 10;
/// Under a plotting area: tick labels alone, or tick labels and "Time [s]".
const X_TICKS_H: u32 = 26;
pub(super) const X_DESC_H: u32 = 48;
/// Height of the row of segment names over the first panel.
const NAMES_H: u32 = 22;
pub(super) const LEGEND_H: u32 = 44;
const STANCE_ROW_H: u32 = 26;
const VELOCITY_PANEL_H: u32 = 150;
const X_TICKS: usize = 16;

pub(super) type Chart<'a, 'b> =
    ChartContext<'a, GlyphBackend<'b>, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Where a panel's plotting area landed: pixel ranges (end exclusive) and the data ranges
/// they show.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct PanelPixels {
    x_px: Range<i32>,
    y_px: Range<i32>,
    x: (f64, f64),
    y: (f64, f64),
}

/// Where a figure's parts landed, for checks.
#[derive(Debug, Clone, PartialEq)]
struct Layout {
    panels: Vec<PanelPixels>,
    /// The legend row's pixel box `(x0, y0, x1, y1)`.
    legend: (i32, i32, i32, i32),
}

/// A panel's axes: data ranges, whether "Time [s]" goes under it, the y-axis label and how
/// many y ticks (0: none, the rows are labelled instead).
pub(super) struct AxesSpec<'s> {
    pub(super) x: (f64, f64),
    pub(super) y: (f64, f64),
    /// The x-axis label, when the panel carries one.
    pub(super) x_desc: Option<&'s str>,
    pub(super) y_desc: Option<&'s str>,
    pub(super) y_ticks: usize,
}

/// Decimals that tell apart the ticks plotters puts on `range` when asked for at most `ticks`
/// labels (the mesh's own key points, so the labels match the ticks drawn).
fn tick_decimals(range: (f64, f64), ticks: usize) -> usize {
    let points = RangedCoordf64::from(range.0..range.1).key_points(BoldPoints(ticks));
    match points.as_slice() {
        [a, b, ..] if b > a => (-(b - a).log10().floor()).max(0.0) as usize,
        _ => 1,
    }
}

/// A segment's display name: "sideways_left" -> "Sideways left".
fn display_name(name: &str) -> String {
    let spaced = name.replace('_', " ");
    let mut chars = spaced.chars();
    match chars.next() {
        Some(c) => c.to_uppercase().chain(chars).collect(),
        None => String::new(),
    }
}

/// A foot's display name: upper case, without a `_foot` suffix.
fn foot_label(name: &str) -> String {
    let upper = name.to_uppercase();
    upper.strip_suffix("_FOOT").unwrap_or(&upper).to_string()
}

fn group_of(foot: usize, groups: &[Vec<usize>]) -> usize {
    groups
        .iter()
        .position(|g| g.contains(&foot))
        .unwrap_or(GROUP_COLOURS.len() - 1)
        .min(GROUP_COLOURS.len() - 1)
}

/// Feet top to bottom: each gait group's members together, in group order, then the feet in
/// no group.
fn row_order(feet: usize, groups: &[Vec<usize>]) -> Vec<usize> {
    let mut order: Vec<usize> = Vec::with_capacity(feet);
    for &f in groups
        .iter()
        .flatten()
        .chain(&(0..feet).collect::<Vec<_>>())
    {
        if f < feet && !order.contains(&f) {
            order.push(f);
        }
    }
    order
}

/// The title block's height: first line large, further lines small.
pub(super) fn title_height(title: &str) -> u32 {
    let lines = title.lines().count() as u32;
    let first = (TITLE_SIZE * 1.4).round() as u32;
    let rest = (SUBTITLE_SIZE * 1.4).round() as u32;
    12 + first.min(lines * first) + lines.saturating_sub(1) * rest
}

pub(super) fn draw_title(root: &Area<'_>, title: &str) -> Result<(), DrawError> {
    let mut y = 12;
    for (i, line) in title.lines().enumerate() {
        let size = if i == 0 { TITLE_SIZE } else { SUBTITLE_SIZE };
        root.draw(&Text::new(line.to_string(), (16, y), text_style(size, INK)))?;
        y += (size * 1.4).round() as i32;
    }
    Ok(())
}

/// The full-width strip of `root` from row `top`, `h` pixels tall.
pub(super) fn band<'b>(root: &Area<'b>, top: u32, h: u32) -> Area<'b> {
    root.clone().shrink((0, top), (WIDTH, h))
}

/// The chart for `spec` on `area`, room left for the axes' labels.
pub(super) fn chart<'a, 'b>(
    area: &'a Area<'b>,
    spec: &AxesSpec<'_>,
) -> Result<Chart<'a, 'b>, DrawError> {
    ChartBuilder::on(area)
        .x_label_area_size(if spec.x_desc.is_some() {
            X_DESC_H
        } else {
            X_TICKS_H
        })
        .y_label_area_size(LEFT - MARGIN_LEFT)
        .margin_left(MARGIN_LEFT)
        .margin_right(RIGHT)
        .build_cartesian_2d(spec.x.0..spec.x.1, spec.y.0..spec.y.1)
}

/// The chart's mesh: light grid at the ticks, thin black axes, tick labels and axis labels.
pub(super) fn mesh(chart: &mut Chart<'_, '_>, spec: &AxesSpec<'_>) -> Result<(), DrawError> {
    let xd = tick_decimals(spec.x, X_TICKS);
    let yd = tick_decimals(spec.y, spec.y_ticks);
    let x_fmt = move |v: &f64| format!("{v:.xd$}");
    let y_fmt = move |v: &f64| format!("{:.yd$}", if v.abs() < 1e-12 { 0.0 } else { *v });
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(X_TICKS)
        .y_labels(spec.y_ticks)
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .bold_line_style(rgb(GRID))
        .light_line_style(TRANSPARENT)
        .axis_style(rgb(INK))
        .x_label_style(text_style(TICK_SIZE, INK))
        .y_label_style(text_style(TICK_SIZE, INK))
        .axis_desc_style(text_style(LABEL_SIZE, INK));
    if spec.y_ticks == 0 {
        mesh.disable_y_mesh();
    }
    if let Some(desc) = spec.x_desc {
        mesh.x_desc(desc);
    }
    if let Some(desc) = spec.y_desc {
        mesh.y_desc(desc);
    }
    mesh.draw()
}

pub(super) fn pixels(chart: &Chart<'_, '_>, spec: &AxesSpec<'_>) -> PanelPixels {
    let (x_px, y_px) = chart.plotting_area().get_pixel_range();
    PanelPixels {
        x_px,
        y_px,
        x: spec.x,
        y: spec.y,
    }
}

/// A thin black box just outside the plotting area (on the mesh's left and bottom axes),
/// over whatever was drawn in it.
pub(super) fn frame(root: &Area<'_>, p: &PanelPixels) -> Result<(), DrawError> {
    root.draw(&Rectangle::new(
        [
            (p.x_px.start - 1, p.y_px.start - 1),
            (p.x_px.end, p.y_px.end),
        ],
        rgb(INK).stroke_width(1),
    ))
}

/// A vertical line at time `t` across the panel, if `t` is inside it.
fn vertical(
    chart: &mut Chart<'_, '_>,
    spec: &AxesSpec<'_>,
    t: f64,
    colour: Rgb,
    width: u32,
) -> Result<(), DrawError> {
    if t <= spec.x.0 || t >= spec.x.1 {
        return Ok(());
    }
    chart.draw_series(std::iter::once(PathElement::new(
        [(t, spec.y.0), (t, spec.y.1)],
        rgb(colour).stroke_width(width),
    )))?;
    Ok(())
}

/// Greys out each segment's discarded start and marks where segments begin.
fn segment_spans(
    chart: &mut Chart<'_, '_>,
    spec: &AxesSpec<'_>,
    trace: &GaitTrace,
) -> Result<(), DrawError> {
    let dt = trace.dt;
    for (_, start, measured, _) in &trace.segments {
        let t0 = (*start as f64 * dt).max(spec.x.0);
        let t1 = (*measured as f64 * dt).min(spec.x.1);
        if t1 > t0 {
            chart.draw_series(std::iter::once(Rectangle::new(
                [(t0, spec.y.0), (t1, spec.y.1)],
                rgb(DISCARDED).filled(),
            )))?;
        }
        vertical(chart, spec, *start as f64 * dt, BOUNDARY, 1)?;
    }
    Ok(())
}

/// The segments' names centred over their spans, above the plotting area.
fn segment_names(
    root: &Area<'_>,
    chart: &Chart<'_, '_>,
    trace: &GaitTrace,
) -> Result<(), DrawError> {
    let style = text_style(LEGEND_SIZE, INK).pos(Pos::new(HPos::Center, VPos::Bottom));
    let top = chart.plotting_area().get_pixel_range().1.start;
    for (name, start, _, end) in &trace.segments {
        let x0 = chart.backend_coord(&(*start as f64 * trace.dt, 0.0)).0;
        let x1 = chart.backend_coord(&(*end as f64 * trace.dt, 0.0)).0;
        let text = display_name(name);
        let (w, _) = root.estimate_text_size(&text, &style)?;
        if (w as i32) + 4 < x1 - x0 {
            root.draw(&Text::new(text, ((x0 + x1) / 2, top - 5), style.clone()))?;
        }
    }
    Ok(())
}

/// Red lines where the robot fell (after the falling step).
fn falls(
    chart: &mut Chart<'_, '_>,
    spec: &AxesSpec<'_>,
    trace: &GaitTrace,
) -> Result<(), DrawError> {
    for &k in &trace.falls {
        vertical(chart, spec, (k + 1) as f64 * trace.dt, FALL, 2)?;
    }
    Ok(())
}

/// The shaded-span and fall entries every figure's legend ends with.
fn common_legend(trace: &GaitTrace) -> Vec<LegendEntry> {
    let mut entries = vec![LegendEntry {
        swatch: Swatch::Block {
            fill: DISCARDED,
            outline: BOUNDARY,
        },
        text: "Discarded transient".into(),
    }];
    if !trace.falls.is_empty() {
        entries.push(LegendEntry {
            swatch: Swatch::Line {
                colour: FALL,
                width: 2,
            },
            text: "Fall".into(),
        });
    }
    entries
}

/// One stance-bar panel over `x` seconds: a row per foot in `order`, a bar per stance run.
fn stance_panel(
    root: &Area<'_>,
    area: &Area<'_>,
    trace: &GaitTrace,
    groups: &[Vec<usize>],
    order: &[usize],
    x: (f64, f64),
    show_segments: bool,
) -> Result<PanelPixels, DrawError> {
    let rows = order.len().max(1) as f64;
    let spec = AxesSpec {
        x,
        y: (0.0, rows),
        x_desc: Some("Time [s]"),
        y_desc: None,
        y_ticks: 0,
    };
    let mut chart = chart(area, &spec)?;
    if show_segments {
        segment_spans(&mut chart, &spec, trace)?;
    }
    mesh(&mut chart, &spec)?;
    let dt = trace.dt;
    let foot_style =
        |colour| text_style(FOOT_SIZE, colour).pos(Pos::new(HPos::Right, VPos::Center));
    for (row, &foot) in order.iter().enumerate() {
        // Row 0 at the top.
        let y_top = rows - row as f64;
        if row > 0 {
            let same_group = group_of(foot, groups) == group_of(order[row - 1], groups);
            let rule = if same_group { ROW_RULE } else { GROUP_RULE };
            chart.draw_series(std::iter::once(PathElement::new(
                [(x.0, y_top), (x.1, y_top)],
                rgb(rule).stroke_width(1),
            )))?;
        }
        let colour = GROUP_COLOURS[group_of(foot, groups)];
        let series = trace.contact.get(foot).map_or(&[][..], |s| s.as_slice());
        let bars = stance_runs(series).filter_map(|(k0, k1)| {
            let (t0, t1) = ((k0 as f64 * dt).max(x.0), (k1 as f64 * dt).min(x.1));
            (t1 > t0).then(|| {
                Rectangle::new([(t0, y_top - 0.2), (t1, y_top - 0.8)], rgb(colour).filled())
            })
        });
        chart.draw_series(bars)?;
        let name = trace
            .feet
            .get(foot)
            .map_or(String::new(), |n| foot_label(n));
        let (px, py) = chart.backend_coord(&(x.0, y_top - 0.5));
        root.draw(&Text::new(name, (px - 10, py), foot_style(colour)))?;
    }
    falls(&mut chart, &spec, trace)?;
    if show_segments {
        segment_names(root, &chart, trace)?;
    }
    let p = pixels(&chart, &spec);
    frame(root, &p)?;
    Ok(p)
}

/// The sample ranges `[k0, k1)` where `series` is true.
fn stance_runs(series: &[bool]) -> impl Iterator<Item = (usize, usize)> + '_ {
    let mut k = 0;
    std::iter::from_fn(move || {
        while k < series.len() && !series[k] {
            k += 1;
        }
        if k == series.len() {
            return None;
        }
        let start = k;
        while k < series.len() && series[k] {
            k += 1;
        }
        Some((start, k))
    })
}

fn draw_gait_diagram(
    trace: &GaitTrace,
    groups: &[Vec<usize>],
    group_names: &[String],
    title: &str,
    path: &Path,
) -> Result<(Raster, Layout), PlotError> {
    let order = row_order(trace.contact.len(), groups);
    let panel_h = order.len().max(1) as u32 * STANCE_ROW_H + X_DESC_H;
    let caption_h = 30;
    let top = title_height(title) + NAMES_H;
    let h = top + 2 * panel_h + caption_h + LEGEND_H;
    let t_end = trace.time.last().copied().unwrap_or(1.0).max(trace.dt);
    // Close-up: 2 s from the first measured sample.
    let z0 = trace
        .segments
        .first()
        .map_or(0.0, |s| s.2 as f64 * trace.dt)
        .min(t_end - trace.dt);
    let z1 = (z0 + 2.0).min(t_end);
    let first = trace.segments.first().map_or("", |s| s.0.as_str());
    let mut raster = Raster::new(WIDTH, h, PAPER);
    let layout = raster.draw(path, |root| {
        draw_title(root, title)?;
        let full_area = band(root, top, panel_h);
        let full = stance_panel(root, &full_area, trace, groups, &order, (0.0, t_end), true)?;
        let zoom_top = top + panel_h + caption_h;
        let caption = format!(
            "Close-up: {z0:.1}\u{2013}{z1:.1} s ({})",
            display_name(first).to_lowercase()
        );
        root.draw(&Text::new(
            caption,
            (LEFT as i32, zoom_top as i32 - 8),
            text_style(LEGEND_SIZE, INK).pos(Pos::new(HPos::Left, VPos::Bottom)),
        ))?;
        let zoom_area = band(root, zoom_top, panel_h);
        let zoom = stance_panel(root, &zoom_area, trace, groups, &order, (z0, z1), false)?;
        let mut entries: Vec<LegendEntry> = groups
            .iter()
            .enumerate()
            .map(|(g, members)| {
                let feet: Vec<String> = members
                    .iter()
                    .map(|&i| trace.feet.get(i).map_or(String::new(), |n| foot_label(n)))
                    .collect();
                let text = match group_names.get(g) {
                    Some(name) => format!("Stance, {name} ({})", feet.join(", ")),
                    None => format!("Stance ({})", feet.join(", ")),
                };
                let colour = GROUP_COLOURS[g.min(GROUP_COLOURS.len() - 1)];
                LegendEntry {
                    swatch: Swatch::Block {
                        fill: colour,
                        outline: colour,
                    },
                    text,
                }
            })
            .collect();
        entries.extend(common_legend(trace));
        let legend_y = (zoom_top + panel_h + 12) as i32;
        let legend = draw_legend(root, &entries, (LEFT as i32, legend_y), LEGEND_SIZE, INK)?;
        Ok(Layout {
            panels: vec![full, zoom],
            legend,
        })
    })?;
    Ok((raster, layout))
}

/// The gait diagram: the whole evaluation (segments named, discarded starts greyed, falls in
/// red) and below it a close-up of two seconds of the first measured window. One row per foot,
/// feet of a gait group together and their stance bars in the group's colour. `group_names`
/// label the groups in the legend (may be empty); `title` may hold several lines (the first is
/// large). Returns the image size.
pub fn gait_diagram_png(
    trace: &GaitTrace,
    groups: &[Vec<usize>],
    group_names: &[String],
    title: &str,
    path: &Path,
) -> Result<(usize, usize), PlotError> {
    let (raster, _) = draw_gait_diagram(trace, groups, group_names, title, path)?;
    raster.write_png(path)?;
    Ok((raster.width() as usize, raster.height() as usize))
}

/// The y range of a velocity panel: the finite values with a margin, never beyond +-3 (a
/// blown-up state is clamped at the edge).
fn value_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((-0.1f64, 0.1f64), |(l, h), v| (l.min(v), h.max(v)));
    let (lo, hi) = (lo.max(-3.0), hi.min(3.0));
    let pad = 0.12 * (hi - lo);
    (lo - pad, hi + pad)
}

/// Polylines through the finite points of (xs, ys), y clamped to `y`; a non-finite value
/// breaks the line.
fn finite_runs(xs: &[f64], ys: &[f64], y: (f64, f64)) -> Vec<Vec<(f64, f64)>> {
    let mut runs = vec![Vec::new()];
    for (&t, &v) in xs.iter().zip(ys) {
        if t.is_finite() && v.is_finite() {
            runs.last_mut()
                .expect("never empty")
                .push((t, v.clamp(y.0, y.1)));
        } else if !runs.last().expect("never empty").is_empty() {
            runs.push(Vec::new());
        }
    }
    runs.retain(|r| !r.is_empty());
    runs
}

/// A staircase: ys[i] holds from xs[i] to xs[i + 1] (commands, which change in steps).
fn staircase(xs: &[f64], ys: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = xs.len().min(ys.len());
    let mut sx = Vec::with_capacity(2 * n);
    let mut sy = Vec::with_capacity(2 * n);
    for i in 0..n {
        if i > 0 {
            sx.push(xs[i]);
            sy.push(ys[i - 1]);
        }
        sx.push(xs[i]);
        sy.push(ys[i]);
    }
    (sx, sy)
}

fn draw_velocity_tracking(
    trace: &GaitTrace,
    title: &str,
    path: &Path,
) -> Result<(Raster, Layout), PlotError> {
    let top = title_height(title) + NAMES_H;
    let gap = 10;
    let heights = [
        VELOCITY_PANEL_H + X_TICKS_H,
        VELOCITY_PANEL_H + X_TICKS_H,
        VELOCITY_PANEL_H + X_DESC_H,
    ];
    let h = top + heights.iter().sum::<u32>() + 2 * gap + LEGEND_H;
    let t_end = trace.time.last().copied().unwrap_or(1.0).max(trace.dt);
    let names = ["vx [m/s]", "vy [m/s]", "Yaw rate [rad/s]"];
    let mut raster = Raster::new(WIDTH, h, PAPER);
    let layout = raster.draw(path, |root| {
        draw_title(root, title)?;
        let mut panels = Vec::new();
        let mut y = top;
        for (k, name) in names.iter().enumerate() {
            let cmd: Vec<f64> = trace.command.iter().map(|v| v[k]).collect();
            let meas: Vec<f64> = trace.measured.iter().map(|v| v[k]).collect();
            let spec = AxesSpec {
                x: (0.0, t_end),
                y: value_range(cmd.iter().chain(&meas).copied()),
                x_desc: (k == names.len() - 1).then_some("Time [s]"),
                y_desc: Some(name),
                y_ticks: 8,
            };
            let area = band(root, y, heights[k]);
            y += heights[k] + gap;
            let mut chart = chart(&area, &spec)?;
            segment_spans(&mut chart, &spec, trace)?;
            mesh(&mut chart, &spec)?;
            if spec.y.0 < 0.0 && spec.y.1 > 0.0 {
                chart.draw_series(std::iter::once(PathElement::new(
                    [(spec.x.0, 0.0), (spec.x.1, 0.0)],
                    rgb(GROUP_RULE).stroke_width(1),
                )))?;
            }
            for run in finite_runs(&trace.time, &meas, spec.y) {
                chart.draw_series(LineSeries::new(run, rgb(MEASURED).stroke_width(2)))?;
            }
            let (sx, sy) = staircase(&trace.time, &cmd);
            for run in finite_runs(&sx, &sy, spec.y) {
                chart.draw_series(LineSeries::new(run, rgb(COMMAND).stroke_width(1)))?;
            }
            falls(&mut chart, &spec, trace)?;
            if k == 0 {
                segment_names(root, &chart, trace)?;
            }
            let p = pixels(&chart, &spec);
            frame(root, &p)?;
            panels.push(p);
        }
        let mut entries = vec![
            LegendEntry {
                swatch: Swatch::Line {
                    colour: COMMAND,
                    width: 1,
                },
                text: "Command".into(),
            },
            LegendEntry {
                swatch: Swatch::Line {
                    colour: MEASURED,
                    width: 2,
                },
                text: "Measured (yaw frame)".into(),
            },
        ];
        entries.extend(common_legend(trace));
        let legend_y = (y - gap + 12) as i32;
        let legend = draw_legend(root, &entries, (LEFT as i32, legend_y), LEGEND_SIZE, INK)?;
        Ok(Layout { panels, legend })
    })?;
    Ok((raster, layout))
}

/// Velocity tracking: commanded (thin black staircase) versus measured (blue) vx, vy and yaw rate
/// over the whole evaluation, one panel each, segments named and discarded starts greyed.
/// Returns the image size.
pub fn velocity_tracking_png(
    trace: &GaitTrace,
    title: &str,
    path: &Path,
) -> Result<(usize, usize), PlotError> {
    let (raster, _) = draw_velocity_tracking(trace, title, path)?;
    raster.write_png(path)?;
    Ok((raster.width() as usize, raster.height() as usize))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Four feet at 50 Hz over 4 s: foot f is in stance for samples [50 f, 50 f + 40); groups
    /// {0, 3} and {1, 2}; command vx 0.5 from sample 0, -0.3 from sample 100; measured vx is
    /// the command minus 0.1, vy and yaw rate zero; one fall at sample 149.
    fn synthetic_trace() -> GaitTrace {
        let dt = 0.02;
        let n = 200;
        let contact = (0..4)
            .map(|f| (0..n).map(|k| (50 * f..50 * f + 40).contains(&k)).collect())
            .collect();
        let command: Vec<[f64; 3]> = (0..n)
            .map(|k| [if k < 100 { 0.5 } else { -0.3 }, 0.0, 0.0])
            .collect();
        let measured = command.iter().map(|c| [c[0] - 0.1, 0.0, 0.0]).collect();
        GaitTrace {
            dt,
            feet: ["FL_foot", "FR_foot", "RL_foot", "RR_foot"]
                .map(String::from)
                .to_vec(),
            time: (0..n).map(|k| (k + 1) as f64 * dt).collect(),
            contact,
            command,
            measured,
            segments: vec![
                ("forward".into(), 0, 25, 100),
                ("backward".into(), 100, 125, 200),
            ],
            falls: vec![149],
        }
    }

    fn groups() -> Vec<Vec<usize>> {
        vec![vec![0, 3], vec![1, 2]]
    }

    /// The pixel column of `t` and row of `v` by the linear map of the panel's data ranges
    /// onto its pixel ranges (y up).
    fn to_px(p: &PanelPixels, t: f64, v: f64) -> (i64, i64) {
        let fx = (t - p.x.0) / (p.x.1 - p.x.0);
        let fy = (p.y.1 - v) / (p.y.1 - p.y.0);
        let w = (p.x_px.end - p.x_px.start) as f64;
        let h = (p.y_px.end - p.y_px.start) as f64;
        (
            (p.x_px.start as f64 + fx * w).round() as i64,
            (p.y_px.start as f64 + fy * h).round() as i64,
        )
    }

    fn scratch(name: &str) -> std::path::PathBuf {
        std::env::temp_dir().join(format!("gaitforge-figures-{}-{name}", std::process::id()))
    }

    fn dark_pixels(r: &Raster, b: (i32, i32, i32, i32)) -> usize {
        let mut n = 0;
        for y in b.1..b.3 {
            for x in b.0..b.2 {
                let c = r.get(x as i64, y as i64).unwrap();
                n += (c.iter().map(|&v| v as u32).sum::<u32>() < 300) as usize;
            }
        }
        n
    }

    #[test]
    fn stance_bars_sit_where_the_time_axis_maps_their_intervals() {
        let trace = synthetic_trace();
        let names = ["trot A".to_string(), "trot B".to_string()];
        let path = scratch("gait.png");
        let (r, layout) =
            draw_gait_diagram(&trace, &groups(), &names, "test\nline two", &path).unwrap();
        assert_eq!(r.width(), WIDTH);
        assert_eq!(layout.panels.len(), 2);
        let full = &layout.panels[0];
        assert_eq!((full.x, full.y), ((0.0, 4.0), (0.0, 4.0)));
        // Rows top to bottom: feet 0, 3 (group A), 1, 2 (group B).
        let rows = [0usize, 3, 1, 2];
        for (row, &foot) in rows.iter().enumerate() {
            let colour = GROUP_COLOURS[if foot == 0 || foot == 3 { 0 } else { 1 }];
            let y_mid = 4.0 - row as f64 - 0.5;
            // Stance [50 f, 50 f + 40) samples = [f, f + 0.8) s.
            let (t0, t1) = (foot as f64, foot as f64 + 0.8);
            let (x0, y) = to_px(full, t0, y_mid);
            let (x1, _) = to_px(full, t1, y_mid);
            // The reference map and plotters' own may round 2 px apart at the far right.
            for x in [x0 + 3, (x0 + x1) / 2, x1 - 3] {
                assert_eq!(r.get(x, y), Some(colour), "foot {foot} at x {x}");
            }
            // Swing just before and just after the bar (both lie in measured time).
            for x in [x0 - 4, x1 + 4] {
                let c = r.get(x, y).unwrap();
                assert_ne!(c, colour, "foot {foot} swing at x {x}");
            }
        }
        // The fall after sample 149 (t = 3.0 s) is a red line through the full panel.
        let (xf, yf) = to_px(full, 3.0, 0.1);
        assert!(
            (xf - 1..=xf + 1).any(|x| r.get(x, yf) == Some(FALL)),
            "fall line near x {xf}"
        );
        // The close-up starts at the first measured sample (0.5 s) and spans 2 s.
        let zoom = &layout.panels[1];
        assert_eq!(zoom.x, (0.5, 2.5));
        let (xz, yz) = to_px(zoom, 1.4, 1.5);
        assert_eq!(
            r.get(xz, yz),
            Some(GROUP_COLOURS[1]),
            "foot 1 in the close-up"
        );
        // The legend is below the close-up, inside the image, and holds text.
        let (lx0, ly0, lx1, ly1) = layout.legend;
        assert!(ly0 >= zoom.y_px.end && ly1 <= r.height() as i32 && lx1 < WIDTH as i32);
        assert!(lx1 - lx0 > 300, "{:?}", layout.legend);
        assert!(dark_pixels(&r, layout.legend) > 200);
        // The group swatches carry the group colours.
        let row_mid = (ly0 + ly1) / 2;
        let swatch_a = (lx0..lx0 + 22).map(|x| r.get(x as i64, row_mid as i64));
        assert!(swatch_a.clone().all(|c| c == Some(GROUP_COLOURS[0])));
        // The title's text is there, the band between title and plot is not blank either
        // (segment names).
        assert!(dark_pixels(&r, (0, 0, WIDTH as i32, 30)) > 50);
    }

    #[test]
    fn the_gait_png_is_the_size_asked_and_grows_with_the_feet() {
        let trace = synthetic_trace();
        let path = scratch("gait-size.png");
        let (w, h) = gait_diagram_png(&trace, &groups(), &[], "four feet", &path).unwrap();
        let decoder =
            png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
        let info = decoder.read_info().unwrap().info().clone();
        assert_eq!((info.width as usize, info.height as usize), (w, h));
        assert_eq!(w, WIDTH as usize);
        let mut six = trace.clone();
        six.contact.extend(trace.contact[..2].iter().cloned());
        six.feet.extend(["a", "b"].map(String::from));
        let (_, h6) = gait_diagram_png(&six, &groups(), &[], "six feet", &path).unwrap();
        // Two more rows in each of the two panels.
        assert_eq!(h6 - h, 2 * 2 * STANCE_ROW_H as usize);
        std::fs::remove_file(&path).ok();
    }

    #[test]
    fn velocity_panels_draw_command_and_measurement_at_their_values() {
        let trace = synthetic_trace();
        let path = scratch("velocity.png");
        let (r, layout) = draw_velocity_tracking(&trace, "tracking", &path).unwrap();
        assert_eq!(layout.panels.len(), 3);
        let vx = &layout.panels[0];
        // vx values span -0.4 .. 0.5: a 12 % margin of 0.9 either side.
        assert!((vx.y.0 - (-0.4 - 0.108)).abs() < 1e-9, "{:?}", vx.y);
        assert!((vx.y.1 - (0.5 + 0.108)).abs() < 1e-9, "{:?}", vx.y);
        for (t, command) in [(1.5, 0.5), (3.5, -0.3)] {
            let (x, y_cmd) = to_px(vx, t, command);
            let (_, y_meas) = to_px(vx, t, command - 0.1);
            let near = |y: i64, c: Rgb| (y - 2..=y + 2).any(|yy| r.get(x, yy) == Some(c));
            assert!(near(y_cmd, COMMAND), "command at t {t}");
            assert!(near(y_meas, MEASURED), "measured at t {t}");
            // Between the two lines: background.
            let y_mid = (y_cmd + y_meas) / 2;
            assert_eq!(r.get(x, y_mid), Some(PAPER), "t {t}");
        }
        // The discarded start of "backward" (2.0 .. 2.5 s) is shaded.
        let (x, y) = to_px(vx, 2.3, 0.3);
        assert_eq!(r.get(x, y), Some(DISCARDED));
        // The panels stack top to bottom with the same horizontal extent.
        for w in layout.panels.windows(2) {
            assert_eq!(w[0].x_px, w[1].x_px);
            assert!(w[0].y_px.end < w[1].y_px.start);
        }
        assert!(dark_pixels(&r, layout.legend) > 150);
        assert!(layout.legend.3 <= r.height() as i32);
    }

    #[test]
    fn rows_keep_groups_together() {
        assert_eq!(
            row_order(6, &[vec![0, 4, 2], vec![3, 1, 5]]),
            [0, 4, 2, 3, 1, 5]
        );
        assert_eq!(row_order(3, &[vec![2, 9]]), [2, 0, 1]);
        assert_eq!(row_order(2, &[]), [0, 1]);
    }

    #[test]
    fn tick_decimals_follow_the_step() {
        // Steps of 1, 2 or 5 x 10^k: 0..16 s in at most 16 labels is a step of 1 or 2 s.
        assert_eq!(tick_decimals((0.0, 16.0), 16), 0);
        assert_eq!(tick_decimals((0.0, 8.0), 16), 0);
        // 1 .. 3 s: steps of 0.1 or 0.2 s.
        assert_eq!(tick_decimals((1.0, 3.0), 16), 1);
        // A 0.06-wide range in at most 8 labels: steps of 0.01.
        assert_eq!(tick_decimals((-0.03, 0.03), 8), 2);
    }
}
