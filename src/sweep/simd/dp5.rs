//! Lane-batched Dormand–Prince 5(4) for Eq 17: a step size, an accept/reject decision and a
//! controller history per lane.
//!
//! Each iteration every active lane attempts one step of its own size; the accept mask
//! (`err ≤ 1`) selects, lane by lane, the new state, FSAL stage and time or the old ones.
//! The method is the one of Hairer's `DOPRI5`: the Dormand–Prince tableau, the RMS error norm
//! with `sc = atol + rtol·max(|x_old|, |x_new|)`, the PI controller (`β = 0.04`,
//! `fac ∈ [0.2, 10]`, no growth right after a rejection; its `err^0.17` from controller-grade
//! `log2`/`exp2`), the 4th-order continuous extension (Shampine's coefficients; here only for the
//! extrema of `y`) and Hairer's initial step heuristic (computed per point in scalar
//! arithmetic, so it is the same for every kernel).
//!
//! Time is kept per lane as `n T + τ` (completed periods `n`, phase time `τ ∈ [0, T)`): the
//! stage forcing is `cos(Ω (τ + c h))`, with an argument below 2π, so the vectorized cosine
//! needs almost no range reduction and has no large-argument rounding. A step that would pass
//! `τ = T` (or stop short of it by less than 1 % of the step) ends exactly there, as the scalar
//! driver ends a step at each Poincaré time: the Poincaré point is then the 5th-order step
//! result, not the 4th-order continuous extension (whose error, of the size of the tolerance,
//! would dominate it), `τ` restarts at 0 and the proposal the clamp replaced is kept. No step
//! straddles a period boundary, so none straddles the recorded window's ends either.
//!
//! A lane whose point finished or failed takes the next point of the chunk at once (refill).
//!
//! With [`Dp5Options::lyapunov`] (`TAN`), each lane also carries the two tangent vectors of the
//! Lyapunov observer (`a' = J(t, y) a`, `J = [[0, 1], [−(α1 + 3 α2 y²), −γ]]`), integrated by
//! the same Runge–Kutta stages as the state with `J` at each stage's `y`, and their FSAL
//! stage. The step size is controlled by the state alone (as [`crate::integrate::Dopri5::controlling`]
//! on the reference path), so the state's steps and bits are those of the plain kernel. At each
//! period end (a step end) the frame is re-orthonormalised ([`crate::lyapunov::orthonormalise2`])
//! and its FSAL stage recomputed from the new frame.

use super::lanes::Lanes;
use super::math::{cos, exp2, log2};
use super::rk4::{MAX_LANES, hermite_root, next_valid_point, ydot_extremum};
use super::{Dp5Options, PointResult, fail_point, finish_point, push_sample};
use crate::integrate::{IntegrationError, State, Stats, initial_step};
use crate::lyapunov::{Exponents, estimate, reorthonormalise2};
use crate::models::Duffing;
use crate::sweep::PointError;
use crate::sweep::observe::WindowSummary;

const EMPTY: usize = usize::MAX;

// The Dormand–Prince 5(4) tableau.
const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// b − b̂ (the error estimate).
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Dense output (Hairer's CONTD5).
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Controller (Hairer): fac11 = err^(0.2 − 0.75 β), fac = fac11 / facold^β, h_new = h / fac
// with fac in [FACC2, FACC1] = [0.1, 5], i.e. the step changes by a factor in [0.2, 10].
const BETA: f64 = 0.04;
const EXPO1: f64 = 0.2 - BETA * 0.75;
/// log2 of facold's floor 1e-4 (also its initial value).
const LOG2_FACOLD_MIN: f64 = -13.287712379549449;
/// log2(FACC1) = log2(5).
const LOG2_FACC1: f64 = 2.321928094887362;
/// log2(FACC2) = log2(0.1).
const LOG2_FACC2: f64 = -std::f64::consts::LOG2_10;

/// One chunk of points for one kernel call.
pub(crate) struct Dp5Job<'a> {
    pub points: &'a [Duffing],
    pub out: &'a mut [PointResult],
    pub x0: super::Starts<'a>,
    pub opts: &'a Dp5Options,
}

