//! Lane-batched SIMD kernels for independent sweeps of Eq 17.
//!
//! A sweep integrates many points (Ω, or any of the five coefficients) from the same initial
//! state. These kernels integrate `L` points at once, one per SIMD lane (structure of arrays),
//! and return, per point, exactly what a scalar run with a stroboscope would: the Poincaré
//! points, the final state, the work counters and a status. Two methods:
//!
//! - [`sweep_rk4`]: classic RK4 with `h_i = T_i / steps_per_period` (step-aligned stroboscope).
//!   The forcing `cos(Ω t)` comes from one table shared by all lanes: the stage phases
//!   `2π (j + c) / n` repeat every period and do not depend on Ω (see `rk4.rs`). Lanes agree
//!   with [`crate::integrate::Rk4`] driven by a [`crate::integrate::Sampler`] to rounding: the
//!   tests bound the difference by 1e-12 over 70 periods, and over the 700 periods of workload
//!   BIF by the scalar path's own time rounding (`ulp(t) · |y'|`, 1.6e-12 at Ω = 1).
//! - [`sweep_dp5`]: Dormand–Prince 5(4) with a step size, an accept/reject decision and an
//!   error-control history per lane (masks), Hairer's PI controller (with controller-grade
//!   `log2`/`exp2`), FSAL, and steps that end exactly at every `t_n = 2πn/Ω` (a step that would
//!   pass it is shortened and the proposal kept, as [`crate::integrate::Dopri5`] does for the
//!   driver's stop times), so the Poincaré points are 5th-order step results. The forcing uses
//!   a vectorized cosine (19 operations: Cody–Waite reduction by π/2 in three parts, an odd
//!   polynomial for sin on [−π/2, π/2]; within 2 ulp of `f64::cos`, 1 ulp on the phases used)
//!   of the phase within the current period, so the argument stays in [0, 2π]. It takes the
//!   same steps as [`crate::integrate::Dopri5`] driven by a stroboscope up to the rounding of
//!   the controller (tests: step counts within 1 %, Poincaré points within 1e-9 at
//!   rtol = atol = 1e-9 over 60 periods).
//!
//! # Conventions (both methods)
//! - Every point starts at `t = 0` from `x0 = [y, y']`.
//! - The kernels fill the one result type of the sweeps, [`PointResult`] (a
//!   [`crate::sweep::Response`] or a [`crate::sweep::PointError`]), running the observers of
//!   [`crate::sweep::observe`] lane by lane and ending each point in
//!   [`crate::sweep::observe::response`] (which classifies the period with
//!   [`Rk4Options::period`] / [`Dp5Options::period`]).
//! - Poincaré points are `(y, y')(t_n)` for `n = transient + 1 ..= transient + record`, with
//!   `t_n = n T` and `T = 2π/Ω`; the run ends at `t_end = (transient + record) T`, and the
//!   response's `final_state` is the state there (the last Poincaré point).
//! - With [`Rk4Options::track_range`] (or [`Dp5Options::track_range`]), the window observers
//!   run over the recorded window `[transient T, t_end]`: the amplitude `(max y − min y)/2` from
//!   the window's end values and every extremum inside it, each located in the step where `y'`
//!   changes sign (for RK4 the root of the cubic Hermite interpolant of `y'` by Newton and the
//!   quintic Hermite value of `y` from `y, y', y''` at the step ends, as the reference path; for
//!   DP5 a Hermite start + one Newton step on the dense output); `max_abs_ydot`, the largest
//!   `|y'|` from the window's end values and the extrema of `y'` located in the steps where
//!   `y''` changes sign (both kernels: the turn of the cubic Hermite interpolant of `y'` by two
//!   Newton steps, the value from the quintic Hermite interpolant of `y`, as the reference path);
//!   the mean, the time average of `y`: the quintic Hermite quadrature of each step (as the
//!   reference path; no step straddles the window's ends). Without tracking these are NaN.
//! - A point whose state leaves `|y|, |y'| ≤ divergence_bound` (or becomes NaN/∞) fails with
//!   [`IntegrationError::Diverged`] at the end time of the first such step; DP5 also fails
//!   with `StepSizeUnderflow` and `MaxStepsExceeded`; a point with Ω ≤ 0 or a non-finite
//!   coefficient fails with `InvalidOption` before any work. The other lanes go on, and the idle
//!   lane takes the next point (refill). RK4 checks the bound at each period end and then
//!   locates the first failing step by re-running that period (an excursion beyond the bound
//!   that comes back inside within one period is not reported); DP5 checks every step.
//! - Work counters: RK4 counts 4 RHS evaluations per step and one for the initial derivative
//!   (as the reference RK4); DP5 counts 6 per attempt plus 1 (f(0, x0)) and 1 for the automatic
//!   initial step, like `Dopri5`.
//!
//! # Determinism
//! A point's result is a pure function of (point, `x0`, options, kernel): lanes never mix,
//! and a refilled lane starts its own time at 0. Results do not depend on the chunking, the
//! grouping into lanes or the number of rayon threads, bit for bit. Kernels with the same FMA
//! semantics even agree bit for bit with each other (`avx512x8`, `avx2x4`, `portable` and
//! `scalar-fma`; `sse2x2` and `scalar`); with and without FMA they differ by rounding.
//!
//! # Dispatch
//! [`Kernel::Auto`] picks at run time the widest unit present: AVX-512F, else AVX2 + FMA,
//! else SSE2 (every x86-64), and the portable kernel on other architectures. The default
//! release build needs no `-C target-cpu`: each x86 kernel is the generic code compiled inside
//! a `#[target_feature]` entry point, called only after `is_x86_feature_detected!`.
//! [`KernelInfo`] names the kernel that ran. Lanes in flight per thread: RK4 40 (AVX-512,
//! 5 zmm vectors per group), 16 (AVX2), 8 (SSE2); DP5 32 / 16 / 8.
//!
//! # Speed
//! Workload BIF (N = 1000, 700 periods) on one core of the AVX-512 machine of
//! `BENCHMARKS.md`: RK4 with 200 steps per period about 0.10 CPU-s (0.73 ns per step, 45x
//! Boost.Odeint `runge_kutta4`), DP5 at rtol = atol = 1e-9 about 0.9-1.0 CPU-s (11 ns per
//! step, about 8x Boost.Odeint `runge_kutta_dopri5`). `benches/peers/run.sh` measures it.
//!
//! # Example
//! ```
//! use yawdyn::models::{Duffing, DuffingParams};
//! use yawdyn::simd::{sweep_rk4, Rk4Options};
//! use yawdyn::sweep::PointResult;
//! let p = DuffingParams { gamma: 0.05, alpha1: 0.1, alpha2: 0.5, delta: 0.01, forcing: 0.5 };
//! let points: Vec<Duffing> = (0..10).map(|i| Duffing::new(p, 0.2 + 0.2 * i as f64)).collect();
//! let opts = Rk4Options { transient: 5, record: 3, ..Rk4Options::default() };
//! let mut out = vec![PointResult::default(); points.len()];
//! let info = sweep_rk4(&points, [0.0, 0.0], &opts, &mut out).unwrap();
//! assert_eq!(out[3].outcome.as_ref().unwrap().poincare.len(), 3);
//! println!("{} lanes per vector with {}", info.lanes, info.name);
//! ```

