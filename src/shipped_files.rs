//! Files that ship with gaitforge (training configs, robot configs and their MJCF, terrain
//! presets), found from any folder: a relative path is looked for (1) as given, from the current
//! folder, (2) under `$GAITFORGE_HOME`, (3) under the source tree the binary was built from, if
//! that still exists. An installed binary run elsewhere therefore needs `GAITFORGE_HOME` set to
//! a folder holding `configs/`, `mjcf/` and `terrains/`.

use std::path::{Path, PathBuf};

/// The environment variable naming a folder that holds the shipped files.
pub const HOME_VAR: &str = "GAITFORGE_HOME";

/// A file not found in any of the places looked in.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: not found; looked in {}", path.display(), searched.join(", "))]
pub struct ShippedFileError {
    /// The path as asked for.
    pub path: PathBuf,
    /// Where it was looked for, in order (a place skipped says why).
    pub searched: Vec<String>,
}

/// The folders a relative path is looked up under, after the current folder.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ShippedRoots {
    /// `$GAITFORGE_HOME`, when set (and not empty).
    pub home: Option<PathBuf>,
    /// The source tree the binary was built from.
    pub source_tree: PathBuf,
}

impl ShippedRoots {
    /// `$GAITFORGE_HOME` and the build's source tree.
    pub fn from_env() -> ShippedRoots {
        ShippedRoots {
            home: std::env::var_os(HOME_VAR)
                .filter(|v| !v.is_empty())
                .map(PathBuf::from),
            source_tree: PathBuf::from(env!("CARGO_MANIFEST_DIR")),
        }
    }

    /// The first existing file or folder for `path`, in the order of the module doc.
    pub fn find(&self, path: &Path) -> Result<PathBuf, ShippedFileError> {
        if path.exists() {
            return Ok(path.to_path_buf());
        }
        let mut searched = vec![format!("{} (as given)", path.display())];
        if path.is_absolute() {
            return Err(ShippedFileError {
                path: path.to_path_buf(),
                searched,
            });
        }
        match &self.home {
            Some(home) => {
                let p = home.join(path);
                if p.exists() {
                    return Ok(p);
                }
                searched.push(format!("{} (${HOME_VAR})", p.display()));
            }
            None => searched.push(format!("${HOME_VAR} (not set)")),
        }
        if self.source_tree.is_dir() {
            let p = self.source_tree.join(path);
            if p.exists() {
                return Ok(p);
            }
            searched.push(format!("{} (the source tree)", p.display()));
        } else {
            searched.push(format!(
                "the source tree {} (gone)",
                self.source_tree.display()
            ));
        }
        Err(ShippedFileError {
            path: path.to_path_buf(),
            searched,
        })
    }
}

/// The first existing file or folder for `path`: as given, under `$GAITFORGE_HOME`, under the
/// source tree.
pub fn shipped_path(path: impl AsRef<Path>) -> Result<PathBuf, ShippedFileError> {
    ShippedRoots::from_env().find(path.as_ref())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("gaitforge-shipped-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn touch(path: &Path) {
        std::fs::create_dir_all(path.parent().unwrap()).unwrap();
        std::fs::write(path, "x").unwrap();
    }

    #[test]
    fn looks_as_given_then_home_then_source_tree() {
        let (home, tree) = (scratch("home"), scratch("tree"));
        let roots = ShippedRoots {
            home: Some(home.clone()),
            source_tree: tree.clone(),
        };
        let rel = Path::new("shipped_test_presets/only_here.toml");
        touch(&tree.join(rel));
        assert_eq!(roots.find(rel), Ok(tree.join(rel)));
        touch(&home.join(rel));
        assert_eq!(
            roots.find(rel),
            Ok(home.join(rel)),
            "home before source tree"
        );
        // An existing path as given wins over both (this crate's own manifest, from the
        // folder cargo runs the tests in).
        let here = Path::new("Cargo.toml");
        touch(&home.join(here));
        assert_eq!(roots.find(here), Ok(here.to_path_buf()));
        // Folders are found too.
        let folder = Path::new("shipped_test_presets");
        assert_eq!(roots.find(folder), Ok(home.join(folder)));
        std::fs::remove_dir_all(&home).unwrap();
        std::fs::remove_dir_all(&tree).unwrap();
    }

    #[test]
    fn a_missing_file_names_every_place_looked_in() {
        let tree = scratch("gone");
        std::fs::remove_dir_all(&tree).unwrap();
        let roots = ShippedRoots {
            home: None,
            source_tree: tree.clone(),
        };
        let err = roots.find(Path::new("configs/none.toml")).unwrap_err();
        assert_eq!(err.path, Path::new("configs/none.toml"));
        assert_eq!(
            err.to_string(),
            format!(
                "configs/none.toml: not found; looked in configs/none.toml (as given), \
                 $GAITFORGE_HOME (not set), the source tree {} (gone)",
                tree.display()
            )
        );
        let home = scratch("empty-home");
        let roots = ShippedRoots {
            home: Some(home.clone()),
            source_tree: home.clone(),
        };
        let err = roots.find(Path::new("configs/none.toml")).unwrap_err();
        let h = home.join("configs/none.toml");
        assert_eq!(
            err.searched,
            [
                "configs/none.toml (as given)".to_string(),
                format!("{} ($GAITFORGE_HOME)", h.display()),
                format!("{} (the source tree)", h.display()),
            ]
        );
        std::fs::remove_dir_all(&home).unwrap();
    }

    #[test]
    fn an_absolute_path_is_only_looked_at_as_given() {
        let home = scratch("abs");
        let roots = ShippedRoots {
            home: Some(home.clone()),
            source_tree: home.clone(),
        };
        let missing = home.join("nothing.toml");
        let err = roots.find(&missing).unwrap_err();
        assert_eq!(err.searched, [format!("{} (as given)", missing.display())]);
        std::fs::remove_dir_all(&home).unwrap();
    }

    #[test]
    fn the_shipped_defaults_are_found() {
        for p in [
            "configs/hexapod_stage1.toml",
            "configs/robots/go1.toml",
            "terrains/curriculum.toml",
        ] {
            let found = shipped_path(p).unwrap();
            assert!(found.is_file(), "{p} -> {}", found.display());
        }
    }
}
