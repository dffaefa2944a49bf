//! Lane-batched classic RK4 for Eq 17 with steps aligned to each lane's forcing period.
//!
//! Lane `i` integrates point `i` with `h_i = T_i / n` (`n` steps per period). The stage times of
//! step `j` in period `k` are `k T_i + (j + c) h_i` with `c ∈ {0, 1/2, 1}`, so the forcing phases
//! `Ω_i t = 2π k + 2π (j + c) / n` are the same for every lane and every period: the cosine is a
//! table of `2n + 1` values `cos(2π m / 2n)`, computed once per sweep from exact integer
//! phases, and every lane reads the same (broadcast) entry. No transcendental call and no
//! recurrence error: the table entries are within 1 ulp of the exact cosines, whereas a scalar
//! loop that evaluates `cos(Ω t)` carries the rounding of `Ω t` (about `ulp(Ω t) ≈ 1e-12` rad
//! near `t = 700 T`).
//!
//! All lanes of a group are in phase at period boundaries, so lanes are refilled there: a
//! lane whose point finished or failed takes the next point of the chunk and starts its own
//! period 0 while the others go on. A point's result is therefore a pure function of its
//! parameters, whatever lane, group or thread it ran in.
//!
//! Divergence is checked at each period end (`|y|, |y'| ≤ bound`, which also rejects NaN and
//! infinity); the failing step is then located exactly by re-running that lane's period from
//! its saved start state with a check after every step (same arithmetic, so the same values).

use super::lanes::Lanes;
use super::{PointResult, Rk4Options, fail_point, finish_point, push_sample, start_point};
use crate::integrate::{IntegrationError, Stats};
use crate::lyapunov::{Exponents, estimate, reorthonormalise2};
use crate::models::Duffing;
use crate::sweep::PointError;
use crate::sweep::observe::WindowSummary;

/// The most lanes one group (vectors × lanes per vector) may have.
pub(crate) const MAX_LANES: usize = 64;
const EMPTY: usize = usize::MAX;

/// `cos(2π j / n)` for `j = 0..=n` and `cos(2π (j + 1/2) / n)` for `j = 0..n`.
#[derive(Debug, Clone)]
pub(crate) struct CosTable {
    full: Vec<f64>,
    half: Vec<f64>,
}

/// `cos(2π p / m)` from the exact integer phase `p / m`, reduced to `[−π, π]` first.
fn cos_turn(p: u64, m: u64) -> f64 {
    let p = p % m;
    let a = if 2 * p <= m {
        p as f64
    } else {
        p as f64 - m as f64
    };
    (std::f64::consts::TAU * a / m as f64).cos()
}

impl CosTable {
    pub(crate) fn new(steps: u32) -> Self {
        let n = steps as u64;
        Self {
            full: (0..=n).map(|j| cos_turn(2 * j, 2 * n)).collect(),
            half: (0..n).map(|j| cos_turn(2 * j + 1, 2 * n)).collect(),
        }
    }
}

/// One chunk of points for one kernel call.
pub(crate) struct Rk4Job<'a> {
    pub points: &'a [Duffing],
    pub out: &'a mut [PointResult],
    pub x0: super::Starts<'a>,
    pub opts: &'a Rk4Options,
    pub table: &'a CosTable,
}

/// Per-lane coefficients, as vectors.
#[derive(Clone, Copy)]
struct Prm<L> {
    gamma: L,
    a1: L,
    a2: L,
    delta: L,
    f: L,
    h: L,
    hh: L,
    h6: L,
    /// `h²/6`.
    hh6: L,
}

/// Structure-of-arrays state of one group of lanes.
struct Slots {
    y: [f64; MAX_LANES],
    v: [f64; MAX_LANES],
    gamma: [f64; MAX_LANES],
    a1: [f64; MAX_LANES],
    a2: [f64; MAX_LANES],
    delta: [f64; MAX_LANES],
    f: [f64; MAX_LANES],
    h: [f64; MAX_LANES],
    hh: [f64; MAX_LANES],
    h6: [f64; MAX_LANES],
    hh6: [f64; MAX_LANES],
    ymin: [f64; MAX_LANES],
    ymax: [f64; MAX_LANES],
    /// `max |y'|` over the located extrema of `y'` in the recorded window so far.
    vmax: [f64; MAX_LANES],
    /// Sums over the recorded window's steps of `y` and `y''` at each step start (the mean).
    sum_y: [f64; MAX_LANES],
    sum_a: [f64; MAX_LANES],
    /// The state at the window start.
    y_win: [f64; MAX_LANES],
    v_win: [f64; MAX_LANES],
    y_start: [f64; MAX_LANES],
    v_start: [f64; MAX_LANES],
    period: [f64; MAX_LANES],
    /// Completed periods.
    n: [u32; MAX_LANES],
    /// The point this lane integrates, or `EMPTY`.
    point: [usize; MAX_LANES],
    /// The tangent frame `(a, b)` (columns) of the Lyapunov observer, and `3 α2`.
    ta1: [f64; MAX_LANES],
    ta2: [f64; MAX_LANES],
    tb1: [f64; MAX_LANES],
    tb2: [f64; MAX_LANES],
    a23: [f64; MAX_LANES],
    /// The stretchings `[ln r11, ln r22]` of each recorded period, per lane.
    logs: [Vec<[f64; 2]>; MAX_LANES],
}

