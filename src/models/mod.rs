//! The equations of motion, each citing its equation in Kambali & Nataraj (2022).
//!
//! - [`Duffing`]: the nondimensional Duffing-like yaw oscillator, Eq 17;
//! - [`ReducedYaw`]: the dimensional reduced yaw-rate model in `r`, Eq 15;
//! - [`IrregularDuffing`], [`IrregularReducedYaw`]: Eq 17 and Eq 15 forced by an irregular sea
//!   ([`crate::waves`]);
//! - [`NomotoPd`]: the linear Nomoto model under the PD autopilot, Eq 10 (in `r`, ERRATA 4),
//!   with the same wave moment, for comparison.
//!
//! All are two-dimensional (`x = [y, y']` or `[r, r']`) and forced by `f cos(Ω t)`, except
//! the irregular models, forced by a sum of such waves.

mod duffing;
mod irregular;
mod nomoto_pd;
mod reduced;
pub mod reference;
#[cfg(test)]
mod time_term_tests;

pub use duffing::{Duffing, DuffingParams};
pub use irregular::{IrregularDuffing, IrregularReducedYaw};
pub use nomoto_pd::NomotoPd;
pub use reduced::{Reduced, ReducedYaw};

/// A model forced by `amplitude · cos(omega · t)`; exposes what a sweep or a stroboscope needs.
pub trait Forced {
    /// Forcing frequency in the model's own time unit.
    fn forcing_omega(&self) -> f64;
    /// Forcing period `2π / Ω`.
    fn forcing_period(&self) -> f64 {
        std::f64::consts::TAU / self.forcing_omega()
    }
    /// The right-hand side with the forcing value `c = cos(Ω t)` supplied by the caller, so that a
    /// fixed-step method can tabulate it (the stage phases repeat every period).
    fn rhs_with_cos(&self, x: &crate::integrate::State<2>, c: f64) -> crate::integrate::State<2>;
}
