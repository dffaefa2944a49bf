//! `yawdyn hbm`: frequency-response branches (harmonic balance or shooting) for each forcing
//! level, with `branch.csv`, `special_points.csv`, `frequency_response.png`, `stability.png` and
//! `run.toml`.
//!
//! A level whose branch does not finish (a stall, the point limit, no starting solution) is
//! reported on stderr and in `run.toml`, its data are still written, and the exit code is 1.

use crate::cmd_common::{figure_formats, out_dir};
use crate::{Failure, input};
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use yawdyn::config::{self, HbmSpec, Task};
use yawdyn::continuation::SpecialKind;
use yawdyn::hbm::{HbmError, Method, PeriodIntegrator, Response, frequency_response};
use yawdyn::output::branch::{self as bout, BranchRecord, Resolved, Results, omegas};
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::output::{Command, sweep::read_summary};

/// `yawdyn hbm`.
#[derive(Debug, Args)]
pub struct HbmArgs {
    /// The run config (with [duffing] or [ship], and [hbm]).
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>; see README).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// A sweep summary.csv whose amplitudes are drawn as black circles (overrides [hbm] overlay).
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
    let loaded = crate::load_config(&a.config, config::Command::Hbm)?;
    let Task::Hbm { hbm: hs, .. } = &loaded.task else {
        unreachable!("a config loaded for hbm has an hbm task")
    };
    let common = &loaded.common;
    let overlay = a.overlay.clone().or_else(|| hs.overlay.clone());
    let sweep = match &overlay {
        Some(p) => Some(read_summary(p).map_err(input)?),
        None => None,
    };
    let config_text =
        ConfigText::new(&common.source.text, &crate::override_texts(), None).map_err(input)?;
    let dir = out_dir(
        a.out.as_deref(),
        common.output_dir.as_deref(),
        &a.config,
        &common.source.text,
        Command::Hbm,
    )?;
    let t0 = Instant::now();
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
        bout::write_tables(&dir, &done).context("writing the branch tables")?;
    }
    let done = done(&levels);
    #[cfg(feature = "plot")]
    if !done.is_empty() {
        let title = format!("{} — {}", common.title, method_label(hs));
        for f in figure_formats(&common.figures, a.quiet) {
            let file = |stem: &str| dir.join(format!("{stem}.{}", f.extension()));
            yawdyn::figures::hbm::frequency_response(
                &file("frequency_response"),
                &done,
                sweep.as_deref(),
                &title,
            )?;
            yawdyn::figures::hbm::stability(&file("stability"), &done, &title)?;
        }
    }
    #[cfg(not(feature = "plot"))]
    {
        let _ = (&sweep, &done);
        figure_formats(&common.figures, a.quiet);
    }
    RunRecord {
        producer: Producer::new("hbm", &a.config),
        resolved: resolved(&common.title, hs, overlay.as_deref()),
        results: Results {
            branch: levels
                .iter()
                .map(|l| match l {
                    Level::Done(r) => BranchRecord::of(r),
                    Level::Failed { forcing, error } => BranchRecord::failed(*forcing, error),
                })
                .collect(),
        },
        config: config_text,
        machine: Machine::here(t0.elapsed().as_secs_f64(), None),
    }
    .write(&dir)?;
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

#[cfg_attr(not(feature = "plot"), allow(dead_code))]
fn method_label(hs: &HbmSpec) -> String {
    match hs.options.method {
        Method::Single => "one-harmonic balance (Eqs 18-25)".into(),
        Method::Multi => format!("harmonic balance, H = {}", hs.options.harmonics),
        Method::Shooting => "shooting".into(),
    }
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

fn resolved(title: &str, hs: &HbmSpec, overlay: Option<&std::path::Path>) -> Resolved {
    let o = &hs.options;
    let c = &o.continuation;
    let p = &hs.params;
    let adaptive = o.integrator != PeriodIntegrator::Rk4;
    Resolved {
        title: title.to_string(),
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
        forcing_levels: hs.forcing_levels.clone(),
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
    }
}
