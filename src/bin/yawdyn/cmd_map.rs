//! `yawdyn map`: a two-parameter regime map (periodicity, λ1, amplitude per cell) and its
//! `map.csv`, figures and `run.toml`.

use crate::cmd_common::{figure_formats, out_dir};
use crate::progress::progress_bar;
use crate::{Failure, input};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use yawdyn::analysis::attractors::StateSet;
use yawdyn::config::map::Axis;
use yawdyn::config::{self, Task};
use yawdyn::integrate::Method;
use yawdyn::output::Command;
use yawdyn::output::basins::ATTRACTORS_FILE;
use yawdyn::output::map::{
    AxisRecord, MapResolved, MapResults, MapTotals, MapWriter, map_attractors_csv,
};
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::run::map::run_map;
use yawdyn::sweep::ReferenceRk4;

/// `yawdyn map`.
#[derive(Debug, Args)]
pub struct MapArgs {
    /// The run config, with a [map] table.
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>; see README).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar, no summary line; only errors.
    #[arg(long, short)]
    pub quiet: bool,
}

fn axis_record(a: &Axis) -> AxisRecord {
    AxisRecord {
        parameter: a.parameter.name(),
        spacing: a.spacing.name(),
        points: a.len(),
        min: a.values.iter().copied().fold(f64::INFINITY, f64::min),
        max: a.values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
    }
}

pub fn run(a: &MapArgs) -> Result<(), Failure> {
    // Everything that can be wrong with the input is checked before any work.
    let loaded = crate::load_config(&a.config, config::Command::Map)?;
    let Task::Map { run: spec, map } = &loaded.task else {
        unreachable!("a config loaded for map has a map task")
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
        Command::Map,
    )?;
    let writer = MapWriter::create(&dir).map_err(input)?;

    let k_states = map.states.len();
    let pb = progress_bar((map.cells() * k_states) as u64, a.quiet);
    let t0 = Instant::now();
    let run = run_map(spec, map, &|_, c| writer.record(c), &|| pb.inc(1)).map_err(input)?;
    pb.finish_and_clear();
    writer.finish(&run.cells)?;
    yawdyn::output::write_atomic(
        &dir.join(ATTRACTORS_FILE),
        map_attractors_csv(&run.attractors).as_bytes(),
    )?;
    let totals = MapTotals {
        initial_states: k_states,
        ..MapTotals::of(&run.cells)
    };

    #[cfg(feature = "plot")]
    for f in figure_formats(&common.figures, a.quiet) {
        use yawdyn::figures::map::{self as fig, MapFigure};
        let m = MapFigure {
            title: common.title.clone(),
            x_label: map.x.parameter.label().into(),
            y_label: map.y.parameter.label().into(),
            x: &map.x.values,
            y: &map.y.values,
            x_log: map.x.spacing == config::map::Spacing::Log,
            y_log: map.y.spacing == config::map::Spacing::Log,
            p_max: map.point.period.p_max,
            cells: &run.cells,
            bands: [map.x.bands.as_deref(), map.y.bands.as_deref()],
        };
        let file = |stem: &str| dir.join(format!("{stem}.{}", f.extension()));
        fig::periodicity(&file(fig::PERIODICITY_FILE), &m)?;
        if spec.lyapunov.is_some() {
            fig::lambda1(&file(fig::LAMBDA1_FILE), &m)?;
        }
        fig::amplitude(&file(fig::AMPLITUDE_FILE), &m)?;
        fig::multistability(&file(fig::MULTISTABILITY_FILE), &m)?;
    }
    #[cfg(not(feature = "plot"))]
    figure_formats(&common.figures, a.quiet);

    let p = spec.model.duffing();
    let adaptive = ig.method != Method::Rk4;
    let resolved = MapResolved {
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
        omega: map.omega,
        method: ig.method.name(),
        kernel: run.kernel,
        steps_per_period: (!adaptive).then_some(ig.steps_per_period),
        rtol: adaptive.then_some(ig.adaptive.rtol),
        atol: adaptive.then_some(ig.adaptive.atol),
        initial: map.states.state(0),
        initial_states: if matches!(&map.states, StateSet::List(v) if v.len() == 1) {
            "single"
        } else {
            map.states.kind()
        },
        states_per_cell: k_states,
        transient_periods: map.point.transient_periods,
        record_periods: map.point.record_periods,
        p_max: map.point.period.p_max,
        tolerance: map.point.period.rtol,
        lyapunov: spec.lyapunov.is_some(),
        x: axis_record(&map.x),
        y: axis_record(&map.y),
    };
    let wall = t0.elapsed().as_secs_f64();
    RunRecord {
        producer: Producer::new("map", &a.config),
        resolved,
        results: MapResults {
            totals: totals.clone(),
        },
        config: config_text,
        machine: Machine::here(wall, Some(run.kernel)),
    }
    .write(&dir)?;
    if !a.quiet {
        eprintln!(
            "map: {} x {} ({} x {} cells, {} initial state{} each), {}: {} periodic, {} \
             quasi-periodic, {} chaotic, {} undecided, {} diverged, {} failed; {} multistable; \
             {}; kernel {}; {wall:.2} s -> {}",
            map.x.parameter,
            map.y.parameter,
            map.x.len(),
            map.y.len(),
            k_states,
            if k_states == 1 { "" } else { "s" },
            ig.method.name(),
            totals.periodic,
            totals.quasi_periodic,
            totals.chaotic,
            totals.undecided,
            totals.diverged,
            totals.failed,
            totals.multistable,
            totals.work,
            run.kernel,
            dir.display()
        );
    }
    if totals.all_failed() {
        return Err(Failure::Run(anyhow::anyhow!(
            "every cell of the map failed ({} diverged, {} failed otherwise); the reasons are in \
             {}",
            totals.diverged,
            totals.failed,
            dir.join("map.csv").display()
        )));
    }
    Ok(())
}
