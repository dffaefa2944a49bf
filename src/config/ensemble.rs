//! `[monte_carlo]`: a Monte Carlo ensemble of `simulate` runs under an irregular sea, run by
//! `yawdyn sweep CONFIG` (a config holding `[monte_carlo]` instead of `[sweep]`).
//!
//! ```toml
//! [wave]
//! spectrum = "jonswap"
//! hs_m = 4.0            # the sea of every member (Hs replaced by `values` when over = "hs_m")
//! tp_s = 9.0
//! [monte_carlo]
//! members = 20          # K members (realisations) per value
//! seed = 1              # base seed of the members' seeds (default 0)
//! over = "hs_m"         # optional: "hs_m" or "tp_s", swept over `values` or `range` + `points`
//! values = [2.0, 3.0, 4.0, 5.0]
//! threshold = 2.0       # exceedance limit on `variable`: P(max |x| > threshold)
//! large_branch = 1.0    # a member is on the large branch when its a_1/3 > large_branch
//! # variable = "r_deg_s"   # "y" (Eq 17) or "r_deg_s" (the yaw rate, ship-derived configs)
//! ```
//!
//! Every member is the `simulate` run of the config (the model, `[integrator]`, `[initial]`,
//! `[time]` counted in peak periods) under the sea of `[wave]` with its own seed and, when
//! `over` is given, its value of Hs or Tp. Keys:
//!
//! | key | meaning | range, default |
//! |---|---|---|
//! | `members` | K, members per value | 1..=100000 |
//! | `seed` | base seed; member k's seed is [`member_seed`]`(seed, k)` | 0..=2^64−1, 0 |
//! | `over` | `"hs_m"` or `"tp_s"` (not `tp_s` with Pierson–Moskowitz; neither with `regular`) | none |
//! | `values` / `range` + `points` | the values of `over`, strictly increasing, each > 0 | ≥ 1 value |
//! | `threshold` | the exceedance limit, in the unit of `variable` | finite, > 0 |
//! | `large_branch` | the significant-amplitude limit of the large branch, unit of `variable` | finite, > 0 |
//! | `variable` | the response variable of the statistics | `"r_deg_s"` with `[ship]`, else `"y"` |
//!
//! **Seeds.** Member `k` (0-based) has seed `member_seed(seed, k)`, the `k+1`-th output of
//! SplitMix64 started at `seed` (Steele, Lea & Flood 2014): distinct for distinct `k`, and
//! the same at every value of `over` (common random numbers: the same K phase sets at every
//! Hs, so that the differences between values are not seed noise; with a linear model the
//! response then scales exactly with Hs). `[wave] seed`, `threshold_y` and `threshold_deg_s`
//! (simulate's) do not apply.
//!
//! **F/f.** The factor from elevation to Eq 17's forcing stays the config's: the chain's with
//! `[ship]`, `2 F / hs_m` of `[wave]` with `[duffing]` (`[duffing] F` is the forcing of a
//! regular wave of height `[wave] hs_m`); the swept Hs changes the sea only.
//!
//! An ensemble has at most [`MAX_ENSEMBLE_MEMBERS`] members in all (K × values) unless loaded
//! with `--force`.

use super::raw::{RawConfig, RawWave};
use super::sweep::grid_of;
use super::{ConfigError, Num, RunSpec, SeaRun, Source};
use crate::waves::{SeaSpec, SpectrumKind, WaveError};
use serde::{Deserialize, Serialize};

/// The most members (K × values) an ensemble may have without `--force`.
pub const MAX_ENSEMBLE_MEMBERS: u64 = 10_000;

/// `[monte_carlo]` as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMonteCarlo {
    /// Members per value (K).
    pub members: Option<i64>,
    /// Base seed.
    pub seed: Option<u64>,
    /// `"hs_m"` or `"tp_s"`.
    pub over: Option<String>,
    /// The values of `over`.
    pub values: Option<Vec<f64>>,
    /// `[start, end]` of `over` (with `points`).
    pub range: Option<Vec<f64>>,
    /// Number of values in `range`.
    pub points: Option<i64>,
    /// Exceedance limit.
    pub threshold: Option<f64>,
    /// Large-branch limit on the significant amplitude.
    pub large_branch: Option<f64>,
    /// `"y"` or `"r_deg_s"`.
    pub variable: Option<String>,
}

