//! One point of a sweep: integrate a forced 2-D model through its transient, then record the
//! Poincaré points, the response amplitude, the mean and the period.
//!
//! A point is a pure function of `(model, initial state, options)`: nothing else is read, so
//! points can be computed in any order, on any thread, or many at once, with identical results.
//!
//! The state is `x = [y, y']` (all models of [`crate::models`] are written this way), so the
//! right-hand side gives `y'` and `y''` at every step end. The recorded window is
//! `t ∈ [N_tr T, (N_tr + N_rec) T]`, `T = 2π/Ω`, and on it:
//! - the Poincaré points are `(y(t_n), y'(t_n))` at `t_n = n T`, `n = N_tr + 1 ..= N_tr + N_rec`;
//! - the amplitude is `(max y − min y)/2` over the window, from the window's end values and the
//!   extrema located inside the steps (see [`super::observe::locate_extremum`]), not from samples;
//! - the mean is `(1/(N_rec T)) ∫ y dt`, integrated step by step with the quintic Hermite
//!   interpolant (see [`super::observe::hermite5_integral`]);
//! - `max_abs_ydot` is the largest `|y'|` over the window, from its end values and the extrema
//!   of `y'` located inside the steps where `y''` changes sign (see
//!   [`super::observe::locate_ydot_extremum`]);
//! - the period comes from [`crate::analysis::period::detect_period`] on the Poincaré points.

use super::observe::{Window, response};
use super::run::BatchSolver;
use crate::analysis::period::{PeriodOptions, Periodicity};
use crate::integrate::{
    DriveOptions, IntegrationError, NoObserver, Observer, OdeSystem, Rk4, Sampler, State, Stats,
    Stepper, integrate,
};
use crate::models::Forced;
use std::marker::PhantomData;
use std::ops::ControlFlow;

/// What to integrate and record at each point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointOptions {
    /// Forcing periods integrated and discarded before recording (`N_tr ≥ 1`). Default 500.
    pub transient_periods: u32,
    /// Forcing periods recorded (`N_rec ≥ 2`, and `≥ 2 p_max`). Default 200.
    pub record_periods: u32,
    /// Period detection (largest period, relative tolerance). Default p_max 16, rtol 1e-6.
    pub period: PeriodOptions,
    /// Step limit and divergence bound. Default 10^8 steps, |x| ≤ 1e8.
    pub drive: DriveOptions,
}

impl Default for PointOptions {
    fn default() -> Self {
        Self {
            transient_periods: 500,
            record_periods: 200,
            period: PeriodOptions::default(),
            drive: DriveOptions::default(),
        }
    }
}

/// Why [`PointOptions`] are unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PointOptionsError {
    /// `transient_periods = 0`.
    #[error(
        "transient_periods = 0: at least 1 forcing period must be discarded before recording \
         (the paper-style default is 500)"
    )]
    NoTransient,
    /// `record_periods < 2`.
    #[error("record_periods = {0}: at least 2 periods must be recorded (default 200)")]
    TooFewRecorded(u32),
    /// `record_periods < 2 p_max`.
    #[error(
        "record_periods = {record} cannot show a period up to p_max = {p_max} twice; raise \
         record_periods to at least {need} or lower p_max"
    )]
    RecordShorterThanPmax {
        /// Recorded periods.
        record: u32,
        /// Largest period.
        p_max: usize,
        /// What is needed.
        need: usize,
    },
    /// Invalid period options.
    #[error(transparent)]
    Period(#[from] crate::analysis::period::PeriodError),
    /// Invalid drive options.
    #[error(
        "max_steps must be >= 1 and divergence_bound finite and > 0 (got {max_steps}, {bound})"
    )]
    Drive {
        /// max_steps.
        max_steps: u64,
        /// divergence_bound.
        bound: f64,
    },
}

