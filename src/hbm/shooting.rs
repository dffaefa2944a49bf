//! Shooting for the forced periodic orbit of Eq 17: the reference for folds and period
//! doublings.
//!
//! Unknowns `u = x(0) = (y(0), y'(0))`, parameter `λ = Ω`, residual `x(T) − x(0)` with
//! `T = 2π/Ω`, integrated in the phase θ ([`super::floquet::Sensitivity`]) so the end time is
//! fixed at 2π. The Jacobian `[Φ(2π) − I | ∂x(2π)/∂Ω]` comes from the same integration; the
//! multipliers are the eigenvalues of `Φ(2π)`.

use super::floquet::Sensitivity;
use super::fourier::{Harmonics, interpolate};
use super::single::eigenvalues_2x2;
use crate::continuation::{EvalError, Problem, Stability};
use crate::integrate::{DriveOptions, NoObserver, Rk4, Sampler, State, Stepper, integrate};
use crate::models::DuffingParams;
use nalgebra::{DMatrix, DVector, Matrix2};
use std::cell::RefCell;
use std::f64::consts::TAU;

/// The shooting residual `x(2π/Ω) − x(0)` of Eq 17, integrated by `St` (cloned for every
/// integration; for RK4 give it the step `2π / steps_per_period`).
#[derive(Debug, Clone)]
pub struct Shooting<St: Stepper<8> + Clone = Rk4<8>> {
    p: DuffingParams,
    stepper: St,
    with_stability: bool,
    /// The last integration: `(y0, v0, Ω)` and its end state, shared by residual and Jacobian.
    cache: RefCell<Option<([f64; 3], State<8>)>>,
}

impl Shooting<Rk4<8>> {
    /// Shooting with RK4 and `steps_per_period` steps per forcing period.
    pub fn rk4(p: DuffingParams, steps_per_period: usize) -> Result<Self, super::HbmError> {
        if steps_per_period < 8 {
            return Err(super::HbmError::InvalidOption(format!(
                "steps_per_period = {steps_per_period} must be >= 8"
            )));
        }
        let rk = Rk4::new(TAU / steps_per_period as f64)
            .map_err(|e| super::HbmError::InvalidOption(e.to_string()))?;
        Ok(Self::new(p, rk))
    }
}

impl<St: Stepper<8> + Clone> Shooting<St> {
    /// Shooting with the given stepper.
    pub fn new(p: DuffingParams, stepper: St) -> Self {
        Self {
            p,
            stepper,
            with_stability: true,
            cache: RefCell::new(None),
        }
    }

    /// Whether [`Problem::stability`] reports the multipliers (default true).
    pub fn set_stability(&mut self, on: bool) {
        self.with_stability = on;
    }

    /// The parameters.
    pub fn params(&self) -> &DuffingParams {
        &self.p
    }

    /// Integrates state, fundamental matrix and Ω-sensitivity over one period.
    pub fn flow(&self, u: &DVector<f64>, omega: f64) -> Result<State<8>, EvalError> {
        let key = [u[0], u[1], omega];
        if let Some((k, x)) = *self.cache.borrow()
            && k == key
        {
            return Ok(x);
        }
        if !(omega > 0.0) {
            return Err(EvalError(format!("Ω = {omega} must be > 0")));
        }
        let sys = Sensitivity { p: self.p, omega };
        let s0 = State::<8>::from([u[0], u[1], 1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let mut st = self.stepper.clone();
        integrate(
            &sys,
            &mut st,
            0.0,
            &s0,
            TAU,
            &mut NoObserver,
            &DriveOptions::default(),
        )
        .map_err(|e| EvalError(format!("shooting integration at Ω = {omega}: {e}")))?;
        let x = *st.x();
        *self.cache.borrow_mut() = Some((key, x));
        Ok(x)
    }

    /// The monodromy matrix `Φ(2π)` of the orbit through `u`.
    pub fn monodromy(&self, u: &DVector<f64>, omega: f64) -> Result<Matrix2<f64>, EvalError> {
        let x = self.flow(u, omega)?;
        Ok(Matrix2::new(x[2], x[4], x[3], x[5]))
    }

    /// The Fourier series of `y` over one period, from `samples` equispaced samples (a power of
    /// two is best), truncated at `samples/2 − 1` harmonics.
    pub fn orbit(
        &self,
        u: &DVector<f64>,
        omega: f64,
        samples: usize,
    ) -> Result<Harmonics, EvalError> {
        let sys = Sensitivity { p: self.p, omega };
        let s0 = State::<8>::from([u[0], u[1], 1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        let mut st = self.stepper.clone();
        let mut obs = Sampler::<8>::new(0.0, TAU / samples as f64, samples);
        integrate(
            &sys,
            &mut st,
            0.0,
            &s0,
            TAU,
            &mut obs,
            &DriveOptions::default(),
        )
        .map_err(|e| EvalError(format!("orbit integration at Ω = {omega}: {e}")))?;
        if obs.samples.len() != samples {
            return Err(EvalError(format!(
                "orbit sampling got {} of {samples} samples",
                obs.samples.len()
            )));
        }
        let y: Vec<f64> = obs.samples.iter().map(|(_, x)| x[0]).collect();
        Ok(interpolate(&y, samples / 2 - 1))
    }
}

impl<St: Stepper<8> + Clone> Problem for Shooting<St> {
    fn dim(&self) -> usize {
        2
    }

    fn residual(
        &self,
        u: &DVector<f64>,
        omega: f64,
        out: &mut DVector<f64>,
    ) -> Result<(), EvalError> {
        let x = self.flow(u, omega)?;
        out[0] = x[0] - u[0];
        out[1] = x[1] - u[1];
        Ok(())
    }

    fn jacobian(
        &self,
        u: &DVector<f64>,
        omega: f64,
        out: &mut DMatrix<f64>,
    ) -> Result<(), EvalError> {
        let x = self.flow(u, omega)?;
        out[(0, 0)] = x[2] - 1.0;
        out[(1, 0)] = x[3];
        out[(0, 1)] = x[4];
        out[(1, 1)] = x[5] - 1.0;
        out[(0, 2)] = x[6];
        out[(1, 2)] = x[7];
        Ok(())
    }

    fn stability(&self, u: &DVector<f64>, omega: f64) -> Option<Stability> {
        if !self.with_stability {
            return None;
        }
        let m = self.monodromy(u, omega).ok()?;
        Some(Stability::multipliers(eigenvalues_2x2(&m).to_vec()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::continuation::finite_difference_jacobian;

    #[test]
    fn jacobian_matches_finite_differences() {
        let p = DuffingParams {
            gamma: 0.05,
            alpha1: 0.1,
            alpha2: 0.5,
            delta: 0.01,
            forcing: 0.2,
        };
        let sh = Shooting::rk4(p, 400).unwrap();
        let u = DVector::from_vec(vec![0.3, -0.2]);
        let mut a = DMatrix::zeros(2, 3);
        let mut b = DMatrix::zeros(2, 3);
        sh.jacobian(&u, 0.9, &mut a).unwrap();
        finite_difference_jacobian(&sh, &u, 0.9, &mut b).unwrap();
        assert!(
            (&a - &b).amax() < 1e-7 * a.amax().max(1.0),
            "{}",
            (a - b).amax()
        );
    }
}
