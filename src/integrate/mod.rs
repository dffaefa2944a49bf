//! Explicit Runge–Kutta integrators for small fixed-size systems.
//!
//! The pieces are kept apart, as in diffsol and argmin:
//! - the *problem* is any [`OdeSystem`] (`x' = f(t, x)` on `SVector<f64, N>`);
//! - a *method* is a [`Stepper`]: it owns its stage buffers (allocated once, on the stack),
//!   takes one accepted step at a time and offers dense output over the last step;
//! - an *observer* ([`Observer`]) sees every accepted step, samples the dense output where it
//!   wants (output times, stroboscopic times `t_n = 2πn/Ω`, extrema) and may stop the run;
//! - the *driver* [`integrate`] runs the loop, enforces the step limit and detects divergence.
//!
//! Everything is generic over the system and the method, so the inner loop is monomorphized:
//! no `dyn`, no allocation per step.
//!
//! Methods: [`Rk4`] (classic, fixed step), [`Dopri5`] (Dormand–Prince 5(4), PI step control,
//! FSAL, 4th-order dense output) and [`Dop853`] (Dormand–Prince 8(5,3), high accuracy).

mod dop853;
mod dopri5;
mod method;
mod observers;
mod rk4;
#[cfg(test)]
mod time_term_tests;

pub use dop853::Dop853;
pub use dopri5::Dopri5;
pub use method::Method;
pub use observers::Sampler;
pub use rk4::Rk4;

use nalgebra::SVector;
use std::fmt;
use std::ops::ControlFlow;

/// A state vector of `N` components.
pub type State<const N: usize> = SVector<f64, N>;

/// A first-order system `x' = f(t, x)`.
///
/// Implementations must not allocate: they are called several times per step.
///
/// A system whose dependence on `t` goes through one number computed from `t` alone (Eq 17's
/// `cos Ωt`, a wave moment `F(t)`) can say so with [`OdeSystem::time_term`] and
/// [`OdeSystem::rhs_with_time_term`]: the methods evaluate the term once per distinct stage
/// time (RK4's stages 2 and 3 share `t + h/2`, and its stage 4 and the next step's first stage
/// share `t + h`; the last two stages of DOPRI5 and of DOP853 share `t + h`), which saves a
/// cosine per repeated time and changes no bit of the results.
pub trait OdeSystem<const N: usize> {
    /// The right-hand side `f(t, x)`.
    fn rhs(&self, t: f64, x: &State<N>) -> State<N>;

    /// The part of `f` that depends on `t` only, as one number (default: `t` itself, unused).
    #[inline(always)]
    fn time_term(&self, t: f64) -> f64 {
        t
    }

    /// `f(t, x)` from `term = self.time_term(t)`. Must equal [`OdeSystem::rhs`] bit for bit
    /// (default: `self.rhs(t, x)`, ignoring `term`).
    #[inline(always)]
    fn rhs_with_time_term(&self, t: f64, term: f64, x: &State<N>) -> State<N> {
        let _ = term;
        self.rhs(t, x)
    }
}

impl<const N: usize, T: OdeSystem<N> + ?Sized> OdeSystem<N> for &T {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &State<N>) -> State<N> {
        (**self).rhs(t, x)
    }
    #[inline(always)]
    fn time_term(&self, t: f64) -> f64 {
        (**self).time_term(t)
    }
    #[inline(always)]
    fn rhs_with_time_term(&self, t: f64, term: f64, x: &State<N>) -> State<N> {
        (**self).rhs_with_time_term(t, term, x)
    }
}

/// Work counters of one integration.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct Stats {
    /// Evaluations of the right-hand side.
    pub rhs_evals: u64,
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps (always 0 for fixed-step methods).
    pub rejected: u64,
}

impl Stats {
    /// Adds the counters of `other` to `self`.
    pub fn add(&mut self, other: &Stats) {
        self.rhs_evals += other.rhs_evals;
        self.accepted += other.accepted;
        self.rejected += other.rejected;
    }
}

impl fmt::Display for Stats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} RHS evaluations, {} accepted steps, {} rejected steps",
            self.rhs_evals, self.accepted, self.rejected
        )
    }
}

