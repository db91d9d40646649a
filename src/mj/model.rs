use std::ffi::{CStr, CString, c_char, c_int};
use std::path::{Path, PathBuf};
use std::ptr::NonNull;
use std::sync::Once;
use std::sync::atomic::{AtomicU64, Ordering};

use super::terrain_collider::{TerrainCollider, set_for};
use super::{MjError, sys};

/// Kinds of named model elements that can be looked up by name.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ObjKind {
    Body,
    Joint,
    Geom,
    Site,
    Actuator,
    Hfield,
    Key,
}

impl ObjKind {
    pub(super) fn raw(self) -> sys::mjtObj {
        match self {
            ObjKind::Body => sys::mjtObj_mjOBJ_BODY,
            ObjKind::Joint => sys::mjtObj_mjOBJ_JOINT,
            ObjKind::Geom => sys::mjtObj_mjOBJ_GEOM,
            ObjKind::Site => sys::mjtObj_mjOBJ_SITE,
            ObjKind::Actuator => sys::mjtObj_mjOBJ_ACTUATOR,
            ObjKind::Hfield => sys::mjtObj_mjOBJ_HFIELD,
            ObjKind::Key => sys::mjtObj_mjOBJ_KEY,
        }
    }

    /// The element's name as MJCF spells it, for error messages.
    pub fn label(self) -> &'static str {
        match self {
            ObjKind::Body => "body",
            ObjKind::Joint => "joint",
            ObjKind::Geom => "geom",
            ObjKind::Site => "site",
            ObjKind::Actuator => "actuator",
            ObjKind::Hfield => "hfield",
            ObjKind::Key => "key",
        }
    }
}

/// Joint types, as MuJoCo numbers them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointKind {
    Free,
    Ball,
    Slide,
    Hinge,
}

/// Geom shapes, as MuJoCo numbers them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GeomKind {
    Plane,
    Hfield,
    Sphere,
    Capsule,
    Ellipsoid,
    Cylinder,
    Box,
    Mesh,
    Other,
}

impl GeomKind {
    /// The shape's MJCF name, for messages.
    pub fn label(self) -> &'static str {
        match self {
            GeomKind::Plane => "plane",
            GeomKind::Hfield => "hfield",
            GeomKind::Sphere => "sphere",
            GeomKind::Capsule => "capsule",
            GeomKind::Ellipsoid => "ellipsoid",
            GeomKind::Cylinder => "cylinder",
            GeomKind::Box => "box",
            GeomKind::Mesh => "mesh",
            GeomKind::Other => "other",
        }
    }
}

/// How an actuator reaches its target ([`Model::actuator`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActuatorTrn {
    Joint,
    JointInParent,
    Tendon,
    Site,
    Other,
}

/// An actuator's activation dynamics.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActuatorDyn {
    None,
    Integrator,
    Filter,
    Muscle,
    Other,
}

/// An actuator's gain type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActuatorGain {
    Fixed,
    Affine,
    Muscle,
    Other,
}

/// An actuator's bias type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ActuatorBias {
    None,
    Affine,
    Muscle,
    Other,
}

/// One actuator of a compiled model: force = gain(prm) * ctrl + bias(prm), times `gear` at
/// the joint; `gainprm` and `biasprm` keep their first three values.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    pub trn: ActuatorTrn,
    /// The joint (tendon, site) it drives.
    pub target: usize,
    pub dynamics: ActuatorDyn,
    pub activations: usize,
    pub gain: ActuatorGain,
    pub gainprm: [f64; 3],
    pub bias: ActuatorBias,
    pub biasprm: [f64; 3],
    /// First gear component (the joint-space scale for a joint transmission).
    pub gear: f64,
    pub ctrlrange: Option<[f64; 2]>,
    pub forcerange: Option<[f64; 2]>,
}

/// One heightfield's shape and data; conventions: docs/terrain.md, "The MuJoCo heightfield".
#[derive(Debug, Clone, Copy)]
pub struct Hfield<'a> {
    pub nrow: usize,
    pub ncol: usize,
    /// (radius_x, radius_y, elevation_z, base_z).
    pub size: [f64; 4],
    /// Row-major, `data[r * ncol + c]`, in [0, 1]; world height = data * size[2].
    pub data: &'a [f32],
}

