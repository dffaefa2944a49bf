//! `yawdyn trial`: IMO maneuvering trials of the Abkowitz model — the turning circle and
//! zig-zags — with their measures (`trials.toml`), tracks and time histories (CSV, PNG).

use crate::{Failure, input};
use anyhow::Context;
use clap::Args;
use serde::Serialize;
use std::path::{Path, PathBuf};
use yawdyn::abkowitz::{
    FixedRudder, InstantRudder, ServoRudder, ShipSystem, TrackPoint, TrialError, TurningCircle,
    Units, ZigZagOutcome, plot, turning_circle, zigzag,
};
use yawdyn::config::{Command, Common, ShipData, Task, TrialRudder, TrialSpec, TurnSpec};
use yawdyn::integrate::{Rk4, Stats, Stepper};
use yawdyn::output::record::Producer;
use yawdyn::output::{self, csv_bytes, num, write_atomic};

/// `yawdyn trial`.
#[derive(Debug, Args)]
pub struct TrialArgs {
    /// A run config with [ship] (and optionally [trial]) or a ship file (configs/ships/*.toml).
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
}

fn trial_failure(e: TrialError) -> Failure {
    match e {
        TrialError::InvalidOption(_) => input(e),
        other => Failure::Run(other.into()),
    }
}

/// One trial's result.
struct Run {
    name: String,
    track: Vec<TrackPoint>,
    levels_deg: Vec<f64>,
}

/// Everything the trials produce.
struct Results {
    runs: Vec<Run>,
    turning: TurningCircle,
    zigzags: Vec<(String, ZigZagOutcome)>,
    stats: Stats,
}

/// Every trial on one closed loop `Sys` (instant or servo rudder), stepped by `St`.
fn run_all<const N: usize, Sys, St>(
    spec: &ShipView<'_>,
    sys: &mut Sys,
    stepper: &mut St,
) -> Result<Results, Failure>
where
    Sys: ShipSystem<N, Steer = FixedRudder>,
    St: Stepper<N>,
{
    let tr = &spec.trial;
    let mut stats = Stats::default();
    let (track, turning, st) = turning_circle(sys, stepper, &tr.turning).map_err(trial_failure)?;
    stats.add(&st);
    let mut runs = vec![Run {
        name: "turning".into(),
        track,
        levels_deg: vec![],
    }];
    let mut zz = Vec::new();
    for z in &tr.zigzags {
        let name = format!("zigzag_{}_{}", deg(z.delta), deg(z.check));
        let (track, out, st) = zigzag(sys, stepper, z).map_err(trial_failure)?;
        stats.add(&st);
        let c = z.check.to_degrees();
        runs.push(Run {
            name: name.clone(),
            track,
            levels_deg: vec![-c, c],
        });
        zz.push((name, out));
    }
    Ok(Results {
        runs,
        turning,
        zigzags: zz,
        stats,
    })
}

/// Degrees as a file-name part: "10" or "12.5".
fn deg(rad: f64) -> String {
    let d = (rad.to_degrees() * 1e6).round() / 1e6;
    format!("{d}")
}

