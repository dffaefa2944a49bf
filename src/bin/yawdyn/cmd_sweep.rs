//! `yawdyn sweep`: a parameter sweep (bifurcation diagram, frequency response with
//! hysteresis) and its CSVs, PNGs and `run.toml`.

use crate::{Failure, input};
use anyhow::Context;
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;
use yawdyn::analysis::period::Periodicity;
use yawdyn::config::{self, Spec, raw::Method, sweep::SweepSpec};
use yawdyn::integrate::Stats;
use yawdyn::output::record::Producer;
use yawdyn::output::{self, write_atomic};
use yawdyn::sweep::output::PartialWriter;
use yawdyn::sweep::plot::{
    AMPLITUDE_FILE, BIFURCATION_FILE, PlotOptions, amplitude_png, bifurcation_png,
};
use yawdyn::sweep::progress::progress_bar;
use yawdyn::sweep::{Grid, ReferenceRk4, SweepResult, run_config_info};

/// `yawdyn sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The run config, with a [sweep] table.
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar, no summary line; only errors.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(a: &SweepArgs) -> Result<(), Failure> {
    // Everything that can be wrong with the input is checked before any work.
    let spec = config::load(&a.config).map_err(input)?;
    let sweep = SweepSpec::from_spec(&spec).map_err(input)?;
    let ig = &spec.integrator;
    match ig.method {
        Method::Rk4 => {
            ReferenceRk4::new(ig.steps_per_period as usize).map_err(input)?;
        }
        Method::Dopri5 | Method::Dop853 => {
            // The per-point h_max is a tenth of the period when not given; any positive period
            // stands in for the check.
            ig.adaptive_for_period(1.0).validate().map_err(input)?;
        }
    }
    let dir = spec.output_dir(a.out.as_deref());
    output::create_dir(&dir).map_err(input)?;
    let writer = PartialWriter::create(&dir).map_err(input)?;

    let pb = progress_bar(sweep.total_points() as u64, a.quiet);
    let t0 = Instant::now();
    let run = run_config_info(&spec, &sweep, &|p| {
        writer.record(p);
        pb.inc(1);
    })
    .map_err(input)?;
    let result = run.result;
    pb.finish_and_clear();
    let wall = t0.elapsed().as_secs_f64();

    writer.finish(&result)?;
    let totals = Totals::of(&result);
    write_atomic(
        &dir.join("run.toml"),
        run_record(&spec, &sweep, &result, run.kernel, &totals, &a.config)?.as_bytes(),
    )?;
    if spec.png {
        let opts = PlotOptions {
            param_label: sweep.parameter.label().into(),
            title: spec.title.clone(),
            ..PlotOptions::default()
        };
        bifurcation_png(&dir.join(BIFURCATION_FILE), &result, &opts)?;
        amplitude_png(&dir.join(AMPLITUDE_FILE), &result, &opts)?;
    }
    if !a.quiet {
        eprintln!(
            "sweep: {} over {}, mode {}, {}: {} points ({} periodic, {} not periodic, {} \
             diverged, {} failed); {}; kernel {}; {wall:.2} s -> {}",
            sweep.parameter,
            sweep.grid,
            sweep.mode,
            ig.method.name(),
            totals.points,
            totals.periodic,
            totals.not_periodic,
            totals.diverged,
            totals.failed,
            totals.work,
            run.kernel,
            dir.display()
        );
    }
    Ok(())
}

/// Counts over all points.
#[derive(Debug, Serialize)]
struct Totals {
    points: usize,
    periodic: usize,
    not_periodic: usize,
    diverged: usize,
    failed: usize,
    poincare_points: usize,
    #[serde(flatten)]
    work: Stats,
}

