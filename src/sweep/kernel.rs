//! The SIMD kernels of [`crate::sweep::simd`] as batch solvers of the one driver ([`super::run()`]),
//! and the `[sweep] kernel` choice.
//!
//! [`Rk4Kernel`] and [`Dp5Kernel`] compute, chunk by chunk, what the reference batch solvers
//! ([`super::ReferenceRk4`], a Dormand–Prince [`super::StepperSolver`]) compute point for point,
//! and fill the same [`PointResult`]s: the kernels run the same observers lane by lane
//! (Poincaré samples, extrema and mean of `y`, peak of `|y'|`, see [`super::observe`]) and end
//! each point in [`super::observe::response`]. A kernel failure (a diverging point, a step
//! limit) is a [`PointError::Integration`] row with its reason. RK4 work counters follow the
//! reference RK4 (`1 + 4` per step: it also evaluates `f(0, x0)`).
//!
//! Differences from the reference path, all far below the comparison tolerances (tests in
//! `tests/cli/sweep_kernel.rs`): RK4 agrees to rounding (≤ 1e-12 on Poincaré points, amplitude and
//! mean, tested); a diverging RK4 point reports the step where the bound was first exceeded (the
//! reference path reports the end of that forcing period). Both Dormand–Prince paths end a step
//! at every period boundary, but the reference path restarts its integration (initial step,
//! controller memory) at the start of the recorded window where the kernel goes on, so the two
//! take different steps and agree to the tolerance; `h_max` is each point's `T/10` unless
//! `[integrator] h_max` is given (both paths also cap the step at `T`).

use super::point::{PointError, PointOptions, PointResult};
use super::run::{BatchSolver, Mode};
use crate::integrate::{AdaptiveOptions, IntegrationError, Method, State};
use crate::lyapunov::LyapunovOptions;
use crate::models::Duffing;
use crate::sweep::simd::{self, Dp5Options, Kernel, Rk4Options, Starts};
use std::str::FromStr;

/// How `yawdyn sweep` integrates its points (`[sweep] kernel`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum KernelChoice {
    /// A SIMD kernel (the widest this CPU has) where the sweep allows it, else the reference
    /// path.
    #[default]
    Auto,
    /// Always the reference path ([`super::ReferenceRk4`], [`super::StepperSolver`]): the
    /// oracle the kernels are tested against.
    Reference,
    /// This SIMD kernel (an error if the CPU lacks it or the sweep cannot use a kernel).
    Simd(Kernel),
}

impl FromStr for KernelChoice {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Ok(match s {
            "auto" => KernelChoice::Auto,
            "reference" => KernelChoice::Reference,
            "scalar" => {
                return Err(
                    "kernel `scalar` is now called `reference` (the generic integrators, \
                     the oracle of the SIMD kernels); use kernel = \"reference\""
                        .to_string(),
                );
            }
            "avx512" => KernelChoice::Simd(Kernel::Avx512),
            "avx2" => KernelChoice::Simd(Kernel::Avx2),
            "sse2" => KernelChoice::Simd(Kernel::Sse2),
            "portable" => KernelChoice::Simd(Kernel::Portable),
            _ => {
                return Err(format!(
                    "unknown kernel `{s}`: use auto, reference, avx512, avx2, sse2 or portable"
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
                 auto, reference, portable)",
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
                 \"auto\" or \"reference\""
            ));
        }
        if !matches!(method, Method::Rk4 | Method::Dopri5) {
            return Err(format!(
                "the SIMD kernels integrate with rk4 or dopri5, not {}; use kernel = \"auto\" or \
                 \"reference\"",
                method.name()
            ));
        }
        Ok(())
    }

    /// The SIMD kernel this choice runs for a sweep of `mode` with `method`, or `None` for the
    /// reference path.
    pub fn kernel_for(self, mode: Mode, method: Method) -> Option<Kernel> {
        if mode != Mode::Independent || !matches!(method, Method::Rk4 | Method::Dopri5) {
            return None;
        }
        match self {
            KernelChoice::Auto => Some(Kernel::Auto.resolve()),
            KernelChoice::Reference => None,
            KernelChoice::Simd(k) => Some(k),
        }
    }
}

