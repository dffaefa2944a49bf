//! `[map]`: the two-parameter regime map of `yawdyn map`.
//!
//! ```toml
//! [map]
//! x = { parameter = "omega", range = [0.2, 2.0], points = 200 }
//! y = { parameter = "F", values = [0.05, 0.2, 0.5] }   # or range + points
//! # y = { parameter = "F", range = [0.05, 0.6], points = 100, spacing = "log" }
//! transient_periods = 500    # as in [sweep] (also in [time])
//! record_periods = 200
//! p_max = 16
//! tolerance = 1e-6
//! kernel = "auto"
//! # initial_states = { kind = "list", states = [[0.0, 0.0], [2.0, 0.0]] }
//! # initial_states = { kind = "grid", y = [-2.0, 2.0], ydot = [-2.0, 2.0], points = [4, 4] }
//! # initial_states = { kind = "random", y = [-2.0, 2.0], ydot = [-2.0, 2.0], count = 16, seed = 1 }
//! ```
//!
//! Each axis names one of the sweep's parameters ([`SweepParameter`]: omega, F, gamma, alpha1,
//! alpha2, delta; ship-derived runs: omega, F, kp, kd, wave_amplitude, wave_height) with
//! `range = [start, end]` and `points >= 2` (values by index: `start + i (end − start)/(n − 1)`,
//! or with `spacing = "log"` `start (end/start)^(i/(n − 1))`, both ends exact) or an explicit,
//! strictly increasing list `values` (at least 2). The two axes name different parameters, and
//! not two that set the same coefficient (F, wave_amplitude and wave_height all set Eq 17's F).
//!
//! Cells are numbered row by row: cell `i = iy · nx + ix` is at `(x[ix], y[iy])`, so each row
//! of the map (one y value) is a 1-D sweep over x. Every cell starts from each of its initial
//! states ([`StateSet`]): `[initial]`'s one state by default, or `initial_states`: a `list` of
//! `[y, ydot]` pairs, a `grid` of `points = [ny, nydot]` values over the ranges `y` and `ydot`
//! (by index, state `i = iv · ny + iy`; at least 2 points each, a non-empty range), or `count`
//! states drawn uniformly in the box `y × ydot` (both sides of non-zero size) by SplitMix64 with
//! `seed` (an integer >= 0, default 0; see [`StateSet::Random`]). The first state is the one
//! whose results `map.csv` shows. A map has at most [`MAX_MAP_CELLS`] cells, at most
//! [`MAX_CELL_STATES`] initial states and at most [`MAX_MAP_RUNS`] cells × states unless loaded
//! with `--force`. `[lyapunov]` is on by
//! default for maps (λ1 per cell and the regime of [`crate::lyapunov::Regime`]).

use super::raw::{RawAxis, RawConfig, RawInitialStates};
use super::sweep::{PeriodKeys, check_values, grid_of, kernel_of, parameter_of, point_options};
use super::{ConfigError, RunSpec, Source};
use crate::analysis::attractors::StateSet;
use crate::sweep::{Grid, Mode, PointOptions, SweepParameter};

/// The most cells a map may have without `--force` (2048 × 2048).
pub const MAX_MAP_CELLS: u64 = 1 << 22;

/// The most initial states per cell without `--force`.
pub const MAX_CELL_STATES: usize = 1 << 16;

/// The most initial-value problems (cells × initial states) of a map without `--force`.
pub const MAX_MAP_RUNS: u64 = 1 << 24;

/// Cells run per call of the ensemble driver: only one block's Poincaré points are held at
/// once, so a map's memory is bounded apart from its result rows.
pub const MAP_BLOCK_CELLS: usize = 4096;

/// How a `range` is divided.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Spacing {
    /// Equal steps.
    Linear,
    /// Equal ratios (both ends > 0).
    Log,
}

impl Spacing {
    /// The name in configs.
    pub fn name(self) -> &'static str {
        match self {
            Spacing::Linear => "linear",
            Spacing::Log => "log",
        }
    }
}

