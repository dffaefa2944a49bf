//! Ship data and the parameter chain of the paper:
//! Abkowitz coefficients (Table 1) → Nomoto constants T1, T2, T3, K (Eqs 27-33, Table 2) →
//! PD autopilot and maneuvering curve H(r) → reduced model a11..a16 (Eqs 14-15, 34) →
//! rescaled model b11, b12, b13 (Eq 16) → nondimensional γ, α1, α2, Δ, F (Eq 17).

mod chain;
mod coefficients;

pub use chain::{
    Autopilot, Chain, ChainError, ChainOptions, DuffingChain, ManeuveringCurve, Nomoto, PdLaw,
    Reduced, T3Convention,
};
pub use coefficients::{Coefficients, Ship};
