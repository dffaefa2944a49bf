//! `yawdyn compare`: the reduced yaw model (Eq 15) against the Abkowitz model under the same
//! autopilot and the same wave, over a range of wave amplitudes, for both signs of T3 —
//! `compare.csv`, `compare_timeseries_<t3>.csv`, `compare_<t3>.png`, `run.toml`.

use crate::{Failure, input};
use anyhow::Context;
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use yawdyn::abkowitz::{
    Abkowitz, CompareError, CompareOptions, Comparison, SurgeMode, Units, compare, plot,
};
use yawdyn::config::{Command, Common, Task};
use yawdyn::integrate::Rk4;
use yawdyn::output::record::Producer;
use yawdyn::output::{self, csv_bytes, num, write_atomic};
use yawdyn::ship::T3Convention;

/// `yawdyn compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// A ship-derived run config: [ship], [autopilot], [maneuvering], [wave], [forcing] omega
    /// (Eq 17's Ω), and optionally [compare].
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>).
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
    let loaded = crate::load_config(&a.config, Command::Compare)?;
    let Task::Compare {
        run,
        omega: omega17,
        compare: cs,
    } = &loaded.task
    else {
        unreachable!("a config loaded for compare has a compare task")
    };
    let spec = &loaded.common;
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
                    spec.source
                        .error(&["ship"], format!("the parameter chain fails: {e}")),
                ));
            }
            Err(CompareError::InvalidOption(e)) => return Err(input(anyhow::anyhow!(e))),
            Err(e) => return Err(Failure::Run(e.into())),
        }
    }
    let dir = spec.output_dir(a.out.as_deref());
    output::create_dir(&dir).map_err(input)?;
    let units = Units::of(&plant);
    write_table(&dir, &results, &units)?;
    let which = cs
        .amplitudes
        .iter()
        .position(|&f| f == ship.f)
        .unwrap_or(cs.amplitudes.len() - 1);
    for (t3, c) in &results {
        write_series(
            &dir.join(format!("compare_timeseries_{}.csv", t3_name(*t3))),
            c,
            which,
            &units,
        )?;
        if spec.png {
            let title = format!(
                "Reduced Eq 15 vs Abkowitz, T3 {} ({:+.4}) — {}",
                t3_name(*t3),
                c.chain.nomoto.T3,
                spec.title
            );
            plot::compare_png(
                &dir.join(format!("compare_{}.png", t3_name(*t3))),
                c,
                which,
                5.0,
                &units,
                &title,
            )?;
        }
    }
    write_record(&dir, spec, &a.config, &results, omega17, omega, &notes)?;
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

fn write_table(
    dir: &Path,
    results: &[(T3Convention, Comparison)],
    u: &Units,
) -> Result<(), Failure> {
    let header = [
        "t3",
        "f",
        "wave_moment",
        "rms_diff_deg_s",
        "peak_diff_deg_s",
        "rms_full_deg_s",
        "rms_reduced_deg_s",
        "peak_full_deg_s",
        "peak_reduced_deg_s",
        "relative_rms_diff",
        "peak_rudder_deg",
    ];
    let rows = results.iter().flat_map(|(t3, c)| {
        c.rows.iter().map(move |r| {
            vec![
                t3_name(*t3).to_string(),
                num(r.f),
                num(r.wave_moment),
                num(u.deg_per_s(r.rms_diff)),
                num(u.deg_per_s(r.peak_diff)),
                num(u.deg_per_s(r.rms_full)),
                num(u.deg_per_s(r.rms_reduced)),
                num(u.deg_per_s(r.peak_full)),
                num(u.deg_per_s(r.peak_reduced)),
                num(if r.rms_full > 0.0 {
                    r.rms_diff / r.rms_full
                } else {
                    0.0
                }),
                num(r.peak_rudder.to_degrees()),
            ]
        })
    });
    write_atomic(&dir.join("compare.csv"), &csv_bytes(&header, rows))?;
    Ok(())
}

fn write_series(path: &Path, c: &Comparison, which: usize, u: &Units) -> Result<(), Failure> {
    let s = &c.series[which];
    let rows = (0..s.t.len()).map(|i| {
        vec![
            num(u.seconds(s.t[i])),
            num(u.deg_per_s(s.r_full[i])),
            num(u.deg_per_s(s.r_reduced[i])),
            num(s.delta_full[i].to_degrees()),
        ]
    });
    write_atomic(
        path,
        &csv_bytes(
            &["t_s", "r_full_deg_s", "r_reduced_deg_s", "delta_full_deg"],
            rows,
        ),
    )?;
    Ok(())
}

#[derive(Serialize)]
struct Record<'a> {
    producer: Producer,
    title: &'a str,
    omega_eq17: f64,
    omega_prime: f64,
    wave_moment_per_f: f64,
    wave_phase_rad: f64,
    notes: &'a [String],
    conventions: Vec<ConventionRecord>,
    config: Text,
}

#[derive(Serialize)]
struct ConventionRecord {
    t3: &'static str,
    t3_value: f64,
    gamma: f64,
    a11: f64,
    a12: f64,
    a13: f64,
    stats: yawdyn::integrate::Stats,
}

#[derive(Serialize)]
struct Text {
    text: String,
}

fn write_record(
    dir: &Path,
    spec: &Common,
    config_path: &Path,
    results: &[(T3Convention, Comparison)],
    omega17: f64,
    omega: f64,
    notes: &[String],
) -> Result<(), Failure> {
    let first = &results[0].1;
    let rec = Record {
        producer: Producer::new("compare", config_path),
        title: &spec.title,
        omega_eq17: omega17,
        omega_prime: omega,
        wave_moment_per_f: first.moment_per_f,
        wave_phase_rad: first.phase,
        notes,
        conventions: results
            .iter()
            .map(|(t3, c)| ConventionRecord {
                t3: t3_name(*t3),
                t3_value: c.chain.nomoto.T3,
                gamma: c.chain.duffing.gamma,
                a11: c.chain.reduced.a11,
                a12: c.chain.reduced.a12,
                a13: c.chain.reduced.a13,
                stats: c.stats,
            })
            .collect(),
        config: Text {
            text: spec.source.text.clone(),
        },
    };
    let text = yawdyn::output::record::to_toml(&rec).context("serializing run.toml")?;
    write_atomic(&dir.join("run.toml"), text.as_bytes())?;
    Ok(())
}
