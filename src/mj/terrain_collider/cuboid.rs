//! A box against the terrain surface, by feature pairs: box corners against the surface (as
//! points), terrain peaks and ridge points inside the box against the box face they are
//! closest to, and box edges crossing terrain ridge edges. Flat terrain features never pair
//! with a box face, so a box resting on flat ground gets its four corner contacts only.

use nalgebra::Matrix3;

use super::capsule::{for_pieces, line_closest};
use super::contacts::{ContactSet, SurfaceContact};
use super::sphere::ball_contacts;
use super::surface::{Surface, V3, Window};

/// `center` and `axes` (columns: the box's x, y, z) in the heightfield frame; `half` the
/// half-sizes.
pub(crate) fn box_contacts(
    s: &Surface,
    center: &V3,
    axes: &Matrix3<f64>,
    half: &V3,
    margin: f64,
    out: &mut ContactSet,
) {
    let ext = V3::from_fn(|j, _| (0..3).map(|i| axes[(j, i)].abs() * half[i]).sum::<f64>());
    // How deep a feature may sit inside the box and still push it out: anything up to the
    // box's full size (a corner, the box's thickness).
    let depth_limit = 2.0 * half.max();
    let reach = margin;
    let Some(w) = s.window(
        center.x - ext.x - reach,
        center.x + ext.x + reach,
        center.y - ext.y - reach,
        center.y + ext.y + reach,
    ) else {
        return;
    };
    if center.z - ext.z - margin > s.max_height(&w) {
        return;
    }
    let corner = |k: usize| -> V3 {
        let sign = |bit: usize| if k >> bit & 1 == 1 { 1.0 } else { -1.0 };
        center + axes * V3::new(sign(0) * half.x, sign(1) * half.y, sign(2) * half.z)
    };
    // Corners as points.
    for k in 0..8 {
        let p = corner(k);
        if p.z - margin > s.max_height(&w) {
            continue;
        }
        ball_contacts(s, &p, 0.0, margin, out);
    }
    terrain_points_in_box(s, &w, center, axes, half, margin, true, out);
    edge_crossings(s, &corner, axes, margin, depth_limit, out);
    if out.len() == 0 {
        // Rough ground can poke into a box where no terrain feature is the ground's local
        // support along any box face (a steep cone inside a tilted box): push each point
        // inside out through the box's nearest face rather than miss the penetration.
        terrain_points_in_box(s, &w, center, axes, half, margin, false, out);
    }
}

/// Terrain vertices within `margin` of the box, each against the face whose plane is nearest
/// among those it supports the box through (with `supported`; otherwise among all faces,
/// for vertices inside the box).
#[allow(clippy::too_many_arguments)]
fn terrain_points_in_box(
    s: &Surface,
    w: &Window,
    center: &V3,
    axes: &Matrix3<f64>,
    half: &V3,
    margin: f64,
    supported: bool,
    out: &mut ContactSet,
) {
    for (r, c) in w.samples() {
        let v = s.vertex(r, c);
        let local = axes.transpose() * (v - center);
        if (0..3).any(|i| local[i].abs() > half[i] + margin) {
            continue;
        }
        let mut best: Option<SurfaceContact> = None;
        for i in 0..3 {
            for sign in [-1.0, 1.0] {
                // Face outward normal f; the contact normal, terrain to box, is -f.
                let n = -(axes.column(i) * sign);
                if n.z <= 0.0 {
                    continue;
                }
                let inside_face = (0..3).all(|j| j == i || local[j].abs() <= half[j]);
                let dist = sign * local[i] - half[i];
                if !inside_face || dist >= margin || dist < -2.0 * half[i] {
                    continue;
                }
                // Near the box, a vertex must be the ground's local support along n. Inside
                // it, any vertex off a plane square to n pushes back: were the test the same,
                // a tilting box would lose the contact while still penetrating.
                let holds = match (supported, dist < 0.0) {
                    (_, false) => s.vertex_supports(r, c, &v, &n),
                    (true, true) => s.vertex_bends(r, c, &v, &n),
                    (false, true) => true,
                };
                if !holds {
                    continue;
                }
                if best.is_none_or(|b| dist > b.dist) {
                    best = Some(SurfaceContact::at(v, n, dist));
                }
            }
        }
        if let Some(b) = best {
            out.push(b);
        }
    }
}

