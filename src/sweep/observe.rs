//! The per-point observers of a sweep: what is kept of a trajectory over the recorded window.
//!
//! Every batch solver (the reference path through [`crate::integrate`], the reference RK4 of
//! [`super::ReferenceRk4`], and the SIMD kernels of [`crate::sweep::simd`], lane by lane) runs the same
//! observers, each with the same shape: a per-lane accumulator that is **started** at the
//! window's start `t = N_tr T` from the state there, **stepped** with the end data
//! `(y, y', y'')` of every step inside the window (no step straddles the window's ends), and
//! **finished** into its field of the one result type, [`Response`]:
//!
//! | observer | accumulator | field |
//! |---|---|---|
//! | Poincaré samples | `(y, y')` at each period end `t_n = n T` | [`Response::poincare`] |
//! | extrema of `y` | min and max of the located extrema of `y` ([`locate_extremum`]) and the window's end values | [`Response::amplitude`] |
//! | mean of `y` | the quintic Hermite quadrature of each step ([`hermite5_integral`]) | [`Response::mean`] |
//! | peak of `|y'|` | the located extrema of `y'` ([`locate_ydot_extremum`]) and the window's end values | [`Response::max_abs_ydot`] |
//! | period | classification of the Poincaré samples ([`detect_period`]) | [`Response::periodicity`] |
//!
//! The scalar accumulator of the window observers is [`Window`]; the SIMD kernels hold the same
//! accumulators per lane (`ymin`, `ymax`, the mean's sums, `vmax`) and locate extrema with the
//! same interpolants, vectorized. Both paths end in [`response`], which runs the period
//! classification, so a point's `Response` is assembled in one place.
//!
//! Adding an observer: its accumulator here (and its lane form in the kernels), its field in
//! [`Response`] and [`WindowSummary`], its output column, and a test.

use super::point::Response;
use crate::analysis::period::{PeriodOptions, detect_period};
use crate::integrate::State;

/// The quintic Hermite interpolant of `y` on a step of length `h` from `y`, `y'`, `y''` at both
/// ends, at `s ∈ [0, 1]` (`t = t0 + s h`). Exact for polynomials of degree 5.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn hermite5(h: f64, y0: f64, v0: f64, a0: f64, y1: f64, v1: f64, a1: f64, s: f64) -> f64 {
    let (d0, d1) = (h * v0, h * v1);
    let (e0, e1) = (h * h * a0, h * h * a1);
    let s2 = s * s;
    let s3 = s2 * s;
    let s4 = s3 * s;
    let s5 = s4 * s;
    let h0 = 1.0 - 10.0 * s3 + 15.0 * s4 - 6.0 * s5;
    let h1 = s - 6.0 * s3 + 8.0 * s4 - 3.0 * s5;
    let h2 = 0.5 * (s2 - 3.0 * s3 + 3.0 * s4 - s5);
    let h3 = 0.5 * (s3 - 2.0 * s4 + s5);
    let h4 = -4.0 * s3 + 7.0 * s4 - 3.0 * s5;
    let h5 = 10.0 * s3 - 15.0 * s4 + 6.0 * s5;
    y0 * h0 + d0 * h1 + e0 * h2 + e1 * h3 + d1 * h4 + y1 * h5
}

/// `∫ y dt` over a step of length `h` by the quintic Hermite interpolant of [`hermite5`]:
/// `h [ (y0 + y1)/2 + h (v0 − v1)/10 + h² (a0 + a1)/120 ]`.
#[inline(always)]
pub fn hermite5_integral(h: f64, y0: f64, v0: f64, a0: f64, y1: f64, v1: f64, a1: f64) -> f64 {
    h * (0.5 * (y0 + y1) + h * (0.1 * (v0 - v1) + h * ((a0 + a1) * (1.0 / 120.0))))
}

