//! Tables of time histories as CSV: the results that `dfc simulate`
//! writes (read back by `dfc plot`), and input tables that drive a run.
//!
//! An input table is interpolated linearly in time; two rows with the same
//! time make a jump (the later row holds from that instant on), so steps
//! and doublets are exact. Before the first row the first row holds, after
//! the last the last.

use std::path::Path;

use crate::cosim::Recording;

/// The header (after `time`) and the data records of a CSV file.
fn read_records(path: &Path) -> Result<(Vec<String>, Vec<crate::csv::Record>), String> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: {e}"))?;
    parse_records(&file, &text)
}

/// The header (after `time`) and the data records of CSV text; `file`
/// names it in errors. More than [`fmi2::limits::MAX_TABLE_ROWS`] rows are
/// refused.
fn parse_records(file: &str, text: &str) -> Result<(Vec<String>, Vec<crate::csv::Record>), String> {
    let mut records = crate::csv::records(text)
        .map_err(|e| format!("{file}, {e}"))?
        .into_iter();
    let header = records
        .next()
        .ok_or_else(|| format!("{file}: empty file"))?;
    let mut cols = header.fields.into_iter();
    if cols.next().as_deref() != Some("time") {
        return Err(format!("{file}: the first column must be 'time'"));
    }
    let columns: Vec<String> = cols.collect();
    let rows: Vec<crate::csv::Record> = records.collect();
    if rows.len() > fmi2::limits::MAX_TABLE_ROWS {
        return Err(format!(
            "{file}: {} rows is more than the limit of {}",
            rows.len(),
            fmi2::limits::MAX_TABLE_ROWS
        ));
    }
    for r in &rows {
        if r.fields.len() != columns.len() + 1 {
            return Err(format!(
                "{file}, line {}: {} values for {} columns",
                r.line,
                r.fields.len(),
                columns.len() + 1
            ));
        }
    }
    Ok((columns, rows))
}

/// Reads a results CSV (RFC 4180, `time,name,...`). A column whose every
/// value is a number is numeric; any other is a String column.
pub fn read_csv(path: &Path) -> Result<Recording, String> {
    let (columns, records) = read_records(path)?;
    let numeric = |k: usize| records.iter().all(|r| r.fields[k].parse::<f64>().is_ok());
    if !numeric(0) {
        let r = records
            .iter()
            .find(|r| r.fields[0].parse::<f64>().is_err())
            .map_or(0, |r| r.line);
        return Err(format!(
            "{}, line {r}: the time is not a number",
            path.display()
        ));
    }
    let text_columns: Vec<usize> = (0..columns.len()).filter(|&k| !numeric(k + 1)).collect();
    let mut rows = Vec::with_capacity(records.len());
    let mut texts = Vec::with_capacity(records.len());
    for r in &records {
        let row: Vec<f64> = (0..r.fields.len())
            .map(|k| r.fields[k].parse::<f64>().unwrap_or(f64::NAN))
            .collect();
        rows.push(row);
        texts.push(
            text_columns
                .iter()
                .map(|&k| r.fields[k + 1].clone())
                .collect(),
        );
    }
    Ok(Recording {
        columns,
        rows,
        text_columns,
        texts,
        warnings: Vec::new(),
    })
}

/// Values of named signals over time, interpolated.
#[derive(Debug, Clone)]
pub struct InputTable {
    /// Signal names (the CSV header after `time`).
    pub names: Vec<String>,
    rows: Vec<Vec<f64>>,
    cursor: usize,
}

impl InputTable {
    /// Reads and checks a table (RFC 4180 CSV): numbers only, times
    /// non-decreasing, each column named once.
    pub fn read(path: &Path) -> Result<InputTable, String> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: {e}"))?;
        InputTable::parse(&file, &text)
    }

    /// [`InputTable::read`] of CSV text; `file` names it in errors.
    pub fn parse(file: &str, text: &str) -> Result<InputTable, String> {
        let (names, records) = parse_records(file, text)?;
        let mut rows = Vec::with_capacity(records.len());
        for r in &records {
            let mut row = Vec::with_capacity(r.fields.len());
            for (k, f) in r.fields.iter().enumerate() {
                let v = f.parse::<f64>().map_err(|_| {
                    let col = if k == 0 { "time" } else { &names[k - 1] };
                    format!(
                        "{file}, line {}, column '{col}': '{f}' is not a number",
                        r.line
                    )
                })?;
                row.push(v);
            }
            rows.push(row);
        }
        InputTable::new(names, rows).map_err(|e| format!("{file}: {e}"))
    }

    /// A table from names and rows (time first).
    pub fn new(names: Vec<String>, rows: Vec<Vec<f64>>) -> Result<InputTable, String> {
        if rows.is_empty() {
            return Err("the input table has no rows".to_string());
        }
        // One pass with a map: a header of 10^5 columns is checked in
        // linear time (a pairwise search took seconds).
        let mut seen: std::collections::HashMap<&str, usize> =
            std::collections::HashMap::with_capacity(names.len());
        for (k, n) in names.iter().enumerate() {
            if let Some(j) = seen.insert(n.as_str(), k) {
                return Err(format!(
                    "the column '{n}' appears twice (columns {} and {}); each signal takes one column",
                    j + 2,
                    k + 2
                ));
            }
        }
        // Values first, so that a NaN time is named as such rather than as
        // time going backwards.
        if let Some((i, r)) = rows
            .iter()
            .enumerate()
            .find(|(_, r)| r.iter().any(|v| !v.is_finite()))
        {
            return Err(format!(
                "data row {} holds a value that is not finite: {r:?}",
                i + 1
            ));
        }
        for (i, w) in rows.windows(2).enumerate() {
            if !matches!(
                w[1][0].partial_cmp(&w[0][0]),
                Some(std::cmp::Ordering::Greater | std::cmp::Ordering::Equal)
            ) {
                return Err(format!(
                    "time goes backwards at data row {} ({} after {})",
                    i + 2,
                    w[1][0],
                    w[0][0]
                ));
            }
        }
        Ok(InputTable {
            names,
            rows,
            cursor: 0,
        })
    }

    /// The values at `t` into `out` (one per name). Fast for increasing
    /// `t` (a cursor walks the rows); any order is correct.
    pub fn at(&mut self, t: f64, out: &mut [f64]) {
        let rows = &self.rows;
        if self.cursor >= rows.len() || rows[self.cursor][0] > t {
            self.cursor = 0;
        }
        // The last row whose time is <= t.
        while self.cursor + 1 < rows.len() && rows[self.cursor + 1][0] <= t {
            self.cursor += 1;
        }
        let a = &rows[self.cursor];
        let next = rows.get(self.cursor + 1).filter(|_| a[0] <= t);
        for (k, o) in out.iter_mut().enumerate().take(self.names.len()) {
            *o = match next {
                Some(b) if b[0] > a[0] => {
                    let s = (t - a[0]) / (b[0] - a[0]);
                    a[k + 1] + s * (b[k + 1] - a[k + 1])
                }
                _ => a[k + 1],
            };
        }
    }
}