/// Box edges crossing terrain ridge edges: the common perpendicular of the two segments, where
/// each segment is its side's local support along it.
fn edge_crossings(
    s: &Surface,
    corner: &dyn Fn(usize) -> V3,
    axes: &Matrix3<f64>,
    margin: f64,
    depth_limit: f64,
    out: &mut ContactSet,
) {
    for axis in 0..3 {
        let (j, k) = ((axis + 1) % 3, (axis + 2) % 3);
        for sj in [0usize, 1] {
            for sk in [0usize, 1] {
                let start = (sj << j) | (sk << k);
                let p0 = corner(start);
                let p1 = corner(start | 1 << axis);
                // Outward normals of the two faces that meet at this edge.
                let sign = |bit: usize| if bit == 1 { 1.0 } else { -1.0 };
                let f1: V3 = axes.column(j) * sign(sj);
                let f2: V3 = axes.column(k) * sign(sk);
                let u = p1 - p0;
                for_pieces(s, &p0, &p1, margin, |w, t0, t1| {
                    let edge = BoxEdge {
                        p0,
                        u,
                        faces: [f1, f2],
                    };
                    vertices_near_edge(s, w, &edge, (t0, t1), margin, out);
                    for (kind, r, c) in w.edges() {
                        let Some((e0, e1)) = s.edge(kind, r, c) else {
                            continue;
                        };
                        let d = e1 - e0;
                        let Some((ts, te)) = line_closest(&p0, &u, &e0, &d) else {
                            continue;
                        };
                        if ts <= 0.0 || ts >= 1.0 || ts < t0 || ts >= t1 || te <= 0.0 || te >= 1.0 {
                            continue;
                        }
                        let mut n = u.cross(&d);
                        let len = n.norm();
                        if len < 1e-12 * u.norm() * d.norm() {
                            continue;
                        }
                        n /= len;
                        if n.z < 0.0 {
                            n = -n;
                        }
                        if n.z < 1e-9 {
                            continue;
                        }
                        let q = e0 + d * te;
                        let dist = (p0 + u * ts - q).dot(&n);
                        if dist >= margin || dist < -depth_limit {
                            continue;
                        }
                        // The box edge is the box's support along -n, the terrain edge the
                        // terrain's along +n.
                        if n.dot(&f1) > 1e-9 || n.dot(&f2) > 1e-9 {
                            continue;
                        }
                        if s.edge_supports(kind, r, c, &e0, &n) {
                            out.push(SurfaceContact::at(q, n, dist));
                        }
                    }
                });
            }
        }
    }
}

/// A box edge p0 + t u (0 < t < 1) with the outward normals of the two faces meeting there.
struct BoxEdge {
    p0: V3,
    u: V3,
    faces: [V3; 2],
}

/// Terrain vertices within `margin` of the piece [t0, t1) of a box edge, along a direction
/// both the vertex and the edge are their side's support in.
fn vertices_near_edge(
    s: &Surface,
    w: &Window,
    edge: &BoxEdge,
    (t0, t1): (f64, f64),
    margin: f64,
    out: &mut ContactSet,
) {
    let (p0, u) = (&edge.p0, &edge.u);
    let uu = u.norm_squared();
    for (r, c) in w.samples() {
        let v = s.vertex(r, c);
        let t = (v - p0).dot(u) / uu;
        if t <= 0.0 || t >= 1.0 || t < t0 || t >= t1 {
            continue;
        }
        let gap = p0 + u * t - v;
        let dist = gap.norm();
        if dist >= margin || dist < 1e-12 {
            continue;
        }
        let n = gap / dist;
        let edge_supports = edge.faces.iter().all(|f| n.dot(f) <= 1e-9);
        if n.z > 0.0 && edge_supports && s.vertex_supports(r, c, &v, &n) {
            out.push(SurfaceContact::at(v, n, dist));
        }
    }
}
