//! `[sweep]`: the parameter sweep of `yawdyn sweep`.
//!
//! ```toml
//! [sweep]
//! parameter = "omega"        # omega (default), F, gamma, alpha1, alpha2, delta;
//!                            # ship-derived runs: omega, F, kp, kd, wave_amplitude, wave_height
//! range = [0.2, 2.0]         # with `points`: values start + i (end - start)/(points - 1)
//! points = 1000
//! # values = [0.3255, 0.633] # or an explicit, strictly increasing list (instead of range)
//! mode = "independent"       # independent (default), forward, backward, both
//! transient_periods = 500    # forcing periods discarded at each point (default 500, >= 1)
//! record_periods = 200       # forcing periods recorded (default 200, >= 2 p_max)
//! p_max = 16                 # largest period detected (default 16)
//! tolerance = 1e-6           # relative tolerance of the period detection (default 1e-6)
//! kernel = "auto"            # auto (default), reference, avx512, avx2, sse2, portable
//! ```
//!
//! `kernel` picks how independent sweeps with rk4 or dopri5 are integrated: `auto` uses the
//! lane-batched SIMD kernels of [`crate::sweep::simd`] (the widest this CPU has) and the reference path
//! for everything else (forward/backward/both, dop853); `reference` always takes the reference path
//! (for checking); `avx512`, `avx2`, `sse2`, `portable` force one SIMD kernel, and the config is
//! rejected if this CPU lacks it or the sweep cannot use a kernel. `run.toml` names the kernel
//! that ran (`kernel = "avx512x8"`, ..., or `"reference"`).
//!
//! The model, the integrator (`[integrator]`: rk4 with `steps_per_period`, or dopri5/dop853
//! with `rtol`, `atol`), the initial state (`[initial]`) and the divergence bound come from the
//! rest of the run config. The forcing frequency `[forcing] omega` is needed unless Ω is the
//! swept parameter (then it must be absent). `transient_periods` and `record_periods` may be
//! given in `[time]` instead (not in both).
//!
//! Ship-derived runs sweep through the parameter chain: `kp`, `kd` rebuild the chain of
//! Table 1 → Eq 17 at every point (a value for which the chain fails is a failed point, not an
//! error of the config); `wave_amplitude` is the wave-moment amplitude f of Eq 15 and
//! `wave_height` the wave height H in metres (f = H/2, ERRATA 10), both giving F = (F/f) f;
//! Ω is Eq 17's nondimensional frequency.

use super::raw::{Method, RawConfig};
use super::{ConfigError, Num, RunSpec, Source, check};
use crate::analysis::period::PeriodOptions;
use crate::sweep::{Family, Grid, Mode, PointOptions, ShipBase, SweepParameter};

/// A validated `[sweep]`.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepSpec {
    /// The swept parameter.
    pub parameter: SweepParameter,
    /// Its values.
    pub grid: Grid,
    /// How points are started.
    pub mode: Mode,
    /// What each point integrates and records (the divergence bound and step limit from
    /// `[integrator]`).
    pub point: PointOptions,
    /// The forcing frequency of the points when Ω is not swept.
    pub omega: Option<f64>,
    /// How points are integrated (`kernel`; default auto).
    pub kernel: crate::sweep::KernelChoice,
}

