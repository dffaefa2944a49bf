//! Eq 17: `y'' + γ y' + α1 y + α2 y³ + Δ = F cos(Ω t)`.

use super::Forced;
use crate::integrate::{OdeSystem, State};

/// The five nondimensional parameters of Eq 17 (without the forcing frequency).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct DuffingParams {
    /// Damping γ.
    pub gamma: f64,
    /// Linear stiffness α1.
    pub alpha1: f64,
    /// Cubic stiffness α2.
    pub alpha2: f64,
    /// Constant offset Δ (from the asymmetry of H(r)).
    pub delta: f64,
    /// Forcing amplitude F.
    pub forcing: f64,
}

/// Eq 17 with state `x = [y, y']`, forced at frequency `omega` (Ω).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Duffing {
    /// The coefficients.
    pub p: DuffingParams,
    /// Forcing frequency Ω (nondimensional).
    pub omega: f64,
}

impl Duffing {
    /// Eq 17 at forcing frequency `omega`.
    pub fn new(p: DuffingParams, omega: f64) -> Self {
        Self { p, omega }
    }

    /// The restoring and damping force `γ y' + α1 y + α2 y³ + Δ` (everything left of `=`
    /// except `y''`).
    #[inline(always)]
    pub fn internal(&self, y: f64, v: f64) -> f64 {
        let p = &self.p;
        p.gamma * v + y * (p.alpha1 + p.alpha2 * y * y) + p.delta
    }

    /// The Jacobian of the right-hand side with respect to `[y, y']`.
    #[inline]
    pub fn jacobian(&self, x: &State<2>) -> nalgebra::Matrix2<f64> {
        let y = x[0];
        nalgebra::Matrix2::new(
            0.0,
            1.0,
            -(self.p.alpha1 + 3.0 * self.p.alpha2 * y * y),
            -self.p.gamma,
        )
    }
}

impl Forced for Duffing {
    fn forcing_omega(&self) -> f64 {
        self.omega
    }
    #[inline(always)]
    fn rhs_with_cos(&self, x: &State<2>, c: f64) -> State<2> {
        State::<2>::new(x[1], self.p.forcing * c - self.internal(x[0], x[1]))
    }
}

impl OdeSystem<2> for Duffing {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &State<2>) -> State<2> {
        self.rhs_with_cos(x, (self.omega * t).cos())
    }
    #[inline(always)]
    fn time_term(&self, t: f64) -> f64 {
        (self.omega * t).cos()
    }
    #[inline(always)]
    fn rhs_with_time_term(&self, _t: f64, c: f64, x: &State<2>) -> State<2> {
        self.rhs_with_cos(x, c)
    }
}

impl crate::lyapunov::Linearised<2> for Duffing {
    #[inline(always)]
    fn jacobian(&self, _t: f64, x: &State<2>) -> nalgebra::Matrix2<f64> {
        Duffing::jacobian(self, x)
    }
    fn constant_divergence(&self) -> Option<f64> {
        Some(-self.p.gamma)
    }
}
