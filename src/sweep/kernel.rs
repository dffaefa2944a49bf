//! Independent sweeps of Eq 17 on the lane-batched kernels of [`crate::simd`].
//!
//! [`run_rk4`] and [`run_dp5`] compute what [`super::run()`] computes in
//! [`super::Mode::Independent`] with [`super::ForcedRk4`] or a Dormand–Prince
//! [`super::StepperSolver`], point for point, and return the same [`SweepResult`]:
//! - the grid is cut into fixed chunks of consecutive points (a multiple of the kernel's lanes in
//!   flight), the chunks run in parallel (rayon), and each chunk's points are handed to
//!   `on_point` in grid order as soon as the chunk is done; the result is in grid order. Every
//!   point is a pure function of (parameters, initial state, options), so nothing depends on the
//!   chunking or the thread count;
//! - Poincaré points, amplitude (from `y_range`, located extrema with the quintic Hermite
//!   interpolant as in [`super::point::locate_extremum`]) and mean (`y_mean`, the quintic Hermite
//!   quadrature for RK4) come from the kernel; the period from
//!   [`crate::analysis::period::detect_period`] as in the scalar path;
//! - a point whose model cannot be built is a [`PointError::Model`] row; a kernel failure (a
//!   diverging point, a step limit) is a [`PointError::Integration`] row with its reason;
//! - RK4 work counters follow [`super::ForcedRk4`] (`1 + 4` per step: the scalar `Rk4` also
//!   evaluates `f(0, x0)`).
//!
//! Differences from the scalar path, all far below the comparison tolerances (tests in
//! `tests/sweep_kernel.rs`): RK4 agrees to rounding (≤ 1e-12 on Poincaré points, amplitude and
//! mean, tested); a diverging RK4 point reports the step where the bound was first exceeded (the
//! scalar path reports the end of that forcing period). Both Dormand–Prince paths end a step at
//! every period boundary, but the scalar path restarts its integration (initial step, controller
//! memory) at the start of the recorded window where the kernel goes on, so the two take
//! different steps and agree to the tolerance; `h_max` is each point's `T/10`
//! unless `[integrator] h_max` is given, as in [`crate::config::IntegratorSpec::adaptive_for_period`]
//! (both paths also cap the step at `T`).

use super::grid::Grid;
use super::point::{PointError, PointOptions, PointResult, Response};
use super::run::{Direction, Mode, SweepOptions, SweepPoint, SweepResult};
use crate::analysis::period::detect_period;
use crate::integrate::Method;
use crate::integrate::{AdaptiveOptions, State};
use crate::models::Duffing;
use crate::simd::{self, Dp5Options, Kernel, PointStatus, Rk4Options};
use rayon::prelude::*;
use std::str::FromStr;

/// How `yawdyn sweep` integrates its points (`[sweep] kernel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KernelChoice {
    /// A SIMD kernel (the widest this CPU has) where the sweep allows it, else the scalar path.
    #[default]
    Auto,
    /// Always the scalar path ([`super::ForcedRk4`], [`super::StepperSolver`]).
    Scalar,
    /// This SIMD kernel (an error if the CPU lacks it or the sweep cannot use a kernel).
    Simd(Kernel),
}

impl FromStr for KernelChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "auto" => KernelChoice::Auto,
            "scalar" => KernelChoice::Scalar,
            "avx512" => KernelChoice::Simd(Kernel::Avx512),
            "avx2" => KernelChoice::Simd(Kernel::Avx2),
            "sse2" => KernelChoice::Simd(Kernel::Sse2),
            "portable" => KernelChoice::Simd(Kernel::Portable),
            _ => {
                return Err(format!(
                    "unknown kernel `{s}`: use auto, scalar, avx512, avx2, sse2 or portable"
                ));
            }
        })
    }
}

impl KernelChoice {
    /// Checks that this choice can run a sweep of `mode` with `method` on this CPU.
    pub fn check(self, mode: Mode, method: Method) -> Result<(), String> {
        let KernelChoice::Simd(k) = self else {
            return Ok(());
        };
        if !k.is_supported() {
            let have: Vec<&str> = Kernel::available()
                .into_iter()
                .filter(|k| matches!(k, Kernel::Avx512 | Kernel::Avx2 | Kernel::Sse2))
                .map(Kernel::name)
                .collect();
            return Err(format!(
                "kernel {} needs an instruction set this CPU lacks (available here: {}; or use \
                 auto, scalar, portable)",
                k.name(),
                if have.is_empty() {
                    "none".to_string()
                } else {
                    have.join(", ")
                }
            ));
        }
        if mode != Mode::Independent {
            return Err(format!(
                "the SIMD kernels run independent sweeps only (mode = \"{mode}\"); use kernel = \
                 \"auto\" or \"scalar\""
            ));
        }
        if !matches!(method, Method::Rk4 | Method::Dopri5) {
            return Err(format!(
                "the SIMD kernels integrate with rk4 or dopri5, not {}; use kernel = \"auto\" or \
                 \"scalar\"",
                method.name()
            ));
        }
        Ok(())
    }

