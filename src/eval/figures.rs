//! The evaluation's figures as PNGs: a gait diagram (stance bars per foot over time, like the
//! paper's figure) and commanded-versus-measured velocity tracking.

use std::path::Path;

use super::gait_eval::GaitTrace;
use crate::plot::{Axes, Canvas, PlotError, Rgb, text_height, text_width};

const PAPER: Rgb = [255, 255, 255];
const INK: Rgb = [40, 40, 48];
const FAINT: Rgb = [222, 224, 230];
const DISCARDED: Rgb = [238, 238, 240];
const FALL: Rgb = [214, 39, 40];
/// Stance colour per gait group (dark, distinct); feet outside every group use the last.
const GROUP_INK: [Rgb; 5] = [
    [31, 56, 120],
    [150, 52, 30],
    [30, 110, 60],
    [110, 40, 120],
    [60, 60, 60],
];
const COMMAND: Rgb = [20, 20, 20];
const MEASURED: Rgb = [31, 119, 180];

fn group_of(foot: usize, groups: &[Vec<usize>]) -> usize {
    groups
        .iter()
        .position(|g| g.contains(&foot))
        .unwrap_or(GROUP_INK.len() - 1)
        .min(GROUP_INK.len() - 1)
}

/// Segment names for labels: "FORWARD" etc.
fn label(name: &str) -> String {
    name.replace('_', " ").to_uppercase()
}

/// Greys out each segment's discarded start and draws the boundaries and names above.
fn segments(c: &mut Canvas, a: &Axes, trace: &GaitTrace, names: bool) {
    let dt = trace.dt;
    for (name, start, measured, end) in &trace.segments {
        let (x0, x1) = (a.px(*start as f64 * dt), a.px(*measured as f64 * dt));
        let (x0, x1) = (x0.round() as usize, x1.round() as usize);
        if x1 > x0 {
            c.fill_rect(x0 + 1, a.top + 1, x1 - x0, a.h - 2, DISCARDED);
        }
        if *start > 0 {
            c.vline(x0, a.top, a.bottom(), INK);
        }
        if names {
            let xe = a.px(*end as f64 * dt).round() as usize;
            let text = label(name);
            let mid = (x0 + xe) / 2;
            if text_width(&text, 1) + 4 < xe.saturating_sub(x0) {
                c.text_centred(&text, mid, a.top - 8, 1, INK);
            }
        }
    }
}

/// Draws the title (first line large, further lines small); returns the height used.
fn title_block(c: &mut Canvas, title: &str) -> usize {
    let mut y = 12;
    for (i, line) in title.lines().enumerate() {
        let scale = if i == 0 { 2 } else { 1 };
        c.text(&line.to_uppercase(), 16, y, scale, INK);
        y += text_height(scale) + 6;
    }
    y
}

/// A foot's display name: upper case, without a `_foot` suffix.
fn foot_label(name: &str) -> String {
    let upper = name.to_uppercase();
    upper.strip_suffix("_FOOT").unwrap_or(&upper).to_string()
}

fn falls(c: &mut Canvas, a: &Axes, trace: &GaitTrace) {
    for &k in &trace.falls {
        let x = a.px((k + 1) as f64 * trace.dt).round() as usize;
        for dx in 0..2 {
            c.vline(x + dx, a.top, a.bottom(), FALL);
        }
    }
}