impl Slots {
    fn new() -> Self {
        Self {
            y: [0.0; MAX_LANES],
            v: [0.0; MAX_LANES],
            gamma: [0.0; MAX_LANES],
            a1: [0.0; MAX_LANES],
            a2: [0.0; MAX_LANES],
            delta: [0.0; MAX_LANES],
            f: [0.0; MAX_LANES],
            h: [0.0; MAX_LANES],
            hh: [0.0; MAX_LANES],
            h6: [0.0; MAX_LANES],
            hh6: [0.0; MAX_LANES],
            ymin: [0.0; MAX_LANES],
            ymax: [0.0; MAX_LANES],
            vmax: [0.0; MAX_LANES],
            sum_y: [0.0; MAX_LANES],
            sum_a: [0.0; MAX_LANES],
            y_win: [0.0; MAX_LANES],
            v_win: [0.0; MAX_LANES],
            y_start: [0.0; MAX_LANES],
            v_start: [0.0; MAX_LANES],
            period: [0.0; MAX_LANES],
            n: [0; MAX_LANES],
            point: [EMPTY; MAX_LANES],
            ta1: [0.0; MAX_LANES],
            ta2: [0.0; MAX_LANES],
            tb1: [0.0; MAX_LANES],
            tb2: [0.0; MAX_LANES],
            a23: [0.0; MAX_LANES],
            logs: std::array::from_fn(|_| Vec::new()),
        }
    }

    /// Puts point `i` into `lane`, at rest in period 0.
    fn load(&mut self, lane: usize, i: usize, p: &Duffing, x0: [f64; 2], steps: u32) {
        let period = std::f64::consts::TAU / p.omega;
        let h = period / steps as f64;
        self.y[lane] = x0[0];
        self.v[lane] = x0[1];
        self.gamma[lane] = p.p.gamma;
        self.a1[lane] = p.p.alpha1;
        self.a2[lane] = p.p.alpha2;
        self.delta[lane] = p.p.delta;
        self.f[lane] = p.p.forcing;
        self.h[lane] = h;
        self.hh[lane] = 0.5 * h;
        self.h6[lane] = h / 6.0;
        self.hh6[lane] = h * h / 6.0;
        self.period[lane] = period;
        self.n[lane] = 0;
        self.point[lane] = i;
        self.ta1[lane] = 1.0;
        self.ta2[lane] = 0.0;
        self.tb1[lane] = 0.0;
        self.tb2[lane] = 1.0;
        self.a23[lane] = 3.0 * p.p.alpha2;
        self.logs[lane].clear();
    }

    /// Makes `lane` idle: zero coefficients and step, so it keeps `y = 0`, `y' = 1` (finite,
    /// and never an extremum: `y'` keeps its sign), and `Δ = −1`, so that its own `y'' = 1`
    /// keeps its sign too (with a shared forcing it takes the other lanes', which turns twice
    /// a period).
    fn clear(&mut self, lane: usize) {
        self.v[lane] = 1.0;
        for a in [
            &mut self.y,
            &mut self.gamma,
            &mut self.a1,
            &mut self.a2,
            &mut self.delta,
            &mut self.f,
            &mut self.h,
            &mut self.hh,
            &mut self.h6,
            &mut self.hh6,
            &mut self.ta1,
            &mut self.ta2,
            &mut self.tb1,
            &mut self.tb2,
            &mut self.a23,
        ] {
            a[lane] = 0.0;
        }
        self.delta[lane] = -1.0;
        self.point[lane] = EMPTY;
    }

    fn prm<L: Lanes>(&self, at: usize) -> Prm<L> {
        let r = at..at + L::W;
        Prm {
            gamma: L::load(&self.gamma[r.clone()]),
            a1: L::load(&self.a1[r.clone()]),
            a2: L::load(&self.a2[r.clone()]),
            delta: L::load(&self.delta[r.clone()]),
            f: L::load(&self.f[r.clone()]),
            h: L::load(&self.h[r.clone()]),
            hh: L::load(&self.hh[r.clone()]),
            h6: L::load(&self.h6[r.clone()]),
            hh6: L::load(&self.hh6[r]),
        }
    }

    fn prm_of_lane<L: Lanes>(&self, lane: usize) -> Prm<L> {
        Prm {
            gamma: L::splat(self.gamma[lane]),
            a1: L::splat(self.a1[lane]),
            a2: L::splat(self.a2[lane]),
            delta: L::splat(self.delta[lane]),
            f: L::splat(self.f[lane]),
            h: L::splat(self.h[lane]),
            hh: L::splat(self.hh[lane]),
            h6: L::splat(self.h6[lane]),
            hh6: L::splat(self.hh6[lane]),
        }
    }
}

/// Whether a point can be integrated; the error names the bad value.
pub(crate) fn check_point(p: &Duffing) -> Result<(), IntegrationError> {
    if !(p.omega.is_finite() && p.omega > 0.0) {
        return Err(IntegrationError::InvalidOption(format!(
            "forcing frequency Ω = {} must be finite and > 0",
            p.omega
        )));
    }
    let q = &p.p;
    for (name, v) in [
        ("gamma", q.gamma),
        ("alpha1", q.alpha1),
        ("alpha2", q.alpha2),
        ("delta", q.delta),
        ("forcing", q.forcing),
    ] {
        if !v.is_finite() {
            return Err(IntegrationError::InvalidOption(format!(
                "{name} = {v} must be finite"
            )));
        }
    }
    Ok(())
}

