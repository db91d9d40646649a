use std::path::{Path, PathBuf};

/// Folder of the robot configs shipped with gaitforge, relative to the repository root.
pub const ROBOT_CONFIG_DIR: &str = "configs/robots";

/// Resolves a robot argument: a path to a TOML as is, else a built-in name such as `go1`
/// looked up in `configs/robots/` under the current folder, then under the source tree.
pub fn robot_config_path(name_or_path: &str) -> PathBuf {
    let as_path = Path::new(name_or_path);
    if name_or_path.ends_with(".toml") || as_path.is_file() {
        return as_path.to_path_buf();
    }
    let file = format!("{name_or_path}.toml");
    let local = Path::new(ROBOT_CONFIG_DIR).join(&file);
    if local.is_file() {
        return local;
    }
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(ROBOT_CONFIG_DIR)
        .join(&file);
    if shipped.is_file() { shipped } else { local }
}

/// The built-in robot configs, sorted by file name.
pub fn builtin_robot_configs() -> Vec<PathBuf> {
    let local = Path::new(ROBOT_CONFIG_DIR);
    let dir = if local.is_dir() {
        local.to_path_buf()
    } else {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(ROBOT_CONFIG_DIR)
    };
    let mut found: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|entries| {
            entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect()
        })
        .unwrap_or_default();
    found.sort();
    found
}
