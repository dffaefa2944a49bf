//! The sweep's tables: `summary.csv` (one row per point) and `poincare.csv` (one row per
//! Poincaré point).
//!
//! The CSV files are a contract:
//! - `summary.csv`: `param,direction,period,amplitude,mean,max_abs_ydot,rhs_evals,status,reason`;
//! - `poincare.csv`: `param,direction,y,ydot`.
//!
//! `param` is the swept parameter's value (its name and unit are in `run.toml`; Eq 17's
//! parameters and `y`, `ẏ` are nondimensional); `direction` is `independent`, `forward` or
//! `backward`; `period` is `p` for a period-`p` point, `0` for "not periodic" and empty for a
//! failed point; `amplitude` is `(max y − min y)/2` and `mean` the time average of `y` over the
//! recorded window and `max_abs_ydot` the largest `|ẏ|` there (`NaN` for a failed point);
//! `rhs_evals` counts right-hand-side evaluations;
//! `status` is `ok`, `diverged` or `failed`, with the reason in `reason` (empty when ok).
//! Floats are written as `{:.12e}` (13 significant digits), so equal results give equal bytes.
//!
//! While a sweep runs, [`PartialWriter`] appends every finished point to
//! `summary.csv.partial` and `poincare.csv.partial` and flushes them, so an interrupted run
//! leaves every completed point on disk (in completion order). [`PartialWriter::finish`] then
//! writes the complete, ordered files atomically (a temporary file renamed into place) and
//! removes the partial files.

use super::run::{SweepPoint, SweepResult};
use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Header of `summary.csv`.
pub const SUMMARY_HEADER: &str =
    "param,direction,period,amplitude,mean,max_abs_ydot,rhs_evals,status,reason";
/// Header of `poincare.csv`.
pub const POINCARE_HEADER: &str = "param,direction,y,ydot";
/// File name of the summary table.
pub const SUMMARY_FILE: &str = "summary.csv";
/// File name of the Poincaré table.
pub const POINCARE_FILE: &str = "poincare.csv";
/// Suffix of the files written while the sweep runs.
pub const PARTIAL_SUFFIX: &str = ".partial";

/// A file that could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {}: {source}", path.display())]
pub struct OutputError {
    /// The file.
    pub path: PathBuf,
    /// The cause.
    #[source]
    pub source: io::Error,
}

impl OutputError {
    fn at(path: &Path) -> impl FnOnce(io::Error) -> Self + '_ {
        move |source| OutputError {
            path: path.to_path_buf(),
            source,
        }
    }
}

