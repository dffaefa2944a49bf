//! The validated run configuration.

use super::raw::{CurveSource, Equation, Method, RawConfig, RawShip};
use super::{ConfigError, Num, Source, check, sea_state};
use crate::integrate::{AdaptiveOptions, DriveOptions};
use crate::models::DuffingParams;
use crate::ship::{Autopilot, Chain, ChainOptions, ManeuveringCurve, Ship};
use std::path::{Path, PathBuf};

/// Where the wave forcing came from.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum WaveSource {
    /// `F` given directly.
    Forcing,
    /// `f` given directly.
    Amplitude,
    /// A named sea state and a wave height (metres).
    SeaState {
        /// Band name.
        name: String,
        /// Wave height H in metres (f = H/2).
        wave_height_m: f64,
    },
}

/// A ship-derived model: the chain of Table 1 → Eq 17 and its wave forcing.
#[derive(Debug, Clone, PartialEq)]
pub struct ShipModel {
    /// The ship data.
    pub ship: Ship,
    /// Where the ship data came from (a file, or `None` for inline).
    pub ship_file: Option<PathBuf>,
    /// The autopilot.
    pub autopilot: Autopilot,
    /// Chain options (T3 sign).
    pub options: ChainOptions,
    /// The maneuvering curve used.
    pub curve: ManeuveringCurve,
    /// Whether H(r) was given or fitted.
    pub curve_source: CurveSource,
    /// The evaluated chain.
    pub chain: Chain,
    /// Wave-moment amplitude f of Eq 15.
    pub f: f64,
    /// How f was specified.
    pub wave: WaveSource,
}

/// The model a run integrates.
#[derive(Debug, Clone, PartialEq)]
pub enum ModelSpec {
    /// Eq 17 with parameters given directly.
    Duffing(DuffingParams),
    /// Derived from ship data (boxed: it is large).
    Ship(Box<ShipModel>),
}

impl ModelSpec {
    /// Eq 17's parameters (for a ship: from the chain, with F = (F/f) f).
    pub fn duffing(&self) -> DuffingParams {
        match self {
            ModelSpec::Duffing(p) => *p,
            ModelSpec::Ship(s) => s.chain.duffing_params(s.f),
        }
    }

    /// The ship model, if ship-derived.
    pub fn ship(&self) -> Option<&ShipModel> {
        match self {
            ModelSpec::Ship(s) => Some(s),
            ModelSpec::Duffing(_) => None,
        }
    }
}

/// Integrator choice and options.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct IntegratorSpec {
    /// The method.
    pub method: Method,
    /// RK4 steps per forcing period.
    pub steps_per_period: u64,
    /// Options of the adaptive methods (`h_max` infinite means "a tenth of the period").
    pub adaptive: AdaptiveOptions,
    /// Step limit and divergence bound.
    pub drive: DriveOptions,
}

impl IntegratorSpec {
    /// The adaptive options for forcing period `period` (fills the default `h_max`).
    pub fn adaptive_for_period(&self, period: f64) -> AdaptiveOptions {
        let mut a = self.adaptive;
        if a.h_max.is_infinite() {
            a.h_max = period / 10.0;
        }
        a
    }
}

/// The time span, in forcing periods.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TimeSpec {
    /// Periods discarded.
    pub transient_periods: u64,
    /// Periods recorded.
    pub record_periods: u64,
    /// Output samples per period.
    pub samples_per_period: u64,
}

/// The model part of a run config (`[duffing]` or `[ship]` with its tables, `[forcing]`,
/// `[integrator]`, `[initial]`, `[time]`, `[simulate]`), validated: what `params`, `simulate`,
/// `sweep`, `hbm` and `compare` integrate.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSpec {
    /// The model.
    pub model: ModelSpec,
    /// Forcing frequency Ω (checked finite and > 0 here, once), if given.
    pub omega: Option<f64>,
    /// Integrator.
    pub integrator: IntegratorSpec,
    /// Initial state [y, y'] of Eq 17.
    pub initial: [f64; 2],
    /// Time span.
    pub time: TimeSpec,
    /// Equation for `simulate`.
    pub equation: Equation,
    /// Lyapunov exponents (`[lyapunov]`), when the command computes them: set by the command's
    /// loader (`simulate`: on by default; `sweep`: off by default), `None` otherwise.
    pub lyapunov: Option<crate::lyapunov::LyapunovOptions>,
    /// `[wave] spectrum`: the sea `simulate` integrates instead of `F cos Ωt` (then `omega`
    /// is its reference frequency, the time base of `[time]`).
    pub sea: Option<Box<super::wave::SeaRun>>,
}

