//! # yawdyn
//!
//! Nonlinear yaw (steering) dynamics of ships and unmanned surface vehicles, after Kambali &
//! Nataraj, "Nonlinear Dynamics of Yaw Motion of Surface Vehicles" (2022), with the corrections
//! of `ERRATA.md`.
//!
//! The pipeline:
//! 1. [`ship`]: Abkowitz coefficients (Table 1) → Nomoto T1, T2, T3, K (Eqs 27-33) → PD
//!    autopilot and H(r) → reduced model (Eqs 14-16, 34) → Eq 17's γ, α1, α2, Δ, F.
//! 2. [`models`]: Eq 17, Eq 15 and the linear Eq 10 as [`integrate::OdeSystem`]s.
//! 3. [`integrate`]: RK4, Dormand–Prince 5(4) with dense output, DOP853; observers pick
//!    stroboscopic (Poincaré) points and samples.
//! 4. [`analysis`]: Poincaré sections, power spectra.
//! 5. [`sweep`]: the ensemble driver (grids of parameter points and initial states, batch
//!    solvers, observers), with its lane-batched SIMD kernels in [`sweep::simd`] (also reachable
//!    as [`simd`]); [`hbm`], [`continuation`]: frequency-response branches.
//! 6. [`config`]: TOML run configs, validated once into a [`config::Spec`] per command;
//!    [`run`]: the thin layer that turns a spec into library calls (the only library module
//!    that reads `config`); [`output`]: the CSV tables and `run.toml` of every command;
//!    `figures` (feature `plot`, on by default): PNG and SVG figures.
//! 7. [`reproduce`]: the paper's printed values and claims beside the computed ones, with
//!    computed verdicts (`yawdyn reproduce`).

// NaN-rejecting range checks are written `!(x > 0.0)` on purpose.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod abkowitz;
pub mod analysis;
pub mod config;
pub mod continuation;
#[cfg(feature = "plot")]
pub mod figures;
pub mod grid;
pub mod hbm;
pub mod integrate;
pub mod lyapunov;
pub mod models;
pub mod output;
pub mod reproduce;
pub mod run;
pub mod ship;
pub mod sweep;
pub use sweep::simd;
pub mod waves;