/// Validates `[sweep]` against the model and the rest of the config.
pub(super) fn sweep_spec(
    src: &Source,
    config: &RawConfig,
    spec: &RunSpec,
) -> Result<SweepSpec, ConfigError> {
    let raw = config.sweep.clone().ok_or_else(|| {
        src.error(
            &[],
            "`yawdyn sweep` needs a [sweep] table: parameter, range and points (or values), \
                 mode, transient_periods, record_periods",
        )
    })?;
    let k = |n: &'static str| ["sweep", n];
    let name = raw.parameter.as_deref().unwrap_or("omega");
    let parameter = parameter_of(src, &k("parameter"), name, spec.model.ship().is_some())?;
    let grid = grid_of(
        src,
        &["sweep"],
        raw.range.as_deref(),
        raw.points,
        raw.values.as_deref(),
        1,
    )?;
    let grid_key = if raw.values.is_some() {
        k("values")
    } else {
        k("range")
    };
    check_values(src, &grid_key, parameter, &grid)?;
    use SweepParameter as P;

    let omega = match (parameter, spec.omega) {
        (P::Omega, Some(_)) => {
            return Err(src.error(
                &["forcing", "omega"],
                "Omega is the swept parameter: remove `omega` from [forcing] (the values \
                     come from [sweep])",
            ));
        }
        (P::Omega, None) => None,
        (_, Some(w)) => Some(w),
        (_, None) => Some(super::spec::require_omega(src, spec)?),
    };

    if parameter == P::Omega {
        super::spec::check_h_min(src, &spec.integrator, grid.bounds().1)?;
    }
    let point = point_options(
        src,
        "sweep",
        config,
        spec,
        PeriodKeys {
            transient_periods: raw.transient_periods,
            record_periods: raw.record_periods,
            p_max: raw.p_max,
            tolerance: raw.tolerance,
        },
    )?;
    let mode = raw.mode.unwrap_or(Mode::Independent);
    let kernel = kernel_of(src, &k("kernel"), raw.kernel.as_deref(), mode, spec)?;
    Ok(SweepSpec {
        parameter,
        grid,
        mode,
        point,
        omega,
        kernel,
    })
}

/// The `[*] periods` keys of a sweep-like table (`[sweep]`, `[map]`) as written.
pub(super) struct PeriodKeys {
    pub transient_periods: Option<i64>,
    pub record_periods: Option<i64>,
    pub p_max: Option<i64>,
    pub tolerance: Option<f64>,
}

/// The swept parameter `name` (under `key`), checked against the model (`ship`: a
/// ship-derived run).
pub(super) fn parameter_of(
    src: &Source,
    key: &[&str],
    name: &str,
    ship: bool,
) -> Result<SweepParameter, ConfigError> {
    let parameter: SweepParameter = name
        .parse()
        .map_err(|e: crate::sweep::UnknownParameter| src.error(key, e.to_string()))?;
    use SweepParameter as P;
    match (ship, parameter) {
        (false, P::Kp | P::Kd | P::WaveAmplitude | P::WaveHeight) => Err(src.error(
            key,
            format!(
                "`{name}` is a parameter of ship-derived runs ([ship]); with [duffing] \
                     sweep one of omega, F, gamma, alpha1, alpha2, delta"
            ),
        )),
        (true, P::Gamma | P::Alpha1 | P::Alpha2 | P::Delta) => Err(src.error(
            key,
            format!(
                "`{name}` is computed by the ship's parameter chain in a ship-derived \
                     run; sweep omega, F, kp, kd, wave_amplitude or wave_height, or give \
                     Eq 17's parameters in [duffing]"
            ),
        )),
        _ => Ok(parameter),
    }
}

/// The grid of `range` with `points` (at least `min_points`), or of `values`, under the table
/// `table` (`["sweep"]`, `["map", "x"]`).
pub(super) fn grid_of(
    src: &Source,
    table: &[&str],
    range: Option<&[f64]>,
    points: Option<i64>,
    values: Option<&[f64]>,
    min_points: i64,
) -> Result<Grid, ConfigError> {
    let k = |n: &'static str| {
        let mut v = table.to_vec();
        v.push(n);
        v
    };
    match (range, points, values) {
        (Some(_), _, Some(_)) | (None, Some(_), Some(_)) => Err(src.error(
            &k("values"),
            "give either `range` with `points` or `values`, not both",
        )),
        (None, None, None) => Err(src.error(
            table,
            "missing the parameter values: `range = [start, end]` with `points = N`, \
                     or `values = [...]`",
        )),
        (None, Some(_), None) => {
            Err(src.error(&k("points"), "`points` needs `range = [start, end]`"))
        }
        (Some(_), None, None) => Err(src.error(
            &k("range"),
            format!("`range` needs `points` (the number of values, >= {min_points})"),
        )),
        (Some(r), Some(n), None) => {
            if r.len() != 2 {
                return Err(src.error(
                    &k("range"),
                    format!("`range` must be [start, end] (got {} values)", r.len()),
                ));
            }
            if n < min_points {
                let what = if min_points == 1 {
                    "the sweep"
                } else {
                    "an axis"
                };
                return Err(src.error(
                    &k("points"),
                    format!(
                        "{n} is out of range: {what} needs at least {min_points} point{}",
                        if min_points == 1 { "" } else { "s" }
                    ),
                ));
            }
            if n > 100_000_000 {
                return Err(src.error(
                    &k("points"),
                    format!("{n} is out of range: at most 100000000 points"),
                ));
            }
            Grid::range(r[0], r[1], n as usize).map_err(|e| src.error(&k("range"), e.to_string()))
        }
        (None, None, Some(v)) => {
            if (v.len() as i64) < min_points && !v.is_empty() {
                return Err(src.error(
                    &k("values"),
                    format!(
                        "{} values given: an axis needs at least {min_points}",
                        v.len()
                    ),
                ));
            }
            Grid::list(v.to_vec()).map_err(|e| src.error(&k("values"), e.to_string()))
        }
    }
}