/// The extremum of `y` inside a step where `y'` changes sign (`v0 · v1 < 0`): the root `s*` of
/// the cubic Hermite interpolant of `y'` (from `y'`, `y''` at both ends; this is RK4's dense
/// output of `y'`), found by safeguarded Newton iteration, and `y(s*)` from the quintic Hermite
/// interpolant of `y`. Returns `(s*, y(s*))`.
///
/// The value's error is that of the quintic, `O(h⁶)`; an error `δs` in the root only enters as
/// `O(δs²)` because `y'` vanishes there.
#[inline(never)]
pub fn locate_extremum(h: f64, y0: f64, v0: f64, a0: f64, y1: f64, v1: f64, a1: f64) -> (f64, f64) {
    // v(s) = v0 H00 + h a0 H10 + v1 H01 + h a1 H11.
    let (m0, m1) = (h * a0, h * a1);
    let v = |s: f64| {
        let s2 = s * s;
        let s3 = s2 * s;
        v0 * (2.0 * s3 - 3.0 * s2 + 1.0)
            + m0 * (s3 - 2.0 * s2 + s)
            + v1 * (3.0 * s2 - 2.0 * s3)
            + m1 * (s3 - s2)
    };
    let dv = |s: f64| {
        let s2 = s * s;
        v0 * (6.0 * s2 - 6.0 * s)
            + m0 * (3.0 * s2 - 4.0 * s + 1.0)
            + v1 * (6.0 * s - 6.0 * s2)
            + m1 * (3.0 * s2 - 2.0 * s)
    };
    // Bracket [lo, hi] with v(lo) of the sign of v0.
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut s = v0 / (v0 - v1);
    for _ in 0..40 {
        let fs = v(s);
        if fs == 0.0 {
            break;
        }
        if (fs > 0.0) == (v0 > 0.0) {
            lo = s;
        } else {
            hi = s;
        }
        let d = dv(s);
        let mut next = s - fs / d;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        let done = (next - s).abs() <= 1e-14;
        s = next;
        if done || hi - lo <= 1e-15 {
            break;
        }
    }
    (s, hermite5(h, y0, v0, a0, y1, v1, a1, s))
}

/// The turn `s ∈ [0, 1]` of the cubic Hermite interpolant through `(p0, p0')` and `(p1, p1')`
/// on a step of length `h` where `p0' · p1' < 0`: the root of its derivative
/// `p'(s) = 6 s (1 − s) (p1 − p0) + h p0' (3s² − 4s + 1) + h p1' (3s² − 2s)`, by safeguarded
/// Newton iteration from the root of the linear interpolant of `p'` (as [`locate_extremum`]
/// roots the cubic Hermite interpolant of `y'`).
pub fn hermite_turn(h: f64, p0: f64, d0: f64, p1: f64, d1: f64) -> f64 {
    let (m0, m1, dp) = (h * d0, h * d1, p1 - p0);
    let f = |s: f64| {
        let s2 = s * s;
        6.0 * (s - s2) * dp + m0 * (3.0 * s2 - 4.0 * s + 1.0) + m1 * (3.0 * s2 - 2.0 * s)
    };
    let df = |s: f64| (6.0 - 12.0 * s) * dp + m0 * (6.0 * s - 4.0) + m1 * (6.0 * s - 2.0);
    // Bracket [lo, hi] with f(lo) of the sign of f(0) = m0.
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let mut s = (d0 / (d0 - d1)).clamp(0.0, 1.0);
    for _ in 0..40 {
        let fs = f(s);
        if fs == 0.0 {
            break;
        }
        if (fs > 0.0) == (m0 > 0.0) {
            lo = s;
        } else {
            hi = s;
        }
        let mut next = s - fs / df(s);
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        let done = (next - s).abs() <= 1e-14;
        s = next;
        if done || hi - lo <= 1e-15 {
            break;
        }
    }
    s
}

/// `y'` at `s ∈ [0, 1]` from the quintic Hermite interpolant of `y` ([`hermite5`]), i.e. its
/// `s`-derivative over `h`.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn hermite5_slope(h: f64, y0: f64, v0: f64, a0: f64, y1: f64, v1: f64, a1: f64, s: f64) -> f64 {
    let s2 = s * s;
    let s3 = s2 * s;
    let s4 = s3 * s;
    let d1 = 1.0 - 18.0 * s2 + 32.0 * s3 - 15.0 * s4;
    let d2 = 0.5 * (2.0 * s - 9.0 * s2 + 12.0 * s3 - 5.0 * s4);
    let d3 = 0.5 * (3.0 * s2 - 8.0 * s3 + 5.0 * s4);
    let d4 = -12.0 * s2 + 28.0 * s3 - 15.0 * s4;
    let d5 = 30.0 * s2 - 60.0 * s3 + 30.0 * s4;
    v0 * d1 + v1 * d4 + h * (a0 * d2 + a1 * d3) + (y1 - y0) * d5 / h
}

