//! Dormand–Prince 5(4) with PI step-size control, FSAL and Hairer's continuous extension of
//! order 4 (Hairer, Nørsett & Wanner, *Solving ODEs I*, Sec. II.5 and II.6; the code DOPRI5).

use super::{AdaptiveOptions, IntegrationError, OdeSystem, State, Stats, Stepper, adaptive_start};

// The Butcher tableau of Dormand & Prince (1980), HNW I, Table II.5.2. Stage 7 is evaluated at
// the new point (`a_7j = b_j`), so it is the first stage of the next step (FSAL).
pub(super) const C2: f64 = 1.0 / 5.0;
pub(super) const C3: f64 = 3.0 / 10.0;
pub(super) const C4: f64 = 4.0 / 5.0;
pub(super) const C5: f64 = 8.0 / 9.0;

pub(super) const A21: f64 = 1.0 / 5.0;
pub(super) const A31: f64 = 3.0 / 40.0;
pub(super) const A32: f64 = 9.0 / 40.0;
pub(super) const A41: f64 = 44.0 / 45.0;
pub(super) const A42: f64 = -56.0 / 15.0;
pub(super) const A43: f64 = 32.0 / 9.0;
pub(super) const A51: f64 = 19372.0 / 6561.0;
pub(super) const A52: f64 = -25360.0 / 2187.0;
pub(super) const A53: f64 = 64448.0 / 6561.0;
pub(super) const A54: f64 = -212.0 / 729.0;
pub(super) const A61: f64 = 9017.0 / 3168.0;
pub(super) const A62: f64 = -355.0 / 33.0;
pub(super) const A63: f64 = 46732.0 / 5247.0;
pub(super) const A64: f64 = 49.0 / 176.0;
pub(super) const A65: f64 = -5103.0 / 18656.0;
// Fifth-order weights (b2 = b7 = 0).
pub(super) const B1: f64 = 35.0 / 384.0;
pub(super) const B3: f64 = 500.0 / 1113.0;
pub(super) const B4: f64 = 125.0 / 192.0;
pub(super) const B5: f64 = -2187.0 / 6784.0;
pub(super) const B6: f64 = 11.0 / 84.0;
// Error weights e = b - b̂ with the embedded fourth-order b̂ (e2 = 0).
pub(super) const E1: f64 = 71.0 / 57600.0;
pub(super) const E3: f64 = -71.0 / 16695.0;
pub(super) const E4: f64 = 71.0 / 1920.0;
pub(super) const E5: f64 = -17253.0 / 339200.0;
pub(super) const E6: f64 = 22.0 / 525.0;
pub(super) const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's CONTD5, HNW I, Sec. II.6, (6.12)) (d2 = 0).
pub(super) const D1: f64 = -12715105075.0 / 11282082432.0;
pub(super) const D3: f64 = 87487479700.0 / 32700410799.0;
pub(super) const D4: f64 = -10690763975.0 / 1880347072.0;
pub(super) const D5: f64 = 701980252875.0 / 199316789632.0;
pub(super) const D6: f64 = -1453857185.0 / 822651844.0;
pub(super) const D7: f64 = 69997945.0 / 29380423.0;

/// Hairer's step-size controller (DOPRI5/DOP853), with the stabilising PI term of HNW II,
/// Sec. IV.2:
///
/// `fac = err^expo / err_prev^β`, `h_new = h · clamp(safety / fac, fac_min, fac_max)`,
///
/// where `err_prev` is the (at least 1e-4) error of the previous accepted step and `expo` is
/// `1/5 − 0.75 β` in DOPRI5, `1/8 − 0.2 β` in DOP853. After a rejection the step shrinks by
/// `max(fac_min, safety / err^expo)`, and the step that follows a rejection may not grow.
#[derive(Debug, Clone, Copy)]
pub(super) struct Controller {
    expo: f64,
    beta: f64,
    fac_min: f64,
    fac_max: f64,
    safety: f64,
    h_max: f64,
    err_prev: f64,
    /// `err_prev^β`, computed when `err_prev` is set: off the chain from a step's error to the
    /// next step size (the next step's stages do not wait for it), with the same bits.
    err_prev_beta: f64,
}

