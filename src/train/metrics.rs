//! `metrics.csv`: one header, one row per iteration, flushed as it is written so a crash or
//! Ctrl-C loses nothing. A resumed run first cuts the file back to its checkpoint's iteration,
//! so the rows a killed run wrote after its last checkpoint are not there twice.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use serde::Serialize;

use super::csv_record::{RecordError, to_record};
use crate::atomic_write::write_atomic;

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
    path: PathBuf,
}

impl MetricsCsv {
    /// A new file holding only the header (replacing any file at `path`).
    pub fn create(path: &Path, columns: Vec<String>) -> Result<MetricsCsv, MetricsError> {
        let header = format!("{}\n", columns.join(","));
        write_atomic(path, header.as_bytes()).map_err(io_error(path))?;
        Self::append_to(path, columns)
    }

    /// Continues the file after `iteration`: keeps the header and the complete rows whose
    /// iteration is at most `iteration` (rewritten atomically), drops the rest. A missing file
    /// or one with another header starts afresh.
    pub fn resume_after(
        path: &Path,
        columns: Vec<String>,
        iteration: usize,
    ) -> Result<(MetricsCsv, Continued), MetricsError> {
        let header = columns.join(",");
        let text = match std::fs::read_to_string(path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(source) => return Err(io_error(path)(source)),
        };
        let mut lines = text.split_inclusive('\n');
        if lines.next().map(|l| l.trim_end_matches(['\n', '\r'])) != Some(header.as_str()) {
            return Ok((Self::create(path, columns)?, Continued::Restarted));
        }
        let mut kept = format!("{header}\n");
        let (mut rows, mut dropped) = (0, 0);
        for line in lines {
            // A row without its newline was cut off by a kill mid-write.
            let row_iteration = line
                .strip_suffix('\n')
                .and_then(|row| row.split(',').next())
                .and_then(|first| first.parse::<usize>().ok());
            match row_iteration {
                Some(i) if i <= iteration => {
                    kept.push_str(line);
                    rows += 1;
                }
                _ => dropped += 1,
            }
        }
        if dropped > 0 {
            write_atomic(path, kept.as_bytes()).map_err(io_error(path))?;
        }
        Ok((
            Self::append_to(path, columns)?,
            Continued::Kept { rows, dropped },
        ))
    }

    fn append_to(path: &Path, columns: Vec<String>) -> Result<MetricsCsv, MetricsError> {
        let file = std::fs::OpenOptions::new()
            .append(true)
            .open(path)
            .map_err(io_error(path))?;
        Ok(MetricsCsv {
            out: BufWriter::new(file),
            columns,
            path: path.to_path_buf(),
        })
    }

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
        writeln!(self.out, "{}", record.cells.join(","))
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
        std::fs::write(&path, "iteration,x\n1,0.5\n2,1\n3,1.5\n4,2\n1").unwrap();
        let (mut csv, continued) = MetricsCsv::resume_after(&path, columns(), 2).unwrap();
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
            "iteration,x\n1,0.5\n2,1\n3,-0.25\n"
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
        let (mut csv, continued) = MetricsCsv::resume_after(&path, columns(), 1).unwrap();
        assert_eq!(continued, Continued::Restarted);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), "iteration,x\n");
        #[derive(Serialize)]
        struct Other {
            iteration: usize,
        }
        let err = csv.row(&Other { iteration: 1 }).unwrap_err();
        assert!(matches!(err, MetricsError::Columns { .. }), "{err}");
    }
}