mod dp5;
mod lanes;
mod math;
mod rk4;

use crate::analysis::period::{PeriodOptions, Periodicity};
use crate::integrate::{AdaptiveOptions, IntegrationError, State, Stats};
use crate::models::Duffing;
use crate::sweep::observe::{self, WindowSummary};
use crate::sweep::{PointError, PointResult, Response};
use rayon::prelude::*;

/// One point of a sweep: Eq 17 with its forcing frequency.
pub type DuffingPoint = Duffing;

/// Options of [`sweep_rk4`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4Options {
    /// RK4 steps per forcing period, `h = T / steps_per_period`. Default 200.
    pub steps_per_period: u32,
    /// Forcing periods integrated before recording. Default 500.
    pub transient: u32,
    /// Recorded periods (one Poincaré point each), at least 1. Default 200.
    pub record: u32,
    /// A point fails when `|y|` or `|y'|` exceeds this (or is not finite). Default 1e8.
    pub divergence_bound: f64,
    /// Run the window observers (extrema and mean of `y`, peak of `|y'|`); without them the
    /// response's amplitude, mean and `max_abs_ydot` are NaN. Default true.
    pub track_range: bool,
    /// The period classification of the Poincaré samples. Default p_max 16, rtol 1e-6.
    pub period: PeriodOptions,
    /// Points per parallel chunk; 0 picks a multiple of the kernel's lane count. Default 0.
    pub chunk: usize,
    /// Lyapunov exponents: the tangent dynamics integrated in the lanes beside the state (four
    /// more lane states, the same RK4 steps), re-orthonormalised at every period end
    /// (`qr_per_period` must be 1). Default `None`.
    pub lyapunov: Option<crate::lyapunov::LyapunovOptions>,
}