/// Consecutive grid points per chunk on a kernel: a multiple of the lanes in flight.
fn chunk_len(batch: usize) -> usize {
    (batch * 2).max(16)
}

/// Every point of a chunk the kernel could not start, with the reason (the options were
/// checked before the sweep; this keeps a bad option a row, never a panic).
fn all_failed(n: usize, e: &simd::KernelError) -> Vec<PointResult> {
    (0..n)
        .map(|_| {
            PointResult::failed(PointError::Integration(IntegrationError::InvalidOption(
                e.to_string(),
            )))
        })
        .collect()
}

/// The SIMD RK4 kernel as a batch solver: `steps` steps per forcing period on `kernel`; what
/// [`super::ReferenceRk4`] computes, to rounding (tests in `tests/cli/sweep_kernel.rs`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rk4Kernel {
    kernel: Kernel,
    steps: u32,
    lyapunov: Option<LyapunovOptions>,
}

impl Rk4Kernel {
    /// RK4 with `steps_per_period` steps per forcing period (at least 4, as
    /// [`super::ReferenceRk4::new`]) on `kernel` (resolved; an error if this CPU lacks it).
    pub fn new(kernel: Kernel, steps_per_period: u64) -> Result<Self, IntegrationError> {
        super::ReferenceRk4::new(steps_per_period as usize)?;
        let steps = u32::try_from(steps_per_period).map_err(|_| {
            IntegrationError::InvalidOption(format!(
                "steps per forcing period = {steps_per_period} is too large"
            ))
        })?;
        Ok(Self {
            kernel: supported(kernel)?,
            steps,
            lyapunov: None,
        })
    }

    /// The same kernel with the Lyapunov observer in the lanes (the tangent dynamics beside the
    /// state, QR at every period end): each point's [`super::Response::lyapunov`], as
    /// [`super::WithLyapunov`] computes it on the reference path. Needs `qr_per_period = 1`.
    pub fn with_lyapunov(self, opts: LyapunovOptions) -> Result<Self, IntegrationError> {
        if opts.qr_per_period != 1 {
            return Err(IntegrationError::InvalidOption(format!(
                "the RK4 kernel re-orthonormalises once per period, not {} times",
                opts.qr_per_period
            )));
        }
        Ok(Self {
            lyapunov: Some(opts),
            ..self
        })
    }
}

/// The [`BatchSolver`] of a lane kernel `$solver` (a `kernel: Kernel` field and a
/// `solve_from(models, Starts, opts)` method) whose lanes per call are `Kernel::$batch()`.
macro_rules! lane_batch_solver {
    ($solver:ty, $batch:ident) => {
        impl BatchSolver<Duffing> for $solver {
            fn kernel(&self) -> &'static str {
                self.kernel.name()
            }

            fn chunk_len(&self) -> usize {
                chunk_len(self.kernel.$batch())
            }

            fn solve(
                &self,
                models: &[Duffing],
                x0: &State<2>,
                opts: &PointOptions,
            ) -> Vec<PointResult> {
                self.solve_from(models, Starts::Same([x0[0], x0[1]]), opts)
            }

            fn solve_each(
                &self,
                models: &[Duffing],
                x0: &[State<2>],
                opts: &PointOptions,
            ) -> Vec<PointResult> {
                let starts: Vec<[f64; 2]> = x0.iter().map(|x| [x[0], x[1]]).collect();
                self.solve_from(models, Starts::Each(&starts), opts)
            }
        }
    };
}

lane_batch_solver!(Rk4Kernel, rk4_batch);

