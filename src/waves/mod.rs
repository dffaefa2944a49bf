//! Irregular seas: wave spectra, random wave realisations, and the statistics of a response.
//!
//! The paper (Kambali & Nataraj 2022, Eq 13) forces the yaw model with one regular wave,
//! `f cos(Ω t)`, whose amplitude maps to Eq 17's forcing as `F = (F/f) f` (ERRATA 9: F/f is
//! numerically α2). A real sea is a spectrum; this module turns one into a forcing history that
//! the same models integrate:
//!
//! 1. [`Spectrum`]: Pierson–Moskowitz, ITTC / Bretschneider and JONSWAP wave spectra `S(ω)`
//!    (m² s/rad), their spectral moments, and [`Encounter`]: the frequency a ship meets at speed
//!    `U` and heading β, with the encounter spectrum [`EncounterSpectrum`].
//!    [`significant_height_of_band`]: Table 3's sea states as `Hs`.
//! 2. [`Realisation`]: `η(t) = Σ a_i cos(ω_i t + φ_i)`, `a_i = sqrt(2 S(ω_i) Δω)`, with
//!    frequencies and phases from a seeded [`rng::Xoshiro256StarStar`]; mapped to the yaw moment
//!    with the regular wave's factor F/f and to the model's time unit as a [`WaveForcing`].
//! 3. [`crate::models::IrregularDuffing`]: Eq 17 with `F cos Ωt` replaced by that forcing.
//! 4. [`SeaSpec`]: a config's `[wave]` table as one value (spectrum, heading, realisation).
//! 5. [`stats`]: mean, RMS, significant amplitude, zero-up-crossing period, exceedance of a
//!    time series.
//!
//! Conventions (see `docs/waves.md`): angular frequencies in rad/s, heights in metres, time in
//! seconds until [`Realisation::forcing`] converts to the model's time unit; `g` =
//! [`GRAVITY`]; heading β in degrees with 180° = head seas (waves meeting the bow), 0° =
//! following seas, 90° = beam seas from starboard.

pub mod realisation;
pub mod response;
pub mod rng;
pub mod sea;
pub mod spectrum;
pub mod stats;

pub use realisation::{Realisation, RealisationOptions, WaveForcing};
pub use sea::SeaSpec;
pub use spectrum::{
    Encounter, EncounterSpectrum, GRAVITY, Spectrum, SpectrumKind, significant_height_of_band,
};
pub use stats::{ResponseStats, StatsError, response_stats};

/// A wave parameter out of its range, or a combination that has no meaning. Every message names
/// the parameter (by its config key) and the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WaveError {
    /// One parameter out of its range.
    #[error("{name} = {value} is out of range: allowed {allowed}")]
    InvalidParameter {
        /// The parameter's config key (`hs_m`, `tp_s`, `gamma`, `heading_deg`, ...).
        name: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// The frequency cut-off range leaves out too much of the spectrum.
    #[error(
        "the frequency cut-off [omega_min_rad_s, omega_max_rad_s] = [{omega_min}, {omega_max}] \
         rad/s holds only {:.1} % of the spectrum's variance m0 (its peak is at {omega_peak:.4} \
         rad/s); allowed: a range holding at least {:.0} %, e.g. [0.5, 5] x the peak frequency",
        100.0 * fraction, 100.0 * required
    )]
    CutoffOutsideSpectrum {
        /// Lower cut-off, rad/s.
        omega_min: f64,
        /// Upper cut-off, rad/s.
        omega_max: f64,
        /// The spectrum's peak frequency, rad/s.
        omega_peak: f64,
        /// The fraction of m0 inside the range.
        fraction: f64,
        /// The fraction required.
        required: f64,
    },
    /// In following seas the encounter frequency is not monotone in the wave frequency.
    #[error(
        "following seas (heading_deg = {heading_deg}, speed_mps = {speed_mps}): the encounter \
         frequency peaks at omega = g / (2 U cos beta) = {omega_turn:.4} rad/s, below the \
         cut-off omega_max_rad_s = {omega_max}, so the encounter spectrum is multi-valued there; \
         allowed: omega_max_rad_s < {omega_turn:.4} (or a heading with cos(beta) <= 0). The \
         time-domain realisation is valid at any heading"
    )]
    EncounterNotMonotone {
        /// Heading, degrees.
        heading_deg: f64,
        /// Ship speed, m/s.
        speed_mps: f64,
        /// The turning point `g / (2 U cos β)`, rad/s.
        omega_turn: f64,
        /// The upper cut-off asked for, rad/s.
        omega_max: f64,
    },
    /// A parameter the chosen spectrum needs is missing.
    #[error("spectrum = \"{spectrum}\" needs {name}; allowed: {name} > 0")]
    MissingParameter {
        /// The missing key.
        name: &'static str,
        /// The spectrum.
        spectrum: &'static str,
    },
    /// A parameter the chosen spectrum does not take.
    #[error("{name} does not apply to spectrum = \"{spectrum}\"; allowed: {allowed}")]
    NotApplicable {
        /// The key given.
        name: &'static str,
        /// The spectrum.
        spectrum: &'static str,
        /// What to do instead.
        allowed: &'static str,
    },
    /// A sea state whose band has no representative height (the open top band).
    #[error(
        "sea state \"{name}\" is an open band (no representative height): give hs_m explicitly \
         (allowed: hs_m > {height_min_m} m for this band)"
    )]
    OpenSeaStateBand {
        /// The band's name.
        name: String,
        /// Its lower bound, metres.
        height_min_m: f64,
    },
}

/// `Err(InvalidParameter)` unless `value` is finite and `value > 0`.
pub(crate) fn check_positive(name: &'static str, value: f64) -> Result<f64, WaveError> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(WaveError::InvalidParameter {
            name,
            value,
            allowed: "finite and > 0",
        })
    }
}

/// `Err(InvalidParameter)` unless `value` is finite and in `[lo, hi]`.
pub(crate) fn check_range(
    name: &'static str,
    value: f64,
    lo: f64,
    hi: f64,
    allowed: &'static str,
) -> Result<f64, WaveError> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(WaveError::InvalidParameter {
            name,
            value,
            allowed,
        })
    }
}