/// The next point of a chunk that can be integrated, from `*next` on (both kernels refill idle
/// lanes with it): every point passed over has its result reset, and one that cannot be
/// integrated ([`check_point`]) gets its failure and is skipped.
pub(crate) fn next_valid_point(
    points: &[Duffing],
    out: &mut [PointResult],
    next: &mut usize,
    record: u32,
    x0: super::Starts<'_>,
) -> Option<usize> {
    while *next < points.len() {
        let i = *next;
        *next += 1;
        start_point(&mut out[i], record as usize, x0.at(i));
        match check_point(&points[i]) {
            Ok(()) => return Some(i),
            Err(e) => fail_point(&mut out[i], e, Stats::default()),
        }
    }
    None
}

/// The acceleration of Eq 17, `g − γ y' − (α1 + α2 y²) y` with `g = F cos(Ωt) − Δ`.
#[inline(always)]
fn accel<L: Lanes>(y: L, v: L, g: L, p: &Prm<L>) -> L {
    let a = p.a2.mul_add(y.mul(y), p.a1);
    a.neg_mul_add(y, p.gamma.neg_mul_add(v, g))
}

/// `F cos − Δ` at the three stage phases of step `j`, lane by lane.
#[inline(always)]
fn forcing<L: Lanes>(p: &Prm<L>, tab: &CosTable, j: usize) -> (L, L, L) {
    (
        p.f.mul_sub(L::splat(tab.full[j]), p.delta),
        p.f.mul_sub(L::splat(tab.half[j]), p.delta),
        p.f.mul_sub(L::splat(tab.full[j + 1]), p.delta),
    )
}

/// `F cos − Δ` at the stage phases for a group whose lanes share `F` and `Δ` (every Ω sweep):
/// one broadcast per stage instead of a multiply-subtract per lane. The entries are computed
/// with the lane type's own `mul_sub`, so they equal the per-lane values bit for bit.
struct SharedForcing {
    f: f64,
    delta: f64,
    full: Vec<f64>,
    half: Vec<f64>,
}

impl SharedForcing {
    fn new() -> Self {
        Self {
            f: f64::NAN,
            delta: f64::NAN,
            full: Vec::new(),
            half: Vec::new(),
        }
    }

    /// Makes the table hold `F`, `Δ` (recomputed only when they change).
    fn set<L: Lanes>(&mut self, f: f64, delta: f64, tab: &CosTable) {
        if f.to_bits() == self.f.to_bits() && delta.to_bits() == self.delta.to_bits() {
            return;
        }
        let g = |c: f64| {
            let mut buf = [0.0; MAX_LANES];
            L::splat(f)
                .mul_sub(L::splat(c), L::splat(delta))
                .store(&mut buf);
            buf[0]
        };
        self.full = tab.full.iter().map(|&c| g(c)).collect();
        self.half = tab.half.iter().map(|&c| g(c)).collect();
        self.f = f;
        self.delta = delta;
    }
}

/// One RK4 step of Eq 17; `g0`, `gh`, `g1` are `F cos(Ω t) − Δ` at the start, the midpoint
/// and the end of the step.
#[inline(always)]
fn rk4_step<L: Lanes>(y: L, v: L, p: &Prm<L>, g0: L, gh: L, g1: L) -> (L, L, L) {
    let k1 = accel(y, v, g0, p);
    let (y1, v1) = rk4_step_from(y, v, k1, p, gh, g1);
    (y1, v1, k1)
}

/// [`rk4_step`] with its first stage `k1 = y''(t0)` given (the window observers carry the
/// acceleration at the step end into the next step, where it is that step's `k1`, bit for bit:
/// same state, same forcing entry). Returns the new `(y, y')`.
#[inline(always)]
fn rk4_step_from<L: Lanes>(y: L, v: L, k1: L, p: &Prm<L>, gh: L, g1: L) -> (L, L) {
    let (y1, v1, _) = rk4_stages(y, v, k1, p, gh, g1);
    (y1, v1)
}

/// [`rk4_step_from`]'s step, also returning `y` at the four stages (for the tangent dynamics).
///
/// `v + (k1 + 2 k2 + 2 k3 + k4) h/6`, the sum accumulated as the stages go so that each stage
/// value dies at its last use (no register copies in the 3-operand FMA forms). For `y' = v`
/// the `y` sum telescopes onto the last stage: `y4 = y + h v + (h²/2) k2`, so
/// `y + (v + 2 v2 + 2 v3 + v4) h/6 = y4 + (k1 + k3 − 2 k2) h²/6`: 29 operations, not 30.
/// The doublings are additions (`2 k = k + k`, exact), so `2 k2 + k1`, `2 k3 + s` and
/// `(k1 + k3) − 2 k2` are the same single roundings as the fused forms, bit for bit (unless
/// `2 k` overflows), and they run on the adder pipes: 24 multiply-type operations and 7
/// additions per step instead of 27 and 2 (on Zen 3, FMA and ADD have separate pipes).
#[inline(always)]
fn rk4_stages<L: Lanes>(y: L, v: L, k1: L, p: &Prm<L>, gh: L, g1: L) -> (L, L, [L; 4]) {
    let y2 = v.mul_add(p.hh, y);
    let v2 = k1.mul_add(p.hh, v);
    let k2 = accel(y2, v2, gh, p);
    let y3 = v2.mul_add(p.hh, y);
    let v3 = k2.mul_add(p.hh, v);
    let k22 = k2.add(k2);
    let sv = k22.add(k1);
    let k3 = accel(y3, v3, gh, p);
    let y4 = v3.mul_add(p.h, y);
    let sv = k3.add(k3).add(sv);
    let v4 = k3.mul_add(p.h, v);
    let dy = k1.add(k3).sub(k22);
    let k4 = accel(y4, v4, g1, p);
    let sv = sv.add(k4);
    (dy.mul_add(p.hh6, y4), sv.mul_add(p.h6, v), [y, y2, y3, y4])
}

