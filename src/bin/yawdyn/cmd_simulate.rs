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
use yawdyn::output::lyapunov::{LYAPUNOV_FILE, LyapunovSummary, lyapunov_csv};
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::output::simulate::{
    Dimensional, Resolved, Results, SeaRecord, Tables, write_ship_tables, write_tables,
};
use yawdyn::run::simulate::{self, SimulateError, equation_name};

pub fn run(a: &SimulateArgs) -> Result<(), Failure> {
    let extra = match (&a.from_sweep, a.point) {
        (Some(dir), Some(n)) => from_sweep(dir, n)?,
        _ => Vec::new(),
    };
    let loaded = crate::load_config_with(&a.config, config::Command::Simulate, &extra)?;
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
    if spec.equation == config::raw::Equation::Abkowitz {
        return ship(a, &loaded, *omega, &dir, config_text, t0);
    }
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

    let sea = simulate::sea_response(spec, &sim).map_err(|e| Failure::Run(e.into()))?;
    let dim = spec.model.ship().map(|s| Dimensional {
        seconds_per_t: s.ship.time_unit_s() / s.chain.duffing.omega,
        time_unit_s: s.ship.time_unit_s(),
        reduced: &s.chain.reduced,
    });
    write_tables(
        &dir,
        &Tables {
            omega: sim.omega,
            first_period: spec.time.transient_periods,
            samples: &sim.samples,
            poincare: &sim.poincare,
            spectrum: &spectrum,
            dim: dim.as_ref(),
            sea: sea.as_ref(),
        },
    )?;
    let seconds_per_t = dim.as_ref().map(|d| d.seconds_per_t);
    let lyapunov = match (&sim.lyapunov, spec.lyapunov) {
        (Some(ex), Some(opts)) => {
            yawdyn::output::write_atomic(
                &dir.join(LYAPUNOV_FILE),
                &lyapunov_csv(&ex.running_eq17(), seconds_per_t),
            )?;
            Some(LyapunovSummary::new(&ex.eq17(), seconds_per_t, &opts))
        }
        _ => {
            // No stale exponents of an earlier run beside this run's tables.
            let stale = dir.join(LYAPUNOV_FILE);
            if stale.exists() {
                std::fs::remove_file(&stale)
                    .with_context(|| format!("removing {}", stale.display()))?;
            }
            None
        }
    };
    #[cfg(feature = "plot")]
    yawdyn::figures::simulate::simulate(
        &dir,
        &figure_formats(&common.figures, a.quiet),
        &common.title,
        sim.omega,
        figure_forcing(spec),
        &sim.samples,
        &sim.poincare,
        &spectrum,
    )?;
    #[cfg(feature = "plot")]
    if let Some(r) = &sea {
        yawdyn::figures::simulate::sea(
            &dir,
            &figure_formats(&common.figures, true),
            &common.title,
            r,
            false,
        )?;
    }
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
        results: Results {
            stats: sim.stats,
            lyapunov,
            sea: sea.as_ref().map(SeaRecord::new),
        },
        config: config_text,
        machine: Machine::here(t0.elapsed().as_secs_f64(), None),
    }
    .write(&dir)?;
    if !a.quiet {
        let lyap = lyapunov.map_or(String::new(), |l| {
            format!(
                "; lambda1 = {:.6} +- {:.1e}, lambda2 = {:.6} +- {:.1e}, lambda1 + lambda2 + \
                 gamma = {:.1e}",
                l.lambda1, l.lambda1_stderr, l.lambda2, l.lambda2_stderr, l.lambda_sum_plus_gamma
            )
        });
        eprintln!(
            "simulate: {} with {} at Omega = {}: {} ({} Poincare points){lyap} -> {}",
            equation_name(sim.equation),
            sim.method,
            sim.omega,
            sim.stats,
            sim.poincare.len(),
            dir.display()
        );
        if let Some(r) = &sea {
            eprintln!("simulate: sea: {}", sea_summary(r));
        }
    }
    Ok(())
}