static WARNINGS: AtomicU64 = AtomicU64::new(0);
const PRINTED_WARNINGS: u64 = 5;
static INSTALL_HANDLERS: Once = Once::new();

/// MuJoCo prints a warning line per unstable step by default; with thousands of envs that
/// floods the terminal. Count them, print the first few. The per-data counters in
/// [`super::Data::warning_count`] are what the env acts on.
extern "C" fn quiet_warning(msg: *const c_char) {
    let n = WARNINGS.fetch_add(1, Ordering::Relaxed);
    if n < PRINTED_WARNINGS && !msg.is_null() {
        // SAFETY: MuJoCo passes a NUL-terminated message valid for the duration of the call.
        let text = unsafe { CStr::from_ptr(msg) }.to_string_lossy();
        eprintln!("MuJoCo warning: {text}");
        if n + 1 == PRINTED_WARNINGS {
            eprintln!("MuJoCo warning: further warnings are counted, not printed");
        }
    }
}

/// How many MuJoCo warnings the process has seen (all models and data).
pub fn global_warning_count() -> u64 {
    WARNINGS.load(Ordering::Relaxed)
}

fn install_handlers() {
    INSTALL_HANDLERS.call_once(|| {
        // SAFETY: mju_user_warning is a global callback pointer read by MuJoCo when it warns;
        // it is written once, before any model exists, so no MuJoCo call races with the write.
        unsafe { sys::mju_user_warning = Some(quiet_warning) };
    });
}

/// A compiled MuJoCo model (`mjModel`). Read-only during stepping; share it with `&Model`
/// across threads. Mutating accessors (masses, friction, heightfield data) need `&mut Model`,
/// so no thread can step with it while it changes.
pub struct Model {
    ptr: NonNull<sys::mjModel>,
    source: PathBuf,
    terrain_collider: TerrainCollider,
    /// The MJCF's `<size memory>` when it set one (known for models compiled from a spec).
    declared_arena: Option<usize>,
}

// SAFETY: an mjModel is a plain heap block owned by this value; MuJoCo keeps no thread-local
// or global references to it, so moving it to another thread is sound.
unsafe impl Send for Model {}
// SAFETY: every `&self` method only reads the model (MuJoCo's stepping functions take
// `const mjModel*`); all writes go through `&mut self`, so shared references never race.
unsafe impl Sync for Model {}

impl Drop for Model {
    fn drop(&mut self) {
        set_for(self.ptr.as_ptr(), TerrainCollider::Mujoco);
        // SAFETY: ptr came from mj_loadXML/mj_copyModel and is deleted exactly once, here.
        unsafe { sys::mj_deleteModel(self.ptr.as_ptr()) };
    }
}

impl Clone for Model {
    /// A deep copy (`mj_copyModel`): the copy's arrays are independent of the original.
    fn clone(&self) -> Self {
        // SAFETY: a null destination asks MuJoCo to allocate a new model; the source is valid.
        let ptr = unsafe { sys::mj_copyModel(std::ptr::null_mut(), self.ptr.as_ptr()) };
        let mut copy = Model {
            ptr: NonNull::new(ptr).expect("mj_copyModel: out of memory"),
            source: self.source.clone(),
            terrain_collider: TerrainCollider::Mujoco,
            declared_arena: self.declared_arena,
        };
        // A registry slot was found for the original; if none is left for the copy it runs
        // MuJoCo's collider, which the copy's terrain_collider() then says.
        let _ = copy.set_terrain_collider(self.terrain_collider);
        copy
    }
}

impl std::fmt::Debug for Model {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Model")
            .field("source", &self.source)
            .field("nq", &self.nq())
            .field("nv", &self.nv())
            .field("nu", &self.nu())
            .field("nbody", &self.nbody())
            .finish()
    }
}

