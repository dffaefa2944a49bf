//! The tables of the Abkowitz commands, and the results parts of their `run.toml`:
//! - `yawdyn turn`: `spiral.csv`, `folds.csv`, `fit_points.csv`;
//! - `yawdyn trial`: one track table per trial (`turning.csv`, `zigzag_10_10.csv`, ...);
//! - `yawdyn compare`: `compare.csv`, `compare_timeseries_<t3>.csv`.
//!
//! Dimensional columns carry their unit in the name (`_deg`, `_deg_s`, `_m`, `_mps`, `_s`);
//! `r`, `v`, `u` without a suffix are in the prime system (r in U/L, v and u in U). Columns and
//! units: `docs/outputs.md`.

use super::{OutputError, csv_bytes, num, write_atomic};
use crate::abkowitz::{Comparison, HFit, Spiral, TrackPoint, TurningCircle, Units, ZigZagOutcome};
use crate::integrate::Stats;
use serde::Serialize;
use std::path::Path;

/// Writes `spiral.csv` and `folds.csv`.
pub fn write_spiral(dir: &Path, s: &Spiral, units: &Units) -> Result<(), OutputError> {
    let header = [
        "delta_deg",
        "r",
        "v",
        "u",
        "stable",
        "n_unstable",
        "r_deg_s",
        "max_real_eigenvalue",
    ];
    let rows = s.points.iter().map(|p| {
        let max_re = p
            .eigenvalues
            .iter()
            .map(|e| e[0])
            .fold(f64::NEG_INFINITY, f64::max);
        vec![
            num(p.delta.to_degrees()),
            num(p.r),
            num(p.v),
            num(1.0 + p.du),
            p.stable.to_string(),
            p.n_unstable.to_string(),
            num(units.deg_per_s(p.r)),
            num(max_re),
        ]
    });
    write_atomic(&dir.join("spiral.csv"), &csv_bytes(&header, rows))?;
    let rows = s.folds.iter().map(|f| {
        vec![
            num(f.delta.to_degrees()),
            num(f.r),
            num(f.v),
            num(1.0 + f.du),
            num(units.deg_per_s(f.r)),
        ]
    });
    write_atomic(
        &dir.join("folds.csv"),
        &csv_bytes(&["delta_deg", "r", "v", "u", "r_deg_s"], rows),
    )
}

/// Writes `fit_points.csv`: the steady turns `(r, δ)` the H(r) fit used, with the fit.
pub fn write_fit_points(dir: &Path, fit: &HFit, pts: &[(f64, f64)]) -> Result<(), OutputError> {
    let c = fit.curve();
    let rows = pts.iter().map(|&(r, d)| {
        vec![
            num(r),
            num(d.to_degrees()),
            num(c.eval(r).to_degrees()),
            num((d - c.eval(r)).to_degrees()),
        ]
    });
    write_atomic(
        &dir.join("fit_points.csv"),
        &csv_bytes(&["r", "delta_deg", "fit_delta_deg", "residual_deg"], rows),
    )
}

/// Writes one trial's track table to `path`.
pub fn write_track(path: &Path, track: &[TrackPoint], u: &Units) -> Result<(), OutputError> {
    let header = [
        "t_s",
        "x_m",
        "y_m",
        "psi_deg",
        "u_mps",
        "v_mps",
        "r_deg_s",
        "delta_deg",
    ];
    let rows = track.iter().map(|p| {
        vec![
            num(u.seconds(p.t)),
            num(u.metres(p.x)),
            num(u.metres(p.y)),
            num(p.psi.to_degrees()),
            num(u.mps(p.u)),
            num(u.mps(p.v)),
            num(u.deg_per_s(p.r)),
            num(p.delta.to_degrees()),
        ]
    });
    write_atomic(path, &csv_bytes(&header, rows))
}