/// `equation = "abkowitz"`: the Abkowitz ship's run, its tables, figures and `run.toml` (no
/// Poincaré points or Lyapunov exponents: stale ones of another equation are removed).
fn ship(
    a: &SimulateArgs,
    loaded: &config::Spec,
    omega: f64,
    dir: &std::path::Path,
    config_text: ConfigText,
    t0: Instant,
) -> Result<(), Failure> {
    let Task::Simulate { run: spec, .. } = &loaded.task else {
        unreachable!("a config loaded for simulate has a simulate task")
    };
    let common = &loaded.common;
    let sim = simulate::run_ship(spec, omega).map_err(|e| Failure::Run(e.into()))?;
    let n = sim.samples.len().saturating_sub(1);
    let r: Vec<f64> = sim.samples[..n].iter().map(|s| s.x[2]).collect();
    let dt = sim.period / spec.time.samples_per_period as f64;
    let spectrum = power_spectrum_uniform(&r, dt, sim.omega_bar, &SpectrumOptions::default())
        .context("power spectrum of the recorded window")?;
    let sea = simulate::ship_sea_response(spec, &sim).map_err(|e| Failure::Run(e.into()))?;
    write_ship_tables(dir, &sim.samples, sim.time_unit_s, &spectrum, sea.as_ref())?;
    for name in [yawdyn::output::sweep::POINCARE_FILE, LYAPUNOV_FILE] {
        let stale = dir.join(name);
        if stale.exists() {
            std::fs::remove_file(&stale)
                .with_context(|| format!("removing {}", stale.display()))?;
        }
    }
    #[cfg(feature = "plot")]
    {
        let formats = figure_formats(&common.figures, a.quiet);
        yawdyn::figures::simulate::ship(
            dir,
            &formats,
            &common.title,
            sim.omega,
            figure_forcing(spec),
            sim.period,
            sim.time_unit_s,
            &sim.samples,
            &spectrum,
        )?;
        if let Some(r) = &sea {
            yawdyn::figures::simulate::sea(dir, &formats, &common.title, r, true)?;
        }
    }
    #[cfg(not(feature = "plot"))]
    figure_formats(&common.figures, a.quiet);
    let p = spec.model.duffing();
    let ig = &spec.integrator;
    let adaptive = ig.method != Method::Rk4;
    RunRecord {
        producer: Producer::new("simulate", &a.config),
        resolved: Resolved {
            title: common.title.clone(),
            equation: "abkowitz",
            model: "ship",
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
            poincare_points: 0,
        },
        results: Results {
            stats: sim.stats,
            lyapunov: None,
            sea: sea.as_ref().map(SeaRecord::new),
        },
        config: config_text,
        machine: Machine::here(t0.elapsed().as_secs_f64(), None),
    }
    .write(dir)?;
    if !a.quiet {
        eprintln!(
            "simulate: abkowitz with {} at Omega = {} (Omega_bar = {} per L/U): {} -> {}",
            sim.method,
            sim.omega,
            sim.omega_bar,
            sim.stats,
            dir.display()
        );
        if let Some(r) = &sea {
            eprintln!("simulate: sea: {}", sea_summary(r));
        }
    }
    Ok(())
}

/// Periodic forcing, or an irregular sea (`[wave] spectrum` other than `regular`): no
/// Poincaré points in its figures.
#[cfg(feature = "plot")]
fn figure_forcing(spec: &yawdyn::config::RunSpec) -> yawdyn::figures::simulate::Forcing {
    use yawdyn::figures::simulate::Forcing;
    if spec.sea.as_ref().is_some_and(|s| s.is_irregular()) {
        Forcing::Irregular
    } else {
        Forcing::Periodic
    }
}

