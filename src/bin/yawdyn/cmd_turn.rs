//! `yawdyn turn`: the steady-turn (spiral) curve of the Abkowitz model, its stability and folds,
//! and the H(r) fit — `spiral.csv`, `folds.csv`, `fit_points.csv`, `spiral.png`, `run.toml`.

use crate::{Failure, input};
use anyhow::Context;
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use yawdyn::abkowitz::{
    self, FitSampling, HFit, LinearLimit, ManeuveringFitError, Spiral, SteadyError, SteadyTurns,
    Units, maneuvering_fit, plot,
};
use yawdyn::config::{Command, Common, ShipData, Task, TurnSpec};
use yawdyn::continuation::ContinuationOptions;
use yawdyn::output::record::Producer;
use yawdyn::output::{self, csv_bytes, num, write_atomic};
use yawdyn::ship::{Nomoto, T3Convention};

/// `yawdyn turn`.
#[derive(Debug, Args)]
pub struct TurnArgs {
    /// A run config with [ship] (and optionally [turn]) or a ship file (configs/ships/*.toml).
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Bad input (exit 2) or a failed run (exit 1).
pub fn steady_failure(e: SteadyError) -> Failure {
    match e {
        SteadyError::RudderRange { .. }
        | SteadyError::BadGrid { .. }
        | SteadyError::NoneInRange { .. } => input(e),
        other => Failure::Run(other.into()),
    }
}

fn fit_failure(e: ManeuveringFitError) -> Failure {
    match e {
        ManeuveringFitError::Steady(s) => steady_failure(s),
        ManeuveringFitError::Model(m) => input(m),
        ManeuveringFitError::Fit(f) => Failure::Run(f.into()),
    }
}

/// Nomoto's K for the linear-limit check, and where it came from.
fn nomoto_k(spec: &ShipView<'_>, plant: &abkowitz::Abkowitz) -> (Option<f64>, &'static str) {
    match Nomoto::from_ship(&spec.ship.ship, T3Convention::Corrected) {
        Ok(n) => (Some(n.K), "Nomoto (Eq 27)"),
        // A directionally unstable ship has no positive T1, T2; Eq 27's K still exists.
        Err(_) => (plant.linear_gain(), "Eq 27 (the ship is not Nomoto-stable)"),
    }
}

pub fn run(a: &TurnArgs) -> Result<(), Failure> {
    let loaded = crate::load_config(&a.config, Command::Turn)?;
    let Task::Turn { ship, turn } = &loaded.task else {
        unreachable!("a config loaded for turn has its task")
    };
    let spec = ShipView {
        common: &loaded.common,
        ship,
        turn,
    };
    let plant = spec.plant()?;
    let t = spec.turn;
    let st = SteadyTurns::new(plant);
    let opts = ContinuationOptions {
        ds_max: t.ds_max,
        ds0: t.ds_max.min(0.01),
        ..ContinuationOptions::default()
    };
    let spiral = st
        .continuation(t.rudder_min, t.rudder_max, &opts)
        .map_err(steady_failure)?;
    let (fit, fit_pts) = maneuvering_fit(&plant, &t.fit).map_err(fit_failure)?;
    let (k, k_source) = nomoto_k(&spec, &plant);
    let limit = k.map(|k| fit.linear_limit(k));
    let dir = spec.common.output_dir(a.out.as_deref());
    output::create_dir(&dir).map_err(input)?;
    let units = Units::of(&plant);
    write_spiral(&dir, &spiral, &units)?;
    write_fit_points(&dir, &fit, &fit_pts)?;
    write_record(&dir, &spec, &a.config, &spiral, &fit, limit, k_source)?;
    if spec.common.png {
        let title = format!("Steady turns — {}", spec.common.title);
        plot::spiral_png(&dir.join("spiral.png"), &spiral, Some(&fit), &title)?;
    }
    if !a.quiet {
        let folds = if spiral.folds.is_empty() {
            "no folds".to_string()
        } else {
            let d: Vec<String> = spiral
                .folds
                .iter()
                .map(|f| format!("{:.4}", f.delta.to_degrees()))
                .collect();
            format!("folds at delta = {} deg", d.join(", "))
        };
        eprintln!(
            "turn: {} steady turns over delta = [{}, {}] deg, {folds}",
            spiral.points.len(),
            t.rudder_min.to_degrees(),
            t.rudder_max.to_degrees()
        );
        eprintln!(
            "turn: H(r) fit over |delta| <= {} deg ({} points): a = {:.5}, b = {:.3e}, c = {:.5}, \
             d = {:.3e}, rms residual {:.3e} rad",
            t.fit.max_rudder.to_degrees(),
            fit.n_points,
            fit.a,
            fit.b,
            fit.c,
            fit.d,
            fit.rms_residual
        );
        if let Some(l) = limit {
            eprintln!(
                "turn: linear limit: slope at r = 0 is a = {:.5}, 1/K = {:.5} ({k_source}); a K - 1 = {:+.3}",
                l.slope_at_zero, l.inverse_k, l.relative_error
            );
        }
        eprintln!("turn: -> {}", dir.display());
    }
    if !spiral.complete {
        return Err(Failure::Run(anyhow::anyhow!(
            "the steady-turn curve is incomplete ({}); the points found were written to {}",
            spiral.end,
            dir.join("spiral.csv").display()
        )));
    }
    Ok(())
}

fn write_spiral(dir: &Path, s: &Spiral, units: &Units) -> Result<(), Failure> {
    let header = [
        "delta_deg",
        "r",
        "v",
        "u",
        "stable",
        "n_unstable",
        "r_deg_s",
        "max_real_eigenvalue",
    ];
    let rows = s.points.iter().map(|p| {
        let max_re = p
            .eigenvalues
            .iter()
            .map(|e| e[0])
            .fold(f64::NEG_INFINITY, f64::max);
        vec![
            num(p.delta.to_degrees()),
            num(p.r),
            num(p.v),
            num(1.0 + p.du),
            p.stable.to_string(),
            p.n_unstable.to_string(),
            num(units.deg_per_s(p.r)),
            num(max_re),
        ]
    });
    write_atomic(&dir.join("spiral.csv"), &csv_bytes(&header, rows))?;
    let rows = s.folds.iter().map(|f| {
        vec![
            num(f.delta.to_degrees()),
            num(f.r),
            num(f.v),
            num(1.0 + f.du),
            num(units.deg_per_s(f.r)),
        ]
    });
    write_atomic(
        &dir.join("folds.csv"),
        &csv_bytes(&["delta_deg", "r", "v", "u", "r_deg_s"], rows),
    )?;
    Ok(())
}

fn write_fit_points(dir: &Path, fit: &HFit, pts: &[(f64, f64)]) -> Result<(), Failure> {
    let c = fit.curve();
    let rows = pts.iter().map(|&(r, d)| {
        vec![
            num(r),
            num(d.to_degrees()),
            num(c.eval(r).to_degrees()),
            num((d - c.eval(r)).to_degrees()),
        ]
    });
    write_atomic(
        &dir.join("fit_points.csv"),
        &csv_bytes(&["r", "delta_deg", "fit_delta_deg", "residual_deg"], rows),
    )?;
    Ok(())
}

#[derive(Serialize)]
struct Record<'a> {
    producer: Producer,
    resolved: Resolved<'a>,
    fit: FitRecord,
    folds: Vec<FoldRecord>,
    config: Text,
}