/// One validated axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// The parameter.
    pub parameter: SweepParameter,
    /// The grid as given (`range`/`points` or `values`).
    pub grid: Grid,
    /// How `range` is divided (always linear for `values`).
    pub spacing: Spacing,
    /// The values, by index.
    pub values: Vec<f64>,
    /// A sea-state axis: Table 3's band names, by index (`values` are their representative
    /// wave heights, m, and `parameter` is the wave height).
    pub bands: Option<Vec<String>>,
}

impl Axis {
    /// The number of values.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether the axis has no values (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }
}

/// A validated `[map]`.
#[derive(Debug, Clone, PartialEq)]
pub struct MapSpec {
    /// The horizontal axis.
    pub x: Axis,
    /// The vertical axis.
    pub y: Axis,
    /// What each cell integrates and records.
    pub point: PointOptions,
    /// The forcing frequency when neither axis is Ω.
    pub omega: Option<f64>,
    /// How cells are integrated (`kernel`; default auto).
    pub kernel: crate::sweep::KernelChoice,
    /// The initial states of every cell (`initial_states`; default `[initial]`'s one state).
    pub states: StateSet,
}

impl MapSpec {
    /// The number of cells, `nx · ny`.
    pub fn cells(&self) -> usize {
        self.x.len() * self.y.len()
    }

    /// The axis indices `(ix, iy)` of cell `i` (row by row: `i = iy · nx + ix`).
    pub fn cell(&self, i: usize) -> (usize, usize) {
        (i % self.x.len(), i / self.x.len())
    }

    /// Table 3's band of cell `i` when an axis is a sea-state axis.
    pub fn band(&self, i: usize) -> Option<&str> {
        let (ix, iy) = self.cell(i);
        fn on(a: &Axis, k: usize) -> Option<&str> {
            a.bands.as_ref().map(|b| b[k].as_str())
        }
        on(&self.x, ix).or_else(|| on(&self.y, iy))
    }

    /// The parameter values `(x, y)` of cell `i`.
    pub fn cell_values(&self, i: usize) -> (f64, f64) {
        let (ix, iy) = self.cell(i);
        (self.x.values[ix], self.y.values[iy])
    }
}

