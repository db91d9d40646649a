//! MuJoCo's fatal errors (`mju_error`, say its stack arena overflowing in the solver) as
//! `Result`s instead of MuJoCo's default `exit(1)`.
//!
//! The jump target lives in C (`fatal_guard.c`, compiled by build.rs): Rust cannot call
//! `setjmp`. The handler is process-wide; each thread has its own target, so one env's error
//! unwinds only its own step.

use std::ffi::{CStr, c_char, c_int};
use std::sync::Once;

use super::sys;

unsafe extern "C" {
    fn gaitforge_install_error_guard();
    fn gaitforge_step_guarded(
        m: *const sys::mjModel,
        d: *mut sys::mjData,
        nstep: c_int,
        buf: *mut c_char,
        cap: c_int,
    ) -> c_int;
    fn gaitforge_forward_guarded(
        m: *const sys::mjModel,
        d: *mut sys::mjData,
        buf: *mut c_char,
        cap: c_int,
    ) -> c_int;
    fn gaitforge_make_render_context_guarded(
        m: *const sys::mjModel,
        con: *mut sys::mjrContext,
        fontscale: c_int,
        buf: *mut c_char,
        cap: c_int,
    ) -> c_int;
}

const MESSAGE_CAP: usize = 1024;

/// Installs the handler once per process (before the first data block exists).
pub(super) fn install() {
    static INSTALL: Once = Once::new();
    // SAFETY: sets MuJoCo's legacy error-handler pointer to a C function that either jumps to a
    // target armed on the calling thread or prints and exits, as MuJoCo's default does. Once
    // makes the write happen before any guarded call reads it.
    INSTALL.call_once(|| unsafe { gaitforge_install_error_guard() });
}

fn message(buf: &[c_char; MESSAGE_CAP]) -> String {
    // SAFETY: the C side always NUL-terminates within the buffer.
    unsafe { CStr::from_ptr(buf.as_ptr()) }
        .to_string_lossy()
        .into_owned()
}

/// `mj_step` `n` times; Err(MuJoCo's message) if it raised a fatal error.
///
/// # Safety
/// `m` and `d` must be valid, of matching shape, and `d` not used by another thread.
pub(super) unsafe fn step(
    m: *const sys::mjModel,
    d: *mut sys::mjData,
    n: usize,
) -> Result<(), String> {
    let mut buf = [0 as c_char; MESSAGE_CAP];
    // SAFETY: the caller guarantees m and d; buf outlives the call and its length is passed.
    let failed =
        unsafe { gaitforge_step_guarded(m, d, n as c_int, buf.as_mut_ptr(), MESSAGE_CAP as c_int) };
    if failed == 0 {
        Ok(())
    } else {
        Err(message(&buf))
    }
}

/// `mj_forward`; Err(MuJoCo's message) if it raised a fatal error.
///
/// # Safety
/// As for [`step`].
pub(super) unsafe fn forward(m: *const sys::mjModel, d: *mut sys::mjData) -> Result<(), String> {
    let mut buf = [0 as c_char; MESSAGE_CAP];
    // SAFETY: as in step.
    let failed = unsafe { gaitforge_forward_guarded(m, d, buf.as_mut_ptr(), MESSAGE_CAP as c_int) };
    if failed == 0 {
        Ok(())
    } else {
        Err(message(&buf))
    }
}

/// `mjr_makeContext`; Err(MuJoCo's message) if it raised a fatal error (an OpenGL context that
/// lacks what the renderer needs).
///
/// # Safety
/// `m` must be valid, `con` an initialized (`mjr_defaultContext`) context, and an OpenGL context
/// current on this thread.
pub(super) unsafe fn make_render_context(
    m: *const sys::mjModel,
    con: *mut sys::mjrContext,
    fontscale: c_int,
) -> Result<(), String> {
    install();
    let mut buf = [0 as c_char; MESSAGE_CAP];
    // SAFETY: as the caller guarantees; buf outlives the call and its length is passed.
    let failed = unsafe {
        gaitforge_make_render_context_guarded(
            m,
            con,
            fontscale,
            buf.as_mut_ptr(),
            MESSAGE_CAP as c_int,
        )
    };
    if failed == 0 {
        Ok(())
    } else {
        Err(message(&buf))
    }
}
