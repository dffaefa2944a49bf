//! Run configs, the boundary between the user's files and the library: TOML → [`raw`] serde
//! structs (unknown keys rejected) → one validated [`Spec`] per command, in one pass by
//! [`load`]. Nothing after [`load`] reads TOML again: the spec holds plain values (and the
//! config text only to record it), every value checked once, where it is parsed.
//!
//! Every error names the file, the line and column, and the key, e.g.
//! `configs/x.toml:12:8: integrator.rtol = -1e-9 is out of range: must be > 0`.
//! A command with its own table (`[sweep]`, `[hbm]`, ...) has its table as written in [`raw`],
//! its validator in its own module (returning its part of [`Task`]), and a [`Command`].

pub mod abkowitz;
pub mod basins;
pub mod ensemble;
mod estimate;
pub mod hbm;
mod lyapunov;
pub mod map;
pub mod raw;
pub mod sea_state;
mod source;
mod spec;
pub mod sweep;
pub mod wave;

pub use abkowitz::{CompareSpec, ShipData, TrialRudder, TrialSpec, TurnSpec};
pub use basins::BasinsSpec;
pub use check::Num;
pub use ensemble::EnsembleSpec;
pub use estimate::{
    Estimate, FLOPS_PER_RHS_EVAL, MAX_MEMORY_BYTES, MAX_OUTPUT_BYTES, MAX_RHS_EVALS,
};
pub use hbm::HbmSpec;
pub use map::MapSpec;
pub use source::{ConfigError, MAX_CONFIG_BYTES, Override, Source};
pub use spec::{IntegratorSpec, ModelSpec, RunSpec, ShipModel, TimeSpec, WaveSource};
pub use sweep::SweepSpec;
pub use wave::{SeaKind, SeaRun};

use raw::RawConfig;
use std::path::{Path, PathBuf};

/// The subcommand a config is loaded for: it decides which tables are read and required.
/// Tables of other commands are parsed (a misspelled key is an error everywhere) but not
/// validated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Command {
    /// `yawdyn params`: a run config or a ship file.
    Params,
    /// `yawdyn simulate`: a run config with `[forcing] omega`.
    Simulate,
    /// `yawdyn sweep`: a run config with `[sweep]`.
    Sweep,
    /// `yawdyn map`: a run config with `[map]`.
    Map,
    /// `yawdyn basins`: a run config with `[basins]` and `[forcing] omega`.
    Basins,
    /// `yawdyn hbm`: a run config (`[hbm]` optional).
    Hbm,
    /// `yawdyn turn`: a run config with `[ship]`, or a ship file.
    Turn,
    /// `yawdyn trial`: a run config with `[ship]`, or a ship file.
    Trial,
    /// `yawdyn compare`: a ship-derived run config with `[forcing] omega` (`[compare]` optional).
    Compare,
}

impl Command {
    /// The subcommand's name.
    pub fn name(self) -> &'static str {
        match self {
            Command::Params => "params",
            Command::Simulate => "simulate",
            Command::Sweep => "sweep",
            Command::Map => "map",
            Command::Basins => "basins",
            Command::Hbm => "hbm",
            Command::Turn => "turn",
            Command::Trial => "trial",
            Command::Compare => "compare",
        }
    }

    /// The top-level tables of a run config that this command reads (a `--set` in any other
    /// table would be silently ignored, so it is refused).
    pub fn tables(self) -> Vec<&'static str> {
        let mut t = vec![
            "title",
            "duffing",
            "ship",
            "autopilot",
            "nomoto",
            "maneuvering",
            "wave",
            "forcing",
            "integrator",
            "initial",
            "output",
        ];
        t.extend_from_slice(match self {
            Command::Params => &[],
            Command::Simulate => &["time", "simulate", "lyapunov"],
            // `[simulate] equation` is the Monte Carlo ensemble's model.
            Command::Sweep => &["time", "sweep", "lyapunov", "monte_carlo", "simulate"],
            Command::Map => &["time", "map", "lyapunov"],
            Command::Basins => &["time", "basins", "lyapunov"],
            Command::Hbm => &["hbm"],
            Command::Turn => &["turn"],
            Command::Trial => &["turn", "trial"],
            Command::Compare => &["compare", "lyapunov"],
        });
        t
    }
}

/// Refuses a `--set` whose table `command` does not read (`--set sweep.kernel=avx2` on a map
/// config would otherwise change nothing and say nothing).
fn check_overrides_read(src: &Source, command: Command) -> Result<(), ConfigError> {
    let tables = command.tables();
    for o in &src.overrides {
        let Some(table) = o.key.first() else { continue };
        if !tables.contains(&table.as_str()) {
            let list: Vec<String> = tables
                .iter()
                .filter(|t| **t != "title")
                .map(|t| format!("[{t}]"))
                .collect();
            return Err(ConfigError {
                set: Some(o.text.clone()),
                key: Some(o.key.join(".")),
                ..ConfigError::file(
                    &src.path,
                    format!(
                        "`yawdyn {}` does not read [{table}], so this override would change \
                         nothing; it reads `title` and {}",
                        command.name(),
                        list.join(", ")
                    ),
                )
            });
        }
    }
    Ok(())
}

