//! Truncated Fourier series of one forcing period and the alternating frequency–time (AFT)
//! machinery: samples on an equispaced phase grid, their real FFT coefficients, and the
//! amplitude `(max y − min y) / 2` of a series.

use rustfft::num_complex::Complex;
use rustfft::{Fft, FftPlanner};
use std::f64::consts::TAU;
use std::sync::Arc;

/// `y(θ) = a0 + Σ_{k=1..H} (a_k cos kθ + b_k sin kθ)`, θ = Ω t.
#[derive(Debug, Clone, PartialEq)]
pub struct Harmonics {
    /// The mean (0th harmonic) `A0`.
    pub a0: f64,
    /// `a_k`, k = 1..=H at index k − 1.
    pub cos: Vec<f64>,
    /// `b_k`, k = 1..=H at index k − 1.
    pub sin: Vec<f64>,
}

impl Harmonics {
    /// From the unknowns `[A0, a1, b1, ..., aH, bH]` of the multi-harmonic balance.
    pub fn from_unknowns(u: &[f64]) -> Self {
        let h = (u.len() - 1) / 2;
        Self {
            a0: u[0],
            cos: (0..h).map(|k| u[1 + 2 * k]).collect(),
            sin: (0..h).map(|k| u[2 + 2 * k]).collect(),
        }
    }

    /// The number of harmonics H.
    pub fn order(&self) -> usize {
        self.cos.len()
    }

    /// `y(θ)`.
    pub fn eval(&self, theta: f64) -> f64 {
        let mut y = self.a0;
        for k in 0..self.order() {
            let (s, c) = ((k + 1) as f64 * theta).sin_cos();
            y += self.cos[k] * c + self.sin[k] * s;
        }
        y
    }

    /// `(y, dy/dθ, d²y/dθ²)` at θ.
    pub fn eval_derivs(&self, theta: f64) -> (f64, f64, f64) {
        let (mut y, mut d1, mut d2) = (self.a0, 0.0, 0.0);
        for k in 0..self.order() {
            let kf = (k + 1) as f64;
            let (s, c) = (kf * theta).sin_cos();
            let (a, b) = (self.cos[k], self.sin[k]);
            y += a * c + b * s;
            d1 += kf * (b * c - a * s);
            d2 -= kf * kf * (a * c + b * s);
        }
        (y, d1, d2)
    }

    /// Magnitude `sqrt(a_k² + b_k²)` of harmonic k (k ≥ 1).
    pub fn magnitude(&self, k: usize) -> f64 {
        self.cos[k - 1].hypot(self.sin[k - 1])
    }

    /// `(min y, max y)` over one period: a grid of `max(64, 16 H)` phases, each grid extremum
    /// refined by Newton on `dy/dθ = 0`.
    pub fn extrema(&self) -> (f64, f64) {
        let h = self.order().max(1);
        let m = (16 * h).max(64);
        let ys: Vec<f64> = (0..m)
            .map(|j| self.eval(TAU * j as f64 / m as f64))
            .collect();
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for j in 0..m {
            let (yp, y, yn) = (ys[(j + m - 1) % m], ys[j], ys[(j + 1) % m]);
            let is_max = y >= yp && y >= yn;
            let is_min = y <= yp && y <= yn;
            if !(is_max || is_min) {
                continue;
            }
            let mut th = TAU * j as f64 / m as f64;
            let step_cap = TAU / m as f64;
            let mut best = y;
            for _ in 0..20 {
                let (yv, d1, d2) = self.eval_derivs(th);
                if is_max && yv > best || is_min && yv < best {
                    best = yv;
                }
                if d2 == 0.0 {
                    break;
                }
                let dt = (d1 / d2).clamp(-step_cap, step_cap);
                th -= dt;
                if dt.abs() < 1e-15 {
                    break;
                }
            }
            let yv = self.eval(th);
            if is_max && yv > best || is_min && yv < best {
                best = yv;
            }
            hi = hi.max(if is_max { best } else { y });
            lo = lo.min(if is_min { best } else { y });
        }
        (lo, hi)
    }

    /// The amplitude `(max y − min y) / 2` (equal to `a` for one harmonic without mean).
    pub fn amplitude(&self) -> f64 {
        let (lo, hi) = self.extrema();
        0.5 * (hi - lo)
    }

    /// The mean `A0`.
    pub fn mean(&self) -> f64 {
        self.a0
    }
}