/// The adaptive methods' `h_min` must be below the default `h_max` (a tenth of the forcing
/// period) at forcing frequency `omega` (the highest of a sweep).
pub(super) fn check_h_min(
    src: &Source,
    ig: &IntegratorSpec,
    omega: f64,
) -> Result<(), ConfigError> {
    if ig.method == Method::Rk4 {
        return Ok(());
    }
    let a = ig.adaptive_for_period(std::f64::consts::TAU / omega);
    if !(a.h_min < a.h_max) {
        return Err(src.error(
            &["integrator", "h_min"],
            format!(
                "h_min = {} must be below h_max = {} (a tenth of the forcing period 2 pi/Omega \
                 at Omega = {}, unless h_max is given)",
                Num(a.h_min),
                Num(a.h_max),
                Num(omega)
            ),
        ));
    }
    Ok(())
}

/// Ω of a run config, or an error naming `forcing.omega` when it has none.
pub(super) fn require_omega(src: &Source, run: &RunSpec) -> Result<f64, ConfigError> {
    run.omega.ok_or_else(|| {
        src.error(
            &["forcing"],
            "missing `omega` in [forcing]: the forcing frequency (nondimensional, > 0) is \
             required for this command",
        )
    })
}

/// Validates the model part of a parsed run config.
pub(super) fn run_spec(src: &Source, raw: &RawConfig) -> Result<RunSpec, ConfigError> {
    let model = match (&raw.duffing, &raw.ship) {
        (Some(_), Some(_)) => {
            return Err(src.error(
                &["ship"],
                "give either [duffing] (Eq 17 parameters) or [ship] (ship data), not both",
            ));
        }
        (None, None) => {
            return Err(src.error(
                &[],
                "the config needs a model: a [duffing] table (gamma, alpha1, alpha2, delta, F) \
                 or a [ship] table with [autopilot], [maneuvering] and [wave]",
            ));
        }
        (Some(d), None) => {
            for (k, t) in [
                ("autopilot", raw.autopilot.is_some()),
                ("maneuvering", raw.maneuvering.is_some()),
                (
                    "wave",
                    raw.wave.as_ref().is_some_and(|w| w.spectrum.is_none()),
                ),
                ("nomoto", raw.nomoto.is_some()),
            ] {
                if t {
                    return Err(src.error(&[k], format!("[{k}] only applies to ship-derived configs ([ship]); with [duffing] give Eq 17's parameters directly")));
                }
            }
            let k = |n: &'static str| ["duffing", n];
            ModelSpec::Duffing(DuffingParams {
                gamma: check::non_negative(src, &k("gamma"), d.gamma)?,
                alpha1: check::finite(src, &k("alpha1"), d.alpha1)?,
                alpha2: check::finite(src, &k("alpha2"), d.alpha2)?,
                delta: check::finite(src, &k("delta"), d.delta)?,
                forcing: check::non_negative(src, &k("F"), d.forcing)?,
            })
        }
        (None, Some(s)) => ModelSpec::Ship(Box::new(ship_model(src, raw, s)?)),
    };

    let omega = match raw.forcing.as_ref().and_then(|f| f.omega) {
        Some(w) => Some(check::positive(src, &["forcing", "omega"], w)?),
        None => None,
    };

    let sea = super::wave::sea_run(src, raw, &model, omega)?;
    let omega = match &sea {
        Some(s) if s.is_irregular() => Some(s.reference_omega),
        _ => omega,
    };

    let ri = raw.integrator.clone().unwrap_or_default();
    let ik = |n: &'static str| ["integrator", n];
    let mut adaptive = AdaptiveOptions {
        h_min: 1e-12,
        ..AdaptiveOptions::default()
    };
    if let Some(v) = ri.rtol {
        adaptive.rtol = check::positive(src, &ik("rtol"), v)?;
    }
    if let Some(v) = ri.atol {
        adaptive.atol = check::positive(src, &ik("atol"), v)?;
    }
    if let Some(v) = ri.h_max {
        adaptive.h_max = check::positive(src, &ik("h_max"), v)?;
    }
    if let Some(v) = ri.h_min {
        adaptive.h_min = check::positive(src, &ik("h_min"), v)?;
    }
    if adaptive.h_min >= adaptive.h_max {
        return Err(src.error(
            &ik("h_min"),
            format!(
                "h_min = {} must be below h_max = {}",
                Num(adaptive.h_min),
                Num(adaptive.h_max)
            ),
        ));
    }
    for (key, v) in [
        ("rtol", ri.rtol),
        ("atol", ri.atol),
        ("h_max", ri.h_max),
        ("h_min", ri.h_min),
    ] {
        if v.is_some() && ri.method == Method::Rk4 {
            return Err(src.error(&ik(key), format!("`{key}` applies to the adaptive methods (dopri5, dop853), not to rk4; rk4 takes `steps_per_period`")));
        }
    }
    if ri.steps_per_period.is_some() && ri.method != Method::Rk4 {
        return Err(src.error(&ik("steps_per_period"), "`steps_per_period` applies to method = \"rk4\" only; the adaptive methods take rtol/atol"));
    }
    let steps_per_period = check::count(
        src,
        &ik("steps_per_period"),
        ri.steps_per_period.unwrap_or(200),
        4,
        1_000_000,
    )?;
    let mut drive = DriveOptions {
        divergence_bound: 1e6,
        ..DriveOptions::default()
    };
    if let Some(v) = ri.max_steps {
        drive.max_steps = check::count(src, &ik("max_steps"), v, 1, u64::MAX)?;
    }
    if let Some(v) = ri.divergence_bound {
        drive.divergence_bound = check::positive(src, &ik("divergence_bound"), v)?;
    }

    let init = raw.initial.clone().unwrap_or_default();
    let initial = [
        check::finite(src, &["initial", "y"], init.y.unwrap_or(0.0))?,
        check::finite(src, &["initial", "ydot"], init.ydot.unwrap_or(0.0))?,
    ];

    let rt = raw.time.clone().unwrap_or_default();
    let time = TimeSpec {
        transient_periods: check::count(
            src,
            &["time", "transient_periods"],
            rt.transient_periods.unwrap_or(200),
            0,
            100_000_000,
        )?,
        record_periods: check::count(
            src,
            &["time", "record_periods"],
            rt.record_periods.unwrap_or(100),
            1,
            100_000_000,
        )?,
        samples_per_period: check::count(
            src,
            &["time", "samples_per_period"],
            rt.samples_per_period.unwrap_or(64),
            4,
            100_000,
        )?,
    };

    let equation = raw
        .simulate
        .as_ref()
        .map(|s| s.equation)
        .unwrap_or_default();
    if equation != Equation::Eq17 && model.ship().is_none() {
        return Err(src.error(&["simulate", "equation"], "eq15, eq10 and abkowitz are dimensional ship models: they need a ship-derived config ([ship]); use eq17 with [duffing]"));
    }
    let integrator = IntegratorSpec {
        method: ri.method,
        steps_per_period,
        adaptive,
        drive,
    };
    if let Some(w) = omega {
        check_h_min(src, &integrator, w)?;
    }
    if let Some(s) = &sea {
        super::wave::check_rk4_step(src, s, integrator.method, integrator.steps_per_period)?;
    }
    Ok(RunSpec {
        model,
        omega,
        integrator,
        initial,
        time,
        equation,
        lyapunov: None,
        sea,
    })
}

