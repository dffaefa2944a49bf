//! `yawdyn basins`: the basins of attraction at fixed parameters (`basins.csv`,
//! `attractors.csv`, the basin figure, `run.toml`).

use crate::cmd_common::{figure_formats, out_dir};
use crate::progress::progress_bar;
use crate::{Failure, input};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use yawdyn::config::{self, Task};
use yawdyn::integrate::Method;
use yawdyn::lyapunov::Regime;
use yawdyn::output::Command;
use yawdyn::output::basins::{
    ATTRACTORS_FILE, AttractorRecord, BASINS_FILE, BasinsResolved, BasinsResults, BasinsTotals,
    attractors_csv, basins_csv,
};
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::run::basins::run_basins;
use yawdyn::sweep::ReferenceRk4;

/// `yawdyn basins`.
#[derive(Debug, Args)]
pub struct BasinsArgs {
    /// The run config, with a [basins] table and [forcing] omega.
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>; see README).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar, no summary line; only errors.
    #[arg(long, short)]
    pub quiet: bool,
}

pub fn run(a: &BasinsArgs) -> Result<(), Failure> {
    // Everything that can be wrong with the input is checked before any work.
    let loaded = crate::load_config(&a.config, config::Command::Basins)?;
    let Task::Basins { run: spec, basins } = &loaded.task else {
        unreachable!("a config loaded for basins has a basins task")
    };
    let common = &loaded.common;
    let ig = &spec.integrator;
    match ig.method {
        Method::Rk4 => {
            ReferenceRk4::new(ig.steps_per_period as usize).map_err(input)?;
        }
        Method::Dopri5 | Method::Dop853 => {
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
        Command::Basins,
    )?;

    let n = basins.states.len();
    let pb = progress_bar(n as u64, a.quiet);
    let t0 = Instant::now();
    let run = run_basins(spec, basins, &|| pb.inc(1)).map_err(input)?;
    pb.finish_and_clear();
    yawdyn::output::write_atomic(&dir.join(BASINS_FILE), basins_csv(&run.cells).as_bytes())?;
    yawdyn::output::write_atomic(
        &dir.join(ATTRACTORS_FILE),
        attractors_csv(&run.rows).as_bytes(),
    )?;
    let count = |r: Regime| {
        run.attractors
            .iter()
            .filter(|a| a.regime == r)
            .map(|a| a.count)
            .sum::<usize>()
    };
    let totals = BasinsTotals {
        states: n,
        attractors: run.attractors.len(),
        diverged: count(Regime::Diverged),
        failed: count(Regime::Failed),
        work: run.work,
    };
    let (y0, ydot0) = basins.axes();

    #[cfg(feature = "plot")]
    for f in figure_formats(&common.figures, a.quiet) {
        use yawdyn::figures::basins::{self as fig, BasinsFigure};
        let (yv, vv) = (y0.values(), ydot0.values());
        let b = BasinsFigure {
            title: common.title.clone(),
            y0: &yv,
            ydot0: &vv,
            cells: &run.cells,
            attractors: &run.attractors,
            rows: &run.rows,
        };
        fig::basins(
            &dir.join(format!("{}.{}", fig::BASINS_FILE, f.extension())),
            &b,
        )?;
    }
    #[cfg(not(feature = "plot"))]
    figure_formats(&common.figures, a.quiet);

    let p = spec.model.duffing();
    let resolved = BasinsResolved {
        title: common.title.clone(),
        model: if spec.model.ship().is_some() {
            "ship"
        } else {
            "duffing"
        },
        gamma: p.gamma,
        alpha1: p.alpha1,
        alpha2: p.alpha2,
        delta: p.delta,
        forcing: p.forcing,
        omega: basins.omega,
        method: ig.method.name(),
        kernel: run.kernel,
        steps_per_period: (ig.method == Method::Rk4).then_some(ig.steps_per_period),
        y0: [y0.bounds().0, y0.bounds().1],
        y0_points: y0.len(),
        ydot0: [ydot0.bounds().0, ydot0.bounds().1],
        ydot0_points: ydot0.len(),
        transient_periods: basins.point.transient_periods,
        record_periods: basins.point.record_periods,
        p_max: basins.point.period.p_max,
        tolerance: basins.point.period.rtol,
        match_factor: yawdyn::analysis::attractors::MATCH_FACTOR,
        lyapunov: spec.lyapunov.is_some(),
    };
    let wall = t0.elapsed().as_secs_f64();
    RunRecord {
        producer: Producer::new("basins", &a.config),
        resolved,
        results: BasinsResults {
            totals: totals.clone(),
            attractors: run.rows.iter().map(AttractorRecord::of).collect(),
        },
        config: config_text,
        machine: Machine::here(wall, Some(run.kernel)),
    }
    .write(&dir)?;
    if !a.quiet {
        let list: Vec<String> = run.rows.iter().map(|r| r.describe()).collect();
        eprintln!(
            "basins: {} x {} initial states at Omega = {}, {}: {} attractors ({}); {}; kernel \
             {}; {wall:.2} s -> {}",
            y0.len(),
            ydot0.len(),
            basins.omega,
            ig.method.name(),
            run.attractors.len(),
            list.join("; "),
            totals.work,
            run.kernel,
            dir.display()
        );
    }
    if totals.diverged + totals.failed == n {
        return Err(Failure::Run(anyhow::anyhow!(
            "every initial state failed ({} diverged, {} failed otherwise); see {}",
            totals.diverged,
            totals.failed,
            dir.join(BASINS_FILE).display()
        )));
    }
    Ok(())
}
