//! A capsule (segment a-b swept by a radius) against the terrain surface. The distance from a
//! segment to a triangulated surface has its local minima at the segment's ends (a ball
//! each), or at an interior segment point facing a ridge edge or a peak vertex; a segment
//! parallel to a face touches it along a line whose ends the two balls already report.

use super::contacts::{ContactSet, SurfaceContact};
use super::sphere::ball_contacts;
use super::surface::{Surface, V3, Window};

/// Parameters (s, t) of the closest points p0 + s u and q0 + t v of two lines, None when the
/// lines are (nearly) parallel.
#[inline]
pub(crate) fn line_closest(p0: &V3, u: &V3, q0: &V3, v: &V3) -> Option<(f64, f64)> {
    let w0 = p0 - q0;
    let (a, b, c) = (u.dot(u), u.dot(v), v.dot(v));
    let (d, e) = (u.dot(&w0), v.dot(&w0));
    let den = a * c - b * b;
    if den <= 1e-12 * a * c {
        return None;
    }
    Some(((b * e - c * d) / den, (a * e - b * d) / den))
}

/// Splits segment a + t (b - a), 0 <= t < 1, into pieces about one grid cell long, and calls
/// `visit(window, t0, t1)` for each piece whose window (its box widened by `reach`) holds
/// ground that high: a long, slanted capsule or box edge only pays for the cells along it.
/// The window under segment p-q widened by `reach`, if any ground in it rises to within
/// `reach` of the segment's lower end (the same test as the pre-filter's).
fn ground_near_segment(s: &Surface, p: &V3, q: &V3, reach: f64) -> Option<Window> {
    let w = s.window(
        p.x.min(q.x) - reach,
        p.x.max(q.x) + reach,
        p.y.min(q.y) - reach,
        p.y.max(q.y) + reach,
    )?;
    (p.z.min(q.z) - reach <= s.max_height(&w)).then_some(w)
}

pub(crate) fn for_pieces(
    s: &Surface,
    a: &V3,
    b: &V3,
    reach: f64,
    mut visit: impl FnMut(&Window, f64, f64),
) {
    let u = b - a;
    let n = ((u.xy().norm() / s.cell()).ceil() as usize).clamp(1, 64);
    for k in 0..n {
        let (t0, t1) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
        if let Some(w) = ground_near_segment(s, &(a + u * t0), &(a + u * t1), reach) {
            visit(&w, t0, t1);
        }
    }
}

pub(crate) fn capsule_contacts(
    s: &Surface,
    a: &V3,
    b: &V3,
    radius: f64,
    margin: f64,
    out: &mut ContactSet,
) {
    let reach = radius + margin;
    ball_contacts(s, a, radius, margin, out);
    ball_contacts(s, b, radius, margin, out);
    let u = b - a;
    let uu = u.norm_squared();
    if uu < 1e-24 {
        return;
    }
    for_pieces(s, a, b, reach, |w, t0, t1| {
        // Interior segment points (of this piece) against peak vertices.
        for (r, c) in w.samples() {
            let q = s.vertex(r, c);
            let t = (q - a).dot(&u) / uu;
            if t <= 0.0 || t >= 1.0 || t < t0 || t >= t1 {
                continue;
            }
            let v = a + u * t - q;
            let len = v.norm();
            if len - radius >= margin || len < 1e-12 {
                continue;
            }
            if s.vertex_owns(r, c, &q, &v) {
                out.push(SurfaceContact::at(q, v / len, len - radius));
            }
        }
        // Interior segment points against ridge edges.
        for (kind, r, c) in w.edges() {
            let Some((e0, e1)) = s.edge(kind, r, c) else {
                continue;
            };
            let d = e1 - e0;
            let Some((ts, te)) = line_closest(a, &u, &e0, &d) else {
                continue;
            };
            if ts <= 0.0 || ts >= 1.0 || ts < t0 || ts >= t1 || te <= 0.0 || te >= 1.0 {
                continue;
            }
            let q = e0 + d * te;
            let v = a + u * ts - q;
            let len = v.norm();
            if len - radius >= margin || len < 1e-12 {
                continue;
            }
            if s.edge_owns(kind, r, c, &e0, &v) {
                out.push(SurfaceContact::at(q, v / len, len - radius));
            }
        }
    });
}
