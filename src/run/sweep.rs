//! A sweep from a validated run config: the method and the kernel are matched once here, the
//! sweep itself is generic.

use crate::config::{RunSpec, SweepSpec};
use crate::integrate::Method;
use crate::integrate::{Dop853, Dopri5, IntegrationError};
use crate::models::{Duffing, Forced};
use crate::sweep::{ForcedRk4, StepperSolver, SweepOptions, SweepPoint, SweepResult, kernel, run};

/// A sweep's result and how it was computed.
#[derive(Debug, Clone, PartialEq)]
pub struct ConfigRun {
    /// The points.
    pub result: SweepResult,
    /// The kernel that ran: a [`crate::simd::Kernel::name`] (`"avx512x8"`, ...) or `"scalar"`.
    pub kernel: &'static str,
}

/// Runs the sweep `sweep` of the run config `spec` (Eq 17; ship-derived models through their
/// parameter chain), with `[integrator]`'s method: RK4 through [`ForcedRk4`], Dormand–Prince
/// through [`StepperSolver`] with the adaptive options of `[integrator]` (a missing `h_max` is a
/// tenth of each point's forcing period). `on_point` sees every point as it finishes.
///
/// Independent sweeps with rk4 or dopri5 run on the lane-batched SIMD kernels
/// ([`crate::sweep::kernel`]) unless `[sweep] kernel = "scalar"`; see [`run_config_info`] for which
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
    let family = sweep.family(spec);
    let make = |v: f64| family.model(v).map_err(|e| e.to_string());
    let mut opts = SweepOptions {
        mode: sweep.mode,
        x0: crate::integrate::State::<2>::new(spec.initial[0], spec.initial[1]),
        point: sweep.point,
    };
    opts.point.drive = spec.integrator.drive;
    let ig = spec.integrator;
    let kerr = |e: crate::simd::KernelError| IntegrationError::InvalidOption(e.to_string());
    let simd = sweep.kernel.kernel_for(sweep.mode, ig.method);
    // The RK4 kernel has no step limit: a sweep that would hit it takes the scalar path, which
    // reports MaxStepsExceeded per point.
    let rk4_steps = (opts.point.transient_periods as u64 + opts.point.record_periods as u64)
        .saturating_mul(ig.steps_per_period);
    let scalar = "scalar";
    Ok(match (ig.method, simd) {
        (Method::Rk4, Some(k)) if rk4_steps <= opts.point.drive.max_steps => {
            // Same check (and error) as the scalar path.
            ForcedRk4::new(ig.steps_per_period as usize)?;
            let steps = u32::try_from(ig.steps_per_period).map_err(|_| {
                IntegrationError::InvalidOption(format!(
                    "steps per forcing period = {} is too large",
                    ig.steps_per_period
                ))
            })?;
            let result =
                kernel::run_rk4(k, &sweep.grid, &make, steps, &opts, on_point).map_err(kerr)?;
            ConfigRun {
                result,
                kernel: k.name(),
            }
        }
        (Method::Rk4, _) => {
            let solver = ForcedRk4::new(ig.steps_per_period as usize)?;
            ConfigRun {
                result: run(&sweep.grid, &make, &solver, &opts, on_point),
                kernel: scalar,
            }
        }
        (Method::Dopri5, Some(k)) => {
            let result = kernel::run_dp5(k, &sweep.grid, &make, ig.adaptive, &opts, on_point)
                .map_err(kerr)?;
            ConfigRun {
                result,
                kernel: k.name(),
            }
        }
        (Method::Dopri5, None) => {
            let solver = StepperSolver::new("dopri5", move |m: &Duffing| {
                Dopri5::new(ig.adaptive_for_period(m.forcing_period()))
            });
            ConfigRun {
                result: run(&sweep.grid, &make, &solver, &opts, on_point),
                kernel: scalar,
            }
        }
        (Method::Dop853, _) => {
            let solver = StepperSolver::new("dop853", move |m: &Duffing| {
                Dop853::new(ig.adaptive_for_period(m.forcing_period()))
            });
            ConfigRun {
                result: run(&sweep.grid, &make, &solver, &opts, on_point),
                kernel: scalar,
            }
        }
    })
}