/// The values of `grid` (given under `key`) must suit `parameter`: Ω > 0; F, γ and the wave
/// amplitude and height >= 0.
pub(super) fn check_values(
    src: &Source,
    key: &[&str],
    parameter: SweepParameter,
    grid: &Grid,
) -> Result<(), ConfigError> {
    use SweepParameter as P;
    let name = parameter.name();
    let (lo, _) = grid.bounds();
    let need_positive = matches!(parameter, P::Omega);
    let need_non_negative = matches!(
        parameter,
        P::Forcing | P::Gamma | P::WaveAmplitude | P::WaveHeight
    );
    if need_positive && !(lo > 0.0) {
        return Err(src.error(
            key,
            format!(
                "{name} must be > 0 at every point (the smallest value is {})",
                Num(lo)
            ),
        ));
    }
    if need_non_negative && !(lo >= 0.0) {
        return Err(src.error(
            key,
            format!(
                "{name} must be >= 0 at every point (the smallest value is {})",
                Num(lo)
            ),
        ));
    }
    Ok(())
}

/// The point options of a sweep-like table `table` (`transient_periods` and `record_periods`
/// there or in `[time]`, `p_max`, `tolerance`), with `[integrator]`'s divergence bound and
/// step limit.
pub(super) fn point_options(
    src: &Source,
    table: &'static str,
    config: &RawConfig,
    spec: &RunSpec,
    keys: PeriodKeys,
) -> Result<PointOptions, ConfigError> {
    let k = |n: &'static str| [table, n];
    let time = config.time.clone().unwrap_or_default();
    let periods = |key: &'static str,
                   sweep_v: Option<i64>,
                   time_v: Option<u64>,
                   default: u64,
                   min: u64|
     -> Result<u64, ConfigError> {
        match (sweep_v, time_v) {
            (Some(_), Some(_)) => Err(src.error(
                &k(key),
                format!("`{key}` is given in both [{table}] and [time]; keep one"),
            )),
            (Some(v), None) => {
                if v < min as i64 {
                    Err(src.error(&k(key), format!("{v} is out of range: must be >= {min}")))
                } else {
                    check::count(src, &k(key), v as u64, min, 100_000_000)
                }
            }
            (None, Some(v)) => check::count(src, &["time", key], v, min, 100_000_000),
            (None, None) => Ok(default),
        }
    };
    let transient = periods(
        "transient_periods",
        keys.transient_periods,
        time.transient_periods,
        500,
        1,
    )?;
    let record = periods(
        "record_periods",
        keys.record_periods,
        time.record_periods,
        200,
        2,
    )?;
    let p_max = match keys.p_max {
        Some(p) if p < 1 => {
            return Err(src.error(&k("p_max"), format!("{p} is out of range: must be >= 1")));
        }
        Some(p) => p as u64,
        None => 16.min(record / 2),
    };
    if 2 * p_max > record {
        return Err(src.error(
            &k("p_max"),
            format!(
                "p_max = {p_max} needs record_periods >= {} (each period must repeat at \
                     least once in the record; record_periods = {record})",
                2 * p_max
            ),
        ));
    }
    let tolerance = match keys.tolerance {
        Some(t) => {
            if !(0.0..1.0).contains(&t) {
                return Err(src.error(
                    &k("tolerance"),
                    format!("{} is out of range: must be >= 0 and < 1", Num(t)),
                ));
            }
            t
        }
        None => 1e-6,
    };
    let point = PointOptions {
        transient_periods: u32::try_from(transient).unwrap_or(u32::MAX),
        record_periods: u32::try_from(record).unwrap_or(u32::MAX),
        period: PeriodOptions {
            p_max: p_max as usize,
            rtol: tolerance,
        },
        drive: spec.integrator.drive,
    };
    point
        .validate()
        .map_err(|e| src.error(&[table], e.to_string()))?;
    if spec.integrator.method == Method::Rk4 && spec.integrator.steps_per_period < 4 {
        return Err(src.error(&["integrator", "steps_per_period"], "must be at least 4"));
    }
    Ok(point)
}

