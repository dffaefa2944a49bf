//! `yawdyn trial`: IMO maneuvering trials of the Abkowitz model — the turning circle and
//! zig-zags — with their measures (`run.toml`), tracks and time histories (CSV, figures).

use crate::cmd_common::{figure_formats, out_dir};
use crate::{Failure, input};
use clap::Args;
use std::path::PathBuf;
use std::time::Instant;
use yawdyn::abkowitz::{
    FixedRudder, InstantRudder, ServoRudder, ShipSystem, TrackPoint, TrialError, TurningCircle,
    Units, ZigZagOutcome, turning_circle, zigzag,
};
use yawdyn::config::{self, Common, ShipData, Task, TrialRudder, TrialSpec, TurnSpec};
use yawdyn::integrate::{Rk4, Stats, Stepper};
use yawdyn::output::Command;
use yawdyn::output::abkowitz::{
    TrialResolved, TrialResults, TurningRecord, ZigZagRecord, write_track,
};
use yawdyn::output::record::{ConfigText, Machine, Producer, RunRecord};

/// `yawdyn trial`.
#[derive(Debug, Args)]
pub struct TrialArgs {
    /// A run config with [ship] (and optionally [trial]) or a ship file (configs/ships/*.toml).
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>; see README).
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
    #[cfg_attr(not(feature = "plot"), allow(dead_code))]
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
    let loaded = crate::load_config(&a.config, config::Command::Trial)?;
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
        Command::Trial,
    )?;
    let t0 = Instant::now();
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
    let units = Units::of(&plant);
    for r in &runs {
        write_track(&dir.join(format!("{}.csv", r.name)), &r.track, &units)?;
    }
    #[cfg(feature = "plot")]
    for f in figure_formats(&spec.common.figures, a.quiet) {
        let ext = f.extension();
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
            let (track, hist) = if r.name == "turning" {
                (format!("track.{ext}"), format!("turning_history.{ext}"))
            } else {
                (
                    format!("{}_track.{ext}", r.name),
                    format!("{}.{ext}", r.name),
                )
            };
            yawdyn::figures::abkowitz::track(
                &dir.join(track),
                &r.track,
                &units,
                spec.trial.outline_every_s,
                &title,
            )?;
            yawdyn::figures::abkowitz::time_history(
                &dir.join(hist),
                &r.track,
                &units,
                &r.levels_deg,
                &title,
            )?;
        }
    }
    #[cfg(not(feature = "plot"))]
    figure_formats(&spec.common.figures, a.quiet);
    RunRecord {
        producer: Producer::new("trial", &a.config),
        resolved: resolved(&spec, &units),
        results: TrialResults {
            turning_circle: TurningRecord::of(spec.trial.turning.delta, &turning, &units),
            zigzag: zz
                .iter()
                .map(|(name, out)| ZigZagRecord::of(name, out, &units))
                .collect(),
            stats,
        },
        config: config_text,
        machine: Machine::here(t0.elapsed().as_secs_f64(), None),
    }
    .write(&dir)?;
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

fn resolved(spec: &ShipView<'_>, u: &Units) -> TrialResolved {
    TrialResolved {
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
