//! The Lyapunov observer of a sweep: any batch solver, with the exponents of each point added
//! by the variational integration of [`crate::lyapunov`].
//!
//! [`WithLyapunov`] runs the inner [`BatchSolver`] for the points' responses (Poincaré points,
//! window observers, period) and then, for every point that succeeded, integrates its model's
//! variational equations from the same initial state over the same transient and recorded
//! window with the same method (a stepper of the 6-dimensional variational system made by a
//! factory, e.g. RK4 with the same `T/steps`, whose base trajectory is then the plain run's bit
//! for bit). The exponents land in [`Response::lyapunov`], the work in the point's counters; a
//! point whose tangent frame overflows or collapses becomes a failure row
//! ([`PointError::Lyapunov`]), never NaN columns. In forward/backward passes the frame starts
//! from the identity at every point (the point's own initial state is the previous final state).

use super::point::{PointError, PointOptions, PointResult, Response};
use super::run::BatchSolver;
use crate::integrate::{IntegrationError, State, Stepper};
use crate::lyapunov::{Exponents, Linearised, LyapunovError, LyapunovOptions, spectrum};
use crate::models::Forced;
use std::marker::PhantomData;

/// A batch solver whose points also carry their Lyapunov exponents; see the module docs.
pub struct WithLyapunov<B, F, St> {
    inner: B,
    make: F,
    opts: LyapunovOptions,
    _st: PhantomData<fn() -> St>,
}

impl<B, F, St> WithLyapunov<B, F, St> {
    /// `inner`'s points with the exponents from the variational stepper `make(&model)`.
    pub fn new(inner: B, make: F, opts: LyapunovOptions) -> Self {
        Self {
            inner,
            make,
            opts,
            _st: PhantomData,
        }
    }
}

impl<M, B, F, St> BatchSolver<M> for WithLyapunov<B, F, St>
where
    M: Linearised<2> + Forced + Sync,
    B: BatchSolver<M>,
    St: Stepper<6>,
    F: Fn(&M) -> Result<St, IntegrationError> + Sync,
{
    fn kernel(&self) -> &'static str {
        self.inner.kernel()
    }

    fn chunk_len(&self) -> usize {
        self.inner.chunk_len()
    }

    fn solve(&self, models: &[M], x0: &State<2>, opts: &PointOptions) -> Vec<PointResult> {
        let out = self.inner.solve(models, x0, opts);
        self.add_all(models, std::iter::repeat(x0), opts, out)
    }

    fn solve_each(&self, models: &[M], x0: &[State<2>], opts: &PointOptions) -> Vec<PointResult> {
        let out = self.inner.solve_each(models, x0, opts);
        self.add_all(models, x0.iter(), opts, out)
    }
}

impl<B, F, St> WithLyapunov<B, F, St> {
    /// The exponents added to every point of `out` that succeeded, model `i` from the `i`-th
    /// state of `x0`.
    fn add_all<'x, M>(
        &self,
        models: &[M],
        x0: impl Iterator<Item = &'x State<2>>,
        opts: &PointOptions,
        mut out: Vec<PointResult>,
    ) -> Vec<PointResult>
    where
        M: Linearised<2> + Forced,
        St: Stepper<6>,
        F: Fn(&M) -> Result<St, IntegrationError>,
    {
        for ((m, x), r) in models.iter().zip(x0).zip(out.iter_mut()) {
            if let Ok(resp) = &mut r.outcome
                && let Err(e) = self.add(m, x, opts, resp, &mut r.stats)
            {
                r.outcome = Err(PointError::Lyapunov(e));
            }
        }
        out
    }

    fn add<M>(
        &self,
        m: &M,
        x0: &State<2>,
        opts: &PointOptions,
        resp: &mut Response,
        stats: &mut crate::integrate::Stats,
    ) -> Result<(), LyapunovError>
    where
        M: Linearised<2> + Forced,
        St: Stepper<6>,
        F: Fn(&M) -> Result<St, IntegrationError>,
    {
        let mut st = (self.make)(m)?;
        let mut drive = opts.drive;
        drive.max_steps = drive
            .max_steps
            .saturating_sub(stats.accepted + stats.rejected);
        let s = spectrum(
            m,
            &mut st,
            x0,
            m.forcing_period(),
            opts.transient_periods as u64,
            opts.record_periods as u64,
            &self.opts,
            &drive,
        )?;
        stats.add(&s.stats);
        resp.lyapunov = Some(Exponents::of(&s, m.constant_divergence()));
        Ok(())
    }
}
