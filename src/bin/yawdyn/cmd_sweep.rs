//! `yawdyn sweep`: a parameter sweep (bifurcation diagram, frequency response with
//! hysteresis) and its CSVs, figures and `run.toml`; resumable (`--resume`), shardable
//! (`--shard K/N`, joined by `yawdyn merge`), one run per output directory at a time.
//!
//! The run in progress lives in `DIR/.yawdyn-run/`: the journal of finished points and the
//! staged files (the `.partial` tables while it works); the finished set replaces the folder's
//! files as a set ([`yawdyn::output::rundir`]).

use crate::cmd_common::{Opened, Session, figure_formats, out_dir};
use crate::progress::Progress;
use crate::{Failure, input};
use anyhow::anyhow;
use clap::Args;
use std::path::{Path, PathBuf};
use std::time::Instant;
use yawdyn::config::{self, RunSpec, Spec, SweepSpec, Task};
use yawdyn::integrate::Method;
use yawdyn::output::Command;
use yawdyn::output::journal::Identity;
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::output::shard::{MANIFEST_FILE, Manifest, ShardInfo, parse_shard, shard_range};
use yawdyn::output::sweep::{
    LyapunovRecord, PartialWriter, PoincareClock, Resolved, Results, Totals,
};
use yawdyn::run::{kernel_name, run_config_part};
use yawdyn::sweep::{Grid, Mode, Part, ReferenceRk4, SweepParameter, SweepResult};

/// The program's full version (with its git commit), which journals and shards record.
pub const FULL_VERSION: &str = env!("YAWDYN_VERSION");

/// `yawdyn sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The run config, with a [sweep] table (or [monte_carlo]: a Monte Carlo ensemble under an
    /// irregular sea).
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>; see README).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// No progress bar, no summary line; only errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Continue the interrupted run in the output directory: only its missing points are
    /// computed, and the files are those of an uninterrupted run. Refused when the directory's
    /// run had another config (text, --set overrides, ship file), version or kernel.
    #[arg(long)]
    pub resume: bool,
    /// Compute only the K-th of N index-contiguous parts of the grid (1 <= K <= N; independent
    /// sweeps): the output directory then holds that shard (shard.toml, points.journal and its
    /// rows), joined with the others by `yawdyn merge`.
    #[arg(long, value_name = "K/N", value_parser = parse_shard_arg)]
    pub shard: Option<(usize, usize)>,
}

fn parse_shard_arg(s: &str) -> Result<(usize, usize), String> {
    parse_shard(s)
}

/// A loaded sweep config and what its run records.
pub struct Loaded<'a> {
    /// The config path as given.
    pub config: &'a Path,
    /// The whole spec.
    pub spec: &'a Spec,
    /// Its run part.
    pub run: &'a RunSpec,
    /// Its sweep.
    pub sweep: &'a SweepSpec,
    /// `[config]` of run.toml.
    pub text: ConfigText,
}

impl Loaded<'_> {
    /// The Poincaré clock of the sweep's tables.
    pub fn clock(&self) -> PoincareClock {
        PoincareClock {
            first_period: self.sweep.point.transient_periods,
            omega: (self.sweep.parameter != SweepParameter::Omega)
                .then_some(self.sweep.omega)
                .flatten(),
        }
    }
}

/// Loads and checks a sweep config: everything that can be wrong with it is found before any
/// work. `extra` overrides apply after the command line's (`merge` passes the shards').
pub fn load(
    path: &Path,
    extra: &[yawdyn::config::Override],
) -> Result<(Spec, Vec<String>), Failure> {
    let loaded = crate::load_config_with(path, config::Command::Sweep, extra)?;
    let spec = match &loaded.task {
        Task::Sweep { run, .. } | Task::Ensemble { run, .. } => run,
        _ => unreachable!("a config loaded for sweep has a sweep or ensemble task"),
    };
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
    let mut overrides = crate::override_texts();
    overrides.extend(extra.iter().map(|o| o.text.clone()));
    Ok((loaded, overrides))
}

