//! `yawdyn sweep` on a config with `[monte_carlo]`: a Monte Carlo ensemble of simulations under
//! an irregular sea, its `members.csv`, `ensemble.csv`, `exceedance` figure and `run.toml`.

use crate::cmd_common::{figure_formats, out_dir};
use crate::cmd_sweep::SweepArgs;
use crate::progress::progress_bar;
use crate::{Failure, input};
use anyhow::anyhow;
use std::time::Instant;
use yawdyn::config::ensemble::Over;
#[cfg(feature = "plot")]
use yawdyn::config::ensemble::Variable;
use yawdyn::config::{Spec, Task};
use yawdyn::output::Command;
use yawdyn::output::ensemble::{
    EnsembleResolved, EnsembleResults, EnsembleTotals, MEMBERS_FILE, MembersWriter,
};
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::run::ensemble::run_ensemble;
use yawdyn::run::equation_name;

/// Runs the ensemble of `spec` (loaded for `sweep`, with an ensemble task).
pub fn run(a: &SweepArgs, spec: &Spec, overrides: &[String]) -> Result<(), Failure> {
    let Task::Ensemble { run, ensemble: e } = &spec.task else {
        unreachable!("called for an ensemble task")
    };
    if a.resume || a.shard.is_some() {
        return Err(input(anyhow!(
            "--resume and --shard apply to parameter sweeps ([sweep]); a [monte_carlo] \
             ensemble runs whole (its members are streamed to {MEMBERS_FILE}.partial)"
        )));
    }
    let common = &spec.common;
    let Some(base) = run.sea.as_deref() else {
        unreachable!("an ensemble is validated with its sea")
    };
    let ship_file = run.model.ship().and_then(|s| s.ship_file.clone());
    let config_text =
        ConfigText::new(&common.source.text, overrides, ship_file.as_deref()).map_err(input)?;
    let dir = out_dir(
        a.out.as_deref(),
        common.output_dir.as_deref(),
        &a.config,
        &common.source.text,
        Command::Sweep,
    )?;
    let variable = e.variable.name();
    let writer = MembersWriter::create(&dir, variable).map_err(input)?;
    let pb = progress_bar(e.total() as u64, a.quiet, "members");
    let t0 = Instant::now();
    let out = run_ensemble(run, e, &|r| {
        writer.record(r);
        pb.inc(1);
    });
    pb.finish_and_clear();
    writer.finish(&out.members, &out.values)?;
    let totals = EnsembleTotals::of(&out.members);

    #[cfg(feature = "plot")]
    for f in figure_formats(&common.figures, a.quiet) {
        use yawdyn::figures::ensemble::{EXCEEDANCE_FILE, ExceedanceFigure, exceedance};
        let (x_label, x): (&str, Vec<f64>) = match e.over {
            Some(Over::TpS) => (
                "peak period Tp (s)",
                out.values.iter().map(|v| v.tp_s).collect(),
            ),
            _ if base.is_irregular() => (
                "significant wave height Hs (m)",
                out.values.iter().map(|v| v.hs_m).collect(),
            ),
            _ => ("regular wave", vec![0.0]),
        };
        let (sym, unit) = match e.variable {
            Variable::Y => ("y", String::new()),
            Variable::RDegS => ("r", " deg/s".to_string()),
        };
        let fig = ExceedanceFigure {
            title: common.title.clone(),
            x_label: x_label.into(),
            x,
            values: &out.values,
            exceed_label: format!("P(max |{sym}| > {}{unit})", e.threshold),
            large_label: format!("P(large branch: a₁/₃ of {sym} > {}{unit})", e.large_branch),
            members: e.members,
        };
        exceedance(
            &dir.join(format!("{EXCEEDANCE_FILE}.{}", f.extension())),
            &fig,
        )?;
    }
    #[cfg(not(feature = "plot"))]
    figure_formats(&common.figures, a.quiet);

    let sea = base.sea.as_ref();
    let resolved = EnsembleResolved {
        title: common.title.clone(),
        model: if run.model.ship().is_some() {
            "ship"
        } else {
            "duffing"
        },
        equation: equation_name(run.equation),
        method: run.integrator.method.name(),
        spectrum: base.kind.name(),
        components: base.realisation.len(),
        hs_m: sea.map(|s| s.hs_m),
        tp_s: sea
            .and_then(|s| s.spectrum().ok())
            .map(|sp| sp.peak_period()),
        heading_deg: sea.map(|s| s.heading_deg),
        force_per_m: base.force_per_m,
        members: e.members,
        seed: e.seed,
        seed_rule: "member k: the (k+1)-th output of SplitMix64 started at seed, the same at \
                    every value",
        over: e.over.map(Over::name),
        values: e.values.clone(),
        variable,
        threshold: e.threshold,
        large_branch: e.large_branch,
        transient_periods: run.time.transient_periods,
        record_periods: run.time.record_periods,
        samples_per_period: run.time.samples_per_period,
        initial: run.initial,
    };
    let wall = t0.elapsed().as_secs_f64();
    RunRecord {
        producer: Producer::new("sweep", &a.config),
        resolved,
        results: EnsembleResults {
            totals: totals.clone(),
        },
        config: config_text,
        machine: Machine::here(wall, Some("reference")),
    }
    .write(&dir)?;
    if !a.quiet {
        eprintln!(
            "sweep: Monte Carlo ensemble, {} members ({} x {} value{}{}), {} {}: {} ok, {} \
             exceeded, {} on the large branch, {} diverged, {} failed; {}; {wall:.2} s -> {}",
            totals.members,
            e.members,
            e.value_count(),
            if e.value_count() == 1 { "" } else { "s" },
            e.over
                .map_or_else(String::new, |o| format!(" of {}", o.name())),
            equation_name(run.equation),
            run.integrator.method.name(),
            totals.ok,
            totals.exceeded,
            totals.large_branch,
            totals.diverged,
            totals.failed,
            totals.work,
            dir.display()
        );
    }
    if totals.all_failed() {
        return Err(Failure::Run(anyhow!(
            "every member of the ensemble failed ({} diverged, {} failed otherwise); the \
             reasons are in {}",
            totals.diverged,
            totals.failed,
            dir.join(MEMBERS_FILE).display()
        )));
    }
    Ok(())
}