impl Default for Rk4Options {
    fn default() -> Self {
        Self {
            steps_per_period: 200,
            transient: 500,
            record: 200,
            divergence_bound: 1e8,
            track_range: true,
            period: PeriodOptions::default(),
            chunk: 0,
            lyapunov: None,
        }
    }
}

impl Rk4Options {
    /// Checks the options; the error names the bad value.
    pub fn validate(&self) -> Result<(), KernelError> {
        if self.steps_per_period < 1 {
            return Err(KernelError::InvalidOption(
                "steps_per_period = 0 must be at least 1".into(),
            ));
        }
        if self.record < 1 {
            return Err(KernelError::InvalidOption(
                "record = 0 periods: at least one period must be recorded".into(),
            ));
        }
        if let Some(l) = &self.lyapunov {
            if l.qr_per_period != 1 {
                return Err(KernelError::InvalidOption(format!(
                    "the RK4 kernel re-orthonormalises once per period (qr_per_period = {} is \
                     for the reference path)",
                    l.qr_per_period
                )));
            }
            crate::lyapunov::validate(l, self.record as u64)
                .map_err(|e| KernelError::InvalidOption(e.to_string()))?;
        }
        check_bound(self.divergence_bound)
    }
}

/// Options of [`sweep_dp5`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dp5Options {
    /// Tolerances and step limits (`rtol`, `atol`, `h0`, `h_max`, `h_min`, `safety`); `h0 = 0`
    /// picks the first step by Hairer's heuristic. The step is also capped at the period `T`.
    pub tol: AdaptiveOptions,
    /// When `tol.h_max` is infinite, each point's largest step is `h_max_fraction · T` (its
    /// forcing period); the sweep's default, like `IntegratorSpec::adaptive_for_period`, is
    /// 0.1. Default 1.0 (the step is always capped at `T`).
    pub h_max_fraction: f64,
    /// Step attempts (accepted + rejected) per point before `MaxStepsExceeded`. Default 10^8.
    pub max_steps: u64,
    /// Forcing periods integrated before recording. Default 500.
    pub transient: u32,
    /// Recorded periods (one Poincaré point each), at least 1. Default 200.
    pub record: u32,
    /// A point fails when `|y|` or `|y'|` exceeds this (or is not finite). Default 1e8.
    pub divergence_bound: f64,
    /// Run the window observers (extrema and mean of `y`, peak of `|y'|`); without them the
    /// response's amplitude, mean and `max_abs_ydot` are NaN. Default true.
    pub track_range: bool,
    /// The period classification of the Poincaré samples. Default p_max 16, rtol 1e-6.
    pub period: PeriodOptions,
    /// Points per parallel chunk; 0 picks a multiple of the kernel's lane count. Default 0.
    pub chunk: usize,
    /// The Lyapunov observer in the lanes: the two tangent vectors integrated by the same
    /// steps as the state (the step size is controlled by the state alone, so the state's
    /// trajectory is the plain kernel's bit for bit), QR at every period end. Needs
    /// `qr_per_period = 1`. Default `None`.
    pub lyapunov: Option<crate::lyapunov::LyapunovOptions>,
}

