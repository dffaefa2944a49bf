//! `yawdyn basins`: the basins of attraction at fixed parameters (`basins.csv`,
//! `attractors.csv`, the basin figure, `run.toml`); resumable (`--resume`), shardable
//! (`--shard K/N`, joined by `yawdyn merge`), one run per output directory at a time, as
//! `sweep` ([`Session`]). The journal's unit is an initial state ([`BasinEntry`]: its outcome
//! and work); the states are clustered into attractors once all are done, so the labels are
//! those of the uninterrupted run.

use crate::Failure;
use crate::cmd_common::{
    Opened, Session, engine_config_text, figure_formats, load_engine_config, out_dir,
    resume_command, shard_part, write_manifest,
};
use crate::cmd_merge::Shards;
use crate::progress::Progress;
use clap::Args;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Instant;
use yawdyn::analysis::attractors::{Outcome, StateSet};
use yawdyn::config::{self, BasinsSpec, RunSpec, Spec, Task};
use yawdyn::integrate::{Method, Stats};
use yawdyn::lyapunov::Regime;
use yawdyn::output::Command;
use yawdyn::output::basins::{
    ATTRACTORS_FILE, AttractorRecord, BASINS_FILE, BasinEntry, BasinsResolved, BasinsResults,
    BasinsTotals, attractors_csv, basins_csv,
};
use yawdyn::output::journal::Identity;
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::run::basins::{BasinsRun, basins_kernel_name, basins_of, run_basins_with};

/// The journal and manifest mode of a basins run.
pub const MODE: &str = "basins";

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
    /// Continue the interrupted run in the output directory: only its missing initial states
    /// are computed, and the files are those of an uninterrupted run. Refused when the
    /// directory's run had another config (text, --set overrides, ship file), version or
    /// kernel.
    #[arg(long)]
    pub resume: bool,
    /// Compute only the K-th of N index-contiguous parts of the initial states (1 <= K <= N;
    /// state i is row i of basins.csv): the output directory then holds that shard
    /// (shard.toml, points.journal), joined with the others by `yawdyn merge`.
    #[arg(long, value_name = "K/N", value_parser = yawdyn::output::shard::parse_shard)]
    pub shard: Option<(usize, usize)>,
}

/// Loads and checks a basins config ([`load_engine_config`]).
fn load(path: &Path, extra: &[config::Override]) -> Result<(Spec, Vec<String>), Failure> {
    load_engine_config(path, config::Command::Basins, extra)
}

/// A loaded basins config and what its run records.
struct Job<'a> {
    config: &'a Path,
    spec: &'a Spec,
    run: &'a RunSpec,
    basins: &'a BasinsSpec,
    text: ConfigText,
}

impl<'a> Job<'a> {
    fn new(config: &'a Path, spec: &'a Spec, overrides: &[String]) -> Result<Self, Failure> {
        let Task::Basins { run, basins } = &spec.task else {
            unreachable!("a config loaded for basins has a basins task")
        };
        let text = engine_config_text(spec, overrides)?;
        Ok(Self {
            config,
            spec,
            run,
            basins,
            text,
        })
    }

    /// The journal identity of a run over the initial states `range`.
    fn identity(&self, range: (usize, usize)) -> Identity {
        Identity {
            version: crate::cmd_sweep::FULL_VERSION.to_string(),
            config_hash: self.text.hash(),
            kernel: basins_kernel_name(self.run, self.basins).to_string(),
            grid: self.basins.states.len(),
            range,
            mode: MODE.to_string(),
        }
    }

    /// `[basins]` with only the initial states `idx`, in that order.
    fn only(&self, idx: impl Iterator<Item = usize>) -> BasinsSpec {
        BasinsSpec {
            states: StateSet::List(idx.map(|i| self.basins.states.state(i)).collect()),
            ..self.basins.clone()
        }
    }
}

