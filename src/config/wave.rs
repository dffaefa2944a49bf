//! `[wave] spectrum`: an irregular sea for `yawdyn simulate` (issue 15), validated into a
//! [`SeaRun`] — the realised sea, the factor F/f that maps its elevation to Eq 17's forcing
//! (Eq 13, ERRATA 9), the time units, and the statistics' thresholds.
//!
//! Keys (all in `[wave]`; `docs/waves.md` has the formulas):
//!
//! | key | meaning | range, default |
//! |---|---|---|
//! | `spectrum` | `"pierson_moskowitz"` (`"pm"`), `"bretschneider"` (`"ittc"`), `"jonswap"`, or `"regular"` | — |
//! | `hs_m` | significant wave height Hs, m; or `sea_state` (Table 3 band → its representative height, or `wave_height_m`) | > 0 |
//! | `tp_s` | peak period Tp, s (Bretschneider, JONSWAP; not PM, whose peak follows from Hs) | > 0 |
//! | `gamma`, `sigma_a`, `sigma_b` | JONSWAP's peak enhancement and widths | γ in [1, 10], 3.3; 0.07, 0.09 |
//! | `heading_deg` | heading relative to the waves, 180 = head seas (ship-derived configs) | [−180, 360], 180 |
//! | `components`, `seed` | realisation: number of components, seed | 1..=100000, 200; 0 |
//! | `omega_min_rad_s`, `omega_max_rad_s` | frequency cut-offs, holding ≥ 90 % of m0 | 0.5 ωp, 5 ωp |
//! | `time_unit_s` | `[duffing]` configs: seconds per unit of Eq 17's time | > 0, 1 |
//! | `threshold_y`, `threshold_deg_s` | the statistics' exceedance thresholds on y and on r (deg/s) | finite |
//!
//! `spectrum = "regular"` runs the one regular wave of `F`, `f` or `sea_state` at
//! `[forcing] omega` through the irregular path (one component, phase 0): the same numbers as
//! without `spectrum`, plus the elevation, moment and statistics. With a spectrum, `[forcing]
//! omega` is not given: the time span (`[time]`, in periods) counts periods of the spectrum's
//! peak encounter frequency.
//!
//! With `[ship]` the sea is met at the ship's speed on `heading_deg` (encounter frequencies),
//! F/f is the chain's, the time unit `(L/U)/sqrt(b11)`. With `[duffing]` the ship is at rest,
//! the time unit is `time_unit_s` and F/f = `2 F / Hs`: `[duffing] F` is the forcing of a
//! regular wave of height Hs (the paper's `F = (F/f) f`, `f = H/2`); for `"regular"` the wave
//! has unit amplitude and F/f = F.

use super::raw::{Equation, RawConfig, RawWave};
use super::{Command, ConfigError, ModelSpec, Num, Source, check};
use crate::integrate::Method;
use crate::waves::{
    Encounter, EncounterSpectrum, Realisation, RealisationOptions, SeaSpec, Spectrum, SpectrumKind,
    WaveError, WaveForcing,
};
use serde::{Deserialize, Serialize};

/// `[wave] spectrum`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SeaKind {
    /// The config's one regular wave, as a one-component sea.
    Regular,
    /// Pierson–Moskowitz (Hs only).
    #[serde(alias = "pm", alias = "pierson-moskowitz")]
    PiersonMoskowitz,
    /// ITTC / Bretschneider (Hs, Tp).
    #[serde(alias = "ittc")]
    Bretschneider,
    /// JONSWAP (Hs, Tp, γ).
    Jonswap,
}

impl SeaKind {
    /// The spectrum, `None` for `regular`.
    pub fn spectrum(self) -> Option<SpectrumKind> {
        match self {
            SeaKind::Regular => None,
            SeaKind::PiersonMoskowitz => Some(SpectrumKind::PiersonMoskowitz),
            SeaKind::Bretschneider => Some(SpectrumKind::Bretschneider),
            SeaKind::Jonswap => Some(SpectrumKind::Jonswap),
        }
    }