impl Default for Dp5Options {
    fn default() -> Self {
        Self {
            tol: AdaptiveOptions::default(),
            h_max_fraction: 1.0,
            max_steps: 100_000_000,
            transient: 500,
            record: 200,
            divergence_bound: 1e8,
            track_range: true,
            period: PeriodOptions::default(),
            chunk: 0,
            lyapunov: None,
        }
    }
}

impl Dp5Options {
    /// Checks the options; the error names the bad value.
    pub fn validate(&self) -> Result<(), KernelError> {
        self.tol
            .validate()
            .map_err(|e| KernelError::InvalidOption(e.to_string()))?;
        if self.record < 1 {
            return Err(KernelError::InvalidOption(
                "record = 0 periods: at least one period must be recorded".into(),
            ));
        }
        if !(self.h_max_fraction > 0.0 && self.h_max_fraction.is_finite()) {
            return Err(KernelError::InvalidOption(format!(
                "h_max_fraction = {} must be finite and > 0",
                self.h_max_fraction
            )));
        }
        if self.max_steps < 1 {
            return Err(KernelError::InvalidOption(
                "max_steps = 0 must be at least 1".into(),
            ));
        }
        if let Some(l) = &self.lyapunov {
            if l.qr_per_period != 1 {
                return Err(KernelError::InvalidOption(format!(
                    "the DP5 kernel re-orthonormalises once per period (qr_per_period = {} is \
                     for the reference path)",
                    l.qr_per_period
                )));
            }
            crate::lyapunov::validate(l, self.record as u64)
                .map_err(|e| KernelError::InvalidOption(e.to_string()))?;
        }
        check_bound(self.divergence_bound)
    }
}

fn check_bound(b: f64) -> Result<(), KernelError> {
    if !(b > 0.0) {
        return Err(KernelError::InvalidOption(format!(
            "divergence_bound = {b} must be > 0"
        )));
    }
    Ok(())
}

/// A fresh result for a point about to run: an empty response (capacity for `record`
/// Poincaré samples) that the kernel fills as the point goes on.
fn start_point(r: &mut PointResult, record: usize, x0: [f64; 2]) {
    r.stats = Stats::default();
    r.outcome = Ok(Response {
        poincare: Vec::with_capacity(record),
        amplitude: f64::NAN,
        mean: f64::NAN,
        max_abs_ydot: f64::NAN,
        periodicity: Periodicity::NotPeriodic,
        final_state: State::<2>::new(x0[0], x0[1]),
        lyapunov: None,
    });
}

/// The Poincaré observer: one sample `(y, y')(t_n)`.
#[inline]
fn push_sample(r: &mut PointResult, y: f64, v: f64) {
    if let Ok(resp) = &mut r.outcome {
        resp.poincare.push([y, v]);
    }
}

/// A point that reached its end time: the window observers' summary (all NaN when the window
/// was not tracked) and the period classification, through [`observe::response`].
fn finish_point(
    r: &mut PointResult,
    end: [f64; 2],
    window: Option<WindowSummary>,
    stats: Stats,
    period: &PeriodOptions,
) {
    let poincare = match &mut r.outcome {
        Ok(resp) => std::mem::take(&mut resp.poincare),
        Err(_) => Vec::new(),
    };
    let window = window.unwrap_or(WindowSummary {
        amplitude: f64::NAN,
        mean: f64::NAN,
        max_abs_ydot: f64::NAN,
    });
    r.stats = stats;
    r.outcome = Ok(observe::response(
        poincare,
        window,
        State::<2>::new(end[0], end[1]),
        period,
    ));
}

/// A point that failed, with the work up to the failure.
fn fail_point(r: &mut PointResult, e: IntegrationError, stats: Stats) {
    r.stats = stats;
    r.outcome = Err(PointError::Integration(e));
}

