//! Writing results: the CSV tables of every command, the `run.toml` record, and the file
//! machinery they share. Figures are drawn in [`crate::figures`] (feature `plot`) from the same
//! result values.
//!
//! One policy for every file (documented for users in `docs/outputs.md`):
//! - [`write_atomic`]: every final file is written to a temporary sibling ([`temp_path`]: the
//!   same directory, a name holding the process id), synced, renamed over the target, and the
//!   directory is synced; a failed or interrupted run never leaves a half-written file under a
//!   final name.
//! - [`RowSink`]: tables that grow while a run works (the sweep's) are streamed as whole,
//!   flushed rows into `NAME.partial`, then replaced by the final, ordered file.
//! - [`num`]: one float format for every CSV column: the shortest representation that parses
//!   back to the same `f64`, always with a decimal point or an exponent (`1.0`, `0.25`, `1e-7`),
//!   so CSV readers type the column as float; `NaN`, `inf`, `-inf` for non-finite values.
//! - [`prepare_dir`]: the output directory is created and checked writable before any work.
//! - [`record`]: the `run.toml` every command writes.
//! - [`journal`], [`rundir`], [`shard`]: what makes a long sweep survive: every finished point
//!   journalled exactly (resume, shards, merge), the output directory locked while a run works
//!   in it, the new set of files staged beside a complete earlier one and swapped in as a set.
//!
//! The tables: [`sweep`] (`summary.csv`, `poincare.csv`), [`branch`] (`branch.csv`,
//! `special_points.csv`), [`simulate`] (`timeseries.csv`, `poincare.csv`, `spectrum.csv`),
//! [`abkowitz`] (`spiral.csv`, `folds.csv`, `fit_points.csv`, the trial tracks, `compare.csv`).

pub mod abkowitz;
pub mod basins;
pub mod branch;
pub mod dir;
pub mod ensemble;
pub mod journal;
pub mod lyapunov;
pub mod map;
pub mod record;
pub mod rundir;
pub mod shard;
pub mod simulate;
mod sink;
pub mod sweep;

pub use dir::{Command, default_dir};
pub use sink::RowSink;

use std::fs::{self, File};
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// An output file that could not be read or written, or a table that could not be parsed.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Reading or writing failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        #[source]
        source: io::Error,
    },
    /// The output path exists and is not a directory.
    #[error("output directory {} exists and is not a directory", path.display())]
    NotADirectory {
        /// The path.
        path: PathBuf,
    },
    /// An input table (e.g. a sweep's `summary.csv` read for an overlay) is malformed.
    #[error("{}: {message}", path.display())]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl OutputError {
    /// An I/O error at `path`.
    pub fn io(path: &Path, source: io::Error) -> Self {
        OutputError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
    /// The file or directory concerned.
    pub fn path(&self) -> &Path {
        match self {
            OutputError::Io { path, .. }
            | OutputError::NotADirectory { path }
            | OutputError::Format { path, .. } => path,
        }
    }
}

/// A figure file format (`[output] figures`). The figures themselves are drawn by
/// `crate::figures` (feature `plot`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FigureFormat {
    /// PNG (raster; byte-identical across runs and machines).
    Png,
    /// SVG (vector; real `<text>` elements).
    Svg,
}

impl FigureFormat {
    /// The file extension.
    pub fn extension(self) -> &'static str {
        match self {
            FigureFormat::Png => "png",
            FigureFormat::Svg => "svg",
        }
    }
}

static TMP_COUNTER: AtomicU64 = AtomicU64::new(0);

/// The temporary sibling used while `path` is written: `.STEM.PID-N.tmp.EXT` in the same
/// directory (`N` counts the temporary files of this process). The extension stays last, for
/// writers that pick the format from it (the PNG encoder).
pub fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "out".into(), |n| n.to_string_lossy().into_owned());
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) if !s.is_empty() => (s.to_string(), format!(".{e}")),
        _ => (name.clone(), String::new()),
    };
    let n = TMP_COUNTER.fetch_add(1, Ordering::Relaxed);
    path.with_file_name(format!(".{stem}.{}-{n}.tmp{ext}", std::process::id()))
}

/// The directory holding `path` (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    }
}

/// Syncs a directory so that a rename in it is durable (a no-op where directories cannot be
/// opened, e.g. on Windows).
fn sync_dir(dir: &Path) -> io::Result<()> {
    match File::open(dir) {
        Ok(d) => d.sync_all().or(Ok(())),
        Err(_) => Ok(()),
    }
}