pub fn run(a: &BasinsArgs) -> Result<(), Failure> {
    // Everything that can be wrong with the input is checked before any work.
    let (spec, overrides) = load(&a.config, &[])?;
    let job = Job::new(&a.config, &spec, &overrides)?;
    let (basins, common) = (job.basins, &spec.common);
    let range = shard_part(a.shard, basins.states.len(), "initial states")?;
    let dir = out_dir(
        a.out.as_deref(),
        common.output_dir.as_deref(),
        &a.config,
        &common.source.text,
        Command::Basins,
    )?;
    let identity = job.identity((range.start, range.end));
    let session: Session<BasinEntry> = match Session::open(
        &dir,
        &identity,
        range.len(),
        a.resume,
        a.quiet,
        resume_command("basins", &a.config, &dir, a.shard),
    )? {
        Opened::Run(s) => s,
        Opened::Complete(msg) => {
            if !a.quiet {
                eprintln!("{msg}");
            }
            return Ok(());
        }
    };
    let mut have = vec![false; range.len()];
    for e in &session.done {
        have[e.index - range.start] = true;
    }
    let todo: Vec<usize> = range.clone().filter(|&i| !have[i - range.start]).collect();
    let pb = Progress::new(
        range.len() as u64,
        (range.len() - todo.len()) as u64,
        a.quiet,
        <BasinEntry as yawdyn::output::journal::Entry>::UNIT,
    );
    let t0 = Instant::now();
    let new = Mutex::new(Vec::with_capacity(todo.len()));
    let mut kernel = basins_kernel_name(job.run, basins);
    if !todo.is_empty() {
        let run = run_basins_with(
            job.run,
            &job.only(todo.iter().copied()),
            &|j: usize, o: &Outcome, st: &Stats| {
                let e = BasinEntry {
                    index: todo[j],
                    outcome: o.clone(),
                    stats: *st,
                };
                session.record(&e);
                pb.inc();
                new.lock().unwrap_or_else(|e| e.into_inner()).push(e);
            },
        )
        .map_err(|e| session.bad_input(e))?;
        kernel = run.kernel;
    }
    pb.finish();
    session.finish_journal()?;
    let mut entries = session.done.clone();
    entries.extend(new.into_inner().unwrap_or_else(|e| e.into_inner()));
    entries.sort_by_key(|e| e.index);
    let wall = t0.elapsed().as_secs_f64();
    let shard = a.shard.map(|s| (s, &identity));
    let (run, totals) = write_set(
        &session.stage(),
        &job,
        &entries,
        kernel,
        wall,
        a.quiet,
        shard,
    )
    .map_err(|e| session.failed_run(e))?;
    if a.shard.is_some() {
        session.keep_journal()?;
    }
    session.commit()?;
    if !a.quiet {
        let list: Vec<String> = run.rows.iter().map(|r| r.describe()).collect();
        let (y0, ydot0) = basins.axes();
        eprintln!(
            "basins{}: {} x {} initial states at Omega = {}, {}: {} attractors ({}); {}; \
             kernel {}; {wall:.2} s -> {}",
            a.shard
                .map_or_else(String::new, |(k, of)| format!(" shard {k}/{of}")),
            y0.len(),
            ydot0.len(),
            basins.omega,
            job.run.integrator.method.name(),
            run.attractors.len(),
            list.join("; "),
            totals.work,
            kernel,
            dir.display()
        );
    }
    if totals.diverged + totals.failed == totals.states {
        return Err(Failure::Run(anyhow::anyhow!(
            "every initial state failed ({} diverged, {} failed otherwise); see {}",
            totals.diverged,
            totals.failed,
            dir.join(BASINS_FILE).display()
        )));
    }
    Ok(())
}

/// `yawdyn merge` of a basins run's shards.
pub fn merge(s: &Shards<'_>) -> Result<(), Failure> {
    let (given, abs) = s.config();
    let (spec, overrides) = load(&abs, &s.extra)?;
    let job = Job::new(&given, &spec, &overrides)?;
    s.check_hash(&job.text.hash())?;
    let mut entries: Vec<BasinEntry> = s.entries(1)?;
    entries.sort_by_key(|e| e.index);
    let kernel = s.kernel();
    let (dir, (run, totals)) = s.write(&spec.common.source.text, Command::Basins, |stage| {
        let wall = s.t0.elapsed().as_secs_f64();
        write_set(stage, &job, &entries, kernel, wall, s.args.quiet, None)
    })?;
    s.summary(
        &format!(
            "{} initial states, {} attractors ({} diverged, {} failed states)",
            totals.states,
            run.attractors.len(),
            totals.diverged,
            totals.failed
        ),
        &dir,
    );
    Ok(())
}

/// Writes the final set of a basins run (or a shard, with its manifest) into `dir` (the
/// staging folder) from `entries`, its states in state order: `basins.csv`, `attractors.csv`
/// (a shard's: of its own states), the figure (not for a shard), `run.toml`. Returns the run
/// and the totals.
fn write_set(
    dir: &Path,
    job: &Job<'_>,
    entries: &[BasinEntry],
    kernel: &'static str,
    wall: f64,
    quiet: bool,
    shard: Option<((usize, usize), &Identity)>,
) -> Result<(BasinsRun, BasinsTotals), Failure> {
    let (spec, basins, common) = (job.run, job.basins, &job.spec.common);
    let ig = &spec.integrator;
    let outcomes: Vec<Outcome> = entries.iter().map(|e| e.outcome.clone()).collect();
    let mut work = Stats::default();
    for e in entries {
        work.add(&e.stats);
    }
    let run = match shard {
        None => basins_of(basins, &outcomes, work, kernel),
        Some((_, id)) => basins_of(&job.only(id.range.0..id.range.1), &outcomes, work, kernel),
    };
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
        states: outcomes.len(),
        attractors: run.attractors.len(),
        diverged: count(Regime::Diverged),
        failed: count(Regime::Failed),
        work: run.work,
    };
    let (y0, ydot0) = basins.axes();

    #[cfg(feature = "plot")]
    if shard.is_none() {
        for f in figure_formats(&common.figures, quiet) {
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
    }
    #[cfg(not(feature = "plot"))]
    figure_formats(&common.figures, quiet);

    if let Some((k_of, identity)) = shard {
        write_manifest(dir, k_of, identity, job.config, &job.text, &totals)?;
    }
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
        kernel,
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
    let mut producer = Producer::new("basins", job.config);
    producer.config_hash = Some(job.text.hash());
    RunRecord {
        producer,
        resolved,
        results: BasinsResults {
            totals: totals.clone(),
            attractors: run.rows.iter().map(AttractorRecord::of).collect(),
        },
        config: job.text.clone(),
        machine: Machine::here(wall, Some(kernel)),
    }
    .write(dir)?;
    Ok((run, totals))
}