/// [`rk4_step_from`] with the tangent dynamics: the same step of the state (the same
/// operations, so the same bits) and of the two tangent vectors `t = [a1, a2, b1, b2]` under
/// the linearisation `a1' = a2`, `a2' = −(α1 + 3 α2 y²) a1 − γ a2`, with `y` at each stage.
/// Each tangent vector takes the state's RK4 form with `m = (α1 + 3 α2 y²) a1 + γ a2 = −a2'`
/// (the same telescoped sums); `a23` is `3 α2`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rk4_tangent_step_from<L: Lanes>(
    y: L,
    v: L,
    k1: L,
    t: [L; 4],
    a23: L,
    p: &Prm<L>,
    gh: L,
    g1: L,
) -> (L, L, [L; 4]) {
    let (y1, v1, stages) = rk4_stages(y, v, k1, p, gh, g1);
    let s = stages.map(|yy| a23.mul_add(yy.mul(yy), p.a1));
    let m = |s: L, a1: L, a2: L| s.mul_add(a1, p.gamma.mul(a2));
    let mut out = [L::splat(0.0); 4];
    for (c, (a1, a2)) in [(t[0], t[1]), (t[2], t[3])].into_iter().enumerate() {
        let m1 = m(s[0], a1, a2);
        let a1_2 = a2.mul_add(p.hh, a1);
        let a2_2 = m1.neg_mul_add(p.hh, a2);
        let m2 = m(s[1], a1_2, a2_2);
        let a1_3 = a2_2.mul_add(p.hh, a1);
        let a2_3 = m2.neg_mul_add(p.hh, a2);
        let m22 = m2.add(m2);
        let sm = m22.add(m1);
        let m3 = m(s[2], a1_3, a2_3);
        let a1_4 = a2_3.mul_add(p.h, a1);
        let sm = m3.add(m3).add(sm);
        let a2_4 = m3.neg_mul_add(p.h, a2);
        let da = m1.add(m3).sub(m22);
        let m4 = m(s[3], a1_4, a2_4);
        let sm = sm.add(m4);
        out[2 * c] = da.neg_mul_add(p.hh6, a1_4);
        out[2 * c + 1] = sm.neg_mul_add(p.h6, a2);
    }
    (y1, v1, out)
}

/// The root `s ∈ [0, 1]` of the derivative of the cubic Hermite interpolant through
/// `(y0, y0')` and `(y1, y1')` over a step of length `h` where `y'` changes sign.
///
/// `d p/ds = a s² + b s + c` has `c = h v0` and `a + b + c = h v1` of opposite signs, so it has
/// exactly one root in `[0, 1]`; it is taken in the cancellation-free form.
#[inline(always)]
pub(crate) fn hermite_root<L: Lanes>(y0: L, v0: L, y1: L, v1: L, h: L) -> L {
    let d = y1.sub(y0);
    let hv0 = h.mul(v0);
    let hv1 = h.mul(v1);
    let six = L::splat(6.0);
    let a = six.neg_mul_add(d, L::splat(3.0).mul(hv0.add(hv1)));
    let b = six.mul_sub(d, L::splat(4.0).mul_add(hv0, hv1.add(hv1)));
    let c = hv0;
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let disc = b.mul_sub(b, L::splat(4.0).mul(a).mul(c)).max(zero);
    let sq = disc.sqrt();
    let sq = L::select(L::lt(b, zero), zero.sub(sq), sq);
    let q = L::splat(-0.5).mul(b.add(sq));
    let s1 = c.div(q);
    let s2 = q.div(a);
    let in1 = L::m_and(L::le(zero, s1), L::le(s1, one));
    L::select(in1, s1, s2).min(one).max(zero)
}