#[derive(Serialize)]
struct Resolved<'a> {
    title: &'a str,
    ship: &'a str,
    surge: &'static str,
    rudder_min_deg: f64,
    rudder_max_deg: f64,
    points: usize,
    complete: bool,
    end: &'a str,
}

#[derive(Serialize)]
struct FitRecord {
    a: f64,
    b: f64,
    c: f64,
    d: f64,
    units: &'static str,
    max_rudder_deg: f64,
    sampling: &'static str,
    n_points: usize,
    r_min: f64,
    r_max: f64,
    rms_residual_rad: f64,
    max_residual_rad: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    slope_at_zero: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    inverse_k: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    a_times_k_minus_1: Option<f64>,
    k_source: &'static str,
}

#[derive(Serialize)]
struct FoldRecord {
    delta_deg: f64,
    r: f64,
    v: f64,
}

#[derive(Serialize)]
struct Text {
    text: String,
}

fn write_record(
    dir: &Path,
    spec: &ShipView<'_>,
    config_path: &Path,
    s: &Spiral,
    fit: &HFit,
    limit: Option<LinearLimit>,
    k_source: &'static str,
) -> Result<(), Failure> {
    let t = spec.turn;
    let rec = Record {
        producer: Producer::new("turn", config_path),
        resolved: Resolved {
            title: &spec.common.title,
            ship: &spec.ship.ship.name,
            surge: match t.surge {
                abkowitz::SurgeMode::Frozen => "frozen",
                abkowitz::SurgeMode::Dynamic => "dynamic",
            },
            rudder_min_deg: t.rudder_min.to_degrees(),
            rudder_max_deg: t.rudder_max.to_degrees(),
            points: s.points.len(),
            complete: s.complete,
            end: &s.end,
        },
        fit: FitRecord {
            a: fit.a,
            b: fit.b,
            c: fit.c,
            d: fit.d,
            units: "delta in rad = a r + b r^2 + c r^3 + d, r = r L/U (prime)",
            max_rudder_deg: t.fit.max_rudder.to_degrees(),
            sampling: match t.fit.sampling {
                FitSampling::Rudder => "rudder",
                FitSampling::YawRate => "yaw-rate",
            },
            n_points: fit.n_points,
            r_min: fit.r_min,
            r_max: fit.r_max,
            rms_residual_rad: fit.rms_residual,
            max_residual_rad: fit.max_residual,
            slope_at_zero: limit.map(|l| l.slope_at_zero),
            inverse_k: limit.map(|l| l.inverse_k),
            a_times_k_minus_1: limit.map(|l| l.relative_error),
            k_source,
        },
        folds: s
            .folds
            .iter()
            .map(|f| FoldRecord {
                delta_deg: f.delta.to_degrees(),
                r: f.r,
                v: f.v,
            })
            .collect(),
        config: Text {
            text: spec.common.source.text.clone(),
        },
    };
    let text = yawdyn::output::record::to_toml(&rec).context("serializing run.toml")?;
    write_atomic(&dir.join("run.toml"), text.as_bytes())?;
    Ok(())
}

/// What this command reads of its loaded config.
struct ShipView<'a> {
    common: &'a Common,
    ship: &'a ShipData,
    turn: &'a TurnSpec,
}

impl ShipView<'_> {
    /// The plant (validated at load for the turn's surge mode).
    fn plant(&self) -> Result<abkowitz::Abkowitz, Failure> {
        Ok(abkowitz::Abkowitz::new(&self.ship.ship, self.turn.surge)?)
    }
}
