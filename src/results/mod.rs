//! Result files, written so that no partial file ever looks complete: everything goes into a
//! hidden staging folder inside the output folder and is moved into place only when the whole
//! set is written, the summary last. A killed run leaves only the hidden `.rfx-partial-*` folder.

pub mod diagnostics;

pub use diagnostics::{Diagnostics, Status, WholeBand};

use std::io::Write;
use std::path::{Path, PathBuf};

/// A set of result files being written into `dir`.
pub struct Staging {
    dir: PathBuf,
    tmp: tempfile::TempDir,
    names: Vec<String>,
}

impl Staging {
    /// Create `dir` (and parents) and a staging folder inside it.
    pub fn new(dir: &Path) -> std::io::Result<Staging> {
        std::fs::create_dir_all(dir)?;
        let tmp = tempfile::Builder::new()
            .prefix(".rfx-partial-")
            .tempdir_in(dir)?;
        Ok(Staging {
            dir: dir.to_path_buf(),
            tmp,
            names: Vec::new(),
        })
    }

    /// Stage one file.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> std::io::Result<()> {
        let mut f = std::fs::File::create(self.tmp.path().join(name))?;
        f.write_all(bytes)?;
        f.sync_all()?;
        self.names.push(name.to_string());
        Ok(())
    }

    /// Move every staged file into place, in the order written (write the summary last).
    pub fn commit(self) -> std::io::Result<()> {
        for n in &self.names {
            std::fs::rename(self.tmp.path().join(n), self.dir.join(n))?;
        }
        Ok(())
    }
}

/// Write one file atomically: a temporary file in the same folder, renamed over the target.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut f = tempfile::NamedTempFile::new_in(dir)?;
    f.write_all(bytes)?;
    f.as_file().sync_all()?;
    f.persist(path).map_err(|e| e.error)?;
    Ok(())
}

/// CSV text from a header and rows of numbers (empty cells for `None`).
pub fn csv_text(header: &[&str], rows: impl IntoIterator<Item = Vec<Option<f64>>>) -> String {
    csv_cells(
        header,
        rows.into_iter()
            .map(|r| r.iter().map(|c| number_cell(*c)).collect()),
    )
}

/// One CSV cell of a number: `{:e}`, empty for `None`.
pub fn number_cell(v: Option<f64>) -> String {
    v.map(|v| format!("{v:e}")).unwrap_or_default()
}

/// CSV text from a header and rows of cells (quoted where a cell needs it).
pub fn csv_cells(header: &[&str], rows: impl IntoIterator<Item = Vec<String>>) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing into a Vec cannot fail.
    let _ = w.write_record(header);
    for r in rows {
        let _ = w.write_record(&r);
    }
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}