/// Writes `compare.csv`: one row per T3 convention and wave amplitude.
pub fn write_compare_table(
    dir: &Path,
    results: &[(&str, &Comparison)],
    u: &Units,
) -> Result<(), OutputError> {
    let header = [
        "t3",
        "f_m",
        "wave_moment",
        "rms_diff_deg_s",
        "peak_diff_deg_s",
        "rms_full_deg_s",
        "rms_reduced_deg_s",
        "peak_full_deg_s",
        "peak_reduced_deg_s",
        "relative_rms_diff",
        "peak_rudder_deg",
        "full_lambda1_per_s",
        "full_lambda2_per_s",
        "full_lambda3_per_s",
        "full_lambda1_stderr_per_s",
        "reduced_lambda1_per_s",
        "reduced_lambda2_per_s",
        "reduced_lambda1_stderr_per_s",
    ];
    let rows = results.iter().flat_map(|&(t3, c)| {
        c.rows.iter().map(move |r| {
            let mut row = vec![
                t3.to_string(),
                num(r.f),
                num(r.wave_moment),
                num(u.deg_per_s(r.rms_diff)),
                num(u.deg_per_s(r.peak_diff)),
                num(u.deg_per_s(r.rms_full)),
                num(u.deg_per_s(r.rms_reduced)),
                num(u.deg_per_s(r.peak_full)),
                num(u.deg_per_s(r.peak_reduced)),
                num(if r.rms_full > 0.0 {
                    r.rms_diff / r.rms_full
                } else {
                    0.0
                }),
                num(r.peak_rudder.to_degrees()),
            ];
            // Per second: the exponents are per prime time unit L/U.
            let per_s = |x: f64| num(x / u.time_s());
            match &r.lyapunov {
                Some(e) => row.extend(
                    e.full
                        .iter()
                        .chain(&e.full_stderr[..1])
                        .chain(&e.reduced)
                        .chain(&e.reduced_stderr[..1])
                        .map(|&x| per_s(x)),
                ),
                None => row.extend(std::iter::repeat_n(num(f64::NAN), 7)),
            }
            row
        })
    });
    write_atomic(&dir.join("compare.csv"), &csv_bytes(&header, rows))
}

/// Writes `compare_timeseries_<t3>.csv` to `path`: both models' yaw rates at amplitude `which`.
pub fn write_compare_series(
    path: &Path,
    c: &Comparison,
    which: usize,
    u: &Units,
) -> Result<(), OutputError> {
    let s = &c.series[which];
    let rows = (0..s.t.len()).map(|i| {
        vec![
            num(u.seconds(s.t[i])),
            num(u.deg_per_s(s.r_full[i])),
            num(u.deg_per_s(s.r_reduced[i])),
            num(s.delta_full[i].to_degrees()),
        ]
    });
    write_atomic(
        path,
        &csv_bytes(
            &["t_s", "r_full_deg_s", "r_reduced_deg_s", "delta_full_deg"],
            rows,
        ),
    )
}

// ---------------------------------------------------------------------------------------------
// run.toml of `turn`.

/// `[resolved]` of `turn`.
#[derive(Debug, Clone, Serialize)]
pub struct TurnResolved {
    /// Config title.
    pub title: String,
    /// Ship name.
    pub ship: String,
    /// `frozen` or `dynamic`.
    pub surge: &'static str,
    /// Smallest rudder angle traced.
    pub rudder_min_deg: f64,
    /// Largest rudder angle traced.
    pub rudder_max_deg: f64,
    /// Points on the curve.
    pub points: usize,
    /// Whether the whole range was traced.
    pub complete: bool,
    /// How the trace ended.
    pub end: String,
}

/// The results of `turn`: `[fit]` and `[[folds]]`.
#[derive(Debug, Clone, Serialize)]
pub struct TurnResults {
    /// The H(r) fit.
    pub fit: FitRecord,
    /// The folds of the spiral curve.
    pub folds: Vec<FoldRecord>,
}

