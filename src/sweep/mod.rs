//! Parameter sweeps of forced 2-D models: bifurcation diagrams, frequency responses with
//! hysteresis (the paper's Figs 5(a), 6 and 11).
//!
//! - [`Grid`]: the parameter values, by index or listed; [`SweepParameter`]: which one.
//! - [`run()`]: the one ensemble driver — the grid's points from an initial state, in fixed
//!   chunks handed to a [`BatchSolver`], or carried along the grid one point at a time in
//!   forward / backward / both continuation passes; points streamed to a sink in grid order,
//!   failures as rows; results independent of the thread count.
//! - [`point`]: one point, a pure function of (model, initial state, options), and the
//!   reference batch solvers: [`ReferenceRk4`] (RK4 aligned to the forcing period with the
//!   forcing tabulated) and [`StepperSolver`] (any [`crate::integrate::Stepper`], e.g.
//!   Dormand–Prince, DOP853).
//! - [`simd`]: the lane-batched SIMD kernels (RK4 and Dormand–Prince on every ISA), which fill
//!   the observers of [`observe`] lane by lane; they sit below the driver and import only
//!   [`point`] and [`observe`] of this module.
//! - [`kernel`]: the SIMD kernels as batch solvers
//!   ([`Rk4Kernel`], [`Dp5Kernel`]; what `yawdyn sweep` uses by default for rk4 and dopri5) and
//!   the `[sweep] kernel` choice.
//! - [`observe`]: the per-point observers (Poincaré samples, extrema and mean of `y`, peak of
//!   `|y'|`, period) that every batch solver runs, and the one place a [`Response`] is built.
//! - [`WithLyapunov`]: any batch solver with the Lyapunov exponents of each point added (the
//!   variational equations of [`crate::lyapunov`]).
//! - [`Family`]: the models of a sweep (one parameter of Eq 17 or of the ship's chain varied).
//! - The tables are written by [`crate::output::sweep`], the figures drawn by
//!   `crate::figures::sweep` (feature `plot`).
//!
//! ```
//! use yawdyn::models::DuffingParams;
//! use yawdyn::sweep::{Grid, ReferenceRk4, Mode, SweepOptions, SweepParameter, run};
//!
//! let p = DuffingParams { gamma: 0.05, alpha1: 0.1, alpha2: 0.5, delta: 0.01, forcing: 0.5 };
//! let make = SweepParameter::Omega.duffing_factory(p, 1.0).unwrap();
//! let grid = Grid::range(1.6, 2.0, 3).unwrap();
//! let mut opts = SweepOptions { mode: Mode::Independent, ..SweepOptions::default() };
//! opts.point.transient_periods = 100;
//! opts.point.record_periods = 40;
//! let result = run(&grid, &make, &ReferenceRk4::new(100).unwrap(), &opts, &|_| {});
//! assert_eq!(result.points.len(), 3);
//! assert_eq!(result.failures(), 0);
//! ```

mod family;
pub mod kernel;
mod lyapunov;
pub mod observe;
mod param;
pub mod point;
mod run;
pub mod simd;

pub use crate::grid::{Grid, GridError};
pub use family::{Family, FamilyError, ShipBase};
pub use kernel::{Dp5Kernel, KernelChoice, Rk4Kernel};
pub use lyapunov::WithLyapunov;
pub use observe::{WindowSummary, locate_ydot_extremum};
pub use observe::{hermite5, hermite5_integral, locate_extremum};
pub use param::{NotAnEq17Parameter, SweepParameter, UnknownParameter};
pub use point::{
    ModelError, PointError, PointOptions, PointOptionsError, PointResult, ReferenceRk4, Response,
    StepperSolver, rk4_aligned,
};
pub use run::{
    BatchSolver, Direction, Mode, Part, SweepOptions, SweepPoint, SweepResult, run, run_part,
    run_part_from,
};
