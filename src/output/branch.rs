//! The tables of a frequency-response run (`yawdyn hbm`).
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
//! atomically ([`crate::output::write_atomic`]).

use super::{OutputError, num, write_atomic};
use crate::continuation::{ContinuationStats, SpecialKind, Stability, StabilityKind};
use crate::hbm::{Method, Response};
use serde::Serialize;
use std::path::Path;

fn prefix(responses: &[Response]) -> &'static str {
    match responses.iter().find_map(|r| r.stability_kind()) {
        Some(StabilityKind::Multipliers) => "mu",
        Some(StabilityKind::Eigenvalues) => "eig",
        None => match responses.first().map(|r| r.method) {
            Some(Method::Single) => "eig",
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

/// The Ω of the special points of kind `kind` on `r`.
pub fn omegas(r: &Response, kind: SpecialKind) -> Vec<f64> {
    r.special
        .iter()
        .filter(|s| s.kind == kind)
        .map(|s| s.omega)
        .collect()
}

/// `[resolved]` of `hbm`'s `run.toml`.
#[derive(Debug, Clone, Serialize)]
pub struct Resolved {
    /// Config title.
    pub title: String,
    /// `single`, `multi` or `shooting`.
    pub method: &'static str,
    /// Harmonics balanced.
    pub harmonics: usize,
    /// γ.
    pub gamma: f64,
    /// α1.
    pub alpha1: f64,
    /// α2.
    pub alpha2: f64,
    /// Δ.
    pub delta: f64,
    /// Whether the method uses Δ (the one-harmonic balance does not).
    pub delta_used: bool,
    /// F of each branch.
    pub forcing_levels: Vec<f64>,
    /// Ω range.
    pub omega_min: f64,
    /// Ω range.
    pub omega_max: f64,
    /// Whether stability was computed.
    pub stability: bool,
    /// The period integrator (shooting, Floquet).
    pub integrator: &'static str,
    /// RK4 steps per period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps_per_period: Option<usize>,
    /// Relative tolerance of an adaptive integrator.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// Absolute tolerance of an adaptive integrator.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// Initial arclength step.
    pub ds0: f64,
    /// Smallest arclength step.
    pub ds_min: f64,
    /// Largest arclength step.
    pub ds_max: f64,
    /// Point limit per branch.
    pub max_points: usize,
    /// Newton tolerance.
    pub newton_tol: f64,
    /// Newton iteration limit.
    pub max_newton_iters: usize,
    /// The sweep `summary.csv` drawn over the curves.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub overlay: Option<String>,
}

/// The results part of `hbm`'s `run.toml`: one `[[branch]]` per forcing level.
#[derive(Debug, Clone, Serialize)]
pub struct Results {
    /// The branches.
    pub branch: Vec<BranchRecord>,
}

/// One `[[branch]]`.
#[derive(Debug, Clone, Serialize)]
pub struct BranchRecord {
    /// F.
    pub forcing: f64,
    /// Whether the branch covers the Ω range.
    pub complete: bool,
    /// How it ended.
    pub end: String,
    /// Why it failed, when it did.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
    /// Points on the branch.
    pub points: usize,
    /// Ω of the folds.
    pub folds: Vec<f64>,
    /// Ω of the period doublings.
    pub period_doublings: Vec<f64>,
    /// Ω of the branch points.
    pub branch_points: Vec<f64>,
    /// Ω of the largest amplitude.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_omega: Option<f64>,
    /// The largest amplitude.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub peak_amplitude: Option<f64>,
    /// Largest |highest harmonic| / amplitude (method `multi`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_relative_highest_harmonic: Option<f64>,
    /// Largest time-domain residual.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_time_residual: Option<f64>,
    /// Continuation work.
    pub stats: ContinuationStats,
}

impl BranchRecord {
    /// The record of a traced branch.
    pub fn of(r: &Response) -> Self {
        Self {
            forcing: r.params.forcing,
            complete: r.end.is_complete(),
            end: r.end.to_string(),
            error: None,
            points: r.points.len(),
            folds: omegas(r, SpecialKind::Fold),
            period_doublings: omegas(r, SpecialKind::PeriodDoubling),
            branch_points: omegas(r, SpecialKind::BranchPoint),
            peak_omega: r.peak.map(|p| p.omega),
            peak_amplitude: r.peak.map(|p| p.amplitude),
            max_relative_highest_harmonic: (r.method == Method::Multi)
                .then(|| r.max_relative_highest_harmonic()),
            max_time_residual: (r.method != Method::Shooting).then(|| r.max_time_residual()),
            stats: r.stats,
        }
    }

    /// The record of a branch that could not be traced.
    pub fn failed(forcing: f64, error: &str) -> Self {
        Self {
            forcing,
            complete: false,
            end: "failed".into(),
            error: Some(error.to_string()),
            points: 0,
            folds: vec![],
            period_doublings: vec![],
            branch_points: vec![],
            peak_omega: None,
            peak_amplitude: None,
            max_relative_highest_harmonic: None,
            max_time_residual: None,
            stats: ContinuationStats::default(),
        }
    }
}
