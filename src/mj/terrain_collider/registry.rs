//! Which models use the exact terrain collider. MuJoCo's collision table is one per process,
//! so the functions installed in it look the model up here on every call: a fixed array of
//! slots read without locks (training has one model per randomization variant, so the scan is
//! short); writers hold a mutex.

use std::sync::Mutex;
use std::sync::atomic::{AtomicPtr, AtomicUsize, Ordering};

use crate::mj::sys;

const SLOTS: usize = 4096;

static MODELS: [AtomicPtr<sys::mjModel>; SLOTS] =
    [const { AtomicPtr::new(std::ptr::null_mut()) }; SLOTS];
/// One past the highest slot ever used: readers scan no further.
static HIGH: AtomicUsize = AtomicUsize::new(0);
static WRITE: Mutex<()> = Mutex::new(());

/// Marks a model as using the exact collider; false when every slot is taken.
pub(in crate::mj) fn add(m: *mut sys::mjModel) -> bool {
    let _guard = WRITE.lock().unwrap_or_else(|e| e.into_inner());
    let high = HIGH.load(Ordering::Relaxed);
    if MODELS[..high]
        .iter()
        .any(|s| s.load(Ordering::Relaxed) == m)
    {
        return true;
    }
    let Some(i) = MODELS
        .iter()
        .position(|s| s.load(Ordering::Relaxed).is_null())
    else {
        return false;
    };
    MODELS[i].store(m, Ordering::Release);
    HIGH.fetch_max(i + 1, Ordering::Release);
    true
}

pub(in crate::mj) fn remove(m: *mut sys::mjModel) {
    let _guard = WRITE.lock().unwrap_or_else(|e| e.into_inner());
    let high = HIGH.load(Ordering::Relaxed);
    for s in &MODELS[..high] {
        if s.load(Ordering::Relaxed) == m {
            s.store(std::ptr::null_mut(), Ordering::Release);
        }
    }
}

#[inline]
pub(in crate::mj) fn contains(m: *const sys::mjModel) -> bool {
    let high = HIGH.load(Ordering::Acquire);
    MODELS[..high]
        .iter()
        .any(|s| std::ptr::eq(s.load(Ordering::Acquire), m))
}