impl PointOptions {
    /// Checks the options (before any work).
    pub fn validate(&self) -> Result<(), PointOptionsError> {
        if self.transient_periods == 0 {
            return Err(PointOptionsError::NoTransient);
        }
        if self.record_periods < 2 {
            return Err(PointOptionsError::TooFewRecorded(self.record_periods));
        }
        self.period.validate()?;
        let need = 2 * self.period.p_max;
        if (self.record_periods as usize) < need {
            return Err(PointOptionsError::RecordShorterThanPmax {
                record: self.record_periods,
                p_max: self.period.p_max,
                need,
            });
        }
        let b = self.drive.divergence_bound;
        if self.drive.max_steps == 0 || !(b.is_finite() && b > 0.0) {
            return Err(PointOptionsError::Drive {
                max_steps: self.drive.max_steps,
                bound: b,
            });
        }
        Ok(())
    }
}

/// The recorded response at one point.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// `(y(t_n), y'(t_n))` for the `N_rec` recorded periods, in time order.
    pub poincare: Vec<[f64; 2]>,
    /// `(max y − min y)/2` over the recorded window.
    pub amplitude: f64,
    /// Time average of `y` over the recorded window.
    pub mean: f64,
    /// `max |y'|` over the recorded window: the window's end values and the extrema of `y'`
    /// located inside the steps where `y''` changes sign (see [`super::observe::locate_ydot_extremum`]).
    pub max_abs_ydot: f64,
    /// Detected period of the Poincaré points.
    pub periodicity: Periodicity,
    /// The state at the end of the window (phase 0 of the forcing); the next point of a
    /// forward/backward sweep starts here.
    pub final_state: State<2>,
    /// The Lyapunov exponents over the recorded window, when the sweep computes them
    /// ([`super::WithLyapunov`]).
    pub lyapunov: Option<crate::lyapunov::Exponents>,
}

impl Response {
    /// The point's regime from its period and exponents ([`crate::lyapunov::Regime::classify`]).
    pub fn regime(&self) -> crate::lyapunov::Regime {
        crate::lyapunov::Regime::classify(self.periodicity.period(), self.lyapunov.as_ref())
    }
}

/// Why a point has no model (a [`PointError::Model`]): what a model factory of
/// [`super::run()`] or a batch solver reports for one grid value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ModelError {
    /// The family has no model at this value (the ship's chain fails, no ship, no Ω).
    #[error(transparent)]
    Family(#[from] super::FamilyError),
    /// The swept parameter is not a coefficient of Eq 17.
    #[error(transparent)]
    NotEq17(#[from] super::NotAnEq17Parameter),
    /// The forcing frequency Ω of the model is not finite and positive.
    #[error("forcing frequency Omega = {0} must be finite and > 0")]
    Omega(f64),
    /// The forcing period of the model is not finite and positive.
    #[error("forcing period {0} must be finite and > 0")]
    ForcingPeriod(f64),
    /// The integrator could not be built for the model (e.g. its options).
    #[error(transparent)]
    Stepper(IntegrationError),
    /// A reason given as text: by a layer above the sweep (an ensemble member's simulation), or
    /// read back from the journal of an earlier run, which keeps a failure's message only.
    #[error("{0}")]
    Message(String),
}

/// Why a point has no response.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PointError {
    /// The model (or the stepper) could not be built for this parameter value.
    #[error("invalid model at this point: {0}")]
    Model(#[from] ModelError),
    /// The integration failed or diverged.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// The Lyapunov exponents could not be computed (tangent overflow or collapse, or the
    /// variational integration failed).
    #[error("Lyapunov exponents: {0}")]
    Lyapunov(crate::lyapunov::LyapunovError),
    /// No batch solver has run the point (the state of a [`PointResult::default`]).
    #[error("the point was not computed")]
    NotRun,
}

impl PointError {
    /// A one-word status for tables: `"diverged"` for [`IntegrationError::Diverged`], else
    /// `"failed"`.
    pub fn status(&self) -> &'static str {
        match self {
            PointError::Integration(IntegrationError::Diverged { .. })
            | PointError::Lyapunov(crate::lyapunov::LyapunovError::Integration(
                IntegrationError::Diverged { .. },
            ))
            | PointError::Lyapunov(crate::lyapunov::LyapunovError::TangentOverflow { .. }) => {
                "diverged"
            }
            _ => "failed",
        }
    }
}