    /// The SIMD kernel this choice runs for a sweep of `mode` with `method`, or `None` for the
    /// scalar path.
    pub fn kernel_for(self, mode: Mode, method: Method) -> Option<Kernel> {
        if mode != Mode::Independent || !matches!(method, Method::Rk4 | Method::Dopri5) {
            return None;
        }
        match self {
            KernelChoice::Auto => Some(Kernel::Auto.resolve()),
            KernelChoice::Scalar => None,
            KernelChoice::Simd(k) => Some(k),
        }
    }
}

/// Consecutive grid points per parallel task: a multiple of the lanes in flight.
fn chunk_len(batch: usize) -> usize {
    (batch * 2).max(16)
}

/// The chunked driver: `solve(models, out)` integrates the buildable models of one chunk.
fn chunked<MF, S, CB>(
    grid: &Grid,
    make: &MF,
    opts: &SweepOptions,
    batch: usize,
    solve: &S,
    on_point: &CB,
) -> SweepResult
where
    MF: Fn(f64) -> Result<Duffing, String> + Sync,
    S: Fn(&[Duffing], &mut [simd::PointResult]) + Sync,
    CB: Fn(&SweepPoint) + Sync,
{
    let n = grid.len();
    let c = chunk_len(batch);
    let starts: Vec<usize> = (0..n).step_by(c).collect();
    let chunks: Vec<Vec<SweepPoint>> = starts
        .par_iter()
        .map(|&i0| {
            let range = i0..(i0 + c).min(n);
            let mut models = Vec::with_capacity(range.len());
            let built: Vec<Result<(), String>> = range
                .clone()
                .map(|i| make(grid.value(i)).map(|m| models.push(m)))
                .collect();
            let mut out = vec![simd::PointResult::default(); models.len()];
            solve(&models, &mut out);
            let mut solved = out.into_iter();
            range
                .zip(built)
                .map(|(i, b)| {
                    let result = match b {
                        Ok(()) => convert(
                            solved.next().expect("one kernel result per model"),
                            &opts.point,
                        ),
                        Err(e) => PointResult::failed(PointError::Model(e)),
                    };
                    let p = SweepPoint {
                        index: i,
                        param: grid.value(i),
                        direction: Direction::Independent,
                        x0: opts.x0,
                        result,
                    };
                    on_point(&p);
                    p
                })
                .collect()
        })
        .collect();
    SweepResult {
        mode: Mode::Independent,
        points: chunks.into_iter().flatten().collect(),
    }
}

/// A kernel result as a sweep point result.
pub fn convert(r: simd::PointResult, opts: &PointOptions) -> PointResult {
    let stats = r.stats;
    match r.status {
        PointStatus::Done => {
            let (Some(amplitude), Some(mean)) = (r.amplitude(), r.y_mean) else {
                return PointResult {
                    stats,
                    outcome: Err(PointError::Model(
                        "the kernel ran without tracking the range and mean".into(),
                    )),
                };
            };
            let periodicity = detect_period(&r.poincare, &opts.period);
            PointResult {
                stats,
                outcome: Ok(Response {
                    poincare: r.poincare,
                    amplitude,
                    mean,
                    periodicity,
                    final_state: State::<2>::new(r.final_state[0], r.final_state[1]),
                }),
            }
        }
        PointStatus::Failed(e) => PointResult {
            stats,
            outcome: Err(PointError::Integration(e)),
        },
        PointStatus::Pending => PointResult {
            stats,
            outcome: Err(PointError::Model(
                "the kernel did not run this point".into(),
            )),
        },
    }
}

