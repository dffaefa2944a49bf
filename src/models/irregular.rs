//! The yaw models under irregular seas: the regular forcing `F cos(Ω t)` replaced by a realised
//! wave moment `F(t) = Σ F_i cos(ω_i t + φ_i)` ([`crate::waves::WaveForcing`]).
//!
//! - [`IrregularDuffing`]: Eq 17, `y'' + γ y' + α1 y + α2 y³ + Δ = F(t)`;
//! - [`IrregularReducedYaw`]: Eq 15, `a11 r'' + a12 r' + a13 r + a14 r² + a15 r³ + a16 = f(t)`.
//!
//! Each right-hand side evaluates the forcing sum: `N` cosines, O(N) per evaluation (four per
//! RK4 step, six per accepted Dormand–Prince step), no allocation; the components are flat
//! vectors owned by the model. With the one-component forcing of
//! [`crate::waves::Realisation::regular`] both are bit-identical to their regular models
//! (tested).

use super::{Duffing, DuffingParams, Forced, ReducedYaw};
use crate::integrate::{OdeSystem, State};
use crate::waves::WaveForcing;

/// Eq 17 with state `x = [y, y']` forced by an irregular wave moment (model units: use
/// [`crate::waves::Realisation::forcing`] with F/f and the time unit `(L/U)/sqrt(b11)`).
#[derive(Debug, Clone, PartialEq)]
pub struct IrregularDuffing {
    /// The coefficients γ, α1, α2, Δ (as a [`Duffing`] whose own forcing is zero).
    base: Duffing,
    /// The wave moment, in the model's units.
    pub wave: WaveForcing,
}

impl IrregularDuffing {
    /// Eq 17's coefficients `p` (its `forcing` field is not used: the wave replaces `F cos Ωt`)
    /// under the wave moment `wave`.
    pub fn new(p: DuffingParams, wave: WaveForcing) -> Self {
        let coefficients = DuffingParams { forcing: 0.0, ..p };
        Self {
            base: Duffing::new(coefficients, 0.0),
            wave,
        }
    }

    /// The coefficients (with `forcing = 0`).
    pub fn params(&self) -> &DuffingParams {
        &self.base.p
    }

    /// The forcing `F(t)`.
    #[inline]
    pub fn forcing(&self, t: f64) -> f64 {
        self.wave.value(t)
    }

    /// The Jacobian of the right-hand side with respect to `[y, y']` (the forcing does not
    /// depend on the state, so it is Eq 17's).
    #[inline]
    pub fn jacobian(&self, x: &State<2>) -> nalgebra::Matrix2<f64> {
        self.base.jacobian(x)
    }
}

impl OdeSystem<2> for IrregularDuffing {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &State<2>) -> State<2> {
        self.rhs_with_time_term(t, self.wave.value(t), x)
    }
    #[inline(always)]
    fn time_term(&self, t: f64) -> f64 {
        self.wave.value(t)
    }
    #[inline(always)]
    fn rhs_with_time_term(&self, _t: f64, f: f64, x: &State<2>) -> State<2> {
        State::<2>::new(x[1], f - self.base.internal(x[0], x[1]))
    }
}

/// Eq 15 with state `x = [r, r']` (prime system) forced by an irregular wave moment `f(t)`
/// (use [`crate::waves::Realisation::forcing`] with factor 1 — Eq 15's right side is the wave
/// amplitude itself — and the time unit `L/U`).
#[derive(Debug, Clone, PartialEq)]
pub struct IrregularReducedYaw {
    /// The coefficients a11..a16, as a [`ReducedYaw`] with unit amplitude.
    base: ReducedYaw,
    /// The wave moment, in the prime system's time.
    pub wave: WaveForcing,
}

impl IrregularReducedYaw {
    /// The coefficients of `model` (its `f` and `omega_bar` are not used) under `wave`.
    pub fn new(model: &ReducedYaw, wave: WaveForcing) -> Self {
        Self {
            base: ReducedYaw {
                a: model.a,
                f: 1.0,
                omega_bar: 0.0,
            },
            wave,
        }
    }

    /// The coefficients a11..a16.
    pub fn coefficients(&self) -> [f64; 6] {
        self.base.a
    }

    /// The forcing `f(t)`.
    #[inline]
    pub fn forcing(&self, t: f64) -> f64 {
        self.wave.value(t)
    }
}

impl OdeSystem<2> for IrregularReducedYaw {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &State<2>) -> State<2> {
        // `f = 1`, so the base computes `(1 · f(t) − rest) / a11` = `(f(t) − rest) / a11`.
        self.base.rhs_with_cos(x, self.wave.value(t))
    }
    #[inline(always)]
    fn time_term(&self, t: f64) -> f64 {
        self.wave.value(t)
    }
    #[inline(always)]
    fn rhs_with_time_term(&self, _t: f64, f: f64, x: &State<2>) -> State<2> {
        self.base.rhs_with_cos(x, f)
    }
}

impl crate::lyapunov::Linearised<2> for IrregularDuffing {
    #[inline(always)]
    fn jacobian(&self, _t: f64, x: &State<2>) -> nalgebra::Matrix2<f64> {
        self.base.jacobian(x)
    }
    fn constant_divergence(&self) -> Option<f64> {
        Some(-self.base.p.gamma)
    }
}

impl crate::lyapunov::Linearised<2> for IrregularReducedYaw {
    #[inline(always)]
    fn jacobian(&self, t: f64, x: &State<2>) -> nalgebra::Matrix2<f64> {
        crate::lyapunov::Linearised::jacobian(&self.base, t, x)
    }
    fn constant_divergence(&self) -> Option<f64> {
        crate::lyapunov::Linearised::constant_divergence(&self.base)
    }
}