/// The outcome of one point, with the work done (also for a failed point: the work up to the
/// failure).
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// Work counters (transient and record together).
    pub stats: Stats,
    /// The response, or why there is none.
    pub outcome: Result<Response, PointError>,
}

impl Default for PointResult {
    /// A point not computed yet ([`PointError::NotRun`]).
    fn default() -> Self {
        Self::failed(PointError::NotRun)
    }
}

impl PointResult {
    /// A failure before any work.
    pub fn failed(err: PointError) -> Self {
        Self {
            stats: Stats::default(),
            outcome: Err(err),
        }
    }

    /// `"ok"`, `"diverged"` or `"failed"`.
    pub fn status(&self) -> &'static str {
        match &self.outcome {
            Ok(_) => "ok",
            Err(e) => e.status(),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The generic path: any Stepper, through the integrate driver and observers.

/// The reference [`BatchSolver`] for any [`Stepper`] made by a factory from the model (so that, e.g., an
/// RK4 step can be aligned to the model's forcing period).
///
/// The transient and the record are two runs of [`integrate`]; the second starts exactly at
/// `t = N_tr T`, so no step straddles the window's start. Poincaré points come from a
/// [`Sampler`] (every method ends a step at each sample time), extrema and the mean from each
/// step's end data.
pub struct StepperSolver<F, St> {
    make: F,
    name: &'static str,
    _st: PhantomData<fn() -> St>,
}

impl<F, St> StepperSolver<F, St> {
    /// A solver whose stepper for each point is `make(&model)`; `name` names the method.
    pub fn new(name: &'static str, make: F) -> Self {
        Self {
            make,
            name,
            _st: PhantomData,
        }
    }
}

/// RK4 with `steps` steps per forcing period of the model (`h = T/steps`), through the generic
/// driver. [`ReferenceRk4`] computes the same thing faster.
pub fn rk4_aligned<M: Forced>(
    steps: usize,
) -> StepperSolver<impl Fn(&M) -> Result<Rk4<2>, IntegrationError> + Sync, Rk4<2>> {
    StepperSolver::new("rk4", move |m: &M| {
        Rk4::new(m.forcing_period() / steps as f64)
    })
}

/// Feeds every step of the record run to a [`Window`] and the Poincaré sampler.
struct RecordObserver {
    sampler: Sampler<2>,
    window: Window,
}

impl Observer<2> for RecordObserver {
    fn next_stop(&self) -> f64 {
        self.sampler.next_stop()
    }
    fn start(&mut self, t0: f64, x0: &State<2>) {
        self.sampler.start(t0, x0);
    }
    fn on_step<St: Stepper<2>>(&mut self, st: &St) -> ControlFlow<()> {
        let (x0, f0, x1, f1) = (st.x_prev(), st.dx_prev(), st.x(), st.dx());
        let h = st.t() - st.t_prev();
        self.window
            .step(h, x0[0], x0[1], f0[1], x1[0], x1[1], f1[1]);
        self.sampler.on_step(st)
    }
}

impl<M, St, F> BatchSolver<M> for StepperSolver<F, St>
where
    M: OdeSystem<2> + Forced + Sync,
    St: Stepper<2>,
    F: Fn(&M) -> Result<St, IntegrationError> + Sync,
{
    fn kernel(&self) -> &'static str {
        "reference"
    }

    fn chunk_len(&self) -> usize {
        1
    }

    fn solve(&self, models: &[M], x0: &State<2>, opts: &PointOptions) -> Vec<PointResult> {
        models.iter().map(|m| self.point(m, x0, opts)).collect()
    }
}

impl<F, St> StepperSolver<F, St> {
    /// The integration method's name (`"rk4"`, `"dopri5"`, ...).
    pub fn method(&self) -> &'static str {
        self.name
    }

