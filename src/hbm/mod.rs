//! Periodic responses of Eq 17 and their frequency-response curves (paper Sec 3, Figs 3-4).
//!
//! Three methods, each a [`crate::continuation::Problem`] traced in Ω by the one continuation
//! engine:
//! - [`SingleHarmonic`]: the paper's one-harmonic balance, Eqs 18-25 (ERRATA 12-14), with the
//!   eigenvalues of the slow flow of `(A_c, A_s)` as stability; the corrected closed form Eq 26
//!   is [`SingleHarmonic::omega_squared`] (a test oracle, not the method).
//! - [`MultiHarmonic`]: harmonic balance with a 0th harmonic and H harmonics, AFT via FFT, exact
//!   Jacobian, Floquet multipliers from the variational equations ([`floquet`]).
//! - [`Shooting`]: `x(2π/Ω) − x(0) = 0`, exact up to the integrator; the reference for folds and
//!   period doublings.
//!
//! [`frequency_response`] runs one method over an Ω range and returns a plain-data
//! [`Response`]; [`crate::output::branch`] writes `branch.csv` / `special_points.csv`, and
//! `crate::figures::hbm` (feature `plot`) draws `frequency_response` and `stability`.

pub mod floquet;
pub mod fourier;
mod multi;
mod response;
mod shooting;
mod single;

pub use fourier::Harmonics;
pub use multi::MultiHarmonic;
pub use response::{
    BranchInfo, HbmOptions, LOCATE_OMEGA_TOL, MAX_ADAPTIVE_HARMONICS, Method, Peak,
    PeriodIntegrator, Response, ResponsePoint, ResponseSpecial, frequency_response,
    series_time_residual, validate,
};
pub use shooting::Shooting;
pub use single::{SingleHarmonic, eigenvalues_2x2};

use crate::continuation::ContinuationError;

/// Why a frequency response could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum HbmError {
    /// A model parameter is out of range (e.g. negative damping).
    #[error("invalid parameter: {0}")]
    InvalidParameter(String),
    /// A method option is out of range (e.g. H = 0, an empty Ω range).
    #[error("invalid option: {0}")]
    InvalidOption(String),
    /// The continuation could not start (no solution at the start of the range, ...).
    #[error(transparent)]
    Continuation(#[from] ContinuationError),
}
