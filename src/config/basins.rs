//! `[basins]`: the basins of attraction of `yawdyn basins`, at the fixed parameters of the
//! model (`[duffing]` or the ship's chain, `[forcing] omega`).
//!
//! ```toml
//! [basins]
//! y0 = { range = [-3.0, 3.0], points = 100 }      # y(0) values, by index
//! ydot0 = { range = [-3.0, 3.0], points = 100 }   # y'(0) values
//! transient_periods = 300    # as in [sweep] (also in [time])
//! record_periods = 100
//! p_max = 16
//! tolerance = 1e-6
//! kernel = "auto"
//! ```
//!
//! The initial states are the grid `y0 × ydot0` ([`StateSet::Grid`]: `points >= 2` values each
//! over a non-empty range, ends exact); state `i = iv · ny + iy` is `(y0[iy], ydot0[iv])`. A run
//! has at most [`MAX_BASIN_STATES`] states unless loaded with `--force`. `[lyapunov]` is on by
//! default (λ1 per state), as for maps. Each state is integrated from phase 0 of the forcing.

use super::raw::{RawConfig, RawStateAxis};
use super::sweep::{PeriodKeys, grid_of, kernel_of, point_options};
use super::{ConfigError, RunSpec, Source};
use crate::analysis::attractors::StateSet;
use crate::sweep::{Grid, Mode, PointOptions};

/// The most initial states of a basins run without `--force` (2048 × 2048).
pub const MAX_BASIN_STATES: u64 = 1 << 22;

/// A validated `[basins]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BasinsSpec {
    /// The initial states (a grid).
    pub states: StateSet,
    /// What each state integrates and records.
    pub point: PointOptions,
    /// The forcing frequency.
    pub omega: f64,
    /// How states are integrated (`kernel`; default auto).
    pub kernel: crate::sweep::KernelChoice,
}

impl BasinsSpec {
    /// The `y(0)` and `y'(0)` grids.
    pub fn axes(&self) -> (&Grid, &Grid) {
        match &self.states {
            StateSet::Grid { y, ydot } => (y, ydot),
            _ => unreachable!("a basins run's states are a grid"),
        }
    }
}

/// Validates `[basins]` against the model and the rest of the config.
pub(super) fn basins_spec(
    src: &Source,
    config: &RawConfig,
    spec: &RunSpec,
    force: bool,
) -> Result<BasinsSpec, ConfigError> {
    let raw = config.basins.clone().ok_or_else(|| {
        src.error(
            &[],
            "`yawdyn basins` needs a [basins] table: y0 = { range = [a, b], points = N } and \
             ydot0 = { ... }",
        )
    })?;
    let axis = |name: &'static str, a: &Option<RawStateAxis>| -> Result<Grid, ConfigError> {
        let a = a.clone().ok_or_else(|| {
            src.error(
                &["basins"],
                format!("missing `{name} = {{ range = [start, end], points = N }}`"),
            )
        })?;
        let table = ["basins", name];
        grid_of(src, &table, a.range.as_deref(), a.points, None, 2)
    };
    let y = axis("y0", &raw.y0)?;
    let ydot = axis("ydot0", &raw.ydot0)?;
    let n = y.len() as u64 * ydot.len() as u64;
    if n > MAX_BASIN_STATES && !force {
        let name = if y.len() >= ydot.len() { "y0" } else { "ydot0" };
        return Err(src.error(
            &["basins", name, "points"],
            format!(
                "{n} initial states ({} x {}); the limit is {MAX_BASIN_STATES} \
                 (MAX_BASIN_STATES, 2048 x 2048): lower the points, or pass --force to run it \
                 anyway",
                y.len(),
                ydot.len()
            ),
        ));
    }
    let omega = super::spec::require_omega(src, spec)?;
    let point = point_options(
        src,
        "basins",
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
        &["basins", "kernel"],
        raw.kernel.as_deref(),
        Mode::Independent,
        spec,
    )?;
    Ok(BasinsSpec {
        states: StateSet::Grid { y, ydot },
        point,
        omega,
        kernel,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Command, LoadOptions, Task, load_str_with_options};
    use std::path::Path;

    const DUFFING: &str = "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\n\
                           F = 0.2\n[forcing]\nomega = 1.2\n";

    fn load(extra: &str, force: bool) -> Result<(RunSpec, BasinsSpec), ConfigError> {
        let text = format!("{DUFFING}{extra}");
        match load_str_with_options(
            Path::new("t.toml"),
            &text,
            Command::Basins,
            LoadOptions { force },
        )?
        .task
        {
            Task::Basins { run, basins } => Ok((run, basins)),
            other => panic!("not a basins task: {other:?}"),
        }
    }

    #[test]
    fn a_basins_table() {
        let (run, b) = load(
            "[basins]\ny0 = { range = [-2.0, 2.0], points = 5 }\n\
             ydot0 = { range = [-1.0, 1.0], points = 3 }\nrecord_periods = 40\n",
            false,
        )
        .unwrap();
        assert_eq!(b.states.len(), 15);
        assert_eq!(b.states.state(0), [-2.0, -1.0]);
        assert_eq!(b.states.state(6), [-1.0, 0.0]);
        assert_eq!(b.omega, 1.2);
        assert_eq!(b.point.record_periods, 40);
        assert!(run.lyapunov.is_some(), "lambda1 by default");
        assert_eq!(b.axes().0.len(), 5);
    }

    #[test]
    fn bad_basins_tables_name_the_key() {
        let y = "y0 = { range = [-2.0, 2.0], points = 5 }\n";
        let cases = [
            (
                format!("[basins]\n{y}ydot0 = {{ range = [-1.0, 1.0], points = 1 }}\n"),
                "basins.ydot0.points",
                "at least 2",
            ),
            (
                format!("[basins]\n{y}ydot0 = {{ range = [1.0, 1.0], points = 4 }}\n"),
                "basins.ydot0.range",
                "empty",
            ),
            (format!("[basins]\n{y}"), "basins", "missing `ydot0"),
            (
                format!("[basins]\n{y}ydot0 = {{ range = [-1.0, 1.0], points = 3, step = 2 }}\n"),
                "",
                "unknown field",
            ),
            (
                "[basins]\ny0 = { range = [-2.0, 2.0], points = 3000 }\n\
                 ydot0 = { range = [-1.0, 1.0], points = 2000 }\n"
                    .to_string(),
                "basins.y0.points",
                "MAX_BASIN_STATES",
            ),
            (
                format!("[basins]\n{y}ydot0 = {{ range = [-1.0, 1.0], points = 3 }}\np_max = 0\n"),
                "basins.p_max",
                ">= 1",
            ),
        ];
        for (extra, key, what) in &cases {
            let e = load(extra, false).unwrap_err().to_string();
            assert!(e.contains(what), "{extra:?}: {e}");
            if !key.is_empty() {
                assert!(e.contains(&format!("key `{key}`")), "{extra:?}: {e}");
            }
            assert!(e.starts_with("t.toml:"), "{e}");
        }
        let e = load("", false).unwrap_err().to_string();
        assert!(e.contains("needs a [basins] table"), "{e}");
        // --force lifts the size limit.
        let big = &cases[4].0;
        assert_eq!(load(big, true).unwrap().1.states.len(), 6_000_000);
    }
}
