use std::ffi::c_int;
use std::ptr::NonNull;

use super::{MjError, Model, ObjKind, fatal_guard, hfield_prefilter, sys, terrain_collider};

/// One contact as MuJoCo reports it (`mjContact`): `dist` < 0 is penetration, `frame[0..3]`
/// the normal, `geom` the two geoms.
pub type Contact = sys::mjContact;

/// MuJoCo's warning kinds that the env watches for instability.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Warning {
    BadQpos,
    BadQvel,
    BadQacc,
    BadCtrl,
    ContactFull,
    ConstraintFull,
}

impl Warning {
    fn raw(self) -> usize {
        (match self {
            Warning::BadQpos => sys::mjtWarning_mjWARN_BADQPOS,
            Warning::BadQvel => sys::mjtWarning_mjWARN_BADQVEL,
            Warning::BadQacc => sys::mjtWarning_mjWARN_BADQACC,
            Warning::BadCtrl => sys::mjtWarning_mjWARN_BADCTRL,
            Warning::ContactFull => sys::mjtWarning_mjWARN_CONTACTFULL,
            Warning::ConstraintFull => sys::mjtWarning_mjWARN_CNSTRFULL,
        }) as usize
    }
}

/// Which parts of the state [`Data::state`] and [`Data::set_state`] move.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StateSpec {
    /// time, qpos, qvel, act, history, plugin state: what determines the next step given ctrl.
    Physics,
    /// Everything MuJoCo integrates or reads: physics plus ctrl, applied forces, warm start,
    /// mocap, user data. Restoring it reproduces the following steps bit for bit.
    Integration,
}

impl StateSpec {
    fn raw(self) -> c_int {
        (match self {
            StateSpec::Physics => sys::mjtState_mjSTATE_FULLPHYSICS,
            StateSpec::Integration => sys::mjtState_mjSTATE_INTEGRATION,
        }) as c_int
    }
}

/// The sizes a data block was made for; checked before every call that hands it a model, so a
/// data block is never stepped with a model of a different shape (randomized copies of the
/// same model are fine).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Dims {
    nq: usize,
    nv: usize,
    nu: usize,
    na: usize,
    nbody: usize,
    ngeom: usize,
    nsite: usize,
    nsensordata: usize,
    nconmax_bytes: i64,
}

impl Dims {
    fn of(m: &Model) -> Dims {
        let r = m.raw();
        Dims {
            nq: r.nq as usize,
            nv: r.nv as usize,
            nu: r.nu as usize,
            na: r.na as usize,
            nbody: r.nbody as usize,
            ngeom: r.ngeom as usize,
            nsite: r.nsite as usize,
            nsensordata: r.nsensordata as usize,
            nconmax_bytes: r.narena,
        }
    }
}

/// Simulation state and scratch for one env (`mjData`). One per env; `Send`, not `Sync`.
pub struct Data {
    ptr: NonNull<sys::mjData>,
    dims: Dims,
    /// MuJoCo's message, if a fatal error left this block inconsistent; only a reset clears it.
    fatal: Option<String>,
}

// SAFETY: an mjData is a heap block owned by this value with no thread affinity; MuJoCo keeps
// no global references to it. It is not Sync: stepping mutates it.
unsafe impl Send for Data {}

impl Drop for Data {
    fn drop(&mut self) {
        // SAFETY: ptr came from mj_makeData/mj_copyData and is deleted exactly once, here.
        unsafe { sys::mj_deleteData(self.ptr.as_ptr()) };
    }
}

impl Data {
    /// Allocates data for `model`, at the model's reference configuration (qpos0).
    pub fn new(model: &Model) -> Data {
        fatal_guard::install();
        hfield_prefilter::install();
        terrain_collider::install();
        // SAFETY: the model is valid; mj_makeData returns null only on allocation failure.
        let ptr = unsafe { sys::mj_makeData(model.as_ptr()) };
        Data {
            ptr: NonNull::new(ptr).expect("mj_makeData: out of memory"),
            dims: Dims::of(model),
            fatal: None,
        }
    }

    /// A deep copy of this data (`mj_copyData`).
    pub fn duplicate(&self, model: &Model) -> Data {
        self.check(model);
        // SAFETY: a null destination asks MuJoCo to allocate; model and source match in shape.
        let ptr =
            unsafe { sys::mj_copyData(std::ptr::null_mut(), model.as_ptr(), self.ptr.as_ptr()) };
        Data {
            ptr: NonNull::new(ptr).expect("mj_copyData: out of memory"),
            dims: self.dims,
            fatal: self.fatal.clone(),
        }
    }