/// The extremum of `y` inside a step where `y'` changes sign, from the end data `y, y', y''`
/// at both ends: the root of the cubic Hermite interpolant of `y'` (start: the root of the
/// linear interpolant of `y'`, then two Newton steps, kept in `[0, 1]`) and the value of the
/// quintic Hermite interpolant of `y` there: the construction of the scalar sweep path
/// (`sweep::point::locate_extremum`, which iterates to convergence), `O(h⁶)` accurate. A root
/// error `δs` only enters the value as `O(h² y'' δs²)` (`y'` vanishes there), so two Newton
/// steps (`δs` ~ `δs₀⁴`) put both paths within rounding of each other.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn quintic_extremum<L: Lanes>(y0: L, v0: L, a0: L, y1: L, v1: L, a1: L, h: L) -> L {
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let (two, three, four, six) = (L::splat(2.0), L::splat(3.0), L::splat(4.0), L::splat(6.0));
    let (m0, m1) = (h.mul(a0), h.mul(a1));
    // In [0, 1] (also 1 for the 0/0 of a lane at rest: `min` takes its second operand on NaN).
    let mut s = v0.div(v0.sub(v1)).min(one).max(zero);
    for _ in 0..2 {
        let s2 = s.mul(s);
        let s3 = s2.mul(s);
        // v(s) = v0 (2s³ − 3s² + 1) + m0 (s³ − 2s² + s) + v1 (3s² − 2s³) + m1 (s³ − s²)
        let h00 = two.mul_sub(s3, three.mul(s2)).add(one);
        let h10 = s3.sub(two.mul(s2)).add(s);
        let h01 = three.mul_sub(s2, two.mul(s3));
        let h11 = s3.sub(s2);
        let f = v0
            .mul(h00)
            .add(m0.mul(h10))
            .add(v1.mul(h01))
            .add(m1.mul(h11));
        let d00 = six.mul_sub(s2, six.mul(s));
        let d10 = three.mul_sub(s2, four.mul(s)).add(one);
        let d01 = six.mul_sub(s, six.mul(s2));
        let d11 = three.mul_sub(s2, two.mul(s));
        let d = v0
            .mul(d00)
            .add(m0.mul(d10))
            .add(v1.mul(d01))
            .add(m1.mul(d11));
        let next = s.sub(f.div(d));
        // A zero or non-finite derivative keeps the current root estimate.
        let ok = L::m_and(L::le(zero, next), L::le(next, one));
        s = L::select(ok, next, s);
    }
    let (d0, d1) = (h.mul(v0), h.mul(v1));
    let hh = h.mul(h);
    let (e0, e1) = (hh.mul(a0), hh.mul(a1));
    let s2 = s.mul(s);
    let s3 = s2.mul(s);
    let s4 = s3.mul(s);
    let s5 = s4.mul(s);
    let half = L::splat(0.5);
    let c = |a: f64, b: f64, cc: f64| {
        L::splat(a)
            .mul(s3)
            .add(L::splat(b).mul(s4))
            .add(L::splat(cc).mul(s5))
    };
    let q0 = one.add(c(-10.0, 15.0, -6.0));
    let q1 = s.add(c(-6.0, 8.0, -3.0));
    let q2 = half.mul(s2.add(c(-3.0, 3.0, -1.0)));
    let q3 = half.mul(c(1.0, -2.0, 1.0));
    let q4 = c(-4.0, 7.0, -3.0);
    let q5 = c(10.0, -15.0, 6.0);
    y0.mul(q0)
        .add(d0.mul(q1))
        .add(e0.mul(q2))
        .add(e1.mul(q3))
        .add(d1.mul(q4))
        .add(y1.mul(q5))
}

/// The extremum of `y'` inside a step where `y''` changes sign, from the end data `y, y', y''`
/// at both ends, located as [`quintic_extremum`] locates those of `y` (and as
/// [`crate::sweep::observe::locate_ydot_extremum`], which iterates to convergence): the turn of
/// the cubic Hermite interpolant of `y'` (start: the root of the linear interpolant of `y''`,
/// then two Newton steps, kept in `[0, 1]`), and `y'` there from the quintic Hermite
/// interpolant of `y` (its derivative over `h`). A turn error `δs` only enters the value as
/// `O(δs²)`: after two steps both paths agree to ~1e-12 (tested; one step left 2e-8).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(crate) fn ydot_extremum<L: Lanes>(y0: L, v0: L, a0: L, y1: L, v1: L, a1: L, h: L) -> L {
    let zero = L::splat(0.0);
    let one = L::splat(1.0);
    let (two, three, four, six) = (L::splat(2.0), L::splat(3.0), L::splat(4.0), L::splat(6.0));
    let (m0, m1) = (h.mul(a0), h.mul(a1));
    let dv = v1.sub(v0);
    let mut s = a0.div(a0.sub(a1)).min(one).max(zero);
    for _ in 0..2 {
        // p'(s) = 6 s (1 − s) Δv + m0 (3s² − 4s + 1) + m1 (3s² − 2s), p'' its derivative.
        let s2 = s.mul(s);
        let f = six
            .mul(s.sub(s2))
            .mul(dv)
            .add(m0.mul(three.mul_sub(s2, four.mul(s)).add(one)))
            .add(m1.mul(three.mul_sub(s2, two.mul(s))));
        let d = six
            .neg_mul_add(two.mul(s), six)
            .mul(dv)
            .add(m0.mul(six.mul_sub(s, four)))
            .add(m1.mul(six.mul_sub(s, two)));
        let next = s.sub(f.div(d));
        let ok = L::m_and(L::le(zero, next), L::le(next, one));
        s = L::select(ok, next, s);
    }
    let s2 = s.mul(s);
    let s3 = s2.mul(s);
    let s4 = s3.mul(s);
    let c = |a: f64, b: f64, cc: f64| {
        L::splat(a)
            .mul(s2)
            .add(L::splat(b).mul(s3))
            .add(L::splat(cc).mul(s4))
    };
    let half = L::splat(0.5);
    let d1 = one.add(c(-18.0, 32.0, -15.0));
    let d2 = half.mul(two.mul(s).add(c(-9.0, 12.0, -5.0)));
    let d3 = half.mul(c(3.0, -8.0, 5.0));
    let d4 = c(-12.0, 28.0, -15.0);
    let d5 = c(30.0, -60.0, 30.0);
    v0.mul(d1)
        .add(v1.mul(d4))
        .add(h.mul(a0.mul(d2).add(a1.mul(d3))))
        .add(y1.sub(y0).mul(d5).div(h))
}

