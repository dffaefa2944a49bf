//! Wave spectra `S(ω)` (one-sided, m² s/rad, ω in rad/s), their moments, the encounter
//! frequency, and Table 3's sea states as significant wave heights.
//!
//! # The three spectra, in one form
//!
//! All three are the Bretschneider shape `S(ω) = A ω⁻⁵ exp(−B ω⁻⁴)`, JONSWAP multiplied by a
//! peak enhancement:
//!
//! - **Pierson–Moskowitz** (Pierson & Moskowitz, "A proposed spectral form for fully developed
//!   wind seas based on the similarity theory of S. A. Kitaigorodskii", J. Geophys. Res. 69(24),
//!   1964): `A = α g²`, `B = β (g/U)⁴` with `α = 8.1·10⁻³`, `β = 0.74` and `U` the wind speed
//!   at 19.5 m. One parameter: from the wind speed ([`Spectrum::pierson_moskowitz_wind`]), then
//!   `Hs = 2 sqrt(α/β) U²/g ≈ 0.209 U²/g` and `ωp = (4β/5)^(1/4) g/U ≈ 0.877 g/U`; or from
//!   `Hs` ([`Spectrum::pierson_moskowitz`]) with `B = 4A/Hs²` (≈ 3.11/Hs², Fossen 2021, Sec
//!   10.2), so that `4 sqrt(m0) = Hs` exactly and `ωp = (4B/5)^(1/4)`.
//! - **ITTC / Bretschneider** two-parameter spectrum (15th ITTC 1978; Bretschneider 1959), in
//!   terms of `Hs` and the peak period `Tp = 2π/ωp` ([`Spectrum::bretschneider`]):
//!   `A = (5/16) Hs² ωp⁴`, `B = (5/4) ωp⁴`. Then `m0 = A/(4B) = Hs²/16` exactly. (The ITTC's
//!   `A = 173 Hs²/T1⁴`, `B = 691/T1⁴` is the same spectrum written with the mean period
//!   `T1 = 0.772 Tp`.)
//! - **JONSWAP** (Hasselmann et al., "Measurements of wind-wave growth and swell decay during
//!   the Joint North Sea Wave Project (JONSWAP)", Dtsch. Hydrogr. Z. A8(12), 1973), in the
//!   `Hs`, `Tp` form of DNV-RP-C205 (2010, Sec 3.5.5) and Fossen, *Handbook of Marine Craft
//!   Hydrodynamics and Motion Control*, 2nd ed. (2021), Sec 10.2
//!   ([`Spectrum::jonswap`]):
//!   `S_J(ω) = A_γ S_B(ω) γ^r`, `r = exp(−(ω − ωp)² / (2 σ² ωp²))`, `σ = σa` (default 0.07)
//!   for `ω ≤ ωp` and `σb` (default 0.09) above, with `S_B` the Bretschneider spectrum of the
//!   same `Hs`, `ωp` and the normalising factor `A_γ = 1 − 0.287 ln γ`. The normalisation is
//!   approximate: `4 sqrt(m0)` is within about 1 % of `Hs` for `1 ≤ γ ≤ 7` (tested; 3.5 % low
//!   at the largest accepted `γ = 10`); [`Spectrum::with_exact_hs`] rescales it so that
//!   `4 sqrt(m0) = Hs`. `γ = 1` is Bretschneider exactly; the JONSWAP mean is `γ = 3.3`.
//!
//! # Moments
//!
//! `m_n = ∫ ωⁿ S(ω) dω` ([`Spectrum::moment`]) by composite 8-point Gauss–Legendre quadrature
//! after the substitution `x = ωp/ω` (which maps the `ω⁻⁵` tail onto a polynomial near `x = 0`
//! and the `exp(−B ω⁻⁴)` flank onto a factor below `10⁻⁷⁰⁰` beyond `x = 6`), with the panels
//! split at the peak (where JONSWAP's σ changes). Relative accuracy about `1e-12`. For the
//! Bretschneider shape the closed forms are `m_n = (A/4) B^((n−4)/4) Γ((4−n)/4)` (`n < 4`);
//! `m4` and higher diverge over an infinite range.
//!
//! # Encounter frequency
//!
//! A ship at speed `U` on heading β relative to the waves meets a wave of frequency ω (deep
//! water, wave number `k = ω²/g`) at `ω_e = ω − ω² U cos β / g` (Fossen 2021, Sec 10.2).
//! β = 180° is **head seas** (waves from ahead, `ω_e > ω`), 0° **following seas**, 90° beam
//! seas. `dω_e/dω = 1 − 2 ω U cos β / g`; energy is conserved, `S_e(ω_e) dω_e = S(ω) dω`, so
//! `S_e(ω_e) = S(ω) / |1 − 2 ω U cos β / g|` ([`EncounterSpectrum`]).
//!
//! For `cos β ≤ 0` the map is monotone and one-to-one. In following seas (`cos β > 0`) it rises
//! to the maximum `ω_e = g/(4 U cos β)` at `ω* = g/(2 U cos β)`, where `S_e` is singular, and
//! falls (to negative encounter frequencies: waves overtaking the ship) beyond: `S_e` is then a
//! sum over three branches. [`EncounterSpectrum::new`] therefore refuses (with
//! [`WaveError::EncounterNotMonotone`]) any cut-off `ω_max ≥ ω*` in following seas and defines
//! the density only on the monotone branch. The time-domain realisation
//! ([`crate::waves::Realisation::encountered`]) needs no density and is exact at every heading.

