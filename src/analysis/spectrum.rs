//! One-sided power spectrum of a uniformly sampled signal (a windowed periodogram), as in the
//! power-spectrum panels of the paper's Figs 5(d), 7(e, f) and 10.
//!
//! # Definition and normalisation
//!
//! For samples `x_n = x(t_0 + n Δt)`, `n = 0 .. N`, with the mean optionally removed first,
//! and a window `w_n`, let `X_k = Σ_n w_n x_n e^{-2πi kn/N}` (computed with one FFT). The
//! power of bin `k = 0 ..= ⌊N/2⌋` is
//!
//! ```text
//! P_k = s_k |X_k|² / (N · Σ_n w_n²),   s_k = 1 for k = 0 and (N even) k = N/2, else 2,
//! ```
//!
//! at angular frequency `ω_k = 2π k / (N Δt)` (rad per unit time; the spacing is
//! `Δω = 2π/(N Δt)`), also given as `ω_k / Ω` in units of the forcing frequency Ω.
//!
//! This is the *power* (not amplitude) normalisation, which satisfies Parseval's theorem with
//! the window's correction: `Σ_k P_k = Σ_n (w_n x_n)² / Σ_n w_n²`, which is exactly the mean
//! square `mean(x²)` for the rectangular window and its window-weighted estimate for Hann.
//! Hence a sinusoid `A cos(ω₀ t + φ)` gives a peak whose *sum over its bins* is its power
//! `A²/2`, wherever `ω₀` falls between bins (exactly so when `ω₀` is on a bin at least two bins
//! from 0 and Nyquist; to the leakage of the window otherwise), and a constant `c` left in the
//! signal gives `c²` in the lowest bins. `P_k / Δω` is a power spectral density.
//!
//! The periodic Hann window `w_n = sin²(πn/N)` has coherent gain `Σw/N = 1/2` and equivalent
//! noise bandwidth `ENBW = N Σw² / (Σw)² = 1.5` bins. A sinusoid on a bin therefore puts
//! `(A²/2) / ENBW = A²/3` in its centre bin and `A²/12` in each neighbour; multiply a single
//! peak bin by [`Window::enbw_bins`] to read the power of a bin-centred line from its height.
//! The rectangular window (ENBW = 1, coherent gain 1) leaks badly for off-bin frequencies
//! and is offered for tests and for signals sampled over an exact number of periods.

use rustfft::FftPlanner;
use rustfft::num_complex::Complex;
use std::f64::consts::TAU;

/// The fewest samples a spectrum is computed from.
pub const MIN_SAMPLES: usize = 8;

/// Relative tolerance on the sample spacing: every `t_{k+1} - t_k` must be within
/// `UNIFORM_RTOL · Δt` of the mean spacing `Δt = (t_{N-1} - t_0)/(N - 1)`.
pub const UNIFORM_RTOL: f64 = 1e-6;

/// The data window applied before the FFT.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Window {
    /// Periodic Hann window `sin²(πn/N)` (the default).
    #[default]
    Hann,
    /// No window (`w_n = 1`).
    Rectangular,
}

impl Window {
    /// The weight of sample `n` of `len`.
    #[inline]
    pub fn weight(self, n: usize, len: usize) -> f64 {
        match self {
            Window::Hann => {
                let s = (std::f64::consts::PI * n as f64 / len as f64).sin();
                s * s
            }
            Window::Rectangular => 1.0,
        }
    }

    /// Coherent gain `Σw/N` in the limit of many samples (exact for `N ≥ 2`): 1/2 for Hann.
    pub fn coherent_gain(self) -> f64 {
        match self {
            Window::Hann => 0.5,
            Window::Rectangular => 1.0,
        }
    }

    /// Equivalent noise bandwidth `N Σw² / (Σw)²` in bins (exact for `N ≥ 3`): 1.5 for Hann.
    pub fn enbw_bins(self) -> f64 {
        match self {
            Window::Hann => 1.5,
            Window::Rectangular => 1.0,
        }
    }
}