impl Totals {
    fn of(r: &SweepResult) -> Self {
        let mut t = Totals {
            points: r.points.len(),
            periodic: 0,
            not_periodic: 0,
            diverged: 0,
            failed: 0,
            poincare_points: 0,
            work: r.totals(),
        };
        for p in &r.points {
            match &p.result.outcome {
                Ok(resp) => {
                    t.poincare_points += resp.poincare.len();
                    match resp.periodicity {
                        Periodicity::Periodic(_) => t.periodic += 1,
                        Periodicity::NotPeriodic => t.not_periodic += 1,
                    }
                }
                Err(e) if e.status() == "diverged" => t.diverged += 1,
                Err(_) => t.failed += 1,
            }
        }
        t
    }
}

#[derive(Serialize)]
struct Record<'a> {
    producer: Producer,
    resolved: Resolved<'a>,
    totals: &'a Totals,
    config: ConfigText,
}

#[derive(Serialize)]
struct Resolved<'a> {
    title: &'a str,
    equation: &'static str,
    model: &'static str,
    parameter: &'static str,
    parameter_label: &'static str,
    mode: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    range: Option<[f64; 2]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    points: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    values: Option<Vec<f64>>,
    gamma: f64,
    alpha1: f64,
    alpha2: f64,
    delta: f64,
    #[serde(rename = "F")]
    forcing: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    omega: Option<f64>,
    method: &'static str,
    /// The kernel that ran: a SIMD kernel's name (e.g. "avx512x8") or "scalar".
    kernel: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    steps_per_period: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rtol: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    atol: Option<f64>,
    initial: [f64; 2],
    transient_periods: u32,
    record_periods: u32,
    p_max: usize,
    tolerance: f64,
    divergence_bound: f64,
    max_steps: u64,
}

#[derive(Serialize)]
struct ConfigText {
    text: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    ship_file: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ship_text: Option<String>,
}

/// `run.toml`: the resolved config, the version and the totals. Deterministic (no timings, no
/// thread count), so that repeated runs give identical folders.
fn run_record(
    spec: &Spec,
    sweep: &SweepSpec,
    result: &SweepResult,
    kernel: &'static str,
    totals: &Totals,
    config_path: &Path,
) -> Result<String, Failure> {
    let p = spec.model.duffing();
    let ig = &spec.integrator;
    let adaptive = ig.method != Method::Rk4;
    let ship_file = spec.model.ship().and_then(|s| s.ship_file.clone());
    let ship_text = match &ship_file {
        Some(f) => Some(
            std::fs::read_to_string(f).with_context(|| format!("re-reading {}", f.display()))?,
        ),
        None => None,
    };
    let (range, points, values) = match &sweep.grid {
        Grid::Range { start, end, points } => (Some([*start, *end]), Some(*points), None),
        Grid::List(v) => (None, None, Some(v.clone())),
    };
    let rec = Record {
        producer: Producer::new("sweep", config_path),
        resolved: Resolved {
            title: &spec.title,
            equation: "eq17",
            model: if spec.model.ship().is_some() {
                "ship"
            } else {
                "duffing"
            },
            parameter: sweep.parameter.name(),
            parameter_label: sweep.parameter.label(),
            mode: result.mode.name(),
            range,
            points,
            values,
            gamma: p.gamma,
            alpha1: p.alpha1,
            alpha2: p.alpha2,
            delta: p.delta,
            forcing: p.forcing,
            omega: sweep.omega,
            method: ig.method.name(),
            kernel,
            steps_per_period: (!adaptive).then_some(ig.steps_per_period),
            rtol: adaptive.then_some(ig.adaptive.rtol),
            atol: adaptive.then_some(ig.adaptive.atol),
            initial: spec.initial,
            transient_periods: sweep.point.transient_periods,
            record_periods: sweep.point.record_periods,
            p_max: sweep.point.period.p_max,
            tolerance: sweep.point.period.rtol,
            divergence_bound: sweep.point.drive.divergence_bound,
            max_steps: sweep.point.drive.max_steps,
        },
        totals,
        config: ConfigText {
            text: spec.source.text.clone(),
            ship_file: ship_file.map(|f| f.display().to_string()),
            ship_text,
        },
    };
    Ok(yawdyn::output::record::to_toml(&rec).context("serializing run.toml")?)
}