/// What every command's config has.
#[derive(Debug, Clone)]
pub struct Common {
    /// The config file's path and text (the text is kept to be recorded in `run.toml`; nothing
    /// parses it again).
    pub source: Source,
    /// The command it was loaded for.
    pub command: Command,
    /// Title for figures: `title`, else the ship's name (turn, trial), else the file stem.
    pub title: String,
    /// `[output] dir`, if given.
    pub output_dir: Option<PathBuf>,
    /// `[output] figures` (or `png`): the figure formats; empty for none.
    pub figures: Vec<crate::output::FigureFormat>,
    /// `[output] poincare`: the rows of a sweep's `poincare.csv` (`"all"`, the default, or
    /// `"distinct"`).
    pub poincare: crate::output::sweep::PoincareRows,
    /// The run's estimated work and sizes (checked against [`MAX_RHS_EVALS`],
    /// [`MAX_MEMORY_BYTES`] and [`MAX_OUTPUT_BYTES`] unless loaded with
    /// [`LoadOptions::force`]).
    pub estimate: Estimate,
}

impl Common {
    /// The output directory: the `--out` flag, else `[output] dir`, else `out/<config stem>`.
    pub fn output_dir(&self, flag: Option<&Path>) -> PathBuf {
        if let Some(p) = flag {
            return p.to_path_buf();
        }
        if let Some(p) = &self.output_dir {
            return p.clone();
        }
        PathBuf::from("out").join(self.source.stem())
    }
}

/// `yawdyn params`'s input: a run config's model, or a ship file alone (the binary supplies
/// the autopilot and H(r) then).
#[derive(Debug, Clone, PartialEq)]
pub enum ParamsInput {
    /// A run config.
    Run(Box<RunSpec>),
    /// A ship file.
    ShipFile(Box<ShipData>),
}

/// The command's part of a validated config.
#[derive(Debug, Clone, PartialEq)]
pub enum Task {
    /// `yawdyn params`.
    Params(ParamsInput),
    /// `yawdyn simulate` at forcing frequency `omega`.
    Simulate {
        /// The model, integrator, initial state and time span.
        run: RunSpec,
        /// Ω, finite and > 0.
        omega: f64,
    },
    /// `yawdyn sweep`.
    Sweep {
        /// The model, integrator, initial state.
        run: RunSpec,
        /// `[sweep]`.
        sweep: SweepSpec,
    },
    /// `yawdyn sweep` on a config with `[monte_carlo]`: an ensemble of simulations under an
    /// irregular sea.
    Ensemble {
        /// The model, integrator, initial state, time span and the base sea.
        run: RunSpec,
        /// `[monte_carlo]`.
        ensemble: EnsembleSpec,
    },
    /// `yawdyn map`.
    Map {
        /// The model, integrator, initial state.
        run: RunSpec,
        /// `[map]`.
        map: MapSpec,
    },
    /// `yawdyn basins`.
    Basins {
        /// The model, integrator.
        run: RunSpec,
        /// `[basins]`.
        basins: BasinsSpec,
    },
    /// `yawdyn hbm`.
    Hbm {
        /// The model.
        run: RunSpec,
        /// `[hbm]` with its period integrator.
        hbm: HbmSpec,
    },
    /// `yawdyn compare` at forcing frequency `omega`.
    Compare {
        /// The ship-derived model.
        run: RunSpec,
        /// Ω, finite and > 0.
        omega: f64,
        /// `[compare]`.
        compare: CompareSpec,
    },
    /// `yawdyn turn`.
    Turn {
        /// The ship.
        ship: ShipData,
        /// `[turn]`.
        turn: TurnSpec,
    },
    /// `yawdyn trial`.
    Trial {
        /// The ship.
        ship: ShipData,
        /// `[turn]` (the surge mode of the plant).
        turn: TurnSpec,
        /// `[trial]`.
        trial: TrialSpec,
    },
}

/// A validated config: what every command has, and the command's task.
#[derive(Debug, Clone)]
pub struct Spec {
    /// Source, title, output options.
    pub common: Common,
    /// The command's part.
    pub task: Task,
}

/// How a config is loaded, beyond its path and command.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoadOptions {
    /// Accept runs whose estimated work, memory or output is above the limits
    /// ([`MAX_RHS_EVALS`], [`MAX_MEMORY_BYTES`], [`MAX_OUTPUT_BYTES`]; `--force`). The estimate
    /// is still made and returned in [`Common::estimate`].
    pub force: bool,
}

