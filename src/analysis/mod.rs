//! Analysis of computed trajectories: power spectra (and, from other modules, Poincaré sections
//! and period detection).
//!
//! Everything here works on plain sampled data (`&[f64]`), never on an integrator, so it reads
//! the same values the CSV writers read.

pub mod period;
pub mod spectrum;
