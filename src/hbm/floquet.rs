//! Eq 17 with its variational equations over one forcing period, written in the phase
//! `θ = Ω t ∈ [0, 2π]` so that the period is fixed and Ω enters only as a factor:
//! ```text
//! dx/dθ = f(x, θ) / Ω,            f = (y', F cos θ − γ y' − α1 y − α2 y³ − Δ)
//! dΦ/dθ = A(y) Φ / Ω,             A = [[0, 1], [−(α1 + 3α2 y²), −γ]],   Φ(0) = I
//! dw/dθ = A(y) w / Ω − f / Ω²,    w = ∂x/∂Ω,                             w(0) = 0
//! ```
//! `Φ(2π)` is the monodromy matrix: its eigenvalues are the Floquet multipliers, with
//! `μ1 μ2 = exp(−2πγ/Ω)` (Liouville), which the tests check.

use super::single::eigenvalues_2x2;
use crate::integrate::{
    DriveOptions, IntegrationError, NoObserver, OdeSystem, State, Stepper, integrate,
};
use crate::models::{Duffing, DuffingParams};
use nalgebra::{Complex, Matrix2, Vector2};
use std::f64::consts::TAU;

#[inline(always)]
/// Eq 17's vector field at phase θ = Ω t (the model's own force, [`Duffing::internal`]).
fn field(p: &DuffingParams, y: f64, v: f64, theta: f64) -> (f64, f64) {
    let m = Duffing::new(*p, 1.0);
    (v, p.forcing * theta.cos() - m.internal(y, v))
}

/// The first six rows shared by [`Variational`] and [`Sensitivity`] (time θ = Ω t, so every
/// row carries 1/Ω), and the pieces the sensitivity rows reuse: `(rows, f0, f1, k)` with
/// `k = α1 + 3 α2 y²`.
fn variational_rows(
    p: &DuffingParams,
    omega: f64,
    x: &[f64],
    theta: f64,
) -> ([f64; 6], f64, f64, f64) {
    let inv = 1.0 / omega;
    let (f0, f1) = field(p, x[0], x[1], theta);
    let k = p.alpha1 + 3.0 * p.alpha2 * x[0] * x[0];
    let g = p.gamma;
    let rows = [
        f0 * inv,
        f1 * inv,
        x[3] * inv,
        (-k * x[2] - g * x[3]) * inv,
        x[5] * inv,
        (-k * x[4] - g * x[5]) * inv,
    ];
    (rows, f0, f1, k)
}

/// State, and fundamental matrix (columns), in θ: `[y, y', Φ11, Φ21, Φ12, Φ22]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variational {
    /// Coefficients of Eq 17.
    pub p: DuffingParams,
    /// Forcing frequency Ω.
    pub omega: f64,
}

impl OdeSystem<6> for Variational {
    #[inline]
    fn rhs(&self, theta: f64, x: &State<6>) -> State<6> {
        let (rows, _, _, _) = variational_rows(&self.p, self.omega, x.as_slice(), theta);
        State::<6>::from(rows)
    }
}

/// [`Variational`] plus the sensitivity `w = ∂x/∂Ω`: `[y, y', Φ11, Φ21, Φ12, Φ22, w1, w2]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensitivity {
    /// Coefficients of Eq 17.
    pub p: DuffingParams,
    /// Forcing frequency Ω.
    pub omega: f64,
}

impl OdeSystem<8> for Sensitivity {
    #[inline]
    fn rhs(&self, theta: f64, x: &State<8>) -> State<8> {
        let (r, f0, f1, k) = variational_rows(&self.p, self.omega, x.as_slice(), theta);
        let (inv, g) = (1.0 / self.omega, self.p.gamma);
        State::<8>::from([
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            r[5],
            (x[7] - f0 * inv) * inv,
            (-k * x[6] - g * x[7] - f1 * inv) * inv,
        ])
    }
}