/// Which kernel to run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// The widest kernel this CPU supports (the default).
    Auto,
    /// 8 lanes per `zmm` register (x86-64 with AVX-512F).
    Avx512,
    /// 4 lanes per `ymm` register (x86-64 with AVX2 and FMA).
    Avx2,
    /// 2 lanes per `xmm` register, no FMA (every x86-64).
    Sse2,
    /// 4 lanes on plain arrays with `f64::mul_add` (any architecture; the one used off x86).
    Portable,
    /// One lane, no FMA: the scalar path (same bits as `Sse2`).
    Scalar,
    /// One lane with `f64::mul_add`: the scalar path with the rounding of the FMA kernels.
    ScalarFma,
}

impl Kernel {
    /// Every concrete kernel (not `Auto`).
    pub const ALL: [Kernel; 6] = [
        Kernel::Avx512,
        Kernel::Avx2,
        Kernel::Sse2,
        Kernel::Portable,
        Kernel::Scalar,
        Kernel::ScalarFma,
    ];

    /// Whether this CPU can run the kernel.
    pub fn is_supported(self) -> bool {
        match self {
            Kernel::Auto | Kernel::Portable | Kernel::Scalar | Kernel::ScalarFma => true,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(target_arch = "x86_64")]
            Kernel::Sse2 => true,
            #[cfg(not(target_arch = "x86_64"))]
            Kernel::Avx512 | Kernel::Avx2 | Kernel::Sse2 => false,
        }
    }

    /// The concrete kernel `Auto` stands for on this CPU (others map to themselves).
    pub fn resolve(self) -> Kernel {
        if self != Kernel::Auto {
            return self;
        }
        [Kernel::Avx512, Kernel::Avx2, Kernel::Sse2]
            .into_iter()
            .find(|k| k.is_supported())
            .unwrap_or(Kernel::Portable)
    }

    /// Every kernel this CPU supports.
    pub fn available() -> Vec<Kernel> {
        Kernel::ALL
            .into_iter()
            .filter(|k| k.is_supported())
            .collect()
    }

    /// Short name, e.g. `"avx512x8"` (instruction set and lanes per vector).
    pub fn name(self) -> &'static str {
        match self.resolve() {
            Kernel::Avx512 => "avx512x8",
            Kernel::Avx2 => "avx2x4",
            Kernel::Sse2 => "sse2x2",
            Kernel::Portable => "portablex4",
            Kernel::Scalar => "scalar",
            Kernel::ScalarFma => "scalar-fma",
            Kernel::Auto => unreachable!("resolve() never returns Auto"),
        }
    }

    /// Lanes per vector.
    pub fn lanes(self) -> usize {
        match self.resolve() {
            Kernel::Avx512 => 8,
            Kernel::Avx2 | Kernel::Portable => 4,
            Kernel::Sse2 => 2,
            _ => 1,
        }
    }

    /// Lanes in flight per thread in [`sweep_rk4`] (vectors per group × lanes per vector).
    pub fn rk4_batch(self) -> usize {
        self.lanes() * self.vectors(Method::Rk4)
    }

    /// Lanes in flight per thread in [`sweep_dp5`].
    pub fn dp5_batch(self) -> usize {
        self.lanes() * self.vectors(Method::Dp5)
    }

    /// Vectors interleaved per group (to hide the FMA latency), per method.
    fn vectors(self, method: Method) -> usize {
        match (self.resolve(), method) {
            (Kernel::Avx512, Method::Rk4) => x86v::AVX512_RK4,
            (Kernel::Avx512, Method::Dp5) => x86v::AVX512_DP5_MULTI * x86v::AVX512_DP5_GROUPS,
            (Kernel::Avx2, Method::Rk4) => x86v::AVX2_RK4,
            (Kernel::Avx2 | Kernel::Sse2, _) => 4,
            (Kernel::Portable, _) => 2,
            _ => 1,
        }
    }
}

