//! A random realisation of a wave spectrum, and the forcing it applies to a model.
//!
//! # The realisation
//!
//! The elevation is the sum of `N` cosines (the deterministic-amplitude random-phase model;
//! e.g. Fossen 2021, Sec 10.2):
//!
//! ```text
//! η(t) = Σ_{i<N} a_i cos(ω_i t + φ_i),   a_i = sqrt(2 S(ω_i) Δω),   Δω = (ω_max − ω_min)/N
//! ```
//!
//! so the realisation's variance `Σ a_i²/2` is a Riemann sum of `m0` over the cut-off range.
//! The range `[ω_min, ω_max]` is cut into `N` equal bands and `ω_i = ω_min + (i + u_i) Δω`
//! lies at a **uniformly random position `u_i ∈ [0, 1)` inside band `i`**: equally spaced
//! frequencies would make the record repeat after `2π/Δω`; with the random offsets the
//! frequencies are incommensurate and the record does not repeat. The phases
//! `φ_i = 2π v_i` are uniform on `[0, 2π)`. The random numbers come from
//! [`Xoshiro256StarStar::seed_from_u64`]`(seed)`, drawn in the order `u_0, v_0, u_1, v_1, …`,
//! so the frequencies and phases are bit-identical on every platform (the amplitudes go
//! through `exp` and `powf`, which the platform's libm rounds; identical on one platform).
//!
//! The amplitudes are not random (only the phases and the positions within the bands are), so
//! the variance `Σ a_i²/2` hardly varies between seeds. Tucker, Challenor & Carter
//! ("Numerical simulation of a random sea: a common error and its effect upon wave group
//! statistics", Appl. Ocean Res. 6(2), 1984) show that this under-represents the
//! record-to-record scatter of wave-group statistics compared with Rayleigh-distributed
//! amplitudes: ensembles over seeds measure the phase variability only.
//!
//! The default cut-off is `[0.5 ωp, 5 ωp]`, which holds more than 99.7 % of `m0` for every
//! spectrum here (the `ω⁻⁵` tail above `5 ωp` holds `1 − exp(−1.25/625) ≈ 0.2 %` of the
//! Bretschneider `m0` but about 5 % of its `m2`). A cut-off must satisfy
//! `0 < ω_min < ω_max < ∞` and hold at least 90 % of `m0`
//! ([`WaveError::CutoffOutsideSpectrum`]).
//!
//! # From elevation to yaw moment
//!
//! The paper's wave moment is first order in the wave amplitude, `F = (F/f) f` (Eq 13, ERRATA
//! 9). The same factor applied to each component gives the irregular forcing
//! `F(t) = Σ (F/f) a_i cos(ω_i t + φ_i)` ([`Realisation::forcing`]); the frequencies are
//! converted to the model's time unit there. [`Realisation::regular`] builds the one-component
//! "spectrum" `f cos(Ω t)` with phase 0, which reproduces the regular-wave forcing `F cos Ωt`
//! bit for bit.

use super::rng::Xoshiro256StarStar;
use super::spectrum::{Encounter, Spectrum, ipow};
use super::{WaveError, check_positive, check_range};
use std::f64::consts::TAU;

/// The most components a realisation may have (each costs one cosine per right-hand side).
pub const MAX_COMPONENTS: usize = 100_000;
/// The least fraction of `m0` a cut-off range must hold.
pub const MIN_CUTOFF_FRACTION: f64 = 0.9;
/// Default lower cut-off in units of the peak frequency.
pub const DEFAULT_OMEGA_MIN_PER_PEAK: f64 = 0.5;
/// Default upper cut-off in units of the peak frequency.
pub const DEFAULT_OMEGA_MAX_PER_PEAK: f64 = 5.0;

/// How a spectrum is realised.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct RealisationOptions {
    /// Number of components `N` (1 ..= 100 000). Default 200.
    pub components: usize,
    /// Seed of the random offsets and phases. Default 0.
    pub seed: u64,
    /// Lower cut-off ω_min, rad/s. Default `None`: 0.5 ωp.
    pub omega_min: Option<f64>,
    /// Upper cut-off ω_max, rad/s. Default `None`: 5 ωp.
    pub omega_max: Option<f64>,
}

impl Default for RealisationOptions {
    fn default() -> Self {
        Self {
            components: 200,
            seed: 0,
            omega_min: None,
            omega_max: None,
        }
    }
}