/// Validates `[map]` against the model and the rest of the config.
pub(super) fn map_spec(
    src: &Source,
    config: &RawConfig,
    spec: &RunSpec,
    force: bool,
) -> Result<MapSpec, ConfigError> {
    let raw = config.map.clone().ok_or_else(|| {
        src.error(
            &[],
            "`yawdyn map` needs a [map] table: x = { parameter, range, points } and y = { ... }",
        )
    })?;
    let ship = spec.model.ship().is_some();
    let axis = |name: &'static str, a: &Option<RawAxis>| -> Result<Axis, ConfigError> {
        let a = a.clone().ok_or_else(|| {
            src.error(
                &["map"],
                format!(
                    "missing the axis `{name}`: {name} = {{ parameter = \"omega\", range = \
                     [start, end], points = N }} (or values = [...])"
                ),
            )
        })?;
        let key = |k: &'static str| ["map", name, k];
        let pname = a.parameter.as_deref().ok_or_else(|| {
            src.error(
                &["map", name],
                format!(
                    "the axis `{name}` needs `parameter` (one of {})",
                    SweepParameter::names()
                ),
            )
        })?;
        if pname == "sea_state" {
            return band_axis(src, name, &a, ship);
        }
        if a.bands.is_some() {
            return Err(src.error(
                &key("bands"),
                format!(
                    "`bands` names Table 3's sea states of an axis with parameter =                      \"sea_state\", not {pname:?}"
                ),
            ));
        }
        let parameter = parameter_of(src, &key("parameter"), pname, ship)?;
        let table = ["map", name];
        let grid = grid_of(
            src,
            &table,
            a.range.as_deref(),
            a.points,
            a.values.as_deref(),
            2,
        )?;
        let values_key = if a.values.is_some() {
            key("values")
        } else {
            key("range")
        };
        check_values(src, &values_key, parameter, &grid)?;
        // The other axis has at least 2 values: refuse before the values are made.
        if grid.len() as u64 > MAX_MAP_CELLS / 2 && !force {
            let k = if a.values.is_some() {
                "values"
            } else {
                "points"
            };
            return Err(src.error(
                &key(k),
                format!(
                    "{} values on one axis make more than {MAX_MAP_CELLS} cells (MAX_MAP_CELLS, \
                     2048 x 2048): lower the points, or pass --force to run it anyway",
                    grid.len()
                ),
            ));
        }
        let spacing = match a.spacing.as_deref() {
            None | Some("linear") => Spacing::Linear,
            Some("log") => Spacing::Log,
            Some(other) => {
                return Err(src.error(
                    &key("spacing"),
                    format!("unknown spacing {other:?}; expected \"linear\" or \"log\""),
                ));
            }
        };
        let values = match (&grid, spacing) {
            (Grid::List(_), Spacing::Log) => {
                return Err(src.error(
                    &key("spacing"),
                    "`spacing` divides a `range`; with `values` give the values themselves",
                ));
            }
            (Grid::Range { start, end, points }, Spacing::Log) => {
                if !(*start > 0.0) {
                    return Err(src.error(
                        &key("range"),
                        format!(
                            "spacing = \"log\" needs a range of positive values (start = {})",
                            super::Num(*start)
                        ),
                    ));
                }
                log_values(*start, *end, *points)
            }
            (g, Spacing::Linear) => g.values(),
        };
        Ok(Axis {
            parameter,
            grid,
            spacing,
            values,
            bands: None,
        })
    };
    let x = axis("x", &raw.x)?;
    let y = axis("y", &raw.y)?;
    use SweepParameter as P;
    let sets_f = |p| matches!(p, P::Forcing | P::WaveAmplitude | P::WaveHeight);
    if x.parameter == y.parameter || (sets_f(x.parameter) && sets_f(y.parameter)) {
        return Err(src.error(
            &["map", "y", "parameter"],
            format!(
                "the axes must vary two different coefficients: x is {} and y is {}{}",
                x.parameter,
                y.parameter,
                if x.parameter == y.parameter {
                    ""
                } else {
                    " (both set Eq 17's forcing amplitude F)"
                }
            ),
        ));
    }
    let has_omega = x.parameter == P::Omega || y.parameter == P::Omega;
    let omega = match (has_omega, spec.omega) {
        (true, Some(_)) => {
            return Err(src.error(
                &["forcing", "omega"],
                "Omega is an axis of the map: remove `omega` from [forcing] (the values come \
                 from [map])",
            ));
        }
        (true, None) => None,
        (false, Some(w)) => Some(w),
        (false, None) => Some(super::spec::require_omega(src, spec)?),
    };
    for a in [&x, &y] {
        if a.parameter == P::Omega {
            let hi = a.values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            super::spec::check_h_min(src, &spec.integrator, hi)?;
        }
    }
    let point = point_options(
        src,
        "map",
        config,
        spec,
        PeriodKeys {
            transient_periods: raw.transient_periods,
            record_periods: raw.record_periods,
            p_max: raw.p_max,
            tolerance: raw.tolerance,
        },
    )?;
    let kernel = kernel_of(
        src,
        &["map", "kernel"],
        raw.kernel.as_deref(),
        Mode::Independent,
        spec,
    )?;
    let cells = x.len() as u64 * y.len() as u64;
    if cells > MAX_MAP_CELLS && !force {
        let name = if x.len() >= y.len() { "x" } else { "y" };
        let key = if raw_axis(&raw, name).is_some_and(|a| a.values.is_some()) {
            "values"
        } else {
            "points"
        };
        return Err(src.error(
            &["map", name, key],
            format!(
                "the map has {cells} cells ({} x {}); the limit is {MAX_MAP_CELLS} \
                 (MAX_MAP_CELLS, 2048 x 2048): lower the points, or pass --force to run it \
                 anyway",
                x.len(),
                y.len()
            ),
        ));
    }
    let states = match &raw.initial_states {
        None => StateSet::List(vec![spec.initial]),
        Some(r) => state_set(src, &["map", "initial_states"], r, force)?,
    };
    let runs = cells * states.len() as u64;
    if runs > MAX_MAP_RUNS && !force {
        return Err(src.error(
            &["map", "initial_states"],
            format!(
                "{cells} cells x {} initial states = {runs} runs; the limit is {MAX_MAP_RUNS} \
                 (MAX_MAP_RUNS): fewer cells or states, or pass --force to run it anyway",
                states.len()
            ),
        ));
    }
    Ok(MapSpec {
        x,
        y,
        point,
        omega,
        kernel,
        states,
    })
}

