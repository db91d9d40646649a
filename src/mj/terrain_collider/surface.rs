//! The heightfield as the terrain collider sees it: a triangulated surface over a regular grid,
//! in the heightfield geom's own frame, with the features (faces, edges, vertices) whose
//! Voronoi regions decide which contacts are real. See `docs/terrain.md`, "Exact terrain
//! contacts", for the rules.

use nalgebra::Vector3;

pub(crate) type V3 = Vector3<f64>;

/// A read-only view of one heightfield: samples `data[r * ncol + c]` in [0, 1] scaled by
/// `size[2]`, x = dx c - size[0], y = dy r - size[1]; the solid reaches down to -size[3].
pub(crate) struct Surface<'a> {
    data: &'a [f32],
    nrow: usize,
    ncol: usize,
    half_x: f64,
    half_y: f64,
    scale_z: f64,
    dx: f64,
    dy: f64,
}

/// Inclusive sample index ranges of a window of the grid.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Window {
    pub r0: usize,
    pub r1: usize,
    pub c0: usize,
    pub c1: usize,
}

/// The three edge families of the triangulation, each starting at sample (r, c): along x to
/// (r, c+1), along y to (r+1, c), and the cell diagonal to (r+1, c+1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum EdgeKind {
    X,
    Y,
    Diagonal,
}

impl EdgeKind {
    pub const ALL: [EdgeKind; 3] = [EdgeKind::X, EdgeKind::Y, EdgeKind::Diagonal];

    fn end(self, r: usize, c: usize) -> (usize, usize) {
        match self {
            EdgeKind::X => (r, c + 1),
            EdgeKind::Y => (r + 1, c),
            EdgeKind::Diagonal => (r + 1, c + 1),
        }
    }
}

/// Slope below which a bend between features counts as flat: heights are single-precision
/// samples, so a plane stored in the grid bends by up to ~1e-7 m over a cell (relative 1e-6).
const FLAT: f64 = 1e-5;

/// Sample offsets of the six neighbours every interior vertex is joined to.
const NEIGHBOURS: [(isize, isize); 6] = [(0, 1), (0, -1), (1, 0), (-1, 0), (1, 1), (-1, -1)];

impl<'a> Surface<'a> {
    /// None for a grid too small to hold a cell.
    pub fn new(data: &'a [f32], nrow: usize, ncol: usize, size: [f64; 4]) -> Option<Self> {
        if nrow < 2 || ncol < 2 || data.len() < nrow * ncol {
            return None;
        }
        Some(Surface {
            data,
            nrow,
            ncol,
            half_x: size[0],
            half_y: size[1],
            scale_z: size[2],
            dx: 2.0 * size[0] / (ncol - 1) as f64,
            dy: 2.0 * size[1] / (nrow - 1) as f64,
        })
    }

    #[inline]
    pub fn vertex(&self, r: usize, c: usize) -> V3 {
        V3::new(
            self.dx * c as f64 - self.half_x,
            self.dy * r as f64 - self.half_y,
            f64::from(self.data[r * self.ncol + c]) * self.scale_z,
        )
    }

    /// The samples spanning the box [x0, x1] x [y0, y1] (the cells it overlaps), or None when
    /// the box lies beside the field.
    pub fn window(&self, x0: f64, x1: f64, y0: f64, y1: f64) -> Option<Window> {
        if x1 < -self.half_x || x0 > self.half_x || y1 < -self.half_y || y0 > self.half_y {
            return None;
        }
        let col = |x: f64| (x + self.half_x) / self.dx;
        let row = |y: f64| (y + self.half_y) / self.dy;
        let clamp = |v: f64, n: usize| v.clamp(0.0, (n - 1) as f64) as usize;
        Some(Window {
            c0: clamp(col(x0).floor(), self.ncol),
            c1: clamp(col(x1).ceil(), self.ncol),
            r0: clamp(row(y0).floor(), self.nrow),
            r1: clamp(row(y1).ceil(), self.nrow),
        })
    }

    /// The surface height straight under (or over) p, None beside the field.
    pub fn height_under(&self, p: &V3) -> Option<f64> {
        let fx = (p.x + self.half_x) / self.dx;
        let fy = (p.y + self.half_y) / self.dy;
        let (cmax, rmax) = ((self.ncol - 1) as f64, (self.nrow - 1) as f64);
        if !(0.0..=cmax).contains(&fx) || !(0.0..=rmax).contains(&fy) {
            return None;
        }
        let c = (fx as usize).min(self.ncol - 2);
        let r = (fy as usize).min(self.nrow - 2);
        let (u, v) = (fx - c as f64, fy - r as f64);
        let z = |r: usize, c: usize| f64::from(self.data[r * self.ncol + c]) * self.scale_z;
        let (z00, z01, z10, z11) = (z(r, c), z(r, c + 1), z(r + 1, c), z(r + 1, c + 1));
        // Triangle (r,c)-(r,c+1)-(r+1,c+1) where u >= v, (r,c)-(r+1,c+1)-(r+1,c) otherwise.
        Some(if u >= v {
            z00 + (z01 - z00) * u + (z11 - z01) * v
        } else {
            z00 + (z10 - z00) * v + (z11 - z10) * u
        })
    }