/// Structure-of-arrays state of one group of lanes.
struct Slots {
    y: [f64; MAX_LANES],
    v: [f64; MAX_LANES],
    k1y: [f64; MAX_LANES],
    k1v: [f64; MAX_LANES],
    tau: [f64; MAX_LANES],
    h: [f64; MAX_LANES],
    /// log2(facold) of the controller.
    lfo: [f64; MAX_LANES],
    /// 1.0 when the last attempt was rejected.
    lastrej: [f64; MAX_LANES],
    /// Completed periods.
    n: [f64; MAX_LANES],
    acc: [f64; MAX_LANES],
    rej: [f64; MAX_LANES],
    gamma: [f64; MAX_LANES],
    a1: [f64; MAX_LANES],
    a2: [f64; MAX_LANES],
    delta: [f64; MAX_LANES],
    f: [f64; MAX_LANES],
    omega: [f64; MAX_LANES],
    period: [f64; MAX_LANES],
    hmax: [f64; MAX_LANES],
    active: [f64; MAX_LANES],
    ymin: [f64; MAX_LANES],
    ymax: [f64; MAX_LANES],
    /// `max |y'|` over the recorded window so far.
    vmax: [f64; MAX_LANES],
    /// `∫ y dt` over the part of the recorded window integrated so far.
    isum: [f64; MAX_LANES],
    evals0: [u64; MAX_LANES],
    point: [usize; MAX_LANES],
    /// The tangent frame `(a, b)` (columns) of the Lyapunov observer, its FSAL stage, and
    /// `3 α2`.
    ta1: [f64; MAX_LANES],
    ta2: [f64; MAX_LANES],
    tb1: [f64; MAX_LANES],
    tb2: [f64; MAX_LANES],
    ka1: [f64; MAX_LANES],
    ka2: [f64; MAX_LANES],
    kb1: [f64; MAX_LANES],
    kb2: [f64; MAX_LANES],
    a23: [f64; MAX_LANES],
    /// The stretchings `[ln r11, ln r22]` of each recorded period, per lane.
    logs: [Vec<[f64; 2]>; MAX_LANES],
}

impl Slots {
    fn new() -> Self {
        let z = [0.0; MAX_LANES];
        Self {
            y: z,
            v: z,
            k1y: z,
            k1v: z,
            tau: z,
            h: z,
            lfo: z,
            lastrej: z,
            n: z,
            acc: z,
            rej: z,
            gamma: z,
            a1: z,
            a2: z,
            delta: z,
            f: z,
            omega: z,
            period: [1.0; MAX_LANES],
            hmax: z,
            active: z,
            ymin: z,
            ymax: z,
            vmax: z,
            isum: z,
            evals0: [0; MAX_LANES],
            point: [EMPTY; MAX_LANES],
            ta1: z,
            ta2: z,
            tb1: z,
            tb2: z,
            ka1: z,
            ka2: z,
            kb1: z,
            kb2: z,
            a23: z,
            logs: std::array::from_fn(|_| Vec::new()),
        }
    }

    /// Makes `lane` idle with finite zeros everywhere.
    fn clear(&mut self, lane: usize) {
        for a in [
            &mut self.y,
            &mut self.v,
            &mut self.k1y,
            &mut self.k1v,
            &mut self.tau,
            &mut self.h,
            &mut self.gamma,
            &mut self.a1,
            &mut self.a2,
            &mut self.delta,
            &mut self.f,
            &mut self.omega,
            &mut self.hmax,
            &mut self.active,
            &mut self.ta1,
            &mut self.ta2,
            &mut self.tb1,
            &mut self.tb2,
            &mut self.ka1,
            &mut self.ka2,
            &mut self.kb1,
            &mut self.kb2,
            &mut self.a23,
        ] {
            a[lane] = 0.0;
        }
        self.period[lane] = 1.0;
        self.point[lane] = EMPTY;
    }