impl Controller {
    /// `fac_min`, `fac_max`: the limits of `h_new / h`.
    pub(super) fn new(
        expo: f64,
        beta: f64,
        fac_min: f64,
        fac_max: f64,
        opts: &AdaptiveOptions,
    ) -> Self {
        Self {
            expo,
            beta,
            fac_min,
            fac_max,
            safety: opts.safety,
            h_max: opts.h_max,
            err_prev: 1e-4,
            err_prev_beta: 1e-4f64.powf(beta),
        }
    }

    pub(super) fn reset(&mut self) {
        self.set_err_prev(1e-4);
    }

    #[inline(always)]
    fn set_err_prev(&mut self, e: f64) {
        self.err_prev = e;
        if self.beta != 0.0 {
            self.err_prev_beta = e.powf(self.beta);
        }
    }

    /// The next step size after a step of size `h` with scaled error `err <= 1` was accepted.
    #[inline]
    pub(super) fn accept(&mut self, h: f64, err: f64, after_reject: bool) -> f64 {
        let mut fac = err.powf(self.expo);
        if self.beta != 0.0 {
            fac /= self.err_prev_beta;
        }
        // h_new = h * safety / fac, limited to [fac_min, fac_max] * h.
        let ratio = (self.safety / fac).clamp(self.fac_min, self.fac_max);
        let mut h_new = (h * ratio).min(self.h_max);
        if after_reject {
            h_new = h_new.min(h);
        }
        self.set_err_prev(err.max(1e-4));
        h_new
    }

    /// The step size to retry with after a step of size `h` with scaled error `err > 1` (or
    /// NaN) was rejected.
    #[inline]
    pub(super) fn reject(&self, h: f64, err: f64) -> f64 {
        let ratio = self.safety / err.powf(self.expo);
        // NaN (a non-finite stage) shrinks by the largest allowed factor.
        if ratio >= self.fac_min {
            h * ratio.min(1.0)
        } else {
            h * self.fac_min
        }
    }
}

/// Scaled RMS norm of the first `controlled` components of the error vector `e`:
/// `sqrt(mean((e_i / (atol + rtol max(|x_i|, |x_new_i|)))²))`.
#[inline(always)]
pub(super) fn error_norm<const N: usize>(
    e: &State<N>,
    x: &State<N>,
    x_new: &State<N>,
    opts: &AdaptiveOptions,
    controlled: usize,
) -> f64 {
    let mut s = 0.0;
    for i in 0..controlled {
        let sk = opts.atol + opts.rtol * x[i].abs().max(x_new[i].abs());
        let r = e[i] / sk;
        s += r * r;
    }
    (s / controlled as f64).sqrt()
}

/// Whether a proposed step `h` at time `t` is too small to go on with: below `h_min`, or so
/// small that `t + h` would barely differ from `t` (Hairer's test `0.1 |h| <= |t| eps`).
#[inline(always)]
pub(super) fn too_small(t: f64, h: f64, h_min: f64) -> bool {
    !(h >= h_min) || 0.1 * h <= t.abs() * f64::EPSILON
}

/// The step actually taken from `t` with proposal `h` towards `t_stop`: `(h, t_new, clamped)`.
/// A step that would pass `t_stop`, or stop short of it by less than 1 % of `h`, ends exactly at
/// `t_stop` (as in Hairer's codes).
#[inline(always)]
pub(super) fn clamp_step(t: f64, h: f64, t_stop: f64) -> (f64, f64, bool) {
    if t + 1.01 * h >= t_stop {
        (t_stop - t, t_stop, true)
    } else {
        (h, t + h, false)
    }
}