use super::{WaveError, check_positive, check_range};
use std::f64::consts::TAU;

/// Gravitational acceleration, m/s² (standard gravity).
pub const GRAVITY: f64 = 9.80665;

/// Pierson–Moskowitz's Phillips constant α.
pub const PM_ALPHA: f64 = 8.1e-3;
/// Pierson–Moskowitz's β (with the wind speed at 19.5 m).
pub const PM_BETA: f64 = 0.74;
/// JONSWAP's mean peak enhancement factor.
pub const JONSWAP_GAMMA: f64 = 3.3;
/// JONSWAP's spectral width below the peak.
pub const JONSWAP_SIGMA_A: f64 = 0.07;
/// JONSWAP's spectral width above the peak.
pub const JONSWAP_SIGMA_B: f64 = 0.09;
/// The largest peak enhancement accepted (`A_γ = 1 − 0.287 ln γ` stays above 0.33).
pub const JONSWAP_GAMMA_MAX: f64 = 10.0;

/// Which spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SpectrumKind {
    /// Pierson–Moskowitz (1964), one parameter.
    #[serde(alias = "pm")]
    PiersonMoskowitz,
    /// ITTC (1978) / Bretschneider two-parameter spectrum.
    #[serde(alias = "ittc")]
    Bretschneider,
    /// JONSWAP (Hasselmann et al. 1973).
    Jonswap,
}

impl SpectrumKind {
    /// The config name.
    pub fn name(self) -> &'static str {
        match self {
            SpectrumKind::PiersonMoskowitz => "pierson_moskowitz",
            SpectrumKind::Bretschneider => "bretschneider",
            SpectrumKind::Jonswap => "jonswap",
        }
    }
}

/// A validated wave spectrum; see the [module docs](self) for the formulas. One struct for all
/// three (they share the shape `A ω⁻⁵ exp(−B ω⁻⁴)`; [`SpectrumKind`] says which, and only
/// JONSWAP multiplies by its peak enhancement), so that `density` is one branch-light function
/// and the data — not a trait object — selects the spectrum.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spectrum {
    kind: SpectrumKind,
    hs: f64,
    omega_p: f64,
    gamma: f64,
    sigma_a: f64,
    sigma_b: f64,
    /// `A` of `A ω⁻⁵ exp(−B ω⁻⁴)`.
    a: f64,
    /// `B` of `A ω⁻⁵ exp(−B ω⁻⁴)`.
    b: f64,
    /// JONSWAP's `A_γ` (1 otherwise).
    norm: f64,
}

impl Spectrum {
    fn shape(kind: SpectrumKind, hs: f64, a: f64, b: f64) -> Self {
        Self {
            kind,
            hs,
            omega_p: (0.8 * b).powf(0.25),
            gamma: 1.0,
            sigma_a: JONSWAP_SIGMA_A,
            sigma_b: JONSWAP_SIGMA_B,
            a,
            b,
            norm: 1.0,
        }
    }

    /// Pierson–Moskowitz from the significant wave height `hs_m` (> 0): `A = α g²`,
    /// `B = 4A/Hs²`.
    pub fn pierson_moskowitz(hs_m: f64) -> Result<Self, WaveError> {
        let hs = check_positive("hs_m", hs_m)?;
        let a = PM_ALPHA * GRAVITY * GRAVITY;
        Ok(Self::shape(
            SpectrumKind::PiersonMoskowitz,
            hs,
            a,
            4.0 * a / (hs * hs),
        ))
    }

