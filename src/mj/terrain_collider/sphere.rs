//! A sphere (and, with radius 0, a point) against the terrain surface: one contact per
//! surface feature whose Voronoi region holds the centre. See `docs/terrain.md`, "Exact
//! terrain contacts".

use super::contacts::{ContactSet, SurfaceContact};
use super::surface::{Surface, V3, Window, face_normal, footprint_contains};

/// Contacts of a ball of `radius` centred at `p` (heightfield frame) closer than `margin`.
/// `depth_limit` bounds how far below a face's plane the centre may be and still be pushed
/// out by a face it projects onto; a centre under a face (straight below it) always is.
pub(crate) fn ball_contacts(
    s: &Surface,
    p: &V3,
    radius: f64,
    margin: f64,
    depth_limit: f64,
    out: &mut ContactSet,
) {
    let reach = (radius + margin).max(depth_limit);
    let Some(w) = s.window(p.x - reach, p.x + reach, p.y - reach, p.y + reach) else {
        return;
    };
    if p.z - radius - margin > s.max_height(&w) {
        return;
    }
    ball_contacts_in(s, &w, p, radius, margin, depth_limit, out);
}

/// As [`ball_contacts`], over a window the caller already chose (it must cover the ball).
pub(crate) fn ball_contacts_in(
    s: &Surface,
    w: &Window,
    p: &V3,
    radius: f64,
    margin: f64,
    depth_limit: f64,
    out: &mut ContactSet,
) {
    let reach = radius + margin;
    // Faces: the centre's projection on the face's plane lies on the face, or the centre is
    // under the face (a valley's two faces both project a point under them outward). A centre
    // above a face's plane touches that face; one below several planes leaves through the
    // nearest only, its shortest way out.
    let mut inside: Option<SurfaceContact> = None;
    for (r, c) in w.cells() {
        for t in s.cell_triangles(r, c) {
            let n = face_normal(&t);
            let h = (p - t[0]).dot(&n);
            let dist = h - radius;
            if dist >= margin {
                continue;
            }
            let q = p - n * h;
            let projects = h >= -depth_limit && footprint_contains(&t, &q);
            if !(projects || (h < 0.0 && footprint_contains(&t, p))) {
                continue;
            }
            let contact = SurfaceContact::at(q, n, dist);
            if h >= 0.0 {
                out.push(contact);
            } else if inside.is_none_or(|o| dist > o.dist) {
                inside = Some(contact);
            }
        }
    }
    if let Some(c) = inside {
        out.push(c);
    }
    // Ridge edges.
    for (kind, r, c) in w.edges() {
        let Some((a, b)) = s.edge(kind, r, c) else {
            continue;
        };
        let d = b - a;
        let t = (p - a).dot(&d) / d.norm_squared();
        if t <= 0.0 || t >= 1.0 {
            continue;
        }
        let q = a + d * t;
        let v = p - q;
        let len = v.norm();
        if len - radius >= margin || len < 1e-12 || len > reach {
            continue;
        }
        if s.edge_owns(kind, r, c, &a, &v) {
            out.push(SurfaceContact::at(q, v / len, len - radius));
        }
    }
    // Peak vertices.
    for (r, c) in w.samples() {
        let q = s.vertex(r, c);
        let v = p - q;
        let len = v.norm();
        if len - radius >= margin || len < 1e-12 {
            continue;
        }
        if s.vertex_owns(r, c, &q, &v) {
            out.push(SurfaceContact::at(q, v / len, len - radius));
        }
    }
}