/// Why an integration stopped before its end time.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    /// The adaptive step size fell below `h_min`.
    #[error(
        "step size {h:.3e} fell below the minimum at t = {t}; the problem is too stiff or \
         singular here: loosen rtol/atol or lower h_min"
    )]
    StepSizeUnderflow {
        /// Time at which it happened.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// More than `max_steps` steps (accepted + rejected) were needed.
    #[error(
        "step limit of {max_steps} steps reached at t = {t} (last step size {h:.3e}); \
         raise max_steps or shorten the time span"
    )]
    MaxStepsExceeded {
        /// Time at which it happened.
        t: f64,
        /// The last step size.
        h: f64,
        /// The limit that was reached.
        max_steps: u64,
    },
    /// The state became non-finite or grew beyond the divergence bound.
    #[error(
        "trajectory diverged at t = {t}: |x| = {norm:.3e} exceeds the bound {bound:.3e} \
         (or is not finite)"
    )]
    Diverged {
        /// Time of the first step whose end state was out of bounds.
        t: f64,
        /// Max-norm of the offending state (may be NaN or inf).
        norm: f64,
        /// The bound that was exceeded.
        bound: f64,
    },
    /// An invalid option (non-positive step, tolerance, ...). Checked before any work.
    #[error("invalid integrator option: {0}")]
    InvalidOption(String),
}

/// One explicit Runge–Kutta method, stepping a system it does not own.
///
/// The usual life cycle: [`Stepper::init`] once, then [`Stepper::step`] until the end time.
/// After each step, [`Stepper::t_prev`]..=[`Stepper::t`] is the last step and
/// [`Stepper::dense`] evaluates the solution anywhere in it.
pub trait Stepper<const N: usize> {
    /// Short name for reports (`"rk4"`, `"dopri5"`, `"dop853"`).
    fn name(&self) -> &'static str;

    /// Starts at `(t0, x0)`, resets the counters, and picks the first step size.
    fn init<S: OdeSystem<N>>(&mut self, sys: &S, t0: f64, x0: &State<N>);

    /// Takes one accepted step that ends at or before `t_stop` (ending exactly at `t_stop` when
    /// the step would pass it). Clamping to `t_stop` must not shrink the step size the method
    /// proposes for the following step. Requires `t_stop > self.t()`.
    fn step<S: OdeSystem<N>>(&mut self, sys: &S, t_stop: f64) -> Result<(), IntegrationError>;

    /// Current time (end of the last step).
    fn t(&self) -> f64;
    /// Current state.
    fn x(&self) -> &State<N>;
    /// Start of the last step.
    fn t_prev(&self) -> f64;
    /// State at the start of the last step.
    fn x_prev(&self) -> &State<N>;
    /// Derivative `f(t, x)` at the end of the last step (for event location).
    fn dx(&self) -> &State<N>;
    /// Derivative at the start of the last step.
    fn dx_prev(&self) -> &State<N>;
    /// The solution at `t` within the last step `[t_prev, t]`.
    fn dense(&self, t: f64) -> State<N>;
    /// Step size the method will try next.
    fn h(&self) -> f64;
    /// Replaces the current state by `x`, with `dx = f(t, x)`, at the current time, keeping the
    /// step-size proposal and the controller's history, so that the run goes on as if it had
    /// reached `x`. For changes of variables that leave the rest of the state alone, such as
    /// re-orthonormalising the tangent vectors of [`crate::lyapunov`]. The last step's dense
    /// output is no longer valid afterwards.
    fn set_state(&mut self, x: &State<N>, dx: &State<N>);
    /// Work done since [`Stepper::init`].
    fn stats(&self) -> Stats;
}

/// Cubic Hermite interpolation on `[t0, t1]` from values and derivatives at both ends.
///
/// Third-order accurate (local error `O(h^4)`); used for RK4's dense output and for event
/// location.
#[inline]
pub fn hermite<const N: usize>(
    t0: f64,
    x0: &State<N>,
    f0: &State<N>,
    t1: f64,
    x1: &State<N>,
    f1: &State<N>,
    t: f64,
) -> State<N> {
    let h = t1 - t0;
    if h == 0.0 {
        return *x1;
    }
    let s = (t - t0) / h;
    let s2 = s * s;
    let s3 = s2 * s;
    let h00 = 2.0 * s3 - 3.0 * s2 + 1.0;
    let h10 = s3 - 2.0 * s2 + s;
    let h01 = -2.0 * s3 + 3.0 * s2;
    let h11 = s3 - s2;
    x0 * h00 + f0 * (h10 * h) + x1 * h01 + f1 * (h11 * h)
}

