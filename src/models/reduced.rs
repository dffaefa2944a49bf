//! Eq 15: `a11 r'' + a12 r' + a13 r + a14 r² + a15 r³ + a16 = f cos(Ω̄ t̄)`, the reduced
//! one-degree-of-freedom yaw-rate model in the ship's own (prime-system) time `t̄`.

use super::Forced;
use crate::integrate::{OdeSystem, State};
use serde::Serialize;

/// Coefficients of the reduced model (Eq 15, Eq 34) and of the rescaled Eq 16: plain data,
/// computed by the ship's parameter chain ([`crate::ship::Chain`], which also has the methods
/// that go with them).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Reduced {
    /// a11 = 1 − (K/(T1 T2)) σd kd T3.
    pub a11: f64,
    /// a12 = (1/T1 + 1/T2) − (K/(T1 T2)) (σd kd + σp kp T3).
    pub a12: f64,
    /// a13 = (K/(T1 T2)) (a − σp kp).
    pub a13: f64,
    /// a14 = b K/(T1 T2).
    pub a14: f64,
    /// a15 = c K/(T1 T2).
    pub a15: f64,
    /// a16 = d K/(T1 T2).
    pub a16: f64,
    /// b11 = a13 − a14²/(3 a15) (Eq 16).
    pub b11: f64,
    /// b12 = (a16 − a13 a14/(3 a15) + 2 a14³/(27 a15²)) a15^(1/3) (Eq 16).
    pub b12: f64,
    /// b13 / f = a15^(1/3) (Eq 16: b13 = f a15^(1/3)).
    pub b13_per_f: f64,
}

/// Eq 15 with state `x = [r, r']` (prime system), forced by `f cos(Ω̄ t̄)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReducedYaw {
    /// The coefficients a11..a16 (Eq 34).
    pub a: [f64; 6],
    /// Wave-moment amplitude f.
    pub f: f64,
    /// Forcing frequency Ω̄ in the prime system's time.
    pub omega_bar: f64,
}

impl ReducedYaw {
    /// Builds Eq 15 from the reduced coefficients of the parameter chain.
    pub fn new(r: &Reduced, f: f64, omega_bar: f64) -> Self {
        Self {
            a: [r.a11, r.a12, r.a13, r.a14, r.a15, r.a16],
            f,
            omega_bar,
        }
    }
}

impl Forced for ReducedYaw {
    fn forcing_omega(&self) -> f64 {
        self.omega_bar
    }
    #[inline(always)]
    fn rhs_with_cos(&self, x: &State<2>, c: f64) -> State<2> {
        let [a11, a12, a13, a14, a15, a16] = self.a;
        let r = x[0];
        let rd = x[1];
        let rest = a12 * rd + r * (a13 + r * (a14 + a15 * r)) + a16;
        State::<2>::new(rd, (self.f * c - rest) / a11)
    }
}

impl OdeSystem<2> for ReducedYaw {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &State<2>) -> State<2> {
        self.rhs_with_cos(x, (self.omega_bar * t).cos())
    }
    #[inline(always)]
    fn time_term(&self, t: f64) -> f64 {
        (self.omega_bar * t).cos()
    }
    #[inline(always)]
    fn rhs_with_time_term(&self, _t: f64, c: f64, x: &State<2>) -> State<2> {
        self.rhs_with_cos(x, c)
    }
}

impl crate::lyapunov::Linearised<2> for ReducedYaw {
    /// `∂f/∂[r, r']`: `[[0, 1], [−(a13 + 2 a14 r + 3 a15 r²)/a11, −a12/a11]]`.
    #[inline(always)]
    fn jacobian(&self, _t: f64, x: &State<2>) -> nalgebra::Matrix2<f64> {
        let [a11, a12, a13, a14, a15, _] = self.a;
        let r = x[0];
        nalgebra::Matrix2::new(
            0.0,
            1.0,
            -(a13 + r * (2.0 * a14 + 3.0 * a15 * r)) / a11,
            -a12 / a11,
        )
    }
    fn constant_divergence(&self) -> Option<f64> {
        Some(-self.a[1] / self.a[0])
    }
}
