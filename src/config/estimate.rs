//! Sizes and work of a run, estimated from its validated config before anything runs, and the
//! limits above which [`super::load`] refuses the config (unless loaded with
//! [`super::LoadOptions::force`]).
//!
//! Every figure is a rough upper estimate from the config alone (no integration is tried):
//! - **work** in right-hand-side evaluations of the integrated model (what `run.toml` counts
//!   as `rhs_evals`): RK4 takes 4 per step, Dormand–Prince 5(4) 6, DOP853 12. RK4 takes
//!   `steps_per_period` steps per forcing period; the adaptive methods about
//!   `K T (rtol + atol)^(-1/q)` steps per period `T = 2π/Ω` (at least `T / h_max`), with
//!   `K = 0.2, q = 5` for dopri5 and `K = 0.3, q = 8` for dop853: measured on Fig 6(b)'s Eq 17
//!   over Ω in [0.2, 2] at tolerances 1e-6 to 1e-12 (a stiffer or wilder model takes more). A
//!   step limit (`[integrator] max_steps`) caps each integration. The harmonic balance's dense
//!   linear algebra counts [`FLOPS_PER_RHS_EVAL`] floating-point operations as one evaluation
//!   (about the same time here), at `max_points` continuation points per forcing level;
//! - **memory** in bytes held at once: the recorded samples and the CSV text (assembled in
//!   memory before it is written);
//! - **output** in bytes of the CSV files (a float is at most 24 characters).

use super::raw::Method;
use super::{Command, ConfigError, IntegratorSpec, Source, Task, check::Num};
use crate::hbm::{Method as HbmMethod, PeriodIntegrator};
use std::fmt;

/// The most memory a run may need (2 GiB), unless forced.
pub const MAX_MEMORY_BYTES: u64 = 2 << 30;
/// The most bytes a run may write (10 GiB), unless forced.
pub const MAX_OUTPUT_BYTES: u64 = 10 << 30;
/// The most work a run may take, in right-hand-side evaluations (10^12: of the order of an
/// hour on one core here, a day or more for the adaptive methods), unless forced.
pub const MAX_RHS_EVALS: f64 = 1e12;
/// Floating-point operations of dense linear algebra counted as one right-hand-side
/// evaluation (one evaluation of Eq 17 takes about the time of 5 operations of nalgebra's LU
/// here).
pub const FLOPS_PER_RHS_EVAL: f64 = 5.0;

/// A CSV field written by the shortest round-trip float format: at most 24 characters and a
/// separator.
const FIELD_BYTES: f64 = 25.0;
/// A `poincare.csv` row of a sweep: three `{:.12e}` floats (at most 20 characters each), the
/// direction (at most 11) and four separators.
const POINCARE_ROW_BYTES: f64 = 75.0;
/// A `summary.csv` row of a sweep, with a short reason.
const SUMMARY_ROW_BYTES: f64 = 128.0;
/// A `map.csv` row: eight floats, the regime and status words and a short reason.
const MAP_ROW_BYTES: f64 = 256.0;
/// A map cell held until the end (its result row and figure colours).
const MAP_CELL_BYTES: f64 = 128.0;

/// A run's estimated size and work (see the module docs for how each is counted).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Estimate {
    /// Right-hand-side evaluations (or their equivalent for linear algebra).
    pub rhs_evals: f64,
    /// Bytes of memory held at once.
    pub memory_bytes: f64,
    /// Bytes written.
    pub output_bytes: f64,
}

impl fmt::Display for Estimate {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "about {:.2e} right-hand-side evaluations, {} of memory, {} of output",
            self.rhs_evals,
            Bytes(self.memory_bytes),
            Bytes(self.output_bytes)
        )
    }
}

/// A byte count with a binary unit (`1.5 GiB`).
struct Bytes(f64);