/// `[fit]` of `turn`.
#[derive(Debug, Clone, Serialize)]
pub struct FitRecord {
    /// `a` of δ = a r + b r² + c r³ + d.
    pub a: f64,
    /// `b`.
    pub b: f64,
    /// `c`.
    pub c: f64,
    /// `d`.
    pub d: f64,
    /// What the coefficients mean.
    pub units: &'static str,
    /// Largest |δ| fitted.
    pub max_rudder_deg: f64,
    /// `rudder` or `yaw-rate`.
    pub sampling: &'static str,
    /// Points fitted.
    pub n_points: usize,
    /// Smallest r fitted.
    pub r_min: f64,
    /// Largest r fitted.
    pub r_max: f64,
    /// RMS residual of δ.
    pub rms_residual_rad: f64,
    /// Largest residual of δ.
    pub max_residual_rad: f64,
    /// dδ/dr at r = 0.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub slope_at_zero: Option<f64>,
    /// 1/K.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub inverse_k: Option<f64>,
    /// a K − 1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub a_times_k_minus_1: Option<f64>,
    /// Where K came from.
    pub k_source: &'static str,
}

/// One fold of the spiral curve.
#[derive(Debug, Clone, Serialize)]
pub struct FoldRecord {
    /// Rudder angle.
    pub delta_deg: f64,
    /// Yaw rate (prime).
    pub r: f64,
    /// Sway speed (prime).
    pub v: f64,
}

impl FoldRecord {
    /// The folds of `s`.
    pub fn of(s: &Spiral) -> Vec<Self> {
        s.folds
            .iter()
            .map(|f| FoldRecord {
                delta_deg: f.delta.to_degrees(),
                r: f.r,
                v: f.v,
            })
            .collect()
    }
}

// ---------------------------------------------------------------------------------------------
// run.toml of `trial`.

/// `[resolved]` of `trial`.
#[derive(Debug, Clone, Serialize)]
pub struct TrialResolved {
    /// Ship name.
    pub ship: String,
    /// Ship length.
    pub length_m: f64,
    /// Ship speed.
    pub speed_mps: f64,
    /// The rudder model.
    pub rudder: String,
}

/// The results of `trial`: `[turning_circle]`, `[[zigzag]]`, `[stats]`.
#[derive(Debug, Clone, Serialize)]
pub struct TrialResults {
    /// The turning circle's measures.
    pub turning_circle: TurningRecord,
    /// The zig-zags' measures.
    pub zigzag: Vec<ZigZagRecord>,
    /// Work of all trials.
    pub stats: Stats,
}

/// `[turning_circle]`.
#[derive(Debug, Clone, Serialize)]
pub struct TurningRecord {
    /// Rudder angle.
    pub rudder_deg: f64,
    /// Advance.
    pub advance_m: Option<f64>,
    /// Transfer.
    pub transfer_m: Option<f64>,
    /// Tactical diameter.
    pub tactical_diameter_m: Option<f64>,
    /// Steady turning diameter.
    pub steady_diameter_m: Option<f64>,
    /// Advance / L.
    pub advance_per_length: Option<f64>,
    /// Tactical diameter / L.
    pub tactical_diameter_per_length: Option<f64>,
    /// Speed in the steady turn.
    pub steady_speed_mps: Option<f64>,
    /// Yaw rate in the steady turn.
    pub steady_yaw_rate_deg_s: Option<f64>,
    /// Drift angle in the steady turn.
    pub steady_drift_deg: Option<f64>,
    /// Largest heading change.
    pub max_heading_change_deg: f64,
}

/// One `[[zigzag]]`.
#[derive(Debug, Clone, Serialize)]
pub struct ZigZagRecord {
    /// `zigzag_<rudder>_<check>`.
    pub name: String,
    /// `completed` or `never-reached-checking-heading`.
    pub outcome: &'static str,
    /// Overshoot angles.
    pub overshoots_deg: Vec<f64>,
    /// Times of the rudder reversals.
    pub reversal_times_s: Vec<f64>,
    /// Time to the first checking heading.
    pub time_to_check_s: Option<f64>,
    /// Period of the zig-zag.
    pub period_s: Option<f64>,
    /// Largest heading change.
    pub max_heading_change_deg: f64,
}