/// Group sizes of the AVX-512 kernels (measured on the BIF workload: RK4 with 4, 5, 6 vectors
/// ran in 0.106, 0.101, 0.102 s; DP5 with 4 interleaved, 2 × 2 and 2 × 3 in 1.08, 0.95-1.03,
/// 0.98 s).
mod x86v {
    /// Vectors per RK4 group.
    pub(super) const AVX512_RK4: usize = 5;
    /// DP5: vectors interleaved per attempt (`Multi`), and attempts per group.
    pub(super) const AVX512_DP5_MULTI: usize = 2;
    pub(super) const AVX512_DP5_GROUPS: usize = 2;
    /// Vectors per RK4 group on AVX2 (16 ymm registers). Measured on BIF B on the AMD EPYC of
    /// `BENCHMARKS.md` (FMA latency 5 cycles, one step's dependency chain about 68 cycles, so 6
    /// vectors would be needed to reach the FMA-pipe bound): 3, 4, 5, 6 vectors and 2 × 2 or
    /// 4 × 1 interleaved (`Multi`) ran in 0.33, 0.25-0.26, 0.29, 0.45, 0.25-0.26, 0.27 s; no
    /// register allocation at 4 vectors measured faster (not even a spill-free hand-written one).
    pub(super) const AVX2_RK4: usize = 4;
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Method {
    Rk4,
    Dp5,
}

/// What ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct KernelInfo {
    /// The concrete kernel.
    pub kernel: Kernel,
    /// Its name, e.g. `"avx512x8"`.
    pub name: &'static str,
    /// Lanes per vector.
    pub lanes: usize,
    /// Lanes in flight per thread (vectors per group × lanes).
    pub batch: usize,
    /// Parallel chunks the points were split into.
    pub chunks: usize,
    /// Rayon threads available.
    pub threads: usize,
}

/// Why a sweep could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum KernelError {
    /// An option is out of range.
    #[error("invalid kernel option: {0}")]
    InvalidOption(String),
    /// `out` does not have one slot per point.
    #[error("output has {out} slots for {points} points; pass one PointResult per point")]
    OutputLength {
        /// Number of points.
        points: usize,
        /// Number of output slots.
        out: usize,
    },
    /// [`Starts::Each`] does not have one state per point.
    #[error("{starts} initial states for {points} points; pass one state per point")]
    StartsLength {
        /// Number of points.
        points: usize,
        /// Number of initial states.
        starts: usize,
    },
    /// The requested kernel needs an instruction set this CPU lacks.
    #[error("kernel {0:?} is not supported on this CPU; use Kernel::Auto")]
    Unsupported(Kernel),
}

/// Integrates every point with lane-batched RK4 on the best kernel of this CPU, in parallel
/// over chunks (rayon, deterministic). `out[i]` receives the result of `points[i]`.
pub fn sweep_rk4(
    points: &[DuffingPoint],
    x0: [f64; 2],
    opts: &Rk4Options,
    out: &mut [PointResult],
) -> Result<KernelInfo, KernelError> {
    sweep_rk4_with(Kernel::Auto, points, x0, opts, out)
}

/// [`sweep_rk4`] on a chosen kernel.
pub fn sweep_rk4_with(
    kernel: Kernel,
    points: &[DuffingPoint],
    x0: [f64; 2],
    opts: &Rk4Options,
    out: &mut [PointResult],
) -> Result<KernelInfo, KernelError> {
    sweep_rk4_from(kernel, points, Starts::Same(x0), opts, out)
}

/// [`sweep_rk4_with`] with the initial state of each point given by `x0` ([`Starts::Each`]:
/// one call fills the lanes with points from different states, e.g. the initial states of a
/// basin grid at one parameter point). Each point's result is the one a call with its state
/// alone gives, bit for bit.
pub fn sweep_rk4_from(
    kernel: Kernel,
    points: &[DuffingPoint],
    x0: Starts<'_>,
    opts: &Rk4Options,
    out: &mut [PointResult],
) -> Result<KernelInfo, KernelError> {
    opts.validate()?;
    x0.check(points.len())?;
    let (k, info, chunk) = prepare(kernel, Method::Rk4, points.len(), out.len(), opts.chunk, 2)?;
    let table = rk4::CosTable::new(opts.steps_per_period);
    points
        .par_chunks(chunk)
        .zip(out.par_chunks_mut(chunk))
        .enumerate()
        .for_each(|(c, (p, o))| {
            let job = rk4::Rk4Job {
                points: p,
                out: o,
                x0: x0.chunk(c * chunk, p.len()),
                opts,
                table: &table,
            };
            dispatch::run_rk4(k, job);
        });
    Ok(info)
}

