//! MuJoCo's model-editing API (`mjSpec`): parse an MJCF as MuJoCo parses it (includes, asset
//! folders, defaults and all), edit the few things gaitforge changes in a scene, compile.
//!
//! Scenes are edited here instead of as XML text so that a published `scene.xml` that includes
//! its robot from another file, or names its assets relative to its own folder, loads exactly
//! as it does in MuJoCo's viewer (docs/robots.md, "Scenes").

use std::ffi::{CStr, CString, c_char, c_int};
use std::path::{Path, PathBuf};
use std::ptr::NonNull;

use super::{MjError, Model, sys};

const ERROR_LEN: usize = 1000;

/// A parsed, not yet compiled model.
pub struct Spec {
    ptr: NonNull<sys::mjSpec>,
    source: PathBuf,
}

impl Drop for Spec {
    fn drop(&mut self) {
        // SAFETY: ptr came from mj_parseXML/mj_parseXMLString and is deleted exactly once.
        unsafe { sys::mj_deleteSpec(self.ptr.as_ptr()) };
    }
}

/// A geom that is a direct child of the world body, as the spec holds it.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldGeom {
    /// Position among the world body's direct geoms.
    pub index: usize,
    pub name: Option<String>,
    pub is_plane: bool,
    pub pos: [f64; 3],
    /// Whether any orientation (quat, euler, axisangle, ...) other than identity is given.
    pub rotated: bool,
}

/// The heightfield asset a terrain adds: samples and MuJoCo's `size` (radius_x, radius_y,
/// elevation_z, base_z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HfieldShape {
    pub nrow: usize,
    pub ncol: usize,
    pub size: [f64; 4],
}

impl Spec {
    /// Parses an MJCF file; includes and asset paths resolve against the file's folder.
    pub fn from_path(path: impl AsRef<Path>) -> Result<Spec, MjError> {
        let path = path.as_ref();
        super::check_version()?;
        if let Err(source) = std::fs::metadata(path) {
            return Err(MjError::Io {
                path: path.to_path_buf(),
                source,
            });
        }
        let c_path =
            CString::new(path.as_os_str().as_encoded_bytes()).map_err(|_| MjError::Load {
                path: path.to_path_buf(),
                message: "path contains a NUL byte".into(),
            })?;
        let mut error = [0 as c_char; ERROR_LEN];
        // SAFETY: c_path is NUL-terminated; error is a writable buffer of ERROR_LEN bytes of
        // which MuJoCo writes at most error_sz; a null VFS means the file system.
        let ptr = unsafe {
            sys::mj_parseXML(
                c_path.as_ptr(),
                std::ptr::null(),
                error.as_mut_ptr(),
                ERROR_LEN as c_int,
            )
        };
        Self::finish_parse(ptr, &error, path.to_path_buf())
    }

    /// Parses an MJCF document held in memory; `name` stands in for the file in errors.
    /// Relative paths inside it resolve against the current directory.
    pub fn from_xml_str(xml: &str, name: impl AsRef<Path>) -> Result<Spec, MjError> {
        let name = name.as_ref().to_path_buf();
        super::check_version()?;
        let c_xml = CString::new(xml).map_err(|_| MjError::Load {
            path: name.clone(),
            message: "the XML contains a NUL byte".into(),
        })?;
        let mut error = [0 as c_char; ERROR_LEN];
        // SAFETY: as in from_path, with the document as a NUL-terminated string.
        let ptr = unsafe {
            sys::mj_parseXMLString(
                c_xml.as_ptr(),
                std::ptr::null(),
                error.as_mut_ptr(),
                ERROR_LEN as c_int,
            )
        };
        Self::finish_parse(ptr, &error, name)
    }

    fn finish_parse(
        ptr: *mut sys::mjSpec,
        error: &[c_char; ERROR_LEN],
        path: PathBuf,
    ) -> Result<Spec, MjError> {
        match NonNull::new(ptr) {
            Some(ptr) => Ok(Spec { ptr, source: path }),
            None => Err(MjError::Load {
                path,
                message: c_text(error).unwrap_or_else(|| "unknown error".into()),
            }),
        }
    }

    /// The file (or stand-in name) this spec was parsed from.
    pub fn source(&self) -> &Path {
        &self.source
    }

    fn raw(&self) -> &sys::mjSpec {
        // SAFETY: ptr is valid for the lifetime of self; the reference is only read.
        unsafe { self.ptr.as_ref() }
    }

    /// The MJCF's `<size memory>` in bytes, `None` when it leaves the size to MuJoCo.
    pub fn memory(&self) -> Option<usize> {
        let m = self.raw().memory;
        (m >= 0).then_some(m as usize)
    }