    /// The config name.
    pub fn name(self) -> &'static str {
        self.spectrum().map_or("regular", SpectrumKind::name)
    }
}

/// The largest `h ω_max` an RK4 step may take under an irregular sea (the fastest component
/// is then resolved with about 13 steps per period).
pub const RK4_MAX_PHASE_PER_STEP: f64 = 0.5;

/// A validated sea of a run: what `simulate` integrates instead of `F cos Ωt`.
#[derive(Debug, Clone, PartialEq)]
pub struct SeaRun {
    /// `spectrum`.
    pub kind: SeaKind,
    /// The sea as configured (`None` for `regular`).
    pub sea: Option<SeaSpec>,
    /// The validated spectrum (`None` for `regular`).
    pub spectrum: Option<Spectrum>,
    /// The realised sea (encounter frequencies in rad/s; for `regular`, the one wave in
    /// Eq 17's time).
    pub realisation: Realisation,
    /// Eq 17's frequency per realisation frequency (seconds per Eq 17 time unit, or 1 for
    /// `regular`).
    pub eq17_scale: f64,
    /// Eq 15's (prime time) frequency per realisation frequency (ship-derived only).
    pub eq15_scale: Option<f64>,
    /// Seconds per unit of Eq 17's time (1 for `[duffing]` `regular`).
    pub seconds_per_t: f64,
    /// F/f: Eq 17's forcing per metre of wave elevation.
    pub force_per_m: f64,
    /// The ship's speed (0 with `[duffing]`), m/s.
    pub speed_mps: f64,
    /// The reference frequency Ω of the time span (Eq 17 units): `[forcing] omega` for
    /// `regular`, the peak encounter frequency otherwise.
    pub reference_omega: f64,
    /// `threshold_y`.
    pub threshold_y: Option<f64>,
    /// `threshold_deg_s`.
    pub threshold_deg_s: Option<f64>,
}

impl SeaRun {
    /// Whether this is a spectrum (not `regular`).
    pub fn is_irregular(&self) -> bool {
        self.kind != SeaKind::Regular
    }

    /// Eq 17's forcing `F(t) = Σ (F/f) a_i cos(ω_i t + φ_i)` (Eq 17 time).
    pub fn eq17_forcing(&self) -> Result<WaveForcing, WaveError> {
        self.realisation.forcing(self.force_per_m, self.eq17_scale)
    }

    /// Eq 15's forcing `f(t) = η(t)` in prime time (ship-derived only).
    pub fn eq15_forcing(&self) -> Option<Result<WaveForcing, WaveError>> {
        self.eq15_scale.map(|s| self.realisation.forcing(1.0, s))
    }

    /// The elevation η at Eq 17 time `t`, m.
    pub fn elevation(&self, t: f64) -> f64 {
        self.realisation.elevation(t * self.eq17_scale)
    }

    /// The cut-off range in wave frequency (before the encounter map), rad/s.
    pub fn wave_range(&self) -> Option<(f64, f64)> {
        use crate::waves::realisation::{DEFAULT_OMEGA_MAX_PER_PEAK, DEFAULT_OMEGA_MIN_PER_PEAK};
        let (spectrum, sea) = (self.spectrum?, self.sea.as_ref()?);
        let wp = spectrum.peak_frequency();
        Some((
            sea.realisation
                .omega_min
                .unwrap_or(DEFAULT_OMEGA_MIN_PER_PEAK * wp),
            sea.realisation
                .omega_max
                .unwrap_or(DEFAULT_OMEGA_MAX_PER_PEAK * wp),
        ))
    }

