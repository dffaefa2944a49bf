//! A sweep from a validated run config: the method is matched once here, the sweep itself is
//! generic.

use super::point::{ForcedRk4, StepperSolver};
use super::run::{SweepPoint, SweepResult, run};
use crate::config::Spec;
use crate::config::raw::Method;
use crate::config::sweep::SweepSpec;
use crate::integrate::{Dop853, Dopri5, IntegrationError};
use crate::models::{Duffing, Forced};

/// Runs the sweep `sweep` of the config `spec` (Eq 17; ship-derived models through their
/// parameter chain), with `[integrator]`'s method: RK4 through [`ForcedRk4`], Dormand–Prince
/// through [`StepperSolver`] with the adaptive options of `[integrator]` (a missing `h_max` is a
/// tenth of each point's forcing period). `on_point` sees every point as it finishes.
pub fn run_config<CB>(
    spec: &Spec,
    sweep: &SweepSpec,
    on_point: &CB,
) -> Result<SweepResult, IntegrationError>
where
    CB: Fn(&SweepPoint) + Sync,
{
    let factory = sweep.factory(spec);
    let make = |v: f64| factory.model(v);
    let mut opts = super::SweepOptions {
        mode: sweep.mode,
        x0: crate::integrate::State::<2>::new(spec.initial[0], spec.initial[1]),
        point: sweep.point,
    };
    opts.point.drive = spec.integrator.drive;
    let ig = spec.integrator;
    Ok(match ig.method {
        Method::Rk4 => {
            let solver = ForcedRk4::new(ig.steps_per_period as usize)?;
            run(&sweep.grid, &make, &solver, &opts, on_point)
        }
        Method::Dopri5 => {
            let solver = StepperSolver::new("dopri5", move |m: &Duffing| {
                Dopri5::new(ig.adaptive_for_period(m.forcing_period()))
            });
            run(&sweep.grid, &make, &solver, &opts, on_point)
        }
        Method::Dop853 => {
            let solver = StepperSolver::new("dop853", move |m: &Duffing| {
                Dop853::new(ig.adaptive_for_period(m.forcing_period()))
            });
            run(&sweep.grid, &make, &solver, &opts, on_point)
        }
    })
}
