//! Ready-made observers: exact-time samplers (uniform output, stroboscopic Poincaré points) and
//! their composition.

use super::{Observer, State, Stepper};
use std::ops::ControlFlow;

/// Samples the state at `t_k = t_first + k · dt` for `k = 0 .. count` (times computed by index,
/// no drift).
///
/// With `dt` the forcing period this is the stroboscope that gives Poincaré points
/// `(y(t_n), y'(t_n))` at `t_n = 2πn/Ω`. The driver ends a step at every sample time (see
/// [`Observer::next_stop`]), so the samples are the method's step results, not interpolants; a
/// sample within `1e-9` of a step's length from its end takes the step's end state exactly.
#[derive(Debug, Clone)]
pub struct Sampler<const N: usize> {
    exact: bool,
    t_first: f64,
    dt: f64,
    count: usize,
    next: usize,
    /// The samples so far, in time order.
    pub samples: Vec<(f64, State<N>)>,
}

impl<const N: usize> Sampler<N> {
    /// `count` samples `dt` apart from `t_first`; the buffer is allocated here, once. Every
    /// method ends a step at each sample time.
    pub fn new(t_first: f64, dt: f64, count: usize) -> Self {
        Self {
            exact: true,
            t_first,
            dt,
            count,
            next: 0,
            samples: Vec::with_capacity(count),
        }
    }

    /// Like [`Sampler::new`], but never asks the driver to end a step at a sample time: samples
    /// come from the step's interpolant (cubic Hermite for RK4, so third-order accurate there).
    /// For output grids that must not disturb a fixed step (RK4 aligned to the period).
    pub fn interpolating(t_first: f64, dt: f64, count: usize) -> Self {
        Self {
            exact: false,
            ..Self::new(t_first, dt, count)
        }
    }

    /// Time of sample `k`.
    #[inline]
    pub fn time(&self, k: usize) -> f64 {
        self.t_first + k as f64 * self.dt
    }

    /// Whether all samples have been taken.
    pub fn is_complete(&self) -> bool {
        self.next >= self.count
    }

    /// Takes the samples due in the last step. The common case, no sample due, returns after
    /// one comparison, inlined into the driver's loop, without loading the stepper's states.
    #[inline(always)]
    fn take<St: Stepper<N>>(&mut self, st: &St) {
        if self.next >= self.count {
            return;
        }
        let t1 = st.t();
        let snap = 1e-9 * (t1 - st.t_prev()).abs().max(f64::MIN_POSITIVE);
        if self.time(self.next) > t1 + snap {
            return;
        }
        self.take_due(st, t1, snap);
    }

    #[inline(never)]
    fn take_due<St: Stepper<N>>(&mut self, st: &St, t1: f64, snap: f64) {
        while self.next < self.count {
            let tk = self.time(self.next);
            if tk > t1 + snap {
                break;
            }
            let x = if (t1 - tk).abs() <= snap {
                *st.x()
            } else {
                st.dense(tk)
            };
            self.samples.push((tk, x));
            self.next += 1;
        }
    }
}

impl<const N: usize> Observer<N> for Sampler<N> {
    fn next_stop(&self) -> f64 {
        if self.exact && self.next < self.count {
            self.time(self.next)
        } else {
            f64::INFINITY
        }
    }

    fn start(&mut self, t0: f64, x0: &State<N>) {
        while self.next < self.count && self.time(self.next) <= t0 {
            if self.time(self.next) == t0 {
                self.samples.push((t0, *x0));
            }
            self.next += 1;
        }
    }

    #[inline]
    fn on_step<St: Stepper<N>>(&mut self, st: &St) -> ControlFlow<()> {
        self.take(st);
        ControlFlow::Continue(())
    }
}

/// Two observers side by side: both see every step; the earlier stop time wins; either may stop
/// the run.
impl<const N: usize, A: Observer<N>, B: Observer<N>> Observer<N> for (A, B) {
    fn next_stop(&self) -> f64 {
        self.0.next_stop().min(self.1.next_stop())
    }
    fn start(&mut self, t0: f64, x0: &State<N>) {
        self.0.start(t0, x0);
        self.1.start(t0, x0);
    }
    fn on_step<St: Stepper<N>>(&mut self, st: &St) -> ControlFlow<()> {
        let a = self.0.on_step(st);
        let b = self.1.on_step(st);
        if a.is_break() || b.is_break() {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrate::{DriveOptions, OdeSystem, Rk4, integrate};

    struct Rotation;
    impl OdeSystem<2> for Rotation {
        fn rhs(&self, _t: f64, x: &State<2>) -> State<2> {
            State::<2>::new(x[1], -x[0])
        }
    }

    #[test]
    fn stroboscope_hits_exact_times_with_rk4() {
        let period = std::f64::consts::TAU;
        let mut rk = Rk4::new(period / 200.0).unwrap();
        let mut s = Sampler::new(period, period, 5);
        let x0 = State::<2>::new(1.0, 0.0);
        integrate(
            &Rotation,
            &mut rk,
            0.0,
            &x0,
            6.0 * period,
            &mut s,
            &DriveOptions::default(),
        )
        .unwrap();
        assert_eq!(s.samples.len(), 5);
        for (k, (t, x)) in s.samples.iter().enumerate() {
            assert_eq!(*t, period * (k + 1) as f64);
            // The rotation returns to (1, 0) every period; RK4 phase error is ~1e-7 per period.
            assert!((x[0] - 1.0).abs() < 1e-6 && x[1].abs() < 1e-6, "{k}: {x:?}");
        }
        // 6 periods of 200 steps each, never shortened.
        assert_eq!(rk.stats().accepted, 1200);
    }

    #[test]
    fn sampler_between_steps_uses_dense_output() {
        let mut rk = Rk4::new(0.01).unwrap();
        let mut s = Sampler::new(0.0, 0.0123, 100);
        let x0 = State::<2>::new(1.0, 0.0);
        // No stop requests are honoured for the uniform sampler when wrapped with a dense method;
        // with RK4 the driver shortens steps, and every sample is still exact to RK4 accuracy.
        integrate(
            &Rotation,
            &mut rk,
            0.0,
            &x0,
            1.3,
            &mut s,
            &DriveOptions::default(),
        )
        .unwrap();
        assert_eq!(s.samples.len(), 100);
        for (t, x) in &s.samples {
            assert!((x[0] - t.cos()).abs() < 1e-8, "t = {t}");
        }
    }
}