/// Runs `steps` steps of one period for all `V` vectors of the group; with `SHARED`, the
/// forcing comes from `shared` (all lanes have the same `F` and `Δ`).
#[inline(always)]
fn run_period<L: Lanes, const V: usize, const TRACK: bool, const SHARED: bool, const TAN: bool>(
    s: &mut Slots,
    tab: &CosTable,
    shared: &SharedForcing,
) {
    let w = L::W;
    let zero = L::splat(0.0);
    let mut y = [zero; V];
    let mut v = [zero; V];
    let mut p = [Prm {
        gamma: zero,
        a1: zero,
        a2: zero,
        delta: zero,
        f: zero,
        h: zero,
        hh: zero,
        h6: zero,
        hh6: zero,
    }; V];
    let mut ymin = [zero; V];
    let mut ymax = [zero; V];
    let mut vmax = [zero; V];
    let mut sum_y = [zero; V];
    let mut sum_a = [zero; V];
    // With TRACK, `y''` at the current step start (that step's k1).
    let mut acc = [zero; V];
    // With TAN, the tangent frame [a1, a2, b1, b2] and 3 α2.
    let mut tan = [[zero; 4]; V];
    let mut a23 = [zero; V];
    for i in 0..V {
        y[i] = L::load(&s.y[i * w..]);
        v[i] = L::load(&s.v[i * w..]);
        p[i] = s.prm(i * w);
        if TAN {
            tan[i] = [
                L::load(&s.ta1[i * w..]),
                L::load(&s.ta2[i * w..]),
                L::load(&s.tb1[i * w..]),
                L::load(&s.tb2[i * w..]),
            ];
            a23[i] = L::load(&s.a23[i * w..]);
        }
        if TRACK {
            ymin[i] = L::load(&s.ymin[i * w..]);
            ymax[i] = L::load(&s.ymax[i * w..]);
            vmax[i] = L::load(&s.vmax[i * w..]);
            sum_y[i] = L::load(&s.sum_y[i * w..]);
            sum_a[i] = L::load(&s.sum_a[i * w..]);
            let g0 = if SHARED {
                L::splat(shared.full[0])
            } else {
                forcing(&p[i], tab, 0).0
            };
            acc[i] = accel(y[i], v[i], g0, &p[i]);
        }
    }
    for j in 0..tab.half.len() {
        let g = if SHARED {
            (
                L::splat(shared.full[j]),
                L::splat(shared.half[j]),
                L::splat(shared.full[j + 1]),
            )
        } else {
            (zero, zero, zero)
        };
        for i in 0..V {
            let (g0, gh, g1) = if SHARED { g } else { forcing(&p[i], tab, j) };
            if TRACK {
                // Every lane accumulates (a lane still in its transient restarts its sums and
                // range at its window start; idle lanes never turn: y' = 1 and, with zero
                // coefficients, y'' = 0 or the shared forcing, which only turns twice a period).
                let a0 = acc[i];
                let (y1, v1) = if TAN {
                    let (y1, v1, t) =
                        rk4_tangent_step_from(y[i], v[i], a0, tan[i], a23[i], &p[i], gh, g1);
                    tan[i] = t;
                    (y1, v1)
                } else {
                    rk4_step_from(y[i], v[i], a0, &p[i], gh, g1)
                };
                let a1 = accel(y1, v1, g1, &p[i]);
                sum_y[i] = sum_y[i].add(y[i]);
                sum_a[i] = sum_a[i].add(a0);
                // One test for both kinds of extremum: y' or y'' changes sign (or is 0).
                let (pv, pa) = (v[i].mul(v1), a0.mul(a1));
                if L::m_any(L::le(pv.min(pa), zero)) {
                    let turn = L::le(pv, zero);
                    if L::m_any(turn) {
                        let e = quintic_extremum(y[i], v[i], a0, y1, v1, a1, p[i].h);
                        ymax[i] = L::select(turn, ymax[i].max(e), ymax[i]);
                        ymin[i] = L::select(turn, ymin[i].min(e), ymin[i]);
                    }
                    let bend = L::lt(pa, zero);
                    if L::m_any(bend) {
                        let d = ydot_extremum(y[i], v[i], a0, y1, v1, a1, p[i].h).abs();
                        vmax[i] = L::select(bend, vmax[i].max(d), vmax[i]);
                    }
                }
                acc[i] = a1;
                y[i] = y1;
                v[i] = v1;
            } else if TAN {
                let k1 = accel(y[i], v[i], g0, &p[i]);
                let (y1, v1, t) =
                    rk4_tangent_step_from(y[i], v[i], k1, tan[i], a23[i], &p[i], gh, g1);
                tan[i] = t;
                y[i] = y1;
                v[i] = v1;
            } else {
                let (y1, v1, _) = rk4_step(y[i], v[i], &p[i], g0, gh, g1);
                y[i] = y1;
                v[i] = v1;
            }
        }
    }
    for i in 0..V {
        y[i].store(&mut s.y[i * w..]);
        v[i].store(&mut s.v[i * w..]);
        if TAN {
            tan[i][0].store(&mut s.ta1[i * w..]);
            tan[i][1].store(&mut s.ta2[i * w..]);
            tan[i][2].store(&mut s.tb1[i * w..]);
            tan[i][3].store(&mut s.tb2[i * w..]);
        }
        if TRACK {
            ymin[i].store(&mut s.ymin[i * w..]);
            ymax[i].store(&mut s.ymax[i * w..]);
            vmax[i].store(&mut s.vmax[i * w..]);
            sum_y[i].store(&mut s.sum_y[i * w..]);
            sum_a[i].store(&mut s.sum_a[i * w..]);
        }
    }
}

