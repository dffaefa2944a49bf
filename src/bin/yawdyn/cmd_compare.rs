//! `yawdyn compare`: the reduced yaw model (Eq 15) against the Abkowitz model under the same
//! autopilot and the same wave, over a range of wave amplitudes, for both signs of T3 —
//! `compare.csv`, `compare_timeseries_<t3>.csv`, `compare_<t3>.png` (or `.svg`), `run.toml`.

use crate::cmd_common::{figure_formats, out_dir};
use crate::{Failure, input};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use yawdyn::abkowitz::{
    Abkowitz, CompareError, CompareLyapunov, CompareOptions, Comparison, SurgeMode, Units, compare,
};
use yawdyn::config::{self, Task};
use yawdyn::integrate::Rk4;
use yawdyn::output::Command;
use yawdyn::output::abkowitz::{
    CompareResolved, CompareResults, ConventionRecord, write_compare_series, write_compare_table,
};
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};
use yawdyn::ship::T3Convention;

/// `yawdyn compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// A ship-derived run config: [ship], [autopilot], [maneuvering], [wave], [forcing] omega
    /// (Eq 17's Ω), and optionally [compare].
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>; see README).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

fn t3_name(t: T3Convention) -> &'static str {
    match t {
        T3Convention::Paper => "paper",
        T3Convention::Corrected => "corrected",
    }
}

pub fn run(a: &CompareArgs) -> Result<(), Failure> {
    let loaded = crate::load_config(&a.config, config::Command::Compare)?;
    let Task::Compare {
        run,
        omega: omega17,
        compare: cs,
    } = &loaded.task
    else {
        unreachable!("a config loaded for compare has a compare task")
    };
    let common = &loaded.common;
    let omega17 = *omega17;
    let ship = run
        .model
        .ship()
        .expect("a config loaded for compare is ship-derived");
    // Validated at load.
    let plant = Abkowitz::new(&ship.ship, SurgeMode::Frozen)?;
    // Eq 17's time is ω t' with ω = sqrt(b11), which does not depend on T3.
    let omega = omega17 * ship.chain.duffing.omega;
    let period = std::f64::consts::TAU / omega;
    let own = ship.options.t3;
    let other = match own {
        T3Convention::Paper => T3Convention::Corrected,
        T3Convention::Corrected => T3Convention::Paper,
    };
    let h = period / cs.steps_per_period as f64;
    let config_text = ConfigText::new(
        &common.source.text,
        &crate::override_texts(),
        ship.ship_file.as_deref(),
    )
    .map_err(input)?;
    let dir = out_dir(
        a.out.as_deref(),
        common.output_dir.as_deref(),
        &a.config,
        &common.source.text,
        Command::Compare,
    )?;
    let t0 = Instant::now();
    let mut rk6 = Rk4::<6>::new(h).map_err(input)?;
    let mut rk2 = Rk4::<2>::new(h).map_err(input)?;
    let mut results: Vec<(T3Convention, Comparison)> = Vec::new();
    let mut notes = Vec::new();
    for t3 in [own, other] {
        let o = CompareOptions {
            autopilot: ship.autopilot,
            curve: ship.curve,
            t3,
            omega,
            amplitudes: cs.amplitudes.clone(),
            duration: cs.periods as f64 * period,
            transient: cs.transient_periods as f64 * period,
            dt: period / cs.samples_per_period as f64,
            lyapunov: run
                .lyapunov
                .map(|options| CompareLyapunov { options, step: h }),
        };
        match compare(&ship.ship, &plant, &o, &mut rk6, &mut rk2) {
            Ok(c) => results.push((t3, c)),
            Err(CompareError::Chain(e)) if t3 != own => {
                notes.push(format!(
                    "T3 = {}: the parameter chain fails: {e}",
                    t3_name(t3)
                ));
            }
            Err(CompareError::Chain(e)) => {
                return Err(input(
                    common
                        .source
                        .error(&["ship"], format!("the parameter chain fails: {e}")),
                ));
            }
            Err(CompareError::InvalidOption(e)) => return Err(input(anyhow::anyhow!(e))),
            Err(e) => return Err(Failure::Run(e.into())),
        }
    }
    let units = Units::of(&plant);
    let named: Vec<(&'static str, &Comparison)> =
        results.iter().map(|(t, c)| (t3_name(*t), c)).collect();
    write_compare_table(&dir, &named, &units)?;
    let which = cs
        .amplitudes
        .iter()
        .position(|&f| f == ship.f)
        .unwrap_or(cs.amplitudes.len() - 1);
    for (t3, c) in &named {
        write_compare_series(
            &dir.join(format!("compare_timeseries_{t3}.csv")),
            c,
            which,
            &units,
        )?;
    }
    #[cfg(feature = "plot")]
    for f in figure_formats(&common.figures, a.quiet) {
        for (t3, c) in &named {
            let title =
                yawdyn::figures::abkowitz::compare_title(&common.title, t3, c.chain.nomoto.T3);
            yawdyn::figures::abkowitz::compare(
                &dir.join(format!("compare_{t3}.{}", f.extension())),
                c,
                which,
                5.0,
                &units,
                &title,
            )?;
        }
    }
    #[cfg(not(feature = "plot"))]
    figure_formats(&common.figures, a.quiet);
    let first = &results[0].1;
    RunRecord {
        producer: Producer::new("compare", &a.config),
        resolved: CompareResolved {
            title: common.title.clone(),
            omega_eq17: omega17,
            omega_prime: omega,
            wave_moment_per_f: first.moment_per_f,
            wave_phase_rad: first.phase,
        },
        results: CompareResults {
            notes: notes.clone(),
            conventions: named
                .iter()
                .map(|(t3, c)| ConventionRecord::of(t3, c))
                .collect(),
        },
        config: config_text,
        machine: Machine::here(t0.elapsed().as_secs_f64(), None),
    }
    .write(&dir)?;
    if !a.quiet {
        for (t3, c) in &results {
            let worst = c
                .rows
                .iter()
                .filter(|r| r.rms_full > 0.0)
                .map(|r| r.rms_diff / r.rms_full)
                .fold(0.0, f64::max);
            eprintln!(
                "compare: T3 {} ({:+.4}): {} amplitudes, largest RMS(r_full - r_reduced) / \
                 RMS(r_full) = {:.3}",
                t3_name(*t3),
                c.chain.nomoto.T3,
                c.rows.len(),
                worst
            );
        }
        for n in &notes {
            eprintln!("compare: {n}");
        }
        eprintln!("compare: -> {}", dir.display());
    }
    Ok(())
}