impl<'a> Loaded<'a> {
    /// The parts of `spec` (a sweep config loaded by [`load`]).
    pub fn new(config: &'a Path, spec: &'a Spec, overrides: &[String]) -> Result<Self, Failure> {
        let Task::Sweep { run, sweep } = &spec.task else {
            return Err(input(anyhow!(
                "{}: a [monte_carlo] ensemble is run whole by `yawdyn sweep`, not sharded or \
                 merged",
                config.display()
            )));
        };
        let ship_file = run.model.ship().and_then(|s| s.ship_file.clone());
        let text = ConfigText::new(&spec.common.source.text, overrides, ship_file.as_deref())
            .map_err(input)?;
        Ok(Self {
            config,
            spec,
            run,
            sweep,
            text,
        })
    }

    /// The journal identity of a run over the grid indices `range`.
    pub fn identity(&self, range: (usize, usize)) -> Identity {
        Identity {
            version: FULL_VERSION.to_string(),
            config_hash: self.text.hash(),
            kernel: kernel_name(self.run, self.sweep).to_string(),
            grid: self.sweep.grid.len(),
            range,
            mode: self.sweep.mode.name().to_string(),
        }
    }
}

pub fn run(a: &SweepArgs) -> Result<(), Failure> {
    // Everything that can be wrong with the input is checked before any work.
    let (spec, overrides) = load(&a.config, &[])?;
    if matches!(spec.task, Task::Ensemble { .. }) {
        return crate::cmd_ensemble::run(a, &spec, &overrides);
    }
    let cfg = Loaded::new(&a.config, &spec, &overrides)?;
    let (sweep, common) = (cfg.sweep, &spec.common);
    let n = sweep.grid.len();
    let range = match a.shard {
        None => 0..n,
        Some((k, of)) => {
            if sweep.mode != Mode::Independent {
                return Err(input(anyhow!(
                    "--shard {k}/{of}: only independent sweeps can be cut into shards (this \
                     one is mode = \"{}\", where each point starts from the previous one's \
                     state); run it whole",
                    sweep.mode
                )));
            }
            if of > n {
                return Err(input(anyhow!(
                    "--shard {k}/{of}: more shards than the grid's {n} points"
                )));
            }
            shard_range(n, k, of)
        }
    };
    let dir = out_dir(
        a.out.as_deref(),
        common.output_dir.as_deref(),
        &a.config,
        &common.source.text,
        Command::Sweep,
    )?;
    let total = range.len() * sweep.mode.directions().len();
    let session = match Session::open(
        &dir,
        &cfg.identity((range.start, range.end)),
        total,
        a.resume,
        a.quiet,
        resume_command(a, &dir),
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
    let writer = PartialWriter::create_with(&stage, cfg.clock(), common.poincare)?;
    for p in &session.done {
        writer.record(p);
    }
    let pb = Progress::new(total as u64, session.done.len() as u64, a.quiet, "points");
    let t0 = Instant::now();
    let part = Part {
        range: range.clone(),
        done: session.done.clone(),
    };
    let run = run_config_part(cfg.run, sweep, part, &|p| {
        writer.record(p);
        session.record(p);
        pb.inc();
    })
    .map_err(|e| session.bad_input(e))?;
    pb.finish();
    let result = run.result;
    session.finish_journal()?;
    let wall = t0.elapsed().as_secs_f64();
    let shard = a.shard.map(|(k, of)| (k, of, range.clone()));
    let totals = write_set(
        &stage,
        &cfg,
        &result,
        run.kernel,
        wall,
        a.quiet,
        shard,
        Some(writer),
    )
    .map_err(|e| session.failed_run(e))?;
    if a.shard.is_some() {
        session.keep_journal()?;
    }
    session.commit()?;
    if !a.quiet {
        let ig = &cfg.run.integrator;
        eprintln!(
            "sweep{}: {} over {}, mode {}, {}: {} points ({} periodic, {} not periodic, {} \
             diverged, {} failed){}; {}; kernel {}; {wall:.2} s -> {}",
            a.shard
                .map_or_else(String::new, |(k, of)| format!(" shard {k}/{of}")),
            sweep.parameter,
            sweep.grid,
            sweep.mode,
            ig.method.name(),
            totals.points,
            totals.periodic,
            totals.not_periodic,
            totals.diverged,
            totals.failed,
            if cfg.run.lyapunov.is_some() {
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
        return Err(Failure::Run(anyhow!(
            "every point of the sweep failed ({} diverged, {} failed otherwise); the reasons are \
             in {}",
            totals.diverged,
            totals.failed,
            dir.join("summary.csv").display()
        )));
    }
    Ok(())
}

/// The command that continues this run.
fn resume_command(a: &SweepArgs, dir: &Path) -> String {
    let mut s = String::from("yawdyn");
    for o in crate::override_texts() {
        s.push_str(&format!(" --set '{o}'"));
    }
    s.push_str(&format!(
        " sweep {} --out {}",
        a.config.display(),
        dir.display()
    ));
    if let Some((k, of)) = a.shard {
        s.push_str(&format!(" --shard {k}/{of}"));
    }
    s.push_str(" --resume");
    s
}

/// Writes the final set of a sweep (or a shard, with its manifest) into `dir` (the staging
/// folder): `summary.csv` and `poincare.csv` (from `tables`, the rows recorded while the sweep
/// ran, or formatted from `result`), the figures (drawn while the tables are written),
/// `run.toml`. Returns the totals.
#[allow(clippy::too_many_arguments)]
pub fn write_set(
    dir: &Path,
    cfg: &Loaded<'_>,
    result: &SweepResult,
    kernel: &'static str,
    wall: f64,
    quiet: bool,
    shard: Option<(usize, usize, std::ops::Range<usize>)>,
    tables: Option<PartialWriter>,
) -> Result<Totals, Failure> {
    let (spec, sweep, common) = (cfg.run, cfg.sweep, &cfg.spec.common);
    let clock = cfg.clock();
    let write_tables = || match tables {
        Some(w) => w.finish(result),
        None => yawdyn::output::sweep::write_final_with(dir, result, &clock, common.poincare),
    };
    let figures = || -> Result<(), Failure> {
        if shard.is_some() {
            return Ok(());
        }
        #[cfg(feature = "plot")]
        for f in figure_formats(&common.figures, quiet) {
            use yawdyn::figures::sweep::PlotOptions;
            let opts = PlotOptions {
                param_label: sweep.parameter.label().into(),
                title: common.title.clone(),
                ..PlotOptions::default()
            };
            yawdyn::figures::sweep::draw_all(dir, f.extension(), result, &opts)?;
        }
        #[cfg(not(feature = "plot"))]
        figure_formats(&common.figures, quiet);
        Ok(())
    };
    let (tables, figures) = rayon::join(write_tables, figures);
    tables?;
    figures?;
    let totals = Totals::of(result);
    let p = spec.model.duffing();
    let ig = &spec.integrator;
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
        lyapunov: spec.lyapunov.as_ref().map(LyapunovRecord::of),
    };
    if let Some((k, of, r)) = &shard {
        let m = Manifest {
            shard: ShardInfo {
                index: *k,
                count: *of,
                first: r.start,
                end: r.end,
                grid_points: sweep.grid.len(),
                mode: sweep.mode.name().into(),
                version: FULL_VERSION.into(),
                config_hash: cfg.text.hash(),
                kernel: kernel.into(),
                config: cfg.config.display().to_string(),
                config_abs: std::path::absolute(cfg.config)
                    .unwrap_or_else(|_| cfg.config.to_path_buf())
                    .display()
                    .to_string(),
                overrides: cfg.text.overrides.clone(),
            },
            totals: toml::Table::try_from(&totals).unwrap_or_default(),
        };
        yawdyn::output::write_atomic(&dir.join(MANIFEST_FILE), m.to_toml().as_bytes())?;
    }
    let mut producer = Producer::new("sweep", cfg.config);
    producer.config_hash = Some(cfg.text.hash());
    RunRecord {
        producer,
        resolved,
        results: Results {
            totals: totals.clone(),
        },
        config: cfg.text.clone(),
        machine: Machine::here(wall, Some(kernel)),
    }
    .write(dir)?;
    Ok(totals)
}
