//! Safe MuJoCo bindings: the only module with `unsafe`.
//!
//! One [`Model`] is shared read-only by every env (`&Model` is `Sync`); each env owns one
//! [`Data`]. Every unsafe block carries a `// SAFETY:` comment.
#![allow(unsafe_code)]

mod data;
mod error;
mod fatal_guard;
mod gl_context;
mod hfield_prefilter;
mod model;
mod profile;
mod render;
mod spec;
#[allow(
    non_upper_case_globals,
    non_camel_case_types,
    non_snake_case,
    dead_code,
    unsafe_op_in_unsafe_fn,
    clippy::all
)]
pub mod sys;
mod terrain_collider;
mod version;

pub use data::{Contact, Data, StateSpec, Warning};
pub use error::MjError;
pub use gl_context::{EGL_LIBRARY, GL_PACKAGES, GlContext, GlError};
pub use hfield_prefilter::{hfield_pair_is_clear, hfield_prefilter_enabled, set_hfield_prefilter};
pub use model::{
    Actuator, ActuatorBias, ActuatorDyn, ActuatorGain, ActuatorTrn, GeomKind, Hfield, JointKind,
    Model, ObjKind, global_warning_count,
};
pub use profile::{Stage, enable_timers};
pub use render::{RenderError, RenderSettings, Renderer, TrackingCamera};
pub use spec::{HfieldShape, Spec, WorldGeom};
pub use terrain_collider::TerrainCollider;
pub use version::{HEADER_VERSION, check_version, linked_version, linked_version_string};