    fn world(&self) -> Result<*mut sys::mjsBody, MjError> {
        // SAFETY: the spec is valid and the name is a NUL-terminated literal.
        let world = unsafe { sys::mjs_findBody(self.ptr.as_ptr(), c"world".as_ptr()) };
        if world.is_null() {
            return Err(self.error("the model has no world body".into()));
        }
        Ok(world)
    }

    /// The world body's direct geom children, in document order.
    fn world_geom_ptrs(&self) -> Result<Vec<*mut sys::mjsGeom>, MjError> {
        let world = self.world()?;
        let mut out = Vec::new();
        // SAFETY: world is a body of this spec; recurse = 0 walks its direct children only.
        let mut el = unsafe { sys::mjs_firstChild(world, sys::mjtObj_mjOBJ_GEOM, 0) };
        while !el.is_null() {
            // SAFETY: el is a geom element of this spec (asked for by type).
            let geom = unsafe { sys::mjs_asGeom(el) };
            if !geom.is_null() {
                out.push(geom);
            }
            // SAFETY: el is a child of world, as mjs_nextChild requires.
            el = unsafe { sys::mjs_nextChild(world, el, 0) };
        }
        Ok(out)
    }

    /// The geoms attached directly to the world body (floors, static scenery).
    pub fn world_geoms(&self) -> Result<Vec<WorldGeom>, MjError> {
        let ptrs = self.world_geom_ptrs()?;
        Ok(ptrs
            .iter()
            .enumerate()
            .map(|(index, &g)| {
                // SAFETY: g points to a geom owned by this spec, alive while &self is.
                let geom = unsafe { &*g };
                let rotated = geom.quat != [1.0, 0.0, 0.0, 0.0]
                    || geom.alt.type_ != sys::mjtOrientation_mjORIENTATION_QUAT
                    || geom.fromto.iter().all(|v| v.is_finite());
                WorldGeom {
                    index,
                    name: element_name(geom.element),
                    is_plane: geom.type_ == sys::mjtGeom_mjGEOM_PLANE,
                    pos: geom.pos,
                    rotated,
                }
            })
            .collect())
    }

    /// Adds a heightfield asset named `name` (its samples zero until written into the compiled
    /// model) and makes world geom `floor` (an index from [`Spec::world_geoms`]) a geom of it
    /// at `pos`, keeping the floor's name, class, friction, solver and look. With `floor` =
    /// `None` a new world geom named `name` is added instead.
    pub fn put_heightfield(
        &mut self,
        name: &str,
        shape: HfieldShape,
        floor: Option<usize>,
        pos: [f64; 3],
    ) -> Result<(), MjError> {
        let c_name = self.c_string(name)?;
        let geom = match floor {
            Some(index) => *self
                .world_geom_ptrs()?
                .get(index)
                .ok_or_else(|| self.error(format!("the world body has no geom number {index}")))?,
            None => self.add_world_geom(name)?,
        };
        // SAFETY: the spec is valid and exclusively borrowed.
        let hfield = unsafe { sys::mjs_addHField(self.ptr.as_ptr()) };
        if hfield.is_null() {
            return Err(self.error("MuJoCo could not add a heightfield".into()));
        }
        // SAFETY: hfield was just created in this spec; name is NUL-terminated.
        if unsafe { sys::mjs_setName((*hfield).element, c_name.as_ptr()) } != 0 {
            return Err(self.error(format!("an hfield named {name:?} exists already")));
        }
        let (nrow, ncol) = (
            c_int::try_from(shape.nrow).map_err(|_| self.error("too many rows".into()))?,
            c_int::try_from(shape.ncol).map_err(|_| self.error("too many columns".into()))?,
        );
        let cells = shape
            .nrow
            .checked_mul(shape.ncol)
            .and_then(|n| c_int::try_from(n).ok())
            .ok_or_else(|| self.error("the heightfield has too many samples".into()))?;
        // MuJoCo's compiler wants the samples given (its XML reader fills zeros itself); the
        // real heights go into the compiled model afterwards.
        let zeros = vec![0f32; cells as usize];
        // SAFETY: hfield and geom are elements of this spec, exclusively borrowed through
        // &mut self; mjs_setString copies the NUL-terminated name into MuJoCo's string and
        // mjs_setFloat copies `cells` floats from `zeros`, which holds exactly that many.
        unsafe {
            (*hfield).nrow = nrow;
            (*hfield).ncol = ncol;
            sys::mjs_setFloat((*hfield).userdata, zeros.as_ptr(), cells);
            (*hfield).size = shape.size;
            (*geom).type_ = sys::mjtGeom_mjGEOM_HFIELD;
            (*geom).pos = pos;
            sys::mjs_setString((*geom).hfieldname, c_name.as_ptr());
        }
        Ok(())
    }

