//! A sweep from a validated run config: the method and the kernel are matched once here, the
//! sweep itself is generic.

use crate::config::{IntegratorSpec, RunSpec, SweepSpec};
use crate::integrate::{Dop853, Dopri5, IntegrationError, Method, Rk4};
use crate::lyapunov::LyapunovOptions;
use crate::models::{Duffing, Forced};
use crate::sweep::ModelError;
use crate::sweep::{
    BatchSolver, Dp5Kernel, Grid, Part, ReferenceRk4, Rk4Kernel, StepperSolver, SweepOptions,
    SweepPoint, SweepResult, WithLyapunov, run_part, run_part_from,
};

/// A sweep's result and how it was computed.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigRun {
    /// The points.
    pub result: SweepResult,
    /// The kernel that ran: a [`crate::sweep::simd::Kernel::name`] (`"avx512x8"`, ...) or
    /// `"reference"`.
    pub kernel: &'static str,
}

/// Runs the sweep `sweep` of the run config `spec` (Eq 17; ship-derived models through their
/// parameter chain), with `[integrator]`'s method: RK4 through [`ReferenceRk4`], Dormand–Prince
/// through [`StepperSolver`] with the adaptive options of `[integrator]` (a missing `h_max` is a
/// tenth of each point's forcing period). `on_point` sees every point as it finishes.
///
/// Independent sweeps with rk4 or dopri5 run on the lane-batched SIMD kernels
/// ([`crate::sweep::kernel`]) unless `[sweep] kernel = "reference"`; see [`run_config_info`] for which
/// kernel ran.
pub fn run_config<CB>(
    spec: &RunSpec,
    sweep: &SweepSpec,
    on_point: &CB,
) -> Result<SweepResult, IntegrationError>
where
    CB: Fn(&SweepPoint) + Sync,
{
    run_config_info(spec, sweep, on_point).map(|r| r.result)
}

/// [`run_config`], also naming the kernel that ran.
pub fn run_config_info<CB>(
    spec: &RunSpec,
    sweep: &SweepSpec,
    on_point: &CB,
) -> Result<ConfigRun, IntegrationError>
where
    CB: Fn(&SweepPoint) + Sync,
{
    run_config_part(spec, sweep, Part::all(sweep.grid.len()), on_point)
}

/// Which batch solver a sweep runs on.
#[derive(Debug, Clone, Copy)]
enum Choice {
    Rk4Simd(crate::sweep::simd::Kernel),
    Rk4Reference,
    Dp5Simd(crate::sweep::simd::Kernel),
    Dp5Reference,
    Dop853,
}

fn choice(spec: &RunSpec, sweep: &SweepSpec) -> Choice {
    let ig = spec.integrator;
    let simd = sweep.kernel.kernel_for(sweep.mode, ig.method);
    // The RK4 kernel has no step limit: a sweep that would hit it takes the reference path,
    // which reports MaxStepsExceeded per point.
    let rk4_steps = (sweep.point.transient_periods as u64 + sweep.point.record_periods as u64)
        .saturating_mul(ig.steps_per_period);
    match (ig.method, simd) {
        (Method::Rk4, Some(k)) if rk4_steps <= ig.drive.max_steps => Choice::Rk4Simd(k),
        (Method::Rk4, _) => Choice::Rk4Reference,
        (Method::Dopri5, Some(k)) => Choice::Dp5Simd(k),
        (Method::Dopri5, None) => Choice::Dp5Reference,
        (Method::Dop853, _) => Choice::Dop853,
    }
}

/// The kernel a sweep of `spec` will run on, known before it runs (the name
/// [`ConfigRun::kernel`] reports): a resumed run or a shard must use the same one.
pub fn kernel_name(spec: &RunSpec, sweep: &SweepSpec) -> &'static str {
    match choice(spec, sweep) {
        Choice::Rk4Simd(k) | Choice::Dp5Simd(k) => k.name(),
        Choice::Rk4Reference | Choice::Dp5Reference | Choice::Dop853 => "reference",
    }
}

/// [`run_config_info`] over a part of the grid (a shard, and the points an interrupted run
/// already has): see [`crate::sweep::run_part`]. `on_point` sees the new points only; the
/// result holds the part's points, done and new.
pub fn run_config_part<CB>(
    spec: &RunSpec,
    sweep: &SweepSpec,
    part: Part,
    on_point: &CB,
) -> Result<ConfigRun, IntegrationError>
where
    CB: Fn(&SweepPoint) + Sync,
{
    let family = sweep.family(spec);
    let make = |v: f64| family.model(v).map_err(ModelError::from);
    run_made(spec, sweep, part, &make, on_point)
}

/// [`run_config_part`] with the models of `make` instead of the sweep's family (`sweep`
/// gives the grid, mode, point options and kernel): the engine of `yawdyn map`, whose grid is
/// its cells' indices.
pub(crate) fn run_made<MK, CB>(
    spec: &RunSpec,
    sweep: &SweepSpec,
    part: Part,
    make: &MK,
    on_point: &CB,
) -> Result<ConfigRun, IntegrationError>
where
    MK: Fn(f64) -> Result<Duffing, ModelError> + Sync,
    CB: Fn(&SweepPoint) + Sync,
{
    run_made_from(spec, sweep, part, make, None, on_point)
}