/// Integrates [`Variational`] over one period from `x0 = (y(0), y'(0))`; returns the end state
/// and the monodromy matrix.
pub fn monodromy<St: Stepper<6>>(
    p: &DuffingParams,
    omega: f64,
    x0: Vector2<f64>,
    stepper: &mut St,
) -> Result<(Vector2<f64>, Matrix2<f64>), IntegrationError> {
    let sys = Variational { p: *p, omega };
    let s0 = State::<6>::from([x0[0], x0[1], 1.0, 0.0, 0.0, 1.0]);
    integrate(
        &sys,
        stepper,
        0.0,
        &s0,
        TAU,
        &mut NoObserver,
        &DriveOptions::default(),
    )?;
    let x = stepper.x();
    Ok((
        Vector2::new(x[0], x[1]),
        Matrix2::new(x[2], x[4], x[3], x[5]),
    ))
}

/// Floquet multipliers of the orbit through `x0` (ordered by increasing real part).
pub fn floquet_multipliers<St: Stepper<6>>(
    p: &DuffingParams,
    omega: f64,
    x0: Vector2<f64>,
    stepper: &mut St,
) -> Result<[Complex<f64>; 2], IntegrationError> {
    let (_, m) = monodromy(p, omega, x0, stepper)?;
    Ok(eigenvalues_2x2(&m))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::Rk4;

    #[test]
    fn linear_oscillator_multipliers_are_exact() {
        // α2 = 0: y'' + γ y' + α1 y = F cos Ωt; the multipliers are exp((−γ/2 ± iω_d) T).
        let p = DuffingParams {
            gamma: 0.05,
            alpha1: 0.8,
            alpha2: 0.0,
            delta: 0.0,
            forcing: 0.1,
        };
        let omega = 1.3;
        let mut rk = Rk4::<6>::new(TAU / 2000.0).unwrap();
        let mu = floquet_multipliers(&p, omega, Vector2::new(0.1, -0.2), &mut rk).unwrap();
        let t = TAU / omega;
        let wd = (p.alpha1 - 0.25 * p.gamma * p.gamma).sqrt();
        let ex = Complex::new(-0.5 * p.gamma * t, wd * t).exp();
        let got = if mu[0].im > 0.0 { mu[0] } else { mu[1] };
        let want = if ex.im > 0.0 { ex } else { ex.conj() };
        assert!((got - want).norm() < 1e-10, "{got} vs {want}");
    }

    #[test]
    fn liouville_and_sensitivity_by_finite_difference() {
        let p = DuffingParams {
            gamma: 0.0228,
            alpha1: 0.6457,
            alpha2: 0.0716,
            delta: 0.0106,
            forcing: 0.0358,
        };
        let omega = 0.9;
        let x0 = Vector2::new(0.4, -0.1);
        let mut rk = Rk4::<6>::new(TAU / 1000.0).unwrap();
        let (_, m) = monodromy(&p, omega, x0, &mut rk).unwrap();
        let want = (-TAU * p.gamma / omega).exp();
        assert!((m.determinant() - want).abs() < 1e-9);
        // w = ∂x(2π)/∂Ω against central differences of the end state.
        let end = |w: f64| {
            let mut rk = Rk4::<8>::new(TAU / 1000.0).unwrap();
            let s0 = State::<8>::from([x0[0], x0[1], 1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
            let sys = Sensitivity { p, omega: w };
            integrate(
                &sys,
                &mut rk,
                0.0,
                &s0,
                TAU,
                &mut NoObserver,
                &DriveOptions::default(),
            )
            .unwrap();
            *rk.x()
        };
        let x = end(omega);
        let h = 1e-5;
        let (xp, xm) = (end(omega + h), end(omega - h));
        for i in 0..2 {
            let fd = (xp[i] - xm[i]) / (2.0 * h);
            assert!((x[6 + i] - fd).abs() < 1e-6 * fd.abs().max(1.0), "{i}");
        }
    }
}