    /// Puts point `i` into `lane` at `t = 0`, with Hairer's initial step.
    fn load(&mut self, lane: usize, i: usize, p: &Duffing, x0: [f64; 2], opts: &Dp5Options) {
        let period = std::f64::consts::TAU / p.omega;
        let hmax = if opts.tol.h_max.is_infinite() {
            opts.h_max_fraction * period
        } else {
            opts.tol.h_max
        }
        .min(period);
        let xs = State::<2>::new(x0[0], x0[1]);
        // f(0, x0) with cos(0) = 1.
        let f0 = State::<2>::new(x0[1], p.p.forcing - p.internal(x0[0], x0[1]));
        let mut evals = 1u64;
        let tol = crate::integrate::AdaptiveOptions {
            h_max: hmax,
            ..opts.tol
        };
        let h0 = if opts.tol.h0 > 0.0 {
            opts.tol.h0
        } else {
            // Order argument 4 as in `integrate::Dopri5` (Hairer: error estimate O(h^5)).
            initial_step(p, 0.0, &xs, &f0, 4.0, &tol, &mut evals)
        };
        self.y[lane] = x0[0];
        self.v[lane] = x0[1];
        self.k1y[lane] = f0[0];
        self.k1v[lane] = f0[1];
        self.tau[lane] = 0.0;
        self.h[lane] = h0.min(hmax);
        self.lfo[lane] = LOG2_FACOLD_MIN;
        self.lastrej[lane] = 0.0;
        self.n[lane] = 0.0;
        self.acc[lane] = 0.0;
        self.rej[lane] = 0.0;
        self.gamma[lane] = p.p.gamma;
        self.a1[lane] = p.p.alpha1;
        self.a2[lane] = p.p.alpha2;
        self.delta[lane] = p.p.delta;
        self.f[lane] = p.p.forcing;
        self.omega[lane] = p.omega;
        self.period[lane] = period;
        self.hmax[lane] = hmax;
        self.active[lane] = 1.0;
        self.ymin[lane] = x0[0];
        self.ymax[lane] = x0[0];
        self.vmax[lane] = x0[1].abs();
        self.isum[lane] = 0.0;
        self.evals0[lane] = evals;
        self.point[lane] = i;
        if opts.lyapunov.is_some() {
            // The frame starts as the identity.
            (
                self.ta1[lane],
                self.ta2[lane],
                self.tb1[lane],
                self.tb2[lane],
            ) = (1.0, 0.0, 0.0, 1.0);
            self.a23[lane] = 3.0 * p.p.alpha2;
            self.tangent_fsal(lane);
            self.logs[lane].clear();
            self.logs[lane].reserve(opts.record as usize);
        }
    }

    /// The tangent frame's derivative `J(y) (a, b)` at the lane's state: the first stage of the
    /// next step after a load or a QR.
    fn tangent_fsal(&mut self, lane: usize) {
        let y = self.y[lane];
        let sy = self.a23[lane].mul_add(y * y, self.a1[lane]);
        let g = self.gamma[lane];
        self.ka1[lane] = self.ta2[lane];
        self.ka2[lane] = -sy.mul_add(self.ta1[lane], g * self.ta2[lane]);
        self.kb1[lane] = self.tb2[lane];
        self.kb2[lane] = -sy.mul_add(self.tb1[lane], g * self.tb2[lane]);
    }

    fn stats(&self, lane: usize) -> Stats {
        let acc = self.acc[lane] as u64;
        let rej = self.rej[lane] as u64;
        Stats {
            rhs_evals: self.evals0[lane] + 6 * (acc + rej),
            accepted: acc,
            rejected: rej,
        }
    }
}

/// Options as vectors.
#[derive(Clone, Copy)]
struct Consts<L> {
    rtol: L,
    atol: L,
    /// log2(safety factor).
    lsafe: L,
    hmin: L,
    bound: L,
    max_steps: L,
    transient: L,
    /// transient − 1
    transient_m1: L,
    /// transient + record − 1
    last: L,
    track: bool,
}

/// The acceleration of Eq 17, `g − γ y' − (α1 + α2 y²) y` with `g = F cos(Ωt) − Δ`.
#[inline(always)]
fn accel<L: Lanes>(y: L, v: L, g: L, gamma: L, a1: L, a2: L) -> L {
    let a = a2.mul_add(y.mul(y), a1);
    a.neg_mul_add(y, gamma.neg_mul_add(v, g))
}