    /// The target forcing spectrum in Eq 17 units, `S_F(ω) = (F/f)² S_e(ω/T)/T` with `T` the
    /// seconds per Eq 17 time unit, zero outside the cut-off range; `None` for `regular` and
    /// where the encounter map is not monotone over the range (following seas).
    pub fn forcing_density(&self) -> Option<impl Fn(f64) -> f64 + '_> {
        self.density_in(self.force_per_m, self.eq17_scale)
    }

    /// The target density of the forcing `k η(t)` in a model time of `t` seconds per unit
    /// (`(k, t)` = (F/f, `eq17_scale`) for Eq 17's forcing, (1, `eq15_scale`) for Eq 15's
    /// `f(t) = η(t)` in prime time): `k² S_e(ω/t)/t`, otherwise as [`Self::forcing_density`].
    pub fn density_in(&self, k: f64, t: f64) -> Option<impl Fn(f64) -> f64 + '_> {
        let (spectrum, sea) = (self.spectrum?, self.sea.as_ref()?);
        let (lo, hi) = self.wave_range()?;
        let encounter = Encounter::new(self.speed_mps, sea.heading_deg).ok()?;
        let es = EncounterSpectrum::new(spectrum, encounter, hi).ok()?;
        let lo_e = encounter.omega_e(lo);
        Some(move |w: f64| {
            if w / t < lo_e {
                0.0
            } else {
                es.forcing_density(w, k, t)
            }
        })
    }
}

/// A spectrum runs with `simulate` (and is ignored by `params`, `turn`, `trial`): an error
/// for `sweep`, `hbm` and `compare`.
pub(super) fn check_command(
    src: &Source,
    raw: &RawConfig,
    command: Command,
) -> Result<(), ConfigError> {
    let kind = raw.wave.as_ref().and_then(|w| w.spectrum);
    // `yawdyn sweep` on a config with `[monte_carlo]` runs an ensemble of simulations.
    let ensemble = command == Command::Sweep && raw.monte_carlo.is_some();
    match kind {
        Some(kind)
            if !ensemble
                && !matches!(
                    command,
                    Command::Simulate | Command::Params | Command::Turn | Command::Trial
                ) =>
        {
            Err(src.error(
                &["wave", "spectrum"],
                format!(
                    "`yawdyn {}` runs regular waves only; irregular seas (spectrum = \"{}\") run \
                 with `yawdyn simulate`, or as a Monte Carlo ensemble with `yawdyn sweep` and a \
                 [monte_carlo] table (remove `spectrum` for this command)",
                    command.name(),
                    kind.name()
                ),
            ))
        }
        _ => Ok(()),
    }
}

/// Whether `[wave]` asks for an irregular sea (a spectrum other than `regular`).
pub(super) fn is_irregular(w: &RawWave) -> bool {
    w.spectrum.is_some_and(|k| k != SeaKind::Regular)
}

/// For a spectrum: the keys that give no wave height must be absent, and Hs comes from
/// `hs_m` or a sea state (`sea_state`, `wave_height_m` as the regular-wave mapping reads
/// them). Returns `Some(hs_m)` when `hs_m` is given, `None` when the sea state gives it.
pub(super) fn given_hs(src: &Source, w: &RawWave) -> Result<Option<f64>, ConfigError> {
    let kind = w.spectrum.map_or("regular", SeaKind::name);
    for (k, given) in [("F", w.forcing.is_some()), ("f", w.f.is_some())] {
        if given {
            return Err(src.error(
                &["wave", k],
                format!(
                    "does not apply with spectrum = \"{kind}\": give the sea by `hs_m` (or \
                     `sea_state`), the forcing follows from F/f"
                ),
            ));
        }
    }
    match (w.hs_m, &w.sea_state) {
        (Some(_), Some(_)) => Err(src.error(
            &["wave", "hs_m"],
            "give either `hs_m` or `sea_state` (its representative height), not both",
        )),
        (None, None) => Err(src.error(
            &["wave"],
            format!(
                "spectrum = \"{kind}\" needs the significant wave height: `hs_m` (> 0) or \
                 `sea_state` (a name from configs/sea_states.toml)"
            ),
        )),
        (Some(h), None) => Ok(Some(positive_hs(src, h)?)),
        (None, Some(_)) => Ok(None),
    }
}