/// A forward real FFT of length `n` with its buffers, for AFT evaluations.
///
/// `coefficients` returns, for `k = 0..=kmax`, `c_k = (1/n) Σ_j g_j cos kθ_j` and
/// `s_k = (1/n) Σ_j g_j sin kθ_j` with `θ_j = 2πj/n`.
pub struct Aft {
    n: usize,
    fft: Arc<dyn Fft<f64>>,
    buf: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl std::fmt::Debug for Aft {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Aft {{ n: {} }}", self.n)
    }
}

impl Clone for Aft {
    fn clone(&self) -> Self {
        Self {
            n: self.n,
            fft: Arc::clone(&self.fft),
            buf: self.buf.clone(),
            scratch: self.scratch.clone(),
        }
    }
}

impl Aft {
    /// An FFT of length `n` (plans once).
    pub fn new(n: usize) -> Self {
        let fft = FftPlanner::new().plan_fft_forward(n);
        let scratch = vec![Complex::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        Self {
            n,
            fft,
            buf: vec![Complex::new(0.0, 0.0); n],
            scratch,
        }
    }

    /// The length n.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether n = 0 (never, for a valid balance).
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// The grid phase `θ_j = 2πj/n`.
    pub fn theta(&self, j: usize) -> f64 {
        TAU * j as f64 / self.n as f64
    }

    /// Writes `c_k`, `s_k` (k = 0..c.len()) of the samples `g` (length n).
    pub fn coefficients(&mut self, g: &[f64], c: &mut [f64], s: &mut [f64]) {
        for (b, &v) in self.buf.iter_mut().zip(g) {
            *b = Complex::new(v, 0.0);
        }
        self.fft
            .process_with_scratch(&mut self.buf, &mut self.scratch);
        let inv = 1.0 / self.n as f64;
        for k in 0..c.len() {
            let x = self.buf[k % self.n];
            c[k] = x.re * inv;
            s[k] = -x.im * inv;
        }
    }
}

/// The series that interpolates `n` equispaced samples of one period (the trigonometric
/// interpolant truncated at `h_max` harmonics, which must be below n/2).
pub fn interpolate(samples: &[f64], h_max: usize) -> Harmonics {
    let n = samples.len();
    let h = h_max.min((n - 1) / 2);
    let mut aft = Aft::new(n);
    let mut c = vec![0.0; h + 1];
    let mut s = vec![0.0; h + 1];
    aft.coefficients(samples, &mut c, &mut s);
    Harmonics {
        a0: c[0],
        cos: c[1..].iter().map(|v| 2.0 * v).collect(),
        sin: s[1..].iter().map(|v| 2.0 * v).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn coefficients_of_a_known_signal() {
        let n = 32;
        let mut aft = Aft::new(n);
        let g: Vec<f64> = (0..n)
            .map(|j| {
                let t = aft.theta(j);
                0.5 + 0.3 * t.cos() - 0.2 * (3.0 * t).sin()
            })
            .collect();
        let mut c = vec![0.0; 5];
        let mut s = vec![0.0; 5];
        aft.coefficients(&g, &mut c, &mut s);
        assert!((c[0] - 0.5).abs() < 1e-15);
        assert!((c[1] - 0.15).abs() < 1e-15);
        assert!((s[3] + 0.1).abs() < 1e-15);
        assert!(c[2].abs() < 1e-15 && s[1].abs() < 1e-15);
        let hm = interpolate(&g, 4);
        assert!((hm.a0 - 0.5).abs() < 1e-15 && (hm.cos[0] - 0.3).abs() < 1e-15);
        assert!((hm.sin[2] + 0.2).abs() < 1e-15);
    }

    #[test]
    fn amplitude_of_one_harmonic_and_of_a_skewed_signal() {
        let h = Harmonics {
            a0: 0.7,
            cos: vec![0.3],
            sin: vec![0.4],
        };
        assert!((h.amplitude() - 0.5).abs() < 1e-15);
        let (lo, hi) = h.extrema();
        assert!((lo - 0.2).abs() < 1e-15 && (hi - 1.2).abs() < 1e-15);
        // y = cos θ + 0.5 cos 2θ: max 1.5 at 0, min −0.75 at cos θ = −1/2.
        let h = Harmonics {
            a0: 0.0,
            cos: vec![1.0, 0.5],
            sin: vec![0.0, 0.0],
        };
        let (lo, hi) = h.extrema();
        assert!((hi - 1.5).abs() < 1e-14, "{hi}");
        assert!((lo + 0.75).abs() < 1e-14, "{lo}");
    }
}
