//! A conservative pre-filter for heightfield collision pairs, installed as MuJoCo's contact
//! filter callback (`mjcb_contactfilter`).
//!
//! MuJoCo's broad phase passes every robot geom to the heightfield's narrow phase, because the
//! heightfield's bounding box is the whole terrain. The narrow phase then sets up a convex
//! collision, scans the cells under the geom and skips each triangle prism whose top lies below
//! the geom's lowest point. A trunk 0.2 m above the local ground pays for that every step.
//! (Measured with `bench sim --profile` on the curriculum terrain: a Go1 whose only colliding
//! geoms were its feet spent 22 instead of 37 microseconds per step in collision. The filter
//! recovers part of that without changing any contact: `--compare-prefilter` gave a 1.03-1.09x
//! faster raw step for standing robots, 1.06-1.15x with random actions.)
//!
//! The filter does the same test once per pair, cheaply: the geom's exact axis-aligned box in
//! the heightfield frame, the highest sample under it, and a discard when even that sample
//! (plus the contact margin) lies below the geom's bottom. Such a pair cannot produce a contact
//! in MuJoCo's narrow phase, because every prism it would test has all three top vertices below
//! the geom; so contacts, and every simulated number, are unchanged. Every other pair gets
//! MuJoCo's default contype/conaffinity rule, which the callback replaces.
//!
//! `tests/hfield_prefilter.rs` checks the claim against MuJoCo itself: random geoms over a rough
//! heightfield never lose a contact, and trajectories with and without the filter agree bit for
//! bit.

use std::ffi::c_int;
use std::sync::atomic::{AtomicBool, Ordering};

use super::{Data, Model, sys};

static ENABLED: AtomicBool = AtomicBool::new(true);

/// Turns the pre-filter on (the default) or off for the whole process. Either way MuJoCo's
/// contacts are the same; off is for benchmarks and for tests that prove it.
pub fn set_hfield_prefilter(enabled: bool) {
    ENABLED.store(enabled, Ordering::Relaxed);
}

pub fn hfield_prefilter_enabled() -> bool {
    ENABLED.load(Ordering::Relaxed)
}

/// Installs the callback once per process (before the first data block exists).
pub(super) fn install() {
    static INSTALL: std::sync::Once = std::sync::Once::new();
    // SAFETY: mjcb_contactfilter is a plain function-pointer global that MuJoCo only reads; the
    // callback is thread-safe (it reads the model and data it is handed, and one atomic) and
    // lives for the whole program. Once orders the write before any step that reads it.
    INSTALL.call_once(|| unsafe { sys::mjcb_contactfilter = Some(contact_filter) });
}

/// MuJoCo's contact filter: nonzero discards the pair.
unsafe extern "C" fn contact_filter(
    m: *const sys::mjModel,
    d: *mut sys::mjData,
    g1: c_int,
    g2: c_int,
) -> c_int {
    // SAFETY: MuJoCo calls the filter from its collision stage with a valid model and data and
    // two valid geom ids; the filter only reads them.
    let (m, d) = unsafe { (&*m, &*d) };
    let (g1, g2) = (g1 as usize, g2 as usize);
    // SAFETY: geom_contype and geom_conaffinity hold ngeom entries; g1, g2 < ngeom.
    let masks_allow = unsafe {
        let ct = |g: usize| *m.geom_contype.add(g);
        let ca = |g: usize| *m.geom_conaffinity.add(g);
        (ct(g1) & ca(g2)) != 0 || (ct(g2) & ca(g1)) != 0
    };
    if !masks_allow {
        return 1;
    }
    if !ENABLED.load(Ordering::Relaxed) {
        return 0;
    }
    // SAFETY: as above; geom_type holds ngeom entries.
    let (t1, t2) = unsafe { (*m.geom_type.add(g1), *m.geom_type.add(g2)) };
    let hfield = sys::mjtGeom_mjGEOM_HFIELD as c_int;
    let (h, g) = match (t1 == hfield, t2 == hfield) {
        (true, false) => (g1, g2),
        (false, true) => (g2, g1),
        _ => return 0,
    };
    // SAFETY: h is a heightfield geom and g another geom of this model, both < ngeom.
    c_int::from(unsafe { below_geom(m, d, h, g) })
}

/// Reads a row-major 3x3 matrix.
///
/// # Safety
/// `p` must point to 9 readable values.
unsafe fn mat3(p: *const f64) -> [[f64; 3]; 3] {
    // SAFETY: the caller guarantees 9 values.
    let v = unsafe { std::slice::from_raw_parts(p, 9) };
    [[v[0], v[1], v[2]], [v[3], v[4], v[5]], [v[6], v[7], v[8]]]
}

/// Half-extents along the axes of a frame in which the geom's rotation is `r`; None if the
/// geom's shape is not one of the primitives handled here (then it falls back to rbound).
fn half_extents(kind: c_int, size: [f64; 3], r: &[[f64; 3]; 3]) -> Option<[f64; 3]> {
    let mut e = [0.0; 3];
    for (j, ej) in e.iter_mut().enumerate() {
        let row = r[j];
        *ej = match kind as u32 {
            sys::mjtGeom_mjGEOM_SPHERE => size[0],
            sys::mjtGeom_mjGEOM_CAPSULE => row[2].abs() * size[1] + size[0],
            sys::mjtGeom_mjGEOM_CYLINDER => {
                row[2].abs() * size[1] + size[0] * (1.0 - row[2] * row[2]).max(0.0).sqrt()
            }
            sys::mjtGeom_mjGEOM_BOX => {
                row[0].abs() * size[0] + row[1].abs() * size[1] + row[2].abs() * size[2]
            }
            sys::mjtGeom_mjGEOM_ELLIPSOID => ((row[0] * size[0]).powi(2)
                + (row[1] * size[1]).powi(2)
                + (row[2] * size[2]).powi(2))
            .sqrt(),
            _ => return None,
        };
    }
    Some(e)
}

