//! Tables of time histories as CSV: the results that `dfc simulate`
//! writes (read back by `dfc plot`), and input tables that drive a run.
//!
//! An input table is interpolated linearly in time; two rows with the same
//! time make a jump (the later row holds from that instant on), so steps
//! and doublets are exact. Before the first row the first row holds, after
//! the last the last.

use std::path::Path;

use crate::cosim::Recording;

/// Reads a results CSV (`time,name,...`, numbers).
pub fn read_csv(path: &Path) -> Result<Recording, String> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| format!("{file}: {e}"))?;
    let mut lines = text.lines();
    let header = lines.next().ok_or_else(|| format!("{file}: empty file"))?;
    let mut cols = header.split(',').map(|c| c.trim().to_string());
    if cols.next().as_deref() != Some("time") {
        return Err(format!("{file}: the first column must be 'time'"));
    }
    let columns: Vec<String> = cols.collect();
    let mut rows = Vec::new();
    for (i, line) in lines.enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        let row: Vec<f64> = line
            .split(',')
            .map(|v| v.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|e| format!("{file}, line {}: {e}", i + 2))?;
        if row.len() != columns.len() + 1 {
            return Err(format!(
                "{file}, line {}: {} values for {} columns",
                i + 2,
                row.len(),
                columns.len() + 1
            ));
        }
        rows.push(row);
    }
    Ok(Recording {
        columns,
        rows,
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
    /// Reads and checks a table: numbers only, times non-decreasing.
    pub fn read(path: &Path) -> Result<InputTable, String> {
        let rec = read_csv(path)?;
        InputTable::new(rec.columns, rec.rows).map_err(|e| format!("{}: {e}", path.display()))
    }

    /// A table from names and rows (time first).
    pub fn new(names: Vec<String>, rows: Vec<Vec<f64>>) -> Result<InputTable, String> {
        if rows.is_empty() {
            return Err("the input table has no rows".to_string());
        }
        for (i, w) in rows.windows(2).enumerate() {
            // Catches NaN times too (no ordering at all).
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
