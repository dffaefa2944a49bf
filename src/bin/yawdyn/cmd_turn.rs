//! `yawdyn turn`: the steady-turn (spiral) curve of the Abkowitz model, its stability and folds,
//! and the H(r) fit — `spiral.csv`, `folds.csv`, `fit_points.csv`, `spiral.png`, `run.toml`.

use crate::cmd_common::{figure_formats, out_dir};
use crate::{Failure, input};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use yawdyn::abkowitz::{
    self, FitSampling, ManeuveringFitError, SteadyError, SteadyTurns, Units, maneuvering_fit,
};
use yawdyn::config::{self, Common, ShipData, Task, TurnSpec};
use yawdyn::continuation::ContinuationOptions;
use yawdyn::output::Command;
use yawdyn::output::abkowitz::{
    FitRecord, FoldRecord, TurnResolved, TurnResults, write_fit_points, write_spiral,
};
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::ship::{Nomoto, T3Convention};

/// `yawdyn turn`.
#[derive(Debug, Args)]
pub struct TurnArgs {
    /// A run config with [ship] (and optionally [turn]) or a ship file (configs/ships/*.toml).
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>; see README).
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
    let loaded = crate::load_config(&a.config, config::Command::Turn)?;
    let Task::Turn { ship, turn } = &loaded.task else {
        unreachable!("a config loaded for turn has its task")
    };
    let spec = ShipView {
        common: &loaded.common,
        ship,
        turn,
    };
    let plant = spec.plant()?;
    let config_text = ConfigText::new(
        &spec.common.source.text,
        &crate::override_texts(),
        spec.ship.ship_file.as_deref(),
    )
    .map_err(input)?;
    let dir = out_dir(
        a.out.as_deref(),
        spec.common.output_dir.as_deref(),
        &a.config,
        &spec.common.source.text,
        Command::Turn,
    )?;
    let t0 = Instant::now();
    let t = &spec.turn;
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
    let units = Units::of(&plant);
    write_spiral(&dir, &spiral, &units)?;
    write_fit_points(&dir, &fit, &fit_pts)?;
    #[cfg(feature = "plot")]
    for f in figure_formats(&spec.common.figures, a.quiet) {
        let title = format!("Steady turns — {}", spec.common.title);
        let path = dir.join(format!("spiral.{}", f.extension()));
        yawdyn::figures::abkowitz::spiral(&path, &spiral, Some(&fit), &title)?;
    }
    #[cfg(not(feature = "plot"))]
    figure_formats(&spec.common.figures, a.quiet);
    RunRecord {
        producer: Producer::new("turn", &a.config),
        resolved: TurnResolved {
            title: spec.common.title.clone(),
            ship: spec.ship.ship.name.clone(),
            surge: match t.surge {
                abkowitz::SurgeMode::Frozen => "frozen",
                abkowitz::SurgeMode::Dynamic => "dynamic",
            },
            rudder_min_deg: t.rudder_min.to_degrees(),
            rudder_max_deg: t.rudder_max.to_degrees(),
            points: spiral.points.len(),
            complete: spiral.complete,
            end: spiral.end.clone(),
        },
        results: TurnResults {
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
            folds: FoldRecord::of(&spiral),
        },
        config: config_text,
        machine: Machine::here(t0.elapsed().as_secs_f64(), None),
    }
    .write(&dir)?;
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

/// What this command reads of its loaded config.
struct ShipView<'a> {
    common: &'a Common,
    ship: &'a ShipData,
    turn: &'a TurnSpec,
}

impl ShipView<'_> {
    /// The plant (validated at load for the turn's surge mode).
    fn plant(&self) -> Result<yawdyn::abkowitz::Abkowitz, Failure> {
        Ok(yawdyn::abkowitz::Abkowitz::new(
            &self.ship.ship,
            self.turn.surge,
        )?)
    }
}