/// Options of [`power_spectrum`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SpectrumOptions {
    /// Subtract the sample mean before windowing (default `true`), so that the offset Δ
    /// produces does not leak into the lowest bins.
    pub remove_mean: bool,
    /// The window (default [`Window::Hann`]).
    pub window: Window,
}

impl Default for SpectrumOptions {
    fn default() -> Self {
        Self {
            remove_mean: true,
            window: Window::Hann,
        }
    }
}

/// Why a spectrum could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpectrumError {
    /// Fewer than [`MIN_SAMPLES`] samples.
    #[error("a power spectrum needs at least {min} samples, got {n}; sample a longer time span")]
    TooFewSamples {
        /// Samples given.
        n: usize,
        /// Samples needed.
        min: usize,
    },
    /// The time and value slices differ in length.
    #[error("{times} sample times but {values} values")]
    LengthMismatch {
        /// Length of the times.
        times: usize,
        /// Length of the values.
        values: usize,
    },
    /// The sample spacing is not positive and finite.
    #[error("sample spacing dt = {dt} must be positive and finite")]
    InvalidStep {
        /// The spacing.
        dt: f64,
    },
    /// The samples are not uniformly spaced.
    #[error(
        "samples are not uniformly spaced: t[{index}+1] - t[{index}] = {found}, but the mean \
         spacing is {expected} (relative tolerance {UNIFORM_RTOL:e}); resample onto a uniform grid"
    )]
    NonUniformStep {
        /// The first offending interval `t[index] .. t[index+1]`.
        index: usize,
        /// The mean spacing.
        expected: f64,
        /// The spacing found there.
        found: f64,
    },
    /// A sample value or time is NaN or infinite.
    #[error("sample {index} is not finite ({value})")]
    NonFinite {
        /// Its index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The forcing frequency used to scale the frequency axis is not positive and finite.
    #[error("forcing frequency Omega = {omega} must be positive and finite")]
    InvalidForcingOmega {
        /// The value.
        omega: f64,
    },
}

/// A one-sided power spectrum: bins `k = 0 ..= ⌊N/2⌋`, see the [module docs](self) for the
/// normalisation.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Spectrum {
    /// Angular frequency `ω_k = 2πk/(N Δt)` of each bin, rad per unit time.
    pub omega: Vec<f64>,
    /// The same in units of the forcing frequency: `ω_k / Ω` (the `f/Ω` column).
    pub ratio: Vec<f64>,
    /// Power `P_k` of each bin (signal units squared; not divided by `Δω`).
    pub power: Vec<f64>,
    /// The forcing frequency Ω used for [`Spectrum::ratio`].
    pub forcing_omega: f64,
    /// Bin spacing `Δω = 2π/(N Δt)`.
    pub d_omega: f64,
    /// Sample spacing Δt.
    pub dt: f64,
    /// Number of samples N.
    pub n_samples: usize,
    /// Sample mean of the signal (removed before windowing if the options said so).
    pub mean: f64,
    /// The options used.
    pub options: SpectrumOptions,
}

impl Spectrum {
    /// Number of bins, `⌊N/2⌋ + 1`.
    pub fn len(&self) -> usize {
        self.power.len()
    }

    /// Always `false` (a spectrum has at least [`MIN_SAMPLES`]`/2 + 1` bins).
    pub fn is_empty(&self) -> bool {
        self.power.is_empty()
    }

    /// `Σ_k P_k`: the (window-weighted) mean square of the analysed signal.
    pub fn total_power(&self) -> f64 {
        self.power.iter().sum()
    }

    /// `Σ P_k` over the bins with `lo ≤ ω_k/Ω ≤ hi`: the power of a line at `ω₀` is
    /// `band_power(ω₀/Ω - δ, ω₀/Ω + δ)` with `δ` a few bins (`Δω/Ω` each).
    pub fn band_power(&self, lo: f64, hi: f64) -> f64 {
        self.ratio
            .iter()
            .zip(&self.power)
            .filter(|(r, _)| **r >= lo && **r <= hi)
            .map(|(_, p)| p)
            .sum()
    }

