//! i_e, the terrain height scan: one value per point of the terrain's `[scan]` grid, around the
//! base in its yaw frame (17 x 11 = 187 points by default), in the scan's mode
//! (`docs/observations.md`), with sensor noise on the actor's copy.

use super::{ObsInput, ObsShape, ObsWriter};

pub(super) const NAME: &str = "height_scan";

/// `height[x,y]` per scan point (m in the yaw frame), with as few decimals as tell the points
/// apart (one for the default 0.1 m grid).
pub(super) fn slots(shape: &ObsShape) -> Vec<String> {
    let points = shape.scan.points();
    let exact_at = |decimals: usize| {
        points.iter().flatten().all(|&v| {
            let text = format!("{v:.decimals$}");
            text.parse::<f64>()
                .is_ok_and(|back| (back - v).abs() < 1e-9)
        })
    };
    let decimals = (1..=4).find(|&d| exact_at(d)).unwrap_or(4);
    points
        .iter()
        .map(|[x, y]| format!("height[{x:.decimals$},{y:.decimals$}]"))
        .collect()
}

pub(super) fn write(x: &ObsInput, w: &mut ObsWriter) {
    let s = x.state;
    let noise = x.noise_level * x.cfg.noise_height;
    w.put_filled(x.scan.len(), noise, |out| {
        x.scan.scan(x.ground, s.base_pos, s.yaw, out)
    });
}