    /// Overwrites this block with a copy of `source` (`mj_copyData` into the existing buffers),
    /// both for models of `model`'s shape.
    pub fn copy_from(&mut self, model: &Model, source: &Data) {
        self.check(model);
        source.check(model);
        // SAFETY: both blocks were made for models of this shape (checked above), so the
        // destination's buffers fit the source; &mut self gives exclusive access to it.
        unsafe { sys::mj_copyData(self.ptr.as_ptr(), model.as_ptr(), source.ptr.as_ptr()) };
        self.fatal.clone_from(&source.fatal);
    }

    #[inline]
    pub(super) fn check(&self, model: &Model) {
        assert_eq!(
            self.dims,
            Dims::of(model),
            "this data block was made for a model of another shape than {}",
            model.source().display()
        );
    }

    pub(super) fn as_mut_ptr(&mut self) -> *mut sys::mjData {
        self.ptr.as_ptr()
    }

    pub(super) fn raw(&self) -> &sys::mjData {
        // SAFETY: ptr is valid for the lifetime of self; shared access only reads.
        unsafe { self.ptr.as_ref() }
    }

    fn raw_mut(&mut self) -> &mut sys::mjData {
        // SAFETY: &mut self gives exclusive access.
        unsafe { self.ptr.as_mut() }
    }

    /// Advances the simulation by one timestep with the current `ctrl`.
    ///
    /// A fatal MuJoCo error inside the step (its stack arena overflowing, say) comes back as
    /// [`MjError::Fatal`] instead of ending the process; the block must then be reset
    /// ([`Data::reset`]) before it steps again.
    #[inline]
    pub fn step(&mut self, model: &Model) -> Result<(), MjError> {
        self.step_n(model, 1)
    }

    /// `n` timesteps with the current `ctrl` (one guarded call); errors as [`Data::step`].
    pub fn step_n(&mut self, model: &Model, n: usize) -> Result<(), MjError> {
        self.check(model);
        self.usable()?;
        // SAFETY: model and data are valid and of matching shape (checked); &mut self is
        // exclusive and MuJoCo only reads the model.
        let result = unsafe { fatal_guard::step(model.as_ptr(), self.ptr.as_ptr(), n) };
        self.settle(result)
    }

    /// Computes positions, velocities, contacts and forces for the current state, no time
    /// step. Errors as [`Data::step`].
    pub fn forward(&mut self, model: &Model) -> Result<(), MjError> {
        self.check(model);
        self.usable()?;
        // SAFETY: as in step_n.
        let result = unsafe { fatal_guard::forward(model.as_ptr(), self.ptr.as_ptr()) };
        self.settle(result)
    }

    /// Whether a fatal MuJoCo error left this block unusable until a reset.
    pub fn needs_reset(&self) -> bool {
        self.fatal.is_some()
    }

    fn usable(&self) -> Result<(), MjError> {
        match &self.fatal {
            Some(first) => Err(MjError::Fatal {
                message: format!("{first} (and the data block was not reset since)"),
            }),
            None => Ok(()),
        }
    }

    fn settle(&mut self, result: Result<(), String>) -> Result<(), MjError> {
        result.map_err(|message| {
            self.fatal = Some(message.clone());
            MjError::Fatal { message }
        })
    }

    /// Resets to the model's reference configuration, zero velocity, zero controls.
    pub fn reset(&mut self, model: &Model) {
        self.check(model);
        // SAFETY: as in step_n. mj_resetData also rewinds the stack and arena that a fatal
        // error may have left unbalanced.
        unsafe { sys::mj_resetData(model.as_ptr(), self.ptr.as_ptr()) };
        self.fatal = None;
    }

    /// Resets to keyframe `key`.
    pub fn reset_to_keyframe(&mut self, model: &Model, key: usize) {
        self.check(model);
        assert!(key < model.nkey(), "keyframe {key} out of range");
        // SAFETY: as in step_n; key is a valid keyframe index.
        unsafe { sys::mj_resetDataKeyframe(model.as_ptr(), self.ptr.as_ptr(), key as c_int) };
        self.fatal = None;
    }

    /// Number of values [`Data::state`] writes for `spec`.
    pub fn state_size(model: &Model, spec: StateSpec) -> usize {
        // SAFETY: the model is valid.
        unsafe { sys::mj_stateSize(model.as_ptr(), spec.raw()) as usize }
    }

    /// Copies the state selected by `spec` into `out` (length [`Data::state_size`]).
    pub fn state(&self, model: &Model, spec: StateSpec, out: &mut [f64]) -> Result<(), MjError> {
        self.check(model);
        let expected = Self::state_size(model, spec);
        if out.len() != expected {
            return Err(MjError::Shape {
                what: "state vector",
                expected,
                got: out.len(),
            });
        }
        // SAFETY: out has exactly the size MuJoCo writes for this spec (checked above).
        unsafe {
            sys::mj_getState(
                model.as_ptr(),
                self.ptr.as_ptr(),
                out.as_mut_ptr(),
                spec.raw(),
            )
        };
        Ok(())
    }

