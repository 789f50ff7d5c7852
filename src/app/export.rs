//! Plot data as CSV tables: what each plot shows, one row per point, a header line with units.
//!
//! A table holds numbers and, where a plot has several labelled curves, text cells (the curve's
//! label as in the legend, a point's status), so that an exported file holds every curve on the
//! plot with its label, and the scale, velocity and pressure a field belongs to as columns.

use std::path::{Path, PathBuf};

use super::files::{WriteError, write_atomic};

/// One cell of a table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number; NaN is written as an empty cell.
    Num(f64),
    /// Text, quoted by the CSV writer where needed.
    Text(String),
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Cell::Num(v)
    }
}

impl From<usize> for Cell {
    fn from(v: usize) -> Self {
        Cell::Num(v as f64)
    }
}

impl From<&str> for Cell {
    fn from(v: &str) -> Self {
        Cell::Text(v.to_string())
    }
}

impl From<String> for Cell {
    fn from(v: String) -> Self {
        Cell::Text(v)
    }
}

impl From<Option<f64>> for Cell {
    fn from(v: Option<f64>) -> Self {
        Cell::Num(v.unwrap_or(f64::NAN))
    }
}

impl Cell {
    /// The number, if this is one (tests read tables back).
    pub fn num(&self) -> Option<f64> {
        match self {
            Cell::Num(v) => Some(*v),
            Cell::Text(_) => None,
        }
    }

    fn text(&self) -> String {
        match self {
            Cell::Num(v) if v.is_nan() => String::new(),
            Cell::Num(v) => v.to_string(),
            Cell::Text(t) => t.clone(),
        }
    }
}

/// The data behind one plot.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// File stem, e.g. `mu_v`, `psd`.
    pub name: String,
    /// Column headers, each with its unit, e.g. `velocity_m_per_s`.
    pub header: Vec<String>,
    /// Rows of cells, as long as the header.
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    pub fn new(name: &str, header: &[&str]) -> Self {
        Table {
            name: name.to_string(),
            header: header.iter().map(|h| h.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// A row of numbers.
    pub fn push(&mut self, row: Vec<f64>) {
        self.push_cells(row.into_iter().map(Cell::Num).collect());
    }

    /// A row of cells.
    pub fn push_cells(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }

    /// Index of the column named `name`.
    pub fn column(&self, name: &str) -> Option<usize> {
        self.header.iter().position(|h| h == name)
    }

    /// The CSV text: header line, then one line per row (shortest round-trip floats).
    pub fn to_csv(&self) -> String {
        let mut w = csv::Writer::from_writer(Vec::new());
        let _ = w.write_record(&self.header);
        for r in &self.rows {
            let cells: Vec<String> = r.iter().map(Cell::text).collect();
            let _ = w.write_record(&cells);
        }
        let bytes = w.into_inner().unwrap_or_default();
        String::from_utf8(bytes).unwrap_or_default()
    }

    /// Write atomically to `path`.
    pub fn write(&self, path: &Path) -> Result<(), WriteError> {
        write_atomic(path, self.to_csv().as_bytes())
    }
}

/// Write every table into `dir` as `<name>.csv`, and `extra` files beside them, all or nothing:
/// the files are staged in a hidden folder inside `dir` ([`crate::results::Staging`]) and moved
/// into place only once every one is written. Returns the paths written.
pub fn write_all(
    dir: &Path,
    tables: &[Table],
    extra: &[(&str, &[u8])],
) -> Result<Vec<PathBuf>, WriteError> {
    let io = |source| WriteError::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut staging = crate::results::Staging::new(dir).map_err(io)?;
    let mut out = Vec::new();
    for t in tables {
        let name = format!("{}.csv", t.name);
        staging.write(&name, t.to_csv().as_bytes()).map_err(io)?;
        out.push(dir.join(name));
    }
    for (name, bytes) in extra {
        staging.write(name, bytes).map_err(io)?;
        out.push(dir.join(name));
    }
    staging.commit().map_err(io)?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_header_and_rows() {
        let mut t = Table::new("mu_v", &["velocity_m_per_s", "mu_hys"]);
        t.push(vec![1e-3, 0.5]);
        t.push(vec![1e-2, f64::NAN]);
        assert_eq!(t.to_csv(), "velocity_m_per_s,mu_hys\n0.001,0.5\n0.01,\n");
    }

    #[test]
    fn text_cells_are_quoted_where_needed() {
        let mut t = Table::new("c", &["curve", "mu"]);
        t.push_cells(vec!["dry, 20 °C: μ_hys".into(), 0.25.into()]);
        assert_eq!(t.to_csv(), "curve,mu\n\"dry, 20 °C: μ_hys\",0.25\n");
    }
}