/// Reads and validates the config `path` for `command`, in one pass.
pub fn load(path: &Path, command: Command) -> Result<Spec, ConfigError> {
    load_with(path, command, &[])
}

/// [`load`] with `--set KEY=VALUE` overrides applied to the file before it is validated;
/// an error about an overridden key names the override instead of a line.
pub fn load_with(
    path: &Path,
    command: Command,
    overrides: &[Override],
) -> Result<Spec, ConfigError> {
    load_with_options(path, command, overrides, LoadOptions::default())
}

/// [`load_with`] with [`LoadOptions`] (`--force`).
pub fn load_with_options(
    path: &Path,
    command: Command,
    overrides: &[Override],
    options: LoadOptions,
) -> Result<Spec, ConfigError> {
    validate(
        Source::read(path)?.with_overrides(overrides)?,
        command,
        options,
    )
}

/// [`load`] of a config given as text (`path` is used in messages and to resolve ship files).
pub fn load_str(path: &Path, text: &str, command: Command) -> Result<Spec, ConfigError> {
    load_str_with_options(path, text, command, LoadOptions::default())
}

/// [`load_str`] with [`LoadOptions`].
pub fn load_str_with_options(
    path: &Path,
    text: &str,
    command: Command,
    options: LoadOptions,
) -> Result<Spec, ConfigError> {
    validate(Source::new(path, text), command, options)
}

fn validate(src: Source, command: Command, options: LoadOptions) -> Result<Spec, ConfigError> {
    use Command as C;
    // A ship file (`configs/ships/*.toml`) stands for a run config with every default, for the
    // commands that need only the ship.
    if matches!(command, C::Params | C::Turn | C::Trial) && abkowitz::is_ship_file(&src)? {
        let ship = abkowitz::ship_file(&src)?;
        let raw = RawConfig::default();
        let task = match command {
            C::Params => Task::Params(ParamsInput::ShipFile(Box::new(ship.clone()))),
            _ => ship_task(&src, &raw, command, ship.clone())?,
        };
        let estimate = estimate::check(&src, command, &task, options.force)?;
        let title = if ship.ship.name.is_empty() {
            src.stem()
        } else {
            ship.ship.name.clone()
        };
        return Ok(Spec {
            common: Common {
                title,
                command,
                output_dir: None,
                figures: raw::RawOutput::default().figure_formats(),
                poincare: Default::default(),
                estimate,
                source: src,
            },
            task,
        });
    }
    check_overrides_read(&src, command)?;
    let raw: RawConfig = src.parse()?;
    wave::check_command(&src, &raw, command)?;
    let mut title = raw.title.clone();
    let task = match command {
        C::Turn | C::Trial => {
            let ship = abkowitz::ship_of_run_config(&src, &raw)?;
            if title.is_none() && !ship.ship.name.is_empty() {
                title = Some(ship.ship.name.clone());
            }
            ship_task(&src, &raw, command, ship)?
        }
        C::Params => Task::Params(ParamsInput::Run(Box::new(spec::run_spec(&src, &raw)?))),
        C::Simulate => {
            let mut run = spec::run_spec(&src, &raw)?;
            let omega = spec::require_omega(&src, &run)?;
            let periods = (run.time.transient_periods, run.time.record_periods);
            run.lyapunov = if run.equation == raw::Equation::Abkowitz {
                abkowitz::check_simulate(&src, &raw, &run)?;
                None
            } else {
                lyapunov::lyapunov_spec(&src, &raw, true, periods, &["time", "record_periods"])?
            };
            Task::Simulate { run, omega }
        }
        C::Sweep if raw.monte_carlo.is_some() => {
            let run = spec::run_spec(&src, &raw)?;
            let ensemble = ensemble::ensemble_spec(&src, &raw, &run, options.force)?;
            Task::Ensemble { run, ensemble }
        }
        C::Sweep => {
            let mut run = spec::run_spec(&src, &raw)?;
            let sweep = sweep::sweep_spec(&src, &raw, &run)?;
            let periods = (
                sweep.point.transient_periods as u64,
                sweep.point.record_periods as u64,
            );
            run.lyapunov =
                lyapunov::lyapunov_spec(&src, &raw, false, periods, &["sweep", "record_periods"])?;
            Task::Sweep { run, sweep }
        }
        C::Map => {
            let mut run = spec::run_spec(&src, &raw)?;
            let map = map::map_spec(&src, &raw, &run, options.force)?;
            let periods = (
                map.point.transient_periods as u64,
                map.point.record_periods as u64,
            );
            run.lyapunov =
                lyapunov::lyapunov_spec(&src, &raw, true, periods, &["map", "record_periods"])?;
            Task::Map { run, map }
        }
        C::Basins => {
            let mut run = spec::run_spec(&src, &raw)?;
            let basins = basins::basins_spec(&src, &raw, &run, options.force)?;
            let periods = (
                basins.point.transient_periods as u64,
                basins.point.record_periods as u64,
            );
            run.lyapunov =
                lyapunov::lyapunov_spec(&src, &raw, true, periods, &["basins", "record_periods"])?;
            Task::Basins { run, basins }
        }
        C::Hbm => {
            let run = spec::run_spec(&src, &raw)?;
            let hbm = hbm::hbm_spec(&src, &raw, &run)?;
            Task::Hbm { run, hbm }
        }
        C::Compare => {
            let mut run = spec::run_spec(&src, &raw)?;
            let ship = run.model.ship().ok_or_else(|| {
                src.error(
                    &["duffing"],
                    "yawdyn compare needs a ship-derived config ([ship] with [autopilot], \
                     [maneuvering], [wave]), not Eq 17's parameters",
                )
            })?;
            let omega = spec::require_omega(&src, &run)?;
            let compare = abkowitz::compare_spec(&src, &raw, ship.f)?;
            run.lyapunov = lyapunov::lyapunov_spec(
                &src,
                &raw,
                true,
                (
                    compare.transient_periods,
                    compare.periods - compare.transient_periods,
                ),
                &["compare", "periods"],
            )?;
            crate::abkowitz::Abkowitz::new(&ship.ship, crate::abkowitz::SurgeMode::Frozen)
                .map_err(|e| src.error(&["ship"], e.to_string()))?;
            Task::Compare {
                run,
                omega,
                compare,
            }
        }
    };
    let estimate = estimate::check(&src, command, &task, options.force)?;
    let out = raw.output.clone().unwrap_or_default();
    Ok(Spec {
        common: Common {
            title: title.unwrap_or_else(|| src.stem()),
            command,
            output_dir: out.dir.as_ref().map(PathBuf::from),
            figures: out.figure_formats(),
            poincare: out.poincare.unwrap_or_default(),
            estimate,
            source: src,
        },
        task,
    })
}