impl fmt::Display for Bytes {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const UNITS: [&str; 7] = ["bytes", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"];
        let mut v = self.0;
        let mut u = 0;
        while v >= 1024.0 && u + 1 < UNITS.len() {
            v /= 1024.0;
            u += 1;
        }
        if u == 0 {
            write!(f, "{v:.0} bytes")
        } else if v >= 1024.0 {
            write!(f, "{:.2e} bytes", self.0)
        } else {
            write!(f, "{v:.3} {}", UNITS[u])
        }
    }
}

/// One estimated figure, the key that drives it and how it was counted.
struct Figure {
    amount: f64,
    key: Vec<&'static str>,
    how: String,
}

impl Figure {
    fn none() -> Self {
        Self {
            amount: 0.0,
            key: Vec::new(),
            how: String::new(),
        }
    }
}

/// The three figures of a run.
struct Breakdown {
    work: Figure,
    memory: Figure,
    output: Figure,
}

impl Breakdown {
    fn none() -> Self {
        Self {
            work: Figure::none(),
            memory: Figure::none(),
            output: Figure::none(),
        }
    }

    fn estimate(&self) -> Estimate {
        Estimate {
            rhs_evals: self.work.amount,
            memory_bytes: self.memory.amount,
            output_bytes: self.output.amount,
        }
    }
}

/// The key among `keys` whose value is farthest above its default (`(key, value / default)`).
fn blame(keys: &[(&'static [&'static str], f64)]) -> Vec<&'static str> {
    keys.iter()
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .map(|k| k.0.to_vec())
        .unwrap_or_default()
}

/// RHS evaluations per step of `method`.
fn evals_per_step(method: Method) -> f64 {
    match method {
        Method::Rk4 => 4.0,
        Method::Dopri5 => 6.0,
        Method::Dop853 => 12.0,
    }
}

/// Steps per forcing period of an adaptive method at tolerances `rtol`, `atol` and period
/// `period`, with step bound `h_max` (see the module docs).
fn adaptive_steps(method: Method, rtol: f64, atol: f64, h_max: f64, period: f64) -> f64 {
    let (k, q) = match method {
        Method::Dop853 => (0.3, 8.0),
        _ => (0.2, 5.0),
    };
    let by_tolerance = k * period * (rtol + atol).powf(-1.0 / q);
    let by_h_max = if h_max.is_finite() && h_max > 0.0 {
        period / h_max
    } else {
        10.0
    };
    by_tolerance.max(by_h_max).max(1.0)
}

/// Steps per forcing period of `ig` at frequency `omega`.
fn steps_per_period(ig: &IntegratorSpec, omega: f64) -> f64 {
    match ig.method {
        Method::Rk4 => ig.steps_per_period as f64,
        m => {
            let period = std::f64::consts::TAU / omega;
            let a = ig.adaptive_for_period(period);
            adaptive_steps(m, a.rtol, a.atol, a.h_max, period)
        }
    }
}

/// The figures of `task` (loaded for `command`).
fn breakdown(task: &Task) -> Breakdown {
    match task {
        Task::Params(_) | Task::Turn { .. } => Breakdown::none(),
        Task::Simulate { run, omega } => simulate(run, *omega),
        Task::Sweep { run, sweep } => sweep_figures(run, sweep),
        Task::Ensemble { run, ensemble } => ensemble_figures(run, ensemble),
        Task::Map { run, map } => map_figures(run, map),
        Task::Basins { run, basins } => basins_figures(run, basins),
        Task::Hbm { hbm, .. } => hbm_figures(hbm),
        Task::Trial { trial, .. } => trial_figures(trial),
        Task::Compare { compare, .. } => compare_figures(compare),
    }
}