    /// Restores a state written by [`Data::state`] with the same `spec`.
    pub fn set_state(
        &mut self,
        model: &Model,
        spec: StateSpec,
        state: &[f64],
    ) -> Result<(), MjError> {
        self.check(model);
        let expected = Self::state_size(model, spec);
        if state.len() != expected {
            return Err(MjError::Shape {
                what: "state vector",
                expected,
                got: state.len(),
            });
        }
        // SAFETY: state has exactly the size MuJoCo reads for this spec (checked above).
        unsafe {
            sys::mj_setState(
                model.as_ptr(),
                self.ptr.as_ptr(),
                state.as_ptr(),
                spec.raw(),
            )
        };
        Ok(())
    }

    /// Bytes this data block holds (its buffer plus its arena for contacts and scratch).
    pub fn bytes(&self) -> usize {
        let d = self.raw();
        (d.nbuffer + d.narena).max(0) as usize
    }

    /// Largest arena use (contacts, constraints, stack) seen since the last reset, bytes:
    /// what a model's `<size memory="..."/>` must cover.
    pub fn arena_high_water(&self) -> usize {
        let d = self.raw();
        (d.maxuse_arena + d.maxuse_stack).max(0) as usize
    }

    /// Simulation time, s.
    pub fn time(&self) -> f64 {
        self.raw().time
    }
    pub fn set_time(&mut self, t: f64) {
        self.raw_mut().time = t;
    }

    /// How often MuJoCo raised `warning` since the last reset (bad qacc means it blew up and
    /// MuJoCo reset the state itself).
    pub fn warning_count(&self, warning: Warning) -> u32 {
        self.raw().warning[warning.raw()].number.max(0) as u32
    }

    /// Clears all warning counters.
    pub fn clear_warnings(&mut self) {
        for w in self.raw_mut().warning.iter_mut() {
            *w = sys::mjWarningStat {
                lastinfo: 0,
                number: 0,
            };
        }
    }

    /// Active contacts after the last step or forward.
    pub fn contacts(&self) -> &[Contact] {
        let d = self.raw();
        let n = d.ncon.max(0) as usize;
        if n == 0 || d.contact.is_null() {
            return &[];
        }
        // SAFETY: MuJoCo stores ncon contacts contiguously at d.contact, valid until the next
        // call that mutates the data (which needs &mut self).
        unsafe { std::slice::from_raw_parts(d.contact, n) }
    }

    /// Force and torque of contact `i` in its contact frame: normal force first.
    pub fn contact_force(&self, model: &Model, i: usize) -> [f64; 6] {
        self.check(model);
        assert!(i < self.contacts().len(), "contact {i} out of range");
        let mut out = [0.0; 6];
        // SAFETY: i indexes an active contact; out has the 6 slots MuJoCo writes.
        unsafe {
            sys::mj_contactForce(
                model.as_ptr(),
                self.ptr.as_ptr(),
                i as c_int,
                out.as_mut_ptr(),
            )
        };
        out
    }

    /// Velocity of a body, geom or site: (angular, linear), in the world frame (or the object's
    /// own frame when `local`), from the last forward pass (`mj_objectVelocity`).
    pub fn object_velocity(
        &self,
        model: &Model,
        kind: ObjKind,
        id: usize,
        local: bool,
    ) -> [f64; 6] {
        self.check(model);
        let count = match kind {
            ObjKind::Body => model.nbody(),
            ObjKind::Geom => model.ngeom(),
            ObjKind::Site => model.nsite(),
            other => panic!("object_velocity: {} has no pose", other.label()),
        };
        assert!(id < count, "{} {id} out of range", kind.label());
        let mut out = [0.0; 6];
        // SAFETY: kind is a body/geom/site kind and id is in range (checked); out has the 6
        // values MuJoCo writes.
        unsafe {
            sys::mj_objectVelocity(
                model.as_ptr(),
                self.ptr.as_ptr(),
                kind.raw() as c_int,
                id as c_int,
                out.as_mut_ptr(),
                local as c_int,
            )
        };
        out
    }

    /// Casts a ray from `pnt` along `vec` against geoms (groups 0..5 all included when
    /// `geomgroup` is None; static geoms included when `include_static`), ignoring body
    /// `exclude_body`. Returns the distance in units of |vec| and the geom hit.
    pub fn ray(
        &self,
        model: &Model,
        pnt: [f64; 3],
        vec: [f64; 3],
        geomgroup: Option<&[u8; 6]>,
        include_static: bool,
        exclude_body: Option<usize>,
    ) -> Option<(f64, usize)> {
        self.check(model);
        let mut geom: [c_int; 1] = [-1];
        let group = geomgroup.map_or(std::ptr::null(), |g| g.as_ptr());
        let exclude = exclude_body.map_or(-1, |b| b as c_int);
        // SAFETY: pnt and vec hold 3 values each; group is null or 6 bytes (mjNGROUP); geom
        // has 1 slot; the normal output is null (allowed).
        let dist = unsafe {
            sys::mj_ray(
                model.as_ptr(),
                self.ptr.as_ptr(),
                pnt.as_ptr(),
                vec.as_ptr(),
                group,
                include_static,
                exclude,
                geom.as_mut_ptr(),
                std::ptr::null_mut(),
            )
        };
        (dist >= 0.0 && geom[0] >= 0).then_some((dist, geom[0] as usize))
    }