    /// One point.
    fn point<M>(&self, model: &M, x0: &State<2>, opts: &PointOptions) -> PointResult
    where
        M: OdeSystem<2> + Forced,
        St: Stepper<2>,
        F: Fn(&M) -> Result<St, IntegrationError>,
    {
        let mut st = match (self.make)(model) {
            Ok(s) => s,
            Err(e) => return PointResult::failed(ModelError::Stepper(e).into()),
        };
        let period = model.forcing_period();
        let (n_tr, n_rec) = (opts.transient_periods, opts.record_periods);
        let t_rec = n_tr as f64 * period;
        let mut stats = Stats::default();
        let tr = integrate(model, &mut st, 0.0, x0, t_rec, &mut NoObserver, &opts.drive);
        stats.add(&st.stats());
        if let Err(e) = tr {
            return PointResult {
                stats,
                outcome: Err(e.into()),
            };
        }
        let x_rec = *st.x();
        let mut obs = RecordObserver {
            sampler: Sampler::new(t_rec + period, period, n_rec as usize),
            window: Window::new(x_rec[0], x_rec[1]),
        };
        // The window ends at the last sample time exactly (not at a separately rounded
        // (N_tr + N_rec) T, which could leave a step of size 1e-13 after the last sample).
        let t_end = obs.sampler.time(n_rec as usize - 1);
        let mut drive = opts.drive;
        drive.max_steps = drive
            .max_steps
            .saturating_sub(stats.accepted + stats.rejected);
        let rec = integrate(model, &mut st, t_rec, &x_rec, t_end, &mut obs, &drive);
        stats.add(&st.stats());
        if let Err(e) = rec {
            return PointResult {
                stats,
                outcome: Err(e.into()),
            };
        }
        let final_state = *st.x();
        let poincare: Vec<[f64; 2]> = obs
            .sampler
            .samples
            .iter()
            .map(|(_, x)| [x[0], x[1]])
            .collect();
        let window = obs
            .window
            .finish(final_state[0], final_state[1], t_end - t_rec);
        PointResult {
            stats,
            outcome: Ok(response(poincare, window, final_state, &opts.period)),
        }
    }
}

// ---------------------------------------------------------------------------------------------
// The fast path: RK4 aligned to the forcing period with the forcing tabulated.

/// The reference RK4 batch solver: classic RK4 with `steps` steps per forcing period for models
/// that take the forcing value from the caller ([`Forced::rhs_with_cos`]); the path of RK4
/// continuation passes, of `kernel = "reference"`, and of models without a SIMD kernel.
///
/// With `h = T/steps` the stage times of step `k` within a period are `k h`, `k h + h/2` and
/// `(k+1) h`, so `cos(Ω t)` only takes the `2·steps` values `cos(π j / steps)`, the same for
/// every Ω. They are tabulated once, at construction; the loop calls no transcendental
/// function, and the forcing phase never drifts (time is counted in whole periods and step
/// indices, not accumulated). The result equals [`rk4_aligned`]'s to rounding.
///
/// [`BatchSolver::solve`] integrates [`ReferenceRk4::LANES`] points in lockstep, each lane
/// with its own model and step, in plain scalar code: one RK4 step is a chain of four dependent
/// right-hand sides, so a single point leaves most of the core idle, and independent lanes fill
/// it. Every lane does exactly the operations of a single-point run, so a point's result does
/// not depend on the batch it was computed in.
///
/// Divergence is checked once per forcing period (a NaN or infinity persists until then).
#[derive(Debug, Clone)]
pub struct ReferenceRk4 {
    steps: usize,
    /// `cos(π j / steps)` for `j = 0 ..= 2 steps` (the last entry is exactly 1).
    table: Vec<f64>,
}

/// Per-lane state of [`ReferenceRk4`]'s kernel.
struct Lanes<'a, M, const L: usize> {
    m: [&'a M; L],
    h: [f64; L],
    x: [State<2>; L],
    f: [State<2>; L],
    window: [Window; L],
}

impl ReferenceRk4 {
    /// Points integrated together by [`BatchSolver::solve`].
    pub const LANES: usize = 4;

