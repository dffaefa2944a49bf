//! The integration suite: one test binary (one link, one process) with a module per area.
//! Tests that run the `yawdyn` binary go through [`common::yawdyn`]; the library is used
//! directly everywhere else.

mod common;

mod abkowitz;
mod basins;
mod commands;
mod config_fuzz;
mod ensemble;
mod faults;
mod figures3;
mod hbm;
mod integrators;
mod lyapunov;
mod lyapunov_align;
mod map;
mod map_resume;
mod poincare_distinct;
mod reproduce;
mod run;
mod seas;
mod seas_abkowitz;
mod shell;
mod simd;
mod sweep;
mod sweep_kernel;
mod waves;
