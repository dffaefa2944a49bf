//! `yawdyn reproduce`: every run of the manifest (`configs/reproduce.toml`), one folder
//! each, then `report.md`, `report.html` and `run.toml`.
//!
//! Each run is the command's own body (`cmd_sweep::run`, `cmd_hbm::run`, ...) on its config
//! with the item's `--set` overrides, writing into `DIR/<item>/` exactly what the command
//! writes alone. Independent runs go in parallel (rayon); each output depends only on its
//! config, so the folders and the report are the same bytes whatever the order.

use crate::{Failure, input};
use clap::Args;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeSet;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;
use yawdyn::config::{self, Override};
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::reproduce::report::{self, HTML_FILE, MARKDOWN_FILE};
use yawdyn::reproduce::{Item, ItemCommand};
use yawdyn::run::reproduce::{LoadedManifest, load_manifest, sea_state_csv};

/// The default manifest, relative to the working directory (the repository root).
pub const DEFAULT_MANIFEST: &str = "configs/reproduce.toml";

/// `yawdyn reproduce`.
#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output directory (default out/reproduce): one folder per run, report.md, report.html,
    /// run.toml.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Only these sections or runs, comma-separated (table2, fig6, fig6b, fig8-0.633, ...);
    /// the runs a selected check compares against are added.
    #[arg(long, value_delimiter = ',', value_name = "NAMES")]
    pub only: Option<Vec<String>>,
    /// The manifest: the paper's printed values and claims, and the runs that check them.
    #[arg(long, default_value = DEFAULT_MANIFEST, value_name = "FILE")]
    pub manifest: PathBuf,
    /// Reduced runs for testing: each run's `quick` overrides (fewer sweep points, shorter
    /// transients). The verdicts are then those of the reduced runs, not the paper's.
    #[arg(long)]
    pub quick: bool,
    /// No progress bars, no summary line; only errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// One selected run, checked before any work.
struct Job<'a> {
    item: &'a Item,
    config: PathBuf,
    overrides: Vec<Override>,
    dir: PathBuf,
}

#[derive(Serialize)]
struct Resolved {
    manifest: String,
    only: Option<Vec<String>>,
    quick: bool,
    runs: Vec<ResolvedRun>,
}

#[derive(Serialize)]
struct ResolvedRun {
    name: String,
    command: &'static str,
    config: String,
    overrides: Vec<String>,
}

#[derive(Serialize)]
struct Results {
    verdicts: Totals,
}

#[derive(Serialize)]
struct Totals {
    sections: usize,
    rows: usize,
    reproduced: usize,
    after_erratum: usize,
    not_reproduced: usize,
    failed_runs: Vec<String>,
}

fn config_command(c: ItemCommand) -> config::Command {
    match c {
        ItemCommand::Params | ItemCommand::SeaStates => config::Command::Params,
        ItemCommand::Turn => config::Command::Turn,
        ItemCommand::Hbm => config::Command::Hbm,
        ItemCommand::Sweep => config::Command::Sweep,
        ItemCommand::Simulate => config::Command::Simulate,
    }
}

fn prepare<'a>(
    manifest: &'a LoadedManifest,
    selected: &BTreeSet<String>,
    dir: &Path,
    quick: bool,
) -> Result<Vec<Job<'a>>, Failure> {
    let mut jobs = Vec::new();
    for (_, item) in manifest.manifest.items() {
        if !selected.contains(&item.name) {
            continue;
        }
        let texts = item
            .set
            .iter()
            .chain(quick.then_some(&item.quick).into_iter().flatten());
        let overrides = texts
            .map(|s| {
                Override::parse(s).map_err(|e| {
                    input(anyhow::anyhow!(
                        "{}: item `{}`: --set {e}",
                        manifest.path.display(),
                        item.name
                    ))
                })
            })
            .collect::<Result<Vec<_>, _>>()?;
        let config = manifest.config_path(&item.config);
        // Every config is loaded (and so validated) before any run starts.
        crate::load_config_with(&config, config_command(item.command), &overrides).map_err(
            |e| match e {
                Failure::Input(e) => input(e.context(format!("reproduce item `{}`", item.name))),
                other => other,
            },
        )?;
        jobs.push(Job {
            item,
            config,
            overrides,
            dir: dir.join(&item.name),
        });
    }
    Ok(jobs)
}

/// The file an item with `overlay` gets: its sweeps' `summary.csv` rows, joined.
const OVERLAY_FILE: &str = "overlay_summary.csv";

/// Joins the `summary.csv` of each sweep of `job.item.overlay` (one header) into
/// `job.dir/overlay_summary.csv`; `None` when the item has no overlay.
fn join_overlay(job: &Job, root: &Path) -> Result<Option<PathBuf>, Failure> {
    if job.item.overlay.is_empty() {
        return Ok(None);
    }
    let mut out = String::new();
    for (k, o) in job.item.overlay.iter().enumerate() {
        let text = std::fs::read_to_string(root.join(o).join("summary.csv"))
            .map_err(|e| Failure::Run(anyhow::anyhow!("{o}/summary.csv: {e}")))?;
        let mut lines = text.lines();
        let header = lines.next().unwrap_or_default();
        if k == 0 {
            out.push_str(header);
            out.push('\n');
        }
        for l in lines {
            out.push_str(l);
            out.push('\n');
        }
    }
    let path = job.dir.join(OVERLAY_FILE);
    yawdyn::output::write_atomic(&path, out.as_bytes())?;
    Ok(Some(path))
}

