//! Reference problems with exact solutions, shared by the tests and the benches.
//!
//! - [`ForcedOscillator`]: `x'' + 2ζω0 x' + ω0² x = F cos(Ω t)`, solved exactly (transient +
//!   steady state) from any initial state, in all three damping regimes;
//! - [`Decay`]: `y' = −λ y`;
//! - [`QuadraticBlowup`]: `x' = x²`, which blows up in finite time;
//! - [`LinearEq17`]: Eq 17 with `α2 = 0` (a [`Duffing`] model, so every sweep path and SIMD
//!   kernel can run it), solved exactly through [`ForcedOscillator`]: the steady amplitude,
//!   mean, Poincaré point and peak of `|y'|` that the sweep observers must find;
//! - [`duffing_eq17`]: the Eq 17 case used to compare the methods and to time them (no exact
//!   solution).

use super::{Duffing, DuffingParams};
use crate::integrate::{OdeSystem, State};

/// A parameter of a reference problem out of its range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("reference problem: {what} = {value} is out of range ({why})")]
pub struct InvalidReference {
    /// The parameter.
    pub what: &'static str,
    /// Its value.
    pub value: f64,
    /// What is required.
    pub why: &'static str,
}

/// The forced damped linear oscillator `x'' + 2ζω0 x' + ω0² x = F cos(Ω t)`, as the first-order
/// system in `[x, x']`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForcedOscillator {
    /// Damping ratio ζ >= 0.
    pub zeta: f64,
    /// Natural frequency ω0 > 0.
    pub omega0: f64,
    /// Forcing amplitude F.
    pub forcing: f64,
    /// Forcing frequency Ω >= 0.
    pub omega: f64,
}

impl ForcedOscillator {
    /// Checks the parameters: all finite, `ζ >= 0`, `ω0 > 0`, `Ω >= 0`, and no undamped
    /// resonance (`ζ = 0` with `Ω = ω0` and `F != 0` has no bounded steady state).
    pub fn new(zeta: f64, omega0: f64, forcing: f64, omega: f64) -> Result<Self, InvalidReference> {
        let bad = |what, value, why| Err(InvalidReference { what, value, why });
        if !(zeta.is_finite() && zeta >= 0.0) {
            return bad("zeta", zeta, "finite and >= 0");
        }
        if !(omega0.is_finite() && omega0 > 0.0) {
            return bad("omega0", omega0, "finite and > 0");
        }
        if !forcing.is_finite() {
            return bad("forcing", forcing, "finite");
        }
        if !(omega.is_finite() && omega >= 0.0) {
            return bad("omega", omega, "finite and >= 0");
        }
        let s = Self {
            zeta,
            omega0,
            forcing,
            omega,
        };
        if forcing != 0.0 && !(s.denominator() > 0.0) {
            return bad(
                "omega",
                omega,
                "undamped resonance: omega = omega0 with zeta = 0",
            );
        }
        Ok(s)
    }

    /// `(ω0² − Ω²)² + (2ζω0Ω)²`.
    fn denominator(&self) -> f64 {
        let d = self.omega0 * self.omega0 - self.omega * self.omega;
        let c = 2.0 * self.zeta * self.omega0 * self.omega;
        d * d + c * c
    }

    /// Coefficients `(A, B)` of the steady state `x_p = A cos Ωt + B sin Ωt`.
    pub fn steady_coefficients(&self) -> (f64, f64) {
        if self.forcing == 0.0 {
            return (0.0, 0.0);
        }
        let den = self.denominator();
        let d = self.omega0 * self.omega0 - self.omega * self.omega;
        let c = 2.0 * self.zeta * self.omega0 * self.omega;
        (self.forcing * d / den, self.forcing * c / den)
    }

    /// Amplitude `F / sqrt((ω0² − Ω²)² + (2ζω0Ω)²)` of the steady state.
    pub fn steady_amplitude(&self) -> f64 {
        let (a, b) = self.steady_coefficients();
        a.hypot(b)
    }