/// The sea-state axis `name` (`parameter = "sea_state"`, `bands = [...]` or `"table3"`):
/// Table 3's bands in increasing order, each at its representative wave height (the height a
/// `[wave] sea_state` without `wave_height_m` uses), so the axis is a `wave_height` axis whose
/// values carry the bands' names.
fn band_axis(
    src: &Source,
    name: &'static str,
    a: &RawAxis,
    ship: bool,
) -> Result<Axis, ConfigError> {
    use super::raw::RawBands;
    use super::sea_state;
    let key = |k: &'static str| ["map", name, k];
    let parameter = parameter_of(src, &key("parameter"), "wave_height", ship).map_err(|_| {
        src.error(
            &key("parameter"),
            "a sea-state axis sets the wave height through the ship's parameter chain: it \
             needs a ship-derived run ([ship], [wave])",
        )
    })?;
    for (k, given) in [
        ("range", a.range.is_some()),
        ("points", a.points.is_some()),
        ("values", a.values.is_some()),
        ("spacing", a.spacing.is_some()),
    ] {
        if given {
            return Err(src.error(
                &key(k),
                format!(
                    "a sea-state axis takes `bands` (Table 3's names, or \"table3\"), not `{k}`"
                ),
            ));
        }
    }
    let with_height: Vec<String> = sea_state::sea_states()
        .into_iter()
        .filter(|s| s.representative_height_m.is_some())
        .map(|s| s.name)
        .collect();
    let allowed = || {
        format!(
            "{} (or bands = \"table3\" for all of them)",
            with_height.join(", ")
        )
    };
    let names: Vec<String> = match &a.bands {
        None => {
            return Err(src.error(
                &["map", name],
                format!(
                    "a sea-state axis needs `bands`: a list of Table 3's names, from {}",
                    allowed()
                ),
            ));
        }
        Some(RawBands::Word(w)) if w == "table3" => with_height.clone(),
        Some(RawBands::Word(w)) => {
            return Err(src.error(
                &key("bands"),
                format!(
                    "unknown bands {w:?}; give a list of names from {}",
                    allowed()
                ),
            ));
        }
        Some(RawBands::Names(v)) => v.clone(),
    };
    if names.len() < 2 {
        return Err(src.error(
            &key("bands"),
            format!(
                "{} band(s): an axis needs at least 2, from {}",
                names.len(),
                allowed()
            ),
        ));
    }
    let mut bands = Vec::with_capacity(names.len());
    let mut values = Vec::with_capacity(names.len());
    for n in &names {
        let state = sea_state::find(n).filter(|s| s.representative_height_m.is_some());
        let Some(state) = state else {
            return Err(src.error(
                &key("bands"),
                format!(
                    "unknown sea state {n:?} (or one without a representative height); \
                         allowed: {}",
                    allowed()
                ),
            ));
        };
        let h = state.representative_height_m.unwrap_or(f64::NAN);
        if values.last().is_some_and(|&last| !(h > last)) {
            return Err(src.error(
                &key("bands"),
                format!(
                    "the bands must be distinct and in Table 3's order ({}): {:?} comes after \
                     {:?}",
                    with_height.join(", "),
                    state.name,
                    bands.last().cloned().unwrap_or_default()
                ),
            ));
        }
        bands.push(state.name);
        values.push(h);
    }
    let Ok(grid) = Grid::list(values.clone()) else {
        unreachable!("representative heights are finite and increasing")
    };
    check_values(src, &key("bands"), parameter, &grid)?;
    Ok(Axis {
        parameter,
        grid,
        spacing: Spacing::Linear,
        values,
        bands: Some(bands),
    })
}