    /// Pierson–Moskowitz from the wind speed at 19.5 m above the sea, `wind_speed_mps` (> 0):
    /// `A = α g²`, `B = β (g/U)⁴`.
    pub fn pierson_moskowitz_wind(wind_speed_mps: f64) -> Result<Self, WaveError> {
        let u = check_positive("wind_speed_mps", wind_speed_mps)?;
        let a = PM_ALPHA * GRAVITY * GRAVITY;
        let b = PM_BETA * pow4(GRAVITY / u);
        Ok(Self::shape(
            SpectrumKind::PiersonMoskowitz,
            (a / b).sqrt() * 2.0,
            a,
            b,
        ))
    }

    /// The ITTC / Bretschneider spectrum of significant height `hs_m` (> 0) and peak period
    /// `tp_s` (> 0).
    pub fn bretschneider(hs_m: f64, tp_s: f64) -> Result<Self, WaveError> {
        let hs = check_positive("hs_m", hs_m)?;
        let wp = TAU / check_positive("tp_s", tp_s)?;
        let wp4 = pow4(wp);
        let mut s = Self::shape(
            SpectrumKind::Bretschneider,
            hs,
            5.0 / 16.0 * hs * hs * wp4,
            1.25 * wp4,
        );
        s.omega_p = wp;
        Ok(s)
    }

    /// JONSWAP with the default widths σa = 0.07, σb = 0.09; `gamma` in `[1, 10]`.
    pub fn jonswap(hs_m: f64, tp_s: f64, gamma: f64) -> Result<Self, WaveError> {
        Self::jonswap_with_widths(hs_m, tp_s, gamma, JONSWAP_SIGMA_A, JONSWAP_SIGMA_B)
    }

    /// JONSWAP with explicit widths `sigma_a`, `sigma_b` in `(0, 1]`.
    pub fn jonswap_with_widths(
        hs_m: f64,
        tp_s: f64,
        gamma: f64,
        sigma_a: f64,
        sigma_b: f64,
    ) -> Result<Self, WaveError> {
        let mut s = Self::bretschneider(hs_m, tp_s)?;
        s.kind = SpectrumKind::Jonswap;
        s.gamma = check_range(
            "gamma",
            gamma,
            1.0,
            JONSWAP_GAMMA_MAX,
            "1 <= gamma <= 10 (peak enhancement; 1 is Bretschneider, 3.3 the JONSWAP mean)",
        )?;
        s.sigma_a = check_range(
            "sigma_a",
            sigma_a,
            f64::MIN_POSITIVE,
            1.0,
            "0 < sigma_a <= 1",
        )?;
        s.sigma_b = check_range(
            "sigma_b",
            sigma_b,
            f64::MIN_POSITIVE,
            1.0,
            "0 < sigma_b <= 1",
        )?;
        s.norm = 1.0 - 0.287 * gamma.ln();
        Ok(s)
    }

    /// DNV-RP-C205's (Sec 3.5.5.5) peak enhancement when none is known: with
    /// `φ = Tp / sqrt(Hs)` (s/√m), γ = 5 for `φ ≤ 3.6`, `exp(5.75 − 1.15 φ)` for `3.6 < φ < 5`,
    /// 1 for `φ ≥ 5`.
    pub fn dnv_gamma(hs_m: f64, tp_s: f64) -> Result<f64, WaveError> {
        let phi = check_positive("tp_s", tp_s)? / check_positive("hs_m", hs_m)?.sqrt();
        Ok(if phi <= 3.6 {
            5.0
        } else if phi < 5.0 {
            (5.75 - 1.15 * phi).exp()
        } else {
            1.0
        })
    }

    /// The same spectrum scaled by `Hs² / (16 m0)`, so that `4 sqrt(m0) = Hs` to quadrature
    /// accuracy (a no-op up to rounding for Pierson–Moskowitz and Bretschneider; for JONSWAP
    /// it replaces the approximate `A_γ`).
    pub fn with_exact_hs(self) -> Self {
        let scale = self.hs * self.hs / (16.0 * self.m0());
        Self {
            a: self.a * scale,
            ..self
        }
    }

    /// Which spectrum this is.
    pub fn kind(&self) -> SpectrumKind {
        self.kind
    }