fn simulate(run: &super::RunSpec, omega: f64) -> Breakdown {
    let t = &run.time;
    let ig = &run.integrator;
    let (rp, sp) = (t.record_periods as f64, t.samples_per_period as f64);
    let samples = rp * sp + 1.0;
    let columns = if run.model.ship().is_some() { 6.0 } else { 3.0 };
    let row = columns * FIELD_BYTES;
    let periods = (t.transient_periods + t.record_periods) as f64;
    let steps = (periods * steps_per_period(ig, omega)).min(ig.drive.max_steps as f64);
    let size_key = blame(&[
        (&["time", "record_periods"], rp / 100.0),
        (&["time", "samples_per_period"], sp / 64.0),
    ]);
    let how = format!(
        "{} samples (record_periods {} x samples_per_period {} + 1)",
        Num(samples),
        t.record_periods,
        t.samples_per_period
    );
    // Per sample: the recorded state twice (24 bytes each), y for the spectrum, the FFT's
    // complex buffer and its three output columns, the figure's points, and the CSV text.
    let per_sample = 128.0 + row;
    Breakdown {
        work: Figure {
            amount: steps * evals_per_step(ig.method),
            key: blame(&[
                (&["time", "record_periods"], rp / 100.0),
                (
                    &["time", "transient_periods"],
                    t.transient_periods as f64 / 200.0,
                ),
                (
                    &["integrator", "steps_per_period"],
                    ig.steps_per_period as f64 / 200.0,
                ),
            ]),
            how: format!(
                "{} steps over {} forcing periods x {} evaluations per step",
                Num(steps.round()),
                periods,
                evals_per_step(ig.method)
            ),
        },
        memory: Figure {
            amount: samples * per_sample,
            key: size_key.clone(),
            how: format!("{how}, about {per_sample} bytes each"),
        },
        output: Figure {
            amount: samples * (row + 3.0 * FIELD_BYTES),
            key: size_key,
            how: format!("{how} in timeseries.csv and spectrum.csv"),
        },
    }
}

/// An ensemble: the work of one `simulate` run at the base sea's reference frequency (no
/// spectrum, no CSV of samples) times the members; the samples of one member per thread in
/// memory; a row of `members.csv` per member.
fn ensemble_figures(run: &super::RunSpec, e: &super::EnsembleSpec) -> Breakdown {
    let omega = run.omega.unwrap_or(1.0);
    let one = simulate(run, omega);
    let total = e.total() as f64;
    let threads = rayon::current_num_threads().max(1) as f64;
    let key = vec!["monte_carlo", "members"];
    Breakdown {
        work: Figure {
            amount: one.work.amount * total,
            key: key.clone(),
            how: format!("{} members x ({})", e.total(), one.work.how),
        },
        memory: Figure {
            amount: one.memory.amount * threads + total * 400.0,
            key: one.memory.key,
            how: format!(
                "{} per thread, and {} member rows",
                one.memory.how,
                e.total()
            ),
        },
        output: Figure {
            amount: total * 24.0 * FIELD_BYTES,
            key,
            how: format!("{} rows in members.csv", e.total()),
        },
    }
}

