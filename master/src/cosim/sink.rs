//! Where a run's rows go: the `Sink` trait, an in-memory `Recording`, a
//! streamed CSV file and a sink that keeps nothing.

use super::*;

/// Where a run's rows go.
pub trait Sink {
    /// The column names (without `time`), once before any row, and the
    /// positions in `columns` of the String columns.
    fn header(&mut self, columns: &[String], text_columns: &[usize]) -> std::io::Result<()>;
    /// One row: time, then one value per column (NaN for a String
    /// column), and the String columns' values in `text_columns` order.
    fn row(&mut self, row: &[f64], texts: &[String]) -> std::io::Result<()>;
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
    /// Rows: time then one value per column (NaN for a String column).
    pub rows: Vec<Vec<f64>>,
    /// The positions in `columns` of String columns.
    pub text_columns: Vec<usize>,
    /// Per row, the String columns' values in `text_columns` order (empty
    /// rows when there is no String column).
    pub texts: Vec<Vec<String>>,
    /// Warnings the FMUs gave during the run.
    pub warnings: Vec<String>,
}

impl Recording {
    /// The recording as CSV text (RFC 4180), header
    /// `time,component.variable,...`.
    pub fn to_csv(&self) -> String {
        let mut out = csv_header(&self.columns);
        for (k, r) in self.rows.iter().enumerate() {
            let texts = self.texts.get(k).map_or(&[][..], Vec::as_slice);
            out.push_str(&csv_row(r, &self.text_columns, texts));
        }
        out
    }

    /// The numeric column of `name`, if recorded (a String column is not
    /// one: [`Recording::text_column`]).
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.columns.iter().position(|c| c == name)?;
        if self.text_columns.contains(&k) {
            return None;
        }
        Some(self.rows.iter().map(|r| r[k + 1]).collect())
    }

    /// The String column of `name`, if recorded.
    pub fn text_column(&self, name: &str) -> Option<Vec<String>> {
        let k = self.columns.iter().position(|c| c == name)?;
        let j = self.text_columns.iter().position(|&t| t == k)?;
        Some(self.texts.iter().map(|r| r[j].clone()).collect())
    }
}

pub(super) fn csv_header(columns: &[String]) -> String {
    let mut out = String::new();
    crate::csv::write_record(
        &mut out,
        std::iter::once("time").chain(columns.iter().map(String::as_str)),
    );
    out
}

/// One CSV line; `{:?}` prints the shortest text that reads back to the
/// same f64. Column `text_columns[j]` holds `texts[j]`.
pub(super) fn csv_row(r: &[f64], text_columns: &[usize], texts: &[String]) -> String {
    let mut s = String::new();
    write_csv_row(&mut s, r, text_columns, texts);
    s
}

/// Appends one CSV line to `out`: each number as the shortest text that
/// reads back to the same f64 ([`crate::csv::push_number`]), a String
/// column's text quoted as RFC 4180 asks. Nothing is allocated once `out`
/// has grown to a row's length: the sink keeps one buffer for the whole
/// run.
pub(super) fn write_csv_row(out: &mut String, r: &[f64], text_columns: &[usize], texts: &[String]) {
    let mut numbers = zmij::Buffer::new();
    let mut next_text = text_columns.iter().zip(texts).peekable();
    for (k, v) in r.iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        match next_text.peek() {
            Some(&(&c, t)) if c + 1 == k => {
                out.push_str(&crate::csv::field(t));
                next_text.next();
            }
            _ => crate::csv::push_number(out, &mut numbers, *v),
        }
    }
    out.push('\n');
}

impl Sink for Recording {
    fn header(&mut self, columns: &[String], text_columns: &[usize]) -> std::io::Result<()> {
        self.columns = columns.to_vec();
        self.text_columns = text_columns.to_vec();
        Ok(())
    }
    fn row(&mut self, row: &[f64], texts: &[String]) -> std::io::Result<()> {
        self.rows.push(row.to_vec());
        self.texts.push(texts.to_vec());
        Ok(())
    }
    fn warning(&mut self, message: &str) {
        self.warnings.push(message.to_string());
    }
}

/// Rows streamed to a CSV file as they come (buffered; flushed on finish
/// and on drop). The file is created with the header, when the run has
/// passed every check and initialised: a refused run leaves no file.
pub struct CsvSink {
    path: std::path::PathBuf,
    out: Option<std::io::BufWriter<std::fs::File>>,
    text_columns: Vec<usize>,
    /// The line being written, reused row after row.
    line: String,
}

impl CsvSink {
    /// A sink that will create (truncate) `path` when the header comes.
    pub fn create(path: &Path) -> Result<CsvSink, SystemError> {
        Ok(CsvSink {
            path: path.to_path_buf(),
            out: None,
            text_columns: Vec::new(),
            line: String::new(),
        })
    }

    /// Whether the file has been created (the run reached its header).
    pub fn written(&self) -> bool {
        self.out.is_some()
    }

    fn out(&mut self) -> std::io::Result<&mut std::io::BufWriter<std::fs::File>> {
        match &mut self.out {
            Some(o) => Ok(o),
            None => Err(std::io::Error::other("the header must come first")),
        }
    }
}

impl Sink for CsvSink {
    fn header(&mut self, columns: &[String], text_columns: &[usize]) -> std::io::Result<()> {
        use std::io::Write;
        let f = std::fs::File::create(&self.path)
            .map_err(|e| std::io::Error::new(e.kind(), format!("{}: {e}", self.path.display())))?;
        self.text_columns = text_columns.to_vec();
        // A large buffer: one write call per 64 KiB of rows.
        let out = self
            .out
            .insert(std::io::BufWriter::with_capacity(1 << 16, f));
        out.write_all(csv_header(columns).as_bytes())
    }
    fn row(&mut self, row: &[f64], texts: &[String]) -> std::io::Result<()> {
        use std::io::Write;
        let mut line = std::mem::take(&mut self.line);
        line.clear();
        write_csv_row(&mut line, row, &self.text_columns, texts);
        let written = self.out().and_then(|o| o.write_all(line.as_bytes()));
        self.line = line;
        written
    }
    fn finish(&mut self) -> std::io::Result<()> {
        use std::io::Write;
        match &mut self.out {
            Some(o) => o.flush(),
            None => Ok(()),
        }
    }
}

/// A sink that keeps nothing but counts rows (for benchmarks).
#[derive(Debug, Default)]
pub struct NullSink {
    /// Rows seen.
    pub rows: u64,
}

impl Sink for NullSink {
    fn header(&mut self, _columns: &[String], _texts: &[usize]) -> std::io::Result<()> {
        Ok(())
    }
    fn row(&mut self, _row: &[f64], _texts: &[String]) -> std::io::Result<()> {
        self.rows += 1;
        Ok(())
    }
}