/// The sea statistics of the summary: per variable the mean, RMS, significant amplitude,
/// maximum |value|, zero-up-crossing period and the fraction above the threshold.
fn sea_summary(r: &yawdyn::run::simulate::SeaResponse) -> String {
    let g = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{v:.4}"));
    r.stats
        .iter()
        .filter(|v| v.variable != "wave_moment_F" && v.variable != "wave_moment")
        .map(|v| {
            let s = &v.stats;
            let mut t = format!(
                "{} mean {:.4} rms {:.4} a1/3 {} max|.| {:.4} Tz {} s",
                v.variable,
                s.mean,
                s.rms,
                g(s.significant_amplitude),
                s.max_abs,
                g(s.zero_upcrossing_period)
            );
            if let (Some(c), Some(f)) = (s.threshold, s.fraction_abs_above) {
                t.push_str(&format!(" |.|>{c}: {:.2} %", 100.0 * f));
            }
            t
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The overrides that make a run config's `simulate` integrate point `n` of the sweep in `dir`:
/// the swept parameter at its grid value (by index, as the sweep computed it), the sweep's time
/// span and initial state. Only independent sweeps: a follow-mode point starts from its
/// neighbour's final state, which the sweep does not record.
fn from_sweep(dir: &std::path::Path, n: usize) -> Result<Vec<config::Override>, Failure> {
    use yawdyn::sweep::{Grid, SweepParameter};
    let bad = |m: String| input(anyhow::anyhow!("--from-sweep {}: {m}", dir.display()));
    let path = dir.join("run.toml");
    let text = std::fs::read_to_string(&path)
        .map_err(|e| bad(format!("cannot read {}: {e}", path.display())))?;
    let rec: toml::Table = text
        .parse()
        .map_err(|e| bad(format!("{} is not a run record: {e}", path.display())))?;
    let command = rec
        .get("producer")
        .and_then(|p| p.get("command"))
        .and_then(|c| c.as_str());
    let r = rec
        .get("resolved")
        .and_then(|r| r.as_table())
        .filter(|_| command == Some("sweep"))
        .ok_or_else(|| bad("not the output folder of `yawdyn sweep`".into()))?;
    let mode = r.get("mode").and_then(|m| m.as_str()).unwrap_or("");
    if mode != "independent" {
        return Err(bad(format!(
            "the sweep ran in mode \"{mode}\": a follow-mode point starts from its neighbour's \
             final state, which is not recorded; rerun the point from an independent sweep"
        )));
    }
    let grid = match (r.get("range").and_then(|v| v.as_array()), r.get("values")) {
        (Some(range), _) => {
            let x = |i: usize| range.get(i).and_then(|v| v.as_float());
            let points = r.get("points").and_then(|v| v.as_integer()).unwrap_or(0);
            Grid::range(
                x(0).unwrap_or(f64::NAN),
                x(1).unwrap_or(f64::NAN),
                points.max(0) as usize,
            )
            .map_err(|e| bad(e.to_string()))?
        }
        (None, Some(toml::Value::Array(v))) => {
            Grid::list(v.iter().filter_map(|x| x.as_float()).collect())
                .map_err(|e| bad(e.to_string()))?
        }
        _ => return Err(bad("run.toml has no grid (range or values)".into())),
    };
    if n >= grid.len() {
        return Err(bad(format!(
            "--point {n} is out of range: the sweep has points 0..={}",
            grid.len() - 1
        )));
    }
    let name = r.get("parameter").and_then(|p| p.as_str()).unwrap_or("");
    let parameter: SweepParameter = name.parse().map_err(|e| bad(format!("{e}")))?;
    let ship = r.get("model").and_then(|m| m.as_str()) == Some("ship");
    let key = match parameter {
        SweepParameter::Omega => "forcing.omega",
        SweepParameter::Forcing if ship => "wave.F",
        SweepParameter::Forcing => "duffing.F",
        SweepParameter::Gamma => "duffing.gamma",
        SweepParameter::Alpha1 => "duffing.alpha1",
        SweepParameter::Alpha2 => "duffing.alpha2",
        SweepParameter::Delta => "duffing.delta",
        SweepParameter::Kp => "autopilot.kp",
        SweepParameter::Kd => "autopilot.kd",
        SweepParameter::WaveAmplitude => "wave.f",
        SweepParameter::WaveHeight => "wave.wave_height_m",
    };
    let initial = r.get("initial").and_then(|v| v.as_array());
    let y0 = |i: usize| initial.and_then(|a| a.get(i)).and_then(|v| v.as_float());
    let mut sets: Vec<(String, toml::Value)> =
        vec![(key.into(), toml::Value::Float(grid.value(n)))];
    for k in ["transient_periods", "record_periods"] {
        if let Some(v) = r.get(k).and_then(|v| v.as_integer()) {
            sets.push((format!("time.{k}"), toml::Value::Integer(v)));
        }
    }
    for (i, k) in ["y", "ydot"].into_iter().enumerate() {
        if let Some(v) = y0(i) {
            sets.push((format!("initial.{k}"), toml::Value::Float(v)));
        }
    }
    Ok(sets
        .into_iter()
        .map(|(k, v)| config::Override {
            text: format!("{k}={v}"),
            key: k.split('.').map(String::from).collect(),
            value: v,
        })
        .collect())
}