fn ship_model(src: &Source, raw: &RawConfig, rs: &RawShip) -> Result<ShipModel, ConfigError> {
    let (ship, ship_file) = resolve_ship(src, rs)?;
    let ra = raw.autopilot.as_ref().ok_or_else(|| {
        src.error(
            &["ship"],
            "a ship-derived config needs an [autopilot] table with kp and kd",
        )
    })?;
    let autopilot = Autopilot {
        kp: check::finite(src, &["autopilot", "kp"], ra.kp)?,
        kd: check::finite(src, &["autopilot", "kd"], ra.kd)?,
        law: ra.law,
    };
    let options = ChainOptions {
        t3: raw.nomoto.as_ref().map(|n| n.t3).unwrap_or_default(),
    };
    let rm = raw.maneuvering.clone().ok_or_else(|| {
        src.error(&["ship"], "a ship-derived config needs a [maneuvering] table: H(r) = a r + b r^2 + c r^3 + d (source = \"given\" with a, b, c, d)")
    })?;
    let mk = |n: &'static str| ["maneuvering", n];
    let curve = match rm.source {
        CurveSource::Given => {
            if rm.fit_max_rudder_deg.is_some() {
                return Err(src.error(
                    &mk("fit_max_rudder_deg"),
                    "applies to source = \"fit\" only",
                ));
            }
            let need = |name: &'static str, v: Option<f64>| {
                v.ok_or_else(|| src.error(&["maneuvering"], format!("missing `{name}`: source = \"given\" needs a and c (b and d default to 0)")))
            };
            ManeuveringCurve {
                a: check::finite(src, &mk("a"), need("a", rm.a)?)?,
                b: check::finite(src, &mk("b"), rm.b.unwrap_or(0.0))?,
                c: check::finite(src, &mk("c"), need("c", rm.c)?)?,
                d: check::finite(src, &mk("d"), rm.d.unwrap_or(0.0))?,
            }
        }
        CurveSource::Fit => super::abkowitz::fitted_curve(src, raw, &ship, &rm)?,
    };
    let chain = Chain::new(&ship, &autopilot, &curve, &options)
        .map_err(|e| src.error(&["ship"], format!("the parameter chain fails: {e}")))?;
    let (f, wave) = wave_amplitude(src, raw, &chain)?;
    Ok(ShipModel {
        ship,
        ship_file,
        autopilot,
        options,
        curve,
        curve_source: rm.source,
        chain,
        f,
        wave,
    })
}