/// A validated `initial_states` table at `key` (see the module docs).
fn state_set(
    src: &Source,
    key: &[&'static str],
    r: &RawInitialStates,
    force: bool,
) -> Result<StateSet, ConfigError> {
    let k = |n: &'static str| {
        let mut v = key.to_vec();
        v.push(n);
        v
    };
    let kind = r.kind.as_deref().ok_or_else(|| {
        src.error(
            key,
            "`initial_states` needs `kind`: \"list\", \"grid\" or \"random\"",
        )
    })?;
    // The keys each kind takes.
    let given = [
        ("states", r.states.is_some()),
        ("y", r.y.is_some()),
        ("ydot", r.ydot.is_some()),
        ("points", r.points.is_some()),
        ("count", r.count.is_some()),
        ("seed", r.seed.is_some()),
    ];
    let takes: &[&str] = match kind {
        "list" => &["states"],
        "grid" => &["y", "ydot", "points"],
        "random" => &["y", "ydot", "count", "seed"],
        other => {
            return Err(src.error(
                &k("kind"),
                format!("unknown kind {other:?}; expected \"list\", \"grid\" or \"random\""),
            ));
        }
    };
    if let Some((name, _)) = given.iter().find(|(n, g)| *g && !takes.contains(n)) {
        return Err(src.error(
            key,
            format!("kind = \"{kind}\" takes {}, not `{name}`", takes.join(", ")),
        ));
    }
    let too_many = |n: usize, what: &'static str| -> Result<(), ConfigError> {
        if n > MAX_CELL_STATES && !force {
            return Err(src.error(
                &k(what),
                format!(
                    "{n} initial states; the limit is {MAX_CELL_STATES} per cell \
                     (MAX_CELL_STATES): lower it, or pass --force to run it anyway"
                ),
            ));
        }
        Ok(())
    };
    // A `[start, end]` pair of finite values with start < end.
    let side = |name: &'static str, v: &Option<Vec<f64>>| -> Result<[f64; 2], ConfigError> {
        let v = v.as_deref().ok_or_else(|| {
            src.error(
                key,
                format!("kind = \"{kind}\" needs `{name} = [start, end]`"),
            )
        })?;
        if v.len() != 2 || !v.iter().all(|x| x.is_finite()) {
            return Err(src.error(
                &k(name),
                format!("`{name}` must be [start, end], two finite numbers"),
            ));
        }
        if !(v[0] < v[1]) {
            return Err(src.error(
                &k(name),
                format!(
                    "the box has zero size or is inverted along {name}: [{}, {}]; give \
                     start < end",
                    super::Num(v[0]),
                    super::Num(v[1])
                ),
            ));
        }
        Ok([v[0], v[1]])
    };
    Ok(match kind {
        "list" => {
            let v = r.states.as_deref().unwrap_or_default();
            if v.is_empty() {
                return Err(src.error(
                    &k("states"),
                    "kind = \"list\" needs `states = [[y, ydot], ...]` with at least 1 state",
                ));
            }
            too_many(v.len(), "states")?;
            let mut out = Vec::with_capacity(v.len());
            for (i, p) in v.iter().enumerate() {
                if p.len() != 2 || !p.iter().all(|x| x.is_finite()) {
                    return Err(src.error(
                        &k("states"),
                        format!("states[{i}] must be [y, ydot], two finite numbers"),
                    ));
                }
                out.push([p[0], p[1]]);
            }
            StateSet::List(out)
        }
        "grid" => {
            let (y, ydot) = (side("y", &r.y)?, side("ydot", &r.ydot)?);
            let pts = r
                .points
                .as_deref()
                .ok_or_else(|| src.error(key, "kind = \"grid\" needs `points = [ny, nydot]`"))?;
            if pts.len() != 2 || pts.iter().any(|&n| !(2..=100_000_000).contains(&n)) {
                return Err(src.error(
                    &k("points"),
                    format!(
                        "{pts:?} is out of range: `points = [ny, nydot]`, each at least 2 \
                         (and at most 100000000)"
                    ),
                ));
            }
            too_many(pts[0] as usize * pts[1] as usize, "points")?;
            let g = |s: [f64; 2], n: i64| {
                Grid::range(s[0], s[1], n as usize)
                    .map_err(|e| src.error(&k("points"), e.to_string()))
            };
            StateSet::Grid {
                y: g(y, pts[0])?,
                ydot: g(ydot, pts[1])?,
            }
        }
        _ => {
            let (y, ydot) = (side("y", &r.y)?, side("ydot", &r.ydot)?);
            let count = r.count.ok_or_else(|| {
                src.error(
                    key,
                    "kind = \"random\" needs `count` (the number of states, >= 1)",
                )
            })?;
            if count < 1 {
                return Err(src.error(
                    &k("count"),
                    format!("{count} is out of range: count must be >= 1"),
                ));
            }
            too_many(usize::try_from(count).unwrap_or(usize::MAX), "count")?;
            let seed = r.seed.unwrap_or(0);
            if seed < 0 {
                return Err(src.error(
                    &k("seed"),
                    format!("{seed} is out of range: the seed is an integer >= 0"),
                ));
            }
            StateSet::Random {
                y,
                ydot,
                count: count as usize,
                seed: seed as u64,
            }
        }
    })
}