fn run_job(job: &Job, root: &Path) -> Result<(), Failure> {
    yawdyn::output::prepare_dir(&job.dir)?;
    let overlay = join_overlay(job, root)?;
    let out = Some(job.dir.clone());
    let config = job.config.clone();
    crate::with_overrides(job.overrides.clone(), || match job.item.command {
        ItemCommand::Params | ItemCommand::SeaStates => {
            let a = crate::args::ParamsArgs {
                config,
                kp: None,
                kd: None,
                corrected_t3: false,
                sea_states: false,
                csv: false,
                out: None,
            };
            if job.item.command == ItemCommand::Params {
                let mut text = crate::cmd_params::chain_json(&a)?;
                text.push('\n');
                yawdyn::output::write_atomic(&job.dir.join("params.json"), text.as_bytes())?;
            } else {
                let (_, rows) = crate::cmd_params::sea_state_rows(&a)?;
                yawdyn::output::write_atomic(
                    &job.dir.join(crate::cmd_params::SEA_STATES_FILE),
                    &sea_state_csv(&rows),
                )?;
            }
            Ok(())
        }
        ItemCommand::Turn => {
            crate::cmd_turn::run(&crate::cmd_turn::TurnArgs {
                config,
                out,
                quiet: true,
            })?;
            #[cfg(feature = "plot")]
            h_comparison(&job.dir)?;
            Ok(())
        }
        ItemCommand::Hbm => crate::cmd_hbm::run(&crate::cmd_hbm::HbmArgs {
            config,
            out,
            overlay,
            quiet: true,
        }),
        ItemCommand::Sweep => crate::cmd_sweep::run(&crate::cmd_sweep::SweepArgs {
            config,
            out,
            quiet: true,
            resume: false,
            shard: None,
        }),
        ItemCommand::Simulate => crate::cmd_simulate::run(&crate::args::SimulateArgs {
            config,
            out,
            quiet: true,
            from_sweep: None,
            point: None,
        }),
    })
}

/// Fig 2 beside Eq 12: the turn's fitted H(r) and the paper's printed one over its steady
/// turns, `h_printed_vs_fit.png` in the turn's folder (read from its `fit_points.csv` and
/// `run.toml`, as a reader would).
#[cfg(feature = "plot")]
fn h_comparison(dir: &Path) -> Result<(), Failure> {
    use yawdyn::figures::abkowitz::{H_COMPARISON_FILE, h_printed_vs_fit};
    use yawdyn::ship::ManeuveringCurve;
    let bad = |m: String| Failure::Run(anyhow::anyhow!("{}: {m}", dir.display()));
    let record: toml::Table = std::fs::read_to_string(dir.join("run.toml"))?
        .parse()
        .map_err(|e| bad(format!("run.toml: {e}")))?;
    let coef = |k: &str| {
        record
            .get("fit")
            .and_then(|f| f.get(k))
            .and_then(toml::Value::as_float)
            .ok_or_else(|| bad(format!("run.toml has no fit.{k}")))
    };
    let fit = ManeuveringCurve {
        a: coef("a")?,
        b: coef("b")?,
        c: coef("c")?,
        d: coef("d")?,
    };
    let mut turns = Vec::new();
    let mut r = csv::Reader::from_path(dir.join("fit_points.csv"))
        .map_err(|e| bad(format!("fit_points.csv: {e}")))?;
    for rec in r.records() {
        let rec = rec.map_err(|e| bad(format!("fit_points.csv: {e}")))?;
        let num = |i: usize| rec.get(i).and_then(|c| c.parse::<f64>().ok());
        if let (Some(x), Some(y)) = (num(0), num(1)) {
            turns.push((x, y));
        }
    }
    h_printed_vs_fit(
        &dir.join(format!("{H_COMPARISON_FILE}.png")),
        &turns,
        &fit,
        &ManeuveringCurve::PAPER,
        "Fig 2: H(r), least-squares fit and the paper's printed Eq 12",
    )?;
    Ok(())
}

fn bars(jobs: &[Job], quiet: bool) -> (MultiProgress, Vec<ProgressBar>) {
    let visible = !quiet && std::io::stderr().is_terminal();
    let mp = MultiProgress::with_draw_target(if visible {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    });
    let width = jobs.iter().map(|j| j.item.name.len()).max().unwrap_or(0);
    let style = ProgressStyle::with_template("{spinner} [{elapsed_precise}] {prefix} {msg}")
        .unwrap_or_else(|_| ProgressStyle::default_spinner());
    let bars = jobs
        .iter()
        .map(|j| {
            let pb = mp.add(ProgressBar::new_spinner());
            pb.set_style(style.clone());
            pb.set_prefix(format!("{:<width$}", j.item.name));
            pb.set_message(format!(
                "waiting: yawdyn {} {}",
                j.item.command.name(),
                j.config.display()
            ));
            pb
        })
        .collect();
    (mp, bars)
}