/// A float in the tables' fixed format.
pub fn fmt_float(x: f64) -> String {
    format!("{x:.12e}")
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Appends the `summary.csv` row of `p` (with its line break).
pub fn summary_row(out: &mut String, p: &SweepPoint) {
    use std::fmt::Write as _;
    let r = &p.result;
    let (period, amp, mean, ydot, reason) = match &r.outcome {
        Ok(resp) => (
            resp.periodicity.period().unwrap_or(0).to_string(),
            resp.amplitude,
            resp.mean,
            resp.max_abs_ydot,
            String::new(),
        ),
        Err(e) => (String::new(), f64::NAN, f64::NAN, f64::NAN, e.to_string()),
    };
    let _ = writeln!(
        out,
        "{},{},{},{},{},{},{},{},{}",
        fmt_float(p.param),
        p.direction.name(),
        period,
        fmt_float(amp),
        fmt_float(mean),
        fmt_float(ydot),
        r.stats.rhs_evals,
        r.status(),
        csv_field(&reason)
    );
}

/// Appends the `poincare.csv` rows of `p` (none for a failed point).
pub fn poincare_rows(out: &mut String, p: &SweepPoint) {
    if let Ok(resp) = &p.result.outcome {
        let param = fmt_float(p.param);
        let dir = p.direction.name();
        for q in &resp.poincare {
            out.push_str(&param);
            out.push(',');
            out.push_str(dir);
            out.push(',');
            out.push_str(&fmt_float(q[0]));
            out.push(',');
            out.push_str(&fmt_float(q[1]));
            out.push('\n');
        }
    }
}

/// The whole `summary.csv` of a sweep.
pub fn summary_csv(result: &SweepResult) -> String {
    let mut s = String::with_capacity(128 * (result.points.len() + 1));
    s.push_str(SUMMARY_HEADER);
    s.push('\n');
    for p in &result.points {
        summary_row(&mut s, p);
    }
    s
}

/// The whole `poincare.csv` of a sweep.
pub fn poincare_csv(result: &SweepResult) -> String {
    let n: usize = result
        .points
        .iter()
        .map(|p| p.result.outcome.as_ref().map_or(0, |r| r.poincare.len()))
        .sum();
    let mut s = String::with_capacity(64 * (n + 1));
    s.push_str(POINCARE_HEADER);
    s.push('\n');
    for p in &result.points {
        poincare_rows(&mut s, p);
    }
    s
}

/// Writes `bytes` to `path` atomically: into a temporary file in the same directory, synced,
/// then renamed over `path`.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    let tmp = temp_path(path);
    let res = (|| {
        let mut f = File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    if res.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    res.map_err(OutputError::at(path))
}

/// `dir/.name.tmp` for `dir/name` (the extension is kept last, e.g. `.bifurcation.tmp.png`,
/// for writers that pick the format from it).
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(String::new, |n| n.to_string_lossy().into_owned());
    let tmp = match name.rsplit_once('.') {
        Some((stem, ext)) => format!(".{stem}.tmp.{ext}"),
        None => format!(".{name}.tmp"),
    };
    path.with_file_name(tmp)
}

struct PartialFiles {
    summary: BufWriter<File>,
    poincare: BufWriter<File>,
    error: Option<OutputError>,
    buf: String,
}

/// Appends finished points to the `.partial` files; see the module docs. Safe to call from
/// the sweep's worker threads.
pub struct PartialWriter {
    dir: PathBuf,
    files: Mutex<PartialFiles>,
}

impl PartialWriter {
    /// Creates (truncates) `summary.csv.partial` and `poincare.csv.partial` in `dir` with their
    /// headers.
    pub fn create(dir: &Path) -> Result<Self, OutputError> {
        let open = |name: &str, header: &str| -> Result<BufWriter<File>, OutputError> {
            let path = dir.join(format!("{name}{PARTIAL_SUFFIX}"));
            let mut w = BufWriter::new(File::create(&path).map_err(OutputError::at(&path))?);
            writeln!(w, "{header}")
                .and_then(|_| w.flush())
                .map_err(OutputError::at(&path))?;
            Ok(w)
        };
        Ok(Self {
            dir: dir.to_path_buf(),
            files: Mutex::new(PartialFiles {
                summary: open(SUMMARY_FILE, SUMMARY_HEADER)?,
                poincare: open(POINCARE_FILE, POINCARE_HEADER)?,
                error: None,
                buf: String::new(),
            }),
        })
    }

    /// Appends the rows of `p` and flushes both files. The first error is kept (and reported by
    /// [`PartialWriter::finish`]); later points are then not written.
    pub fn record(&self, p: &SweepPoint) {
        let mut guard = self.files.lock().unwrap_or_else(|e| e.into_inner());
        let f = &mut *guard;
        if f.error.is_some() {
            return;
        }
        f.buf.clear();
        poincare_rows(&mut f.buf, p);
        let r = f
            .poincare
            .write_all(f.buf.as_bytes())
            .and_then(|_| f.poincare.flush());
        if let Err(e) = r {
            f.error = Some(OutputError::at(
                &self.dir.join(format!("{POINCARE_FILE}{PARTIAL_SUFFIX}")),
            )(e));
            return;
        }
        f.buf.clear();
        summary_row(&mut f.buf, p);
        let r = f
            .summary
            .write_all(f.buf.as_bytes())
            .and_then(|_| f.summary.flush());
        if let Err(e) = r {
            f.error = Some(OutputError::at(
                &self.dir.join(format!("{SUMMARY_FILE}{PARTIAL_SUFFIX}")),
            )(e));
        }
    }

    /// Writes the final `summary.csv` and `poincare.csv` of `result` atomically and removes the
    /// partial files. Fails with the first error of [`PartialWriter::record`], if any.
    pub fn finish(self, result: &SweepResult) -> Result<(), OutputError> {
        let files = self.files.into_inner().unwrap_or_else(|e| e.into_inner());
        if let Some(e) = files.error {
            return Err(e);
        }
        drop(files);
        write_final(&self.dir, result)?;
        for name in [SUMMARY_FILE, POINCARE_FILE] {
            let _ = fs::remove_file(self.dir.join(format!("{name}{PARTIAL_SUFFIX}")));
        }
        Ok(())
    }
}

/// Writes `summary.csv` and `poincare.csv` of `result` into `dir`, each atomically.
pub fn write_final(dir: &Path, result: &SweepResult) -> Result<(), OutputError> {
    write_atomic(&dir.join(POINCARE_FILE), poincare_csv(result).as_bytes())?;
    write_atomic(&dir.join(SUMMARY_FILE), summary_csv(result).as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fields_and_floats_have_one_spelling() {
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(fmt_float(0.2), "2.000000000000e-1");
        assert_eq!(fmt_float(-1234.5), "-1.234500000000e3");
        assert_eq!(fmt_float(f64::NAN), "NaN");
        assert_eq!(
            temp_path(Path::new("out/bifurcation.png")),
            Path::new("out/.bifurcation.tmp.png")
        );
        assert_eq!(temp_path(Path::new("out/x")), Path::new("out/.x.tmp"));
    }

    #[test]
    fn atomic_write_replaces_the_file_and_reports_the_path() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.csv");
        write_atomic(&p, b"one\n").unwrap();
        write_atomic(&p, b"two\n").unwrap();
        assert_eq!(fs::read_to_string(&p).unwrap(), "two\n");
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
        let bad = dir.path().join("no").join("a.csv");
        let e = write_atomic(&bad, b"x").unwrap_err();
        assert!(e.to_string().contains("a.csv"), "{e}");
        assert!(PartialWriter::create(&dir.path().join("no")).is_err());
    }
}