impl Model {
    /// Loads and compiles an MJCF (or URDF) file through MuJoCo's spec API, so the model
    /// remembers whether the file set `<size memory>`. MuJoCo's own error text is returned
    /// with the file name.
    pub fn from_xml_path(path: impl AsRef<Path>) -> Result<Model, MjError> {
        super::Spec::from_path(path)?.compile()
    }

    /// Compiles an MJCF document held in memory. `name` stands in for the file name in errors.
    /// Relative asset paths (none in gaitforge's primitive-geom robots) resolve against the
    /// current directory.
    pub fn from_xml_str(xml: &str, name: impl AsRef<Path>) -> Result<Model, MjError> {
        super::Spec::from_xml_str(xml, name)?.compile()
    }

    /// Wraps a model MuJoCo's compiler returned (see [`super::Spec::compile`]);
    /// `declared_arena` is the spec's `<size memory>`.
    pub(super) fn from_compiled(
        ptr: NonNull<sys::mjModel>,
        source: PathBuf,
        declared_arena: Option<usize>,
    ) -> Model {
        install_handlers();
        Model {
            ptr,
            source,
            terrain_collider: TerrainCollider::Mujoco,
            declared_arena,
        }
    }

    /// Chooses the narrow phase for this model's sphere, capsule and box contacts with
    /// heightfields (MuJoCo's by default). Fails only when more than 4096 models at once use
    /// the exact collider.
    pub fn set_terrain_collider(&mut self, collider: TerrainCollider) -> Result<(), MjError> {
        if set_for(self.ptr.as_ptr(), collider) {
            self.terrain_collider = collider;
            Ok(())
        } else {
            Err(MjError::TooManyExactModels {
                path: self.source.clone(),
            })
        }
    }

    pub fn terrain_collider(&self) -> TerrainCollider {
        self.terrain_collider
    }

