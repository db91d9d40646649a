//! `metrics.csv`: one header, one row per iteration, flushed as it is written so a crash or
//! Ctrl-C loses nothing. A resumed run first cuts the file back to its checkpoint's iteration,
//! so the rows a killed run wrote after its last checkpoint are not there twice. The last
//! column, `terrain_collider`, is the run's terrain collider, the same in every row
//! (`docs/learning.md`, "metrics.csv").

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::csv_record::{RecordError, to_record};
use crate::atomic_write::write_atomic;
use crate::mj::TerrainCollider;

/// Name of the last column: the run's terrain collider.
pub const COLLIDER_COLUMN: &str = "terrain_collider";

#[derive(Debug, thiserror::Error)]
pub enum MetricsError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{}: {source}", path.display())]
    Record { path: PathBuf, source: RecordError },
    #[error("{}: a row has columns {found:?}, the header {expected:?}", path.display())]
    Columns {
        path: PathBuf,
        expected: Vec<String>,
        found: Vec<String>,
    },
    /// The rows to keep were written with another terrain collider than the resumed run's.
    #[error(
        "{}: iteration {iteration} was logged with terrain collider `{recorded}`, this run uses `{current}`; \
         resume with env.terrain_collider={recorded} or start a new run folder",
        path.display()
    )]
    Collider {
        path: PathBuf,
        iteration: usize,
        recorded: String,
        current: TerrainCollider,
    },
}

/// What [`MetricsCsv::resume_after`] found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Continued {
    /// The rows up to the checkpoint were kept; `dropped` rows after it were cut.
    Kept { rows: usize, dropped: usize },
    /// No file, or one with another header: started afresh.
    Restarted,
}

pub struct MetricsCsv {
    out: BufWriter<File>,
    columns: Vec<String>,
    collider: TerrainCollider,
    path: PathBuf,
}

/// The header line (without its newline): `columns`, then the collider column.
fn header_of(columns: &[String]) -> String {
    format!("{},{COLLIDER_COLUMN}", columns.join(","))
}

impl MetricsCsv {
    /// A new file holding only the header (replacing any file at `path`); every row will
    /// end with `collider`.
    pub fn create(
        path: &Path,
        columns: Vec<String>,
        collider: TerrainCollider,
    ) -> Result<MetricsCsv, MetricsError> {
        let header = format!("{}\n", header_of(&columns));
        write_atomic(path, header.as_bytes()).map_err(io_error(path))?;
        Self::append_to(path, columns, collider)
    }