/// Re-runs the period of `lane` from its saved start state, checking after every step, and
/// returns the first step `j` whose end state is out of bounds, with that state.
fn locate_failure<L: Lanes>(s: &Slots, lane: usize, tab: &CosTable, bound: f64) -> (u32, f64, f64) {
    let p = s.prm_of_lane::<L>(lane);
    let mut y = L::splat(s.y_start[lane]);
    let mut v = L::splat(s.v_start[lane]);
    let b = L::splat(bound);
    let mut buf = [0.0; MAX_LANES];
    for j in 0..tab.half.len() {
        let (g0, gh, g1) = forcing(&p, tab, j);
        let (y1, v1, _) = rk4_step(y, v, &p, g0, gh, g1);
        y = y1;
        v = v1;
        let ok = L::m_and(L::le(y.abs(), b), L::le(v.abs(), b));
        if L::m_bits(ok) & 1 == 0 {
            y.store(&mut buf);
            let yy = buf[0];
            v.store(&mut buf);
            return (j as u32, yy, buf[0]);
        }
    }
    // Unreachable when the period-end check failed (same arithmetic); report the end state.
    (tab.half.len() as u32 - 1, s.y[lane], s.v[lane])
}

/// Integrates every point of `job` with a group of `V` vectors of `L` lanes.
#[inline(always)]
pub(crate) fn run<L: Lanes, const V: usize>(job: Rk4Job<'_>) {
    let nl = L::W * V;
    assert!(nl <= MAX_LANES, "group of {nl} lanes exceeds {MAX_LANES}");
    let Rk4Job {
        points,
        out,
        x0,
        opts,
        table,
    } = job;
    let steps = opts.steps_per_period;
    let total = opts.transient + opts.record;
    let bound = opts.divergence_bound;
    let mut s = Slots::new();
    let mut uni = SharedForcing::new();
    let mut next = 0usize;
    // The Lyapunov observer's frame starts (as the identity) at this period.
    let frame_start = opts.lyapunov.map(|l| l.frame_start(opts.transient as u64));
    loop {
        // Refill idle lanes (all lanes are at a period boundary here).
        for lane in 0..nl {
            if s.point[lane] != EMPTY {
                continue;
            }
            s.clear(lane);
            if let Some(i) = next_valid_point(points, out, &mut next, opts.record, x0) {
                s.load(lane, i, &points[i], x0.at(i), steps);
            }
        }
        let mut any_active = false;
        let mut track = false;
        // Whether any lane's tangent frame runs in this period (the others carry theirs
        // along, unused, until their own start resets it).
        let mut tan = false;
        for lane in 0..nl {
            if s.point[lane] == EMPTY {
                continue;
            }
            any_active = true;
            track |= s.n[lane] >= opts.transient && opts.track_range;
            if let Some(start) = frame_start {
                let n = s.n[lane] as u64;
                tan |= n >= start;
                if n == start && n > 0 {
                    (s.ta1[lane], s.ta2[lane], s.tb1[lane], s.tb2[lane]) = (1.0, 0.0, 0.0, 1.0);
                }
            }
            if s.n[lane] == opts.transient {
                s.ymin[lane] = s.y[lane];
                s.ymax[lane] = s.y[lane];
                s.vmax[lane] = s.v[lane].abs();
                s.sum_y[lane] = 0.0;
                s.sum_a[lane] = 0.0;
                s.y_win[lane] = s.y[lane];
                s.v_win[lane] = s.v[lane];
            }
            s.y_start[lane] = s.y[lane];
            s.v_start[lane] = s.v[lane];
        }
        if !any_active {
            break;
        }
        // Lanes sharing F and Δ (idle lanes have h = 0 and take any forcing).
        let mut fd: Option<(u64, u64)> = None;
        let mut shared = true;
        for lane in (0..nl).filter(|&l| s.point[l] != EMPTY) {
            let key = (s.f[lane].to_bits(), s.delta[lane].to_bits());
            shared &= *fd.get_or_insert(key) == key;
        }
        if shared {
            let (f, d) = fd.map_or((0.0, 0.0), |(a, b)| (f64::from_bits(a), f64::from_bits(b)));
            uni.set::<L>(f, d, table);
        }
        match (track, shared, tan) {
            (true, true, false) => run_period::<L, V, true, true, false>(&mut s, table, &uni),
            (true, false, false) => run_period::<L, V, true, false, false>(&mut s, table, &uni),
            (false, true, false) => run_period::<L, V, false, true, false>(&mut s, table, &uni),
            (false, false, false) => run_period::<L, V, false, false, false>(&mut s, table, &uni),
            (true, true, true) => run_period::<L, V, true, true, true>(&mut s, table, &uni),
            (true, false, true) => run_period::<L, V, true, false, true>(&mut s, table, &uni),
            (false, true, true) => run_period::<L, V, false, true, true>(&mut s, table, &uni),
            (false, false, true) => run_period::<L, V, false, false, true>(&mut s, table, &uni),
        }
        for lane in 0..nl {
            let i = s.point[lane];
            if i == EMPTY {
                continue;
            }
            let n = s.n[lane];
            let (y, v) = (s.y[lane], s.v[lane]);
            let r = &mut out[i];
            if !(y.abs() <= bound && v.abs() <= bound) {
                let (j, yf, vf) = locate_failure::<L>(&s, lane, table, bound);
                let done = n as u64 * steps as u64 + j as u64 + 1;
                let t = n as f64 * s.period[lane] + (j + 1) as f64 * s.h[lane];
                let e = IntegrationError::Diverged {
                    t,
                    norm: super::math::max_abs(yf, vf),
                    bound,
                };
                fail_point(r, e, rk4_stats(done));
                s.point[lane] = EMPTY;
                continue;
            }
            let n = n + 1;
            s.n[lane] = n;
            if n > opts.transient {
                push_sample(r, y, v);
            }
            if let (Some(l), Some(start)) = (&opts.lyapunov, frame_start)
                && n as u64 > start
            {
                // The Lyapunov observer: QR of the tangent frame at every period end from its
                // start.
                let t = n as f64 * s.period[lane];
                let mut a = [s.ta1[lane], s.ta2[lane]];
                let mut b = [s.tb1[lane], s.tb2[lane]];
                let qr = reorthonormalise2(&mut a, &mut b, t);
                match qr {
                    Ok(logs) => {
                        [s.ta1[lane], s.ta2[lane]] = a;
                        [s.tb1[lane], s.tb2[lane]] = b;
                        if n > opts.transient {
                            s.logs[lane].push(logs);
                        }
                    }
                    Err(e) => {
                        r.stats = rk4_stats(n as u64 * steps as u64);
                        r.outcome = Err(PointError::Lyapunov(e));
                        s.point[lane] = EMPTY;
                        continue;
                    }
                }
                if n == total {
                    let (lambda, stderr) = estimate(&s.logs[lane], s.period[lane], l.blocks);
                    let ex = Exponents {
                        lambda,
                        stderr,
                        sum_error: lambda[0] + lambda[1] + points[i].p.gamma,
                    };
                    finish_lane(&s, lane, r, &points[i], opts, [y, v]);
                    if let Ok(resp) = &mut r.outcome {
                        resp.lyapunov = Some(ex);
                    }
                    s.point[lane] = EMPTY;
                    continue;
                }
            }
            if n == total {
                finish_lane(&s, lane, r, &points[i], opts, [y, v]);
                s.point[lane] = EMPTY;
            }
        }
    }
}