/// Integrates every point with lane-batched Dormand–Prince 5(4) on the best kernel of this
/// CPU, in parallel over chunks (rayon, deterministic). `out[i]` receives `points[i]`.
pub fn sweep_dp5(
    points: &[DuffingPoint],
    x0: [f64; 2],
    opts: &Dp5Options,
    out: &mut [PointResult],
) -> Result<KernelInfo, KernelError> {
    sweep_dp5_with(Kernel::Auto, points, x0, opts, out)
}

/// [`sweep_dp5`] on a chosen kernel.
pub fn sweep_dp5_with(
    kernel: Kernel,
    points: &[DuffingPoint],
    x0: [f64; 2],
    opts: &Dp5Options,
    out: &mut [PointResult],
) -> Result<KernelInfo, KernelError> {
    sweep_dp5_from(kernel, points, Starts::Same(x0), opts, out)
}

/// [`sweep_dp5_with`] with the initial state of each point given by `x0` (see
/// [`sweep_rk4_from`]).
pub fn sweep_dp5_from(
    kernel: Kernel,
    points: &[DuffingPoint],
    x0: Starts<'_>,
    opts: &Dp5Options,
    out: &mut [PointResult],
) -> Result<KernelInfo, KernelError> {
    opts.validate()?;
    x0.check(points.len())?;
    let (k, info, chunk) = prepare(kernel, Method::Dp5, points.len(), out.len(), opts.chunk, 8)?;
    points
        .par_chunks(chunk)
        .zip(out.par_chunks_mut(chunk))
        .enumerate()
        .for_each(|(c, (p, o))| {
            let job = dp5::Dp5Job {
                points: p,
                out: o,
                x0: x0.chunk(c * chunk, p.len()),
                opts,
            };
            dispatch::run_dp5(k, job);
        });
    Ok(info)
}

/// The initial states `[y, y']` of a kernel call's points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Starts<'a> {
    /// Every point from this state.
    Same([f64; 2]),
    /// Point `i` from `states[i]` (one state per point).
    Each(&'a [[f64; 2]]),
}

impl<'a> Starts<'a> {
    /// The state of point `i`.
    #[inline]
    pub(crate) fn at(&self, i: usize) -> [f64; 2] {
        match self {
            Starts::Same(x) => *x,
            Starts::Each(v) => v[i],
        }
    }

    /// The states of the `len` points from point `first` on.
    fn chunk(&self, first: usize, len: usize) -> Starts<'a> {
        match *self {
            Starts::Same(x) => Starts::Same(x),
            Starts::Each(v) => Starts::Each(&v[first..first + len]),
        }
    }

    /// One state per point of `n`.
    fn check(&self, n: usize) -> Result<(), KernelError> {
        match self {
            Starts::Each(v) if v.len() != n => Err(KernelError::StartsLength {
                points: n,
                starts: v.len(),
            }),
            _ => Ok(()),
        }
    }
}

/// Resolves the kernel, checks the lengths, and picks the chunk size.
fn prepare(
    kernel: Kernel,
    method: Method,
    n: usize,
    n_out: usize,
    chunk: usize,
    groups_per_chunk: usize,
) -> Result<(Kernel, KernelInfo, usize), KernelError> {
    if n != n_out {
        return Err(KernelError::OutputLength {
            points: n,
            out: n_out,
        });
    }
    let k = kernel.resolve();
    if !k.is_supported() {
        return Err(KernelError::Unsupported(k));
    }
    let batch = k.lanes() * k.vectors(method);
    let chunk = if chunk == 0 {
        batch * groups_per_chunk
    } else {
        chunk
    };
    let info = KernelInfo {
        kernel: k,
        name: k.name(),
        lanes: k.lanes(),
        batch,
        chunks: n.div_ceil(chunk),
        threads: rayon::current_num_threads(),
    };
    Ok((k, info, chunk.max(1)))
}