/// The extremum of `y'` inside a step where `y''` changes sign (`a0 · a1 < 0`), located as the
/// extrema of `y` are ([`locate_extremum`]): the turn `s*` of the cubic Hermite interpolant of
/// `y'` (from `y'`, `y''` at both ends, the one that [`locate_extremum`] roots), by Newton
/// iteration ([`hermite_turn`]), and `y'(s*)` from the quintic Hermite interpolant of `y`
/// ([`hermite5_slope`]). Returns `(s*, y'(s*))`. An error `δs` in the turn only enters the value
/// as `O(δs²)` because `y''` vanishes there.
#[inline(never)]
pub fn locate_ydot_extremum(
    h: f64,
    y0: f64,
    v0: f64,
    a0: f64,
    y1: f64,
    v1: f64,
    a1: f64,
) -> (f64, f64) {
    let s = hermite_turn(h, v0, a0, v1, a1);
    (s, hermite5_slope(h, y0, v0, a0, y1, v1, a1, s))
}

// ---------------------------------------------------------------------------------------------
// The window observers.

/// What the window observers found over the recorded window of one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WindowSummary {
    /// `(max y − min y)/2`.
    pub amplitude: f64,
    /// The time average of `y`.
    pub mean: f64,
    /// `max |y'|`.
    pub max_abs_ydot: f64,
}

/// The scalar accumulator of the window observers (extrema and mean of `y`, peak of `|y'|`).
#[derive(Debug, Clone, Copy)]
pub struct Window {
    y_min: f64,
    y_max: f64,
    v_max: f64,
    integral: f64,
}

impl Window {
    /// Starts the window at the state `(y, y')` of its start.
    pub fn new(y_start: f64, v_start: f64) -> Self {
        Self {
            y_min: y_start,
            y_max: y_start,
            v_max: v_start.abs(),
            integral: 0.0,
        }
    }

    /// One step of length `h` with end data `(y, y', y'')` at both ends.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn step(&mut self, h: f64, y0: f64, v0: f64, a0: f64, y1: f64, v1: f64, a1: f64) {
        self.integral += hermite5_integral(h, y0, v0, a0, y1, v1, a1);
        if v0 * v1 < 0.0 {
            let (_, y) = locate_extremum(h, y0, v0, a0, y1, v1, a1);
            self.y_min = self.y_min.min(y);
            self.y_max = self.y_max.max(y);
        } else if v1 == 0.0 {
            self.y_min = self.y_min.min(y1);
            self.y_max = self.y_max.max(y1);
        }
        if a0 * a1 < 0.0 {
            let (_, v) = locate_ydot_extremum(h, y0, v0, a0, y1, v1, a1);
            self.v_max = self.v_max.max(v.abs());
        }
    }

    /// The summary, with the window's end state `(y, y')` and its total length `duration`.
    pub fn finish(self, y_end: f64, v_end: f64, duration: f64) -> WindowSummary {
        let y_min = self.y_min.min(y_end);
        let y_max = self.y_max.max(y_end);
        WindowSummary {
            amplitude: 0.5 * (y_max - y_min),
            mean: self.integral / duration,
            max_abs_ydot: self.v_max.max(v_end.abs()),
        }
    }
}