/// A realised sea: `N` components with amplitudes (m), frequencies (rad/s) and phases (rad),
/// in flat vectors (the order of the sum is the order here).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Realisation {
    /// Amplitudes `a_i`, m.
    pub amplitude: Vec<f64>,
    /// Frequencies `ω_i`, rad/s (encounter frequencies after [`Realisation::encountered`]).
    pub omega: Vec<f64>,
    /// Phases `φ_i`, rad.
    pub phase: Vec<f64>,
    /// The cut-off range `[ω_min, ω_max]` used (the frequency itself for a regular wave); after
    /// [`Realisation::encountered`], the range of encounter frequencies it maps to.
    pub omega_range: (f64, f64),
    /// The band width `Δω` in wave frequency, rad/s (0 for a regular wave; unchanged by
    /// [`Realisation::encountered`]).
    pub d_omega: f64,
}

fn check_components(n: usize) -> Result<usize, WaveError> {
    if (1..=MAX_COMPONENTS).contains(&n) {
        Ok(n)
    } else {
        Err(WaveError::InvalidParameter {
            name: "components",
            value: n as f64,
            allowed: "1 <= components <= 100000",
        })
    }
}

impl Realisation {
    /// A random realisation of `spectrum` (see the [module docs](self)).
    pub fn from_spectrum(
        spectrum: &Spectrum,
        opts: &RealisationOptions,
    ) -> Result<Self, WaveError> {
        let n = check_components(opts.components)?;
        let wp = spectrum.peak_frequency();
        let lo = match opts.omega_min {
            Some(w) => check_positive("omega_min_rad_s", w)?,
            None => DEFAULT_OMEGA_MIN_PER_PEAK * wp,
        };
        let hi = match opts.omega_max {
            Some(w) => check_positive("omega_max_rad_s", w)?,
            None => DEFAULT_OMEGA_MAX_PER_PEAK * wp,
        };
        if !(hi > lo) {
            return Err(WaveError::InvalidParameter {
                name: "omega_max_rad_s",
                value: hi,
                allowed: "finite and > omega_min_rad_s",
            });
        }
        let fraction = spectrum.fraction_in(lo, hi);
        if !(fraction >= MIN_CUTOFF_FRACTION) {
            return Err(WaveError::CutoffOutsideSpectrum {
                omega_min: lo,
                omega_max: hi,
                omega_peak: wp,
                fraction,
                required: MIN_CUTOFF_FRACTION,
            });
        }
        let dw = (hi - lo) / n as f64;
        let mut rng = Xoshiro256StarStar::seed_from_u64(opts.seed);
        let mut amplitude = Vec::with_capacity(n);
        let mut omega = Vec::with_capacity(n);
        let mut phase = Vec::with_capacity(n);
        for i in 0..n {
            let w = lo + (i as f64 + rng.next_f64()) * dw;
            omega.push(w);
            phase.push(TAU * rng.next_f64());
            amplitude.push((2.0 * spectrum.density(w) * dw).sqrt());
        }
        Ok(Self {
            amplitude,
            omega,
            phase,
            omega_range: (lo, hi),
            d_omega: dw,
        })
    }

    /// The regular wave `amplitude_m · cos(omega · t)`: one component with phase 0.
    /// `amplitude_m` finite and ≥ 0, `omega` finite and > 0 (in whatever unit the caller uses).
    pub fn regular(amplitude_m: f64, omega: f64) -> Result<Self, WaveError> {
        let a = check_range("amplitude_m", amplitude_m, 0.0, f64::MAX, "finite and >= 0")?;
        let w = check_positive("omega", omega)?;
        Ok(Self {
            amplitude: vec![a],
            omega: vec![w],
            phase: vec![0.0],
            omega_range: (w, w),
            d_omega: 0.0,
        })
    }

    /// Number of components.
    pub fn len(&self) -> usize {
        self.amplitude.len()
    }

    /// Whether there are no components (never, for a constructed realisation).
    pub fn is_empty(&self) -> bool {
        self.amplitude.is_empty()
    }

    /// The elevation `η(t) = Σ a_i cos(ω_i t + φ_i)`, m (`t` in s). O(N).
    pub fn elevation(&self, t: f64) -> f64 {
        sum_of_cosines(&self.amplitude, &self.omega, &self.phase, t)
    }