/// One tangent vector `(q1, q2)` through the Dormand–Prince stages of a step of size `h`, with
/// its FSAL stage `(k1, k2)` and `sj[i] = α1 + 3 α2 y²` at the state's stages 2..=7 (stage 7 is
/// the step's end): `q1' = q2`, `q2' = −(sj q1 + γ q2)`, as the state's `y' = v` and
/// acceleration. Returns the vector at the step's end and its derivative there (the next FSAL
/// stage).
#[inline(always)]
fn tangent_step<L: Lanes>(h: L, q: (L, L), k1: (L, L), sj: &[L; 6], gamma: L) -> (L, L, L, L) {
    let d = |sj: L, q1: L, q2: L| L::splat(0.0).sub(sj.mul_add(q1, gamma.mul(q2)));
    let (q1, q2) = q;
    let (k1a, k1b) = k1;
    let a2 = h.mul_add(k1a.mul(L::splat(A21)), q1);
    let b2 = h.mul_add(k1b.mul(L::splat(A21)), q2);
    let (k2a, k2b) = (b2, d(sj[0], a2, b2));
    let a3 = h.mul_add(comb([k1a, k2a], [A31, A32]), q1);
    let b3 = h.mul_add(comb([k1b, k2b], [A31, A32]), q2);
    let (k3a, k3b) = (b3, d(sj[1], a3, b3));
    let a4 = h.mul_add(comb([k1a, k2a, k3a], [A41, A42, A43]), q1);
    let b4 = h.mul_add(comb([k1b, k2b, k3b], [A41, A42, A43]), q2);
    let (k4a, k4b) = (b4, d(sj[2], a4, b4));
    let a5 = h.mul_add(comb([k1a, k2a, k3a, k4a], [A51, A52, A53, A54]), q1);
    let b5 = h.mul_add(comb([k1b, k2b, k3b, k4b], [A51, A52, A53, A54]), q2);
    let (k5a, k5b) = (b5, d(sj[3], a5, b5));
    let c6 = [A61, A62, A63, A64, A65];
    let a6 = h.mul_add(comb([k1a, k2a, k3a, k4a, k5a], c6), q1);
    let b6 = h.mul_add(comb([k1b, k2b, k3b, k4b, k5b], c6), q2);
    let (k6a, k6b) = (b6, d(sj[4], a6, b6));
    let c7 = [A71, A73, A74, A75, A76];
    let an = h.mul_add(comb([k1a, k3a, k4a, k5a, k6a], c7), q1);
    let bn = h.mul_add(comb([k1b, k3b, k4b, k5b, k6b], c7), q2);
    (an, bn, bn, d(sj[5], an, bn))
}

#[inline(always)]
fn eq<L: Lanes>(a: L, b: L) -> L::M {
    L::m_and(L::le(a, b), L::le(b, a))
}

/// `k1·c1 + k2·c2 + …` for one component.
#[inline(always)]
fn comb<L: Lanes, const K: usize>(k: [L; K], c: [f64; K]) -> L {
    let mut s = k[0].mul(L::splat(c[0]));
    for i in 1..K {
        s = k[i].mul_add(L::splat(c[i]), s);
    }
    s
}

/// Evaluates the continuous extension with coefficients `r` at `θ`, and its θ-derivative.
#[inline(always)]
fn dense<L: Lanes>(r: &[L; 5], th: L) -> (L, L) {
    let one = L::splat(1.0);
    let u = one.sub(th);
    let c = u.mul_add(r[4], r[3]);
    let b = th.mul_add(c, r[2]);
    let a = u.mul_add(b, r[1]);
    let p = th.mul_add(a, r[0]);
    let dc = L::splat(0.0).sub(r[4]);
    let db = th.mul_add(dc, c);
    let da = u.mul_sub(db, b);
    let dp = th.mul_add(da, a);
    (p, dp)
}

/// Bit masks of what happened in one attempt, lane by lane.
#[derive(Clone, Copy, Default)]
struct Events {
    cross: u64,
    diverged: u64,
    underflow: u64,
    max_steps: u64,
}

impl Events {
    fn any(&self) -> u64 {
        self.cross | self.diverged | self.underflow | self.max_steps
    }
}