/// Dormand–Prince 5(4): an adaptive explicit Runge–Kutta method of order 5 with an embedded
/// order-4 error estimate (local extrapolation), 6 right-hand-side evaluations per step (the last
/// stage is the first of the next step, FSAL) and a free continuous extension of order 4.
///
/// Step-size control as in Hairer's DOPRI5: PI controller with β = 0.04 (exponent 0.2 − 0.75 β),
/// `h_new / h` limited to `[0.2, 10]`, safety factor from [`AdaptiveOptions::safety`], at most
/// [`AdaptiveOptions::h_max`]. Error norm: RMS of `err_i / (atol + rtol · max(|x_i|,
/// |x_new_i|))`; a step is accepted when it is `<= 1`.
///
/// Stepping: [`Stepper::step`] (an [`IntegrationError::InvalidOption`] unless `t_stop > t`)
/// retries rejected attempts internally (counted in [`Stats::rejected`]) and returns after one
/// accepted step. A step that would pass `t_stop`,
/// or stop short of it by less than 1 % of the proposal, ends exactly at `t_stop` (so it may be
/// up to 1 % longer than `h_max`); the proposal for the next step is then at least the one that
/// was clamped. [`IntegrationError::StepSizeUnderflow`] when the proposal falls below `h_min`
/// (or below `10 |t| ε`). After an error, `t`, `x` and the dense output still describe the last
/// accepted step.
///
/// Work: `rhs_evals = 1 (+1 for the automatic initial step) + 6 · (accepted + rejected)`.
#[derive(Debug, Clone)]
pub struct Dopri5<const N: usize> {
    opts: AdaptiveOptions,
    ctrl: Controller,
    /// The leading components in the error norm and the initial-step heuristic.
    controlled: usize,
    /// The proposed next step (never shortened by a clamp to `t_stop`).
    h: f64,
    t: f64,
    t_prev: f64,
    x: State<N>,
    x_prev: State<N>,
    /// `f(t, x)`, the first stage of the next step.
    f: State<N>,
    f_prev: State<N>,
    /// Stages 2..=7 of the last accepted step (stage 1 is `f_prev`), from which
    /// [`Stepper::dense`] computes Hairer's coefficients `rcont2..rcont5` when it is called, so
    /// that steps without a sample inside them do no dense-output work.
    k: [State<N>; 6],
    /// The size of the last accepted step (as used by its stages).
    h_last: f64,
    stats: Stats,
}

/// DOPRI5's controller parameters (Hairer's defaults).
const BETA: f64 = 0.04;
const FAC_MIN: f64 = 0.2;
const FAC_MAX: f64 = 10.0;

impl<const N: usize> Dopri5<N> {
    /// A Dormand–Prince 5(4) stepper. Fails with [`IntegrationError::InvalidOption`] unless the
    /// options pass [`AdaptiveOptions::validate`].
    pub fn new(opts: AdaptiveOptions) -> Result<Self, IntegrationError> {
        opts.validate()?;
        Ok(Self {
            opts,
            ctrl: Controller::new(0.2 - 0.75 * BETA, BETA, FAC_MIN, FAC_MAX, &opts),
            controlled: N,
            h: 0.0,
            t: 0.0,
            t_prev: 0.0,
            x: State::zeros(),
            x_prev: State::zeros(),
            f: State::zeros(),
            f_prev: State::zeros(),
            k: [State::zeros(); 6],
            h_last: 0.0,
            stats: Stats::default(),
        })
    }

    /// The options this stepper was built with.
    pub fn options(&self) -> &AdaptiveOptions {
        &self.opts
    }

    /// This stepper with the step size controlled by the first `k` components only (clamped to
    /// `1..=N`; all `N` by default): the error norm and the initial step ignore the rest. For
    /// a variational system (the state, then its tangent vectors, [`crate::lyapunov`]) with
    /// `k` = the state's dimension, the step sequence, and so the state's trajectory, are bit
    /// for bit those of the state integrated alone, which the tangent vectors follow.
    pub fn controlling(mut self, k: usize) -> Self {
        self.controlled = k.clamp(1, N);
        self
    }
}

impl<const N: usize> Dopri5<N> {
    /// Hairer's `rcont2..rcont5` of the last accepted step (HNW I, Sec. II.6).
    #[inline]
    fn dense_coefficients(&self) -> [State<N>; 4] {
        let (k, k1, h) = (&self.k, self.f_prev, self.h_last);
        let ydiff = self.x - self.x_prev;
        let bspl = k1 * h - ydiff;
        [
            ydiff,
            bspl,
            ydiff - k[5] * h - bspl,
            (k1 * D1 + k[1] * D3 + k[2] * D4 + k[3] * D5 + k[4] * D6 + k[5] * D7) * h,
        ]
    }
}