    /// The realisation's own moment `Σ (a_i²/2) ω_iⁿ` (its `m0` is its variance).
    pub fn moment(&self, n: u32) -> f64 {
        self.amplitude
            .iter()
            .zip(&self.omega)
            .map(|(a, &w)| 0.5 * a * a * ipow(w, n))
            .sum()
    }

    /// `4 sqrt(Σ a_i²/2)`, m.
    pub fn significant_height(&self) -> f64 {
        4.0 * self.moment(0).sqrt()
    }

    /// The sea as met by a ship (`encounter`): each frequency becomes its encounter frequency
    /// `ω_e = ω − ω² U cos β / g`, amplitudes unchanged (each component keeps its energy, which
    /// is what `S_e dω_e = S dω` says), so this is exact at every heading. A negative `ω_e`
    /// (a wave overtaking the ship in following seas) is stored as `|ω_e|` with the phase
    /// negated (`cos(−x) = cos x`), so every stored frequency is ≥ 0.
    pub fn encountered(&self, encounter: &Encounter) -> Self {
        let mut out = self.clone();
        for (w, p) in out.omega.iter_mut().zip(out.phase.iter_mut()) {
            let we = encounter.omega_e(*w);
            if we < 0.0 {
                *w = -we;
                *p = -*p;
            } else {
                *w = we;
            }
        }
        out.omega_range = encounter_range(encounter, self.omega_range);
        out
    }

    /// The forcing this sea applies to a model: amplitudes times `force_per_amplitude` (F/f,
    /// the regular wave's first-order factor; [`crate::ship::DuffingChain::F_per_f`], which
    /// equals α2 for Eq 17), frequencies times `seconds_per_model_time` (the model's time unit
    /// in seconds: `(L/U)/sqrt(b11)` for Eq 17, `L/U` for Eq 15; 1 when the realisation is
    /// already in model units).
    pub fn forcing(
        &self,
        force_per_amplitude: f64,
        seconds_per_model_time: f64,
    ) -> Result<WaveForcing, WaveError> {
        let k = check_range(
            "force_per_amplitude",
            force_per_amplitude,
            f64::MIN,
            f64::MAX,
            "finite",
        )?;
        let s = check_positive("seconds_per_model_time", seconds_per_model_time)?;
        Ok(WaveForcing {
            amplitude: self.amplitude.iter().map(|a| k * a).collect(),
            omega: self.omega.iter().map(|w| w * s).collect(),
            phase: self.phase.clone(),
        })
    }
}

/// The range of `|ω_e(ω)|` over `ω ∈ [lo, hi]`: the ends, plus the turning point
/// `ω* = g/(2U cos β)` (the maximum of `ω_e`) and the zero `ω = 2ω*` when inside.
fn encounter_range(e: &Encounter, (lo, hi): (f64, f64)) -> (f64, f64) {
    let (a, b) = (e.omega_e(lo).abs(), e.omega_e(hi).abs());
    let (mut min, mut max) = (a.min(b), a.max(b));
    if let Some(turn) = e.turning_frequency() {
        if turn > lo && turn < hi {
            max = max.max(e.omega_e(turn));
        }
        if 2.0 * turn > lo && 2.0 * turn < hi {
            min = 0.0;
        }
    }
    (min, max)
}

/// `Σ a_i cos(ω_i t + φ_i)` in index order, starting from 0.
#[inline]
fn sum_of_cosines(a: &[f64], w: &[f64], p: &[f64], t: f64) -> f64 {
    let mut s = 0.0;
    for ((a, w), p) in a.iter().zip(w).zip(p) {
        s += a * (w * t + p).cos();
    }
    s
}

/// An irregular forcing in a model's own units, `F(t) = Σ F_i cos(ω_i t + φ_i)`, in flat
/// vectors owned by the model. Evaluating it costs `N` cosines (O(N)) and allocates nothing.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct WaveForcing {
    /// Amplitudes `F_i` (model force units).
    pub amplitude: Vec<f64>,
    /// Frequencies `ω_i` (per model time unit).
    pub omega: Vec<f64>,
    /// Phases `φ_i`, rad.
    pub phase: Vec<f64>,
}

