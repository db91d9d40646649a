//! The exact collider's entries in MuJoCo's collision table (`mjCOLLISIONFUNC`), for the
//! heightfield against spheres, capsules and boxes. Each entry checks whether the model uses
//! the exact collider and otherwise calls the function MuJoCo had there, so models that keep
//! MuJoCo's collider, and every other geom pair, run MuJoCo's own code.

use std::cell::RefCell;
use std::ffi::c_int;
use std::sync::OnceLock;

use nalgebra::Matrix3;

use super::contacts::ContactSet;
use super::surface::{Surface, V3};
use super::{capsule, cuboid, registry, sphere};
use crate::mj::sys;

const HFIELD: usize = sys::mjtGeom_mjGEOM_HFIELD as usize;
const SPHERE: usize = sys::mjtGeom_mjGEOM_SPHERE as usize;
const CAPSULE: usize = sys::mjtGeom_mjGEOM_CAPSULE as usize;
const BOX: usize = sys::mjtGeom_mjGEOM_BOX as usize;

#[derive(Clone, Copy)]
enum Shape {
    Sphere,
    Capsule,
    Box,
}

/// MuJoCo's own functions for the three pairs, saved before ours replace them.
struct Originals {
    sphere: sys::mjfCollision,
    capsule: sys::mjfCollision,
    cuboid: sys::mjfCollision,
}

static ORIGINALS: OnceLock<Originals> = OnceLock::new();

/// Puts the exact collider's entries in the table, once per process, before the first model
/// exists (so before any step reads the table).
pub(in crate::mj) fn install() {
    ORIGINALS.get_or_init(|| {
        // SAFETY: mjCOLLISIONFUNC is MuJoCo's public, process-wide table of plain function
        // pointers, read only inside collision detection. This runs once (OnceLock), from
        // model loading, before any model exists, so no step can read the table while it
        // changes; later readers are ordered after it by the OnceLock.
        unsafe {
            let table = &raw mut sys::mjCOLLISIONFUNC;
            let saved = Originals {
                sphere: (*table)[HFIELD][SPHERE],
                capsule: (*table)[HFIELD][CAPSULE],
                cuboid: (*table)[HFIELD][BOX],
            };
            (*table)[HFIELD][SPHERE] = Some(hfield_sphere);
            (*table)[HFIELD][CAPSULE] = Some(hfield_capsule);
            (*table)[HFIELD][BOX] = Some(hfield_box);
            saved
        }
    });
}

/// The table entry for one shape: MuJoCo's collision-function signature, forwarding to
/// [`dispatch`].
macro_rules! entry {
    ($name:ident, $shape:expr) => {
        unsafe extern "C" fn $name(
            m: *const sys::mjModel,
            d: *mut sys::mjData,
            con: *mut sys::mjPreContact,
            g1: c_int,
            g2: c_int,
            margin: f64,
        ) -> c_int {
            // SAFETY: MuJoCo calls table entries with its own valid arguments; forwarded
            // unchanged.
            unsafe { dispatch($shape, m, d, con, g1, g2, margin) }
        }
    };
}

entry!(hfield_sphere, Shape::Sphere);
entry!(hfield_capsule, Shape::Capsule);
entry!(hfield_box, Shape::Box);

/// # Safety
/// The arguments of a collision-table call: valid model and data after kinematics, `con`
/// room for `mjMAXCONPAIR` contacts, g1 a heightfield geom and g2 a geom of `shape`.
unsafe fn dispatch(
    shape: Shape,
    m: *const sys::mjModel,
    d: *mut sys::mjData,
    con: *mut sys::mjPreContact,
    g1: c_int,
    g2: c_int,
    margin: f64,
) -> c_int {
    if registry::contains(m) {
        // SAFETY: the caller's guarantees, read-only access to m and d.
        if let Some(n) = unsafe { exact(shape, &*m, &*d, con, g1 as usize, g2 as usize, margin) } {
            return n;
        }
    }
    let Some(originals) = ORIGINALS.get() else {
        return 0;
    };
    let original = match shape {
        Shape::Sphere => originals.sphere,
        Shape::Capsule => originals.capsule,
        Shape::Box => originals.cuboid,
    };
    match original {
        // SAFETY: MuJoCo's own function for this pair, with the arguments MuJoCo gave us.
        Some(f) => unsafe { f(m, d, con, g1, g2, margin) },
        None => 0,
    }
}