impl TurningRecord {
    /// The measures of turning circle `t` (rudder `delta` in rad) in metres and seconds.
    pub fn of(delta: f64, t: &TurningCircle, u: &Units) -> Self {
        let m = |v: Option<f64>| v.map(|x| u.metres(x));
        Self {
            rudder_deg: delta.to_degrees(),
            advance_m: m(t.advance),
            transfer_m: m(t.transfer),
            tactical_diameter_m: m(t.tactical_diameter),
            steady_diameter_m: m(t.steady_diameter),
            advance_per_length: t.advance,
            tactical_diameter_per_length: t.tactical_diameter,
            steady_speed_mps: t.steady_speed.map(|v| u.mps(v)),
            steady_yaw_rate_deg_s: t.steady_yaw_rate.map(|r| u.deg_per_s(r)),
            steady_drift_deg: t.steady_drift.map(f64::to_degrees),
            max_heading_change_deg: t.max_heading_change.to_degrees(),
        }
    }
}

impl ZigZagRecord {
    /// The measures of zig-zag `name` in degrees and seconds.
    pub fn of(name: &str, out: &ZigZagOutcome, u: &Units) -> Self {
        match out {
            ZigZagOutcome::Completed(z) => ZigZagRecord {
                name: name.to_string(),
                outcome: "completed",
                overshoots_deg: z.overshoots.iter().map(|o| o.to_degrees()).collect(),
                reversal_times_s: z.reversal_times.iter().map(|&t| u.seconds(t)).collect(),
                time_to_check_s: z.time_to_check.map(|t| u.seconds(t)),
                period_s: z.period.map(|p| u.seconds(p)),
                max_heading_change_deg: z.max_heading_change.to_degrees(),
            },
            ZigZagOutcome::NeverReachedCheck {
                max_heading_change, ..
            } => ZigZagRecord {
                name: name.to_string(),
                outcome: "never-reached-checking-heading",
                overshoots_deg: vec![],
                reversal_times_s: vec![],
                time_to_check_s: None,
                period_s: None,
                max_heading_change_deg: max_heading_change.to_degrees(),
            },
        }
    }
}

// ---------------------------------------------------------------------------------------------
// run.toml of `compare`.

/// `[resolved]` of `compare`.
#[derive(Debug, Clone, Serialize)]
pub struct CompareResolved {
    /// Config title.
    pub title: String,
    /// Eq 17's Ω.
    pub omega_eq17: f64,
    /// The wave frequency in prime units.
    pub omega_prime: f64,
    /// `N_w / f`.
    pub wave_moment_per_f: f64,
    /// Phase lead of the wave in Eq 15.
    pub wave_phase_rad: f64,
}

/// The results of `compare`: `notes` and `[[conventions]]`.
#[derive(Debug, Clone, Serialize)]
pub struct CompareResults {
    /// What could not be compared.
    pub notes: Vec<String>,
    /// One entry per T3 convention.
    pub conventions: Vec<ConventionRecord>,
}

/// One `[[conventions]]`.
#[derive(Debug, Clone, Serialize)]
pub struct ConventionRecord {
    /// `paper` or `corrected`.
    pub t3: &'static str,
    /// T3.
    pub t3_value: f64,
    /// γ.
    pub gamma: f64,
    /// a11.
    pub a11: f64,
    /// a12.
    pub a12: f64,
    /// a13.
    pub a13: f64,
    /// Work.
    pub stats: Stats,
}

impl ConventionRecord {
    /// The record of convention `t3`'s comparison `c`.
    pub fn of(t3: &'static str, c: &Comparison) -> Self {
        Self {
            t3,
            t3_value: c.chain.nomoto.T3,
            gamma: c.chain.duffing.gamma,
            a11: c.chain.reduced.a11,
            a12: c.chain.reduced.a12,
            a13: c.chain.reduced.a13,
            stats: c.stats,
        }
    }
}