impl Rk4Kernel {
    /// The points of `models` from `x0` (one state, or one per model).
    fn solve_from(
        &self,
        models: &[Duffing],
        x0: Starts<'_>,
        opts: &PointOptions,
    ) -> Vec<PointResult> {
        let ko = Rk4Options {
            steps_per_period: self.steps,
            transient: opts.transient_periods,
            record: opts.record_periods,
            divergence_bound: opts.drive.divergence_bound,
            track_range: true,
            period: opts.period,
            chunk: models.len().max(1),
            lyapunov: self.lyapunov,
        };
        let mut out = vec![PointResult::default(); models.len()];
        match simd::sweep_rk4_from(self.kernel, models, x0, &ko, &mut out) {
            Ok(_) => out,
            Err(e) => all_failed(models.len(), &e),
        }
    }
}

/// The SIMD Dormand–Prince 5(4) kernel as a batch solver, with the tolerances `tol` on
/// `kernel`; an infinite `tol.h_max` means a tenth of each point's forcing period (as the
/// reference path).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dp5Kernel {
    kernel: Kernel,
    tol: AdaptiveOptions,
    lyapunov: Option<LyapunovOptions>,
}

impl Dp5Kernel {
    /// Dormand–Prince 5(4) with `tol` on `kernel` (resolved; an error if this CPU lacks it or
    /// the tolerances are invalid).
    pub fn new(kernel: Kernel, tol: AdaptiveOptions) -> Result<Self, IntegrationError> {
        tol.validate()?;
        Ok(Self {
            kernel: supported(kernel)?,
            tol,
            lyapunov: None,
        })
    }

    /// The same kernel with the Lyapunov observer in the lanes (the tangent dynamics through
    /// the same stages as the state, whose step size alone is controlled; QR at every period
    /// end): each point's [`super::Response::lyapunov`], as [`super::WithLyapunov`] computes
    /// it on the reference path with [`crate::integrate::Dopri5::controlling`] the state.
    /// Needs `qr_per_period = 1`.
    pub fn with_lyapunov(self, opts: LyapunovOptions) -> Result<Self, IntegrationError> {
        if opts.qr_per_period != 1 {
            return Err(IntegrationError::InvalidOption(format!(
                "the DP5 kernel re-orthonormalises once per period, not {} times",
                opts.qr_per_period
            )));
        }
        Ok(Self {
            lyapunov: Some(opts),
            ..self
        })
    }
}

lane_batch_solver!(Dp5Kernel, dp5_batch);

impl Dp5Kernel {
    /// The points of `models` from `x0` (one state, or one per model).
    fn solve_from(
        &self,
        models: &[Duffing],
        x0: Starts<'_>,
        opts: &PointOptions,
    ) -> Vec<PointResult> {
        let ko = Dp5Options {
            tol: self.tol,
            h_max_fraction: 0.1,
            max_steps: opts.drive.max_steps,
            transient: opts.transient_periods,
            record: opts.record_periods,
            divergence_bound: opts.drive.divergence_bound,
            track_range: true,
            period: opts.period,
            chunk: models.len().max(1),
            lyapunov: self.lyapunov,
        };
        let mut out = vec![PointResult::default(); models.len()];
        match simd::sweep_dp5_from(self.kernel, models, x0, &ko, &mut out) {
            Ok(_) => out,
            Err(e) => all_failed(models.len(), &e),
        }
    }
}

/// `k` resolved, if this CPU runs it.
fn supported(k: Kernel) -> Result<Kernel, IntegrationError> {
    let r = k.resolve();
    if r.is_supported() {
        Ok(r)
    } else {
        Err(IntegrationError::InvalidOption(
            simd::KernelError::Unsupported(r).to_string(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_parse_and_unknown_names_are_errors() {
        assert_eq!("auto".parse(), Ok(KernelChoice::Auto));
        assert_eq!("reference".parse(), Ok(KernelChoice::Reference));
        assert_eq!("avx2".parse(), Ok(KernelChoice::Simd(Kernel::Avx2)));
        let e = "avx9".parse::<KernelChoice>().unwrap_err();
        assert!(e.contains("avx9") && e.contains("reference"), "{e}");
        // The old name of the reference path is refused with the new one.
        let e = "scalar".parse::<KernelChoice>().unwrap_err();
        assert!(e.contains("use kernel = \"reference\""), "{e}");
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
            KernelChoice::Reference.kernel_for(Mode::Independent, Method::Rk4),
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