fn wave_amplitude(
    src: &Source,
    raw: &RawConfig,
    chain: &Chain,
) -> Result<(f64, WaveSource), ConfigError> {
    let w = raw.wave.clone().ok_or_else(|| {
        src.error(
            &["ship"],
            "a ship-derived config needs a [wave] table with one of F, f or sea_state",
        )
    })?;
    if super::wave::is_irregular(&w)
        && let Some(hs) = super::wave::given_hs(src, &w)?
    {
        // f = Hs/2: the regular wave of the same height (what `params` shows).
        return Ok((hs / 2.0, WaveSource::Amplitude));
    }
    let given = [w.forcing.is_some(), w.f.is_some(), w.sea_state.is_some()];
    if given.iter().filter(|&&g| g).count() != 1 {
        return Err(src.error(&["wave"], "give exactly one of `F` (Eq 17 forcing), `f` (wave-moment amplitude of Eq 15) or `sea_state` (a name from configs/sea_states.toml)"));
    }
    if w.wave_height_m.is_some() && w.sea_state.is_none() {
        return Err(src.error(
            &["wave", "wave_height_m"],
            "applies together with `sea_state` only",
        ));
    }
    let per_f = chain.duffing.F_per_f;
    if let Some(big_f) = w.forcing {
        let big_f = check::non_negative(src, &["wave", "F"], big_f)?;
        return Ok((big_f / per_f, WaveSource::Forcing));
    }
    if let Some(f) = w.f {
        return Ok((
            check::non_negative(src, &["wave", "f"], f)?,
            WaveSource::Amplitude,
        ));
    }
    let (name, h) = sea_state_height(src, &w)?;
    Ok((
        h / 2.0,
        WaveSource::SeaState {
            name,
            wave_height_m: h,
        },
    ))
}