    /// The exact solution through `x(t0) = x0` (`x0 = [x, x']`).
    pub fn solution(&self, t0: f64, x0: &State<2>) -> OscillatorSolution {
        let (a, b) = self.steady_coefficients();
        let w = self.omega;
        let (s0, c0) = (w * t0).sin_cos();
        // Initial state of the homogeneous part y = x − x_p.
        let y0 = x0[0] - (a * c0 + b * s0);
        let v0 = x0[1] - w * (-a * s0 + b * c0);
        let (z, w0) = (self.zeta, self.omega0);
        let hom = if z < 1.0 {
            let sigma = z * w0;
            let wd = w0 * (1.0 - z * z).sqrt();
            Homogeneous::Under {
                sigma,
                wd,
                c1: y0,
                c2: (v0 + sigma * y0) / wd,
            }
        } else if z == 1.0 {
            Homogeneous::Critical {
                w0,
                c1: y0,
                c2: v0 + w0 * y0,
            }
        } else {
            let q = w0 * (z * z - 1.0).sqrt();
            let r1 = -z * w0 + q;
            let r2 = -z * w0 - q;
            let c1 = (v0 - r2 * y0) / (r1 - r2);
            Homogeneous::Over {
                r1,
                r2,
                c1,
                c2: y0 - c1,
            }
        };
        OscillatorSolution {
            t0,
            a,
            b,
            omega: w,
            hom,
        }
    }
}

impl OdeSystem<2> for ForcedOscillator {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &State<2>) -> State<2> {
        State::<2>::new(
            x[1],
            self.forcing * (self.omega * t).cos()
                - 2.0 * self.zeta * self.omega0 * x[1]
                - self.omega0 * self.omega0 * x[0],
        )
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Homogeneous {
    /// `e^{−στ} (c1 cos ωd τ + c2 sin ωd τ)`.
    Under {
        sigma: f64,
        wd: f64,
        c1: f64,
        c2: f64,
    },
    /// `e^{−ω0 τ} (c1 + c2 τ)`.
    Critical { w0: f64, c1: f64, c2: f64 },
    /// `c1 e^{r1 τ} + c2 e^{r2 τ}`.
    Over { r1: f64, r2: f64, c1: f64, c2: f64 },
}

/// The exact solution of a [`ForcedOscillator`] from one initial state: steady state plus
/// transient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OscillatorSolution {
    t0: f64,
    a: f64,
    b: f64,
    omega: f64,
    hom: Homogeneous,
}

impl OscillatorSolution {
    /// `[x(t), x'(t)]`.
    pub fn at(&self, t: f64) -> State<2> {
        let (s, c) = (self.omega * t).sin_cos();
        let xp = self.a * c + self.b * s;
        let vp = self.omega * (-self.a * s + self.b * c);
        let tau = t - self.t0;
        let (y, v) = match self.hom {
            Homogeneous::Under { sigma, wd, c1, c2 } => {
                let e = (-sigma * tau).exp();
                let (sn, cs) = (wd * tau).sin_cos();
                (
                    e * (c1 * cs + c2 * sn),
                    e * ((wd * c2 - sigma * c1) * cs - (sigma * c2 + wd * c1) * sn),
                )
            }
            Homogeneous::Critical { w0, c1, c2 } => {
                let e = (-w0 * tau).exp();
                (e * (c1 + c2 * tau), e * (c2 - w0 * (c1 + c2 * tau)))
            }
            Homogeneous::Over { r1, r2, c1, c2 } => {
                let (e1, e2) = ((r1 * tau).exp(), (r2 * tau).exp());
                (c1 * e1 + c2 * e2, r1 * c1 * e1 + r2 * c2 * e2)
            }
        };
        State::<2>::new(xp + y, vp + v)
    }
}

/// Exponential decay `y' = −λ y`, exact solution `y0 e^{−λ (t − t0)}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decay {
    /// Rate λ.
    pub lambda: f64,
}

impl Decay {
    /// The exact solution at `t` from `y(t0) = y0`.
    pub fn exact(&self, t0: f64, y0: f64, t: f64) -> f64 {
        y0 * (-self.lambda * (t - t0)).exp()
    }
}

impl OdeSystem<1> for Decay {
    #[inline(always)]
    fn rhs(&self, _t: f64, x: &State<1>) -> State<1> {
        State::<1>::new(-self.lambda * x[0])
    }
}

/// `x' = x²`, exact solution `x(t) = x0 / (1 − x0 (t − t0))`: for `x0 > 0` it blows up at
/// `t0 + 1 / x0`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct QuadraticBlowup;

impl QuadraticBlowup {
    /// The exact solution at `t` (before the blow-up time).
    pub fn exact(&self, t0: f64, x0: f64, t: f64) -> f64 {
        x0 / (1.0 - x0 * (t - t0))
    }

    /// The blow-up time `t0 + 1 / x0` (for `x0 > 0`).
    pub fn blowup_time(&self, t0: f64, x0: f64) -> f64 {
        t0 + 1.0 / x0
    }
}

