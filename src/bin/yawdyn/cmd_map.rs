//! `yawdyn map`: a two-parameter regime map (periodicity, λ1, amplitude per cell) and its
//! `map.csv`, figures and `run.toml`; resumable (`--resume`), shardable (`--shard K/N`, joined
//! by `yawdyn merge`), one run per output directory at a time, as `sweep` ([`Session`]). The
//! journal's unit is a cell with all its initial states ([`MapEntry`]).

use crate::Failure;
use crate::cmd_common::{
    Opened, Session, engine_config_text, figure_formats, load_engine_config, out_dir,
    resume_command, shard_part, write_manifest,
};
use crate::cmd_merge::Shards;
use crate::progress::Progress;
use clap::Args;
use std::path::{Path, PathBuf};
use std::time::Instant;
use yawdyn::analysis::attractors::StateSet;
use yawdyn::config::map::Axis;
use yawdyn::config::{self, MapSpec, RunSpec, Spec, Task};
use yawdyn::integrate::Method;
use yawdyn::output::Command;
use yawdyn::output::journal::Identity;
use yawdyn::output::map::{
    AxisRecord, MAP_FILE, MapEntry, MapResolved, MapResults, MapSink, MapTotals,
};
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::run::map::{map_kernel_name, run_map_cells};

/// The journal and manifest mode of a map.
pub const MODE: &str = "map";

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
    /// Continue the interrupted run in the output directory: only its missing cells are
    /// computed, and the files are those of an uninterrupted run. Refused when the directory's
    /// run had another config (text, --set overrides, ship file), version or kernel.
    #[arg(long)]
    pub resume: bool,
    /// Compute only the K-th of N index-contiguous parts of the cells (1 <= K <= N; cell i is
    /// row i of map.csv): the output directory then holds that shard (shard.toml,
    /// points.journal and its rows), joined with the others by `yawdyn merge`.
    #[arg(long, value_name = "K/N", value_parser = yawdyn::output::shard::parse_shard)]
    pub shard: Option<(usize, usize)>,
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

/// Loads and checks a map config ([`load_engine_config`]).
fn load(path: &Path, extra: &[config::Override]) -> Result<(Spec, Vec<String>), Failure> {
    load_engine_config(path, config::Command::Map, extra)
}

/// A loaded map config and what its run records.
struct Job<'a> {
    config: &'a Path,
    spec: &'a Spec,
    run: &'a RunSpec,
    map: &'a MapSpec,
    text: ConfigText,
}

impl<'a> Job<'a> {
    fn new(config: &'a Path, spec: &'a Spec, overrides: &[String]) -> Result<Self, Failure> {
        let Task::Map { run, map } = &spec.task else {
            unreachable!("a config loaded for map has a map task")
        };
        let text = engine_config_text(spec, overrides)?;
        Ok(Self {
            config,
            spec,
            run,
            map,
            text,
        })
    }

    /// The journal identity of a run over the cells `range`.
    fn identity(&self, range: (usize, usize)) -> Identity {
        Identity {
            version: crate::cmd_sweep::FULL_VERSION.to_string(),
            config_hash: self.text.hash(),
            kernel: map_kernel_name(self.run, self.map).to_string(),
            grid: self.map.cells(),
            range,
            mode: MODE.to_string(),
        }
    }
}

