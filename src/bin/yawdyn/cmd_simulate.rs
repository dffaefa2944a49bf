//! `yawdyn simulate`: one time integration and its CSVs, figures and `run.toml`.

use crate::args::SimulateArgs;
use crate::cmd_common::{figure_formats, out_dir};
use crate::{Failure, input};
use anyhow::Context;
use std::time::Instant;
use yawdyn::analysis::spectrum::{SpectrumOptions, power_spectrum_uniform};
use yawdyn::config::{self, Task};
use yawdyn::integrate::Method;
use yawdyn::output::Command;
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::output::simulate::{Dimensional, Resolved, Results, write_tables};
use yawdyn::run::simulate::{self, SimulateError, equation_name};

pub fn run(a: &SimulateArgs) -> Result<(), Failure> {
    let loaded = crate::load_config(&a.config, config::Command::Simulate)?;
    let Task::Simulate { run: spec, omega } = &loaded.task else {
        unreachable!("a config loaded for simulate has a simulate task")
    };
    let common = &loaded.common;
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
        Command::Simulate,
    )?;
    let t0 = Instant::now();
    let sim = simulate::run(spec, *omega).map_err(|e| match e {
        SimulateError::NotShipDerived(_) => input(e),
        other => Failure::Run(other.into()),
    })?;
    // The spectrum of the recorded window (whole periods: drop the closing sample).
    let n = sim.samples.len().saturating_sub(1);
    let y: Vec<f64> = sim.samples[..n].iter().map(|s| s.1[0]).collect();
    let dt = sim.period / spec.time.samples_per_period as f64;
    let spectrum = power_spectrum_uniform(&y, dt, sim.omega, &SpectrumOptions::default())
        .context("power spectrum of the recorded window")?;

    let dim = spec.model.ship().map(|s| Dimensional {
        seconds_per_t: s.ship.time_unit_s() / s.chain.duffing.omega,
        time_unit_s: s.ship.time_unit_s(),
        reduced: &s.chain.reduced,
    });
    write_tables(
        &dir,
        sim.omega,
        spec.time.transient_periods,
        &sim.samples,
        &sim.poincare,
        &spectrum,
        dim.as_ref(),
    )?;
    #[cfg(feature = "plot")]
    yawdyn::figures::simulate::simulate(
        &dir,
        &figure_formats(&common.figures, a.quiet),
        &common.title,
        sim.omega,
        &sim.samples,
        &sim.poincare,
        &spectrum,
    )?;
    #[cfg(not(feature = "plot"))]
    figure_formats(&common.figures, a.quiet);

    let p = spec.model.duffing();
    let ig = &spec.integrator;
    let adaptive = ig.method != Method::Rk4;
    RunRecord {
        producer: Producer::new("simulate", &a.config),
        resolved: Resolved {
            title: common.title.clone(),
            equation: equation_name(sim.equation),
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
            omega: sim.omega,
            method: sim.method,
            steps_per_period: (!adaptive).then_some(ig.steps_per_period),
            rtol: adaptive.then_some(ig.adaptive.rtol),
            atol: adaptive.then_some(ig.adaptive.atol),
            initial: spec.initial,
            transient_periods: spec.time.transient_periods,
            record_periods: spec.time.record_periods,
            samples_per_period: spec.time.samples_per_period,
            poincare_points: sim.poincare.len(),
        },
        results: Results { stats: sim.stats },
        config: config_text,
        machine: Machine::here(t0.elapsed().as_secs_f64(), None),
    }
    .write(&dir)?;
    if !a.quiet {
        eprintln!(
            "simulate: {} with {} at Omega = {}: {} ({} Poincare points) -> {}",
            equation_name(sim.equation),
            sim.method,
            sim.omega,
            sim.stats,
            sim.poincare.len(),
            dir.display()
        );
    }
    Ok(())
}