impl OdeSystem<1> for QuadraticBlowup {
    #[inline(always)]
    fn rhs(&self, _t: f64, x: &State<1>) -> State<1> {
        State::<1>::new(x[0] * x[0])
    }
}

/// Eq 17 with `α2 = 0`, `y'' + γ y' + α1 y + Δ = F cos Ωt`: the forced oscillator
/// ([`ForcedOscillator`] with `ω0 = √α1`, `ζ = γ / (2√α1)`) around the offset `−Δ/α1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearEq17 {
    /// The coefficients (`alpha2 = 0`).
    pub p: DuffingParams,
    /// The forcing frequency Ω > 0.
    pub omega: f64,
}

impl LinearEq17 {
    /// Eq 17 with `γ`, `α1 > 0`, `Δ`, `F` and Ω (`α2 = 0`).
    pub fn new(
        gamma: f64,
        alpha1: f64,
        delta: f64,
        forcing: f64,
        omega: f64,
    ) -> Result<Self, InvalidReference> {
        if !(alpha1.is_finite() && alpha1 > 0.0) {
            return Err(InvalidReference {
                what: "alpha1",
                value: alpha1,
                why: "finite and > 0",
            });
        }
        if !(omega.is_finite() && omega > 0.0) {
            return Err(InvalidReference {
                what: "omega",
                value: omega,
                why: "finite and > 0",
            });
        }
        let s = Self {
            p: DuffingParams {
                gamma,
                alpha1,
                alpha2: 0.0,
                delta,
                forcing,
            },
            omega,
        };
        s.oscillator()?;
        Ok(s)
    }

    /// The model.
    pub fn model(&self) -> Duffing {
        Duffing::new(self.p, self.omega)
    }

    /// The oscillator of `y + Δ/α1`.
    pub fn oscillator(&self) -> Result<ForcedOscillator, InvalidReference> {
        let w0 = self.p.alpha1.sqrt();
        ForcedOscillator::new(0.5 * self.p.gamma / w0, w0, self.p.forcing, self.omega)
    }

    /// The offset `−Δ/α1`: the time average of `y` in the steady state.
    pub fn offset(&self) -> f64 {
        -self.p.delta / self.p.alpha1
    }

    /// The steady amplitude `(max y − min y)/2`.
    pub fn steady_amplitude(&self) -> f64 {
        self.osc().steady_amplitude()
    }

    /// The steady peak of `|y'|`: amplitude × Ω.
    pub fn steady_peak_ydot(&self) -> f64 {
        self.steady_amplitude() * self.omega
    }

    /// The steady state `[y, y']` at forcing phase 0 (every Poincaré point).
    pub fn steady_poincare(&self) -> [f64; 2] {
        let (a, b) = self.osc().steady_coefficients();
        [self.offset() + a, b * self.omega]
    }

    /// The exact `[y, y']` at `t` from `x0` at `t = 0`.
    pub fn at(&self, x0: &State<2>, t: f64) -> State<2> {
        let shift = State::<2>::new(self.offset(), 0.0);
        self.osc().solution(0.0, &(x0 - shift)).at(t) + shift
    }

    fn osc(&self) -> ForcedOscillator {
        self.oscillator()
            .expect("the parameters were checked by LinearEq17::new")
    }
}