impl<const N: usize> Stepper<N> for Dopri5<N> {
    fn name(&self) -> &'static str {
        "dopri5"
    }

    fn init<S: OdeSystem<N>>(&mut self, sys: &S, t0: f64, x0: &State<N>) {
        // The error estimate is O(h^5), as in Hairer's DOPRI5 (IORD = 5).
        let (f, h, stats) = adaptive_start(sys, t0, x0, &self.opts, 4.0, self.controlled);
        self.stats = stats;
        self.t = t0;
        self.t_prev = t0;
        self.x = *x0;
        self.x_prev = *x0;
        self.f = f;
        self.f_prev = f;
        self.k = [State::zeros(); 6];
        self.h_last = 0.0;
        self.ctrl.reset();
        self.h = h;
    }

    fn step<S: OdeSystem<N>>(&mut self, sys: &S, t_stop: f64) -> Result<(), IntegrationError> {
        let t = self.t;
        if !(t_stop > t) {
            return Err(IntegrationError::InvalidOption(format!(
                "step: t_stop = {t_stop} must be after the current time {t}"
            )));
        }
        let x = self.x;
        let k1 = self.f;
        let mut rejected = false;
        loop {
            let h_prop = self.h;
            if too_small(t, h_prop, self.opts.h_min) {
                return Err(IntegrationError::StepSizeUnderflow { t, h: h_prop });
            }
            let (h, t_new, clamped) = clamp_step(t, h_prop, t_stop);

            // The attempt's stages stay local until it is accepted, so that after an error the
            // dense output still describes the last accepted step.
            let mut k = [State::<N>::zeros(); 6];
            k[0] = sys.rhs(t + C2 * h, &(x + k1 * (h * A21)));
            k[1] = sys.rhs(t + C3 * h, &(x + (k1 * A31 + k[0] * A32) * h));
            k[2] = sys.rhs(t + C4 * h, &(x + (k1 * A41 + k[0] * A42 + k[1] * A43) * h));
            k[3] = sys.rhs(
                t + C5 * h,
                &(x + (k1 * A51 + k[0] * A52 + k[1] * A53 + k[2] * A54) * h),
            );
            // Stages 6 and 7 share the time `t_new`: one time term for both.
            let c_new = sys.time_term(t_new);
            k[4] = sys.rhs_with_time_term(
                t_new,
                c_new,
                &(x + (k1 * A61 + k[0] * A62 + k[1] * A63 + k[2] * A64 + k[3] * A65) * h),
            );
            let x_new = x + (k1 * B1 + k[1] * B3 + k[2] * B4 + k[3] * B5 + k[4] * B6) * h;
            k[5] = sys.rhs_with_time_term(t_new, c_new, &x_new);
            self.stats.rhs_evals += 6;

            let e = (k1 * E1 + k[1] * E3 + k[2] * E4 + k[3] * E5 + k[4] * E6 + k[5] * E7) * h;
            let err = error_norm(&e, &x, &x_new, &self.opts, self.controlled);

            if err <= 1.0 {
                let h_next = self.ctrl.accept(h, err, rejected);
                // A step clamped to `t_stop` says nothing against the proposal it replaced.
                self.h = if clamped { h_next.max(h_prop) } else { h_next };
                self.k = k;
                self.h_last = h;
                self.t_prev = t;
                self.x_prev = x;
                self.f_prev = k1;
                self.t = t_new;
                self.x = x_new;
                self.f = k[5];
                self.stats.accepted += 1;
                return Ok(());
            }
            self.stats.rejected += 1;
            rejected = true;
            self.h = self.ctrl.reject(h, err);
        }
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

    /// Hairer's continuous extension of order 4 (free: it reuses the stages of the step).
    #[inline]
    fn dense(&self, t: f64) -> State<N> {
        let h = self.t - self.t_prev;
        if h == 0.0 {
            return self.x;
        }
        let s = (t - self.t_prev) / h;
        let s1 = 1.0 - s;
        let r = self.dense_coefficients();
        self.x_prev + (r[0] + (r[1] + (r[2] + r[3] * s1) * s) * s1) * s
    }

    fn h(&self) -> f64 {
        self.h
    }
    fn stats(&self) -> Stats {
        self.stats
    }
}