/// One step attempt for the `L::W` lanes starting at `at` (with the tangent frame when `TAN`).
#[inline(always)]
fn attempt<L: Lanes, const TAN: bool>(s: &mut Slots, at: usize, k: &Consts<L>) -> Events {
    // Plain macros, not closures: closures would be compiled without the entry point's
    // target features and could keep the intrinsics out of line.
    macro_rules! ld {
        ($a:expr) => {
            L::load(&$a[at..])
        };
    }
    macro_rules! st {
        ($x:expr, $a:expr) => {
            $x.store(&mut $a[at..])
        };
    }
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let act = L::lt(L::splat(0.5), ld!(s.active));
    let (y, v, k1y, k1v) = (ld!(s.y), ld!(s.v), ld!(s.k1y), ld!(s.k1v));
    let (tau, period, omega) = (ld!(s.tau), ld!(s.period), ld!(s.omega));
    let (gamma, a1, a2, delta, f) = (ld!(s.gamma), ld!(s.a1), ld!(s.a2), ld!(s.delta), ld!(s.f));
    let hmax = ld!(s.hmax);
    let hp = ld!(s.h).min(hmax);
    // Clamp to the period boundary (as `integrate::dopri5::clamp_step`): `cross` lanes end
    // their step exactly at `τ = T`.
    let rest = period.sub(tau);
    let clamp = L::le(period, L::splat(1.01).mul_add(hp, tau));
    let h = L::select(clamp, rest, hp);

    // Forcing at the stage phases Ω (τ + c h); c6 = c7 = 1.
    macro_rules! g {
        ($c:expr) => {
            f.mul_sub(cos(omega.mul(h.mul_add(L::splat($c), tau))), delta)
        };
    }
    let (g2, g3, g4, g5, g6) = (g!(C2), g!(C3), g!(C4), g!(C5), g!(1.0));
    macro_rules! acc {
        ($yy:expr, $vv:expr, $gg:expr) => {
            accel($yy, $vv, $gg, gamma, a1, a2)
        };
    }
    let y2 = h.mul_add(k1y.mul(L::splat(A21)), y);
    let v2 = h.mul_add(k1v.mul(L::splat(A21)), v);
    let (k2y, k2v) = (v2, acc!(y2, v2, g2));
    let y3 = h.mul_add(comb([k1y, k2y], [A31, A32]), y);
    let v3 = h.mul_add(comb([k1v, k2v], [A31, A32]), v);
    let (k3y, k3v) = (v3, acc!(y3, v3, g3));
    let y4 = h.mul_add(comb([k1y, k2y, k3y], [A41, A42, A43]), y);
    let v4 = h.mul_add(comb([k1v, k2v, k3v], [A41, A42, A43]), v);
    let (k4y, k4v) = (v4, acc!(y4, v4, g4));
    let y5 = h.mul_add(comb([k1y, k2y, k3y, k4y], [A51, A52, A53, A54]), y);
    let v5 = h.mul_add(comb([k1v, k2v, k3v, k4v], [A51, A52, A53, A54]), v);
    let (k5y, k5v) = (v5, acc!(y5, v5, g5));
    let c6 = [A61, A62, A63, A64, A65];
    let y6 = h.mul_add(comb([k1y, k2y, k3y, k4y, k5y], c6), y);
    let v6 = h.mul_add(comb([k1v, k2v, k3v, k4v, k5v], c6), v);
    let (k6y, k6v) = (v6, acc!(y6, v6, g6));
    let c7 = [A71, A73, A74, A75, A76];
    let yn = h.mul_add(comb([k1y, k3y, k4y, k5y, k6y], c7), y);
    let vn = h.mul_add(comb([k1v, k3v, k4v, k5v, k6v], c7), v);
    let (k7y, k7v) = (vn, acc!(yn, vn, g6));

    // Error estimate, RMS norm, squared: err² = ((ey/sy)² + (ev/sv)²)/2, one division.
    let ce = [E1, E3, E4, E5, E6, E7];
    let ey = h.mul(comb([k1y, k3y, k4y, k5y, k6y, k7y], ce));
    let ev = h.mul(comb([k1v, k3v, k4v, k5v, k6v, k7v], ce));
    let sy = k.rtol.mul_add(y.abs().max(yn.abs()), k.atol);
    let sv = k.rtol.mul_add(v.abs().max(vn.abs()), k.atol);
    let (sy2, sv2) = (sy.mul(sy), sv.mul(sv));
    let num = ev.mul(ev).mul_add(sy2, ey.mul(ey).mul(sv2));
    let err2 = num.div(sy2.mul(sv2).mul(L::splat(2.0)));
    // NaN or ∞ (a blown-up trial) count as a huge error: reject and shrink.
    let big = L::splat(1e300);
    let err2 = L::select(L::le(err2, big), err2, big);

    // Hairer's PI controller in the log2 domain (no division, no power):
    //   accepted: h_new = h / clamp(err^0.17 / facold^β / safe, 0.1, 5)
    //   rejected: h_new = h / min(err^0.17 / safe, 5)
    let lerr = L::splat(0.5).mul(log2(err2.max(L::splat(1e-60))));
    let lfo = ld!(s.lfo);
    let accept = L::m_and(act, L::le(err2, one));
    let e_rej = k.lsafe.sub(L::splat(EXPO1).mul(lerr));
    let e_acc = L::splat(BETA)
        .mul_add(lfo, e_rej)
        .max(L::splat(-LOG2_FACC1))
        .min(L::splat(-LOG2_FACC2));
    let e_rej = e_rej.max(L::splat(-LOG2_FACC1));
    let hnew = h.mul(exp2(L::select(accept, e_acc, e_rej)));
    let lastrej = L::lt(L::splat(0.5), ld!(s.lastrej));
    let h_acc = hnew.min(hmax);
    let h_acc = L::select(lastrej, h_acc.min(h), h_acc);
    // A step clamped to the boundary says nothing against the proposal it replaced.
    let h_acc = L::select(clamp, h_acc.max(hp), h_acc);
    let hnew = L::select(accept, h_acc, hnew);
    let lfo = L::select(accept, lerr.max(L::splat(LOG2_FACOLD_MIN)), lfo);
    let nacc = ld!(s.acc).add(L::select(accept, one, zero));
    let nrej = ld!(s.rej).add(L::select(L::m_andnot(act, accept), one, zero));

    let cross = L::m_and(accept, clamp);
    let n = ld!(s.n);
    let inside = L::m_and(L::le(yn.abs(), k.bound), L::le(vn.abs(), k.bound));
    let diverged = L::m_andnot(accept, inside);
    let underflow = L::m_and(act, L::lt(hnew, k.hmin));
    let max_steps = L::m_and(act, L::le(k.max_steps, nacc.add(nrej)));

    let mut ymin = ld!(s.ymin);
    let mut ymax = ld!(s.ymax);
    let mut isum = ld!(s.isum);
    if k.track {
        // Steps of the recorded window [transient T, (transient + record) T]; no step straddles
        // its ends. The mean: the quintic Hermite quadrature from the end data (as the scalar
        // sweep path); the range: the window's end values and the extrema inside the steps.
        let in_win = L::m_and(accept, L::le(k.transient, n));
        let q = h.mul(
            L::splat(0.5).mul(y.add(yn)).add(
                h.mul(
                    L::splat(0.1)
                        .mul(v.sub(vn))
                        .add(h.mul(k1v.add(k7v).mul(L::splat(1.0 / 120.0)))),
                ),
            ),
        );
        isum = isum.add(L::select(in_win, q, zero));
        let start = L::m_and(cross, eq(n, k.transient_m1));
        ymin = L::select(start, yn, ymin);
        ymax = L::select(start, yn, ymax);
        let end = L::m_and(cross, eq(n, k.last));
        ymin = L::select(end, ymin.min(yn), ymin);
        ymax = L::select(end, ymax.max(yn), ymax);
        // (The peak of |y'| takes the window's end values in `run`, at the period crossings.)
        // The extrema of y' where y'' (the FSAL stages) changes sign, as in the RK4 kernel.
        let bend = L::m_and(in_win, L::lt(k1v.mul(k7v), zero));
        if L::m_any(bend) {
            let vmax = ld!(s.vmax);
            let d = ydot_extremum(y, v, k1v, yn, vn, k7v, h).abs();
            st!(L::select(bend, vmax.max(d), vmax), s.vmax);
        }
        let turn = L::m_and(in_win, L::le(v.mul(vn), zero));
        if L::m_any(turn) {
            let ydiff = yn.sub(y);
            let vdiff = vn.sub(v);
            let by = h.mul_sub(k1y, ydiff);
            let bv = h.mul_sub(k1v, vdiff);
            let cd = [D1, D3, D4, D5, D6, D7];
            let ry = [
                y,
                ydiff,
                by,
                ydiff.sub(h.mul(k7y)).sub(by),
                h.mul(comb([k1y, k3y, k4y, k5y, k6y, k7y], cd)),
            ];
            let rv = [
                v,
                vdiff,
                bv,
                vdiff.sub(h.mul(k7v)).sub(bv),
                h.mul(comb([k1v, k3v, k4v, k5v, k6v, k7v], cd)),
            ];
            let th0 = hermite_root(y, v, yn, vn, h);
            let (pv, dpv) = dense(&rv, th0);
            let th1 = th0.sub(pv.div(dpv));
            let ok = L::le(th1.sub(th0).abs(), one);
            let th = L::select(ok, th1, th0).min(one).max(zero);
            let (e, _) = dense(&ry, th);
            ymin = L::select(turn, ymin.min(e), ymin);
            ymax = L::select(turn, ymax.max(e), ymax);
        }
    }

    if TAN {
        // The tangent frame through the same stages (J at each stage's y); kept on rejection.
        let (a23, a1c) = (ld!(s.a23), a1);
        let sj = [y2, y3, y4, y5, y6, yn].map(|yy| a23.mul_add(yy.mul(yy), a1c));
        let (ta1, ta2, ka1, ka2) = (ld!(s.ta1), ld!(s.ta2), ld!(s.ka1), ld!(s.ka2));
        let (na1, na2, nk1, nk2) = tangent_step(h, (ta1, ta2), (ka1, ka2), &sj, gamma);
        st!(L::select(accept, na1, ta1), s.ta1);
        st!(L::select(accept, na2, ta2), s.ta2);
        st!(L::select(accept, nk1, ka1), s.ka1);
        st!(L::select(accept, nk2, ka2), s.ka2);
        let (tb1, tb2, kb1, kb2) = (ld!(s.tb1), ld!(s.tb2), ld!(s.kb1), ld!(s.kb2));
        let (nb1, nb2, nk1, nk2) = tangent_step(h, (tb1, tb2), (kb1, kb2), &sj, gamma);
        st!(L::select(accept, nb1, tb1), s.tb1);
        st!(L::select(accept, nb2, tb2), s.tb2);
        st!(L::select(accept, nk1, kb1), s.kb1);
        st!(L::select(accept, nk2, kb2), s.kb2);
    }
    st!(L::select(accept, yn, y), s.y);
    st!(L::select(accept, vn, v), s.v);
    st!(L::select(accept, k7y, k1y), s.k1y);
    st!(L::select(accept, k7v, k1v), s.k1v);
    let tau_new = L::select(cross, zero, tau.add(h));
    st!(L::select(accept, tau_new, tau), s.tau);
    st!(n.add(L::select(cross, one, zero)), s.n);
    st!(hnew, s.h);
    st!(lfo, s.lfo);
    st!(L::select(accept, zero, one), s.lastrej);
    st!(nacc, s.acc);
    st!(nrej, s.rej);
    st!(ymin, s.ymin);
    st!(ymax, s.ymax);
    st!(isum, s.isum);
    Events {
        cross: L::m_bits(cross) << at,
        diverged: L::m_bits(diverged) << at,
        underflow: L::m_bits(underflow) << at,
        max_steps: L::m_bits(max_steps) << at,
    }
}

