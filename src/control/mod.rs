//! Joint-level control computed in Rust every physics substep.

mod pd;

pub use pd::PdController;