    /// Casts a ray against one heightfield geom only.
    pub fn ray_hfield(
        &self,
        model: &Model,
        geom: usize,
        pnt: [f64; 3],
        vec: [f64; 3],
    ) -> Option<f64> {
        self.check(model);
        assert!(geom < model.ngeom(), "geom {geom} out of range");
        assert_eq!(
            model.geom_type()[geom] as u32,
            sys::mjtGeom_mjGEOM_HFIELD,
            "geom {geom} is not a heightfield"
        );
        // SAFETY: geom is a heightfield geom of this model; pnt/vec hold 3 values; the normal
        // output may be null.
        let dist = unsafe {
            sys::mj_rayHfield(
                model.as_ptr(),
                self.ptr.as_ptr(),
                geom as c_int,
                pnt.as_ptr(),
                vec.as_ptr(),
                std::ptr::null_mut(),
            )
        };
        (dist >= 0.0).then_some(dist)
    }
}

/// Generates read views of mjData arrays of `count` items of `f64` or `[f64; N]`.
macro_rules! data_arrays {
    ($($name:ident: $field:ident [$count:ident] as $item:ty;)*) => {
        impl Data {
            $(
                #[doc = concat!("`mjData.", stringify!($field), "`.")]
                #[inline]
                pub fn $name(&self) -> &[$item] {
                    let len = self.dims.$count;
                    let ptr = self.raw().$field;
                    if len == 0 || ptr.is_null() {
                        return &[];
                    }
                    // SAFETY: MuJoCo allocates count * size_of::<item>() / 8 doubles for this
                    // array; $item is f64 or [f64; N] with the same alignment, so the cast
                    // reinterprets the block exactly; reads only, while &self lives.
                    unsafe { std::slice::from_raw_parts(ptr.cast::<$item>(), len) }
                }
            )*
        }
    };
}

/// Generates write views of the mjData arrays that are inputs to the next step.
macro_rules! data_arrays_mut {
    ($($name_mut:ident: $field:ident [$count:ident] as $item:ty;)*) => {
        impl Data {
            $(
                #[doc = concat!("`mjData.", stringify!($field), "`, writable.")]
                #[inline]
                pub fn $name_mut(&mut self) -> &mut [$item] {
                    let len = self.dims.$count;
                    let ptr = self.raw_mut().$field;
                    if len == 0 || ptr.is_null() {
                        return &mut [];
                    }
                    // SAFETY: as for the read views; &mut self gives exclusive access. Any
                    // f64 bit pattern is a valid value: a bad one yields a NaN state that
                    // MuJoCo flags with a warning, never a memory error.
                    unsafe { std::slice::from_raw_parts_mut(ptr.cast::<$item>(), len) }
                }
            )*
        }
    };
}

data_arrays! {
    qpos: qpos[nq] as f64;
    qvel: qvel[nv] as f64;
    qacc: qacc[nv] as f64;
    act: act[na] as f64;
    ctrl: ctrl[nu] as f64;
    qfrc_applied: qfrc_applied[nv] as f64;
    qfrc_actuator: qfrc_actuator[nv] as f64;
    actuator_force: actuator_force[nu] as f64;
    xfrc_applied: xfrc_applied[nbody] as [f64; 6];
    xpos: xpos[nbody] as [f64; 3];
    xquat: xquat[nbody] as [f64; 4];
    xmat: xmat[nbody] as [f64; 9];
    subtree_com: subtree_com[nbody] as [f64; 3];
    cvel: cvel[nbody] as [f64; 6];
    cfrc_ext: cfrc_ext[nbody] as [f64; 6];
    geom_xpos: geom_xpos[ngeom] as [f64; 3];
    geom_xmat: geom_xmat[ngeom] as [f64; 9];
    site_xpos: site_xpos[nsite] as [f64; 3];
    sensordata: sensordata[nsensordata] as f64;
}

data_arrays_mut! {
    qpos_mut: qpos[nq] as f64;
    qvel_mut: qvel[nv] as f64;
    act_mut: act[na] as f64;
    ctrl_mut: ctrl[nu] as f64;
    qfrc_applied_mut: qfrc_applied[nv] as f64;
    xfrc_applied_mut: xfrc_applied[nbody] as [f64; 6];
}