    /// The nominal significant wave height `Hs`, m (exactly `4 sqrt(m0)` except for JONSWAP,
    /// whose normalisation is approximate).
    pub fn significant_height(&self) -> f64 {
        self.hs
    }

    /// The peak frequency ωp, rad/s (where `S` is largest).
    pub fn peak_frequency(&self) -> f64 {
        self.omega_p
    }

    /// The peak period `Tp = 2π/ωp`, s.
    pub fn peak_period(&self) -> f64 {
        TAU / self.omega_p
    }

    /// JONSWAP's peak enhancement γ (1 for the others).
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// JONSWAP's widths `(σa, σb)` (the defaults for the others, where they are unused).
    pub fn sigmas(&self) -> (f64, f64) {
        (self.sigma_a, self.sigma_b)
    }

    /// The spectral density `S(ω)`, m² s/rad; 0 for `ω ≤ 0`.
    #[inline]
    pub fn density(&self, omega: f64) -> f64 {
        if !(omega > 0.0) {
            return 0.0;
        }
        let w4 = pow4(omega);
        let s = self.a / (w4 * omega) * (-self.b / w4).exp();
        if self.kind != SpectrumKind::Jonswap || self.gamma == 1.0 {
            return s;
        }
        let sigma = if omega <= self.omega_p {
            self.sigma_a
        } else {
            self.sigma_b
        };
        let d = (omega - self.omega_p) / (sigma * self.omega_p);
        s * self.norm * self.gamma.powf((-0.5 * d * d).exp())
    }

    /// The spectral moment `m_n = ∫ ωⁿ S(ω) dω` over `[omega_lo, omega_hi]` (rad/s;
    /// `omega_hi` may be `f64::INFINITY`; infinite for `n ≥ 4` over an infinite range).
    pub fn moment(&self, n: u32, omega_lo: f64, omega_hi: f64) -> f64 {
        if n >= 4 && omega_hi == f64::INFINITY {
            return f64::INFINITY;
        }
        let wp = self.omega_p;
        // x = ωp/ω: ω ∈ [lo, hi] ↔ x ∈ [ωp/hi, ωp/lo]; dω = ωp/x² dx.
        let x_lo = if omega_hi.is_finite() {
            wp / omega_hi
        } else {
            0.0
        };
        let x_hi = if omega_lo > 0.0 {
            (wp / omega_lo).min(X_MAX)
        } else {
            X_MAX
        };
        if !(x_hi > x_lo) {
            return 0.0;
        }
        let f = |x: f64| {
            let w = wp / x;
            ipow(w, n) * self.density(w) * wp / (x * x)
        };
        if x_lo < 1.0 && x_hi > 1.0 {
            gauss_legendre(&f, x_lo, 1.0, PANELS) + gauss_legendre(&f, 1.0, x_hi, PANELS)
        } else {
            gauss_legendre(&f, x_lo, x_hi, PANELS)
        }
    }

    /// `m0` over all frequencies: the variance of the elevation, m².
    pub fn m0(&self) -> f64 {
        self.moment(0, 0.0, f64::INFINITY)
    }

    /// The fraction of `m0` inside `[omega_lo, omega_hi]`.
    pub fn fraction_in(&self, omega_lo: f64, omega_hi: f64) -> f64 {
        self.moment(0, omega_lo, omega_hi) / self.m0()
    }
}

/// `x⁴` as `(x x)(x x)`. Not `powi`: LLVM may constant-fold `powi` with a different rounding
/// than the runtime routine, so the same spectrum could differ in the last bits between call
/// sites.
#[inline(always)]
fn pow4(x: f64) -> f64 {
    (x * x) * (x * x)
}

/// `xⁿ` by repeated multiplication, left to right (deterministic, see [`pow4`]).
#[inline]
pub(crate) fn ipow(x: f64, n: u32) -> f64 {
    let mut p = 1.0;
    for _ in 0..n {
        p *= x;
    }
    p
}

/// Beyond `x = ωp/ω = 6` every spectrum here is below `exp(−1.25 · 6⁴) ≈ 10⁻⁷⁰⁰`.
const X_MAX: f64 = 6.0;
/// Gauss–Legendre panels per side of the peak.
const PANELS: usize = 200;