    /// The larger grid spacing, m.
    pub fn cell(&self) -> f64 {
        self.dx.max(self.dy)
    }

    /// The highest sample in the window.
    pub fn max_height(&self, w: &Window) -> f64 {
        let mut top = f32::NEG_INFINITY;
        for r in w.r0..=w.r1 {
            for &v in &self.data[r * self.ncol + w.c0..=r * self.ncol + w.c1] {
                top = top.max(v);
            }
        }
        f64::from(top) * self.scale_z
    }

    /// The two triangles of cell (r, c) (needs r + 1 < nrow, c + 1 < ncol), split along the
    /// diagonal from (r, c) to (r+1, c+1) as MuJoCo splits them, corners counter-clockwise
    /// seen from above so that (b - a) x (c - a) points up.
    pub fn cell_triangles(&self, r: usize, c: usize) -> [[V3; 3]; 2] {
        let v00 = self.vertex(r, c);
        let v01 = self.vertex(r, c + 1);
        let v10 = self.vertex(r + 1, c);
        let v11 = self.vertex(r + 1, c + 1);
        [[v00, v01, v11], [v00, v11, v10]]
    }

    /// Endpoints of an edge, or None where it would leave the grid.
    pub fn edge(&self, kind: EdgeKind, r: usize, c: usize) -> Option<(V3, V3)> {
        let (re, ce) = kind.end(r, c);
        (re < self.nrow && ce < self.ncol).then(|| (self.vertex(r, c), self.vertex(re, ce)))
    }

    /// The vertices opposite an edge in its (one or two) triangles.
    fn edge_opposites(&self, kind: EdgeKind, r: usize, c: usize) -> [Option<V3>; 2] {
        let at = |r: isize, c: isize| {
            (r >= 0 && c >= 0 && (r as usize) < self.nrow && (c as usize) < self.ncol)
                .then(|| self.vertex(r as usize, c as usize))
        };
        let (r, c) = (r as isize, c as isize);
        match kind {
            EdgeKind::X => [at(r + 1, c + 1), at(r - 1, c)],
            EdgeKind::Y => [at(r + 1, c + 1), at(r, c - 1)],
            EdgeKind::Diagonal => [at(r, c + 1), at(r + 1, c)],
        }
    }

    /// Whether the point at `q + w` (q on the edge, w perpendicular to it) lies in the edge's
    /// Voronoi region above the surface: the adjacent faces bend away from w, so the edge
    /// point is a local minimum of the distance. Flat and valley edges never qualify.
    pub fn edge_owns(&self, kind: EdgeKind, r: usize, c: usize, a: &V3, w: &V3) -> bool {
        w.z > 0.0
            && falls_away(
                w,
                self.edge_opposites(kind, r, c)
                    .iter()
                    .flatten()
                    .map(|o| o - a),
            )
    }

    /// Whether the edge is the surface's local support in direction n: both adjacent faces
    /// fall away from n, at least one strictly (so flat edges never count).
    pub fn edge_supports(&self, kind: EdgeKind, r: usize, c: usize, a: &V3, n: &V3) -> bool {
        falls_away(
            n,
            self.edge_opposites(kind, r, c)
                .iter()
                .flatten()
                .map(|o| o - a),
        )
    }