fn sweep_figures(run: &super::RunSpec, sweep: &super::SweepSpec) -> Breakdown {
    let ig = &run.integrator;
    let points = sweep.total_points() as f64;
    let n = sweep.grid.len();
    let periods = (sweep.point.transient_periods as f64) + (sweep.point.record_periods as f64);
    let record = sweep.point.record_periods as f64;
    let max_steps = sweep.point.drive.max_steps as f64;
    // Steps per point at Ω (the swept value, or the fixed Ω), from up to 4096 grid values.
    let at = |omega: f64| (periods * steps_per_period(ig, omega)).min(max_steps);
    let steps = match (sweep.omega, ig.method) {
        (Some(w), _) => at(w) * points,
        (None, Method::Rk4) => at(1.0) * points,
        (None, _) => {
            let m = n.min(4096);
            let sum: f64 = (0..m)
                .map(|j| at(sweep.grid.value(j * (n - 1) / (m - 1).max(1))))
                .sum();
            sum / m as f64 * points
        }
    };
    let points_key: &'static [&'static str] = if matches!(sweep.grid, crate::sweep::Grid::List(_)) {
        &["sweep", "values"]
    } else {
        &["sweep", "points"]
    };
    let rows = points * (record + 1.0);
    let size_key = blame(&[
        (points_key, points / 1000.0),
        (&["sweep", "record_periods"], record / 200.0),
    ]);
    let how = format!(
        "{} Poincare rows ({} points x {} recorded periods)",
        Num(rows),
        Num(points),
        record
    );
    Breakdown {
        work: Figure {
            amount: steps * evals_per_step(ig.method),
            key: blame(&[
                (points_key, points / 1000.0),
                (
                    &["sweep", "transient_periods"],
                    sweep.point.transient_periods as f64 / 500.0,
                ),
                (&["sweep", "record_periods"], record / 200.0),
                (
                    &["integrator", "steps_per_period"],
                    ig.steps_per_period as f64 / 200.0,
                ),
            ]),
            how: format!(
                "{} steps ({} points x {periods} forcing periods) x {} evaluations per step",
                Num(steps.round()),
                Num(points),
                evals_per_step(ig.method)
            ),
        },
        memory: Figure {
            // Each row as two floats in the result, again for the figure, and as CSV text;
            // a point's result and summary row.
            amount: rows * (32.0 + POINCARE_ROW_BYTES) + points * (256.0 + SUMMARY_ROW_BYTES),
            key: size_key.clone(),
            how: format!("{how}, about {} bytes each", 32.0 + POINCARE_ROW_BYTES),
        },
        output: Figure {
            amount: rows * POINCARE_ROW_BYTES + points * SUMMARY_ROW_BYTES,
            key: size_key,
            how: format!("{how} in poincare.csv, and summary.csv"),
        },
    }
}

fn map_figures(run: &super::RunSpec, map: &super::MapSpec) -> Breakdown {
    use crate::sweep::SweepParameter as P;
    let ig = &run.integrator;
    let cells = map.cells() as f64;
    // Every cell runs each of its initial states.
    let runs = cells * map.states.len() as f64;
    let periods = (map.point.transient_periods as f64) + (map.point.record_periods as f64);
    let max_steps = map.point.drive.max_steps as f64;
    let at = |omega: f64| (periods * steps_per_period(ig, omega)).min(max_steps);
    // Steps per cell: at the fixed Ω, or averaged over the Ω axis.
    let per_cell = match (map.omega, ig.method) {
        (Some(w), _) => at(w),
        (None, Method::Rk4) => at(1.0),
        (None, _) => {
            let axis = if map.x.parameter == P::Omega {
                &map.x.values
            } else {
                &map.y.values
            };
            axis.iter().map(|&w| at(w)).sum::<f64>() / axis.len() as f64
        }
    };
    let cells_key: &'static [&'static str] = if map.x.len() >= map.y.len() {
        &["map", "x", "points"]
    } else {
        &["map", "y", "points"]
    };
    let how = format!("{} cells ({} x {})", Num(cells), map.x.len(), map.y.len());
    Breakdown {
        work: Figure {
            amount: per_cell * runs * evals_per_step(ig.method),
            key: blame(&[
                (cells_key, cells / 10_000.0),
                (
                    &["map", "transient_periods"],
                    map.point.transient_periods as f64 / 500.0,
                ),
                (
                    &["map", "record_periods"],
                    map.point.record_periods as f64 / 200.0,
                ),
                (
                    &["integrator", "steps_per_period"],
                    ig.steps_per_period as f64 / 200.0,
                ),
            ]),
            how: format!(
                "{} steps ({how} x {} initial states x {periods} forcing periods) x {} \
                 evaluations per step",
                Num((per_cell * runs).round()),
                map.states.len(),
                evals_per_step(ig.method)
            ),
        },
        memory: Figure {
            // The cells' rows, and one block of cells with their Poincare points in flight.
            amount: cells * (MAP_CELL_BYTES + MAP_ROW_BYTES)
                + super::map::MAP_BLOCK_CELLS as f64
                    * (256.0 + 16.0 * map.point.record_periods as f64),
            key: cells_key.to_vec(),
            how: format!("{how}, about {} bytes each", MAP_CELL_BYTES + MAP_ROW_BYTES),
        },
        output: Figure {
            amount: cells * MAP_ROW_BYTES,
            key: cells_key.to_vec(),
            how: format!("{how} in map.csv"),
        },
    }
}