/// The task of `yawdyn turn` / `yawdyn trial` for `ship`.
fn ship_task(
    src: &Source,
    raw: &RawConfig,
    command: Command,
    ship: ShipData,
) -> Result<Task, ConfigError> {
    let turn = abkowitz::turn_spec(src, raw)?;
    // The plant must exist for the turn's surge mode.
    crate::abkowitz::Abkowitz::new(&ship.ship, turn.surge)
        .map_err(|e| src.error(&["ship"], e.to_string()))?;
    Ok(match command {
        Command::Trial => {
            let trial = abkowitz::trial_spec(src, raw, ship.ship.time_unit_s())?;
            Task::Trial { ship, turn, trial }
        }
        _ => Task::Turn { ship, turn },
    })
}

/// Range checks with messages that say what is allowed.
pub(crate) mod check {
    use super::{ConfigError, Source};
    use std::fmt;

    /// A float as messages print it: positional between 1e-4 and 1e15 (`0.85`, `1000`),
    /// scientific outside (`1e-300`, not 300 digits; `1.5e20`); both round-trip exactly.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub struct Num(pub f64);

    impl fmt::Display for Num {
        fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
            let a = self.0.abs();
            if a == 0.0 || !a.is_finite() || (1e-4..1e15).contains(&a) {
                write!(f, "{}", self.0)
            } else {
                write!(f, "{:e}", self.0)
            }
        }
    }

    /// `v` must be finite.
    pub fn finite(src: &Source, key: &[&str], v: f64) -> Result<f64, ConfigError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(src.error(key, format!("{} is not a finite number", Num(v))))
        }
    }

    /// `v` must be finite and > 0.
    pub fn positive(src: &Source, key: &[&str], v: f64) -> Result<f64, ConfigError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(src.error(
                key,
                format!("{} is out of range: must be finite and > 0", Num(v)),
            ))
        }
    }

    /// `v` must be finite and ≥ 0.
    pub fn non_negative(src: &Source, key: &[&str], v: f64) -> Result<f64, ConfigError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(src.error(
                key,
                format!("{} is out of range: must be finite and >= 0", Num(v)),
            ))
        }
    }

    /// An integer count in `[min, max]`.
    pub fn count(
        src: &Source,
        key: &[&str],
        v: u64,
        min: u64,
        max: u64,
    ) -> Result<u64, ConfigError> {
        if (min..=max).contains(&v) {
            Ok(v)
        } else {
            Err(src.error(
                key,
                format!("{v} is out of range: must be in {min}..={max}"),
            ))
        }
    }
}