/// What an ensemble sweeps besides the seed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Over {
    /// The significant wave height Hs, m.
    HsM,
    /// The peak period Tp, s.
    TpS,
}

impl Over {
    /// The config name (also the CSV column).
    pub fn name(self) -> &'static str {
        match self {
            Over::HsM => "hs_m",
            Over::TpS => "tp_s",
        }
    }
}

/// The response variable of an ensemble's statistics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Variable {
    /// Eq 17's y (nondimensional).
    Y,
    /// The yaw rate r, deg/s (ship-derived configs).
    RDegS,
}

impl Variable {
    /// The config name, which is also the suffix of the CSV columns.
    pub fn name(self) -> &'static str {
        match self {
            Variable::Y => "y",
            Variable::RDegS => "r_deg_s",
        }
    }
}

/// A validated `[monte_carlo]`.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleSpec {
    /// Members per value (K ≥ 1).
    pub members: usize,
    /// Base seed.
    pub seed: u64,
    /// The swept parameter, if any.
    pub over: Option<Over>,
    /// Its values (strictly increasing, > 0); empty without `over`.
    pub values: Vec<f64>,
    /// Exceedance limit (> 0), unit of `variable`.
    pub threshold: f64,
    /// Large-branch limit on the significant amplitude (> 0), unit of `variable`.
    pub large_branch: f64,
    /// The response variable.
    pub variable: Variable,
}

