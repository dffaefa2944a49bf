//! `yawdyn sweep`: a parameter sweep (bifurcation diagram, frequency response with
//! hysteresis) and its CSVs, figures and `run.toml`.

use crate::cmd_common::{figure_formats, out_dir};
use crate::progress::progress_bar;
use crate::{Failure, input};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use yawdyn::config::{self, Task};
use yawdyn::integrate::Method;
use yawdyn::output::Command;
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::output::sweep::{
    LyapunovRecord, PartialWriter, PoincareClock, Resolved, Results, Totals,
};
use yawdyn::run::run_config_info;
use yawdyn::sweep::{Grid, ReferenceRk4, SweepParameter};

/// `yawdyn sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The run config, with a [sweep] table.
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>; see README).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar, no summary line; only errors.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(a: &SweepArgs) -> Result<(), Failure> {
    // Everything that can be wrong with the input is checked before any work.
    let loaded = crate::load_config(&a.config, config::Command::Sweep)?;
    let Task::Sweep { run: spec, sweep } = &loaded.task else {
        unreachable!("a config loaded for sweep has a sweep task")
    };
    let common = &loaded.common;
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
    let ship_file = spec.model.ship().and_then(|s| s.ship_file.clone());
    let config_text = ConfigText::new(
        &common.source.text,
        &crate::override_texts(),
        ship_file.as_deref(),
    )
    .map_err(input)?;
    let dir = out_dir(
        a.out.as_deref(),
        common.output_dir.as_deref(),
        &a.config,
        &common.source.text,
        Command::Sweep,
    )?;
    let clock = PoincareClock {
        first_period: sweep.point.transient_periods,
        omega: (sweep.parameter != SweepParameter::Omega)
            .then_some(sweep.omega)
            .flatten(),
    };
    let writer = PartialWriter::create(&dir, clock).map_err(input)?;

    let pb = progress_bar(sweep.total_points() as u64, a.quiet);
    let t0 = Instant::now();
    let run = run_config_info(spec, sweep, &|p| {
        writer.record(p);
        pb.inc(1);
    })
    .map_err(input)?;
    let result = run.result;
    pb.finish_and_clear();

    writer.finish(&result)?;
    let totals = Totals::of(&result);
    let p = spec.model.duffing();
    let adaptive = ig.method != Method::Rk4;
    let (range, points, values) = match &sweep.grid {
        Grid::Range { start, end, points } => (Some([*start, *end]), Some(*points), None),
        Grid::List(v) => (None, None, Some(v.clone())),
    };
    let resolved = Resolved {
        title: common.title.clone(),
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
        kernel: run.kernel,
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
        lyapunov: spec.lyapunov.as_ref().map(LyapunovRecord::of),
    };
    #[cfg(feature = "plot")]
    for f in figure_formats(&common.figures, a.quiet) {
        use yawdyn::figures::sweep::{AMPLITUDE_FILE, BIFURCATION_FILE, PlotOptions};
        let opts = PlotOptions {
            param_label: sweep.parameter.label().into(),
            title: common.title.clone(),
            ..PlotOptions::default()
        };
        let file = |stem: &str| dir.join(format!("{stem}.{}", f.extension()));
        yawdyn::figures::sweep::bifurcation(&file(BIFURCATION_FILE), &result, &opts)?;
        yawdyn::figures::sweep::amplitude(&file(AMPLITUDE_FILE), &result, &opts)?;
    }
    #[cfg(not(feature = "plot"))]
    figure_formats(&common.figures, a.quiet);
    let wall = t0.elapsed().as_secs_f64();
    RunRecord {
        producer: Producer::new("sweep", &a.config),
        resolved,
        results: Results {
            totals: totals.clone(),
        },
        config: config_text,
        machine: Machine::here(wall, Some(run.kernel)),
    }
    .write(&dir)?;
    if !a.quiet {
        eprintln!(
            "sweep: {} over {}, mode {}, {}: {} points ({} periodic, {} not periodic, {} \
             diverged, {} failed){}; {}; kernel {}; {wall:.2} s -> {}",
            sweep.parameter,
            sweep.grid,
            sweep.mode,
            ig.method.name(),
            totals.points,
            totals.periodic,
            totals.not_periodic,
            totals.diverged,
            totals.failed,
            if spec.lyapunov.is_some() {
                format!(
                    "; regimes: {} periodic, {} quasi-periodic, {} chaotic, {} undecided",
                    totals.regimes.periodic,
                    totals.regimes.quasi_periodic,
                    totals.regimes.chaotic,
                    totals.regimes.undecided
                )
            } else {
                String::new()
            },
            totals.work,
            run.kernel,
            dir.display()
        );
    }
    if totals.all_failed() {
        return Err(Failure::Run(anyhow::anyhow!(
            "every point of the sweep failed ({} diverged, {} failed otherwise); the reasons are \
             in {}",
            totals.diverged,
            totals.failed,
            dir.join("summary.csv").display()
        )));
    }
    Ok(())
}