/// An independent RK4 sweep (`steps` steps per forcing period) on `kernel`: what
/// [`super::run()`] gives with [`super::ForcedRk4::new`]`(steps)`, to rounding.
pub fn run_rk4<MF, CB>(
    kernel: Kernel,
    grid: &Grid,
    make: &MF,
    steps: u32,
    opts: &SweepOptions,
    on_point: &CB,
) -> Result<SweepResult, simd::KernelError>
where
    MF: Fn(f64) -> Result<Duffing, String> + Sync,
    CB: Fn(&SweepPoint) + Sync,
{
    let ko = Rk4Options {
        steps_per_period: steps,
        transient: opts.point.transient_periods,
        record: opts.point.record_periods,
        divergence_bound: opts.point.drive.divergence_bound,
        track_range: true,
        chunk: usize::MAX,
    };
    ko.validate()?;
    check_kernel(kernel)?;
    let x0 = [opts.x0[0], opts.x0[1]];
    let solve = |m: &[Duffing], out: &mut [simd::PointResult]| {
        if m.is_empty() {
            return;
        }
        let ko = Rk4Options {
            chunk: m.len(),
            ..ko
        };
        simd::sweep_rk4_with(kernel, m, x0, &ko, out).expect("options and kernel were checked");
        for r in out.iter_mut() {
            // The scalar `Rk4` also evaluates f(0, x0).
            r.stats.rhs_evals += 1;
        }
    };
    Ok(chunked(
        grid,
        make,
        opts,
        kernel.rk4_batch(),
        &solve,
        on_point,
    ))
}

/// An independent Dormand–Prince 5(4) sweep with the tolerances `tol` on `kernel`; an infinite
/// `tol.h_max` means a tenth of each point's forcing period (as the scalar sweep path).
pub fn run_dp5<MF, CB>(
    kernel: Kernel,
    grid: &Grid,
    make: &MF,
    tol: AdaptiveOptions,
    opts: &SweepOptions,
    on_point: &CB,
) -> Result<SweepResult, simd::KernelError>
where
    MF: Fn(f64) -> Result<Duffing, String> + Sync,
    CB: Fn(&SweepPoint) + Sync,
{
    let ko = Dp5Options {
        tol,
        h_max_fraction: 0.1,
        max_steps: opts.point.drive.max_steps,
        transient: opts.point.transient_periods,
        record: opts.point.record_periods,
        divergence_bound: opts.point.drive.divergence_bound,
        track_range: true,
        chunk: usize::MAX,
    };
    ko.validate()?;
    check_kernel(kernel)?;
    let x0 = [opts.x0[0], opts.x0[1]];
    let solve = |m: &[Duffing], out: &mut [simd::PointResult]| {
        if m.is_empty() {
            return;
        }
        let ko = Dp5Options {
            chunk: m.len(),
            ..ko
        };
        simd::sweep_dp5_with(kernel, m, x0, &ko, out).expect("options and kernel were checked");
    };
    Ok(chunked(
        grid,
        make,
        opts,
        kernel.dp5_batch(),
        &solve,
        on_point,
    ))
}

fn check_kernel(k: Kernel) -> Result<(), simd::KernelError> {
    if k.resolve().is_supported() {
        Ok(())
    } else {
        Err(simd::KernelError::Unsupported(k))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_unknown_names_are_errors() {
        assert_eq!("auto".parse(), Ok(KernelChoice::Auto));
        assert_eq!("scalar".parse(), Ok(KernelChoice::Scalar));
        assert_eq!("avx2".parse(), Ok(KernelChoice::Simd(Kernel::Avx2)));
        let e = "avx9".parse::<KernelChoice>().unwrap_err();
        assert!(e.contains("avx9") && e.contains("scalar"), "{e}");
    }

    #[test]
    fn forced_kernels_need_an_independent_rk4_or_dopri5_sweep() {
        let k = KernelChoice::Simd(Kernel::Portable);
        assert!(k.check(Mode::Independent, Method::Rk4).is_ok());
        assert!(
            k.check(Mode::Both, Method::Rk4)
                .unwrap_err()
                .contains("independent")
        );
        assert!(
            k.check(Mode::Independent, Method::Dop853)
                .unwrap_err()
                .contains("dop853")
        );
        assert_eq!(
            KernelChoice::Auto.kernel_for(Mode::Forward, Method::Rk4),
            None
        );
        assert_eq!(
            KernelChoice::Auto.kernel_for(Mode::Independent, Method::Dop853),
            None
        );
        assert_eq!(
            KernelChoice::Scalar.kernel_for(Mode::Independent, Method::Rk4),
            None
        );
        assert_eq!(
            KernelChoice::Auto.kernel_for(Mode::Independent, Method::Dopri5),
            Some(Kernel::Auto.resolve())
        );
        for k in Kernel::ALL {
            if !k.is_supported() {
                let e = KernelChoice::Simd(k)
                    .check(Mode::Independent, Method::Rk4)
                    .unwrap_err();
                assert!(e.contains("lacks"), "{e}");
            }
        }
    }
}
