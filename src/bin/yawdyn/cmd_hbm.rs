//! `yawdyn hbm`: frequency-response branches (harmonic balance or shooting) for each forcing
//! level, with `branch.csv`, `special_points.csv`, `frequency_response.png`, `stability.png` and
//! `run.toml`.
//!
//! A level whose branch does not finish (a stall, the point limit, no starting solution) is
//! reported on stderr and in `run.toml`, its data are still written, and the exit code is 1.

use crate::{Failure, input};
use anyhow::Context;
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use yawdyn::config::{self, Command, Common, HbmSpec, Task};
use yawdyn::continuation::{ContinuationStats, SpecialKind};
use yawdyn::hbm::{
    HbmError, Method, PeriodIntegrator, Response, frequency_response, output as hout, plot,
};
use yawdyn::output::record::Producer;
use yawdyn::output::{self, write_atomic};

/// `yawdyn hbm`.
#[derive(Debug, Args)]
pub struct HbmArgs {
    /// The run config (with [duffing] or [ship], and [hbm]).
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A sweep summary.csv whose amplitudes are drawn as red circles (overrides [hbm] overlay).
    #[arg(long)]
    pub overlay: Option<PathBuf>,
    /// Print nothing but errors and warnings.
    #[arg(long, short)]
    pub quiet: bool,
}

/// One forcing level's outcome.
enum Level {
    Done(Response),
    Failed { forcing: f64, error: String },
}

pub fn run(a: &HbmArgs) -> Result<(), Failure> {
    let loaded = config::load(&a.config, Command::Hbm).map_err(input)?;
    let Task::Hbm { hbm: hs, .. } = &loaded.task else {
        unreachable!("a config loaded for hbm has an hbm task")
    };
    let spec = &loaded.common;
    let overlay = a.overlay.clone().or_else(|| hs.overlay.clone());
    let sweep = match &overlay {
        Some(p) => Some(hout::read_sweep_summary(p).map_err(input)?),
        None => None,
    };
    let dir = spec.output_dir(a.out.as_deref());
    output::create_dir(&dir).map_err(input)?;
    let o = &hs.options;
    if o.method == Method::Single && hs.params.delta != 0.0 && !a.quiet {
        eprintln!(
            "hbm: note: the one-harmonic balance (Eqs 18-25) has no constant term, so delta = {} \
             is not used; method = \"multi\" includes it",
            hs.params.delta
        );
    }
    let mut levels = Vec::new();
    for i in 0..hs.forcing_levels.len() {
        let p = hs.params_at(i);
        match frequency_response(&p, o) {
            Ok(r) => {
                if !a.quiet || !r.end.is_complete() {
                    eprintln!("{}", summary_line(&r));
                }
                for n in &r.notes {
                    eprintln!("hbm: F = {}: note: {n}", p.forcing);
                }
                levels.push(Level::Done(r));
            }
            Err(e @ (HbmError::InvalidParameter(_) | HbmError::InvalidOption(_))) => {
                return Err(input(
                    anyhow::Error::new(e).context(format!("F = {}", p.forcing)),
                ));
            }
            Err(e) => {
                eprintln!("hbm: F = {}: FAILED: {e}", p.forcing);
                levels.push(Level::Failed {
                    forcing: p.forcing,
                    error: e.to_string(),
                });
            }
        }
        // Tables as they arrive: a later failure still leaves the finished levels.
        let done = done(&levels);
        hout::write_tables(&dir, &done).context("writing the branch tables")?;
    }
    let done = done(&levels);
    if spec.png && !done.is_empty() {
        let title = format!("{} — {}", spec.title, method_label(hs));
        plot::frequency_response_png(
            &dir.join("frequency_response.png"),
            &done,
            sweep.as_deref(),
            &title,
        )
        .context("drawing frequency_response.png")?;
        plot::stability_png(&dir.join("stability.png"), &done, &title)
            .context("drawing stability.png")?;
    }
    write_atomic(
        &dir.join("run.toml"),
        record(spec, hs, &levels, overlay.as_deref(), &a.config)?.as_bytes(),
    )?;
    let bad: Vec<String> = levels
        .iter()
        .filter_map(|l| match l {
            Level::Done(r) if !r.end.is_complete() => {
                Some(format!("F = {}: {}", r.params.forcing, r.end))
            }
            Level::Failed { forcing, error } => Some(format!("F = {forcing}: {error}")),
            _ => None,
        })
        .collect();
    if !a.quiet {
        eprintln!("hbm: -> {}", dir.display());
    }
    if bad.is_empty() {
        Ok(())
    } else {
        Err(Failure::Run(anyhow::anyhow!(
            "{} of {} branches did not complete ({}); their data are in {}",
            bad.len(),
            levels.len(),
            bad.join("; "),
            dir.display()
        )))
    }
}

fn done(levels: &[Level]) -> Vec<Response> {
    levels
        .iter()
        .filter_map(|l| match l {
            Level::Done(r) => Some(r.clone()),
            Level::Failed { .. } => None,
        })
        .collect()
}

fn method_label(hs: &HbmSpec) -> String {
    match hs.options.method {
        Method::Single => "one-harmonic balance (Eqs 18-25)".into(),
        Method::Multi => format!("harmonic balance, H = {}", hs.options.harmonics),
        Method::Shooting => "shooting".into(),
    }
}