pub fn run(a: &TrialArgs) -> Result<(), Failure> {
    let loaded = crate::load_config(&a.config, Command::Trial)?;
    let Task::Trial { ship, turn, trial } = &loaded.task else {
        unreachable!("a config loaded for trial has its task")
    };
    let spec = ShipView {
        common: &loaded.common,
        ship,
        turn,
        trial,
    };
    let plant = spec.plant()?;
    let h = spec.trial.step;
    // The rudder model is matched once here; everything below is generic.
    let res = match spec.trial.rudder {
        TrialRudder::Instant { max_angle } => {
            let mut sys = InstantRudder::new(plant, FixedRudder::default());
            sys.max_angle = max_angle;
            let mut rk = Rk4::<6>::new(h).map_err(input)?;
            run_all(&spec, &mut sys, &mut rk)?
        }
        TrialRudder::Servo(rudder) => {
            let mut sys = ServoRudder::new(plant, FixedRudder::default(), rudder);
            let mut rk = Rk4::<7>::new(h).map_err(input)?;
            run_all(&spec, &mut sys, &mut rk)?
        }
    };
    let Results {
        runs,
        turning,
        zigzags: zz,
        stats,
    } = res;
    let dir = spec.common.output_dir(a.out.as_deref());
    output::create_dir(&dir).map_err(input)?;
    let units = Units::of(&plant);
    for r in &runs {
        write_track(&dir.join(format!("{}.csv", r.name)), &r.track, &units)?;
    }
    let record = record(&spec, &a.config, &turning, &zz, &units, stats);
    let text = yawdyn::output::record::to_toml(&record).context("serializing trials.toml")?;
    write_atomic(&dir.join("trials.toml"), text.as_bytes())?;
    if spec.common.png {
        for r in &runs {
            let what = if r.name == "turning" {
                format!(
                    "Turning circle, rudder {} deg",
                    deg(spec.trial.turning.delta)
                )
            } else {
                format!(
                    "Zig-zag {}",
                    r.name.trim_start_matches("zigzag_").replace('_', "/")
                )
            };
            let title = format!("{what} — {}", spec.common.title);
            let track_png = if r.name == "turning" {
                "track.png".to_string()
            } else {
                format!("{}_track.png", r.name)
            };
            plot::track_png(
                &dir.join(track_png),
                &r.track,
                &units,
                spec.trial.outline_every_s,
                &title,
            )?;
            let hist = if r.name == "turning" {
                "turning_history.png".to_string()
            } else {
                format!("{}.png", r.name)
            };
            plot::time_history_png(&dir.join(hist), &r.track, &units, &r.levels_deg, &title)?;
        }
    }
    if !a.quiet {
        let l = units.length_m;
        let show = |v: Option<f64>| {
            v.map_or_else(
                || "not reached".to_string(),
                |x| format!("{:.1} m ({:.2} L)", units.metres(x), units.metres(x) / l),
            )
        };
        eprintln!(
            "trial: turning circle {} deg: advance {}, transfer {}, tactical diameter {}, steady \
             diameter {}",
            deg(spec.trial.turning.delta),
            show(turning.advance),
            show(turning.transfer),
            show(turning.tactical_diameter),
            show(turning.steady_diameter)
        );
        for (name, out) in &zz {
            match out {
                ZigZagOutcome::Completed(z) => {
                    let os: Vec<String> = z
                        .overshoots
                        .iter()
                        .map(|o| format!("{:.2}", o.to_degrees()))
                        .collect();
                    eprintln!(
                        "trial: {name}: overshoots [{}] deg, time to check {:.1} s, period {}",
                        os.join(", "),
                        units.seconds(z.time_to_check.unwrap_or(f64::NAN)),
                        z.period.map_or("not reached".into(), |p| format!(
                            "{:.1} s",
                            units.seconds(p)
                        ))
                    );
                }
                ZigZagOutcome::NeverReachedCheck {
                    max_heading_change,
                    time,
                } => eprintln!(
                    "trial: {name}: the heading never reached the checking heading (largest \
                     change {:.2} deg in {:.0} s)",
                    max_heading_change.to_degrees(),
                    units.seconds(*time)
                ),
            }
        }
        eprintln!("trial: {stats} -> {}", dir.display());
    }
    Ok(())
}

fn write_track(path: &Path, track: &[TrackPoint], u: &Units) -> Result<(), Failure> {
    let header = [
        "t_s",
        "x_m",
        "y_m",
        "psi_deg",
        "u_mps",
        "v_mps",
        "r_deg_s",
        "delta_deg",
    ];
    let rows = track.iter().map(|p| {
        vec![
            num(u.seconds(p.t)),
            num(u.metres(p.x)),
            num(u.metres(p.y)),
            num(p.psi.to_degrees()),
            num(u.mps(p.u)),
            num(u.mps(p.v)),
            num(u.deg_per_s(p.r)),
            num(p.delta.to_degrees()),
        ]
    });
    write_atomic(path, &csv_bytes(&header, rows))?;
    Ok(())
}