    /// `steps` RK4 steps per forcing period (at least 4).
    pub fn new(steps: usize) -> Result<Self, IntegrationError> {
        if steps < 4 {
            return Err(IntegrationError::InvalidOption(format!(
                "steps per forcing period = {steps} must be at least 4 (200 is typical)"
            )));
        }
        let mut table: Vec<f64> = (0..=2 * steps)
            .map(|j| (std::f64::consts::PI * j as f64 / steps as f64).cos())
            .collect();
        // Exact values at the quarter points, so that symmetric cases stay symmetric.
        table[0] = 1.0;
        table[2 * steps] = 1.0;
        table[steps] = -1.0;
        if steps.is_multiple_of(2) {
            table[steps / 2] = 0.0;
            table[3 * steps / 2] = 0.0;
        }
        Ok(Self { steps, table })
    }

    /// Steps per forcing period.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// One forcing period of every lane from phase 0 to phase 0; with `RECORD` each step is fed
    /// to the lane's window.
    #[inline(always)]
    fn period<M: Forced, const L: usize, const RECORD: bool>(&self, s: &mut Lanes<'_, M, L>) {
        let tab = &self.table[..2 * self.steps + 1];
        let h = s.h;
        let hh = h.map(|h| 0.5 * h);
        let h6 = h.map(|h| h / 6.0);
        let mut x = s.x;
        let mut k1 = s.f;
        let mut k2 = [State::<2>::zeros(); L];
        let mut k3 = [State::<2>::zeros(); L];
        let mut k4 = [State::<2>::zeros(); L];
        let mut xn = [State::<2>::zeros(); L];
        for k in 0..self.steps {
            let cm = tab[2 * k + 1];
            let ce = tab[2 * k + 2];
            for l in 0..L {
                k2[l] = s.m[l].rhs_with_cos(&(x[l] + k1[l] * hh[l]), cm);
            }
            for l in 0..L {
                k3[l] = s.m[l].rhs_with_cos(&(x[l] + k2[l] * hh[l]), cm);
            }
            for l in 0..L {
                k4[l] = s.m[l].rhs_with_cos(&(x[l] + k3[l] * h[l]), ce);
            }
            for l in 0..L {
                xn[l] = x[l] + (k1[l] + (k2[l] + k3[l]) * 2.0 + k4[l]) * h6[l];
            }
            for l in 0..L {
                let fnew = s.m[l].rhs_with_cos(&xn[l], ce);
                if RECORD {
                    s.window[l].step(
                        h[l], x[l][0], x[l][1], k1[l][1], xn[l][0], xn[l][1], fnew[1],
                    );
                }
                k1[l] = fnew;
            }
            x = xn;
        }
        s.x = x;
        s.f = k1;
    }