/// Composite 8-point Gauss–Legendre quadrature of `f` over `[a, b]` with `panels` panels.
fn gauss_legendre(f: &impl Fn(f64) -> f64, a: f64, b: f64, panels: usize) -> f64 {
    const X: [f64; 4] = [
        0.183_434_642_495_649_8,
        0.525_532_409_916_329,
        0.796_666_477_413_626_7,
        0.960_289_856_497_536_3,
    ];
    const W: [f64; 4] = [
        0.362_683_783_378_362,
        0.313_706_645_877_887_3,
        0.222_381_034_453_374_5,
        0.101_228_536_290_376_3,
    ];
    let h = (b - a) / panels as f64;
    let mut sum = 0.0;
    for p in 0..panels {
        let mid = a + (p as f64 + 0.5) * h;
        let half = 0.5 * h;
        for (x, w) in X.iter().zip(&W) {
            sum += w * half * (f(mid - half * x) + f(mid + half * x));
        }
    }
    sum
}

/// A ship's speed and heading relative to the waves: the encounter frequency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Encounter {
    speed_mps: f64,
    heading_deg: f64,
    /// `k = U cos β / g`, s (so that `ω_e = ω − k ω²`).
    k: f64,
}

impl Encounter {
    /// Speed `speed_mps` (≥ 0) and heading `heading_deg` in `[−180, 360]` (180 = head seas,
    /// 0 = following seas, 90 = beam seas).
    pub fn new(speed_mps: f64, heading_deg: f64) -> Result<Self, WaveError> {
        let u = check_range(
            "speed_mps",
            speed_mps,
            0.0,
            f64::MAX,
            "finite and >= 0 (the ship's speed through the water)",
        )?;
        let h = check_range(
            "heading_deg",
            heading_deg,
            -180.0,
            360.0,
            "-180 <= heading_deg <= 360 (180 = head seas, 0 = following seas, 90 = beam seas)",
        )?;
        Ok(Self {
            speed_mps: u,
            heading_deg: h,
            k: u * h.to_radians().cos() / GRAVITY,
        })
    }

    /// A ship at rest (`ω_e = ω`).
    pub fn at_rest() -> Self {
        Self {
            speed_mps: 0.0,
            heading_deg: 180.0,
            k: 0.0,
        }
    }

    /// Speed, m/s.
    pub fn speed_mps(&self) -> f64 {
        self.speed_mps
    }

    /// Heading, degrees.
    pub fn heading_deg(&self) -> f64 {
        self.heading_deg
    }

    /// The encounter frequency `ω_e = ω − ω² U cos β / g` (negative for waves that overtake
    /// the ship).
    #[inline]
    pub fn omega_e(&self, omega: f64) -> f64 {
        omega - self.k * omega * omega
    }

    /// `dω_e/dω = 1 − 2 ω U cos β / g`.
    #[inline]
    pub fn d_omega_e(&self, omega: f64) -> f64 {
        1.0 - 2.0 * self.k * omega
    }

    /// In following seas (`cos β > 0`, `U > 0`) the wave frequency `g/(2 U cos β)` where `ω_e`
    /// peaks (and `S_e` is singular); `None` where the map is monotone everywhere.
    pub fn turning_frequency(&self) -> Option<f64> {
        (self.k > 0.0).then(|| 0.5 / self.k)
    }

    /// The wave frequency ω on the monotone branch that is met at `omega_e` (`None` when no
    /// such ω ≥ 0 exists): `ω = 2 ω_e / (1 + sqrt(1 − 4 k ω_e))`, `k = U cos β / g`.
    pub fn omega_from_encounter(&self, omega_e: f64) -> Option<f64> {
        let disc = 1.0 - 4.0 * self.k * omega_e;
        if !(omega_e >= 0.0 && disc >= 0.0) {
            return None;
        }
        Some(2.0 * omega_e / (1.0 + disc.sqrt()))
    }
}

/// The encounter spectrum `S_e(ω_e) = S(ω) / |dω_e/dω|` of a spectrum cut off at `omega_max`,
/// on the monotone branch of the encounter map (see the [module docs](self)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EncounterSpectrum {
    spectrum: Spectrum,
    encounter: Encounter,
    omega_max: f64,
}

