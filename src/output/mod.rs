//! Writing results: CSV tables, PNG figures and the `run.toml` record of each run.
//!
//! The core never imports plotters; figures are drawn here from the same result values the
//! CSV writers read.

pub mod font;
pub mod plot;