impl WaveForcing {
    /// From components already in model units; the three slices must have the same non-zero
    /// length and finite entries.
    pub fn new(amplitude: Vec<f64>, omega: Vec<f64>, phase: Vec<f64>) -> Result<Self, WaveError> {
        check_components(amplitude.len())?;
        if omega.len() != amplitude.len() || phase.len() != amplitude.len() {
            return Err(WaveError::InvalidParameter {
                name: "components",
                value: omega.len().min(phase.len()) as f64,
                allowed: "the same number of amplitudes, frequencies and phases",
            });
        }
        for (name, v) in [
            ("amplitude", &amplitude),
            ("omega", &omega),
            ("phase", &phase),
        ] {
            if let Some(&x) = v.iter().find(|x| !x.is_finite()) {
                return Err(WaveError::InvalidParameter {
                    name,
                    value: x,
                    allowed: "finite",
                });
            }
        }
        Ok(Self {
            amplitude,
            omega,
            phase,
        })
    }

    /// Number of components.
    pub fn len(&self) -> usize {
        self.amplitude.len()
    }

    /// Whether there are no components.
    pub fn is_empty(&self) -> bool {
        self.amplitude.is_empty()
    }

    /// `F(t)`. O(N), no allocation.
    #[inline]
    pub fn value(&self, t: f64) -> f64 {
        sum_of_cosines(&self.amplitude, &self.omega, &self.phase, t)
    }

    /// The largest `|ω_i|`: a fixed-step method must resolve it (for RK4, `|R(i h ω)| =
    /// 1 − (h ω)⁶/144`, so `h ω_max = 0.5` loses about 1.4·10⁻³ of the amplitude per period of
    /// the fastest component).
    pub fn max_omega(&self) -> f64 {
        self.omega.iter().fold(0.0, |m, w| m.max(w.abs()))
    }

    /// The one-sided forcing power `Σ F_i²/2` (its variance).
    pub fn variance(&self) -> f64 {
        self.amplitude.iter().map(|a| 0.5 * a * a).sum()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::waves::GRAVITY;

    #[test]
    fn frequencies_lie_one_per_band() {
        let s = Spectrum::jonswap(2.0, 8.0, 3.3).unwrap();
        let r = Realisation::from_spectrum(&s, &RealisationOptions::default()).unwrap();
        let (lo, _) = r.omega_range;
        for (i, w) in r.omega.iter().enumerate() {
            let band = ((w - lo) / r.d_omega).floor() as usize;
            assert_eq!(band, i);
        }
        assert!(r.phase.iter().all(|p| (0.0..TAU).contains(p)));
    }

    #[test]
    fn default_cutoff_holds_the_energy() {
        for s in [
            Spectrum::pierson_moskowitz(3.0).unwrap(),
            Spectrum::bretschneider(3.0, 6.0).unwrap(),
            Spectrum::jonswap(3.0, 12.0, 1.0).unwrap(),
            Spectrum::jonswap(3.0, 12.0, 10.0).unwrap(),
        ] {
            let wp = s.peak_frequency();
            let f = s.fraction_in(
                DEFAULT_OMEGA_MIN_PER_PEAK * wp,
                DEFAULT_OMEGA_MAX_PER_PEAK * wp,
            );
            assert!(f > 0.997 && f < 1.0, "{:?}: {f}", s.kind());
        }
    }

    #[test]
    fn regular_wave_is_a_cosine() {
        let r = Realisation::regular(0.5, 0.8).unwrap();
        for t in [0.0, 1.0, 7.3] {
            assert_eq!(r.elevation(t), 0.5 * (0.8 * t).cos());
        }
        assert_eq!(r.moment(0), 0.125);
    }

    #[test]
    fn following_seas_fold_negative_encounter_frequencies() {
        let r = Realisation::regular(1.0, 2.0).unwrap();
        let e = Encounter::new(10.0, 0.0).unwrap();
        let m = r.encountered(&e);
        let we = e.omega_e(2.0);
        assert!(we < 0.0);
        assert_eq!(m.omega[0], -we);
        for t in [0.3, 2.0] {
            assert!((m.elevation(t) - (we * t).cos()).abs() < 1e-14);
        }
        // Over [0.1, 3] rad/s the turning point 0.49 and the zero 0.98 are inside.
        let (lo, hi) = encounter_range(&e, (0.1, 3.0));
        assert_eq!(lo, 0.0);
        assert_eq!(
            hi,
            e.omega_e(3.0).abs().max(e.omega_e(0.5 * GRAVITY / 10.0))
        );
        let head = Encounter::new(10.0, 180.0).unwrap();
        assert_eq!(
            encounter_range(&head, (0.1, 3.0)),
            (head.omega_e(0.1), head.omega_e(3.0))
        );
    }
}
