use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::Path;

/// `metrics.csv`: one header, one row per iteration, flushed as it is written so a crash or
/// Ctrl-C loses nothing. Resuming appends to the existing file when its header matches.
pub struct MetricsCsv {
    out: BufWriter<File>,
    columns: Vec<String>,
}

impl MetricsCsv {
    pub fn open(path: &Path, columns: Vec<String>, append: bool) -> std::io::Result<MetricsCsv> {
        let header = columns.join(",");
        let keep = append
            && std::fs::read_to_string(path)
                .map(|t| t.lines().next() == Some(header.as_str()))
                .unwrap_or(false);
        let file = if keep {
            std::fs::OpenOptions::new().append(true).open(path)?
        } else {
            File::create(path)?
        };
        let mut out = BufWriter::new(file);
        if !keep {
            writeln!(out, "{header}")?;
            out.flush()?;
        }
        Ok(MetricsCsv { out, columns })
    }

    pub fn columns(&self) -> &[String] {
        &self.columns
    }

    /// Writes one row; `values` follow [`MetricsCsv::columns`].
    pub fn row(&mut self, values: &[f64]) -> std::io::Result<()> {
        assert_eq!(values.len(), self.columns.len(), "metrics row width");
        let line: Vec<String> = values.iter().map(|v| format!("{v}")).collect();
        writeln!(self.out, "{}", line.join(","))?;
        self.out.flush()
    }
}