/// Rooted trees and the order conditions of Runge–Kutta methods (HNW I, Sec. II.2), for the
/// tableau tests of both adaptive methods.
#[cfg(test)]
pub(super) mod butcher {
    /// A rooted tree: its order (number of nodes), its subtrees (indices into the list it
    /// belongs to) and its density γ.
    pub struct Tree {
        pub order: usize,
        pub children: Vec<usize>,
        pub gamma: f64,
    }

    /// All rooted trees of order 1..=pmax, by increasing order, each once.
    pub fn trees(pmax: usize) -> Vec<Tree> {
        fn multisets(
            ts: &[Tree],
            rem: usize,
            max_idx: usize,
            cur: &mut Vec<usize>,
            out: &mut Vec<Vec<usize>>,
        ) {
            if rem == 0 {
                out.push(cur.clone());
                return;
            }
            for i in 0..=max_idx {
                if ts[i].order <= rem {
                    cur.push(i);
                    multisets(ts, rem - ts[i].order, i, cur, out);
                    cur.pop();
                }
            }
        }
        let mut ts = vec![Tree {
            order: 1,
            children: vec![],
            gamma: 1.0,
        }];
        for n in 2..=pmax {
            let mut sets = Vec::new();
            multisets(&ts, n - 1, ts.len() - 1, &mut Vec::new(), &mut sets);
            for children in sets {
                let gamma = n as f64 * children.iter().map(|&c| ts[c].gamma).product::<f64>();
                ts.push(Tree {
                    order: n,
                    children,
                    gamma,
                });
            }
        }
        ts
    }

    /// The stage values Φ_i(t) of every tree for the coupling matrix `a` (rows = stages).
    pub fn elementary(a: &[Vec<f64>], ts: &[Tree]) -> Vec<Vec<f64>> {
        let s = a.len();
        let mut phi: Vec<Vec<f64>> = Vec::with_capacity(ts.len());
        for t in ts {
            let mut p = vec![1.0; s];
            for &u in &t.children {
                for (i, pi) in p.iter_mut().enumerate() {
                    *pi *= (0..s).map(|j| a[i][j] * phi[u][j]).sum::<f64>();
                }
            }
            phi.push(p);
        }
        phi
    }

    /// The largest `|Σ w_i Φ_i(t) − θ^|t| / γ(t)|` over trees of order `lo..=hi` (θ = 1 for a
    /// method's weights; θ in (0, 1) for a continuous extension's weights `w(θ)`).
    pub fn max_defect(a: &[Vec<f64>], w: &[f64], theta: f64, lo: usize, hi: usize) -> f64 {
        let ts = trees(hi);
        let phi = elementary(a, &ts);
        ts.iter()
            .zip(&phi)
            .filter(|(t, _)| t.order >= lo)
            .map(|(t, p)| {
                let lhs: f64 = w.iter().zip(p).map(|(wi, pi)| wi * pi).sum();
                (lhs - theta.powi(t.order as i32) / t.gamma).abs()
            })
            .fold(0.0, f64::max)
    }

    #[test]
    fn tree_counts() {
        let ts = trees(8);
        let counts: Vec<usize> = (1..=8)
            .map(|n| ts.iter().filter(|t| t.order == n).count())
            .collect();
        assert_eq!(counts, [1, 1, 2, 4, 9, 20, 48, 115]);
    }

    #[test]
    fn rk4_satisfies_exactly_the_order_4_conditions() {
        let a = vec![
            vec![0.0; 4],
            vec![0.5, 0.0, 0.0, 0.0],
            vec![0.0, 0.5, 0.0, 0.0],
            vec![0.0, 0.0, 1.0, 0.0],
        ];
        let b = [1.0 / 6.0, 1.0 / 3.0, 1.0 / 3.0, 1.0 / 6.0];
        assert!(max_defect(&a, &b, 1.0, 1, 4) < 1e-15);
        assert!(max_defect(&a, &b, 1.0, 5, 5) > 1e-3);
    }
}

#[cfg(test)]
mod tests {
    use super::butcher::max_defect;
    use super::*;