/// A `basins.csv` row: six fields.
const BASIN_ROW_BYTES: f64 = 128.0;

fn basins_figures(run: &super::RunSpec, b: &super::BasinsSpec) -> Breakdown {
    let ig = &run.integrator;
    let n = b.states.len() as f64;
    let periods = (b.point.transient_periods as f64) + (b.point.record_periods as f64);
    let per_state = (periods * steps_per_period(ig, b.omega)).min(b.point.drive.max_steps as f64);
    let key: &'static [&'static str] = &["basins", "y0", "points"];
    let how = format!("{} initial states", Num(n));
    Breakdown {
        work: Figure {
            amount: per_state * n * evals_per_step(ig.method),
            key: key.to_vec(),
            how: format!(
                "{} steps ({how} x {periods} forcing periods) x {} evaluations per step",
                Num((per_state * n).round()),
                evals_per_step(ig.method)
            ),
        },
        memory: Figure {
            // Each state's reduced outcome (its period's Poincare points, box, regime).
            amount: n * (BASIN_ROW_BYTES + 64.0 + 16.0 * b.point.period.p_max as f64),
            key: key.to_vec(),
            how: format!("{how}, their outcomes and rows"),
        },
        output: Figure {
            amount: n * BASIN_ROW_BYTES,
            key: key.to_vec(),
            how: format!("{how} in basins.csv"),
        },
    }
}

fn hbm_figures(hbm: &super::HbmSpec) -> Breakdown {
    let o = &hbm.options;
    let levels = hbm.forcing_levels.len() as f64;
    let max_points = o.continuation.max_points as f64;
    let points = levels * max_points;
    let h = o.harmonics as f64;
    // One integration over a period of the variational system (at the lowest Ω: the longest).
    let period_evals = match o.integrator {
        PeriodIntegrator::Rk4 => o.steps_per_period as f64 * 4.0,
        p => {
            let m = if p == PeriodIntegrator::Dopri5 {
                Method::Dopri5
            } else {
                Method::Dop853
            };
            let period = std::f64::consts::TAU / o.omega_min;
            adaptive_steps(
                m,
                o.adaptive.rtol,
                o.adaptive.atol,
                o.adaptive.h_max,
                period,
            ) * evals_per_step(m)
        }
    };
    // Newton iterations and the tangent: one linear solve each.
    let solves = o.continuation.newton_target as f64 + 1.0;
    let stability = if o.stability { period_evals } else { 0.0 };
    let (per_point, unknowns, how) = match o.method {
        HbmMethod::Single => (100.0, 2.0, "the one-harmonic balance".to_string()),
        HbmMethod::Multi => {
            let n = (4.0 * h + 1.0).log2().ceil().exp2().max(8.0);
            let lu = 2.0 / 3.0 * (2.0 * h + 2.0).powi(3);
            let flops = solves * (lu + 4.0 * n * h);
            (
                flops / FLOPS_PER_RHS_EVAL + stability,
                2.0 * h + 1.0,
                format!(
                    "{solves} dense LU solves of order {} per point",
                    2 * o.harmonics + 2
                ),
            )
        }
        HbmMethod::Shooting => (
            solves * period_evals + o.orbit_samples as f64 * 4.0,
            2.0,
            format!("{solves} period integrations per point"),
        ),
    };
    let harmonics_key: &'static [&'static str] = if o.method == HbmMethod::Multi {
        &["hbm", "harmonics"]
    } else {
        &["hbm", "max_points"]
    };
    let how_points = format!(
        "up to {} continuation points ({} forcing levels x max_points {})",
        Num(points),
        levels,
        o.continuation.max_points
    );
    let row = 16.0 * FIELD_BYTES;
    Breakdown {
        work: Figure {
            amount: points * per_point,
            key: blame(&[
                (harmonics_key, h / 7.0),
                (&["hbm", "max_points"], max_points / 2000.0),
                (&["hbm", "forcing_levels"], levels),
            ]),
            how: format!("{how_points}, {how}"),
        },
        memory: Figure {
            amount: points * (unknowns * 8.0 + row) + 3.0 * 8.0 * (unknowns + 1.0).powi(2),
            key: vec!["hbm", "max_points"],
            how: how_points.clone(),
        },
        output: Figure {
            amount: points * row,
            key: vec!["hbm", "max_points"],
            how: format!("{how_points} in branch.csv"),
        },
    }
}

