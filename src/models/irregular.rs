//! Eq 17 under irregular seas: `y'' + γ y' + α1 y + α2 y³ + Δ = F(t)`, with the regular
//! forcing `F cos(Ω t)` replaced by a realised wave moment `F(t) = Σ F_i cos(ω_i t + φ_i)`
//! ([`crate::waves::WaveForcing`]).

use super::{Duffing, DuffingParams};
use crate::integrate::{OdeSystem, State};
use crate::waves::WaveForcing;

/// Eq 17 with state `x = [y, y']` forced by an irregular wave moment.
///
/// Each right-hand side evaluates the forcing sum: `N` cosines, O(N) per evaluation (four per
/// RK4 step, six per accepted Dormand–Prince step), no allocation; the components are flat
/// vectors owned by the model. With the one-component forcing of
/// [`crate::waves::Realisation::regular`] the right-hand side is bit-identical to
/// [`Duffing`]'s with `F = (F/f) f` (tested).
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
        State::<2>::new(x[1], self.wave.value(t) - self.base.internal(x[0], x[1]))
    }
}