    /// Index of the largest bin (the first one if several are equal).
    pub fn peak_index(&self) -> usize {
        let mut best = 0;
        for (k, &p) in self.power.iter().enumerate() {
            if p > self.power[best] {
                best = k;
            }
        }
        best
    }

    /// Bin spacing in units of Ω, `Δω / Ω`.
    pub fn d_ratio(&self) -> f64 {
        self.d_omega / self.forcing_omega
    }
}

/// The power spectrum of samples `y` taken at times `t` (which must be uniformly spaced, see
/// [`UNIFORM_RTOL`]), with frequencies also expressed in units of `forcing_omega` (Ω).
pub fn power_spectrum(
    t: &[f64],
    y: &[f64],
    forcing_omega: f64,
    options: &SpectrumOptions,
) -> Result<Spectrum, SpectrumError> {
    if t.len() != y.len() {
        return Err(SpectrumError::LengthMismatch {
            times: t.len(),
            values: y.len(),
        });
    }
    check_len(t.len())?;
    for (index, &value) in t.iter().enumerate() {
        if !value.is_finite() {
            return Err(SpectrumError::NonFinite { index, value });
        }
    }
    let n = t.len();
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    if !(dt > 0.0) || !dt.is_finite() {
        return Err(SpectrumError::InvalidStep { dt });
    }
    let tol = UNIFORM_RTOL * dt;
    for (index, w) in t.windows(2).enumerate() {
        let found = w[1] - w[0];
        if !((found - dt).abs() <= tol) {
            return Err(SpectrumError::NonUniformStep {
                index,
                expected: dt,
                found,
            });
        }
    }
    power_spectrum_uniform(y, dt, forcing_omega, options)
}

/// The power spectrum of samples `y` spaced `dt` apart, with frequencies also expressed in
/// units of `forcing_omega` (Ω). One FFT plan and one buffer per call.
pub fn power_spectrum_uniform(
    y: &[f64],
    dt: f64,
    forcing_omega: f64,
    options: &SpectrumOptions,
) -> Result<Spectrum, SpectrumError> {
    let n = y.len();
    check_len(n)?;
    if !(dt > 0.0) || !dt.is_finite() {
        return Err(SpectrumError::InvalidStep { dt });
    }
    if !(forcing_omega > 0.0) || !forcing_omega.is_finite() {
        return Err(SpectrumError::InvalidForcingOmega {
            omega: forcing_omega,
        });
    }
    let mut sum = 0.0;
    for (index, &value) in y.iter().enumerate() {
        if !value.is_finite() {
            return Err(SpectrumError::NonFinite { index, value });
        }
        sum += value;
    }
    let mean = sum / n as f64;
    let offset = if options.remove_mean { mean } else { 0.0 };

    let mut buf: Vec<Complex<f64>> = Vec::with_capacity(n);
    let mut sum_w2 = 0.0;
    buf.extend(y.iter().enumerate().map(|(i, &v)| {
        let w = options.window.weight(i, n);
        sum_w2 += w * w;
        Complex::new(w * (v - offset), 0.0)
    }));

    let fft = FftPlanner::<f64>::new().plan_fft_forward(n);
    let mut scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
    fft.process_with_scratch(&mut buf, &mut scratch);

    let bins = n / 2 + 1;
    let d_omega = TAU / (n as f64 * dt);
    let norm = 1.0 / (n as f64 * sum_w2);
    let power: Vec<f64> = buf[..bins]
        .iter()
        .enumerate()
        .map(|(k, x)| {
            let one_sided = if k == 0 || (n.is_multiple_of(2) && k == n / 2) {
                1.0
            } else {
                2.0
            };
            one_sided * x.norm_sqr() * norm
        })
        .collect();
    let omega: Vec<f64> = (0..bins).map(|k| k as f64 * d_omega).collect();
    let ratio = omega.iter().map(|w| w / forcing_omega).collect();
    Ok(Spectrum {
        omega,
        ratio,
        power,
        forcing_omega,
        d_omega,
        dt,
        n_samples: n,
        mean,
        options: *options,
    })
}