    /// Continues the file after `iteration`: keeps the header and the complete rows whose
    /// iteration is at most `iteration` (rewritten atomically), drops the rest. A missing file
    /// or one with another header starts afresh. A kept row logged with another collider than
    /// `collider` is an error ([`MetricsError::Collider`]). A file from before the collider
    /// column was logged with MuJoCo's collider: it gets the column, filled with `mujoco`.
    pub fn resume_after(
        path: &Path,
        columns: Vec<String>,
        collider: TerrainCollider,
        iteration: usize,
    ) -> Result<(MetricsCsv, Continued), MetricsError> {
        let header = header_of(&columns);
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(source) => return Err(io_error(path)(source)),
        };
        let mut lines = text.split_inclusive('\n');
        let first = lines.next().map(|l| l.trim_end_matches(['\n', '\r']));
        // Rows of a file without the collider column get `,mujoco` appended.
        let legacy = if first == Some(header.as_str()) {
            false
        } else if first == Some(columns.join(",").as_str()) {
            true
        } else {
            return Ok((Self::create(path, columns, collider)?, Continued::Restarted));
        };
        let mut kept = format!("{header}\n");
        let (mut rows, mut dropped) = (0, 0);
        for line in lines {
            // A row without its newline was cut off by a kill mid-write.
            let Some(row) = line.strip_suffix('\n') else {
                dropped += 1;
                continue;
            };
            let row_iteration = row
                .split(',')
                .next()
                .and_then(|first| first.parse::<usize>().ok());
            match row_iteration {
                Some(i) if i <= iteration => {
                    let recorded = if legacy {
                        TerrainCollider::Mujoco.name()
                    } else {
                        row.rsplit(',').next().unwrap_or_default()
                    };
                    if recorded != collider.name() {
                        return Err(MetricsError::Collider {
                            path: path.to_path_buf(),
                            iteration: i,
                            recorded: recorded.into(),
                            current: collider,
                        });
                    }
                    kept.push_str(row);
                    if legacy {
                        kept.push(',');
                        kept.push_str(recorded);
                    }
                    kept.push('\n');
                    rows += 1;
                }
                _ => dropped += 1,
            }
        }
        if dropped > 0 || legacy {
            write_atomic(path, kept.as_bytes()).map_err(io_error(path))?;
        }
        Ok((
            Self::append_to(path, columns, collider)?,
            Continued::Kept { rows, dropped },
        ))
    }

    fn append_to(
        path: &Path,
        columns: Vec<String>,
        collider: TerrainCollider,
    ) -> Result<MetricsCsv, MetricsError> {
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(io_error(path))?;
        Ok(MetricsCsv {
            out: BufWriter::new(file),
            columns,
            collider,
            path: path.to_path_buf(),
        })
    }

    /// The columns rows must have (the collider column, which this file adds, not included).
    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Writes one row; its fields must be [`MetricsCsv::columns`].
    pub fn row<R: Serialize>(&mut self, row: &R) -> Result<(), MetricsError> {
        let record = to_record(row).map_err(|source| MetricsError::Record {
            path: self.path.clone(),
            source,
        })?;
        if record.names != self.columns {
            return Err(MetricsError::Columns {
                path: self.path.clone(),
                expected: self.columns.clone(),
                found: record.names,
            });
        }
        writeln!(self.out, "{},{}", record.cells.join(","), self.collider)
            .and_then(|()| self.out.flush())
            .map_err(io_error(&self.path))
    }
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> MetricsError + '_ {
    move |source| MetricsError::Io {
        path: path.to_path_buf(),
        source,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const MUJOCO: TerrainCollider = TerrainCollider::Mujoco;
    const EXACT: TerrainCollider = TerrainCollider::Exact;

    #[derive(Serialize)]
    struct Row {
        iteration: usize,
        x: f64,
    }

    fn columns() -> Vec<String> {
        vec!["iteration".into(), "x".into()]
    }

    #[test]
    fn resume_cuts_rows_after_the_checkpoint_and_a_torn_last_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("metrics.csv");
        // Rows 1..=4 and a fifth cut off mid-write; iteration 1 of the torn line must not
        // pass for a row of iteration 1.
        std::fs::write(
            &path,
            "iteration,x,terrain_collider\n1,0.5,exact\n2,1,exact\n3,1.5,exact\n4,2,exact\n1",
        )
        .unwrap();
        let (mut csv, continued) = MetricsCsv::resume_after(&path, columns(), EXACT, 2).unwrap();
        assert_eq!(
            continued,
            Continued::Kept {
                rows: 2,
                dropped: 3
            }
        );
        csv.row(&Row {
            iteration: 3,
            x: -0.25,
        })
        .unwrap();
        drop(csv);
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "iteration,x,terrain_collider\n1,0.5,exact\n2,1,exact\n3,-0.25,exact\n"
        );
        assert!(
            crate::atomic_write::remove_stale_temp_files(dir.path())
                .unwrap()
                .is_empty()
        );
    }

    #[test]
    fn resume_restarts_a_file_with_another_header_and_rows_must_match_it() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("metrics.csv");
        std::fs::write(&path, "iteration,y\n1,0.5\n").unwrap();
        let (mut csv, continued) = MetricsCsv::resume_after(&path, columns(), MUJOCO, 1).unwrap();
        assert_eq!(continued, Continued::Restarted);
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "iteration,x,terrain_collider\n"
        );
        #[derive(Serialize)]
        struct Other {
            iteration: usize,
        }
        let err = csv.row(&Other { iteration: 1 }).unwrap_err();
        assert!(matches!(err, MetricsError::Columns { .. }), "{err}");
    }

    #[test]
    fn resume_with_another_collider_is_refused_and_leaves_the_file() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("metrics.csv");
        let text = "iteration,x,terrain_collider\n1,0.5,mujoco\n2,1,mujoco\n";
        std::fs::write(&path, text).unwrap();
        let err = MetricsCsv::resume_after(&path, columns(), EXACT, 2)
            .err()
            .unwrap();
        assert!(
            matches!(&err, MetricsError::Collider { iteration: 1, recorded, current: EXACT, .. } if recorded == "mujoco"),
            "{err}"
        );
        let message = err.to_string();
        assert!(message.contains("metrics.csv"), "{message}");
        assert!(
            message.contains("`mujoco`") && message.contains("`exact`"),
            "{message}"
        );
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
        // Only the rows kept count: rows after the checkpoint go whatever they recorded.
        std::fs::write(
            &path,
            "iteration,x,terrain_collider\n1,0.5,exact\n2,1,mujoco\n",
        )
        .unwrap();
        let (_, continued) = MetricsCsv::resume_after(&path, columns(), EXACT, 1).unwrap();
        assert_eq!(
            continued,
            Continued::Kept {
                rows: 1,
                dropped: 1
            }
        );
    }

    #[test]
    fn a_file_without_the_collider_column_was_mujoco() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("metrics.csv");
        std::fs::write(&path, "iteration,x\n1,0.5\n2,1\n").unwrap();
        assert!(matches!(
            MetricsCsv::resume_after(&path, columns(), EXACT, 2),
            Err(MetricsError::Collider { .. })
        ));
        let (mut csv, continued) = MetricsCsv::resume_after(&path, columns(), MUJOCO, 2).unwrap();
        assert_eq!(
            continued,
            Continued::Kept {
                rows: 2,
                dropped: 0
            }
        );
        csv.row(&Row {
            iteration: 3,
            x: 2.0,
        })
        .unwrap();
        drop(csv);
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "iteration,x,terrain_collider\n1,0.5,mujoco\n2,1,mujoco\n3,2,mujoco\n"
        );
    }
}