/// Writes `path` atomically with `write`, which fills the temporary file it is given (for
/// writers that insist on opening the file themselves): temporary sibling ([`temp_path`]),
/// fsync, rename over `path`, fsync of the directory. On any error the temporary file is
/// removed and `path` is untouched.
pub fn write_atomic_with<F>(path: &Path, write: F) -> Result<(), OutputError>
where
    F: FnOnce(&Path) -> io::Result<()>,
{
    let tmp = temp_path(path);
    let res = (|| {
        write(&tmp)?;
        File::open(&tmp)?.sync_all()?;
        fs::rename(&tmp, path)?;
        sync_dir(parent_dir(path))
    })();
    if res.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    res.map_err(|e| OutputError::io(path, e))
}

/// Writes `bytes` to `path` atomically (see [`write_atomic_with`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomic_with(path, |tmp| {
        let mut f = File::create(tmp)?;
        f.write_all(bytes)?;
        f.sync_all()
    })
}

/// Creates the output directory (and its parents) and checks that files can be created in it,
/// so that every command can refuse a bad `--out` before any work: a path that is a file, or a
/// directory that cannot be created or written. Returns whether the directory was created now
/// (see [`remove_if_new_and_empty`]).
pub fn prepare_dir(dir: &Path) -> Result<bool, OutputError> {
    if dir.exists() && !dir.is_dir() {
        return Err(OutputError::NotADirectory {
            path: dir.to_path_buf(),
        });
    }
    let created = !dir.exists();
    fs::create_dir_all(dir).map_err(|e| OutputError::io(dir, e))?;
    let probe = temp_path(&dir.join("probe"));
    if let Err(e) = File::create(&probe) {
        if created {
            let _ = fs::remove_dir(dir);
        }
        return Err(OutputError::io(dir, e));
    }
    let _ = fs::remove_file(probe);
    Ok(created)
}

/// Removes `dir` if it is empty: for a directory [`prepare_dir`] created when the run then
/// stopped on bad input found during the work, so that bad input leaves nothing behind.
pub fn remove_if_new_and_empty(dir: &Path) {
    if fs::read_dir(dir).is_ok_and(|mut d| d.next().is_none()) {
        let _ = fs::remove_dir(dir);
    }
}

/// Appends `x` in the CSV float format (see the module docs): shortest round trip, with a
/// decimal point or an exponent; `NaN`, `inf`, `-inf`.
#[inline]
pub fn push_num(out: &mut String, x: f64) {
    let mut b = ryu::Buffer::new();
    out.push_str(b.format(x));
}

/// `x` in the CSV float format (see [`push_num`]).
#[inline]
pub fn num(x: f64) -> String {
    ryu::Buffer::new().format(x).to_string()
}

/// A table of `header` and the rows of `items`, formatted by `row` (which appends an item's
/// whole lines) in parallel chunks (rayon) and joined in the order of `items`: the same bytes
/// as formatting them one after the other, whatever the number of threads. `bytes_per_item`
/// sizes the chunk buffers (an estimate; they grow as needed).
pub fn par_rows<T, F>(header: &str, items: &[T], bytes_per_item: usize, row: F) -> Vec<u8>
where
    T: Sync,
    F: Fn(&mut String, &T) + Sync,
{
    use rayon::prelude::*;
    // A few chunks per thread, so that uneven rows still share out; none smaller than 16 items.
    let chunk = items
        .len()
        .div_ceil(4 * rayon::current_num_threads())
        .max(16);
    let pieces: Vec<String> = items
        .par_chunks(chunk)
        .map(|c| {
            let mut s = String::with_capacity(bytes_per_item.saturating_mul(c.len()));
            for it in c {
                row(&mut s, it);
            }
            s
        })
        .collect();
    let len = header.len() + 1 + pieces.iter().map(String::len).sum::<usize>();
    let mut out = Vec::with_capacity(len);
    out.extend_from_slice(header.as_bytes());
    out.push(b'\n');
    for p in &pieces {
        out.extend_from_slice(p.as_bytes());
    }
    out
}