/// The initial state of an independent sweep's point at grid value `v`.
pub(crate) type StartOf<'a> = &'a (dyn Fn(f64) -> crate::integrate::State<2> + Sync);

/// [`run_made`] with, when `x0` is given, the point at grid value `v` started from `x0(v)`
/// instead of `[initial]` (independent sweeps; [`crate::sweep::run_part_from`]): the engine of
/// `yawdyn basins`, whose grid numbers its initial states, so one kernel call fills its lanes
/// with different states.
pub(crate) fn run_made_from<MK, CB>(
    spec: &RunSpec,
    sweep: &SweepSpec,
    part: Part,
    make: &MK,
    x0: Option<StartOf<'_>>,
    on_point: &CB,
) -> Result<ConfigRun, IntegrationError>
where
    MK: Fn(f64) -> Result<Duffing, ModelError> + Sync,
    CB: Fn(&SweepPoint) + Sync,
{
    let mut opts = SweepOptions {
        mode: sweep.mode,
        x0: crate::integrate::State::<2>::new(spec.initial[0], spec.initial[1]),
        point: sweep.point,
    };
    opts.point.drive = spec.integrator.drive;
    let ig = spec.integrator;
    let go = Go {
        grid: &sweep.grid,
        part,
        make,
        opts: &opts,
        on_point,
        x0,
        ig,
        lyapunov: spec.lyapunov,
    };
    Ok(match choice(spec, sweep) {
        Choice::Rk4Simd(k) => {
            let solver = Rk4Kernel::new(k, ig.steps_per_period)?;
            match spec.lyapunov {
                // The tangent dynamics in the lanes (one QR per period).
                Some(l) if l.qr_per_period == 1 => go.plain(solver.with_lyapunov(l)?),
                _ => go.run(solver),
            }
        }
        Choice::Rk4Reference => go.run(ReferenceRk4::new(ig.steps_per_period as usize)?),
        Choice::Dp5Simd(k) => {
            let solver = Dp5Kernel::new(k, ig.adaptive)?;
            match spec.lyapunov {
                // The tangent dynamics in the lanes (one QR per period).
                Some(l) if l.qr_per_period == 1 => go.plain(solver.with_lyapunov(l)?),
                _ => go.run(solver),
            }
        }
        Choice::Dp5Reference => go.run(StepperSolver::new("dopri5", move |m: &Duffing| {
            Dopri5::new(ig.adaptive_for_period(m.forcing_period()))
        })),
        Choice::Dop853 => go.run(StepperSolver::new("dop853", move |m: &Duffing| {
            Dop853::new(ig.adaptive_for_period(m.forcing_period()))
        })),
    })
}

/// Everything of a sweep but its batch solver.
struct Go<'a, MK, CB> {
    grid: &'a Grid,
    part: Part,
    make: &'a MK,
    opts: &'a SweepOptions,
    on_point: &'a CB,
    x0: Option<StartOf<'a>>,
    ig: IntegratorSpec,
    lyapunov: Option<LyapunovOptions>,
}

impl<MK, CB> Go<'_, MK, CB>
where
    MK: Fn(f64) -> Result<Duffing, ModelError> + Sync,
    CB: Fn(&SweepPoint) + Sync,
{
    /// Runs the sweep on `solver`, with the Lyapunov observer ([`WithLyapunov`], the
    /// variational equations integrated by the sweep's method) when `[lyapunov]` asks for it.
    fn run<B: BatchSolver<Duffing>>(&self, solver: B) -> ConfigRun {
        let kernel = solver.kernel();
        let result = match self.lyapunov {
            None => self.with(solver),
            Some(l) => {
                let ig = self.ig;
                match ig.method {
                    Method::Rk4 => {
                        let steps = ig.steps_per_period as f64;
                        self.with(WithLyapunov::new(
                            solver,
                            move |m: &Duffing| Rk4::<6>::new(m.forcing_period() / steps),
                            l,
                        ))
                    }
                    Method::Dopri5 => self.with(WithLyapunov::new(
                        solver,
                        move |m: &Duffing| {
                            // The step size of the state alone: the plain run's steps.
                            Dopri5::<6>::new(ig.adaptive_for_period(m.forcing_period()))
                                .map(|s| s.controlling(2))
                        },
                        l,
                    )),
                    Method::Dop853 => self.with(WithLyapunov::new(
                        solver,
                        move |m: &Duffing| {
                            Dop853::<6>::new(ig.adaptive_for_period(m.forcing_period()))
                                .map(|s| s.controlling(2))
                        },
                        l,
                    )),
                }
            }
        };
        ConfigRun { result, kernel }
    }

    fn with<B: BatchSolver<Duffing>>(&self, solver: B) -> SweepResult {
        match self.x0 {
            None => run_part(
                self.grid,
                self.part.clone(),
                self.make,
                &solver,
                self.opts,
                self.on_point,
            ),
            Some(x0) => run_part_from(
                self.grid,
                self.part.clone(),
                self.make,
                x0,
                &solver,
                self.opts,
                self.on_point,
            ),
        }
    }

    /// Runs the sweep on `solver` as it is (it computes what `[lyapunov]` asks for itself).
    fn plain<B: BatchSolver<Duffing>>(&self, solver: B) -> ConfigRun {
        ConfigRun {
            kernel: solver.kernel(),
            result: self.with(solver),
        }
    }
}