fn trial_figures(trial: &super::TrialSpec) -> Breakdown {
    let runs = 1.0 + trial.zigzags.len() as f64;
    let t = &trial.turning;
    let rows = runs * ((t.max_time / t.dt).ceil() + 2.0);
    let steps = runs * (t.max_time / trial.step).ceil();
    let row = 8.0 * FIELD_BYTES;
    let long = t.max_time * trial.time_unit_s / 3600.0;
    let rows_key = blame(&[
        (&["trial", "max_time_s"], long),
        (&["trial", "dt_s"], 1.0 / (t.dt * trial.time_unit_s)),
    ]);
    let how = format!(
        "{} rows ({} trials x (max_time_s / dt_s + 2))",
        Num(rows),
        runs
    );
    Breakdown {
        work: Figure {
            amount: steps * 4.0,
            key: blame(&[
                (&["trial", "max_time_s"], long),
                (&["trial", "step_s"], 0.1 / (trial.step * trial.time_unit_s)),
            ]),
            how: format!(
                "{} RK4 steps ({} trials x max_time_s / step_s) x 4 evaluations",
                Num(steps),
                runs
            ),
        },
        memory: Figure {
            // A track point (8 floats) twice and its CSV text.
            amount: rows * (128.0 + row),
            key: rows_key.clone(),
            how: format!("{how}, about {} bytes each", 128.0 + row),
        },
        output: Figure {
            amount: rows * row,
            key: rows_key,
            how: format!("{how} in the trial CSVs"),
        },
    }
}

fn compare_figures(c: &super::CompareSpec) -> Breakdown {
    let amplitudes = c.amplitudes.len() as f64;
    let samples = c.periods as f64 * c.samples_per_period as f64 + 2.0;
    let steps = 2.0 * amplitudes * c.periods as f64 * c.steps_per_period as f64;
    let row = 4.0 * FIELD_BYTES;
    let size_key = blame(&[
        (&["compare", "periods"], c.periods as f64 / 60.0),
        (
            &["compare", "samples_per_period"],
            c.samples_per_period as f64 / 64.0,
        ),
        (&["compare", "amplitudes"], amplitudes / 5.0),
    ]);
    let how = format!(
        "{} samples (2 T3 conventions x {amplitudes} amplitudes x (periods {} x \
         samples_per_period {} + 2))",
        Num(2.0 * amplitudes * samples),
        c.periods,
        c.samples_per_period
    );
    Breakdown {
        work: Figure {
            amount: steps * 8.0,
            key: blame(&[
                (&["compare", "periods"], c.periods as f64 / 60.0),
                (
                    &["compare", "steps_per_period"],
                    c.steps_per_period as f64 / 512.0,
                ),
                (&["compare", "amplitudes"], amplitudes / 5.0),
            ]),
            how: format!(
                "{} RK4 steps (2 T3 conventions x {amplitudes} amplitudes x periods {} x \
                 steps_per_period {}) x 8 evaluations (both models)",
                Num(steps),
                c.periods,
                c.steps_per_period
            ),
        },
        memory: Figure {
            // Per sample: the Abkowitz track point, the reduced model's state, the series.
            amount: 2.0 * amplitudes * samples * 120.0 + 2.0 * samples * row,
            key: size_key.clone(),
            how: format!("{how}, about 120 bytes each, and the CSV text"),
        },
        output: Figure {
            amount: 2.0 * samples * row,
            key: size_key,
            how: format!("2 x {} rows in compare_timeseries_*.csv", Num(samples)),
        },
    }
}