/// Receives every accepted step and decides what to keep and when to stop.
pub trait Observer<const N: usize> {
    /// The next time at which this observer needs the exact state (`f64::INFINITY` for none).
    /// Every method ends a step there, so the observer sees the method's own solution at that
    /// time rather than an interpolant. For Dormand–Prince this matters: the step result is the
    /// 5th-order solution, whereas the continuous extension is 4th order with an error of the
    /// size of the tolerance, which would dominate stroboscopic (Poincaré) samples.
    fn next_stop(&self) -> f64 {
        f64::INFINITY
    }

    /// Called once with the initial state.
    fn start(&mut self, _t0: f64, _x0: &State<N>) {}

    /// Called after each accepted step; `stepper.dense(t)` is valid on
    /// `[stepper.t_prev(), stepper.t()]`. Return `ControlFlow::Break(())` to stop early.
    fn on_step<St: Stepper<N>>(&mut self, stepper: &St) -> ControlFlow<()>;
}

/// An observer that keeps nothing.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoObserver;

impl<const N: usize> Observer<N> for NoObserver {
    fn on_step<St: Stepper<N>>(&mut self, _stepper: &St) -> ControlFlow<()> {
        ControlFlow::Continue(())
    }
}

/// Limits that the driver enforces.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveOptions {
    /// Maximum number of steps (accepted + rejected). Default 10^8.
    pub max_steps: u64,
    /// The run is declared diverged when the max-norm of the state exceeds this. Default 1e8.
    pub divergence_bound: f64,
}

impl Default for DriveOptions {
    fn default() -> Self {
        Self {
            max_steps: 100_000_000,
            divergence_bound: 1e8,
        }
    }
}

/// How an integration ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Finish {
    /// The end time was reached.
    EndReached,
    /// The observer asked to stop.
    ObserverStopped,
}

/// Integrates `sys` from `(t0, x0)` to `t_end` with `stepper`, feeding `observer`.
///
/// Returns how the run ended and the work counters. Errors carry the time and step size.
pub fn integrate<const N: usize, S, St, O>(
    sys: &S,
    stepper: &mut St,
    t0: f64,
    x0: &State<N>,
    t_end: f64,
    observer: &mut O,
    opts: &DriveOptions,
) -> Result<(Finish, Stats), IntegrationError>
where
    S: OdeSystem<N>,
    St: Stepper<N>,
    O: Observer<N>,
{
    if !(t_end.is_finite() && t0.is_finite() && t_end >= t0) {
        return Err(IntegrationError::InvalidOption(format!(
            "time span [{t0}, {t_end}] must be finite and non-decreasing"
        )));
    }
    check_finite(t0, x0, opts.divergence_bound)?;
    stepper.init(sys, t0, x0);
    observer.start(t0, x0);
    while stepper.t() < t_end {
        let steps = stepper.stats().accepted + stepper.stats().rejected;
        if steps >= opts.max_steps {
            return Err(IntegrationError::MaxStepsExceeded {
                t: stepper.t(),
                h: stepper.h(),
                max_steps: opts.max_steps,
            });
        }
        let mut t_stop = t_end;
        let s = observer.next_stop();
        if s > stepper.t() && s < t_stop {
            t_stop = s;
        }
        stepper.step(sys, t_stop)?;
        check_finite(stepper.t(), stepper.x(), opts.divergence_bound)?;
        if observer.on_step(stepper).is_break() {
            return Ok((Finish::ObserverStopped, stepper.stats()));
        }
    }
    Ok((Finish::EndReached, stepper.stats()))
}

#[inline]
fn check_finite<const N: usize>(t: f64, x: &State<N>, bound: f64) -> Result<(), IntegrationError> {
    let mut norm = 0.0f64;
    for v in x.iter() {
        let a = v.abs();
        if a.is_nan() {
            // A NaN must not be overwritten by a later finite component.
            norm = a;
            break;
        }
        if a > norm {
            norm = a;
        }
    }
    if norm.is_finite() && norm <= bound {
        Ok(())
    } else {
        Err(IntegrationError::Diverged { t, norm, bound })
    }
}

/// Tolerances and limits of the adaptive methods.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveOptions {
    /// Relative tolerance (per component, scaled by max(|x_old|, |x_new|)). Default 1e-9.
    pub rtol: f64,
    /// Absolute tolerance. Default 1e-9.
    pub atol: f64,
    /// First step size; 0 picks one automatically (Hairer's initial-step heuristic). Default 0.
    pub h0: f64,
    /// Largest step size. Default infinity.
    pub h_max: f64,
    /// Smallest step size before [`IntegrationError::StepSizeUnderflow`]. Default 1e-14.
    pub h_min: f64,
    /// Safety factor of the step-size controller. Default 0.9.
    pub safety: f64,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-9,
            atol: 1e-9,
            h0: 0.0,
            h_max: f64::INFINITY,
            h_min: 1e-14,
            safety: 0.9,
        }
    }
}