/// The response of a finished point: its Poincaré samples, the window observers' summary and
/// the end state, with the period classified from the samples (every batch solver ends here).
pub fn response(
    poincare: Vec<[f64; 2]>,
    window: WindowSummary,
    final_state: State<2>,
    period: &PeriodOptions,
) -> Response {
    let periodicity = detect_period(&poincare, period);
    Response {
        poincare,
        amplitude: window.amplitude,
        mean: window.mean,
        max_abs_ydot: window.max_abs_ydot,
        periodicity,
        final_state,
        lyapunov: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hermite5_is_exact_for_quintics() {
        // y = 1 - 2t + 0.5t^2 + 3t^3 - t^4 + 0.7t^5 on [0.3, 1.1].
        let c = [1.0, -2.0, 0.5, 3.0, -1.0, 0.7];
        let y = |t: f64| c.iter().rev().fold(0.0, |acc, &k| acc * t + k);
        let v = |t: f64| {
            c.iter()
                .enumerate()
                .skip(1)
                .map(|(i, &k)| i as f64 * k * t.powi(i as i32 - 1))
                .sum::<f64>()
        };
        let a = |t: f64| {
            c.iter()
                .enumerate()
                .skip(2)
                .map(|(i, &k)| (i * (i - 1)) as f64 * k * t.powi(i as i32 - 2))
                .sum::<f64>()
        };
        let big_y = |t: f64| {
            c.iter()
                .enumerate()
                .map(|(i, &k)| k * t.powi(i as i32 + 1) / (i + 1) as f64)
                .sum::<f64>()
        };
        let (t0, t1) = (0.3, 1.1);
        let h = t1 - t0;
        for s in [0.0, 0.1, 0.37, 0.5, 0.9, 1.0] {
            let got = hermite5(h, y(t0), v(t0), a(t0), y(t1), v(t1), a(t1), s);
            assert!((got - y(t0 + s * h)).abs() < 1e-13, "s = {s}");
        }
        let got = hermite5_integral(h, y(t0), v(t0), a(t0), y(t1), v(t1), a(t1));
        assert!((got - (big_y(t1) - big_y(t0))).abs() < 1e-13);
    }

    #[test]
    fn extremum_of_a_sine_is_located_between_samples() {
        // y = sin t has its maximum 1 at t = π/2, inside the step [1.5, 1.7].
        let (t0, t1) = (1.5f64, 1.7f64);
        let (s, y) = locate_extremum(
            t1 - t0,
            t0.sin(),
            t0.cos(),
            -t0.sin(),
            t1.sin(),
            t1.cos(),
            -t1.sin(),
        );
        assert!((t0 + s * (t1 - t0) - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
        // The quintic's error bound here is h⁶/(720 · 64) ≈ 1.4e-9 (the cubic's: h⁴/384 ≈ 4e-6).
        assert!((y - 1.0).abs() < 1.5e-9, "{}", y - 1.0);
        // A step end value would be 1 - cos(0.07) ≈ 2.4e-3 off.
        assert!(t1.sin() < 0.998);
    }

    #[test]
    fn ydot_extremum_of_a_sine_is_located_between_samples() {
        // y = −cos t: y' = sin t has its maximum 1 at t = π/2, inside the step [1.5, 1.7];
        // y'' = cos t changes sign there.
        let (t0, t1) = (1.5f64, 1.7f64);
        let (s, v) = locate_ydot_extremum(
            t1 - t0,
            -t0.cos(),
            t0.sin(),
            t0.cos(),
            -t1.cos(),
            t1.sin(),
            t1.cos(),
        );
        // The turn of the cubic interpolant of y' is O(h³) off (4.4e-5 here); the value only
        // feels the square of that.
        let dt = t0 + s * (t1 - t0) - std::f64::consts::FRAC_PI_2;
        assert!(dt.abs() < 1e-4, "{dt:e}");
        assert!((v - 1.0).abs() < 1e-8, "{}", v - 1.0);
        // The step ends are ~2.4e-3 below it.
        assert!(t1.sin() < 0.998 && t0.sin() < 0.998);
    }

    #[test]
    fn hermite5_slope_is_the_derivative_of_hermite5() {
        let (h, y0, v0, a0, y1, v1, a1) = (0.3, 0.2, -1.1, 0.7, -0.1, 0.4, 2.0);
        for s in [0.0, 0.25, 0.6, 1.0] {
            let e = 1e-6;
            let fd = (hermite5(h, y0, v0, a0, y1, v1, a1, s + e)
                - hermite5(h, y0, v0, a0, y1, v1, a1, s - e))
                / (2.0 * e * h);
            let got = hermite5_slope(h, y0, v0, a0, y1, v1, a1, s);
            assert!((got - fd).abs() < 1e-7, "s = {s}: {got} vs {fd}");
        }
        assert_eq!(hermite5_slope(h, y0, v0, a0, y1, v1, a1, 0.0), v0);
        assert!((hermite5_slope(h, y0, v0, a0, y1, v1, a1, 1.0) - v1).abs() < 1e-15);
    }

    #[test]
    fn the_window_peak_of_ydot_includes_its_end_values() {
        // y = t²/2 on [0, 1] in one step: y' = t grows, no interior extremum.
        let mut w = Window::new(0.0, 0.0);
        w.step(1.0, 0.0, 0.0, 1.0, 0.5, 1.0, 1.0);
        let s = w.finish(0.5, 1.0, 1.0);
        assert_eq!(s.max_abs_ydot, 1.0);
        assert_eq!(s.amplitude, 0.25);
    }
}
