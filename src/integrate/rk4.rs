//! The classic fourth-order Runge–Kutta method with a fixed step.

use super::{IntegrationError, OdeSystem, State, Stats, Stepper, hermite};

/// Classic RK4 with a fixed step `h`.
///
/// Step end times are computed by index (`t0 + k h`), so a step size of `T / n` lands on the
/// multiples of the period `T` without drift. A step that would pass `t_stop` is shortened to end
/// there and the index restarts from that point; steps ending within `1e-9 h` of `t_stop` snap to
/// it. Dense output is the cubic Hermite interpolant through both ends of the step (the end
/// derivative is reused as the next step's first stage, so it costs nothing).
#[derive(Debug, Clone)]
pub struct Rk4<const N: usize> {
    h: f64,
    t_base: f64,
    k: u64,
    t: f64,
    t_prev: f64,
    x: State<N>,
    x_prev: State<N>,
    f: State<N>,
    f_prev: State<N>,
    stats: Stats,
}

impl<const N: usize> Rk4<N> {
    /// RK4 with step `h`. Fails unless `h` is finite and positive.
    pub fn new(h: f64) -> Result<Self, IntegrationError> {
        if !(h.is_finite() && h > 0.0) {
            return Err(IntegrationError::InvalidOption(format!(
                "RK4 step h = {h} must be finite and > 0"
            )));
        }
        Ok(Self {
            h,
            t_base: 0.0,
            k: 0,
            t: 0.0,
            t_prev: 0.0,
            x: State::zeros(),
            x_prev: State::zeros(),
            f: State::zeros(),
            f_prev: State::zeros(),
            stats: Stats::default(),
        })
    }

    /// The fixed step size.
    pub fn step_size(&self) -> f64 {
        self.h
    }
}

impl<const N: usize> Stepper<N> for Rk4<N> {
    fn name(&self) -> &'static str {
        "rk4"
    }

    fn init<S: OdeSystem<N>>(&mut self, sys: &S, t0: f64, x0: &State<N>) {
        self.t_base = t0;
        self.k = 0;
        self.t = t0;
        self.t_prev = t0;
        self.x = *x0;
        self.x_prev = *x0;
        self.f = sys.rhs(t0, x0);
        self.f_prev = self.f;
        self.stats = Stats {
            rhs_evals: 1,
            ..Stats::default()
        };
    }

    #[inline]
    fn step<S: OdeSystem<N>>(&mut self, sys: &S, t_stop: f64) -> Result<(), IntegrationError> {
        let mut t_new = self.t_base + (self.k + 1) as f64 * self.h;
        let snap = 1e-9 * self.h;
        let restart = if t_new > t_stop + snap || (t_stop - t_new).abs() <= snap {
            t_new = t_stop;
            (t_new - self.t_base - (self.k + 1) as f64 * self.h).abs() > snap
        } else {
            false
        };
        let t = self.t;
        let h = t_new - t;
        let hh = 0.5 * h;
        let x = self.x;
        let k1 = self.f;
        // Stages 2 and 3 share a time, and so do stage 4 and the next step's first stage: one
        // time term (Eq 17's cos Ωt) for each pair.
        let t_mid = t + hh;
        let c_mid = sys.time_term(t_mid);
        let k2 = sys.rhs_with_time_term(t_mid, c_mid, &(x + k1 * hh));
        let k3 = sys.rhs_with_time_term(t_mid, c_mid, &(x + k2 * hh));
        let c_new = sys.time_term(t_new);
        let k4 = sys.rhs_with_time_term(t_new, c_new, &(x + k3 * h));
        let x_new = x + (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
        let f_new = sys.rhs_with_time_term(t_new, c_new, &x_new);
        self.stats.rhs_evals += 4;
        self.stats.accepted += 1;
        self.t_prev = t;
        self.x_prev = x;
        self.f_prev = k1;
        self.t = t_new;
        self.x = x_new;
        self.f = f_new;
        if restart {
            self.t_base = t_new;
            self.k = 0;
        } else {
            self.k += 1;
        }
        Ok(())
    }

    fn set_state(&mut self, x: &State<N>, dx: &State<N>) {
        self.x = *x;
        self.f = *dx;
    }

    fn t(&self) -> f64 {
        self.t
    }
    fn x(&self) -> &State<N> {
        &self.x
    }
    fn t_prev(&self) -> f64 {
        self.t_prev
    }
    fn x_prev(&self) -> &State<N> {
        &self.x_prev
    }
    fn dx(&self) -> &State<N> {
        &self.f
    }
    fn dx_prev(&self) -> &State<N> {
        &self.f_prev
    }
    fn dense(&self, t: f64) -> State<N> {
        hermite(
            self.t_prev,
            &self.x_prev,
            &self.f_prev,
            self.t,
            &self.x,
            &self.f,
            t,
        )
    }
    fn h(&self) -> f64 {
        self.h
    }
    fn stats(&self) -> Stats {
        self.stats
    }
}