impl AdaptiveOptions {
    /// Checks that every option is finite and in range.
    pub fn validate(&self) -> Result<(), IntegrationError> {
        let bad = |what: &str, v: f64| {
            Err(IntegrationError::InvalidOption(format!(
                "{what} = {v} is out of range"
            )))
        };
        if !(self.rtol.is_finite() && self.rtol > 0.0) {
            return bad("rtol (must be > 0)", self.rtol);
        }
        if !(self.atol.is_finite() && self.atol > 0.0) {
            return bad("atol (must be > 0)", self.atol);
        }
        if !(self.h0.is_finite() && self.h0 >= 0.0) {
            return bad("h0 (must be >= 0)", self.h0);
        }
        if !(self.h_max > 0.0) {
            return bad("h_max (must be > 0)", self.h_max);
        }
        if !(self.h_min.is_finite() && self.h_min > 0.0 && self.h_min < self.h_max) {
            return bad("h_min (must be > 0 and < h_max)", self.h_min);
        }
        if !(self.safety > 0.0 && self.safety < 1.0) {
            return bad("safety (must be in (0, 1))", self.safety);
        }
        Ok(())
    }
}

/// The common start of the adaptive methods: `f(t0, x0)`, the work counters (that evaluation
/// plus those of the automatic first step) and the first step size — `opts.h0` (capped by
/// `h_max`) when given, else [`initial_step`] for an error estimate of `O(h^(order + 1))`.
pub(crate) fn adaptive_start<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    x0: &State<N>,
    opts: &AdaptiveOptions,
    order: f64,
    controlled: usize,
) -> (State<N>, f64, Stats) {
    let f = sys.rhs(t0, x0);
    let mut stats = Stats {
        rhs_evals: 1,
        ..Stats::default()
    };
    let h = if opts.h0 > 0.0 {
        opts.h0.min(opts.h_max)
    } else {
        initial_step_of(
            sys,
            t0,
            x0,
            &f,
            order,
            opts,
            controlled,
            &mut stats.rhs_evals,
        )
    };
    (f, h, stats)
}

/// Hairer's automatic initial step size (Hairer, Nørsett & Wanner, Sec. II.4) for a method whose
/// error estimate is `O(h^(order + 1))` (`order` = 4 for DOPRI5, 7 for DOP853, as in Hairer's
/// codes).
pub(crate) fn initial_step<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    x0: &State<N>,
    f0: &State<N>,
    order: f64,
    opts: &AdaptiveOptions,
    evals: &mut u64,
) -> f64 {
    initial_step_of(sys, t0, x0, f0, order, opts, N, evals)
}

/// [`initial_step`] with its norms over the first `controlled` components only (see
/// [`Dopri5::controlling`]).
#[allow(clippy::too_many_arguments)]
fn initial_step_of<const N: usize, S: OdeSystem<N>>(
    sys: &S,
    t0: f64,
    x0: &State<N>,
    f0: &State<N>,
    order: f64,
    opts: &AdaptiveOptions,
    controlled: usize,
    evals: &mut u64,
) -> f64 {
    let sc = |x: f64| opts.atol + opts.rtol * x.abs();
    let mut d0 = 0.0;
    let mut d1 = 0.0;
    for i in 0..controlled {
        let s = sc(x0[i]);
        d0 += (x0[i] / s).powi(2);
        d1 += (f0[i] / s).powi(2);
    }
    let n = controlled as f64;
    d0 = (d0 / n).sqrt();
    d1 = (d1 / n).sqrt();
    let mut h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    h0 = h0.min(opts.h_max);
    let x1 = x0 + f0 * h0;
    let f1 = sys.rhs(t0 + h0, &x1);
    *evals += 1;
    let mut d2 = 0.0;
    for i in 0..controlled {
        d2 += ((f1[i] - f0[i]) / sc(x0[i])).powi(2);
    }
    d2 = (d2 / n).sqrt() / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(1.0 / (order + 1.0))
    };
    (100.0 * h0).min(h1).min(opts.h_max).max(opts.h_min)
}
