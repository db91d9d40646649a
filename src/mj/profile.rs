//! MuJoCo's built-in stage timers (`mjData.timer`), for `gaitforge bench sim --profile`.
//!
//! MuJoCo times its pipeline stages only while the process-wide clock callback `mjcb_time`
//! is set; unset (the default) the timers cost nothing. [`enable_timers`] sets it for the rest
//! of the process, so only benchmarks call it.

use std::sync::OnceLock;
use std::time::Instant;

use super::{Data, sys};

/// A stage of `mj_step` that MuJoCo times.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The whole step.
    Step,
    /// Forward kinematics (body poses).
    Kinematics,
    /// Composite inertias and the mass matrix factorization.
    Inertia,
    /// Collision detection (broad and narrow phase).
    Collision,
    /// Building the constraint rows (contacts, joint limits) and their Jacobians.
    MakeConstraint,
    /// Projecting the constraints into the solver's space.
    ProjectConstraint,
    /// Velocity-dependent terms.
    Velocity,
    /// Actuator forces.
    Actuation,
    /// The constraint solver.
    Solver,
    /// Integration (implicit-fast includes its factorization).
    Advance,
}

impl Stage {
    /// Every stage below [`Stage::Step`]; together they cover the step up to bookkeeping.
    pub const PARTS: [Stage; 9] = [
        Stage::Kinematics,
        Stage::Inertia,
        Stage::Collision,
        Stage::MakeConstraint,
        Stage::ProjectConstraint,
        Stage::Velocity,
        Stage::Actuation,
        Stage::Solver,
        Stage::Advance,
    ];

    pub fn label(self) -> &'static str {
        match self {
            Stage::Step => "step",
            Stage::Kinematics => "kinematics",
            Stage::Inertia => "inertia",
            Stage::Collision => "collision",
            Stage::MakeConstraint => "make_constraint",
            Stage::ProjectConstraint => "project_constraint",
            Stage::Velocity => "velocity",
            Stage::Actuation => "actuation",
            Stage::Solver => "solver",
            Stage::Advance => "advance",
        }
    }

    fn raw(self) -> usize {
        (match self {
            Stage::Step => sys::mjtTimer_mjTIMER_STEP,
            Stage::Kinematics => sys::mjtTimer_mjTIMER_POS_KINEMATICS,
            Stage::Inertia => sys::mjtTimer_mjTIMER_POS_INERTIA,
            Stage::Collision => sys::mjtTimer_mjTIMER_POS_COLLISION,
            Stage::MakeConstraint => sys::mjtTimer_mjTIMER_POS_MAKE,
            Stage::ProjectConstraint => sys::mjtTimer_mjTIMER_POS_PROJECT,
            Stage::Velocity => sys::mjtTimer_mjTIMER_VELOCITY,
            Stage::Actuation => sys::mjtTimer_mjTIMER_ACTUATION,
            Stage::Solver => sys::mjtTimer_mjTIMER_CONSTRAINT,
            Stage::Advance => sys::mjtTimer_mjTIMER_ADVANCE,
        }) as usize
    }
}

fn epoch() -> Instant {
    static EPOCH: OnceLock<Instant> = OnceLock::new();
    *EPOCH.get_or_init(Instant::now)
}

extern "C" fn clock_ms() -> sys::mjtNum {
    epoch().elapsed().as_secs_f64() * 1e3
}

/// Turns MuJoCo's stage timers on for every data block in the process (from the next step on).
pub fn enable_timers() {
    epoch();
    // SAFETY: mjcb_time is a plain function-pointer global that MuJoCo only reads. The written
    // function is thread-safe (it reads a monotonic clock) and lives for the whole program. A
    // step running on another thread meanwhile reads either the old or the new pointer; both
    // are valid, and MuJoCo checks it for null before each call.
    unsafe { sys::mjcb_time = Some(clock_ms) };
}

impl Data {
    /// Time spent in `stage` since the last reset, ms, and how many times it ran (zero unless
    /// [`enable_timers`] was called).
    pub fn stage_time(&self, stage: Stage) -> (f64, u64) {
        let t = self.raw().timer[stage.raw()];
        (t.duration, t.number.max(0) as u64)
    }

    /// Constraint rows of the last step (contacts, joint limits, ...).
    pub fn constraint_rows(&self) -> usize {
        self.raw().nefc.max(0) as usize
    }

    /// Iterations the constraint solver took in the last step.
    pub fn solver_iterations(&self) -> usize {
        self.raw().solver_niter[0].max(0) as usize
    }
}