fn raw_axis<'a>(raw: &'a super::raw::RawMap, name: &str) -> Option<&'a RawAxis> {
    if name == "x" {
        raw.x.as_ref()
    } else {
        raw.y.as_ref()
    }
}

/// `n >= 2` values from `a` to `b` (both > 0) in equal ratios, by index, both ends exact.
fn log_values(a: f64, b: f64, n: usize) -> Vec<f64> {
    let (la, lb) = (a.ln(), b.ln());
    let last = (n - 1) as f64;
    (0..n)
        .map(|i| match i {
            0 => a,
            i if i == n - 1 => b,
            i => (la + (lb - la) * (i as f64 / last)).exp(),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Command, LoadOptions, Task, load_str_with_options};
    use std::path::Path;

    const DUFFING: &str =
        "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.5\n";

    fn load_opts(extra: &str, force: bool) -> Result<(RunSpec, MapSpec), ConfigError> {
        let text = format!("{DUFFING}{extra}");
        match load_str_with_options(
            Path::new("t.toml"),
            &text,
            Command::Map,
            LoadOptions { force },
        )?
        .task
        {
            Task::Map { run, map } => Ok((run, map)),
            other => panic!("not a map task: {other:?}"),
        }
    }

    fn err(extra: &str) -> String {
        load_opts(extra, false).unwrap_err().to_string()
    }

    #[test]
    fn a_map_table_and_its_cells() {
        let (run, m) = load_opts(
            "[map]\nx = { parameter = \"omega\", range = [0.2, 2.0], points = 10 }\n\
             y = { parameter = \"F\", values = [0.1, 0.2, 0.5] }\nrecord_periods = 40\n",
            false,
        )
        .unwrap();
        assert_eq!(m.cells(), 30);
        assert_eq!(m.x.values, Grid::range(0.2, 2.0, 10).unwrap().values());
        assert_eq!(m.cell(13), (3, 1));
        assert_eq!(m.cell_values(29), (2.0, 0.5));
        assert_eq!(m.omega, None);
        assert_eq!(m.point.record_periods, 40);
        // Lyapunov exponents are on by default for maps.
        assert!(run.lyapunov.is_some());
    }

    #[test]
    fn log_spacing_has_exact_ends_and_equal_ratios() {
        let v = log_values(0.01, 1.0, 5);
        assert_eq!((v[0], v[4]), (0.01, 1.0));
        for w in v.windows(2) {
            assert!((w[1] / w[0] - 10f64.sqrt()).abs() < 1e-12, "{v:?}");
        }
        let (_, m) = load_opts(
            "[forcing]\nomega = 1.0\n[map]\nx = { parameter = \"gamma\", range = [0.01, 1.0], \
             points = 5, spacing = \"log\" }\ny = { parameter = \"F\", values = [0.1, 0.2] }\n",
            false,
        )
        .unwrap();
        assert_eq!(m.x.values, v);
        assert_eq!(m.omega, Some(1.0));
    }

    #[test]
    fn bad_map_tables_name_the_key() {
        let om = "x = { parameter = \"omega\", range = [0.2, 2.0], points = 10 }\n";
        let cases = [
            (
                "[map]\nx = { parameter = \"omega\", range = [0.2, 2.0], points = 1 }\ny = { parameter = \"F\", values = [0.1, 0.2] }\n".to_string(),
                "map.x.points",
                "at least 2",
            ),
            (
                format!("[map]\n{om}y = {{ parameter = \"F\", values = [0.1] }}\n"),
                "map.y.values",
                "at least 2",
            ),
            (
                format!("[map]\n{om}y = {{ parameter = \"omega\", values = [0.1, 0.2] }}\n"),
                "map.y.parameter",
                "two different",
            ),
            (
                format!("[map]\n{om}y = {{ parameter = \"kp\", values = [0.1, 0.2] }}\n"),
                "map.y.parameter",
                "ship-derived",
            ),
            (
                format!("[map]\n{om}y = {{ parameter = \"F\", values = [-0.1, 0.2] }}\n"),
                "map.y.values",
                ">= 0",
            ),
            (
                format!("[map]\n{om}y = {{ parameter = \"F\", values = [0.1, 0.2], spacing = \"log\" }}\n"),
                "map.y.spacing",
                "range",
            ),
            (
                format!("[map]\n{om}y = {{ parameter = \"F\", range = [0.1, 0.2], points = 3, spacing = \"cubic\" }}\n"),
                "map.y.spacing",
                "linear",
            ),
            (
                format!("[map]\n{om}"),
                "map",
                "missing the axis `y`",
            ),
            (
                format!("[forcing]\nomega = 1.0\n[map]\n{om}y = {{ parameter = \"F\", values = [0.1, 0.2] }}\n"),
                "forcing.omega",
                "axis of the map",
            ),
            (
                format!("[map]\n{om}y = {{ parameter = \"F\", values = [0.1, 0.2] }}\np_max = 0\n"),
                "map.p_max",
                ">= 1",
            ),
            (
                format!("[map]\n{om}y = {{ parameter = \"F\", values = [0.1, 0.2], step = 1 }}\n"),
                "",
                "unknown field",
            ),
            (
                "[map]\nx = { parameter = \"omega\", range = [0.2, 2.0], points = 3000 }\ny = { parameter = \"F\", range = [0.1, 0.2], points = 2000 }\n".to_string(),
                "map.x.points",
                "MAX_MAP_CELLS",
            ),
        ];
        for (extra, key, what) in &cases {
            let e = err(extra);
            assert!(e.contains(what), "{extra:?}: {e}");
            if !key.is_empty() {
                assert!(e.contains(&format!("key `{key}`")), "{extra:?}: {e}");
            }
            assert!(e.starts_with("t.toml:"), "{e}");
        }
        assert!(err("").contains("needs a [map] table"));
        // --force lifts the cell limit.
        let big = &cases.last().unwrap().0;
        assert_eq!(load_opts(big, true).unwrap().1.cells(), 6_000_000);
    }

    #[test]
    fn initial_states_tables() {
        let axes = "[map]\nx = { parameter = \"omega\", values = [0.5, 1.0] }\n\
                    y = { parameter = \"F\", values = [0.1, 0.2] }\n";
        let (_, m) = load_opts(&format!("[initial]\ny = 0.5\n{axes}"), false).unwrap();
        assert_eq!(m.states, StateSet::List(vec![[0.5, 0.0]]));
        let (_, m) = load_opts(
            &format!(
                "{axes}initial_states = {{ kind = \"grid\", y = [-1.0, 1.0], ydot = [0.0, 2.0], \
                 points = [3, 2] }}\n"
            ),
            false,
        )
        .unwrap();
        assert_eq!((m.states.len(), m.states.state(5)), (6, [1.0, 2.0]));
        let (_, m) = load_opts(
            &format!(
                "{axes}initial_states = {{ kind = \"random\", y = [-1.0, 1.0], ydot = [0.0, 2.0], \
                 count = 5, seed = 3 }}\n"
            ),
            false,
        )
        .unwrap();
        assert_eq!(m.states.len(), 5);
        let cases = [
            ("{ y = [0.0, 1.0] }", "map.initial_states", "needs `kind`"),
            (
                "{ kind = \"cloud\" }",
                "map.initial_states.kind",
                "unknown kind",
            ),
            (
                "{ kind = \"list\", states = [] }",
                "map.initial_states.states",
                "at least 1",
            ),
            (
                "{ kind = \"list\", states = [[1.0]] }",
                "map.initial_states.states",
                "states[0]",
            ),
            (
                "{ kind = \"list\", states = [[1.0, 0.0]], count = 3 }",
                "map.initial_states",
                "not `count`",
            ),
            (
                "{ kind = \"random\", y = [0.0, 1.0], ydot = [2.0, 2.0], count = 3 }",
                "map.initial_states.ydot",
                "zero size",
            ),
            (
                "{ kind = \"random\", y = [0.0, 1.0], ydot = [0.0, 2.0], count = 0 }",
                "map.initial_states.count",
                ">= 1",
            ),
            (
                "{ kind = \"random\", y = [0.0, 1.0], ydot = [0.0, 2.0], count = 2, seed = -1 }",
                "map.initial_states.seed",
                ">= 0",
            ),
            (
                "{ kind = \"grid\", y = [0.0, 1.0], ydot = [0.0, 2.0], points = [2, 1] }",
                "map.initial_states.points",
                "at least 2",
            ),
            (
                "{ kind = \"grid\", y = [0.0, 1.0], ydot = [0.0, 2.0], points = [300, 300] }",
                "map.initial_states.points",
                "MAX_CELL_STATES",
            ),
        ];
        for (table, key, what) in cases {
            let e = err(&format!("{axes}initial_states = {table}\n"));
            assert!(e.contains(what), "{table}: {e}");
            assert!(e.contains(&format!("key `{key}`")), "{table}: {e}");
        }
        // cells x states above MAX_MAP_RUNS.
        let big = "[map]\nx = { parameter = \"omega\", range = [0.2, 2.0], points = 2000 }\n\
                   y = { parameter = \"F\", range = [0.1, 0.6], points = 2000 }\n\
                   initial_states = { kind = \"random\", y = [0.0, 1.0], ydot = [0.0, 1.0], count = 8 }\n";
        let e = err(big);
        assert!(e.contains("MAX_MAP_RUNS"), "{e}");
        assert_eq!(load_opts(big, true).unwrap().1.states.len(), 8);
    }
}
