//! Eq 10 (in the yaw rate, ERRATA 4): the linear Nomoto model under the PD autopilot,
//! `a11 r'' + a12 r' + (1 + kp K)/(T1 T2) r = f cos(Ω̄ t̄)` (for the paper's sign convention;
//! in general the stiffness is `K (1/K − σp kp)/(T1 T2)`, the linear limit of Eq 15).

use super::Forced;
use crate::integrate::{OdeSystem, State};

/// The linear model with state `[r, r']`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NomotoPd {
    /// Coefficient of r''.
    pub a11: f64,
    /// Coefficient of r'.
    pub a12: f64,
    /// Coefficient of r.
    pub a13: f64,
    /// Wave-moment amplitude f.
    pub f: f64,
    /// Forcing frequency Ω̄ in the prime system's time.
    pub omega_bar: f64,
}

impl Forced for NomotoPd {
    fn forcing_omega(&self) -> f64 {
        self.omega_bar
    }
    #[inline(always)]
    fn rhs_with_cos(&self, x: &State<2>, c: f64) -> State<2> {
        State::<2>::new(
            x[1],
            (self.f * c - self.a12 * x[1] - self.a13 * x[0]) / self.a11,
        )
    }
}

impl OdeSystem<2> for NomotoPd {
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

impl crate::lyapunov::Linearised<2> for NomotoPd {
    /// The constant `[[0, 1], [−a13/a11, −a12/a11]]`.
    #[inline(always)]
    fn jacobian(&self, _t: f64, _x: &State<2>) -> nalgebra::Matrix2<f64> {
        nalgebra::Matrix2::new(0.0, 1.0, -self.a13 / self.a11, -self.a12 / self.a11)
    }
    fn constant_divergence(&self) -> Option<f64> {
        Some(-self.a12 / self.a11)
    }
}