    /// Adds a flat plane named `name` at z = 0 to the world body (a scene without a floor).
    pub fn add_floor_plane(&mut self, name: &str) -> Result<(), MjError> {
        let geom = self.add_world_geom(name)?;
        // SAFETY: geom was just created in this spec and is exclusively ours.
        unsafe {
            (*geom).type_ = sys::mjtGeom_mjGEOM_PLANE;
            (*geom).size = [0.0, 0.0, 0.05];
            (*geom).pos = [0.0; 3];
        }
        Ok(())
    }

    /// A new geom named `name` in the world body, with the body's default class.
    fn add_world_geom(&mut self, name: &str) -> Result<*mut sys::mjsGeom, MjError> {
        let c_name = self.c_string(name)?;
        let world = self.world()?;
        // SAFETY: world is a body of this spec; a null default means the body's own.
        let geom = unsafe { sys::mjs_addGeom(world, std::ptr::null()) };
        if geom.is_null() {
            return Err(self.error("MuJoCo could not add a geom".into()));
        }
        // SAFETY: geom was just created in this spec; the name is NUL-terminated.
        if unsafe { sys::mjs_setName((*geom).element, c_name.as_ptr()) } != 0 {
            return Err(self.error(format!("a geom named {name:?} exists already")));
        }
        Ok(geom)
    }

    /// Removes the geoms that collide with nothing and cannot add mass (a body with an
    /// explicit `<inertial>`, the world body, or a geom outside the compiler's inertia group
    /// range), then the meshes no remaining geom uses. Training renders nothing, and every
    /// env's model copy would otherwise carry the visual meshes. Returns (geoms, meshes)
    /// removed.
    pub fn strip_visual_geoms(&mut self) -> Result<(usize, usize), MjError> {
        let compiler = self.raw().compiler;
        let from_geoms = compiler.inertiafromgeom;
        let [g0, g1] = compiler.inertiagrouprange;
        let world = self.world()?;
        let mut doomed = Vec::new();
        let mut kept_meshes = std::collections::HashSet::new();
        // SAFETY: the spec is valid; geoms are walked with MuJoCo's own iterator.
        let mut el = unsafe { sys::mjs_firstElement(self.ptr.as_ptr(), sys::mjtObj_mjOBJ_GEOM) };
        while !el.is_null() {
            // SAFETY: el is a geom element of this spec.
            let geom = unsafe { sys::mjs_asGeom(el) };
            if !geom.is_null() {
                // SAFETY: geom is a geom of this spec, alive while &self is.
                let g = unsafe { &*geom };
                // SAFETY: el is an element of this spec; its parent is a body of it.
                let body = unsafe { sys::mjs_getParent(el) };
                let massless = body == world
                    || from_geoms == sys::mjtInertiaFromGeom_mjINERTIAFROMGEOM_FALSE
                    || g.group < g0
                    || g.group > g1
                    || (from_geoms == sys::mjtInertiaFromGeom_mjINERTIAFROMGEOM_AUTO
                        // SAFETY: a non-null parent is a body of this spec.
                        && !body.is_null()
                        && unsafe { (*body).explicitinertial });
                if g.contype == 0 && g.conaffinity == 0 && massless {
                    doomed.push(el);
                } else if g.type_ == sys::mjtGeom_mjGEOM_MESH {
                    // SAFETY: meshname is the geom's own string.
                    let text = unsafe { sys::mjs_getString(g.meshname) };
                    if !text.is_null() {
                        // SAFETY: a NUL-terminated string owned by the geom.
                        kept_meshes.insert(
                            unsafe { CStr::from_ptr(text) }
                                .to_string_lossy()
                                .into_owned(),
                        );
                    }
                }
            }
            // SAFETY: el belongs to this spec, as mjs_nextElement requires.
            el = unsafe { sys::mjs_nextElement(self.ptr.as_ptr(), el) };
        }
        let mut meshes = Vec::new();
        // SAFETY: as above, for the mesh assets.
        let mut el = unsafe { sys::mjs_firstElement(self.ptr.as_ptr(), sys::mjtObj_mjOBJ_MESH) };
        while !el.is_null() {
            if element_name(el).is_some_and(|n| !kept_meshes.contains(&n)) {
                meshes.push(el);
            }
            // SAFETY: el belongs to this spec.
            el = unsafe { sys::mjs_nextElement(self.ptr.as_ptr(), el) };
        }
        let counts = (doomed.len(), meshes.len());
        for el in doomed.into_iter().chain(meshes) {
            // SAFETY: each element was found in this spec above and is deleted once; deleting
            // a geom or a mesh leaves the other collected elements valid.
            if unsafe { sys::mjs_delete(self.ptr.as_ptr(), el) } != 0 {
                return Err(self.error("MuJoCo could not remove a visual-only geom or mesh".into()));
            }
        }
        Ok(counts)
    }

