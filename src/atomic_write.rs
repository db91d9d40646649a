//! Files that appear whole or not at all: everything gaitforge writes (checkpoints, configs,
//! datasets, figures, reports) goes to a temporary file beside the target, is flushed to disk,
//! then renamed over it. A crash or a kill leaves the old file intact and, at worst, a stale
//! temporary file `.<name>.tmp-<random>` that [`remove_stale_temp_files`] clears.

use std::fs::File;
use std::io::{Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use tempfile::NamedTempFile;

/// A file being written in place of `path`. Dropping it without [`AtomicFile::commit`] removes
/// the temporary file and leaves `path` as it was.
pub struct AtomicFile {
    tmp: NamedTempFile,
    path: PathBuf,
}

/// The folder a file lives in (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    path.parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// The prefix of every temporary file standing in for `name`.
fn temp_prefix(name: &str) -> String {
    format!(".{name}.tmp-")
}

impl AtomicFile {
    /// Starts writing `path`: creates the temporary file beside it (same folder, so the final
    /// rename never crosses file systems).
    pub fn create(path: &Path) -> std::io::Result<AtomicFile> {
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "out".into());
        let tmp = tempfile::Builder::new()
            .prefix(&temp_prefix(&name))
            .tempfile_in(parent_dir(path))?;
        Ok(AtomicFile {
            tmp,
            path: path.to_path_buf(),
        })
    }

    /// The temporary file, for writing.
    pub fn file(&mut self) -> &mut File {
        self.tmp.as_file_mut()
    }

    /// Where the temporary file is (for error messages).
    pub fn temp_path(&self) -> &Path {
        self.tmp.path()
    }

    /// Flushes the temporary file to disk and renames it over the target. The file gets the
    /// target's permissions if it existed, else the usual `rw-r--r--` (a temporary file starts
    /// private to its owner).
    pub fn commit(self) -> std::io::Result<()> {
        #[cfg(unix)]
        {
            let permissions = match std::fs::metadata(&self.path) {
                Ok(old) => old.permissions(),
                Err(_) => default_permissions(),
            };
            self.tmp.as_file().set_permissions(permissions)?;
        }
        self.tmp.as_file().sync_all()?;
        self.tmp.persist(&self.path).map_err(|e| e.error)?;
        Ok(())
    }
}

#[cfg(unix)]
fn default_permissions() -> std::fs::Permissions {
    use std::os::unix::fs::PermissionsExt;
    std::fs::Permissions::from_mode(0o644)
}

impl Write for AtomicFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.tmp.write(buf)
    }
    fn flush(&mut self) -> std::io::Result<()> {
        self.tmp.flush()
    }
}

impl Seek for AtomicFile {
    fn seek(&mut self, pos: SeekFrom) -> std::io::Result<u64> {
        self.tmp.seek(pos)
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut f = AtomicFile::create(path)?;
    f.write_all(bytes)?;
    f.commit()
}

/// Removes the temporary files a killed writer left in `dir` (`.<name>.tmp-*`); returns the
/// paths removed. Only call it where no other process is writing into `dir`.
pub fn remove_stale_temp_files(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.contains(".tmp-") && entry.file_type()?.is_file() {
            std::fs::remove_file(entry.path())?;
            removed.push(entry.path());
        }
    }
    removed.sort();
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn commit_replaces_and_drop_leaves_the_old_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("a.txt");
        write_atomic(&path, b"one").unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"one");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            let mode = std::fs::metadata(&path).unwrap().permissions().mode();
            assert_eq!(mode & 0o777, 0o644, "a new file is readable by all");
        }

        let mut f = AtomicFile::create(&path).unwrap();
        f.write_all(b"two").unwrap();
        let tmp = f.temp_path().to_path_buf();
        assert!(
            tmp.file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(".a.txt.tmp-")
        );
        drop(f);
        assert!(!tmp.exists());
        assert_eq!(std::fs::read(&path).unwrap(), b"one");

        // A writer killed before its rename leaves its temporary file; the sweep clears it.
        let stale = dir.path().join(".a.txt.tmp-dead1");
        std::fs::write(&stale, b"partial").unwrap();
        let removed = remove_stale_temp_files(dir.path()).unwrap();
        assert_eq!(removed, vec![stale.clone()]);
        assert!(!stale.exists());
        assert!(path.exists());
    }
}