impl EncounterSpectrum {
    /// Checks that `[0, omega_max]` lies on the monotone branch (`omega_max` > 0, and below
    /// `g/(2 U cos β)` in following seas; infinite is allowed for `cos β ≤ 0`).
    pub fn new(
        spectrum: Spectrum,
        encounter: Encounter,
        omega_max: f64,
    ) -> Result<Self, WaveError> {
        if !(omega_max > 0.0) {
            return Err(WaveError::InvalidParameter {
                name: "omega_max_rad_s",
                value: omega_max,
                allowed: "> 0",
            });
        }
        if let Some(turn) = encounter.turning_frequency()
            && !(omega_max < turn)
        {
            return Err(WaveError::EncounterNotMonotone {
                heading_deg: encounter.heading_deg,
                speed_mps: encounter.speed_mps,
                omega_turn: turn,
                omega_max,
            });
        }
        Ok(Self {
            spectrum,
            encounter,
            omega_max,
        })
    }

    /// The largest encounter frequency with energy, `ω_e(omega_max)`.
    pub fn omega_e_max(&self) -> f64 {
        self.encounter.omega_e(self.omega_max)
    }

    /// The forcing spectrum a model sees, in its own units: with `k` the force per metre of
    /// wave amplitude (F/f) and `T` the model's time unit in seconds, the model frequency
    /// `ω_m = T ω_e` and `S_F(ω_m) = k² S_e(ω_m / T) / T`, so that `∫ S_F dω_m = k² ∫ S_e dω_e`
    /// (the variance of [`crate::waves::WaveForcing`] in expectation). A linear model's response
    /// spectrum is `|H(ω_m)|² S_F(ω_m)`; a sampled one is
    /// [`crate::analysis::spectrum::Spectrum`]'s `power / d_omega`.
    pub fn forcing_density(
        &self,
        omega_model: f64,
        force_per_amplitude: f64,
        seconds_per_model_time: f64,
    ) -> f64 {
        let k = force_per_amplitude;
        let t = seconds_per_model_time;
        k * k * self.density(omega_model / t) / t
    }

    /// `S_e(ω_e)`, m² s/rad; 0 outside `(0, ω_e(omega_max)]`.
    pub fn density(&self, omega_e: f64) -> f64 {
        match self.encounter.omega_from_encounter(omega_e) {
            Some(w) if w <= self.omega_max => {
                self.spectrum.density(w) / self.encounter.d_omega_e(w).abs()
            }
            _ => 0.0,
        }
    }
}

