//! The tables of a frequency-response run, and the reader of a sweep's `summary.csv` for
//! overlays.
//!
//! `branch.csv` (one row per branch point, all forcing levels of a run in one file):
//! ```text
//! forcing, point, omega, amplitude, mean, a1, b1, ..., aH, bH, stable, n_unstable,
//! <s>1_re, <s>1_im, <s>2_re, <s>2_im, highest_harmonic, time_residual, newton_iters, branch
//! ```
//! with `<s>` = `eig` (slow-flow eigenvalues, method `single`) or `mu` (Floquet multipliers),
//! `stable` = `true` / `false` / empty (not computed), `mean` = A0 and `amplitude` =
//! `(max y − min y)/2`. `special_points.csv`: `forcing, kind, omega, amplitude, mean, converged,
//! <s>1_re, <s>1_im, <s>2_re, <s>2_im, omega_error, branch` (`omega_error`: the achieved accuracy
//! in Ω; `branch`: the branch id of `branch.csv`). All quantities are nondimensional (Eq 17). Floats are
//! written by [`crate::output::num`] (shortest round-trip form; NaN as `NaN`); files are written
//! to a temporary name and renamed.

use super::Response;
use crate::continuation::{Stability, StabilityKind};
use std::path::{Path, PathBuf};

/// An I/O or format error, with the file it concerns.
#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    /// Reading or writing failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A CSV could not be parsed.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Drawing failed.
    #[error("{path}: drawing failed: {message}")]
    Plot {
        /// The file.
        path: PathBuf,
        /// The plotters error.
        message: String,
    },
}

use crate::output::num;

fn prefix(responses: &[Response]) -> &'static str {
    match responses.iter().find_map(|r| r.stability_kind()) {
        Some(StabilityKind::Multipliers) => "mu",
        Some(StabilityKind::Eigenvalues) => "eig",
        None => match responses.first().map(|r| r.method) {
            Some(super::Method::Single) => "eig",
            _ => "mu",
        },
    }
}

fn stability_cells(s: Option<&Stability>, out: &mut Vec<String>) {
    for i in 0..2 {
        match s.and_then(|s| s.values.get(i)) {
            Some(v) => {
                out.push(num(v.re));
                out.push(num(v.im));
            }
            None => {
                out.push(String::new());
                out.push(String::new());
            }
        }
    }
}

/// Writes `contents` to `path` through a temporary file in the same directory.
pub fn write_atomic(path: &Path, contents: &[u8]) -> Result<(), OutputError> {
    crate::output::write_atomic(path, contents).map_err(|e| OutputError::Io {
        path: e.path,
        source: e.source,
    })
}

/// `dir/.name.tmp.ext`: a temporary sibling that keeps the extension (plotters picks the image
/// format from it).
pub fn temp_name(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let (stem, ext) = match name.rsplit_once('.') {
        Some((s, e)) => (s.to_string(), format!(".{e}")),
        None => (name.clone(), String::new()),
    };
    path.with_file_name(format!(".{stem}.tmp{ext}"))
}

/// The text of `branch.csv` for the responses (one per forcing level).
pub fn branch_csv(responses: &[Response]) -> String {
    let h = responses
        .iter()
        .flat_map(|r| r.points.iter().map(|p| p.series.order()))
        .max()
        .unwrap_or(1);
    let s = prefix(responses);
    let mut head: Vec<String> = ["forcing", "point", "omega", "amplitude", "mean"]
        .iter()
        .map(|x| x.to_string())
        .collect();
    for k in 1..=h {
        head.push(format!("a{k}"));
        head.push(format!("b{k}"));
    }
    head.extend(["stable".into(), "n_unstable".into()]);
    for i in 1..=2 {
        head.push(format!("{s}{i}_re"));
        head.push(format!("{s}{i}_im"));
    }
    head.extend([
        "highest_harmonic".into(),
        "time_residual".into(),
        "newton_iters".into(),
        "branch".into(),
    ]);
    let mut out = head.join(",");
    out.push('\n');
    for r in responses {
        for (i, p) in r.points.iter().enumerate() {
            let mut row = vec![
                num(r.params.forcing),
                i.to_string(),
                num(p.omega),
                num(p.amplitude),
                num(p.series.a0),
            ];
            for k in 0..h {
                row.push(p.series.cos.get(k).map_or(String::new(), |v| num(*v)));
                row.push(p.series.sin.get(k).map_or(String::new(), |v| num(*v)));
            }
            row.push(p.stable.map_or(String::new(), |b| b.to_string()));
            row.push(p.n_unstable.to_string());
            stability_cells(p.stability.as_ref(), &mut row);
            row.push(num(p.highest_harmonic));
            row.push(num(p.time_residual));
            row.push(p.newton_iters.to_string());
            row.push(p.branch.to_string());
            out.push_str(&row.join(","));
            out.push('\n');
        }
    }
    out
}