/// `[wave] sea_state` (and `wave_height_m`): the band's name and the wave height, m.
pub(super) fn sea_state_height(
    src: &Source,
    w: &super::raw::RawWave,
) -> Result<(String, f64), ConfigError> {
    let name = w.sea_state.clone().unwrap_or_default();
    let state = sea_state::find(&name).ok_or_else(|| {
        src.error(
            &["wave", "sea_state"],
            format!(
                "unknown sea state \"{name}\"; known: {}",
                sea_state::names().join(", ")
            ),
        )
    })?;
    let h = match w.wave_height_m {
        Some(h) => {
            let h = check::non_negative(src, &["wave", "wave_height_m"], h)?;
            if !state.contains(h) {
                let band = match state.height_max_m {
                    Some(m) => format!("{} to {} m", Num(state.height_min_m), Num(m)),
                    None => format!("above {} m", Num(state.height_min_m)),
                };
                return Err(src.error(
                    &["wave", "wave_height_m"],
                    format!(
                        "{} m is outside the band of sea state \"{}\" ({band})",
                        Num(h),
                        state.name
                    ),
                ));
            }
            h
        }
        None => state.representative_height_m.ok_or_else(|| {
            src.error(
                &["wave", "sea_state"],
                format!(
                    "sea state \"{}\" is open-ended (above {} m): give `wave_height_m`",
                    state.name, state.height_min_m
                ),
            )
        })?,
    };
    Ok((state.name, h))
}

pub(crate) fn resolve_ship(
    src: &Source,
    rs: &RawShip,
) -> Result<(Ship, Option<PathBuf>), ConfigError> {
    let inline =
        rs.m.is_some() || rs.Iz.is_some() || rs.coefficients.is_some() || rs.length_m.is_some();
    let (ship, file) = match &rs.file {
        Some(f) => {
            if inline {
                return Err(src.error(
                    &["ship", "file"],
                    "give either `file` or the ship data inline, not both",
                ));
            }
            let base = src.path.parent().unwrap_or(Path::new("."));
            let p = base.join(f);
            let ship_src = Source::read(&p)
                .map_err(|e| {
                    src.error(
                        &["ship", "file"],
                        format!("cannot read ship file {}: {}", p.display(), e.message),
                    )
                })?
                .with_overrides(&src.ship_file_overrides())?;
            let ship: Ship = ship_src.parse()?;
            check_ship(&ship_src, &ship, &[])?;
            (ship, Some(p))
        }
        None => {
            let need = |name: &'static str, v: Option<f64>| {
                v.ok_or_else(|| src.error(&["ship"], format!("missing `{name}`: an inline ship needs m, Iz, length_m, speed_mps (or use `file = \"...\"`)")))
            };
            let ship = Ship {
                name: rs.name.clone().unwrap_or_default(),
                m: need("m", rs.m)?,
                Iz: need("Iz", rs.Iz)?,
                xG: rs.xG.unwrap_or(0.0),
                u0: rs.u0.unwrap_or(1.0),
                length_m: need("length_m", rs.length_m)?,
                speed_mps: need("speed_mps", rs.speed_mps)?,
                coefficients: rs.coefficients.unwrap_or_default(),
            };
            check_ship(src, &ship, &["ship"])?;
            (ship, None)
        }
    };
    Ok((ship, file))
}

pub(crate) fn check_ship(src: &Source, ship: &Ship, prefix: &[&str]) -> Result<(), ConfigError> {
    let key = |k: &'static str| {
        let mut v: Vec<&str> = prefix.to_vec();
        v.push(k);
        v
    };
    check::positive(src, &key("m"), ship.m)?;
    check::positive(src, &key("Iz"), ship.Iz)?;
    check::finite(src, &key("xG"), ship.xG)?;
    check::positive(src, &key("u0"), ship.u0)?;
    check::positive(src, &key("length_m"), ship.length_m)?;
    check::positive(src, &key("speed_mps"), ship.speed_mps)?;
    for (name, v) in ship.coefficients.entries() {
        if !v.is_finite() {
            let mut k: Vec<&str> = prefix.to_vec();
            k.push("coefficients");
            k.push(name);
            return Err(src.error(&k, format!("{} is not a finite number", Num(v))));
        }
    }
    Ok(())
}