    /// The tableau with the FSAL stage as 7th row (`a_7j = b_j`).
    fn tableau() -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
        let b = vec![B1, 0.0, B3, B4, B5, B6, 0.0];
        let a = vec![
            vec![0.0; 7],
            vec![A21, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![A31, A32, 0.0, 0.0, 0.0, 0.0, 0.0],
            vec![A41, A42, A43, 0.0, 0.0, 0.0, 0.0],
            vec![A51, A52, A53, A54, 0.0, 0.0, 0.0],
            vec![A61, A62, A63, A64, A65, 0.0, 0.0],
            b.clone(),
        ];
        let c = vec![0.0, C2, C3, C4, C5, 1.0, 1.0];
        (a, b, c)
    }

    /// Weights `w(θ)` of the continuous extension, `u(t + θh) = x + h Σ w_i(θ) k_i`, from the
    /// same constants the stepper uses.
    fn dense_weights(s: f64) -> Vec<f64> {
        let (_, b, _) = tableau();
        let d = [D1, 0.0, D3, D4, D5, D6, D7];
        let s1 = 1.0 - s;
        (0..7)
            .map(|i| {
                let e1 = if i == 0 { 1.0 } else { 0.0 };
                let e7 = if i == 6 { 1.0 } else { 0.0 };
                s * (b[i] + s1 * (e1 - b[i] + s * (2.0 * b[i] - e1 - e7 + s1 * d[i])))
            })
            .collect()
    }

    #[test]
    fn row_sums_and_weights() {
        let (a, b, c) = tableau();
        for i in 0..7 {
            let row: f64 = a[i].iter().sum();
            assert!((row - c[i]).abs() < 1e-15, "row {i}: {row} vs {}", c[i]);
        }
        assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
        let e = [E1, 0.0, E3, E4, E5, E6, E7];
        assert!(e.iter().sum::<f64>().abs() < 1e-16);
    }

    #[test]
    fn order_conditions() {
        let (a, b, _) = tableau();
        // Order 5, not 6.
        assert!(max_defect(&a, &b, 1.0, 1, 5) < 1e-14);
        assert!(max_defect(&a, &b, 1.0, 6, 6) > 1e-4);
        // The embedded b̂ = b − e: order 4, not 5.
        let e = [E1, 0.0, E3, E4, E5, E6, E7];
        let bhat: Vec<f64> = b.iter().zip(e).map(|(b, e)| b - e).collect();
        assert!(max_defect(&a, &bhat, 1.0, 1, 4) < 1e-14);
        assert!(max_defect(&a, &bhat, 1.0, 5, 5) > 1e-5);
        // The continuous extension: order 4 at every θ, and w(1) = b.
        for s in [0.1, 0.25, 0.5, 0.77, 0.9] {
            let w = dense_weights(s);
            let d = max_defect(&a, &w, s, 1, 4);
            assert!(d < 1e-14, "θ = {s}: defect {d:e}");
        }
        let w1 = dense_weights(1.0);
        assert!(w1.iter().zip(&b).all(|(w, b)| (w - b).abs() < 1e-15));
        assert!(max_defect(&a, &dense_weights(0.5), 0.5, 5, 5) > 1e-6);
    }

    /// A nonlinear, non-autonomous test system.
    struct Forced;
    impl OdeSystem<2> for Forced {
        fn rhs(&self, t: f64, x: &State<2>) -> State<2> {
            State::<2>::new(
                x[1],
                (1.7 * t).cos() - 0.1 * x[1] - x[0] - 0.5 * x[0].powi(3),
            )
        }
    }