/// A CSV field, quoted when it holds a comma, a quote or a line break.
pub fn csv_field(s: &str) -> std::borrow::Cow<'_, str> {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\"")).into()
    } else {
        s.into()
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

/// The `--json` summary of a finished run: one JSON object with `command`, `config` (the
/// path as given), `out` (the output folder, `null` when the command writes none), `files`
/// (the regular files in it, sorted by name), `wall_s` and `record` (the folder's `run.toml`
/// as JSON, without its `[config]` table of file texts; `null` when there is none).
pub fn json_summary(
    command: &str,
    config: Option<&Path>,
    out: Option<&Path>,
    wall_s: f64,
) -> Result<serde_json::Value, OutputError> {
    let mut files = Vec::new();
    let mut record = serde_json::Value::Null;
    if let Some(dir) = out {
        for e in std::fs::read_dir(dir).map_err(|e| OutputError::io(dir, e))? {
            let e = e.map_err(|e| OutputError::io(dir, e))?;
            if e.file_type()
                .map_err(|err| OutputError::io(&e.path(), err))?
                .is_file()
            {
                files.push(e.file_name().to_string_lossy().into_owned());
            }
        }
        files.sort();
        let rt = dir.join("run.toml");
        if rt.is_file() {
            let text = std::fs::read_to_string(&rt).map_err(|e| OutputError::io(&rt, e))?;
            if let Ok(mut t) = text.parse::<toml::Table>() {
                t.remove("config");
                record = serde_json::to_value(t).unwrap_or(serde_json::Value::Null);
            }
        }
    }
    Ok(serde_json::json!({
        "command": command,
        "config": config.map(|p| p.display().to_string()),
        "out": out.map(|p| p.display().to_string()),
        "files": files,
        "wall_s": wall_s,
        "record": record,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_round_trip_and_always_read_as_floats() {
        let cases = [
            (1.0, "1.0"),
            (0.2, "0.2"),
            (-1234.5, "-1234.5"),
            (1e-7, "1e-7"),
            (1e16, "1e16"),
            (0.0, "0.0"),
            (-0.0, "-0.0"),
            (f64::NAN, "NaN"),
            (f64::INFINITY, "inf"),
            (f64::NEG_INFINITY, "-inf"),
        ];
        for (x, s) in cases {
            assert_eq!(num(x), s);
        }
        let mut state = 0x9e3779b97f4a7c15u64;
        for _ in 0..20000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let x = f64::from_bits(state);
            if !x.is_finite() {
                continue;
            }
            let s = num(x);
            assert_eq!(s.parse::<f64>().unwrap().to_bits(), x.to_bits(), "{s}");
            assert!(s.contains(['.', 'e']), "{s} has neither '.' nor 'e'");
        }
    }

    #[test]
    fn fields_have_one_spelling() {
        assert_eq!(csv_field("plain"), "plain");
        assert_eq!(csv_field("a, b"), "\"a, b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
    }

    #[test]
    fn temp_names_keep_the_extension_and_name_the_process() {
        let pid = std::process::id().to_string();
        let t = temp_path(Path::new("out/bifurcation.png"));
        let name = t.file_name().unwrap().to_string_lossy().into_owned();
        assert_eq!(t.parent(), Some(Path::new("out")));
        assert!(
            name.starts_with(".bifurcation.") && name.ends_with(".tmp.png"),
            "{name}"
        );
        assert!(name.contains(&pid), "{name}");
        let u = temp_path(Path::new("out/x"));
        assert!(u.to_string_lossy().ends_with(".tmp"), "{}", u.display());
        assert_ne!(temp_path(Path::new("a.csv")), temp_path(Path::new("a.csv")));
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
        // A failing writer leaves neither the target nor a temporary file.
        let q = dir.path().join("b.csv");
        let e = write_atomic_with(&q, |tmp| {
            fs::write(tmp, b"half")?;
            Err(io::Error::other("disk full"))
        })
        .unwrap_err();
        assert!(e.to_string().contains("disk full"), "{e}");
        assert!(!q.exists());
        assert_eq!(fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn output_dirs_are_created_and_checked() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("a").join("b");
        assert!(prepare_dir(&sub).unwrap());
        assert!(sub.is_dir());
        assert!(!prepare_dir(&sub).unwrap(), "exists already");
        remove_if_new_and_empty(&sub);
        assert!(!sub.exists());
        prepare_dir(&sub).unwrap();
        assert_eq!(
            fs::read_dir(&sub).unwrap().count(),
            0,
            "the probe is removed"
        );
        let file = dir.path().join("f");
        fs::write(&file, b"").unwrap();
        let e = prepare_dir(&file).unwrap_err();
        assert!(matches!(e, OutputError::NotADirectory { .. }), "{e}");
        assert!(prepare_dir(&file.join("below")).is_err());
    }
}