/// The estimate of `task`, and an error for the first figure above its limit unless `force`.
pub(super) fn check(
    src: &Source,
    command: Command,
    task: &Task,
    force: bool,
) -> Result<Estimate, ConfigError> {
    let b = breakdown(task);
    if force {
        return Ok(b.estimate());
    }
    let name = command.name();
    let advice = |f: &Figure| {
        let key = f.key.last().copied().unwrap_or("the sizes");
        format!("lower {key}, or pass --force to run it anyway")
    };
    if b.memory.amount > MAX_MEMORY_BYTES as f64 {
        return Err(src.error(
            &b.memory.key,
            format!(
                "`yawdyn {name}` would need about {} of memory for {}; the limit is {} \
                 (MAX_MEMORY_BYTES): {}",
                Bytes(b.memory.amount),
                b.memory.how,
                Bytes(MAX_MEMORY_BYTES as f64),
                advice(&b.memory)
            ),
        ));
    }
    if b.output.amount > MAX_OUTPUT_BYTES as f64 {
        return Err(src.error(
            &b.output.key,
            format!(
                "`yawdyn {name}` would write about {} for {}; the limit is {} \
                 (MAX_OUTPUT_BYTES): {}",
                Bytes(b.output.amount),
                b.output.how,
                Bytes(MAX_OUTPUT_BYTES as f64),
                advice(&b.output)
            ),
        ));
    }
    if b.work.amount > MAX_RHS_EVALS {
        return Err(src.error(
            &b.work.key,
            format!(
                "`yawdyn {name}` would take about {:.2e} right-hand-side evaluations ({}); the \
                 limit is {:.0e} (MAX_RHS_EVALS, of the order of an hour on one core): {}",
                b.work.amount,
                b.work.how,
                MAX_RHS_EVALS,
                advice(&b.work)
            ),
        ));
    }
    Ok(b.estimate())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bytes_print_with_binary_units() {
        assert_eq!(Bytes(512.0).to_string(), "512 bytes");
        assert_eq!(
            Bytes(2.0 * 1024.0 * 1024.0 * 1024.0).to_string(),
            "2.000 GiB"
        );
        assert_eq!(Bytes(1.5 * 1024.0).to_string(), "1.500 KiB");
        assert_eq!(Bytes(1e30).to_string(), "1.00e30 bytes");
    }

    #[test]
    fn adaptive_steps_follow_the_measured_rates() {
        // Fig 6(b) at Omega = 1.08, dopri5 1e-9: 70 steps per period measured.
        let period = std::f64::consts::TAU / 1.08;
        let s = adaptive_steps(Method::Dopri5, 1e-9, 1e-9, period / 10.0, period);
        assert!((60.0..90.0).contains(&s), "{s}");
        // dop853 1e-12: 49 measured.
        let s = adaptive_steps(Method::Dop853, 1e-12, 1e-12, period / 10.0, period);
        assert!((35.0..65.0).contains(&s), "{s}");
        // Loose tolerances: h_max = T/10 bounds the step.
        let s = adaptive_steps(Method::Dopri5, 1e-2, 1e-2, period / 10.0, period);
        assert_eq!(s, 10.0);
    }
}