    #[test]
    fn step_and_dense_output_match_the_tableau() {
        let (a, b, c) = tableau();
        let (t0, h) = (0.3, 0.2);
        let x0 = State::<2>::new(0.8, -0.4);
        // A generic explicit RK step over the full tableau.
        let mut k = [State::<2>::zeros(); 7];
        for i in 0..7 {
            let xi = x0 + (0..i).map(|j| k[j] * a[i][j]).sum::<State<2>>() * h;
            k[i] = Forced.rhs(t0 + c[i] * h, &xi);
        }
        let x1 = x0 + (0..7).map(|j| k[j] * b[j]).sum::<State<2>>() * h;

        let opts = AdaptiveOptions {
            h0: h,
            rtol: 1.0,
            atol: 1.0,
            ..Default::default()
        };
        let mut st = Dopri5::<2>::new(opts).unwrap();
        st.init(&Forced, t0, &x0);
        st.step(&Forced, f64::INFINITY).unwrap();
        assert_eq!(st.t(), t0 + h);
        assert!((st.x() - x1).amax() < 1e-15, "{:?} vs {x1:?}", st.x());
        assert!((st.dx() - k[6]).amax() < 1e-15);
        for s in [0.2, 0.5, 0.9] {
            let w = dense_weights(s);
            let u = x0 + (0..7).map(|j| k[j] * w[j]).sum::<State<2>>() * h;
            let d = st.dense(t0 + s * h);
            assert!((d - u).amax() < 1e-15, "θ = {s}: {d:?} vs {u:?}");
        }
        assert!((st.dense(t0) - x0).amax() < 1e-15);
        assert!((st.dense(t0 + h) - x1).amax() < 1e-15);
        assert_eq!(st.stats().rhs_evals, 1 + 6);
    }

    /// `x' = 1` until `t = 1`, then `x' = 1e8`: steps across the jump are rejected until the
    /// step size underflows.
    struct Jump;
    impl OdeSystem<1> for Jump {
        fn rhs(&self, t: f64, _x: &State<1>) -> State<1> {
            State::<1>::new(if t < 1.0 { 1.0 } else { 1e8 })
        }
    }

    #[test]
    fn dense_output_survives_the_rejected_attempts_of_a_failed_step() {
        let opts = AdaptiveOptions {
            h_min: 1e-4,
            ..Default::default()
        };
        let mut st = Dopri5::<1>::new(opts).unwrap();
        st.init(&Jump, 0.0, &State::<1>::zeros());
        let probe = |st: &Dopri5<1>| {
            let (t0, t1) = (st.t_prev(), st.t());
            [0.3, 0.5, 0.8].map(|s| st.dense(t0 + s * (t1 - t0))[0].to_bits())
        };
        let (e, t0, t1, before) = loop {
            let (t0, t1, before) = (st.t_prev(), st.t(), probe(&st));
            let rejected = st.stats().rejected;
            match st.step(&Jump, 2.0) {
                Ok(()) => continue,
                Err(e) => {
                    assert!(st.stats().rejected > rejected, "no rejected attempt: {e}");
                    break (e, t0, t1, before);
                }
            }
        };
        assert!(
            matches!(e, IntegrationError::StepSizeUnderflow { .. }),
            "{e}"
        );
        assert!(t0 < t1 && t1 < 1.0, "[{t0}, {t1}]");
        // The failed step's attempts did not touch the last accepted step's dense output...
        assert_eq!((st.t_prev(), st.t()), (t0, t1));
        assert_eq!(probe(&st), before);
        // ...which is that step's continuous extension (exact for x = t).
        let mid = 0.5 * (t0 + t1);
        assert!((st.dense(mid)[0] - mid).abs() < 1e-12);
    }

    #[test]
    fn controller_limits() {
        let opts = AdaptiveOptions::default();
        let mut c = Controller::new(0.2 - 0.75 * BETA, BETA, FAC_MIN, FAC_MAX, &opts);
        // Zero error: the largest growth.
        assert_eq!(c.accept(1.0, 0.0, false), FAC_MAX);
        // After a rejection the step may not grow.
        assert_eq!(c.accept(1.0, 0.0, true), 1.0);
        // A rejection shrinks, by at most FAC_MIN; NaN shrinks by FAC_MIN.
        let h = c.reject(1.0, 2.0);
        assert!(h < 1.0 && h > FAC_MIN, "{h}");
        assert_eq!(c.reject(1.0, 1e30), FAC_MIN);
        assert_eq!(c.reject(1.0, f64::NAN), FAC_MIN);
        // err = 1 with err_prev = 1: h_new = safety · h.
        c.accept(1.0, 1.0, false);
        assert!((c.accept(1.0, 1.0, false) - opts.safety).abs() < 1e-15);
    }
}