#[derive(Serialize)]
struct Record {
    producer: Producer,
    ship: String,
    length_m: f64,
    speed_mps: f64,
    rudder: String,
    turning_circle: TurningRecord,
    zigzag: Vec<ZigZagRecord>,
    stats: Stats,
    config: Text,
}

#[derive(Serialize)]
struct TurningRecord {
    rudder_deg: f64,
    advance_m: Option<f64>,
    transfer_m: Option<f64>,
    tactical_diameter_m: Option<f64>,
    steady_diameter_m: Option<f64>,
    advance_per_length: Option<f64>,
    tactical_diameter_per_length: Option<f64>,
    steady_speed_mps: Option<f64>,
    steady_yaw_rate_deg_s: Option<f64>,
    steady_drift_deg: Option<f64>,
    max_heading_change_deg: f64,
}

#[derive(Serialize)]
struct ZigZagRecord {
    name: String,
    outcome: &'static str,
    overshoots_deg: Vec<f64>,
    reversal_times_s: Vec<f64>,
    time_to_check_s: Option<f64>,
    period_s: Option<f64>,
    max_heading_change_deg: f64,
}

#[derive(Serialize)]
struct Text {
    text: String,
}

fn record(
    spec: &ShipView<'_>,
    config: &Path,
    t: &TurningCircle,
    zz: &[(String, ZigZagOutcome)],
    u: &Units,
    stats: Stats,
) -> Record {
    let m = |v: Option<f64>| v.map(|x| u.metres(x));
    Record {
        producer: Producer::new("trial", config),
        ship: spec.ship.ship.name.clone(),
        length_m: u.length_m,
        speed_mps: u.speed_mps,
        rudder: match spec.trial.rudder {
            TrialRudder::Instant { max_angle } => {
                format!("instant, limit {} deg", max_angle.to_degrees())
            }
            TrialRudder::Servo(r) => format!(
                "servo: limit {} deg, rate {:.4} deg/s, time constant {:.4} s",
                r.max_angle.to_degrees(),
                (r.max_rate / u.time_s()).to_degrees(),
                u.seconds(r.time_constant)
            ),
        },
        turning_circle: TurningRecord {
            rudder_deg: spec.trial.turning.delta.to_degrees(),
            advance_m: m(t.advance),
            transfer_m: m(t.transfer),
            tactical_diameter_m: m(t.tactical_diameter),
            steady_diameter_m: m(t.steady_diameter),
            advance_per_length: t.advance,
            tactical_diameter_per_length: t.tactical_diameter,
            steady_speed_mps: t.steady_speed.map(|v| u.mps(v)),
            steady_yaw_rate_deg_s: t.steady_yaw_rate.map(|r| u.deg_per_s(r)),
            steady_drift_deg: t.steady_drift.map(f64::to_degrees),
            max_heading_change_deg: t.max_heading_change.to_degrees(),
        },
        zigzag: zz
            .iter()
            .map(|(name, out)| match out {
                ZigZagOutcome::Completed(z) => ZigZagRecord {
                    name: name.clone(),
                    outcome: "completed",
                    overshoots_deg: z.overshoots.iter().map(|o| o.to_degrees()).collect(),
                    reversal_times_s: z.reversal_times.iter().map(|&t| u.seconds(t)).collect(),
                    time_to_check_s: z.time_to_check.map(|t| u.seconds(t)),
                    period_s: z.period.map(|p| u.seconds(p)),
                    max_heading_change_deg: z.max_heading_change.to_degrees(),
                },
                ZigZagOutcome::NeverReachedCheck {
                    max_heading_change, ..
                } => ZigZagRecord {
                    name: name.clone(),
                    outcome: "never-reached-checking-heading",
                    overshoots_deg: vec![],
                    reversal_times_s: vec![],
                    time_to_check_s: None,
                    period_s: None,
                    max_heading_change_deg: max_heading_change.to_degrees(),
                },
            })
            .collect(),
        stats,
        config: Text {
            text: spec.common.source.text.clone(),
        },
    }
}

/// What this command reads of its loaded config.
struct ShipView<'a> {
    common: &'a Common,
    ship: &'a ShipData,
    turn: &'a TurnSpec,
    trial: &'a TrialSpec,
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
