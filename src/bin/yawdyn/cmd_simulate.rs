//! `yawdyn simulate`: one time integration and its CSVs, PNGs and `run.toml`.

use crate::args::SimulateArgs;
use crate::{Failure, input};
use anyhow::Context;
use serde::Serialize;
use std::path::Path;
use yawdyn::analysis::spectrum::{Spectrum, SpectrumOptions, power_spectrum_uniform};
use yawdyn::config::{Command, Common, RunSpec, Task};
use yawdyn::integrate::Method;
use yawdyn::output::record::Producer;
use yawdyn::output::{self, csv_bytes, num, write_atomic};
use yawdyn::run::simulate::{self, SimulateError, Simulation, equation_name};

pub fn run(a: &SimulateArgs) -> Result<(), Failure> {
    let loaded = crate::load_config(&a.config, Command::Simulate)?;
    let Task::Simulate { run: spec, omega } = &loaded.task else {
        unreachable!("a config loaded for simulate has a simulate task")
    };
    let common = &loaded.common;
    let dir = common.output_dir(a.out.as_deref());
    output::create_dir(&dir).map_err(input)?;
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
    write_all(common, spec, &sim, &spectrum, &dir, &a.config)?;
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

/// Dimensional columns of a ship-derived run: (seconds per unit t, r' from y).
struct Dimensional<'a> {
    seconds_per_t: f64,
    time_unit_s: f64,
    reduced: &'a yawdyn::ship::Reduced,
}

impl Dimensional<'_> {
    fn r_rad_s(&self, y: f64) -> f64 {
        self.reduced.r_from_y(y) / self.time_unit_s
    }
}

fn write_all(
    common: &Common,
    spec: &RunSpec,
    sim: &Simulation,
    spectrum: &Spectrum,
    dir: &Path,
    config_path: &Path,
) -> Result<(), Failure> {
    let dim = spec.model.ship().map(|s| Dimensional {
        seconds_per_t: s.ship.time_unit_s() / s.chain.duffing.omega,
        time_unit_s: s.ship.time_unit_s(),
        reduced: &s.chain.reduced,
    });
    let mut header = vec!["t", "y", "ydot"];
    if dim.is_some() {
        header.extend(["t_s", "r_rad_s", "r_deg_s"]);
    }
    let rows = sim.samples.iter().map(|(t, x)| {
        let mut r = vec![num(*t), num(x[0]), num(x[1])];
        if let Some(d) = &dim {
            let rr = d.r_rad_s(x[0]);
            r.extend([num(t * d.seconds_per_t), num(rr), num(rr.to_degrees())]);
        }
        r
    });
    write_atomic(&dir.join("timeseries.csv"), &csv_bytes(&header, rows))?;

    let mut header = vec!["n", "t", "y", "ydot"];
    if dim.is_some() {
        header.extend(["t_s", "r_rad_s", "r_deg_s"]);
    }
    let n0 = spec.time.transient_periods;
    let rows = sim.poincare.iter().enumerate().map(|(k, (t, x))| {
        let mut r = vec![(n0 + k as u64).to_string(), num(*t), num(x[0]), num(x[1])];
        if let Some(d) = &dim {
            let rr = d.r_rad_s(x[0]);
            r.extend([num(t * d.seconds_per_t), num(rr), num(rr.to_degrees())]);
        }
        r
    });
    write_atomic(&dir.join("poincare.csv"), &csv_bytes(&header, rows))?;

    let rows = (0..spectrum.len()).map(|i| {
        vec![
            num(spectrum.omega[i]),
            num(spectrum.ratio[i]),
            num(spectrum.power[i]),
        ]
    });
    write_atomic(
        &dir.join("spectrum.csv"),
        &csv_bytes(&["omega", "omega_over_Omega", "power"], rows),
    )?;

    write_atomic(
        &dir.join("run.toml"),
        run_record(common, spec, sim, config_path)?.as_bytes(),
    )?;
    if common.png {
        crate::figures::simulate(common, sim, spectrum, dir)?;
    }
    Ok(())
}

#[derive(Serialize)]
struct Record<'a> {
    producer: Producer,
    resolved: Resolved<'a>,
    stats: yawdyn::integrate::Stats,
    config: ConfigText,
}

#[derive(Serialize)]
struct Resolved<'a> {
    title: &'a str,
    equation: &'static str,
    model: &'static str,
    gamma: f64,
    alpha1: f64,
    alpha2: f64,
    delta: f64,
    #[serde(rename = "F")]
    forcing: f64,
    omega: f64,
    method: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    steps_per_period: Option<u64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    rtol: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    atol: Option<f64>,
    initial: [f64; 2],
    transient_periods: u64,
    record_periods: u64,
    samples_per_period: u64,
    poincare_points: usize,
}

#[derive(Serialize)]
struct ConfigText {
    text: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    ship_file: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    ship_text: Option<String>,
}

fn run_record(
    common: &Common,
    spec: &RunSpec,
    sim: &Simulation,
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
    let rec = Record {
        producer: Producer::new("simulate", config_path),
        resolved: Resolved {
            title: &common.title,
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
        stats: sim.stats,
        config: ConfigText {
            text: common.source.text.clone(),
            ship_file: ship_file.map(|f| f.display().to_string()),
            ship_text,
        },
    };
    Ok(yawdyn::output::record::to_toml(&rec).context("serializing run.toml")?)
}