    fn neighbours(&self, r: usize, c: usize) -> impl Iterator<Item = V3> + '_ {
        NEIGHBOURS.iter().filter_map(move |&(dr, dc)| {
            let (rr, cc) = (r as isize + dr, c as isize + dc);
            (rr >= 0 && cc >= 0 && (rr as usize) < self.nrow && (cc as usize) < self.ncol)
                .then(|| self.vertex(rr as usize, cc as usize))
        })
    }

    /// Whether the point at `v + w` lies in vertex (r, c)'s Voronoi region above the surface:
    /// every edge out of the vertex leads away from it.
    pub fn vertex_owns(&self, r: usize, c: usize, v: &V3, w: &V3) -> bool {
        w.z > 0.0 && falls_away(w, self.neighbours(r, c).map(|nb| nb - v))
    }

    /// Whether some edge out of vertex (r, c) falls away along n: the vertex is not on a
    /// plane square to n.
    pub fn vertex_bends(&self, r: usize, c: usize, v: &V3, n: &V3) -> bool {
        self.neighbours(r, c).any(|nb| {
            let u = nb - v;
            n.dot(&u) < -FLAT * u.norm()
        })
    }

    /// Whether vertex (r, c) is the surface's local support in direction n: no edge out of it
    /// rises along n, at least one falls (a peak or a ridge point, never a flat one).
    pub fn vertex_supports(&self, r: usize, c: usize, v: &V3, n: &V3) -> bool {
        falls_away(n, self.neighbours(r, c).map(|nb| nb - v))
    }
}

/// Whether no direction in `dirs` leads toward w and at least one leads away (to within
/// [`FLAT`]): w's feature is where the distance along the surface is smallest. A point right
/// above the rim of a step is owned by the rim as well as by the tread; a point above a flat
/// edge or vertex by the faces alone.
fn falls_away(w: &V3, dirs: impl Iterator<Item = V3>) -> bool {
    let wn = w.norm();
    let mut strict = false;
    for u in dirs {
        let h = w.dot(&u);
        let tol = FLAT * wn * u.norm();
        if h > tol {
            return false;
        }
        strict |= h < -tol;
    }
    strict
}

impl Window {
    /// Cells (r, c) of the window: rows r0..r1, columns c0..c1 (upper samples excluded).
    pub fn cells(&self) -> GridIter {
        GridIter::new(
            self.r0,
            self.r1.saturating_sub(1),
            self.c0,
            self.c1.saturating_sub(1),
        )
        .nonempty(self.r1 > self.r0 && self.c1 > self.c0)
    }

    pub fn samples(&self) -> GridIter {
        GridIter::new(self.r0, self.r1, self.c0, self.c1)
    }

    /// Every edge with both ends in the window, once.
    pub fn edges(&self) -> EdgeIter {
        EdgeIter {
            samples: self.samples(),
            w: *self,
            at: None,
            kind: 0,
        }
    }
}

/// Row-major walk over an inclusive block of grid indices (plain loops, no adapters: this
/// runs for every geom near the ground on every step).
pub(crate) struct GridIter {
    r: usize,
    c: usize,
    c0: usize,
    r1: usize,
    c1: usize,
    done: bool,
}

impl GridIter {
    fn new(r0: usize, r1: usize, c0: usize, c1: usize) -> Self {
        GridIter {
            r: r0,
            c: c0,
            c0,
            r1,
            c1,
            done: r0 > r1 || c0 > c1,
        }
    }

    fn nonempty(mut self, yes: bool) -> Self {
        self.done |= !yes;
        self
    }
}

impl Iterator for GridIter {
    type Item = (usize, usize);

    #[inline]
    fn next(&mut self) -> Option<(usize, usize)> {
        if self.done {
            return None;
        }
        let here = (self.r, self.c);
        if self.c < self.c1 {
            self.c += 1;
        } else if self.r < self.r1 {
            self.r += 1;
            self.c = self.c0;
        } else {
            self.done = true;
        }
        Some(here)
    }
}

pub(crate) struct EdgeIter {
    samples: GridIter,
    w: Window,
    at: Option<(usize, usize)>,
    kind: usize,
}

impl Iterator for EdgeIter {
    type Item = (EdgeKind, usize, usize);

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        loop {
            if self.kind == 3 || self.at.is_none() {
                self.at = Some(self.samples.next()?);
                self.kind = 0;
            }
            let (r, c) = self.at?;
            let kind = EdgeKind::ALL[self.kind];
            self.kind += 1;
            let (re, ce) = kind.end(r, c);
            if re <= self.w.r1 && ce <= self.w.c1 {
                return Some((kind, r, c));
            }
        }
    }
}

/// Whether q's xy lies in the xy footprint of triangle t (counter-clockwise from above),
/// boundary included.
#[inline]
pub(crate) fn footprint_contains(t: &[V3; 3], q: &V3) -> bool {
    const EPS: f64 = -1e-12;
    let side = |a: &V3, b: &V3| (b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x);
    side(&t[0], &t[1]) >= EPS && side(&t[1], &t[2]) >= EPS && side(&t[2], &t[0]) >= EPS
}

/// Unit upward normal of a triangle given counter-clockwise from above.
#[inline]
pub(crate) fn face_normal(t: &[V3; 3]) -> V3 {
    (t[1] - t[0]).cross(&(t[2] - t[0])).normalize()
}