/// Integrates every point of `job` with a group of `V` vectors of `L` lanes.
#[inline(always)]
pub(crate) fn run<L: Lanes, const V: usize>(job: Dp5Job<'_>) {
    if job.opts.lyapunov.is_some() {
        run_with::<L, V, true>(job)
    } else {
        run_with::<L, V, false>(job)
    }
}

#[inline(always)]
fn run_with<L: Lanes, const V: usize, const TAN: bool>(job: Dp5Job<'_>) {
    let nl = L::W * V;
    assert!(nl <= MAX_LANES, "group of {nl} lanes exceeds {MAX_LANES}");
    let Dp5Job {
        points,
        out,
        x0,
        opts,
    } = job;
    let total = opts.transient + opts.record;
    // The Lyapunov observer's frame starts (as the identity) at this period.
    let frame_start = opts
        .lyapunov
        .map(|l| l.frame_start(opts.transient as u64))
        .filter(|&n| n > 0);
    let k = Consts {
        rtol: L::splat(opts.tol.rtol),
        atol: L::splat(opts.tol.atol),
        lsafe: L::splat(opts.tol.safety.log2()),
        hmin: L::splat(opts.tol.h_min),
        bound: L::splat(opts.divergence_bound),
        max_steps: L::splat(opts.max_steps as f64),
        transient: L::splat(opts.transient as f64),
        transient_m1: L::splat(opts.transient as f64 - 1.0),
        last: L::splat(total as f64 - 1.0),
        track: opts.track_range,
    };
    let mut s = Slots::new();
    let mut next = 0usize;
    loop {
        let mut any_active = false;
        for lane in 0..nl {
            if s.point[lane] == EMPTY {
                s.clear(lane);
                if let Some(i) = next_valid_point(points, out, &mut next, opts.record, x0) {
                    s.load(lane, i, &points[i], x0.at(i), opts);
                }
            }
            any_active |= s.point[lane] != EMPTY;
        }
        if !any_active {
            break;
        }
        let mut ev = Events::default();
        for i in 0..V {
            let e = attempt::<L, TAN>(&mut s, i * L::W, &k);
            ev.cross |= e.cross;
            ev.diverged |= e.diverged;
            ev.underflow |= e.underflow;
            ev.max_steps |= e.max_steps;
        }
        let mut bits = ev.any();
        while bits != 0 {
            let lane = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            let b = 1u64 << lane;
            let i = s.point[lane];
            let r = &mut out[i];
            let t = s.n[lane] * s.period[lane] + s.tau[lane];
            if ev.diverged & b != 0 {
                let (y, v) = (s.y[lane], s.v[lane]);
                fail(
                    &mut s,
                    lane,
                    r,
                    IntegrationError::Diverged {
                        t,
                        norm: super::math::max_abs(y, v),
                        bound: opts.divergence_bound,
                    },
                );
                continue;
            }
            if ev.cross & b != 0 {
                let n = s.n[lane] as u32;
                if n == opts.transient {
                    // The window starts: the peak of |y'| from its start value.
                    s.vmax[lane] = s.v[lane].abs();
                }
                if n > opts.transient {
                    push_sample(r, s.y[lane], s.v[lane]);
                }
                if TAN {
                    // The Lyapunov observer: QR of the tangent frame at every period end.
                    let mut a = [s.ta1[lane], s.ta2[lane]];
                    let mut b = [s.tb1[lane], s.tb2[lane]];
                    let qr = reorthonormalise2(&mut a, &mut b, t);
                    match qr {
                        Ok(logs) => {
                            [s.ta1[lane], s.ta2[lane]] = a;
                            [s.tb1[lane], s.tb2[lane]] = b;
                            if frame_start == Some(n as u64) {
                                // The frame starts again as the identity (the periods before
                                // only kept it finite).
                                (s.ta1[lane], s.ta2[lane], s.tb1[lane], s.tb2[lane]) =
                                    (1.0, 0.0, 0.0, 1.0);
                            }
                            s.tangent_fsal(lane);
                            if n > opts.transient {
                                s.logs[lane].push(logs);
                            }
                        }
                        Err(e) => {
                            r.stats = s.stats(lane);
                            r.outcome = Err(PointError::Lyapunov(e));
                            s.point[lane] = EMPTY;
                            s.active[lane] = 0.0;
                            continue;
                        }
                    }
                }
                if n == total {
                    let window = opts.track_range.then(|| WindowSummary {
                        amplitude: 0.5 * (s.ymax[lane] - s.ymin[lane]),
                        mean: s.isum[lane] / (opts.record as f64 * s.period[lane]),
                        max_abs_ydot: s.vmax[lane].max(s.v[lane].abs()),
                    });
                    let end = [s.y[lane], s.v[lane]];
                    finish_point(r, end, window, s.stats(lane), &opts.period);
                    if let (true, Some(l), Ok(resp)) = (TAN, &opts.lyapunov, &mut r.outcome) {
                        let (lambda, stderr) = estimate(&s.logs[lane], s.period[lane], l.blocks);
                        resp.lyapunov = Some(Exponents {
                            lambda,
                            stderr,
                            sum_error: lambda[0] + lambda[1] + points[i].p.gamma,
                        });
                    }
                    s.point[lane] = EMPTY;
                    s.active[lane] = 0.0;
                    continue;
                }
            }
            if ev.underflow & b != 0 {
                let h = s.h[lane];
                fail(
                    &mut s,
                    lane,
                    r,
                    IntegrationError::StepSizeUnderflow { t, h },
                );
            } else if ev.max_steps & b != 0 {
                let h = s.h[lane];
                fail(
                    &mut s,
                    lane,
                    r,
                    IntegrationError::MaxStepsExceeded {
                        t,
                        h,
                        max_steps: opts.max_steps,
                    },
                );
            }
        }
    }
}

fn fail(s: &mut Slots, lane: usize, r: &mut PointResult, e: IntegrationError) {
    fail_point(r, e, s.stats(lane));
    s.point[lane] = EMPTY;
    s.active[lane] = 0.0;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn controller_constants_are_the_logs_they_name() {
        assert_eq!(LOG2_FACOLD_MIN, 1e-4f64.log2());
        assert_eq!(LOG2_FACC1, 5f64.log2());
        assert!((LOG2_FACC2 - 0.1f64.log2()).abs() < 1e-15);
        assert!((EXPO1 - 0.17).abs() < 1e-15);
    }
}