/// The `kernel` key (under `key`) of a sweep in `mode` with `spec`'s method.
pub(super) fn kernel_of(
    src: &Source,
    key: &[&str],
    name: Option<&str>,
    mode: Mode,
    spec: &RunSpec,
) -> Result<crate::sweep::KernelChoice, ConfigError> {
    Ok(match name {
        None => crate::sweep::KernelChoice::Auto,
        Some(name) => {
            let kc: crate::sweep::KernelChoice =
                name.parse().map_err(|e: String| src.error(key, e))?;
            kc.check(mode, spec.integrator.method)
                .map_err(|e| src.error(key, e))?;
            kc
        }
    })
}

/// The ship-derived model of `run` as a family's base, if it is one.
pub(crate) fn ship_base(run: &RunSpec) -> Option<ShipBase> {
    run.model.ship().map(|s| ShipBase {
        ship: s.ship.clone(),
        autopilot: s.autopilot,
        curve: s.curve,
        options: s.options,
        chain: s.chain,
        f: s.f,
    })
}

impl SweepSpec {
    /// The model family of this sweep: the model of `run` with the swept parameter varied.
    pub fn family(&self, run: &RunSpec) -> Family {
        let ship = ship_base(run);
        Family::new(self.parameter, run.model.duffing(), self.omega, ship)
    }