fn check_len(n: usize) -> Result<(), SpectrumError> {
    if n < MIN_SAMPLES {
        Err(SpectrumError::TooFewSamples {
            n,
            min: MIN_SAMPLES,
        })
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cosine(n: usize, dt: f64, amp: f64, w: f64, phase: f64) -> Vec<f64> {
        (0..n)
            .map(|i| amp * (w * i as f64 * dt + phase).cos())
            .collect()
    }

    /// A deterministic pseudo-random sequence in [-1, 1) (a 64-bit LCG).
    fn noise(n: usize, seed: u64) -> Vec<f64> {
        let mut s = seed;
        (0..n)
            .map(|_| {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (s >> 11) as f64 / (1u64 << 52) as f64 - 1.0
            })
            .collect()
    }

    #[test]
    fn bin_centred_cosine_has_the_hann_peak_shape_and_power() {
        // 1024 samples, the cosine exactly on bin 50.
        let (n, dt, k0, amp) = (1024, 0.05, 50usize, 1.7);
        let w0 = TAU * k0 as f64 / (n as f64 * dt);
        let omega = 0.8;
        let y = cosine(n, dt, amp, w0, 0.3);
        let s = power_spectrum_uniform(&y, dt, omega, &SpectrumOptions::default()).unwrap();
        assert_eq!(s.len(), n / 2 + 1);
        assert_eq!(s.peak_index(), k0);
        assert!((s.omega[k0] - w0).abs() < 1e-12);
        assert!((s.ratio[k0] - w0 / omega).abs() < 1e-12);
        let p = amp * amp / 2.0;
        // Centre bin (A²/2)/ENBW = A²/3, neighbours A²/12 each, nothing elsewhere.
        assert!((s.power[k0] - p / Window::Hann.enbw_bins()).abs() < 1e-12 * p);
        assert!((s.power[k0 - 1] - amp * amp / 12.0).abs() < 1e-12 * p);
        assert!((s.power[k0 + 1] - amp * amp / 12.0).abs() < 1e-12 * p);
        let peak_sum: f64 = s.power[k0 - 1..=k0 + 1].iter().sum();
        assert!((peak_sum - p).abs() < 1e-12 * p, "{peak_sum} vs {p}");
        let elsewhere: f64 = s.total_power() - peak_sum;
        assert!(elsewhere.abs() < 1e-20, "{elsewhere}");
    }

    #[test]
    fn off_bin_cosine_keeps_its_power_in_the_peak() {
        // Halfway between bins 100 and 101: the worst case for leakage.
        let (n, dt, amp) = (4096, 0.1, 0.6);
        let w0 = TAU * 100.5 / (n as f64 * dt);
        let y = cosine(n, dt, amp, w0, 1.1);
        let s = power_spectrum_uniform(&y, dt, w0, &SpectrumOptions::default()).unwrap();
        let p = amp * amp / 2.0;
        assert!(s.peak_index() == 100 || s.peak_index() == 101);
        // Within ±4 bins of the line, about 99.9% of the power (Hann sidelobes fall as k⁻³).
        let band = s.band_power(1.0 - 4.0 * s.d_ratio(), 1.0 + 4.0 * s.d_ratio());
        assert!((band / p - 1.0).abs() < 2e-3, "{}", band / p);
        // The window-weighted mean square differs from A²/2 by O(1/(N Δω ...)) only.
        assert!((s.total_power() / p - 1.0).abs() < 1e-3);
        // The rectangular window leaks: far less of the power within ±4 bins.
        let r = power_spectrum_uniform(
            &y,
            dt,
            w0,
            &SpectrumOptions {
                window: Window::Rectangular,
                ..Default::default()
            },
        )
        .unwrap();
        let band_r = r.band_power(1.0 - 4.0 * r.d_ratio(), 1.0 + 4.0 * r.d_ratio());
        assert!(band_r / p < 0.97, "{}", band_r / p);
    }

    #[test]
    fn parseval_with_window_correction_for_even_and_odd_lengths() {
        for &n in &[1000usize, 1001, 8, 9, 257] {
            let y = noise(n, n as u64);
            let mean = y.iter().sum::<f64>() / n as f64;
            for window in [Window::Hann, Window::Rectangular] {
                let opts = SpectrumOptions {
                    remove_mean: true,
                    window,
                };
                let s = power_spectrum_uniform(&y, 0.3, 1.0, &opts).unwrap();
                assert_eq!(s.len(), n / 2 + 1);
                let (mut num, mut den) = (0.0, 0.0);
                for (i, v) in y.iter().enumerate() {
                    let w = window.weight(i, n);
                    num += (w * (v - mean)).powi(2);
                    den += w * w;
                }
                let expected = num / den;
                let got = s.total_power();
                assert!(
                    (got - expected).abs() < 1e-12 * expected,
                    "n = {n} {window:?}: {got} vs {expected}"
                );
                if window == Window::Rectangular {
                    let ms = y.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
                    assert!((got - ms).abs() < 1e-12 * ms);
                }
            }
        }
    }

    #[test]
    fn window_constants_match_the_weights() {
        let n = 512;
        for window in [Window::Hann, Window::Rectangular] {
            let s1: f64 = (0..n).map(|i| window.weight(i, n)).sum();
            let s2: f64 = (0..n).map(|i| window.weight(i, n).powi(2)).sum();
            assert!((s1 / n as f64 - window.coherent_gain()).abs() < 1e-12);
            assert!((n as f64 * s2 / (s1 * s1) - window.enbw_bins()).abs() < 1e-12);
        }
    }

    #[test]
    fn forcing_and_subharmonic_both_show() {
        // Period-2-like signal: lines at Ω and Ω/2, 64 samples per forcing period, 64 periods.
        let omega = 1.1;
        let dt = TAU / omega / 64.0;
        let n = 64 * 64;
        let (a1, a2) = (0.8, 0.3);
        let y: Vec<f64> = (0..n)
            .map(|i| {
                let t = i as f64 * dt;
                0.01 + a1 * (omega * t).cos() + a2 * (0.5 * omega * t + 0.4).sin()
            })
            .collect();
        let t: Vec<f64> = (0..n).map(|i| i as f64 * dt).collect();
        let s = power_spectrum(&t, &y, omega, &SpectrumOptions::default()).unwrap();
        assert!((s.d_ratio() - 1.0 / 64.0).abs() < 1e-12);
        let k1 = s.peak_index();
        assert!((s.ratio[k1] - 1.0).abs() < 1e-9, "{}", s.ratio[k1]);
        let d = 3.0 * s.d_ratio();
        let p1 = s.band_power(1.0 - d, 1.0 + d);
        let p2 = s.band_power(0.5 - d, 0.5 + d);
        assert!((p1 - a1 * a1 / 2.0).abs() < 1e-10, "{p1}");
        assert!((p2 - a2 * a2 / 2.0).abs() < 1e-10, "{p2}");
        // Ω/2 is a local maximum standing far above its surroundings.
        let k2 = 32;
        assert!((s.ratio[k2] - 0.5).abs() < 1e-12);
        assert!(s.power[k2] > s.power[k2 - 1] && s.power[k2] > s.power[k2 + 1]);
        assert!(s.power[k2] > 1e12 * s.power[48]);
        assert!((s.mean - 0.01).abs() < 1e-12);
    }

    #[test]
    fn mean_removal_empties_the_dc_bins() {
        let (n, dt, c) = (2048, 0.02, 3.0);
        let w0 = TAU * 40.0 / (n as f64 * dt);
        let y: Vec<f64> = cosine(n, dt, 0.5, w0, 0.0).iter().map(|v| v + c).collect();
        let removed = power_spectrum_uniform(&y, dt, w0, &SpectrumOptions::default()).unwrap();
        assert!((removed.mean - c).abs() < 1e-12);
        assert!(removed.power[0] < 1e-24 && removed.power[1] < 1e-24);
        let kept = power_spectrum_uniform(
            &y,
            dt,
            w0,
            &SpectrumOptions {
                remove_mean: false,
                ..Default::default()
            },
        )
        .unwrap();
        // Hann: a constant c puts c²/ENBW = 6 in bin 0 and c²/3 = 3 in bin 1: c² = 9 in all.
        assert!(
            (kept.power[0] - c * c / 1.5).abs() < 1e-10,
            "{}",
            kept.power[0]
        );
        assert!((kept.power[0] + kept.power[1] - c * c).abs() < 1e-10);
        // The line is unaffected.
        assert!((kept.power[40] - removed.power[40]).abs() < 1e-12);
    }

    #[test]
    fn bad_input_gives_typed_errors() {
        let opts = SpectrumOptions::default();
        let y7 = vec![1.0; 7];
        assert_eq!(
            power_spectrum_uniform(&y7, 0.1, 1.0, &opts),
            Err(SpectrumError::TooFewSamples { n: 7, min: 8 })
        );
        assert!(matches!(
            power_spectrum_uniform(&[], 0.1, 1.0, &opts),
            Err(SpectrumError::TooFewSamples { n: 0, .. })
        ));
        let y = noise(16, 1);
        let mut t: Vec<f64> = (0..16).map(|i| 0.1 * i as f64).collect();
        t[5] += 0.03;
        match power_spectrum(&t, &y, 1.0, &opts) {
            Err(SpectrumError::NonUniformStep {
                index,
                expected,
                found,
            }) => {
                assert_eq!(index, 4);
                assert!((expected - 0.1).abs() < 1e-12);
                assert!((found - 0.13).abs() < 1e-12);
            }
            other => panic!("{other:?}"),
        }
        let t: Vec<f64> = (0..16).map(|i| 0.1 * i as f64).collect();
        assert_eq!(
            power_spectrum(&t[..15], &y, 1.0, &opts),
            Err(SpectrumError::LengthMismatch {
                times: 15,
                values: 16
            })
        );
        let backwards: Vec<f64> = t.iter().map(|v| -v).collect();
        assert!(matches!(
            power_spectrum(&backwards, &y, 1.0, &opts),
            Err(SpectrumError::InvalidStep { .. })
        ));
        let mut bad = y.clone();
        bad[3] = f64::NAN;
        assert!(matches!(
            power_spectrum(&t, &bad, 1.0, &opts),
            Err(SpectrumError::NonFinite { index: 3, .. })
        ));
        for w in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            assert!(matches!(
                power_spectrum(&t, &y, w, &opts),
                Err(SpectrumError::InvalidForcingOmega { .. })
            ));
        }
        for dt in [0.0, -0.1, f64::NAN] {
            assert!(matches!(
                power_spectrum_uniform(&y, dt, 1.0, &opts),
                Err(SpectrumError::InvalidStep { .. })
            ));
        }
        // The messages name the numbers.
        let msg = power_spectrum_uniform(&y7, 0.1, 1.0, &opts)
            .unwrap_err()
            .to_string();
        assert!(msg.contains('8') && msg.contains('7'), "{msg}");
    }

    #[test]
    fn sampler_style_times_pass_the_uniformity_check() {
        // Times computed by index at large t (as the Sampler does) are uniform to rounding.
        let (t0, dt) = (5000.0, TAU / 0.3255 / 50.0);
        let t: Vec<f64> = (0..4000).map(|k| t0 + k as f64 * dt).collect();
        let y: Vec<f64> = t.iter().map(|t| (0.3255 * t).sin()).collect();
        let s = power_spectrum(&t, &y, 0.3255, &SpectrumOptions::default()).unwrap();
        assert!((s.ratio[s.peak_index()] - 1.0).abs() <= s.d_ratio());
    }
}