fn positive_hs(src: &Source, h: f64) -> Result<f64, ConfigError> {
    if h.is_finite() && h > 0.0 {
        Ok(h)
    } else {
        Err(src.error(
            &["wave", "hs_m"],
            format!(
                "{} is out of range: allowed finite and > 0 (the significant wave height, m)",
                Num(h)
            ),
        ))
    }
}

/// A [`WaveError`] as a config error at the key it names.
fn wave_error(src: &Source, e: WaveError) -> ConfigError {
    let key: &str = match &e {
        WaveError::InvalidParameter { name, .. } | WaveError::NotApplicable { name, .. } => name,
        WaveError::CutoffOutsideSpectrum { .. } => "omega_min_rad_s",
        WaveError::EncounterNotMonotone { .. } => "omega_max_rad_s",
        WaveError::OpenSeaStateBand { .. } => "sea_state",
        WaveError::MissingParameter { .. } => "",
    };
    if key.is_empty() {
        src.error(&["wave"], e.to_string())
    } else {
        src.error(&["wave", key], e.to_string())
    }
}

/// The keys that apply to a spectrum only, with whether they are given.
fn spectrum_keys(w: &RawWave) -> [(&'static str, bool); 11] {
    [
        ("hs_m", w.hs_m.is_some()),
        ("tp_s", w.tp_s.is_some()),
        ("gamma", w.gamma.is_some()),
        ("sigma_a", w.sigma_a.is_some()),
        ("sigma_b", w.sigma_b.is_some()),
        ("heading_deg", w.heading_deg.is_some()),
        ("components", w.components.is_some()),
        ("seed", w.seed.is_some()),
        ("omega_min_rad_s", w.omega_min_rad_s.is_some()),
        ("omega_max_rad_s", w.omega_max_rad_s.is_some()),
        ("time_unit_s", w.time_unit_s.is_some()),
    ]
}

/// Validates `[wave] spectrum` and its keys. `omega` is `[forcing] omega` as validated; the
/// run's model is `model`.
pub(super) fn sea_run(
    src: &Source,
    raw: &RawConfig,
    model: &ModelSpec,
    omega: Option<f64>,
) -> Result<Option<Box<SeaRun>>, ConfigError> {
    let Some(w) = raw.wave.as_ref() else {
        return Ok(None);
    };
    let Some(kind) = w.spectrum else {
        for (k, given) in spectrum_keys(w)
            .into_iter()
            .chain([("threshold_y", w.threshold_y.is_some())])
            .chain([("threshold_deg_s", w.threshold_deg_s.is_some())])
        {
            if given {
                return Err(src.error(
                    &["wave", k],
                    "applies to irregular seas only: add `spectrum = \"jonswap\"` (or \
                     \"pierson_moskowitz\", \"bretschneider\", \"regular\")",
                ));
            }
        }
        return Ok(None);
    };
    let ship = model.ship();
    if raw.simulate.as_ref().map(|s| s.equation) == Some(Equation::Eq10) {
        return Err(src.error(
            &["simulate", "equation"],
            "eq10 (the linear Nomoto model) does not run under [wave] spectrum; use eq17 or eq15",
        ));
    }
    let threshold = |k: &'static str, v: Option<f64>| match v {
        Some(v) => check::finite(src, &["wave", k], v).map(Some),
        None => Ok(None),
    };
    let threshold_y = threshold("threshold_y", w.threshold_y)?;
    let threshold_deg_s = threshold("threshold_deg_s", w.threshold_deg_s)?;
    if threshold_deg_s.is_some() && ship.is_none() {
        return Err(src.error(
            &["wave", "threshold_deg_s"],
            "the yaw rate in deg/s needs a ship-derived config ([ship]); use threshold_y",
        ));
    }
    let params = model.duffing();
    let Some(spectrum_kind) = kind.spectrum() else {
        // The config's regular wave, in Eq 17's time.
        for (k, given) in spectrum_keys(w) {
            if given {
                return Err(src.error(
                    &["wave", k],
                    "does not apply to spectrum = \"regular\" (the one wave of F, f or \
                     sea_state at [forcing] omega)",
                ));
            }
        }
        if ship.is_none() {
            for (k, given) in [
                ("F", w.forcing.is_some()),
                ("f", w.f.is_some()),
                ("sea_state", w.sea_state.is_some()),
            ] {
                if given {
                    return Err(src.error(
                        &["wave", k],
                        "does not apply with [duffing]: spectrum = \"regular\" is [duffing] F \
                         cos(Omega t) (a unit wave times F/f = F)",
                    ));
                }
            }
        }
        let Some(omega) = omega else {
            return Err(src.error(
                &["forcing"],
                "spectrum = \"regular\" needs `omega` in [forcing] (the wave's frequency)",
            ));
        };
        let (amplitude, force_per_m, eq15_scale, seconds_per_t) = match ship {
            Some(s) => {
                let w17 = s.chain.duffing.omega;
                (
                    s.f,
                    s.chain.duffing.F_per_f,
                    Some(w17),
                    s.ship.time_unit_s() / w17,
                )
            }
            None => (1.0, params.forcing, None, 1.0),
        };
        let realisation = Realisation::regular(amplitude, omega).map_err(|e| wave_error(src, e))?;
        return Ok(Some(Box::new(SeaRun {
            kind,
            sea: None,
            spectrum: None,
            realisation,
            eq17_scale: 1.0,
            eq15_scale,
            seconds_per_t,
            force_per_m,
            speed_mps: ship.map_or(0.0, |s| s.ship.speed_mps),
            reference_omega: omega,
            threshold_y,
            threshold_deg_s,
        })));
    };
    if omega.is_some() {
        return Err(src.error(
            &["forcing", "omega"],
            format!(
                "does not apply with spectrum = \"{}\": the sea sets the frequencies, and the \
                 time span counts periods of the peak encounter frequency (remove `omega`)",
                kind.name()
            ),
        ));
    }
    // Hs: hs_m, or the sea state's height (the regular-wave mapping's f = H/2 for a ship).
    let hs = match given_hs(src, w)? {
        Some(h) => h,
        None => match ship {
            Some(s) => 2.0 * s.f,
            None => super::spec::sea_state_height(src, w)?.1,
        },
    };
    let (seconds_per_t, eq15_scale, force_per_m, speed_mps) = match ship {
        Some(s) => {
            if w.time_unit_s.is_some() {
                return Err(src.error(
                    &["wave", "time_unit_s"],
                    "applies to [duffing] configs only (a ship's time unit is (L/U)/sqrt(b11))",
                ));
            }
            let t = s.ship.time_unit_s();
            (
                t / s.chain.duffing.omega,
                Some(t),
                s.chain.duffing.F_per_f,
                s.ship.speed_mps,
            )
        }
        None => {
            if w.heading_deg.is_some() {
                return Err(src.error(
                    &["wave", "heading_deg"],
                    "applies to ship-derived configs only (with [duffing] the sea is met at rest)",
                ));
            }
            let t = match w.time_unit_s {
                Some(t) => check::positive(src, &["wave", "time_unit_s"], t)?,
                None => 1.0,
            };
            (t, None, 2.0 * params.forcing / hs, 0.0)
        }
    };
    let components = match w.components {
        Some(n) if n == 0 || n > crate::waves::realisation::MAX_COMPONENTS as u64 => {
            return Err(src.error(
                &["wave", "components"],
                format!("{n} is out of range: allowed 1 <= components <= 100000"),
            ));
        }
        Some(n) => n as usize,
        None => RealisationOptions::default().components,
    };
    let sigma = match (w.sigma_a, w.sigma_b) {
        (None, None) => None,
        (a, b) => Some((
            a.unwrap_or(crate::waves::spectrum::JONSWAP_SIGMA_A),
            b.unwrap_or(crate::waves::spectrum::JONSWAP_SIGMA_B),
        )),
    };
    let sea = SeaSpec {
        spectrum: spectrum_kind,
        hs_m: hs,
        tp_s: w.tp_s,
        gamma: w.gamma,
        sigma,
        heading_deg: w.heading_deg.unwrap_or(180.0),
        realisation: RealisationOptions {
            components,
            seed: w.seed.unwrap_or(0),
            omega_min: w.omega_min_rad_s,
            omega_max: w.omega_max_rad_s,
        },
    };
    let (spectrum, realisation, reference_omega) =
        realise(&sea, speed_mps, seconds_per_t).map_err(|e| wave_error(src, e))?;
    Ok(Some(Box::new(SeaRun {
        kind,
        sea: Some(sea),
        spectrum: Some(spectrum),
        realisation,
        eq17_scale: seconds_per_t,
        eq15_scale,
        seconds_per_t,
        force_per_m,
        speed_mps,
        reference_omega,
        threshold_y,
        threshold_deg_s,
    })))
}