/// One stance-bar panel: a row per foot, `[t0, t1]` seconds.
fn stance_panel(
    c: &mut Canvas,
    a: &Axes,
    trace: &GaitTrace,
    groups: &[Vec<usize>],
    show_segments: bool,
) {
    a.frame(c, PAPER, INK);
    if show_segments {
        segments(c, a, trace, true);
    }
    a.x_ticks(c, 16, Some(FAINT), INK);
    let feet = trace.contact.len();
    let row_h = a.h as f64 / feet as f64;
    let dt = trace.dt;
    for (i, series) in trace.contact.iter().enumerate() {
        let y0 = a.top as f64 + i as f64 * row_h;
        let bar_top = (y0 + 0.18 * row_h).round() as usize;
        let bar_h = ((0.64 * row_h).round() as usize).max(1);
        let colour = GROUP_INK[group_of(i, groups)];
        let mut k = 0;
        while k < series.len() {
            if !series[k] {
                k += 1;
                continue;
            }
            let run = k;
            while k < series.len() && series[k] {
                k += 1;
            }
            let (t0, t1) = (run as f64 * dt, k as f64 * dt);
            if t1 < a.x.0 || t0 > a.x.1 {
                continue;
            }
            let x0 = a.px(t0.max(a.x.0)).round() as usize;
            let x1 = a.px(t1.min(a.x.1)).round() as usize;
            c.fill_rect(x0, bar_top, (x1 - x0).max(1), bar_h, colour);
        }
        if i > 0 {
            c.dashed_hline(a.left + 1, a.right() - 1, y0.round() as usize, 2, 3, FAINT);
        }
        let name = trace.feet.get(i).map_or(String::new(), |n| foot_label(n));
        let cy = (y0 + row_h / 2.0).round() as usize;
        c.text_right(
            &name,
            a.left - 10,
            cy.saturating_sub(text_height(2) / 2),
            2,
            colour,
        );
    }
    falls(c, a, trace);
    // Frame again on top of the bars.
    c.hline(a.left, a.right(), a.top, INK);
    c.hline(a.left, a.right(), a.bottom(), INK);
    c.vline(a.left, a.top, a.bottom(), INK);
    c.vline(a.right(), a.top, a.bottom(), INK);
}

/// The gait diagram: the whole evaluation (segments named, discarded starts greyed, falls in
/// red) and below it a close-up of two seconds of the first measured window. Stance is dark,
/// coloured by gait group; one row per foot, labelled with its name. `group_names` label the
/// groups in the legend (may be empty); `title` may hold several lines (the first is large).
/// Returns the image size.
pub fn gait_diagram_png(
    trace: &GaitTrace,
    groups: &[Vec<usize>],
    group_names: &[String],
    title: &str,
    path: &Path,
) -> Result<(usize, usize), PlotError> {
    let feet = trace.contact.len().max(1);
    let left = 90;
    let plot_w = 1080;
    let row_h = 26;
    let top = 36 + 12 * title.lines().count();
    let panel_h = feet * row_h;
    let gap = 70;
    let w = left + plot_w + 30;
    let h = top + 2 * panel_h + gap + 76;
    let mut c = Canvas::new(w, h, PAPER);
    title_block(&mut c, title);
    let t_end = trace.time.last().copied().unwrap_or(1.0).max(trace.dt);
    let full = Axes {
        left,
        top,
        w: plot_w,
        h: panel_h,
        x: (0.0, t_end),
        y: (0.0, 1.0),
    };
    stance_panel(&mut c, &full, trace, groups, true);
    // Close-up: 2 s from the first measured sample.
    let z0 = trace
        .segments
        .first()
        .map_or(0.0, |s| s.2 as f64 * trace.dt);
    let z1 = (z0 + 2.0).min(t_end);
    let zoom = Axes {
        top: top + panel_h + gap,
        x: (z0, z1.max(z0 + trace.dt)),
        ..full
    };
    stance_panel(&mut c, &zoom, trace, groups, false);
    let first = trace.segments.first().map_or("", |s| s.0.as_str());
    c.text(
        &format!("CLOSE-UP: {z0:.1} - {z1:.1} S ({})", label(first)),
        left,
        zoom.top - 16,
        1,
        INK,
    );
    // Axis label and legend.
    let ly = zoom.bottom() + 34;
    c.text_centred("TIME [S]", left + plot_w / 2, ly, 1, INK);
    let mut x = left;
    let ly = ly + 16;
    c.text("STANCE (DARK):", x, ly, 1, INK);
    x += text_width("STANCE (DARK):", 1) + 10;
    for (g, members) in groups.iter().enumerate() {
        let colour = GROUP_INK[g.min(GROUP_INK.len() - 1)];
        c.fill_rect(x, ly, 14, 7, colour);
        x += 20;
        let feet: Vec<String> = members
            .iter()
            .map(|&i| trace.feet.get(i).map_or(String::new(), |n| foot_label(n)))
            .collect();
        let text = match group_names.get(g) {
            Some(name) => format!("{} ({})", name.to_uppercase(), feet.join(" ")),
            None => feet.join(" "),
        };
        c.text(&text, x, ly, 1, colour);
        x += text_width(&text, 1) + 18;
    }
    c.fill_rect(x, ly, 14, 7, DISCARDED);
    x += 20;
    c.text("DISCARDED TRANSIENT", x, ly, 1, INK);
    x += text_width("DISCARDED TRANSIENT", 1) + 18;
    if !trace.falls.is_empty() {
        c.fill_rect(x, ly, 3, 7, FALL);
        c.text("FALL", x + 8, ly, 1, FALL);
    }
    c.write_png(path)?;
    Ok((w, h))
}