/// Ends the point of `lane` at its end state `[y, y']`: the window observers' summary, the
/// work, the period classification.
fn finish_lane(
    s: &Slots,
    lane: usize,
    r: &mut PointResult,
    p: &Duffing,
    opts: &Rk4Options,
    end: [f64; 2],
) {
    let (y, v) = (end[0], end[1]);
    let window = opts.track_range.then(|| WindowSummary {
        amplitude: 0.5 * (s.ymax[lane].max(y) - s.ymin[lane].min(y)),
        mean: window_mean(s, lane, p, opts.record),
        max_abs_ydot: s.vmax[lane].max(v.abs()),
    });
    let stats = rk4_stats(s.n[lane] as u64 * opts.steps_per_period as u64);
    finish_point(r, end, window, stats, &opts.period);
}

/// The time average of `y` over the recorded window of `lane`: the sum over its steps of the
/// quintic Hermite quadrature `h [(y0 + y1)/2 + h (y0' − y1')/10 + h² (y0'' + y1'')/120]`
/// (that of the scalar sweep path), regrouped: with `Y` and `A` the sums of `y` and `y''` at the
/// step starts, `∫ y = h (2Y − y_s + y_e)/2 + h² (y'_s − y'_e)/10 + h³ (2A − a_s + a_e)/120`,
/// `s` and `e` the window's start and end (both at forcing phase 0).
fn window_mean(s: &Slots, lane: usize, p: &Duffing, record: u32) -> f64 {
    let h = s.h[lane];
    let g = p.p.forcing - p.p.delta;
    let acc = |y: f64, v: f64| g - p.p.gamma * v - (p.p.alpha1 + p.p.alpha2 * y * y) * y;
    let (ys, vs, ye, ve) = (s.y_win[lane], s.v_win[lane], s.y[lane], s.v[lane]);
    let iy = 2.0 * s.sum_y[lane] - ys + ye;
    let ia = 2.0 * s.sum_a[lane] - acc(ys, vs) + acc(ye, ve);
    let integral = h * (0.5 * iy + h * (0.1 * (vs - ve) + h * (ia * (1.0 / 120.0))));
    integral / (record as f64 * s.period[lane])
}

/// The work of `steps` steps, counted as the reference RK4 counts it (one evaluation of
/// `f(0, x0)` and four per step).
fn rk4_stats(steps: u64) -> Stats {
    Stats {
        rhs_evals: 1 + 4 * steps,
        accepted: steps,
        rejected: 0,
    }
}