pub fn run(a: &ReproduceArgs) -> Result<(), Failure> {
    let t0 = Instant::now();
    let loaded = load_manifest(&a.manifest).map_err(input)?;
    let selected = loaded.manifest.select(a.only.as_deref()).map_err(input)?;
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/reproduce"));
    yawdyn::output::prepare_dir(&dir).map_err(input)?;
    let jobs = prepare(&loaded, &selected, &dir, a.quick)?;

    let (_mp, bars) = bars(&jobs, a.quiet);
    let plain = !a.quiet && !std::io::stderr().is_terminal();
    let n = jobs.len();
    // Items that draw other items' results (`overlay`) run after the others.
    let run_one = |(job, pb): (&Job, &ProgressBar)| {
        pb.enable_steady_tick(std::time::Duration::from_millis(200));
        pb.set_message(format!(
            "running: yawdyn {} {}",
            job.item.command.name(),
            job.config.display()
        ));
        let t = Instant::now();
        let r = run_job(job, &dir).map_err(|e| match e {
            Failure::Input(e) | Failure::Run(e) => format!("{e:#}"),
        });
        let secs = t.elapsed().as_secs_f64();
        let msg = match &r {
            Ok(()) => format!("done in {secs:.2} s"),
            Err(e) => format!("FAILED: {e}"),
        };
        if plain {
            eprintln!("reproduce: {} {msg}", job.item.name);
        }
        pb.finish_with_message(msg);
        r
    };
    let mut outcomes: Vec<Option<Result<(), String>>> = vec![None; n];
    for phase in [false, true] {
        let done: Vec<(usize, Result<(), String>)> = jobs
            .par_iter()
            .zip(bars.par_iter())
            .enumerate()
            .filter(|(_, (j, _))| j.item.overlay.is_empty() != phase)
            .map(|(i, jb)| (i, run_one(jb)))
            .collect();
        for (i, r) in done {
            outcomes[i] = Some(r);
        }
    }
    let outcomes: Vec<Result<(), String>> = outcomes
        .into_iter()
        .map(|o| o.unwrap_or_else(|| Err("not run".into())))
        .collect();
    let failed: Vec<String> = jobs
        .iter()
        .zip(&outcomes)
        .filter_map(|(j, o)| o.as_ref().err().map(|e| format!("{}: {e}", j.item.name)))
        .collect();

    let report = yawdyn::reproduce::evaluate(&loaded.resolved(), &selected, &dir);
    yawdyn::output::write_atomic(
        &dir.join(MARKDOWN_FILE),
        report::markdown(&report).as_bytes(),
    )?;
    let html = report::html(&report, &dir).map_err(|e| Failure::Run(e.into()))?;
    yawdyn::output::write_atomic(&dir.join(HTML_FILE), html.as_bytes())?;

    let (reproduced, after, not) = report::tally(
        report
            .sections
            .iter()
            .flat_map(yawdyn::reproduce::SectionReport::verdicts),
    );
    let totals = Totals {
        sections: report.sections.len(),
        rows: reproduced + after + not,
        reproduced,
        after_erratum: after,
        not_reproduced: not,
        failed_runs: jobs
            .iter()
            .zip(&outcomes)
            .filter(|(_, o)| o.is_err())
            .map(|(j, _)| j.item.name.clone())
            .collect(),
    };
    let resolved = Resolved {
        manifest: a.manifest.display().to_string(),
        only: a.only.clone(),
        quick: a.quick,
        runs: jobs
            .iter()
            .map(|j| ResolvedRun {
                name: j.item.name.clone(),
                command: j.item.command.name(),
                config: j.config.display().to_string(),
                overrides: j.overrides.iter().map(|o| o.text.clone()).collect(),
            })
            .collect(),
    };
    let config_text =
        ConfigText::new(&loaded.text, &crate::override_texts(), None).map_err(input)?;
    let wall = t0.elapsed().as_secs_f64();
    RunRecord {
        producer: Producer::new("reproduce", &a.manifest),
        resolved,
        results: Results { verdicts: totals },
        config: config_text,
        machine: Machine::here(wall, None),
    }
    .write(&dir)?;
    crate::cmd_common::set_written_dir(&dir);
    if !a.quiet {
        eprintln!(
            "reproduce: {n} runs, {} sections, {} rows: {reproduced} reproduced, {after} after \
             an erratum, {not} not reproduced; {wall:.1} s -> {}",
            report.sections.len(),
            reproduced + after + not,
            dir.join(MARKDOWN_FILE).display()
        );
    }
    if !failed.is_empty() {
        return Err(Failure::Run(anyhow::anyhow!(
            "{} of {n} runs failed (their rows say `cannot read`): {}",
            failed.len(),
            failed.join("; ")
        )));
    }
    Ok(())
}