/// Whether every heightfield sample under geom `g` (plus the pair's margin) lies strictly below
/// the geom's lowest point, in the frame of heightfield geom `h`.
///
/// # Safety
/// `m` and `d` must be a valid model and its data after kinematics; `h` a heightfield geom and
/// `g` a geom of `m`.
unsafe fn below_geom(m: &sys::mjModel, d: &sys::mjData, h: usize, g: usize) -> bool {
    // A global margin override changes what the narrow phase tests; leave such models alone.
    if m.opt.enableflags & sys::mjtEnableBit_mjENBL_OVERRIDE as c_int != 0 {
        return false;
    }
    // SAFETY (whole block): every pointer below is a model or data array indexed within the
    // sizes MuJoCo documents (3 or 9 per geom, 4 sizes per hfield, nrow*ncol samples at
    // hfield_adr), with h, g < ngeom and hid < nhfield.
    unsafe {
        let hid = *m.geom_dataid.add(h);
        if hid < 0 {
            return false;
        }
        let hid = hid as usize;
        let hpos = std::slice::from_raw_parts(d.geom_xpos.add(3 * h), 3);
        let gpos = std::slice::from_raw_parts(d.geom_xpos.add(3 * g), 3);
        let hmat = mat3(d.geom_xmat.add(9 * h));
        let gmat = mat3(d.geom_xmat.add(9 * g));
        // Geom centre and rotation in the heightfield frame: p = H^T (x_g - x_h), R = H^T G.
        let mut p = [0.0; 3];
        let mut r = [[0.0; 3]; 3];
        for j in 0..3 {
            for k in 0..3 {
                p[j] += hmat[k][j] * (gpos[k] - hpos[k]);
                for i in 0..3 {
                    r[j][i] += hmat[k][j] * gmat[k][i];
                }
            }
        }
        let size = std::slice::from_raw_parts(m.geom_size.add(3 * g), 3);
        let kind = *m.geom_type.add(g);
        let e = match half_extents(kind, [size[0], size[1], size[2]], &r) {
            Some(e) => e,
            None => {
                let rb = *m.geom_rbound.add(g);
                if rb <= 0.0 {
                    return false;
                }
                [rb; 3]
            }
        };
        let margin = (*m.geom_margin.add(h)).max(*m.geom_margin.add(g));
        // Slack against rounding between this box and MuJoCo's support-point box.
        let slack = 1e-9 + margin;
        let hs = std::slice::from_raw_parts(m.hfield_size.add(4 * hid), 4);
        let nrow = *m.hfield_nrow.add(hid) as usize;
        let ncol = *m.hfield_ncol.add(hid) as usize;
        if nrow < 2 || ncol < 2 {
            return false;
        }
        let (xmin, xmax) = (p[0] - e[0] - slack, p[0] + e[0] + slack);
        let (ymin, ymax) = (p[1] - e[1] - slack, p[1] + e[1] + slack);
        if xmax < -hs[0] || xmin > hs[0] || ymax < -hs[1] || ymin > hs[1] {
            // Beside the field: MuJoCo's own box test finds nothing either.
            return true;
        }
        // The sample indices the narrow phase's sub-grid spans (same rounding, clamped).
        let col = |x: f64| (x + hs[0]) / (2.0 * hs[0]) * (ncol - 1) as f64;
        let row = |y: f64| (y + hs[1]) / (2.0 * hs[1]) * (nrow - 1) as f64;
        let c0 = col(xmin).floor().max(0.0) as usize;
        let c1 = (col(xmax).ceil() as usize).min(ncol - 1);
        let r0 = row(ymin).floor().max(0.0) as usize;
        let r1 = (row(ymax).ceil() as usize).min(nrow - 1);
        let data = std::slice::from_raw_parts(
            m.hfield_data.add(*m.hfield_adr.add(hid) as usize),
            nrow * ncol,
        );
        let mut top = f32::NEG_INFINITY;
        for rr in r0..=r1 {
            for &v in &data[rr * ncol + c0..=rr * ncol + c1] {
                top = top.max(v);
            }
        }
        let bottom = p[2] - e[2];
        f64::from(top) * hs[2] + margin < bottom - 1e-9
    }
}

/// Whether the pre-filter would discard the pair of heightfield geom `hfield` and geom `geom`
/// in the data's current pose (after a forward pass): true means the geom hangs clear above
/// every sample under it. For tests and diagnostics; panics on ids out of range or a first geom
/// that is not a heightfield.
pub fn hfield_pair_is_clear(model: &Model, data: &Data, hfield: usize, geom: usize) -> bool {
    assert!(
        hfield < model.ngeom() && geom < model.ngeom(),
        "geom id out of range"
    );
    data.check(model);
    let m = model.raw();
    // SAFETY: hfield < ngeom (checked); geom_type holds ngeom entries.
    let kind = unsafe { *m.geom_type.add(hfield) };
    assert_eq!(
        kind,
        sys::mjtGeom_mjGEOM_HFIELD as c_int,
        "geom {hfield} is not a heightfield"
    );
    // SAFETY: both ids are in range and of the right kinds; data has this model's shape
    // (checked), and only reads happen here.
    unsafe { below_geom(m, data.raw(), hfield, geom) }
}