/// The text of `special_points.csv`.
pub fn special_csv(responses: &[Response]) -> String {
    let s = prefix(responses);
    let mut out = format!(
        "forcing,kind,omega,amplitude,mean,converged,{s}1_re,{s}1_im,{s}2_re,{s}2_im,\
         omega_error,branch\n"
    );
    for r in responses {
        for sp in &r.special {
            let mut row = vec![
                num(r.params.forcing),
                sp.kind.name().to_string(),
                num(sp.omega),
                num(sp.amplitude),
                num(sp.mean),
                sp.converged.to_string(),
            ];
            stability_cells(sp.stability.as_ref(), &mut row);
            row.push(num(sp.omega_error));
            row.push(sp.branch.to_string());
            out.push_str(&row.join(","));
            out.push('\n');
        }
    }
    out
}

/// Writes `branch.csv` and `special_points.csv` into `dir`.
pub fn write_tables(dir: &Path, responses: &[Response]) -> Result<(), OutputError> {
    write_atomic(&dir.join("branch.csv"), branch_csv(responses).as_bytes())?;
    write_atomic(
        &dir.join("special_points.csv"),
        special_csv(responses).as_bytes(),
    )
}

/// One row of a sweep's `summary.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// The swept parameter (Ω for a frequency sweep).
    pub param: f64,
    /// `forward`, `backward`, `independent`, ...
    pub direction: String,
    /// The detected period (may be empty in the file: NaN).
    pub period: f64,
    /// `(max y − min y)/2`.
    pub amplitude: f64,
    /// Mean of y.
    pub mean: f64,
    /// `ok`, `diverged`, `failed`, ...
    pub status: String,
}

/// Reads a sweep `summary.csv` (columns `param, direction, period, amplitude, mean, rhs_evals,
/// status`, in any order; other columns are ignored).
pub fn read_sweep_summary(path: &Path) -> Result<Vec<SweepPoint>, OutputError> {
    let fmt = |message: String| OutputError::Format {
        path: path.to_path_buf(),
        message,
    };
    let mut rd = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| match e.into_kind() {
            csv::ErrorKind::Io(source) => OutputError::Io {
                path: path.to_path_buf(),
                source,
            },
            other => fmt(format!("{other:?}")),
        })?;
    let headers = rd.headers().map_err(|e| fmt(e.to_string()))?.clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| fmt(format!("missing column `{name}` (found: {headers:?})")))
    };
    let (ip, id, ipe, ia, im, is) = (
        col("param")?,
        col("direction")?,
        col("period")?,
        col("amplitude")?,
        col("mean")?,
        col("status")?,
    );
    let mut out = Vec::new();
    for (line, rec) in rd.records().enumerate() {
        let rec = rec.map_err(|e| fmt(e.to_string()))?;
        let f = |i: usize| -> Result<f64, OutputError> {
            let s = rec.get(i).unwrap_or("");
            if s.is_empty() || s.eq_ignore_ascii_case("nan") {
                return Ok(f64::NAN);
            }
            s.parse::<f64>()
                .map_err(|_| fmt(format!("row {}: `{s}` is not a number", line + 2)))
        };
        out.push(SweepPoint {
            param: f(ip)?,
            direction: rec.get(id).unwrap_or("").to_string(),
            period: f(ipe)?,
            amplitude: f(ia)?,
            mean: f(im)?,
            status: rec.get(is).unwrap_or("").to_string(),
        });
    }
    Ok(out)
}
