//! Loading TOML configs with `--set key=value` overrides merged over the file.

mod overrides;

pub use overrides::{ConfigError, apply_override, load_toml_with_overrides, with_overrides};