    /// The file (or stand-in name) this model was loaded from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    pub(super) fn raw(&self) -> &sys::mjModel {
        // SAFETY: ptr is valid for the lifetime of self and only read through this reference.
        unsafe { self.ptr.as_ref() }
    }

    pub(super) fn raw_mut(&mut self) -> &mut sys::mjModel {
        // SAFETY: &mut self guarantees exclusive access to the model block.
        unsafe { self.ptr.as_mut() }
    }

    pub(super) fn as_ptr(&self) -> *const sys::mjModel {
        self.ptr.as_ptr()
    }

    pub fn nq(&self) -> usize {
        self.raw().nq as usize
    }
    pub fn nv(&self) -> usize {
        self.raw().nv as usize
    }
    pub fn nu(&self) -> usize {
        self.raw().nu as usize
    }
    /// Activation states (actuators with dynamics).
    pub fn na(&self) -> usize {
        self.raw().na as usize
    }
    pub fn nbody(&self) -> usize {
        self.raw().nbody as usize
    }
    pub fn njnt(&self) -> usize {
        self.raw().njnt as usize
    }
    pub fn ngeom(&self) -> usize {
        self.raw().ngeom as usize
    }
    pub fn nsite(&self) -> usize {
        self.raw().nsite as usize
    }
    pub fn nhfield(&self) -> usize {
        self.raw().nhfield as usize
    }
    pub fn nkey(&self) -> usize {
        self.raw().nkey as usize
    }
    /// Bytes of the model's buffer (every array, heightfields included).
    pub fn bytes(&self) -> usize {
        self.raw().nbuffer.max(0) as usize
    }

    /// Simulation timestep in seconds.
    pub fn timestep(&self) -> f64 {
        self.raw().opt.timestep
    }
    pub fn set_timestep(&mut self, dt: f64) {
        self.raw_mut().opt.timestep = dt;
    }

    /// Elliptic friction cones, else pyramidal (MuJoCo's default).
    pub fn set_elliptic_cones(&mut self, elliptic: bool) {
        self.raw_mut().opt.cone = if elliptic {
            sys::mjtCone_mjCONE_ELLIPTIC
        } else {
            sys::mjtCone_mjCONE_PYRAMIDAL
        } as i32;
    }

    /// The constraint solver's tolerance: it stops when the cost improves by less.
    pub fn set_solver_tolerance(&mut self, tolerance: f64) {
        self.raw_mut().opt.tolerance = tolerance;
    }

    /// Bytes of arena (contacts, constraints, scratch) each data block made from this model
    /// gets: the MJCF's `<size memory="..."/>` until changed.
    pub fn arena_bytes(&self) -> usize {
        self.raw().narena.max(0) as usize
    }

    /// The MJCF's own `<size memory>`, bytes, when it set one.
    pub fn declared_arena_bytes(&self) -> Option<usize> {
        self.declared_arena
    }

    /// Sets the arena of data blocks made from now on (existing ones keep theirs). Rounded
    /// up to a multiple of 8 bytes, as MuJoCo's compiler does.
    pub fn set_arena_bytes(&mut self, bytes: usize) {
        let bytes = bytes.div_ceil(8) * 8;
        self.raw_mut().narena = bytes.min(i64::MAX as usize) as _;
    }

    /// Gravity vector, m/s^2.
    pub fn gravity(&self) -> [f64; 3] {
        self.raw().opt.gravity
    }

    /// Index of a named element.
    pub fn id(&self, kind: ObjKind, name: &str) -> Result<usize, MjError> {
        let unknown = || MjError::UnknownName {
            path: self.source.clone(),
            kind: kind.label(),
            name: name.to_string(),
        };
        let c_name = CString::new(name).map_err(|_| unknown())?;
        // SAFETY: the model is valid and c_name is NUL-terminated.
        let id = unsafe { sys::mj_name2id(self.as_ptr(), kind.raw() as c_int, c_name.as_ptr()) };
        if id < 0 {
            Err(unknown())
        } else {
            Ok(id as usize)
        }
    }

    /// Name of element `id`, or `None` when it is unnamed or out of range.
    pub fn name(&self, kind: ObjKind, id: usize) -> Option<&str> {
        let id = c_int::try_from(id).ok()?;
        // SAFETY: the model is valid; MuJoCo returns null for out-of-range ids.
        let ptr = unsafe { sys::mj_id2name(self.as_ptr(), kind.raw() as c_int, id) };
        if ptr.is_null() {
            return None;
        }
        // SAFETY: the name lives in the model's names buffer, valid while &self is.
        let name = unsafe { CStr::from_ptr(ptr) }.to_str().ok()?;
        (!name.is_empty()).then_some(name)
    }

    /// Sum of all body masses, kg.
    pub fn total_mass(&self) -> f64 {
        self.body_mass().iter().sum()
    }

    pub fn joint_kind(&self, joint: usize) -> JointKind {
        match self.jnt_type()[joint] as u32 {
            sys::mjtJoint_mjJNT_FREE => JointKind::Free,
            sys::mjtJoint_mjJNT_BALL => JointKind::Ball,
            sys::mjtJoint_mjJNT_SLIDE => JointKind::Slide,
            _ => JointKind::Hinge,
        }
    }

    pub fn geom_kind(&self, geom: usize) -> GeomKind {
        match self.geom_type()[geom] as u32 {
            sys::mjtGeom_mjGEOM_PLANE => GeomKind::Plane,
            sys::mjtGeom_mjGEOM_HFIELD => GeomKind::Hfield,
            sys::mjtGeom_mjGEOM_SPHERE => GeomKind::Sphere,
            sys::mjtGeom_mjGEOM_CAPSULE => GeomKind::Capsule,
            sys::mjtGeom_mjGEOM_ELLIPSOID => GeomKind::Ellipsoid,
            sys::mjtGeom_mjGEOM_CYLINDER => GeomKind::Cylinder,
            sys::mjtGeom_mjGEOM_BOX => GeomKind::Box,
            sys::mjtGeom_mjGEOM_MESH => GeomKind::Mesh,
            _ => GeomKind::Other,
        }
    }

    /// Whether the geom takes part in collisions at all (contype or conaffinity set).
    pub fn geom_collides(&self, geom: usize) -> bool {
        self.geom_contype()[geom] != 0 || self.geom_conaffinity()[geom] != 0
    }

    /// The joint's limits, when it has them.
    pub fn joint_range(&self, joint: usize) -> Option<(f64, f64)> {
        let limited = self.jnt_limited()[joint];
        let r = &self.jnt_range()[2 * joint..2 * joint + 2];
        limited.then_some((r[0], r[1]))
    }

    /// The qpos of keyframe `key`.
    pub fn key_qpos(&self, key: usize) -> &[f64] {
        let nq = self.nq();
        let m = self.raw();
        assert!(key < m.nkey as usize, "keyframe {key} out of range");
        // SAFETY: key_qpos holds nkey * nq values; key < nkey was checked above.
        unsafe { std::slice::from_raw_parts(m.key_qpos.add(key * nq), nq) }
    }

    /// Actuator `id` as MuJoCo's compiler left it: transmission, dynamics, gain and bias.
    pub fn actuator(&self, id: usize) -> Actuator {
        let prm = |a: &[f64]| {
            let mut out = [0.0; 3];
            out.copy_from_slice(&a[10 * id..10 * id + 3]);
            out
        };
        let trn = match self.actuator_trntype()[id] as u32 {
            sys::mjtTrn_mjTRN_JOINT => ActuatorTrn::Joint,
            sys::mjtTrn_mjTRN_JOINTINPARENT => ActuatorTrn::JointInParent,
            sys::mjtTrn_mjTRN_TENDON => ActuatorTrn::Tendon,
            sys::mjtTrn_mjTRN_SITE => ActuatorTrn::Site,
            _ => ActuatorTrn::Other,
        };
        let dynamics = match self.actuator_dyntype()[id] as u32 {
            sys::mjtDyn_mjDYN_NONE => ActuatorDyn::None,
            sys::mjtDyn_mjDYN_INTEGRATOR => ActuatorDyn::Integrator,
            sys::mjtDyn_mjDYN_FILTER | sys::mjtDyn_mjDYN_FILTEREXACT => ActuatorDyn::Filter,
            sys::mjtDyn_mjDYN_MUSCLE => ActuatorDyn::Muscle,
            _ => ActuatorDyn::Other,
        };
        let gain = match self.actuator_gaintype()[id] as u32 {
            sys::mjtGain_mjGAIN_FIXED => ActuatorGain::Fixed,
            sys::mjtGain_mjGAIN_AFFINE => ActuatorGain::Affine,
            sys::mjtGain_mjGAIN_MUSCLE => ActuatorGain::Muscle,
            _ => ActuatorGain::Other,
        };
        let bias = match self.actuator_biastype()[id] as u32 {
            sys::mjtBias_mjBIAS_NONE => ActuatorBias::None,
            sys::mjtBias_mjBIAS_AFFINE => ActuatorBias::Affine,
            sys::mjtBias_mjBIAS_MUSCLE => ActuatorBias::Muscle,
            _ => ActuatorBias::Other,
        };
        let range = |a: &[f64]| [a[2 * id], a[2 * id + 1]];
        Actuator {
            trn,
            target: self.actuator_trnid()[2 * id] as usize,
            dynamics,
            activations: self.actuator_actnum()[id].max(0) as usize,
            gain,
            gainprm: prm(self.actuator_gainprm()),
            bias,
            biasprm: prm(self.actuator_biasprm()),
            gear: self.actuator_gear()[6 * id],
            ctrlrange: self.actuator_ctrllimited()[id].then(|| range(self.actuator_ctrlrange())),
            forcerange: self.actuator_forcelimited()[id].then(|| range(self.actuator_forcerange())),
        }
    }

    /// Makes actuator `id` a plain torque motor on its joint: force = ctrl, clamped to
    /// [-limit, limit], through a unit gear, with no bias and no force clamp of its own.
    /// Refused (false) for an actuator with activation state, whose memory layout the
    /// compiler sized.
    pub fn set_actuator_torque_motor(&mut self, id: usize, limit: f64) -> bool {
        if id >= self.nu() || self.actuator_actnum()[id] != 0 {
            return false;
        }
        let m = self.raw_mut();
        // SAFETY: id < nu was checked; each array is allocated by MuJoCo with nu rows of the
        // stride used here (mjNGAIN, mjNBIAS, 6 for gear, 2 for ranges). The types written are
        // valid enum values; with no activation (actnum 0) no array sizes depend on them.
        unsafe {
            *m.actuator_gaintype.add(id) = sys::mjtGain_mjGAIN_FIXED as c_int;
            *m.actuator_biastype.add(id) = sys::mjtBias_mjBIAS_NONE as c_int;
            *m.actuator_dyntype.add(id) = sys::mjtDyn_mjDYN_NONE as c_int;
            let gain = std::slice::from_raw_parts_mut(m.actuator_gainprm.add(10 * id), 10);
            gain.fill(0.0);
            gain[0] = 1.0;
            std::slice::from_raw_parts_mut(m.actuator_biasprm.add(10 * id), 10).fill(0.0);
            let gear = std::slice::from_raw_parts_mut(m.actuator_gear.add(6 * id), 6);
            gear.fill(0.0);
            gear[0] = 1.0;
            *m.actuator_ctrllimited.add(id) = true;
            let ctrl = std::slice::from_raw_parts_mut(m.actuator_ctrlrange.add(2 * id), 2);
            ctrl.copy_from_slice(&[-limit, limit]);
            *m.actuator_forcelimited.add(id) = false;
        }
        true
    }

    /// Recomputes the constants MuJoCo derives from masses and geometry at compile time
    /// (subtree masses, inverse weights, ...) after a physical parameter changed.
    pub fn recompute_constants(&mut self) {
        let mut scratch = super::Data::new(self);
        // SAFETY: the model is exclusively borrowed and scratch was made for it; mj_setConst
        // writes only derived model fields and the scratch data.
        unsafe { sys::mj_setConst(self.ptr.as_ptr(), scratch.as_mut_ptr()) };
    }

    /// Heightfield `i`.
    pub fn hfield(&self, i: usize) -> Hfield<'_> {
        let nrow = self.hfield_nrow()[i] as usize;
        let ncol = self.hfield_ncol()[i] as usize;
        let adr = self.hfield_adr()[i] as usize;
        let s = &self.hfield_size()[4 * i..4 * i + 4];
        Hfield {
            nrow,
            ncol,
            size: [s[0], s[1], s[2], s[3]],
            data: &self.hfield_data()[adr..adr + nrow * ncol],
        }
    }

    /// Heightfield `i`'s data, writable. Valid for collisions at once (no recompile); the
    /// `&mut` borrow guarantees no thread is stepping meanwhile.
    pub fn hfield_data_of_mut(&mut self, i: usize) -> &mut [f32] {
        let n = self.hfield_nrow()[i] as usize * self.hfield_ncol()[i] as usize;
        let adr = self.hfield_adr()[i] as usize;
        &mut self.hfield_data_mut()[adr..adr + n]
    }

    /// Heightfield `i`'s (radius_x, radius_y, elevation_z, base_z), writable.
    pub fn hfield_size_of_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.hfield_size_mut()[4 * i..4 * i + 4]
    }
}