/// Velocity tracking: commanded (thin black staircase) versus measured (blue) vx, vy and yaw rate
/// over the whole evaluation, one panel each, segments named and discarded starts greyed.
pub fn velocity_tracking_png(
    trace: &GaitTrace,
    title: &str,
    path: &Path,
) -> Result<(usize, usize), PlotError> {
    let left = 90;
    let plot_w = 1080;
    let panel_h = 150;
    let gap = 46;
    let top = 46 + 12 * title.lines().count();
    let w = left + plot_w + 30;
    let h = top + 3 * panel_h + 2 * gap + 74;
    let mut c = Canvas::new(w, h, PAPER);
    title_block(&mut c, title);
    let t_end = trace.time.last().copied().unwrap_or(1.0).max(trace.dt);
    let names = ["VX [M/S]", "VY [M/S]", "YAW RATE [RAD/S]"];
    for (k, name) in names.iter().enumerate() {
        let cmd: Vec<f64> = trace.command.iter().map(|v| v[k]).collect();
        let meas: Vec<f64> = trace.measured.iter().map(|v| v[k]).collect();
        let finite = cmd.iter().chain(&meas).copied().filter(|v| v.is_finite());
        let (lo, hi) = finite.fold((-0.1f64, 0.1f64), |(l, h), v| (l.min(v), h.max(v)));
        // Symmetric-ish padding, never absurd: a blown-up state is clamped at the edge.
        let (lo, hi) = (lo.max(-3.0), hi.min(3.0));
        let pad = 0.12 * (hi - lo);
        let a = Axes {
            left,
            top: top + k * (panel_h + gap),
            w: plot_w,
            h: panel_h,
            x: (0.0, t_end),
            y: (lo - pad, hi + pad),
        };
        a.frame(&mut c, PAPER, INK);
        segments(&mut c, &a, trace, k == 0);
        a.x_ticks(&mut c, 16, Some(FAINT), INK);
        a.y_ticks(&mut c, 5, Some(FAINT), INK);
        if a.y.0 < 0.0 && a.y.1 > 0.0 {
            let y0 = a.py(0.0).round() as usize;
            c.hline(a.left + 1, a.right() - 1, y0, [170, 170, 178]);
        }
        // Sample k holds over [k dt, (k + 1) dt]; draw at the end of the step.
        let xs: Vec<f64> = trace.time.clone();
        a.polyline(&mut c, &xs, &meas, 2, MEASURED);
        a.steps(&mut c, &xs, &cmd, 1, COMMAND);
        falls(&mut c, &a, trace);
        c.text(name, a.left + 6, a.top + 6, 1, INK);
        // Frame on top.
        c.hline(a.left, a.right(), a.top, INK);
        c.hline(a.left, a.right(), a.bottom(), INK);
        c.vline(a.left, a.top, a.bottom(), INK);
        c.vline(a.right(), a.top, a.bottom(), INK);
    }
    let ly = top + 3 * panel_h + 2 * gap + 30;
    c.text_centred("TIME [S]", left + plot_w / 2, ly, 1, INK);
    let ly = ly + 16;
    let mut x = left;
    c.fill_rect(x, ly + 3, 18, 1, COMMAND);
    c.text("COMMAND", x + 24, ly, 1, INK);
    x += 24 + text_width("COMMAND", 1) + 20;
    c.fill_rect(x, ly + 2, 18, 3, MEASURED);
    c.text("MEASURED (YAW FRAME)", x + 24, ly, 1, INK);
    x += 24 + text_width("MEASURED (YAW FRAME)", 1) + 20;
    c.fill_rect(x, ly, 14, 7, DISCARDED);
    c.text("DISCARDED TRANSIENT", x + 20, ly, 1, INK);
    x += 20 + text_width("DISCARDED TRANSIENT", 1) + 20;
    if !trace.falls.is_empty() {
        c.fill_rect(x, ly, 3, 7, FALL);
        c.text("FALL", x + 8, ly, 1, FALL);
    }
    c.write_png(path)?;
    Ok((w, h))
}
