use std::path::{Path, PathBuf};

use crate::shipped_files::{ShippedFileError, shipped_path};

/// Folder of the robot configs shipped with gaitforge, relative to the repository root.
pub const ROBOT_CONFIG_DIR: &str = "configs/robots";

/// The robot config a robot argument names: a path to a TOML, else a built-in name such as
/// `go1` for `configs/robots/go1.toml`; either is looked up as [`shipped_path`] does.
pub fn find_robot_config(name_or_path: &str) -> Result<PathBuf, ShippedFileError> {
    let as_path = Path::new(name_or_path);
    if name_or_path.ends_with(".toml") || as_path.is_file() {
        return shipped_path(as_path);
    }
    shipped_path(Path::new(ROBOT_CONFIG_DIR).join(format!("{name_or_path}.toml")))
}

/// [`find_robot_config`], or the path asked for when it is found nowhere (loading it then
/// reports the missing file).
pub fn robot_config_path(name_or_path: &str) -> PathBuf {
    find_robot_config(name_or_path).unwrap_or_else(|e| e.path)
}

/// The built-in robot configs, sorted by file name.
pub fn builtin_robot_configs() -> Result<Vec<PathBuf>, ShippedFileError> {
    let dir = shipped_path(ROBOT_CONFIG_DIR)?;
    let mut found: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect()
        })
        .unwrap_or_default();
    found.sort();
    Ok(found)
}
