//! Parameter sweeps of forced 2-D models: bifurcation diagrams, frequency responses with
//! hysteresis (the paper's Figs 5(a), 6 and 11).
//!
//! - [`Grid`]: the parameter values, by index or listed; [`SweepParameter`]: which one.
//! - [`point`]: one point, a pure function of (model, initial state, options) — Poincaré points
//!   at `t_n = 2πn/Ω`, amplitude from located extrema, mean, period, work counters. Solvers:
//!   [`ForcedRk4`] (RK4 aligned to the forcing period with the forcing tabulated: the fast path)
//!   and [`StepperSolver`] (any [`crate::integrate::Stepper`], e.g. Dormand–Prince).
//! - [`kernel`]: independent sweeps of Eq 17 on the lane-batched SIMD kernels of
//!   [`crate::simd`] (what `yawdyn sweep` uses by default for rk4 and dopri5).
//! - [`run()`]: independent points in parallel, or forward / backward / both continuation
//!   passes; results in grid order whatever the thread count.
//! - The tables are written by [`crate::output::sweep`], the figures drawn by
//!   `crate::figures::sweep` (feature `plot`).
//!
//! ```
//! use yawdyn::models::DuffingParams;
//! use yawdyn::sweep::{ForcedRk4, Grid, Mode, SweepOptions, SweepParameter, run};
//!
//! let p = DuffingParams { gamma: 0.05, alpha1: 0.1, alpha2: 0.5, delta: 0.01, forcing: 0.5 };
//! let make = SweepParameter::Omega.duffing_factory(p, 1.0).unwrap();
//! let grid = Grid::range(1.6, 2.0, 3).unwrap();
//! let mut opts = SweepOptions { mode: Mode::Independent, ..SweepOptions::default() };
//! opts.point.transient_periods = 100;
//! opts.point.record_periods = 40;
//! let result = run(&grid, &make, &ForcedRk4::new(100).unwrap(), &opts, &|_| {});
//! assert_eq!(result.points.len(), 3);
//! assert_eq!(result.failures(), 0);
//! ```

mod family;
mod grid;
pub mod kernel;
mod param;
pub mod point;
mod run;

pub use family::{Family, FamilyError, ShipBase};
pub use grid::{Grid, GridError};
pub use kernel::KernelChoice;
pub use param::{NotAnEq17Parameter, SweepParameter, UnknownParameter};
pub use point::{
    ForcedRk4, PointError, PointOptions, PointOptionsError, PointResult, PointSolver, Response,
    StepperSolver, rk4_aligned,
};
pub use run::{Direction, Mode, SweepOptions, SweepPoint, SweepResult, run};