/// Generates a read view of one mjModel array of `count * stride` items.
macro_rules! model_arrays {
    ($($name:ident: $field:ident [$ty:ty; $count:ident * $stride:expr];)*) => {
        impl Model {
            $(
                #[doc = concat!("`mjModel.", stringify!($field), "` (", stringify!($count), " x ", stringify!($stride), ").")]
                pub fn $name(&self) -> &[$ty] {
                    let m = self.raw();
                    let len = m.$count as usize * $stride;
                    if len == 0 || m.$field.is_null() {
                        return &[];
                    }
                    // SAFETY: MuJoCo allocates this array with exactly count*stride elements
                    // inside the model block; it is valid and not written while &self lives.
                    unsafe { std::slice::from_raw_parts(m.$field, len) }
                }
            )*
        }
    };
}

/// Generates a write view of a model array that holds physical parameters only. Arrays that
/// hold addresses, counts or types stay read-only: MuJoCo trusts them for memory access.
macro_rules! model_arrays_mut {
    ($($name_mut:ident: $field:ident [$ty:ty; $count:ident * $stride:expr];)*) => {
        impl Model {
            $(
                #[doc = concat!("`mjModel.", stringify!($field), "`, writable (a physical parameter).")]
                pub fn $name_mut(&mut self) -> &mut [$ty] {
                    let m = self.raw_mut();
                    let len = m.$count as usize * $stride;
                    if len == 0 || m.$field.is_null() {
                        return &mut [];
                    }
                    // SAFETY: as for the read view; &mut self gives exclusive access.
                    unsafe { std::slice::from_raw_parts_mut(m.$field, len) }
                }
            )*
        }
    };
}