/// Reads a row-major 3x3 matrix.
///
/// # Safety
/// `p` must point to 9 readable values.
unsafe fn mat3(p: *const f64) -> Matrix3<f64> {
    // SAFETY: the caller guarantees 9 values.
    let v = unsafe { std::slice::from_raw_parts(p, 9) };
    Matrix3::from_row_slice(v)
}

/// # Safety
/// `p` must point to 3 readable values.
unsafe fn vec3(p: *const f64) -> V3 {
    // SAFETY: the caller guarantees 3 values.
    let v = unsafe { std::slice::from_raw_parts(p, 3) };
    V3::new(v[0], v[1], v[2])
}

/// The exact collider for one pair; None sends the pair to MuJoCo's function (a heightfield
/// too small to hold a cell).
///
/// # Safety
/// As for [`dispatch`].
unsafe fn exact(
    shape: Shape,
    m: &sys::mjModel,
    d: &sys::mjData,
    con: *mut sys::mjPreContact,
    h: usize,
    g: usize,
    margin: f64,
) -> Option<c_int> {
    // SAFETY (whole block): model and data arrays indexed within MuJoCo's documented sizes
    // (3 or 9 per geom, 4 sizes per hfield, nrow * ncol samples at hfield_adr) with h, g <
    // ngeom and hid < nhfield; con has room for mjMAXCONPAIR entries, and the contact set
    // never holds more.
    unsafe {
        let hid = usize::try_from(*m.geom_dataid.add(h)).ok()?;
        let nrow = *m.hfield_nrow.add(hid) as usize;
        let ncol = *m.hfield_ncol.add(hid) as usize;
        let size = std::slice::from_raw_parts(m.hfield_size.add(4 * hid), 4);
        let data = std::slice::from_raw_parts(
            m.hfield_data.add(*m.hfield_adr.add(hid) as usize),
            nrow * ncol,
        );
        let surface = Surface::new(data, nrow, ncol, [size[0], size[1], size[2], size[3]])?;
        let hpos = vec3(d.geom_xpos.add(3 * h));
        let hmat = mat3(d.geom_xmat.add(9 * h));
        let gpos = vec3(d.geom_xpos.add(3 * g));
        let gmat = mat3(d.geom_xmat.add(9 * g));
        let gsize = vec3(m.geom_size.add(3 * g));
        // The geom in the heightfield frame.
        let p = hmat.transpose() * (gpos - hpos);
        let r = hmat.transpose() * gmat;
        SCRATCH.with_borrow_mut(|set| {
            set.clear();
            collide(shape, &surface, &p, &r, &gsize, margin, set);
            for (i, c) in set.as_slice().iter().enumerate() {
                let out = &mut *con.add(i);
                let pos = hmat * c.pos + hpos;
                let normal = hmat * c.normal;
                out.dist = c.dist;
                out.pos = [pos.x, pos.y, pos.z];
                out.normal = [normal.x, normal.y, normal.z];
                out.tangent = [0.0; 3];
            }
            Some(set.len() as c_int)
        })
    }
}

thread_local! {
    /// One contact set per thread, reused: a fresh one per call would clear and copy its
    /// 50 slots for every geom near the ground on every step.
    static SCRATCH: RefCell<ContactSet> = RefCell::new(ContactSet::new());
}

/// The contacts of one geom (pose in the heightfield frame) with the surface.
fn collide(
    shape: Shape,
    surface: &Surface,
    p: &V3,
    r: &Matrix3<f64>,
    gsize: &V3,
    margin: f64,
    set: &mut ContactSet,
) {
    match shape {
        Shape::Sphere => sphere::ball_contacts(surface, p, gsize.x, margin, set),
        Shape::Capsule => {
            let axis: V3 = r.column(2) * gsize.y;
            capsule::capsule_contacts(surface, &(p - axis), &(p + axis), gsize.x, margin, set)
        }
        Shape::Box => cuboid::box_contacts(surface, p, r, gsize, margin, set),
    }
}