fn omegas(r: &Response, kind: SpecialKind) -> Vec<f64> {
    r.special
        .iter()
        .filter(|s| s.kind == kind)
        .map(|s| s.omega)
        .collect()
}

fn summary_line(r: &Response) -> String {
    let list = |v: Vec<f64>| {
        v.iter()
            .map(|w| format!("{w:.6}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut s = format!(
        "hbm: F = {} ({}): {} points",
        r.params.forcing,
        r.method.name(),
        r.points.len()
    );
    let folds = omegas(r, SpecialKind::Fold);
    if !folds.is_empty() {
        s += &format!("; folds at Omega = {}", list(folds));
    }
    let pd = omegas(r, SpecialKind::PeriodDoubling);
    if !pd.is_empty() {
        s += &format!("; period doublings at Omega = {}", list(pd));
    }
    if let Some(pk) = r.peak {
        s += &format!("; peak a = {:.6} at Omega = {:.6}", pk.amplitude, pk.omega);
    }
    if r.method == Method::Multi {
        s += &format!(
            "; balance: highest harmonic <= {:.1e} of the amplitude, residual <= {:.1e}",
            r.max_relative_highest_harmonic(),
            r.max_time_residual()
        );
    }
    if r.end.is_complete() {
        s += &format!("; {}", r.end);
    } else {
        s += &format!("; WARNING: branch ended early: {}", r.end);
    }
    s
}

#[derive(Serialize)]
struct Record<'a> {
    producer: Producer,
    resolved: Resolved<'a>,
    branch: Vec<BranchRecord>,
    config: ConfigText,
}

#[derive(Serialize)]
struct Resolved<'a> {
    title: &'a str,
    method: &'static str,
    harmonics: usize,
    gamma: f64,
    alpha1: f64,
    alpha2: f64,
    delta: f64,
    delta_used: bool,
    forcing_levels: &'a [f64],
    omega_min: f64,
    omega_max: f64,
    stability: bool,
    integrator: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    steps_per_period: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rtol: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    atol: Option<f64>,
    ds0: f64,
    ds_min: f64,
    ds_max: f64,
    max_points: usize,
    newton_tol: f64,
    max_newton_iters: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    overlay: Option<String>,
}

#[derive(Serialize)]
struct BranchRecord {
    forcing: f64,
    complete: bool,
    end: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
    points: usize,
    folds: Vec<f64>,
    period_doublings: Vec<f64>,
    branch_points: Vec<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    peak_omega: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    peak_amplitude: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_relative_highest_harmonic: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    max_time_residual: Option<f64>,
    stats: ContinuationStats,
}

#[derive(Serialize)]
struct ConfigText {
    text: String,
}

fn record(
    spec: &Common,
    hs: &HbmSpec,
    levels: &[Level],
    overlay: Option<&Path>,
    config_path: &Path,
) -> Result<String, Failure> {
    let o = &hs.options;
    let c = &o.continuation;
    let p = &hs.params;
    let adaptive = o.integrator != PeriodIntegrator::Rk4;
    let branch = levels
        .iter()
        .map(|l| match l {
            Level::Done(r) => BranchRecord {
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
            },
            Level::Failed { forcing, error } => BranchRecord {
                forcing: *forcing,
                complete: false,
                end: "failed".into(),
                error: Some(error.clone()),
                points: 0,
                folds: vec![],
                period_doublings: vec![],
                branch_points: vec![],
                peak_omega: None,
                peak_amplitude: None,
                max_relative_highest_harmonic: None,
                max_time_residual: None,
                stats: ContinuationStats::default(),
            },
        })
        .collect();
    let rec = Record {
        producer: Producer::new("hbm", config_path),
        resolved: Resolved {
            title: &spec.title,
            method: o.method.name(),
            harmonics: if o.method == Method::Single {
                1
            } else {
                o.harmonics
            },
            gamma: p.gamma,
            alpha1: p.alpha1,
            alpha2: p.alpha2,
            delta: p.delta,
            delta_used: o.method != Method::Single,
            forcing_levels: &hs.forcing_levels,
            omega_min: o.omega_min,
            omega_max: o.omega_max,
            stability: o.stability,
            integrator: match o.integrator {
                PeriodIntegrator::Rk4 => "rk4",
                PeriodIntegrator::Dopri5 => "dopri5",
                PeriodIntegrator::Dop853 => "dop853",
            },
            steps_per_period: (!adaptive).then_some(o.steps_per_period),
            rtol: adaptive.then_some(o.adaptive.rtol),
            atol: adaptive.then_some(o.adaptive.atol),
            ds0: c.ds0,
            ds_min: c.ds_min,
            ds_max: c.ds_max,
            max_points: c.max_points,
            newton_tol: c.newton_tol,
            max_newton_iters: c.max_newton_iters,
            overlay: overlay.map(|p| p.display().to_string()),
        },
        branch,
        config: ConfigText {
            text: spec.source.text.clone(),
        },
    };
    Ok(yawdyn::output::record::to_toml(&rec).context("serializing run.toml")?)
}