model_arrays! {
    body_mass: body_mass[f64; nbody * 1];
    body_inertia: body_inertia[f64; nbody * 3];
    body_ipos: body_ipos[f64; nbody * 3];
    body_parentid: body_parentid[c_int; nbody * 1];
    body_rootid: body_rootid[c_int; nbody * 1];
    jnt_type: jnt_type[c_int; njnt * 1];
    jnt_qposadr: jnt_qposadr[c_int; njnt * 1];
    jnt_dofadr: jnt_dofadr[c_int; njnt * 1];
    jnt_bodyid: jnt_bodyid[c_int; njnt * 1];
    jnt_limited: jnt_limited[bool; njnt * 1];
    jnt_range: jnt_range[f64; njnt * 2];
    geom_type: geom_type[c_int; ngeom * 1];
    geom_bodyid: geom_bodyid[c_int; ngeom * 1];
    geom_dataid: geom_dataid[c_int; ngeom * 1];
    geom_size: geom_size[f64; ngeom * 3];
    geom_pos: geom_pos[f64; ngeom * 3];
    geom_margin: geom_margin[f64; ngeom * 1];
    geom_rbound: geom_rbound[f64; ngeom * 1];
    geom_contype: geom_contype[c_int; ngeom * 1];
    geom_conaffinity: geom_conaffinity[c_int; ngeom * 1];
    geom_friction: geom_friction[f64; ngeom * 3];
    site_bodyid: site_bodyid[c_int; nsite * 1];
    site_pos: site_pos[f64; nsite * 3];
    actuator_trnid: actuator_trnid[c_int; nu * 2];
    actuator_trntype: actuator_trntype[c_int; nu * 1];
    actuator_dyntype: actuator_dyntype[c_int; nu * 1];
    actuator_gaintype: actuator_gaintype[c_int; nu * 1];
    actuator_biastype: actuator_biastype[c_int; nu * 1];
    actuator_actnum: actuator_actnum[c_int; nu * 1];
    actuator_gainprm: actuator_gainprm[f64; nu * 10];
    actuator_biasprm: actuator_biasprm[f64; nu * 10];
    actuator_gear: actuator_gear[f64; nu * 6];
    actuator_ctrllimited: actuator_ctrllimited[bool; nu * 1];
    actuator_ctrlrange: actuator_ctrlrange[f64; nu * 2];
    actuator_forcelimited: actuator_forcelimited[bool; nu * 1];
    actuator_forcerange: actuator_forcerange[f64; nu * 2];
    jnt_actfrclimited: jnt_actfrclimited[bool; njnt * 1];
    jnt_actfrcrange: jnt_actfrcrange[f64; njnt * 2];
    hfield_size: hfield_size[f64; nhfield * 4];
    hfield_nrow: hfield_nrow[c_int; nhfield * 1];
    hfield_ncol: hfield_ncol[c_int; nhfield * 1];
    hfield_adr: hfield_adr[c_int; nhfield * 1];
    hfield_data: hfield_data[f32; nhfielddata * 1];
}

model_arrays_mut! {
    body_mass_mut: body_mass[f64; nbody * 1];
    body_inertia_mut: body_inertia[f64; nbody * 3];
    body_ipos_mut: body_ipos[f64; nbody * 3];
    geom_friction_mut: geom_friction[f64; ngeom * 3];
    jnt_range_mut: jnt_range[f64; njnt * 2];
    hfield_size_mut: hfield_size[f64; nhfield * 4];
    hfield_data_mut: hfield_data[f32; nhfielddata * 1];
}
