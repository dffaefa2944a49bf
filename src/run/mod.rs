//! The run layer: a validated [`crate::config::Spec`] → library calls. Besides the binary, this
//! is the only code that reads [`crate::config`]; the numerical and output modules below it take
//! plain values (models, grids, options) and know nothing of TOML.
//!
//! - [`simulate`]: one time integration of a run config;
//! - [`ensemble`]: the Monte Carlo ensemble of a `[monte_carlo]` table, one `simulate` run
//!   per member on the sweep's ensemble driver;
//! - [`basins`]: the basins of attraction of a `[basins]` table, state by state;
//! - [`map`]: the two-parameter map of a `[map]` table, block by block on the sweep's engine;
//! - [`sweep`]: the ensemble of a `[sweep]` table, on the SIMD kernels or the reference path;
//! - [`reproduce`]: the manifest of `yawdyn reproduce` and Table 3 (`params --sea-states`).

pub mod basins;
pub mod ensemble;
pub mod map;
pub mod reproduce;
pub mod simulate;
pub mod sweep;

pub use simulate::{SimulateError, Simulation, equation_name};
pub use sweep::{ConfigRun, kernel_name, run_config, run_config_info, run_config_part};