    /// Lengths of each keyframe's qpos, qvel, act and ctrl as the MJCF wrote them (0 = not
    /// given), with the keyframe's name.
    fn keyframe_lengths(&self) -> Vec<(Option<String>, [usize; 4])> {
        let mut out = Vec::new();
        // SAFETY: the spec is valid; keys are walked with MuJoCo's own iterator.
        let mut el = unsafe { sys::mjs_firstElement(self.ptr.as_ptr(), sys::mjtObj_mjOBJ_KEY) };
        while !el.is_null() {
            // SAFETY: el is a keyframe element of this spec.
            let key = unsafe { sys::mjs_asKey(el) };
            if !key.is_null() {
                let len = |v: *mut sys::mjDoubleVec| {
                    let mut n: c_int = 0;
                    if !v.is_null() {
                        // SAFETY: v is a vector owned by the key; MuJoCo writes its length.
                        unsafe { sys::mjs_getDouble(v, &mut n) };
                    }
                    n.max(0) as usize
                };
                // SAFETY: key points to a keyframe of this spec, alive while &self is.
                let k = unsafe { &*key };
                out.push((
                    element_name(k.element),
                    [len(k.qpos), len(k.qvel), len(k.act), len(k.ctrl)],
                ));
            }
            // SAFETY: el belongs to this spec, as mjs_nextElement requires.
            el = unsafe { sys::mjs_nextElement(self.ptr.as_ptr(), el) };
        }
        out
    }

    /// Compiles the spec. MuJoCo's compiler error is returned with the file name; so is a
    /// keyframe whose qpos, qvel, act or ctrl does not have the model's length (MuJoCo would
    /// fill the rest silently).
    pub fn compile(self) -> Result<Model, MjError> {
        let keys = self.keyframe_lengths();
        // SAFETY: the spec is valid; a null VFS means assets come from the file system.
        let ptr = unsafe { sys::mj_compile(self.ptr.as_ptr(), std::ptr::null()) };
        match NonNull::new(ptr) {
            Some(ptr) => {
                let model = Model::from_compiled(ptr, self.source.clone(), self.memory());
                let want = [model.nq(), model.nv(), model.na(), model.nu()];
                for (k, (name, got)) in keys.iter().enumerate() {
                    for (i, field) in ["qpos", "qvel", "act", "ctrl"].iter().enumerate() {
                        if got[i] != 0 && got[i] != want[i] {
                            let label = name
                                .as_ref()
                                .map_or_else(|| format!("number {}", k + 1), |n| format!("{n:?}"));
                            return Err(self.error(format!(
                                "<key> {label}: {field} has {} values, the model has {}",
                                got[i], want[i]
                            )));
                        }
                    }
                }
                Ok(model)
            }
            None => {
                // SAFETY: the spec is valid; MuJoCo returns its last error text (or null).
                let text = unsafe { sys::mjs_getError(self.ptr.as_ptr()) };
                let message = (!text.is_null())
                    // SAFETY: a non-null error is a NUL-terminated string owned by the spec.
                    .then(|| {
                        unsafe { CStr::from_ptr(text) }
                            .to_string_lossy()
                            .trim()
                            .to_string()
                    })
                    .filter(|t| !t.is_empty())
                    .unwrap_or_else(|| "unknown compiler error".into());
                Err(self.error(message))
            }
        }
    }

    fn error(&self, message: String) -> MjError {
        MjError::Load {
            path: self.source.clone(),
            message,
        }
    }

    fn c_string(&self, text: &str) -> Result<CString, MjError> {
        CString::new(text).map_err(|_| self.error(format!("{text:?} contains a NUL byte")))
    }
}

/// An element's name, `None` when it has none.
fn element_name(element: *mut sys::mjsElement) -> Option<String> {
    // SAFETY: element belongs to a live spec; mjs_getName returns its name string.
    let name = unsafe { sys::mjs_getName(element) };
    if name.is_null() {
        return None;
    }
    // SAFETY: name is a valid mjString; mjs_getString returns its NUL-terminated text.
    let text = unsafe { sys::mjs_getString(name) };
    if text.is_null() {
        return None;
    }
    // SAFETY: text is NUL-terminated and lives while the element does.
    let s = unsafe { CStr::from_ptr(text) }
        .to_string_lossy()
        .into_owned();
    (!s.is_empty()).then_some(s)
}

fn c_text(buf: &[c_char]) -> Option<String> {
    let bytes: Vec<u8> = buf
        .iter()
        .take_while(|&&c| c != 0)
        .map(|&c| c as u8)
        .collect();
    let text = String::from_utf8_lossy(&bytes).trim().to_string();
    (!text.is_empty()).then_some(text)
}