    /// `L` points in lockstep (some lanes may repeat a model; their results are identical).
    fn solve_lanes<M: Forced, const L: usize>(
        &self,
        m: [&M; L],
        x0: &State<2>,
        opts: &PointOptions,
    ) -> [PointResult; L] {
        let mut done: [Option<PointResult>; L] = std::array::from_fn(|_| None);
        let steps = self.steps as u64;
        let (n_tr, n_rec) = (opts.transient_periods as u64, opts.record_periods as u64);
        let bound = opts.drive.divergence_bound;
        let stats_after = |periods: u64| Stats {
            rhs_evals: 1 + 4 * steps * periods,
            accepted: steps * periods,
            rejected: 0,
        };
        let period: [f64; L] = std::array::from_fn(|l| m[l].forcing_period());
        let mut h = [1.0; L];
        let norm0 = max_norm(x0);
        for l in 0..L {
            let p = period[l];
            if !(p.is_finite() && p > 0.0) {
                done[l] = Some(PointResult::failed(ModelError::ForcingPeriod(p).into()));
                continue;
            }
            h[l] = p / self.steps as f64;
            if !(norm0 <= bound) {
                done[l] = Some(PointResult::failed(
                    IntegrationError::Diverged {
                        t: 0.0,
                        norm: norm0,
                        bound,
                    }
                    .into(),
                ));
            } else if (n_tr + n_rec) * steps > opts.drive.max_steps {
                let max_steps = opts.drive.max_steps;
                done[l] = Some(PointResult {
                    stats: Stats {
                        rhs_evals: 1 + 4 * max_steps,
                        accepted: max_steps,
                        rejected: 0,
                    },
                    outcome: Err(IntegrationError::MaxStepsExceeded {
                        t: max_steps as f64 * h[l],
                        h: h[l],
                        max_steps,
                    }
                    .into()),
                });
            }
        }
        let mut s = Lanes {
            m,
            h,
            x: [*x0; L],
            f: std::array::from_fn(|l| m[l].rhs_with_cos(x0, 1.0)),
            window: [Window::new(0.0, 0.0); L],
        };
        // A failed lane is parked at the rest state (its arithmetic stays finite and cheap);
        // its result is already in `done`.
        let check = |n: u64, s: &mut Lanes<'_, M, L>, done: &mut [Option<PointResult>; L]| {
            for l in 0..L {
                if done[l].is_some() {
                    s.x[l] = State::zeros();
                    s.f[l] = State::zeros();
                    continue;
                }
                let norm = max_norm(&s.x[l]);
                if !(norm <= bound) {
                    done[l] = Some(PointResult {
                        stats: stats_after(n),
                        outcome: Err(IntegrationError::Diverged {
                            t: n as f64 * period[l],
                            norm,
                            bound,
                        }
                        .into()),
                    });
                    s.x[l] = State::zeros();
                    s.f[l] = State::zeros();
                }
            }
        };
        check(0, &mut s, &mut done);
        for n in 1..=n_tr {
            self.period::<M, L, false>(&mut s);
            check(n, &mut s, &mut done);
        }
        for l in 0..L {
            s.window[l] = Window::new(s.x[l][0], s.x[l][1]);
        }
        let mut poincare: [Vec<[f64; 2]>; L] = std::array::from_fn(|l| {
            Vec::with_capacity(if done[l].is_some() { 0 } else { n_rec as usize })
        });
        for n in n_tr + 1..=n_tr + n_rec {
            self.period::<M, L, true>(&mut s);
            check(n, &mut s, &mut done);
            for l in 0..L {
                if done[l].is_none() {
                    poincare[l].push([s.x[l][0], s.x[l][1]]);
                }
            }
        }
        std::array::from_fn(|l| {
            if let Some(r) = done[l].take() {
                return r;
            }
            let poincare = std::mem::take(&mut poincare[l]);
            let window = s.window[l].finish(s.x[l][0], s.x[l][1], n_rec as f64 * period[l]);
            PointResult {
                stats: stats_after(n_tr + n_rec),
                outcome: Ok(response(poincare, window, s.x[l], &opts.period)),
            }
        })
    }
}

