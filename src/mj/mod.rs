//! Safe MuJoCo bindings: the only module with `unsafe`.
#![allow(unsafe_code)]

#[allow(non_upper_case_globals, non_camel_case_types, non_snake_case, dead_code, clippy::all)]
pub mod sys;
