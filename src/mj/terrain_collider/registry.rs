//! Which models use the exact terrain collider. MuJoCo's collision table is one per process,
//! so the functions installed in it look the model up here on every call: a fixed array of
//! slots read without locks, writers holding a mutex, and in front of it a small per-thread
//! cache of answers that any change to the slots invalidates (a generation count), so a
//! lookup is one shared load in the common case.

use std::cell::Cell;
use std::sync::Mutex;
use std::sync::atomic::{AtomicPtr, AtomicU64, AtomicUsize, Ordering};

use crate::mj::sys;

const SLOTS: usize = 4096;

static MODELS: [AtomicPtr<sys::mjModel>; SLOTS] =
    [const { AtomicPtr::new(std::ptr::null_mut()) }; SLOTS];
/// One past the highest slot ever used: readers scan no further.
static HIGH: AtomicUsize = AtomicUsize::new(0);
static WRITE: Mutex<()> = Mutex::new(());
/// Bumped after every change to the slots.
static GENERATION: AtomicU64 = AtomicU64::new(0);

const CACHE: usize = 16;

thread_local! {
    /// (model address, generation, answer), indexed by a hash of the address.
    static ANSWERS: [Cell<(usize, u64, bool)>; CACHE] =
        const { [const { Cell::new((0, u64::MAX, false)) }; CACHE] };
}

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
    GENERATION.fetch_add(1, Ordering::Release);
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
    GENERATION.fetch_add(1, Ordering::Release);
}

#[inline]
pub(in crate::mj) fn contains(m: *const sys::mjModel) -> bool {
    let generation = GENERATION.load(Ordering::Acquire);
    let key = m as usize;
    let slot = (key >> 4) % CACHE;
    ANSWERS.with(|answers| {
        let (k, g, answer) = answers[slot].get();
        if k == key && g == generation {
            return answer;
        }
        let answer = scan(m);
        answers[slot].set((key, generation, answer));
        answer
    })
}

fn scan(m: *const sys::mjModel) -> bool {
    let high = HIGH.load(Ordering::Acquire);
    MODELS[..high]
        .iter()
        .any(|s| std::ptr::eq(s.load(Ordering::Acquire), m))
}