/// The Eq 17 case on which the methods are compared and timed: γ = 0.05, α1 = 0.1, α2 = 0.5,
/// Δ = 0.01, F = 0.5, Ω = 1.8 (period `2π / 1.8 ≈ 3.49`).
pub fn duffing_eq17() -> Duffing {
    Duffing::new(
        DuffingParams {
            gamma: 0.05,
            alpha1: 0.1,
            alpha2: 0.5,
            delta: 0.01,
            forcing: 0.5,
        },
        1.8,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_eq17_solves_eq17() {
        let r = LinearEq17::new(0.3, 1.0, 0.01, 0.5, 0.8).unwrap();
        let m = r.model();
        let x0 = State::<2>::new(0.2, -0.1);
        for t in [0.0, 0.7, 3.0, 11.0] {
            let e = 1e-4;
            let (xm, x, xp) = (r.at(&x0, t - e), r.at(&x0, t), r.at(&x0, t + e));
            let d = m.rhs(t, &x);
            assert!(((xp[0] - xm[0]) / (2.0 * e) - d[0]).abs() < 1e-7, "t = {t}");
            assert!(((xp[1] - xm[1]) / (2.0 * e) - d[1]).abs() < 1e-7, "t = {t}");
        }
        assert!((r.at(&x0, 0.0) - x0).amax() < 1e-15);
        // Long after the transient: the steady Poincaré point, amplitude and peak of |y'|.
        let t = 200.0 * std::f64::consts::TAU / 0.8;
        let q = r.steady_poincare();
        assert!((r.at(&x0, t) - State::<2>::new(q[0], q[1])).amax() < 1e-12);
        let amp = r.steady_amplitude();
        assert!((q[0] - r.offset()).abs() <= amp && q[1].abs() <= r.steady_peak_ydot());
        assert!(LinearEq17::new(0.3, 0.0, 0.0, 0.5, 0.8).is_err());
    }

    /// Residual of `x'' + 2ζω0 x' + ω0² x − F cos Ωt` by central differences of the exact
    /// solution, plus the consistency of the returned derivative.
    fn check(osc: &ForcedOscillator, t0: f64, x0: State<2>) {
        let sol = osc.solution(t0, &x0);
        let s0 = sol.at(t0);
        assert!((s0 - x0).amax() < 1e-13, "initial state {s0:?} vs {x0:?}");
        let h = 1e-4;
        for &t in &[t0 + 0.3, t0 + 1.7, t0 + 6.1, t0 + 20.0] {
            let (xm, x, xp) = (sol.at(t - h), sol.at(t), sol.at(t + h));
            let acc = (xp[0] - 2.0 * x[0] + xm[0]) / (h * h);
            let vel = (xp[0] - xm[0]) / (2.0 * h);
            assert!(
                (vel - x[1]).abs() < 1e-7,
                "x' at t = {t}: {vel} vs {}",
                x[1]
            );
            let f = osc.rhs(t, &x);
            assert!(
                (acc - f[1]).abs() < 1e-5,
                "x'' at t = {t}: {acc} vs {}",
                f[1]
            );
        }
    }

    #[test]
    fn oscillator_solutions_satisfy_the_ode_in_all_regimes() {
        let x0 = State::<2>::new(0.7, -1.3);
        for zeta in [0.0, 0.1, 0.7, 1.0, 1.5, 4.0] {
            let osc = ForcedOscillator::new(zeta, 1.3, 0.8, 0.9).unwrap();
            check(&osc, 0.4, x0);
        }
        // Unforced.
        let osc = ForcedOscillator::new(0.2, 2.0, 0.0, 2.0).unwrap();
        check(&osc, -1.0, x0);
    }

    #[test]
    fn steady_state_amplitude_and_decay_of_transient() {
        let osc = ForcedOscillator::new(0.1, 1.0, 0.5, 1.3).unwrap();
        let d = (1.0f64 - 1.69).powi(2) + (2.0f64 * 0.1 * 1.3).powi(2);
        assert!((osc.steady_amplitude() - 0.5 / d.sqrt()).abs() < 1e-15);
        // After 600 time units the transient (e^{-0.1 t}) is gone: |x| stays below the amplitude.
        let sol = osc.solution(0.0, &State::<2>::new(3.0, 0.0));
        let amp = (0..200)
            .map(|i| sol.at(600.0 + 0.05 * i as f64)[0].abs())
            .fold(0.0, f64::max);
        assert!((amp - osc.steady_amplitude()).abs() < 1e-3 * amp, "{amp}");
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        assert!(ForcedOscillator::new(-0.1, 1.0, 1.0, 1.0).is_err());
        assert!(ForcedOscillator::new(0.1, 0.0, 1.0, 1.0).is_err());
        assert!(ForcedOscillator::new(0.1, 1.0, f64::NAN, 1.0).is_err());
        assert!(ForcedOscillator::new(0.1, 1.0, 1.0, -1.0).is_err());
        let e = ForcedOscillator::new(0.0, 1.0, 1.0, 1.0).unwrap_err();
        assert_eq!(e.what, "omega");
        assert!(ForcedOscillator::new(0.0, 1.0, 0.0, 1.0).is_ok());
    }

    #[test]
    fn decay_and_blowup_exact_solutions() {
        let d = Decay { lambda: 2.0 };
        assert!((d.exact(1.0, 3.0, 2.0) - 3.0 * (-2.0f64).exp()).abs() < 1e-15);
        let b = QuadraticBlowup;
        assert_eq!(b.blowup_time(0.0, 1.0), 1.0);
        // x' = x² for the exact solution, by central differences.
        let (t, h) = (0.5, 1e-5);
        let dx = (b.exact(0.0, 1.0, t + h) - b.exact(0.0, 1.0, t - h)) / (2.0 * h);
        assert!((dx - b.exact(0.0, 1.0, t).powi(2)).abs() < 1e-8);
    }
}