/// The entry points per kernel. The group sizes here must match [`Kernel::vectors`].
mod dispatch {
    use super::lanes::{Arr, Multi};
    use super::{Kernel, dp5, rk4};

    pub(super) fn run_rk4(k: Kernel, job: rk4::Rk4Job<'_>) {
        match k {
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => {
                // SAFETY: `prepare` checked `is_supported()`, i.e. AVX-512F was detected.
                unsafe { x86::rk4_avx512(job) }
            }
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => {
                // SAFETY: `prepare` checked `is_supported()`: AVX2 and FMA were detected.
                unsafe { x86::rk4_avx2(job) }
            }
            #[cfg(target_arch = "x86_64")]
            Kernel::Sse2 => x86::rk4_sse2(job),
            Kernel::Portable => rk4::run::<Arr<4, true>, 2>(job),
            Kernel::Scalar => rk4::run::<Arr<1, false>, 1>(job),
            Kernel::ScalarFma => rk4::run::<Arr<1, true>, 1>(job),
            _ => unreachable!("kernel {k:?} was resolved and checked by prepare()"),
        }
    }

    pub(super) fn run_dp5(k: Kernel, job: dp5::Dp5Job<'_>) {
        match k {
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 => {
                // SAFETY: `prepare` checked `is_supported()`, i.e. AVX-512F was detected.
                unsafe { x86::dp5_avx512(job) }
            }
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 => {
                // SAFETY: `prepare` checked `is_supported()`: AVX2 and FMA were detected.
                unsafe { x86::dp5_avx2(job) }
            }
            #[cfg(target_arch = "x86_64")]
            Kernel::Sse2 => x86::dp5_sse2(job),
            Kernel::Portable => dp5::run::<Multi<Arr<4, true>, 2>, 1>(job),
            Kernel::Scalar => dp5::run::<Arr<1, false>, 1>(job),
            Kernel::ScalarFma => dp5::run::<Arr<1, true>, 1>(job),
            _ => unreachable!("kernel {k:?} was resolved and checked by prepare()"),
        }
    }

    /// The x86 entry points: each compiles the generic kernel with its instruction set
    /// enabled (`#[target_feature]`); the lane methods are `#[inline(always)]` into them.
    #[cfg(target_arch = "x86_64")]
    mod x86 {
        use super::super::lanes::{Avx2, Avx512, Multi, Sse2};
        use super::super::x86v;
        use super::{dp5, rk4};

        #[target_feature(enable = "avx512f")]
        pub(super) fn rk4_avx512(job: rk4::Rk4Job<'_>) {
            rk4::run::<Avx512, { x86v::AVX512_RK4 }>(job)
        }
        #[target_feature(enable = "avx2,fma")]
        pub(super) fn rk4_avx2(job: rk4::Rk4Job<'_>) {
            rk4::run::<Avx2, { x86v::AVX2_RK4 }>(job)
        }
        pub(super) fn rk4_sse2(job: rk4::Rk4Job<'_>) {
            rk4::run::<Sse2, 4>(job)
        }
        #[target_feature(enable = "avx512f")]
        pub(super) fn dp5_avx512(job: dp5::Dp5Job<'_>) {
            dp5::run::<Multi<Avx512, { x86v::AVX512_DP5_MULTI }>, { x86v::AVX512_DP5_GROUPS }>(job)
        }
        #[target_feature(enable = "avx2,fma")]
        pub(super) fn dp5_avx2(job: dp5::Dp5Job<'_>) {
            dp5::run::<Multi<Avx2, 2>, 2>(job)
        }
        pub(super) fn dp5_sse2(job: dp5::Dp5Job<'_>) {
            dp5::run::<Multi<Sse2, 2>, 2>(job)
        }
    }
}
