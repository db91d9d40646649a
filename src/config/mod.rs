//! Loading TOML configs with `--set key=value` overrides merged over the file, and checking
//! every value right after parsing.

pub mod check;
mod overrides;
mod validate;

pub use overrides::{ConfigError, apply_override, load_toml_with_overrides, with_overrides};
#[cfg(test)]
pub(crate) use validate::invalid_after;
pub use validate::{InvalidValue, Validate};