/// The validated spectrum of `sea`, its realisation met at `speed_mps`, and the reference
/// frequency of the time span in Eq 17 units (`seconds_per_t` seconds per unit): the peak's
/// encounter frequency, or the peak itself where the encounter frequency nearly vanishes (in
/// following seas).
fn realise(
    sea: &SeaSpec,
    speed_mps: f64,
    seconds_per_t: f64,
) -> Result<(Spectrum, Realisation, f64), WaveError> {
    let spectrum = sea.spectrum()?;
    let realisation = sea.realise(speed_mps)?;
    let encounter = Encounter::new(speed_mps, sea.heading_deg)?;
    let wp = spectrum.peak_frequency();
    let wpe = encounter.omega_e(wp).abs();
    let reference_omega = if wpe > 0.1 * wp { wpe } else { wp } * seconds_per_t;
    Ok((spectrum, realisation, reference_omega))
}

impl SeaRun {
    /// The same run under another sea `sea` (e.g. another seed, Hs or Tp of a Monte Carlo
    /// ensemble): the spectrum, the realisation and the reference frequency are made again;
    /// the ship's speed, the time unit and F/f stay (with `[duffing]`, F/f = 2 F / Hs of the
    /// config's own `hs_m`). `None` for `regular`, which has no spectrum to change.
    pub fn with_sea(&self, sea: SeaSpec) -> Option<Result<SeaRun, WaveError>> {
        self.sea.as_ref()?;
        Some(realise(&sea, self.speed_mps, self.seconds_per_t).map(
            |(spectrum, realisation, reference_omega)| SeaRun {
                sea: Some(sea),
                spectrum: Some(spectrum),
                realisation,
                reference_omega,
                ..self.clone()
            },
        ))
    }
}

/// RK4 under an irregular sea: the step must resolve the fastest component,
/// `h ω_max ≤` [`RK4_MAX_PHASE_PER_STEP`] with `h = (2π/Ω) / steps_per_period`.
pub(super) fn check_rk4_step(
    src: &Source,
    sea: &SeaRun,
    method: Method,
    steps_per_period: u64,
) -> Result<(), ConfigError> {
    if method != Method::Rk4 || !sea.is_irregular() {
        return Ok(());
    }
    let w_max = sea.realisation.omega.iter().fold(0.0_f64, |m, &w| m.max(w)) * sea.eq17_scale;
    let period = std::f64::consts::TAU / sea.reference_omega;
    let need = (period * w_max / RK4_MAX_PHASE_PER_STEP).ceil();
    if (steps_per_period as f64) < need {
        return Err(src.error(
            &["integrator", "steps_per_period"],
            format!(
                "{steps_per_period} is too few for this sea: its fastest component (Eq 17 \
                 frequency {}) needs h omega <= {RK4_MAX_PHASE_PER_STEP}, allowed: \
                 steps_per_period >= {need} (per peak period)",
                Num(w_max)
            ),
        ));
    }
    Ok(())
}