/// The significant wave height used for a Table 3 sea state with a spectrum: the band's
/// `representative_height_m` (0.8 × its upper bound, `configs/sea_states.toml`), the same
/// height the regular-wave mapping uses for `H = 2f`. Table 3's heights (after the WMO
/// sea-state code) are significant wave heights, so a sea state named in a config means the
/// same height for a regular and for an irregular sea; `"rough"` (2.5–4 m) gives `Hs = 3.2 m`.
/// The open top band ("phenomenal", > 14 m) has no representative height:
/// [`WaveError::OpenSeaStateBand`].
pub fn significant_height_of_band(
    name: &str,
    height_min_m: f64,
    representative_height_m: Option<f64>,
) -> Result<f64, WaveError> {
    match representative_height_m {
        Some(h) => check_positive("hs_m", h),
        None => Err(WaveError::OpenSeaStateBand {
            name: name.to_string(),
            height_min_m,
        }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Γ(3/4) and Γ(1/2) = sqrt(π), for the closed-form moments.
    const GAMMA_3_4: f64 = 1.225_416_702_465_177_6;

    fn closed_moments(a: f64, b: f64) -> [f64; 3] {
        [
            a / (4.0 * b),
            a / 4.0 * b.powf(-0.75) * GAMMA_3_4,
            a / 4.0 * (std::f64::consts::PI / b).sqrt(),
        ]
    }

    #[test]
    fn bretschneider_moments_match_closed_forms() {
        let s = Spectrum::bretschneider(3.0, 9.0).unwrap();
        let c = closed_moments(s.a, s.b);
        for (n, want) in c.iter().enumerate() {
            let got = s.moment(n as u32, 0.0, f64::INFINITY);
            assert!((got / want - 1.0).abs() < 1e-10, "m{n}: {got} vs {want}");
        }
        assert!((4.0 * s.m0().sqrt() - 3.0).abs() < 1e-9);
    }

    #[test]
    fn pm_from_wind_and_from_hs_agree() {
        let w = Spectrum::pierson_moskowitz_wind(15.0).unwrap();
        let h = Spectrum::pierson_moskowitz(w.significant_height()).unwrap();
        assert!((w.b / h.b - 1.0).abs() < 1e-12);
        assert!((w.omega_p / h.omega_p - 1.0).abs() < 1e-12);
        // Hs = 2 sqrt(α/β) U²/g ≈ 0.2092 U²/g, ωp ≈ 0.8772 g/U.
        let u: f64 = 15.0;
        assert!((w.significant_height() / (u * u / GRAVITY) - 0.2092).abs() < 1e-4);
        assert!((w.omega_p / (GRAVITY / u) - 0.877_2).abs() < 1e-4);
    }

    #[test]
    fn density_peaks_at_the_peak_frequency() {
        for s in [
            Spectrum::pierson_moskowitz(2.0).unwrap(),
            Spectrum::bretschneider(2.0, 7.0).unwrap(),
            Spectrum::jonswap(2.0, 7.0, 3.3).unwrap(),
        ] {
            let wp = s.peak_frequency();
            let p = s.density(wp);
            for f in [0.98, 0.995, 1.005, 1.02] {
                assert!(s.density(wp * f) < p, "{:?} at {f}", s.kind());
            }
        }
        assert_eq!(
            Spectrum::bretschneider(1.0, 5.0).unwrap().density(-1.0),
            0.0
        );
    }

    #[test]
    fn jonswap_gamma_one_is_bretschneider() {
        let j = Spectrum::jonswap(2.0, 8.0, 1.0).unwrap();
        let b = Spectrum::bretschneider(2.0, 8.0).unwrap();
        for w in [0.3, 0.7, 0.785, 1.0, 2.0] {
            assert_eq!(j.density(w), b.density(w));
        }
    }

    #[test]
    fn exact_hs_normalisation() {
        let j = Spectrum::jonswap(2.5, 9.0, 10.0).unwrap();
        let hs = 4.0 * j.m0().sqrt();
        assert!(hs < 0.97 * 2.5, "{hs}");
        let e = j.with_exact_hs();
        assert!((4.0 * e.m0().sqrt() / 2.5 - 1.0).abs() < 1e-12);
        // The shape is kept: the ratio of densities is constant.
        let r = e.density(0.5) / j.density(0.5);
        assert!((e.density(1.2) / j.density(1.2) / r - 1.0).abs() < 1e-12);
        assert_eq!(e.peak_frequency(), j.peak_frequency());
    }

    #[test]
    fn kind_names_parse() {
        #[derive(serde::Deserialize)]
        struct W {
            spectrum: SpectrumKind,
        }
        let parse =
            |t: &str| toml::from_str::<W>(&format!("spectrum = \"{t}\"")).map(|w| w.spectrum);
        for k in [
            SpectrumKind::PiersonMoskowitz,
            SpectrumKind::Bretschneider,
            SpectrumKind::Jonswap,
        ] {
            assert_eq!(parse(k.name()).unwrap(), k);
        }
        assert_eq!(parse("ittc").unwrap(), SpectrumKind::Bretschneider);
        assert_eq!(parse("pm").unwrap(), SpectrumKind::PiersonMoskowitz);
        let e = parse("jonswop").unwrap_err().to_string();
        assert!(e.contains("jonswap") && e.contains("bretschneider"), "{e}");
    }

    #[test]
    fn dnv_gamma_rule() {
        assert_eq!(Spectrum::dnv_gamma(4.0, 7.0).unwrap(), 5.0);
        assert_eq!(Spectrum::dnv_gamma(1.0, 6.0).unwrap(), 1.0);
        let g = Spectrum::dnv_gamma(4.0, 8.4).unwrap();
        assert!((g - (5.75f64 - 1.15 * 4.2).exp()).abs() < 1e-12);
    }

    #[test]
    fn encounter_inverse_and_head_seas() {
        let e = Encounter::new(10.0, 150.0).unwrap();
        for w in [0.1, 0.5, 1.3] {
            let we = e.omega_e(w);
            assert!(we > w);
            assert!((e.omega_from_encounter(we).unwrap() - w).abs() < 1e-13);
        }
        assert!(e.turning_frequency().is_none());
        let f = Encounter::new(10.0, 0.0).unwrap();
        let turn = f.turning_frequency().unwrap();
        assert!((turn - GRAVITY / 20.0).abs() < 1e-12);
        assert!(f.d_omega_e(turn).abs() < 1e-15);
        assert_eq!(Encounter::at_rest().omega_e(0.7), 0.7);
    }
}
