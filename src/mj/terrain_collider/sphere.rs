//! A sphere (and, with radius 0, a point) against the terrain surface: one contact per
//! surface feature whose Voronoi region holds the centre. See `docs/terrain.md`, "Exact
//! terrain contacts".

use super::contacts::{ContactSet, SurfaceContact};
use super::surface::{Surface, V3, Window, face_normal, footprint_contains};

/// Contacts of a ball of `radius` centred at `p` (heightfield frame) closer than `margin`.
pub(crate) fn ball_contacts(s: &Surface, p: &V3, radius: f64, margin: f64, out: &mut ContactSet) {
    let reach = radius + margin;
    let Some(w) = s.window(p.x - reach, p.x + reach, p.y - reach, p.y + reach) else {
        return;
    };
    if p.z - reach > s.max_height(&w) {
        return;
    }
    ball_contacts_in(s, &w, p, radius, margin, out);
}

/// As [`ball_contacts`], over the ball's window.
fn ball_contacts_in(
    s: &Surface,
    w: &Window,
    p: &V3,
    radius: f64,
    margin: f64,
    out: &mut ContactSet,
) {
    let reach = radius + margin;
    // A centre inside the ground leaves it the shortest way, one contact.
    if let Some(under) = s.height_under(p)
        && p.z < under
    {
        if let Some(c) = shortest_exit(s, p, under - p.z) {
            out.push(SurfaceContact {
                dist: c.dist - radius,
                ..c
            });
        }
        return;
    }
    // Faces whose plane the centre lies over, projecting onto the face.
    for (r, c) in w.cells() {
        for t in s.cell_triangles(r, c) {
            let n = face_normal(&t);
            let h = (p - t[0]).dot(&n);
            if h < 0.0 || h - radius >= margin {
                continue;
            }
            let q = p - n * h;
            if footprint_contains(&t, &q) {
                out.push(SurfaceContact::at(q, n, h - radius));
            }
        }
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
        if len >= reach || len < 1e-12 {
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
        if len >= reach || len < 1e-12 {
            continue;
        }
        if s.vertex_owns(r, c, &q, &v) {
            out.push(SurfaceContact::at(q, v / len, len - radius));
        }
    }
}

/// The nearest face point to `p`, a point `depth` under the surface: among the faces within
/// that distance that p projects onto, the one whose plane is nearest (the contact's `dist`
/// is minus that distance). With none (a point under a valley projects off both its faces),
/// the face straight above.
fn shortest_exit(s: &Surface, p: &V3, depth: f64) -> Option<SurfaceContact> {
    let w = s.window(p.x - depth, p.x + depth, p.y - depth, p.y + depth)?;
    let mut best: Option<SurfaceContact> = None;
    let mut above: Option<SurfaceContact> = None;
    for (r, c) in w.cells() {
        for t in s.cell_triangles(r, c) {
            let n = face_normal(&t);
            let h = (p - t[0]).dot(&n);
            if h >= 0.0 {
                continue;
            }
            let q = p - n * h;
            let contact = SurfaceContact::at(q, n, h);
            if footprint_contains(&t, &q) && best.is_none_or(|b| h > b.dist) {
                best = Some(contact);
            }
            if above.is_none() && footprint_contains(&t, p) {
                above = Some(contact);
            }
        }
    }
    best.or(above)
}
