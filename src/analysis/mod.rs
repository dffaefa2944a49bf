//! Analysis of computed trajectories: power spectra, period detection, and the distinct
//! attractors reached from several initial states ([`attractors`]).
//!
//! Everything here works on plain sampled data (`&[f64]`), never on an integrator, so it reads
//! the same values the CSV writers read.

pub mod attractors;
pub mod period;
pub mod spectrum;
