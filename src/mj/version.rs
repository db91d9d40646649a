use super::MjError;
use super::sys;

/// The MuJoCo version the committed bindings were generated from (`mjVERSION_HEADER`).
pub const HEADER_VERSION: i32 = sys::mjVERSION_HEADER as i32;

/// The version number of the linked library, e.g. 3017000 for 3.17.0.
pub fn linked_version() -> i32 {
    // SAFETY: mj_version takes no arguments and only returns a constant.
    unsafe { sys::mj_version() }
}

/// The linked library's version as text, e.g. "3.17.0".
pub fn linked_version_string() -> String {
    // SAFETY: mj_versionString returns a pointer to a static NUL-terminated string.
    let ptr = unsafe { sys::mj_versionString() };
    // SAFETY: the pointer is non-null and valid for the program's lifetime (static storage).
    unsafe { std::ffi::CStr::from_ptr(ptr) }
        .to_string_lossy()
        .into_owned()
}

/// Fails if the linked library and the headers disagree (a stale `MUJOCO_DIR`, say).
pub fn check_version() -> Result<(), MjError> {
    let linked = linked_version();
    if linked == HEADER_VERSION {
        Ok(())
    } else {
        Err(MjError::Version {
            linked,
            headers: HEADER_VERSION,
        })
    }
}