/// Member `k`'s seed from the base seed `seed`: the `k+1`-th output of SplitMix64 started at
/// `seed` (see the [module docs](self)).
pub fn member_seed(seed: u64, k: usize) -> u64 {
    let mut z = seed.wrapping_add(
        (k as u64)
            .wrapping_add(1)
            .wrapping_mul(0x9E37_79B9_7F4A_7C15),
    );
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

impl EnsembleSpec {
    /// The number of values (1 without `over`).
    pub fn value_count(&self) -> usize {
        self.values.len().max(1)
    }

    /// Members in all, K × values.
    pub fn total(&self) -> usize {
        self.members * self.value_count()
    }

    /// Member `i` of the ensemble (value-major: `i = value · K + k`) as `(value index, k)`.
    pub fn member(&self, i: usize) -> (usize, usize) {
        (i / self.members, i % self.members)
    }

    /// The sea of value `v`, member `k`, as [`SeaSpec`] (the base sea with its Hs or Tp and the
    /// member's seed); `None` for `regular`.
    pub fn sea_spec(&self, base: &SeaRun, v: usize, k: usize) -> Option<SeaSpec> {
        let mut sea = base.sea?;
        match self.over {
            Some(Over::HsM) => sea.hs_m = self.values[v],
            Some(Over::TpS) => sea.tp_s = Some(self.values[v]),
            None => {}
        }
        sea.realisation.seed = member_seed(self.seed, k);
        Some(sea)
    }

    /// The sea run of value `v`, member `k` (the base itself for `regular`).
    pub fn member_sea(&self, base: &SeaRun, v: usize, k: usize) -> Result<SeaRun, WaveError> {
        match self.sea_spec(base, v, k) {
            Some(sea) => base.with_sea(sea).unwrap_or_else(|| Ok(base.clone())),
            None => Ok(base.clone()),
        }
    }
}

/// Validates `[monte_carlo]` (present in `config`) against the run config `spec`.
pub(super) fn ensemble_spec(
    src: &Source,
    config: &RawConfig,
    spec: &RunSpec,
    force: bool,
) -> Result<EnsembleSpec, ConfigError> {
    let raw = config.monte_carlo.clone().unwrap_or_default();
    let k = |n: &'static str| ["monte_carlo", n];
    if config.sweep.is_some() {
        return Err(src.error(
            &["sweep"],
            "a config holds either [sweep] (a parameter sweep) or [monte_carlo] (an ensemble \
             under an irregular sea), not both",
        ));
    }
    if config.lyapunov.as_ref().and_then(|l| l.enabled) == Some(true) {
        return Err(src.error(
            &["lyapunov", "enabled"],
            "Lyapunov exponents are not computed for the members of a [monte_carlo] ensemble \
             (run one member with `yawdyn simulate` for them); remove [lyapunov]",
        ));
    }
    if spec.equation == super::raw::Equation::Abkowitz {
        return Err(src.error(
            &["simulate", "equation"],
            "the members of a [monte_carlo] ensemble run eq17 or eq15; run the Abkowitz ship \
             under one sea with `yawdyn simulate`",
        ));
    }
    let Some(base) = spec.sea.as_deref() else {
        return Err(src.error(
            &["wave"],
            "[monte_carlo] needs an irregular sea: [wave] spectrum = \"jonswap\" (or \
             \"pierson_moskowitz\", \"bretschneider\", \"regular\") with hs_m, tp_s",
        ));
    };
    if config
        .wave
        .as_ref()
        .and_then(|w: &RawWave| w.seed)
        .is_some()
    {
        return Err(src.error(
            &["wave", "seed"],
            "does not apply with [monte_carlo]: the members' seeds come from [monte_carlo] seed \
             (move it there)",
        ));
    }
    for (key, given) in [
        (
            "threshold_y",
            config
                .wave
                .as_ref()
                .is_some_and(|w| w.threshold_y.is_some()),
        ),
        (
            "threshold_deg_s",
            config
                .wave
                .as_ref()
                .is_some_and(|w| w.threshold_deg_s.is_some()),
        ),
    ] {
        if given {
            return Err(src.error(
                &["wave", key],
                "does not apply with [monte_carlo]: the ensemble's limit is [monte_carlo] \
                 threshold, on its `variable`",
            ));
        }
    }
    let members = match raw.members {
        None => {
            return Err(src.error(
                &["monte_carlo"],
                "missing `members`: the number of members per value (1..=100000)",
            ));
        }
        Some(m) if (1..=100_000).contains(&m) => m as usize,
        Some(m) => {
            return Err(src.error(
                &k("members"),
                format!("{m} is out of range: must be in 1..=100000 (members per value)"),
            ));
        }
    };
    let over = match raw.over.as_deref() {
        None => None,
        Some("hs_m") => Some(Over::HsM),
        Some("tp_s") => Some(Over::TpS),
        Some(other) => {
            return Err(src.error(
                &k("over"),
                format!("unknown parameter {other:?}; allowed: \"hs_m\" or \"tp_s\""),
            ));
        }
    };
    let values = match over {
        None => {
            for (key, given) in [
                ("values", raw.values.is_some()),
                ("range", raw.range.is_some()),
                ("points", raw.points.is_some()),
            ] {
                if given {
                    return Err(src.error(
                        &k(key),
                        "applies with `over` (\"hs_m\" or \"tp_s\"): name the swept parameter",
                    ));
                }
            }
            Vec::new()
        }
        Some(o) => {
            let Some(sea) = base.sea.as_ref() else {
                return Err(src.error(
                    &k("over"),
                    "spectrum = \"regular\" has no Hs or Tp to sweep: remove `over` (the \
                     ensemble is over seeds only) or give a spectrum",
                ));
            };
            if o == Over::TpS && sea.spectrum == SpectrumKind::PiersonMoskowitz {
                return Err(src.error(
                    &k("over"),
                    "\"tp_s\" does not apply to spectrum = \"pierson_moskowitz\" (its peak \
                     follows from Hs); allowed: \"hs_m\", or spectrum = \"bretschneider\" / \
                     \"jonswap\"",
                ));
            }
            let grid = grid_of(
                src,
                &["monte_carlo"],
                raw.range.as_deref(),
                raw.points,
                raw.values.as_deref(),
                1,
            )?;
            let values_key = if raw.values.is_some() {
                k("values")
            } else {
                k("range")
            };
            let values = grid.values();
            if let Some(&bad) = values.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
                return Err(src.error(
                    &values_key,
                    format!(
                        "{} = {} is out of range: allowed finite and > 0 ({})",
                        o.name(),
                        Num(bad),
                        if o == Over::HsM {
                            "the significant wave height, m"
                        } else {
                            "the peak period, s"
                        }
                    ),
                ));
            }
            values
        }
    };
    let limit = |key: &'static str, v: Option<f64>, what: &str| match v {
        None => Err(src.error(
            &["monte_carlo"],
            format!("missing `{key}`: {what} (finite and > 0)"),
        )),
        Some(v) if v.is_finite() && v > 0.0 => Ok(v),
        Some(v) => Err(src.error(
            &k(key),
            format!(
                "{} is out of range: allowed finite and > 0 ({what})",
                Num(v)
            ),
        )),
    };
    let threshold = limit(
        "threshold",
        raw.threshold,
        "the exceedance limit on max |variable|",
    )?;
    let large_branch = limit(
        "large_branch",
        raw.large_branch,
        "the significant amplitude above which a member is on the large branch",
    )?;
    let ship = spec.model.ship().is_some();
    let variable = match raw.variable.as_deref() {
        None if ship => Variable::RDegS,
        None | Some("y") => Variable::Y,
        Some("r_deg_s") if ship => Variable::RDegS,
        Some("r_deg_s") => {
            return Err(src.error(
                &k("variable"),
                "\"r_deg_s\" (the yaw rate) needs a ship-derived config ([ship]); allowed: \"y\"",
            ));
        }
        Some(other) => {
            return Err(src.error(
                &k("variable"),
                format!("unknown variable {other:?}; allowed: \"y\" or \"r_deg_s\""),
            ));
        }
    };
    let e = EnsembleSpec {
        members,
        seed: raw.seed.unwrap_or(0),
        over,
        values,
        threshold,
        large_branch,
        variable,
    };
    let total = e.members as u64 * e.value_count() as u64;
    if total > MAX_ENSEMBLE_MEMBERS && !force {
        return Err(src.error(
            &k("members"),
            format!(
                "the ensemble has {total} members ({} x {} values); the limit is \
                 {MAX_ENSEMBLE_MEMBERS} (MAX_ENSEMBLE_MEMBERS): lower members or the values, or \
                 pass --force to run it anyway",
                e.members,
                e.value_count()
            ),
        ));
    }
    // Every value's sea must realise (cut-off, encounter map) and suit the RK4 step.
    let values_key = if raw.values.is_some() {
        k("values")
    } else {
        k("range")
    };
    for v in 0..e.value_count() {
        let sea = e.member_sea(base, v, 0).map_err(|err| {
            src.error(
                &values_key,
                format!(
                    "{} = {}: {err}",
                    e.over.map_or("the sea", Over::name),
                    Num(e.values.get(v).copied().unwrap_or(f64::NAN))
                ),
            )
        })?;
        super::wave::check_rk4_step(
            src,
            &sea,
            spec.integrator.method,
            spec.integrator.steps_per_period,
        )?;
    }
    Ok(e)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Command, LoadOptions, Task, load_str_with_options};
    use std::path::Path;

    const BASE: &str = "[duffing]\ngamma = 0.1\nalpha1 = 1.0\nalpha2 = 0.0\nF = 0.1\n\
        [wave]\nspectrum = \"jonswap\"\nhs_m = 2.0\ntp_s = 8.0\ncomponents = 20\n\
        [time]\ntransient_periods = 5\nrecord_periods = 10\n";

    fn load(extra: &str, force: bool) -> Result<(RunSpec, EnsembleSpec), ConfigError> {
        let text = format!("{BASE}{extra}");
        match load_str_with_options(
            Path::new("t.toml"),
            &text,
            Command::Sweep,
            LoadOptions { force },
        )?
        .task
        {
            Task::Ensemble { run, ensemble } => Ok((run, ensemble)),
            other => panic!("not an ensemble task: {other:?}"),
        }
    }

    #[test]
    fn seeds_are_splitmix64_outputs() {
        // SplitMix64 from state 0: the reference outputs (Vigna's splitmix64.c).
        assert_eq!(member_seed(0, 0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(member_seed(0, 1), 0x6E78_9E6A_A1B9_65F4);
        let mut r = crate::waves::rng::SplitMix64::new(1234);
        for k in 0..5 {
            assert_eq!(member_seed(1234, k), r.next_u64());
        }
    }

    #[test]
    fn a_table_and_its_members() {
        let (run, e) = load(
            "[monte_carlo]\nmembers = 3\nover = \"hs_m\"\nrange = [1.0, 3.0]\npoints = 3\n\
             threshold = 0.5\nlarge_branch = 0.2\n",
            false,
        )
        .unwrap();
        assert_eq!(
            (e.members, e.total(), e.values.clone()),
            (3, 9, vec![1.0, 2.0, 3.0])
        );
        assert_eq!(e.member(7), (2, 1));
        assert_eq!(e.variable, Variable::Y);
        assert!(run.lyapunov.is_none());
        let base = run.sea.as_deref().unwrap();
        let s = e.member_sea(base, 2, 1).unwrap();
        assert_eq!(s.sea.unwrap().hs_m, 3.0);
        assert_eq!(s.sea.unwrap().realisation.seed, member_seed(0, 1));
        // F/f stays the config's (2 F / hs_m of [wave]).
        assert_eq!(s.force_per_m, base.force_per_m);
        assert_eq!(s.reference_omega, base.reference_omega);
    }

    #[test]
    fn bad_tables_name_the_key() {
        let ok = "threshold = 0.5\nlarge_branch = 0.2\n";
        let cases = [
            (
                format!("[monte_carlo]\nmembers = 0\n{ok}"),
                "monte_carlo.members",
                "1..=100000",
            ),
            (
                format!("[monte_carlo]\nmembers = -2\n{ok}"),
                "monte_carlo.members",
                "1..=100000",
            ),
            (
                format!("[monte_carlo]\n{ok}"),
                "monte_carlo",
                "missing `members`",
            ),
            (
                format!("[monte_carlo]\nmembers = 2\nover = \"hs_m\"\nvalues = []\n{ok}"),
                "monte_carlo.values",
                "",
            ),
            (
                format!("[monte_carlo]\nmembers = 2\nover = \"hs_m\"\nvalues = [-1.0, 2.0]\n{ok}"),
                "monte_carlo.values",
                "> 0",
            ),
            (
                format!("[monte_carlo]\nmembers = 2\nover = \"hs_m\"\nvalues = [0.0, 2.0]\n{ok}"),
                "monte_carlo.values",
                "> 0",
            ),
            (
                format!("[monte_carlo]\nmembers = 2\nover = \"height\"\nvalues = [1.0]\n{ok}"),
                "monte_carlo.over",
                "hs_m",
            ),
            (
                format!("[monte_carlo]\nmembers = 2\nvalues = [1.0]\n{ok}"),
                "monte_carlo.values",
                "with `over`",
            ),
            (
                "[monte_carlo]\nmembers = 2\nthreshold = 0.0\nlarge_branch = 0.2\n".into(),
                "monte_carlo.threshold",
                "> 0",
            ),
            (
                "[monte_carlo]\nmembers = 2\nthreshold = 1.0\nlarge_branch = -1.0\n".into(),
                "monte_carlo.large_branch",
                "> 0",
            ),
            (
                format!("[monte_carlo]\nmembers = 2\nvariable = \"r_deg_s\"\n{ok}"),
                "monte_carlo.variable",
                "ship-derived",
            ),
            (
                format!("[monte_carlo]\nmembers = 20000\n{ok}"),
                "monte_carlo.members",
                "MAX_ENSEMBLE_MEMBERS",
            ),
            (
                format!("[monte_carlo]\nmembers = 2\nstep = 1\n{ok}"),
                "",
                "unknown field",
            ),
            (
                format!("[monte_carlo]\nmembers = 2\n{ok}[sweep]\nparameter = \"omega\"\n"),
                "sweep",
                "not both",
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
        // The simulate thresholds and seed of [wave] do not apply.
        for key in ["threshold_y = 1.0", "seed = 3"] {
            let text = format!(
                "{}[monte_carlo]\nmembers = 2\n{ok}",
                BASE.replace("components = 20\n", &format!("components = 20\n{key}\n"))
            );
            let e = crate::config::load_str(Path::new("t.toml"), &text, Command::Sweep)
                .unwrap_err()
                .to_string();
            let name = key.split(' ').next().unwrap();
            assert!(e.contains(&format!("key `wave.{name}`")), "{e}");
        }
        // --force lifts the size limit.
        let big = format!("[monte_carlo]\nmembers = 20000\n{ok}");
        assert_eq!(load(&big, true).unwrap().1.total(), 20000);
    }
}