    /// The number of points computed (both passes for [`Mode::Both`]).
    pub fn total_points(&self) -> usize {
        self.grid.len() * self.mode.directions().len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::Path;

    const DUFFING: &str =
        "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.5\n";

    fn load_run(extra: &str) -> Result<(RunSpec, SweepSpec), ConfigError> {
        let text = format!("{DUFFING}{extra}");
        match crate::config::load_str(Path::new("t.toml"), &text, crate::config::Command::Sweep)?
            .task
        {
            crate::config::Task::Sweep { run, sweep } => Ok((run, sweep)),
            other => panic!("not a sweep task: {other:?}"),
        }
    }

    fn load(extra: &str) -> Result<SweepSpec, ConfigError> {
        load_run(extra).map(|(_, s)| s)
    }

    fn err(extra: &str) -> String {
        load(extra).unwrap_err().to_string()
    }

    #[test]
    fn a_full_sweep_table() {
        let s = load(
            "[sweep]\nparameter = \"omega\"\nrange = [0.2, 2.0]\npoints = 1000\nmode = \"both\"\n\
             transient_periods = 300\nrecord_periods = 100\np_max = 12\ntolerance = 1e-7\n",
        )
        .unwrap();
        assert_eq!(s.parameter, SweepParameter::Omega);
        assert_eq!(s.grid, Grid::range(0.2, 2.0, 1000).unwrap());
        assert_eq!(s.mode, Mode::Both);
        assert_eq!(s.point.transient_periods, 300);
        assert_eq!(s.point.record_periods, 100);
        assert_eq!(s.point.period.p_max, 12);
        assert_eq!(s.point.period.rtol, 1e-7);
        assert_eq!(s.omega, None);
        assert_eq!(s.total_points(), 2000);
    }

    #[test]
    fn defaults_and_time_table() {
        let s = load("[sweep]\nvalues = [0.5, 1.0]\n").unwrap();
        assert_eq!(s.mode, Mode::Independent);
        assert_eq!(
            (s.point.transient_periods, s.point.record_periods),
            (500, 200)
        );
        assert_eq!(s.point.period.p_max, 16);
        let s =
            load("[time]\ntransient_periods = 50\nrecord_periods = 10\n[sweep]\nvalues = [0.5]\n")
                .unwrap();
        assert_eq!(
            (s.point.transient_periods, s.point.record_periods),
            (50, 10)
        );
        assert_eq!(s.point.period.p_max, 5);
        // Sweeping F needs a forcing frequency.
        let (run, s) = load_run(
            "[forcing]\nomega = 1.2\n[sweep]\nparameter = \"F\"\nrange = [0.1, 0.5]\npoints = 5\n",
        )
        .unwrap();
        let f = s.family(&run);
        let m = f.model(0.3).unwrap();
        assert_eq!((m.p.forcing, m.omega, m.p.alpha2), (0.3, 1.2, 0.5));
    }

    #[test]
    fn bad_sweep_tables_name_the_key() {
        let cases = [
            (
                "[sweep]\nrange = [0.2, 2.0]\npoints = 0\n",
                "sweep.points",
                "at least 1",
            ),
            (
                "[sweep]\nrange = [0.2, 2.0]\npoints = -5\n",
                "sweep.points",
                "at least 1",
            ),
            (
                "[sweep]\nrange = [2.0, 0.2]\npoints = 10\n",
                "sweep.range",
                "inverted",
            ),
            (
                "[sweep]\nrange = [1.0, 1.0]\npoints = 10\n",
                "sweep.range",
                "empty",
            ),
            (
                "[sweep]\nrange = [0.0, 1.0]\npoints = 10\n",
                "sweep.range",
                "must be > 0",
            ),
            (
                "[sweep]\nrange = [0.2]\npoints = 10\n",
                "sweep.range",
                "[start, end]",
            ),
            (
                "[sweep]\nrange = [0.2, 2.0]\n",
                "sweep.range",
                "needs `points`",
            ),
            ("[sweep]\nvalues = []\n", "sweep.values", "empty"),
            (
                "[sweep]\nvalues = [0.5, 0.4]\n",
                "sweep.values",
                "increasing",
            ),
            (
                "[sweep]\nparameter = \"kp\"\nvalues = [1.0]\n",
                "sweep.parameter",
                "ship-derived",
            ),
            (
                "[sweep]\nparameter = \"Omega\"\nvalues = [1.0]\n",
                "sweep.parameter",
                "unknown sweep parameter",
            ),
            (
                "[sweep]\nvalues = [1.0]\ntransient_periods = 0\n",
                "sweep.transient_periods",
                ">= 1",
            ),
            (
                "[sweep]\nvalues = [1.0]\nrecord_periods = 0\n",
                "sweep.record_periods",
                ">= 2",
            ),
            (
                "[sweep]\nvalues = [1.0]\nrecord_periods = 10\np_max = 6\n",
                "sweep.p_max",
                "record_periods >= 12",
            ),
            (
                "[sweep]\nvalues = [1.0]\ntolerance = -1.0\n",
                "sweep.tolerance",
                "out of range",
            ),
            (
                "[forcing]\nomega = 1.0\n[sweep]\nvalues = [1.0]\n",
                "forcing.omega",
                "swept",
            ),
            (
                "[sweep]\nparameter = \"F\"\nvalues = [1.0]\n",
                "forcing",
                "omega",
            ),
            (
                "[sweep]\nparameter = \"F\"\nvalues = [-1.0, 1.0]\n",
                "sweep.values",
                ">= 0",
            ),
            (
                "[sweep]\nvalues = [1.0]\nmode = \"sideways\"\n",
                "",
                "unknown variant",
            ),
            ("[sweep]\nvalues = [1.0]\npoint = 3\n", "", "unknown field"),
            (
                "[time]\nrecord_periods = 10\n[sweep]\nvalues = [1.0]\nrecord_periods = 10\n",
                "sweep.record_periods",
                "both",
            ),
        ];
        for (extra, key, what) in cases {
            let e = err(extra);
            assert!(e.contains(what), "{extra:?}: {e}");
            if !key.is_empty() {
                assert!(e.contains(&format!("key `{key}`")), "{extra:?}: {e}");
            }
            assert!(e.starts_with("t.toml:"), "{e}");
        }
        assert!(err("").contains("needs a [sweep] table"));
    }
}