#[inline]
fn max_norm(x: &State<2>) -> f64 {
    let (a, b) = (x[0].abs(), x[1].abs());
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

impl<M: Forced + Sync> BatchSolver<M> for ReferenceRk4 {
    fn kernel(&self) -> &'static str {
        "reference"
    }

    fn chunk_len(&self) -> usize {
        Self::LANES
    }

    fn solve(&self, models: &[M], x0: &State<2>, opts: &PointOptions) -> Vec<PointResult> {
        const L: usize = ReferenceRk4::LANES;
        let mut out = Vec::with_capacity(models.len());
        for chunk in models.chunks(L) {
            if chunk.len() == 1 {
                let [r] = self.solve_lanes::<M, 1>([&chunk[0]], x0, opts);
                out.push(r);
                continue;
            }
            // Pad a short chunk with its first model and drop the copies.
            let lanes: [&M; L] = std::array::from_fn(|l| chunk.get(l).unwrap_or(&chunk[0]));
            let r = self.solve_lanes::<M, L>(lanes, x0, opts);
            out.extend(r.into_iter().take(chunk.len()));
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::{Duffing, DuffingParams};

    const LINEAR: DuffingParams = DuffingParams {
        gamma: 0.2,
        alpha1: 1.0,
        alpha2: 0.0,
        delta: 0.05,
        forcing: 0.3,
    };

    fn short_opts() -> PointOptions {
        PointOptions {
            transient_periods: 100,
            record_periods: 40,
            period: PeriodOptions {
                p_max: 8,
                rtol: 1e-6,
            },
            ..PointOptions::default()
        }
    }

    #[test]
    fn linear_oscillator_matches_the_exact_steady_state() {
        for w in [0.7, 1.0, 1.9] {
            // The exact steady state of the linear oscillator (the shared reference problem).
            let lin = crate::models::reference::LinearEq17::new(
                LINEAR.gamma,
                LINEAR.alpha1,
                LINEAR.delta,
                LINEAR.forcing,
                w,
            )
            .unwrap();
            let m = lin.model();
            let (amp, pt) = (lin.steady_amplitude(), lin.steady_poincare());
            let mut errs = Vec::new();
            for steps in [100, 200] {
                for (name, r) in [
                    (
                        "fast",
                        ReferenceRk4::new(steps).unwrap().solve_point(
                            &m,
                            &State::zeros(),
                            &short_opts(),
                        ),
                    ),
                    (
                        "generic",
                        rk4_aligned(steps).solve_point(&m, &State::zeros(), &short_opts()),
                    ),
                ] {
                    let resp = r.outcome.unwrap();
                    let err_amp = (resp.amplitude - amp).abs() / amp;
                    assert!(
                        err_amp < 2e-6,
                        "{name} Ω = {w}: {} vs {amp}",
                        resp.amplitude
                    );
                    assert!(
                        (resp.mean - lin.offset()).abs() < 1e-9,
                        "{name} mean {}",
                        resp.mean
                    );
                    assert_eq!(resp.periodicity, Periodicity::Periodic(1), "{name}");
                    // y' = −A Ω sin(Ω t − φ): its peak over the window is A Ω.
                    let peak = lin.steady_peak_ydot();
                    let err_v = (resp.max_abs_ydot - peak).abs() / peak;
                    assert!(err_v < 2e-6, "{name} Ω = {w}: max |y'| {err_v:e}");
                    assert_eq!(resp.poincare.len(), 40);
                    let mut err_pt = 0.0f64;
                    for q in &resp.poincare {
                        err_pt = err_pt.max((q[0] - pt[0]).abs()).max((q[1] - pt[1]).abs());
                    }
                    assert!(err_pt < 2e-6, "{name} {err_pt}");
                    assert_eq!(r.stats.accepted, 140 * steps as u64);
                    // One evaluation per (re)start: the generic path restarts at the window.
                    let starts = if name == "fast" { 1 } else { 2 };
                    assert_eq!(r.stats.rhs_evals, starts + 4 * 140 * steps as u64, "{name}");
                    errs.push((err_amp, err_pt));
                }
            }
            // RK4 is fourth order: halving h divides the errors by about 16 (the extremum
            // location and the quintic add much less).
            for k in 0..2 {
                let (a, b) = (errs[k], errs[k + 2]);
                let ra = a.0 / b.0;
                let rp = a.1 / b.1;
                assert!(
                    ra > 12.0 && ra < 20.0,
                    "Ω = {w}: amplitude error ratio {ra} ({a:?} -> {b:?})"
                );
                assert!(rp > 12.0 && rp < 20.0, "Ω = {w}: Poincaré error ratio {rp}");
            }
        }
    }

    #[test]
    fn fast_and_generic_rk4_agree_on_a_nonlinear_point() {
        let p = DuffingParams {
            gamma: 0.05,
            alpha1: 0.1,
            alpha2: 0.5,
            delta: 0.01,
            forcing: 0.5,
        };
        let m = Duffing::new(p, 1.8);
        let x0 = State::<2>::new(0.1, -0.2);
        let a = ReferenceRk4::new(100)
            .unwrap()
            .solve_point(&m, &x0, &short_opts());
        let b = rk4_aligned(100).solve_point(&m, &x0, &short_opts());
        assert_eq!(a.stats.accepted, b.stats.accepted);
        assert_eq!(a.stats.rhs_evals + 1, b.stats.rhs_evals);
        let (a, b) = (a.outcome.unwrap(), b.outcome.unwrap());
        assert_eq!(a.periodicity, b.periodicity);
        assert!((a.amplitude - b.amplitude).abs() < 1e-9);
        assert!((a.mean - b.mean).abs() < 1e-9);
        for (p, q) in a.poincare.iter().zip(&b.poincare) {
            assert!((p[0] - q[0]).abs() < 1e-9 && (p[1] - q[1]).abs() < 1e-9);
        }
        assert!((a.final_state - b.final_state).amax() < 1e-9);
    }

    #[test]
    fn a_diverging_point_is_an_error_with_its_work() {
        // Negative cubic stiffness with strong forcing: the trajectory escapes the well.
        let p = DuffingParams {
            gamma: 0.05,
            alpha1: 0.1,
            alpha2: -0.5,
            delta: 0.01,
            forcing: 5.0,
        };
        let m = Duffing::new(p, 1.0);
        for r in [
            ReferenceRk4::new(100)
                .unwrap()
                .solve_point(&m, &State::zeros(), &short_opts()),
            rk4_aligned(100).solve_point(&m, &State::zeros(), &short_opts()),
        ] {
            assert_eq!(r.status(), "diverged", "{:?}", r.outcome);
            match r.outcome {
                Err(PointError::Integration(IntegrationError::Diverged { t, .. })) => {
                    assert!(t > 0.0 && t < 140.0 * m.forcing_period())
                }
                other => panic!("{other:?}"),
            }
            assert!(r.stats.accepted > 0);
        }
    }

    #[test]
    fn batches_give_exactly_the_single_point_results() {
        let p = DuffingParams {
            gamma: 0.05,
            alpha1: 0.1,
            alpha2: 0.5,
            delta: 0.01,
            forcing: 0.5,
        };
        // Six points (a full batch of 4 and a padded one of 2), one of them diverging.
        let mut models: Vec<Duffing> = [0.4, 0.9, 1.3, 1.8, 0.633, 1.1]
            .iter()
            .map(|&w| Duffing::new(p, w))
            .collect();
        models[2].p.alpha2 = -0.5;
        models[2].p.forcing = 5.0;
        let solver = ReferenceRk4::new(50).unwrap();
        let x0 = State::<2>::new(0.05, 0.0);
        let batch = solver.solve(&models, &x0, &short_opts());
        assert_eq!(batch.len(), 6);
        for (m, b) in models.iter().zip(&batch) {
            // Debug strings, so that a NaN norm compares equal to itself.
            let single = solver.solve_point(m, &x0, &short_opts());
            assert_eq!(format!("{single:?}"), format!("{b:?}"), "Ω = {}", m.omega);
        }
        assert_eq!(batch[2].status(), "diverged");
        assert!(
            batch
                .iter()
                .enumerate()
                .all(|(i, r)| i == 2 || r.status() == "ok")
        );
    }

    #[test]
    fn options_are_validated() {
        assert!(PointOptions::default().validate().is_ok());
        let o = |tr, rec, p_max| PointOptions {
            transient_periods: tr,
            record_periods: rec,
            period: PeriodOptions { p_max, rtol: 1e-6 },
            ..PointOptions::default()
        };
        assert_eq!(o(0, 200, 8).validate(), Err(PointOptionsError::NoTransient));
        assert_eq!(
            o(10, 1, 1).validate(),
            Err(PointOptionsError::TooFewRecorded(1))
        );
        assert!(matches!(
            o(10, 10, 8).validate(),
            Err(PointOptionsError::RecordShorterThanPmax { need: 16, .. })
        ));
        assert!(ReferenceRk4::new(3).is_err());
    }
}
