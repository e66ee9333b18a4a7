//! Where a run's rows go: the `Sink` trait, an in-memory `Recording`, a
//! streamed CSV file and a sink that keeps nothing.

use super::*;

/// Where a run's rows go.
pub trait Sink {
    /// The column names (without `time`), once before any row.
    fn header(&mut self, columns: &[String]) -> std::io::Result<()>;
    /// One row: time, then one value per column.
    fn row(&mut self, row: &[f64]) -> std::io::Result<()>;
    /// After the last row, or after a failure.
    fn finish(&mut self) -> std::io::Result<()> {
        Ok(())
    }
    /// Fraction of the run done (called every 1024 steps).
    fn progress(&mut self, _done: f64) {}
    /// A warning from an FMU; the run goes on.
    fn warning(&mut self, _message: &str) {}
}

/// A record of selected variables at every output point.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// Column names (`component.variable`).
    pub columns: Vec<String>,
    /// Rows: time then one value per column.
    pub rows: Vec<Vec<f64>>,
    /// Warnings the FMUs gave during the run.
    pub warnings: Vec<String>,
}

impl Recording {
    /// The recording as CSV text, header `time,component.variable,...`.
    pub fn to_csv(&self) -> String {
        let mut out = csv_header(&self.columns);
        for r in &self.rows {
            out.push_str(&csv_row(r));
        }
        out
    }

    /// The column of `name`, if recorded.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)? + 1;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
}

pub(super) fn csv_header(columns: &[String]) -> String {
    let mut out = String::from("time");
    for c in columns {
        out.push(',');
        out.push_str(c);
    }
    out.push('\n');
    out
}

/// One CSV line; `{:?}` prints the shortest text that reads back to the
/// same f64.
pub(super) fn csv_row(r: &[f64]) -> String {
    let cells: Vec<String> = r.iter().map(|v| format!("{v:?}")).collect();
    let mut s = cells.join(",");
    s.push('\n');
    s
}

impl Sink for Recording {
    fn header(&mut self, columns: &[String]) -> std::io::Result<()> {
        self.columns = columns.to_vec();
        Ok(())
    }
    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        self.rows.push(row.to_vec());
        Ok(())
    }
    fn warning(&mut self, message: &str) {
        self.warnings.push(message.to_string());
    }
}

/// Rows streamed to a CSV file as they come (buffered; flushed on finish
/// and on drop).
pub struct CsvSink {
    out: std::io::BufWriter<std::fs::File>,
}

impl CsvSink {
    /// Creates (truncates) `path`.
    pub fn create(path: &Path) -> Result<CsvSink, SystemError> {
        let f = std::fs::File::create(path)
            .map_err(|e| SystemError::Output(format!("{}: {e}", path.display())))?;
        Ok(CsvSink {
            out: std::io::BufWriter::new(f),
        })
    }
}

impl Sink for CsvSink {
    fn header(&mut self, columns: &[String]) -> std::io::Result<()> {
        use std::io::Write;
        self.out.write_all(csv_header(columns).as_bytes())
    }
    fn row(&mut self, row: &[f64]) -> std::io::Result<()> {
        use std::io::Write;
        self.out.write_all(csv_row(row).as_bytes())
    }
    fn finish(&mut self) -> std::io::Result<()> {
        use std::io::Write;
        self.out.flush()
    }
}

/// A sink that keeps nothing but counts rows (for benchmarks).
#[derive(Debug, Default)]
pub struct NullSink {
    /// Rows seen.
    pub rows: u64,
}

impl Sink for NullSink {
    fn header(&mut self, _columns: &[String]) -> std::io::Result<()> {
        Ok(())
    }
    fn row(&mut self, _row: &[f64]) -> std::io::Result<()> {
        self.rows += 1;
        Ok(())
    }
}