pub fn run(a: &MapArgs) -> Result<(), Failure> {
    // Everything that can be wrong with the input is checked before any work.
    let (spec, overrides) = load(&a.config, &[])?;
    let job = Job::new(&a.config, &spec, &overrides)?;
    let (map, common) = (job.map, &spec.common);
    let range = shard_part(a.shard, map.cells(), "cells")?;
    let dir = out_dir(
        a.out.as_deref(),
        common.output_dir.as_deref(),
        &a.config,
        &common.source.text,
        Command::Map,
    )?;
    let identity = job.identity((range.start, range.end));
    let mut session: Session<MapEntry> = match Session::open(
        &dir,
        &identity,
        range.len(),
        a.resume,
        a.quiet,
        resume_command("map", &a.config, &dir, a.shard),
    )? {
        Opened::Run(s) => s,
        Opened::Complete(msg) => {
            if !a.quiet {
                eprintln!("{msg}");
            }
            return Ok(());
        }
    };
    let stage = session.stage();
    let mut have = vec![false; range.len()];
    for e in &session.done {
        have[e.index - range.start] = true;
    }
    let mut sink = MapSink::create(&stage, std::mem::take(&mut session.done))?;
    let todo: Vec<usize> = range.clone().filter(|&i| !have[i - range.start]).collect();
    let k_states = map.states.len();
    let pb = Progress::new(
        (range.len() * k_states) as u64,
        ((range.len() - todo.len()) * k_states) as u64,
        a.quiet,
        if k_states == 1 {
            <MapEntry as yawdyn::output::journal::Entry>::UNIT
        } else {
            "runs (cells x initial states)"
        },
    );
    let t0 = Instant::now();
    let kernel = run_map_cells(
        job.run,
        map,
        &todo,
        &|e: &MapEntry| session.record(e),
        &|| pb.inc(),
        &mut |block| sink.push(&block),
    )
    .map_err(|e| session.bad_input(e))?;
    pb.finish();
    session.finish_journal()?;
    let kernel = if todo.is_empty() {
        map_kernel_name(job.run, map)
    } else {
        kernel
    };
    let wall = t0.elapsed().as_secs_f64();
    let shard = a.shard.map(|s| (s, &identity));
    let totals = write_set(&stage, &job, sink, kernel, wall, a.quiet, shard)
        .map_err(|e| session.failed_run(e))?;
    if a.shard.is_some() {
        session.keep_journal()?;
    }
    session.commit()?;
    if !a.quiet {
        let ig = &job.run.integrator;
        eprintln!(
            "map{}: {} x {} ({} x {} cells, {} initial state{} each), {}: {} periodic, {} \
             quasi-periodic, {} chaotic, {} undecided, {} diverged, {} failed; {} multistable; \
             {}; kernel {}; {wall:.2} s -> {}",
            a.shard
                .map_or_else(String::new, |(k, of)| format!(" shard {k}/{of}")),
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
            kernel,
            dir.display()
        );
    }
    if totals.all_failed() {
        return Err(Failure::Run(anyhow::anyhow!(
            "every cell of the map failed ({} diverged, {} failed otherwise); the reasons are in \
             {}",
            totals.diverged,
            totals.failed,
            dir.join(MAP_FILE).display()
        )));
    }
    Ok(())
}

/// `yawdyn merge` of a map's shards.
pub fn merge(s: &Shards<'_>) -> Result<(), Failure> {
    let (given, abs) = s.config();
    let (spec, overrides) = load(&abs, &s.extra)?;
    let job = Job::new(&given, &spec, &overrides)?;
    s.check_hash(&job.text.hash())?;
    let entries: Vec<MapEntry> = s.entries(1)?;
    let kernel = s.kernel();
    let (dir, totals) = s.write(&spec.common.source.text, Command::Map, |stage| {
        let wall = s.t0.elapsed().as_secs_f64();
        let sink = MapSink::create(stage, entries)?;
        write_set(stage, &job, sink, kernel, wall, s.args.quiet, None)
    })?;
    s.summary(
        &format!(
            "{} cells ({} periodic, {} quasi-periodic, {} chaotic, {} undecided, {} diverged, {} \
             failed)",
            totals.cells,
            totals.periodic,
            totals.quasi_periodic,
            totals.chaotic,
            totals.undecided,
            totals.diverged,
            totals.failed
        ),
        &dir,
    );
    Ok(())
}

/// Writes the final set of a map (or a shard, with its manifest) into `dir` (the staging
/// folder): `map.csv` and `attractors.csv` (the rows `sink` holds, made final), the figures
/// (not for a shard), `run.toml`. Returns the totals.
fn write_set(
    dir: &Path,
    job: &Job<'_>,
    sink: MapSink,
    kernel: &'static str,
    wall: f64,
    quiet: bool,
    shard: Option<((usize, usize), &Identity)>,
) -> Result<MapTotals, Failure> {
    let (spec, map, common) = (job.run, job.map, &job.spec.common);
    let ig = &spec.integrator;
    let (cells, totals) = sink.finish()?;
    let k_states = map.states.len();
    let totals = MapTotals {
        initial_states: k_states,
        ..totals
    };

    #[cfg(feature = "plot")]
    if shard.is_none() {
        for f in figure_formats(&common.figures, quiet) {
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
                cells: &cells,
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
    }
    #[cfg(not(feature = "plot"))]
    {
        figure_formats(&common.figures, quiet);
        drop(cells);
    }

    if let Some((k_of, identity)) = shard {
        write_manifest(dir, k_of, identity, job.config, &job.text, &totals)?;
    }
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
        kernel,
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
    let mut producer = Producer::new("map", job.config);
    producer.config_hash = Some(job.text.hash());
    RunRecord {
        producer,
        resolved,
        results: MapResults {
            totals: totals.clone(),
        },
        config: job.text.clone(),
        machine: Machine::here(wall, Some(kernel)),
    }
    .write(dir)?;
    Ok(totals)
}
