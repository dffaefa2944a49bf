//! Writing results: CSV tables, PNG figures and the `run.toml` record of each run.
//!
//! The core never imports plotters; figures are drawn here from the same result values the
//! CSV writers read. Every file is written to a temporary name in its directory and renamed
//! into place, so a failed run never leaves a half-written file.

pub mod font;
pub mod plot;
pub mod record;

use std::io;
use std::path::{Path, PathBuf};

/// An output error naming the file.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct OutputError {
    /// The file or directory.
    pub path: PathBuf,
    /// The cause.
    #[source]
    pub source: io::Error,
}

/// Writes `bytes` to `path` atomically (temporary file in the same directory, then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let err = |source| OutputError {
        path: path.to_path_buf(),
        source,
    };
    let tmp = temp_path(path);
    std::fs::write(&tmp, bytes).map_err(err)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        err(e)
    })
}

/// The temporary name used for `path` while it is being written.
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.tmp{}", std::process::id()))
}

/// Creates the output directory (and parents), or explains why it cannot.
pub fn create_dir(dir: &Path) -> Result<(), OutputError> {
    std::fs::create_dir_all(dir).map_err(|source| OutputError {
        path: dir.to_path_buf(),
        source,
    })?;
    // Probe writability now, before any work.
    let probe = dir.join(format!(".yawdyn-probe{}", std::process::id()));
    std::fs::write(&probe, b"").map_err(|source| OutputError {
        path: dir.to_path_buf(),
        source,
    })?;
    let _ = std::fs::remove_file(probe);
    Ok(())
}

/// Formats a float for CSV: the shortest representation that round-trips (deterministic and
/// exact), in plain notation for magnitudes in [1e-4, 1e15) and zero, in scientific notation
/// (`1.25e-7`) otherwise; non-finite values as `NaN`, `inf`, `-inf`.
#[inline]
pub fn num(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || !a.is_finite() || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Builds a CSV file in memory from a header and rows of already formatted fields.
pub fn csv_bytes<I, R>(header: &[&str], rows: I) -> Vec<u8>
where
    I: IntoIterator<Item = R>,
    R: IntoIterator<Item = String>,
{
    let mut w = csv::Writer::from_writer(Vec::new());
    // Writing to a Vec cannot fail.
    let _ = w.write_record(header);
    for r in rows {
        let _ = w.write_record(r);
    }
    w.into_inner().unwrap_or_default()
}
