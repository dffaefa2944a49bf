//! The lane-batched kernels of `yawdyn::simd` against scalar references: the crate's `Rk4`
//! with a stroboscope, an independent scalar Dormand–Prince written here, the exact solution
//! of the linear oscillator, and each other (every kernel this CPU supports).

use yawdyn::integrate::{
    DriveOptions, IntegrationError, OdeSystem, Rk4, Sampler, State, integrate,
};
use yawdyn::models::reference::LinearEq17;
use yawdyn::models::{Duffing, DuffingParams};
use yawdyn::simd::*;
use yawdyn::sweep::{PointError, PointResult};

/// How a kernel point ended, as the tests read it.
#[derive(Debug, Clone, PartialEq)]
enum PointStatus {
    /// Not touched by the kernel.
    Pending,
    Done,
    Failed(IntegrationError),
}

/// The fields of a kernel's [`PointResult`] the tests read.
#[derive(Debug, Clone)]
struct View {
    poincare: Vec<[f64; 2]>,
    /// The end state (NaN for a failed point).
    final_state: [f64; 2],
    /// The failure time (NaN for a point that is not a failure with a time).
    t_fail: f64,
    stats: yawdyn::integrate::Stats,
    amplitude: f64,
    y_mean: f64,
    max_abs_ydot: f64,
    status: PointStatus,
}

fn view(r: &PointResult) -> View {
    let mut v = View {
        poincare: Vec::new(),
        final_state: [f64::NAN; 2],
        t_fail: f64::NAN,
        stats: r.stats,
        amplitude: f64::NAN,
        y_mean: f64::NAN,
        max_abs_ydot: f64::NAN,
        status: PointStatus::Done,
    };
    match &r.outcome {
        Ok(resp) => {
            v.poincare = resp.poincare.clone();
            v.final_state = [resp.final_state[0], resp.final_state[1]];
            v.amplitude = resp.amplitude;
            v.y_mean = resp.mean;
            v.max_abs_ydot = resp.max_abs_ydot;
        }
        Err(PointError::NotRun) => v.status = PointStatus::Pending,
        Err(PointError::Integration(e)) => {
            v.t_fail = match e {
                IntegrationError::Diverged { t, .. }
                | IntegrationError::StepSizeUnderflow { t, .. }
                | IntegrationError::MaxStepsExceeded { t, .. } => *t,
                _ => f64::NAN,
            };
            v.status = PointStatus::Failed(e.clone());
        }
        Err(e) => panic!("a kernel result has no model error: {e}"),
    }
    v
}

/// Workload BIF of the sweep issue.
const BIF: DuffingParams = DuffingParams {
    gamma: 0.05,
    alpha1: 0.1,
    alpha2: 0.5,
    delta: 0.01,
    forcing: 0.5,
};

/// Eq 17 with α2 = 0: a damped linear oscillator with a known solution.
const LIN: DuffingParams = DuffingParams {
    gamma: 0.3,
    alpha1: 1.0,
    alpha2: 0.0,
    delta: 0.01,
    forcing: 0.5,
};

fn grid(p: DuffingParams, lo: f64, hi: f64, n: usize) -> Vec<Duffing> {
    (0..n)
        .map(|i| Duffing::new(p, lo + (hi - lo) * i as f64 / (n - 1).max(1) as f64))
        .collect()
}

fn rk4_opts(steps: u32, transient: u32, record: u32) -> Rk4Options {
    Rk4Options {
        steps_per_period: steps,
        transient,
        record,
        ..Rk4Options::default()
    }
}

fn dp5_opts(tol: f64, transient: u32, record: u32) -> Dp5Options {
    let mut o = Dp5Options {
        transient,
        record,
        ..Dp5Options::default()
    };
    o.tol.rtol = tol;
    o.tol.atol = tol;
    o
}

fn run_rk4(k: Kernel, pts: &[Duffing], o: &Rk4Options) -> Vec<View> {
    let mut out = vec![PointResult::default(); pts.len()];
    let info = sweep_rk4_with(k, pts, [0.0, 0.0], o, &mut out).unwrap();
    assert_eq!(info.kernel, k.resolve());
    out.iter().map(view).collect()
}

fn run_dp5(k: Kernel, pts: &[Duffing], o: &Dp5Options) -> Vec<View> {
    let mut out = vec![PointResult::default(); pts.len()];
    sweep_dp5_with(k, pts, [0.0, 0.0], o, &mut out).unwrap();
    out.iter().map(view).collect()
}

/// The scalar path: `Rk4` with `h = T/steps` driving Eq 17, a `Sampler` at the period.
fn scalar_rk4(p: &Duffing, steps: u32, transient: u32, record: u32) -> Vec<[f64; 2]> {
    let period = std::f64::consts::TAU / p.omega;
    let mut rk = Rk4::new(period / steps as f64).unwrap();
    let mut s = Sampler::new((transient + 1) as f64 * period, period, record as usize);
    integrate(
        p,
        &mut rk,
        0.0,
        &State::<2>::zeros(),
        (transient + record) as f64 * period,
        &mut s,
        &DriveOptions::default(),
    )
    .unwrap();
    s.samples.iter().map(|(_, x)| [x[0], x[1]]).collect()
}

fn max_diff(a: &[[f64; 2]], b: &[[f64; 2]]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x[0] - y[0]).abs().max((x[1] - y[1]).abs()))
        .fold(0.0, f64::max)
}

/// Bitwise equality of two result sets (NaN-safe).
fn same_bits(a: &[View], b: &[View]) -> bool {
    let bits = |r: &View| {
        let mut v: Vec<u64> = r
            .poincare
            .iter()
            .flat_map(|x| [x[0].to_bits(), x[1].to_bits()])
            .collect();
        v.extend([
            r.final_state[0].to_bits(),
            r.final_state[1].to_bits(),
            r.t_fail.to_bits(),
            r.stats.rhs_evals,
            r.stats.accepted,
            r.stats.rejected,
            r.amplitude.to_bits(),
            r.y_mean.to_bits(),
            r.max_abs_ydot.to_bits(),
        ]);
        (v, format!("{:?}", r.status))
    };
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| bits(x) == bits(y))
}

/// Exact `(y, y')` of the linear oscillator (α2 = 0) from rest at `t = n T`: the shared
/// reference problem [`LinearEq17`].
fn linear_exact(p: &DuffingParams, om: f64, n: u32) -> [f64; 2] {
    let r = LinearEq17::new(p.gamma, p.alpha1, p.delta, p.forcing, om).unwrap();
    let x = r.at(&State::<2>::zeros(), n as f64 * std::f64::consts::TAU / om);
    [x[0], x[1]]
}

#[test]
fn every_kernel_matches_the_scalar_rk4_to_1e12() {
    let pts = grid(BIF, 0.2, 2.0, 7);
    let o = rk4_opts(200, 50, 20);
    let reference: Vec<_> = pts.iter().map(|p| scalar_rk4(p, 200, 50, 20)).collect();
    for k in Kernel::available() {
        let out = run_rk4(k, &pts, &o);
        for (i, r) in out.iter().enumerate() {
            assert_eq!(r.status, PointStatus::Done);
            let d = max_diff(&r.poincare, &reference[i]);
            assert!(d <= 1e-12, "{k:?} Ω = {}: {d:e}", pts[i].omega);
            assert_eq!(r.final_state, *r.poincare.last().unwrap());
            assert_eq!(r.stats.accepted, 70 * 200);
        }
    }
}

#[test]
fn rk4_over_the_full_bif_horizon_stays_at_the_time_rounding_floor() {
    // 700 periods: the scalar path's step ends fl(t0 + k h) and phases fl(Ω t) are rounded by
    // ~ulp(t) (4.5e-13 at t = 4400), so the two agree to ~ulp(t_end)·max|y'|, not better.
    let p = Duffing::new(BIF, 1.0);
    let s = scalar_rk4(&p, 200, 500, 200);
    let out = run_rk4(Kernel::Auto, &[p], &rk4_opts(200, 500, 200));
    let vmax = s.iter().map(|x| x[1].abs()).fold(0.0, f64::max);
    let t_end = 700.0 * std::f64::consts::TAU;
    let ulp = f64::EPSILON * t_end;
    let d = max_diff(&out[0].poincare, &s);
    assert!(
        d <= 4.0 * ulp * vmax.max(1.0),
        "{d:e} vs floor {:e}",
        ulp * vmax
    );
}

#[test]
fn fma_kernels_agree_bit_for_bit_and_with_the_non_fma_ones_to_rounding() {
    let pts = grid(BIF, 0.3, 1.9, 37);
    let o4 = rk4_opts(100, 20, 10);
    let o5 = dp5_opts(1e-8, 10, 10);
    let ref4 = run_rk4(Kernel::ScalarFma, &pts, &o4);
    let ref5 = run_dp5(Kernel::ScalarFma, &pts, &o5);
    let plain4 = run_rk4(Kernel::Scalar, &pts, &o4);
    let plain5 = run_dp5(Kernel::Scalar, &pts, &o5);
    for k in Kernel::available() {
        let fma = !matches!(k, Kernel::Sse2 | Kernel::Scalar);
        let (r4, r5) = (run_rk4(k, &pts, &o4), run_dp5(k, &pts, &o5));
        let (e4, e5) = if fma {
            (&ref4, &ref5)
        } else {
            (&plain4, &plain5)
        };
        assert!(same_bits(&r4, e4), "{k:?} RK4 differs from its scalar twin");
        assert!(same_bits(&r5, e5), "{k:?} DP5 differs from its scalar twin");
    }
    for (a, b) in ref4.iter().zip(&plain4) {
        assert!(max_diff(&a.poincare, &b.poincare) <= 1e-12);
    }
    for (a, b) in ref5.iter().zip(&plain5) {
        assert!(max_diff(&a.poincare, &b.poincare) <= 1e-9);
    }
}

#[test]
fn results_do_not_depend_on_chunks_or_threads() {
    let pts = grid(BIF, 0.2, 2.0, 41);
    let o4 = rk4_opts(64, 10, 8);
    let o5 = dp5_opts(1e-7, 5, 8);
    let base4 = run_rk4(Kernel::Auto, &pts, &o4);
    let base5 = run_dp5(Kernel::Auto, &pts, &o5);
    for threads in [1, 3] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        for chunk in [1, 5, 0] {
            let (r4, r5) = pool.install(|| {
                (
                    run_rk4(Kernel::Auto, &pts, &Rk4Options { chunk, ..o4 }),
                    run_dp5(Kernel::Auto, &pts, &Dp5Options { chunk, ..o5 }),
                )
            });
            assert!(
                same_bits(&r4, &base4),
                "RK4, {threads} threads, chunk {chunk}"
            );
            assert!(
                same_bits(&r5, &base5),
                "DP5, {threads} threads, chunk {chunk}"
            );
        }
    }
    // A point's result does not depend on its neighbours either.
    let alone = run_dp5(Kernel::Auto, &pts[17..18], &o5);
    assert!(same_bits(&alone, &base5[17..18]));
}

#[test]
fn rk4_converges_at_fourth_order_to_the_exact_linear_solution() {
    let p = Duffing::new(LIN, 0.8);
    let err = |steps| {
        let out = run_rk4(Kernel::Auto, &[p], &rk4_opts(steps, 10, 10));
        (0..10)
            .map(|k| {
                let e = linear_exact(&LIN, 0.8, 11 + k);
                let x = out[0].poincare[k as usize];
                (x[0] - e[0]).abs().max((x[1] - e[1]).abs())
            })
            .fold(0.0, f64::max)
    };
    let (e1, e2) = (err(25), err(50));
    let order = (e1 / e2).log2();
    assert!(
        (3.8..4.2).contains(&order),
        "order {order} ({e1:e}, {e2:e})"
    );
    let e3 = err(400);
    eprintln!("RK4 errors at 25, 50, 400 steps per period: {e1:.3e} {e2:.3e} {e3:.3e}");
    let o3 = (e2 / e3).log2() / 3.0;
    assert!((3.8..4.2).contains(&o3), "order {o3} from 50 to 400 steps");
}

#[test]
fn dp5_poincare_points_meet_the_tolerance() {
    // Several Ω in one vector: each lane has its own period, steps and boundary crossings.
    for om in [0.45, 0.8, 1.3, 2.5] {
        let p = Duffing::new(LIN, om);
        let mut worst = [0.0f64; 2];
        for (j, tol) in [1e-6, 1e-10].into_iter().enumerate() {
            let out = run_dp5(Kernel::Auto, &[p], &dp5_opts(tol, 3, 12));
            assert_eq!(out[0].status, PointStatus::Done);
            for k in 0..12 {
                let e = linear_exact(&LIN, om, 4 + k);
                let x = out[0].poincare[k as usize];
                worst[j] = worst[j].max((x[0] - e[0]).abs().max((x[1] - e[1]).abs()));
            }
        }
        assert!(worst[0] < 2e-5, "Ω = {om}, tol 1e-6: {:e}", worst[0]);
        assert!(worst[1] < 5e-9, "Ω = {om}, tol 1e-10: {:e}", worst[1]);
        assert!(worst[1] < worst[0] / 100.0);
    }
}

/// An independent scalar Dormand–Prince 5(4) (Hairer's DOPRI5 controller) in absolute time with
/// `f64::cos` and `powf`; a step that would pass `t_n = n T` (or stop short of it by less than
/// 1 % of the step) ends there, keeps the proposal it replaced, and gives the Poincaré point.
fn scalar_dp5(p: &Duffing, tol: f64, h0: f64, transient: u32, record: u32) -> (Vec<[f64; 2]>, u64) {
    let c = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
    let a: [&[f64]; 7] = [
        &[],
        &[0.2],
        &[3.0 / 40.0, 9.0 / 40.0],
        &[44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0],
        &[
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
        ],
        &[
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
        ],
        &[
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ];
    let e = [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ];
    let period = std::f64::consts::TAU / p.omega;
    let t_end = (transient + record) as f64 * period;
    let (mut t, mut x) = (0.0, State::<2>::zeros());
    let mut k = [State::<2>::zeros(); 7];
    k[0] = p.rhs(0.0, &x);
    let (mut h, mut facold, mut rejected, mut steps) = (h0, 1e-4f64, false, 0u64);
    let mut out = Vec::new();
    // The next period boundary, by index.
    let mut nb = 1;
    while nb <= transient + record {
        let hp = h.min(period);
        let tb = nb as f64 * period;
        let clamped = t + 1.01 * hp >= tb;
        let h1 = if clamped { tb - t } else { hp };
        for s in 1..7 {
            let mut xs = x;
            for (j, aj) in a[s].iter().enumerate() {
                xs += k[j] * (h1 * aj);
            }
            k[s] = p.rhs(t + c[s] * h1, &xs);
        }
        let mut xn = x;
        for (j, aj) in a[6].iter().enumerate() {
            xn += k[j] * (h1 * aj);
        }
        let mut err = 0.0;
        for i in 0..2 {
            let ei: f64 = (0..7).map(|j| e[j] * k[j][i]).sum::<f64>() * h1;
            let sc = tol + tol * x[i].abs().max(xn[i].abs());
            err += (ei / sc).powi(2);
        }
        let err = (err / 2.0).sqrt();
        let fac11 = err.powf(0.17);
        let fac = (fac11 / facold.powf(0.04) / 0.9).clamp(0.1, 5.0);
        if err <= 1.0 {
            facold = err.max(1e-4);
            steps += 1;
            let mut hn = (h1 / fac).min(period);
            if rejected {
                hn = hn.min(h1);
            }
            if clamped {
                hn = hn.max(hp);
                if nb > transient {
                    out.push([xn[0], xn[1]]);
                }
                nb += 1;
            }
            rejected = false;
            t = if clamped { tb } else { t + h1 };
            x = xn;
            k[0] = k[6];
            h = hn;
        } else {
            rejected = true;
            h = h1 / (fac11 / 0.9).min(5.0);
        }
        assert!(t < 2.0 * t_end);
    }
    (out, steps)
}

#[test]
fn dp5_matches_an_independent_scalar_dormand_prince() {
    let pts = grid(BIF, 0.25, 1.95, 5);
    let mut o = dp5_opts(1e-9, 20, 10);
    o.tol.h0 = 1e-3;
    let out = run_dp5(Kernel::Auto, &pts, &o);
    for (p, r) in pts.iter().zip(&out) {
        let (s, steps) = scalar_dp5(p, 1e-9, 1e-3, 20, 10);
        let d = max_diff(&r.poincare, &s);
        // Same method and controller; only the rounding of cos, pow and time differs.
        assert!(d < 1e-9, "Ω = {}: {d:e}", p.omega);
        let ds = r.stats.accepted.abs_diff(steps);
        assert!(
            ds <= steps / 200 + 2,
            "Ω = {}: {} vs {steps} steps",
            p.omega,
            r.stats.accepted
        );
        assert_eq!(
            r.stats.rhs_evals,
            1 + 6 * (r.stats.accepted + r.stats.rejected)
        );
    }
}

#[test]
fn dp5_agrees_with_a_tight_rk4_on_the_bif_workload() {
    let pts = grid(BIF, 0.2, 2.0, 10);
    let d5 = run_dp5(Kernel::Auto, &pts, &dp5_opts(1e-9, 50, 20));
    let r4 = run_rk4(Kernel::Auto, &pts, &rk4_opts(4000, 50, 20));
    for i in 0..pts.len() {
        let d = max_diff(&d5[i].poincare, &r4[i].poincare);
        assert!(d < 2e-8, "Ω = {}: {d:e}", pts[i].omega);
        let (a, b) = (d5[i].amplitude, r4[i].amplitude);
        assert!(
            (a - b).abs() < 1e-8,
            "Ω = {}: amplitude {a} vs {b}",
            pts[i].omega
        );
    }
}

#[test]
fn range_comes_from_located_extrema() {
    // Linear oscillator: after the transient, y = −Δ/α1 ± sqrt(A² + B²) exactly.
    let om = 0.8;
    let lin = LinearEq17::new(LIN.gamma, LIN.alpha1, LIN.delta, LIN.forcing, om).unwrap();
    let (amp, mid) = (lin.steady_amplitude(), lin.offset());
    let p = Duffing::new(LIN, om);
    for r in [
        run_rk4(Kernel::Auto, &[p], &rk4_opts(2000, 40, 5)).remove(0),
        run_dp5(Kernel::Auto, &[p], &dp5_opts(1e-10, 40, 5)).remove(0),
    ] {
        assert!((r.amplitude - amp).abs() < 1e-8, "{} vs {amp}", r.amplitude);
        assert!((r.y_mean - mid).abs() < 1e-8, "{} vs {mid}", r.y_mean);
        // y' = −A Ω sin(Ω t − φ): its peak is A Ω.
        let peak = lin.steady_peak_ydot();
        assert!(
            (r.max_abs_ydot - peak).abs() < 1e-8,
            "{} vs {peak}",
            r.max_abs_ydot
        );
    }
    // Nonlinear: the located extrema equal a brute-force search of the same quintic Hermite
    // interpolants (from y, y', y'' at the step ends, as the scalar sweep path) built from the
    // scalar path's step ends.
    let p = Duffing::new(BIF, 1.4);
    let r = run_rk4(Kernel::Auto, &[p], &rk4_opts(200, 30, 4)).remove(0);
    let period = std::f64::consts::TAU / p.omega;
    let h = period / 200.0;
    let mut rk = Rk4::new(h).unwrap();
    // Samples at the step ends only, so the driver does not shorten any step.
    let mut s = Sampler::new(30.0 * period, h, 4 * 200 + 1);
    integrate(
        &p,
        &mut rk,
        0.0,
        &State::<2>::zeros(),
        34.0 * period,
        &mut s,
        &DriveOptions::default(),
    )
    .unwrap();
    let (mut lo, mut hi, mut vpeak) = (f64::MAX, f64::MIN, 0.0f64);
    for w in s.samples.windows(2) {
        let (y0, v0, y1, v1) = (w[0].1[0], w[0].1[1], w[1].1[0], w[1].1[1]);
        let a0 = p.rhs(w[0].0, &w[0].1)[1];
        let a1 = p.rhs(w[1].0, &w[1].1)[1];
        for i in 0..=2000 {
            let u = i as f64 / 2000.0;
            let y = yawdyn::sweep::hermite5(h, y0, v0, a0, y1, v1, a1, u);
            lo = lo.min(y);
            hi = hi.max(y);
            let v = yawdyn::sweep::observe::hermite5_slope(h, y0, v0, a0, y1, v1, a1, u);
            vpeak = vpeak.max(v.abs());
        }
    }
    let amp = 0.5 * (hi - lo);
    assert!(
        (r.amplitude - amp).abs() < 1e-11,
        "{} vs {amp}",
        r.amplitude
    );
    // The peak of |y'| is located (from the cubic Hermite interpolant of y') as the extrema of
    // y are, on the same quintic: a brute-force search of its slope agrees.
    let d = r.max_abs_ydot - vpeak;
    assert!(d.abs() < 1e-10, "{} vs {vpeak}: {d:e}", r.max_abs_ydot);
    // It is no sample maximum: the step ends alone fall short.
    let ends = s.samples.iter().map(|x| x.1[1].abs()).fold(0.0, f64::max);
    assert!(r.max_abs_ydot - ends > 1e-7, "{} vs {ends}", r.max_abs_ydot);
}

/// Softening cubic stiffness with strong forcing: the trajectory escapes.
fn escaping() -> Duffing {
    Duffing::new(
        DuffingParams {
            gamma: 0.05,
            alpha1: 0.1,
            alpha2: -0.5,
            delta: 0.0,
            forcing: 2.0,
        },
        1.0,
    )
}

#[test]
fn a_diverging_lane_fails_at_its_step_and_the_others_go_on() {
    let mut pts = grid(BIF, 0.5, 1.5, 20);
    pts[7] = escaping();
    let o = rk4_opts(100, 20, 10);
    for k in Kernel::available() {
        let out = run_rk4(k, &pts, &o);
        let PointStatus::Failed(IntegrationError::Diverged { t, bound, .. }) = out[7].status else {
            panic!("{k:?}: {:?}", out[7].status);
        };
        assert_eq!(bound, 1e8);
        // The scalar driver stops at the same step (within the index-vs-sum time rounding).
        let period = std::f64::consts::TAU;
        let mut rk = Rk4::new(period / 100.0).unwrap();
        let e = integrate(
            &pts[7],
            &mut rk,
            0.0,
            &State::<2>::zeros(),
            30.0 * period,
            &mut yawdyn::integrate::NoObserver,
            &DriveOptions::default(),
        )
        .unwrap_err();
        let IntegrationError::Diverged { t: ts, .. } = e else {
            panic!("{e:?}")
        };
        assert!((t - ts).abs() < 1e-9, "{t} vs {ts}");
        assert_eq!(out[7].t_fail, t);
        let steps = (t / (period / 100.0)).round() as u64;
        assert_eq!(out[7].stats.accepted, steps);
        // Everyone else is unaffected (bit for bit the same as without the bad point).
        let mut good = pts.clone();
        good[7] = pts[6];
        let clean = run_rk4(k, &good, &o);
        for i in (0..20).filter(|&i| i != 7) {
            assert!(same_bits(&out[i..=i], &clean[i..=i]), "{k:?} point {i}");
        }
        let d5 = run_dp5(k, &pts, &dp5_opts(1e-8, 20, 10));
        assert!(
            matches!(d5[7].status, PointStatus::Failed(IntegrationError::Diverged { t, .. }) if t > 0.0 && t < 30.0 * period),
            "{:?}",
            d5[7].status
        );
        assert!(
            d5.iter()
                .enumerate()
                .all(|(i, r)| i == 7 || r.status == PointStatus::Done)
        );
    }
}

#[test]
fn invalid_points_and_step_limits_fail_alone() {
    let mut pts = grid(BIF, 0.5, 1.5, 12);
    pts[2].omega = 0.0;
    pts[5].p.gamma = f64::NAN;
    let out = run_rk4(Kernel::Auto, &pts, &rk4_opts(50, 5, 5));
    for (i, r) in out.iter().enumerate() {
        match i {
            2 | 5 => assert!(
                matches!(
                    r.status,
                    PointStatus::Failed(IntegrationError::InvalidOption(_))
                ),
                "{i}: {:?}",
                r.status
            ),
            _ => assert_eq!(r.status, PointStatus::Done, "{i}"),
        }
    }
    let pts = grid(BIF, 0.5, 1.5, 12);
    let mut o = dp5_opts(1e-9, 5, 5);
    o.max_steps = 100;
    let out = run_dp5(Kernel::Auto, &pts, &o);
    for r in &out {
        let PointStatus::Failed(IntegrationError::MaxStepsExceeded { max_steps, .. }) = r.status
        else {
            panic!("{:?}", r.status)
        };
        assert_eq!(max_steps, 100);
        assert_eq!(r.stats.accepted + r.stats.rejected, 100);
    }
    let mut o = dp5_opts(1e-12, 5, 5);
    o.tol.h_min = 0.05;
    let out = run_dp5(Kernel::Auto, &pts, &o);
    assert!(out.iter().all(|r| matches!(
        r.status,
        PointStatus::Failed(IntegrationError::StepSizeUnderflow { h, .. }) if h < 0.05
    )));
}

#[test]
fn bad_options_are_errors_before_any_work() {
    let pts = grid(BIF, 0.5, 1.5, 3);
    let mut out = vec![PointResult::default(); 3];
    let bad4 = [
        Rk4Options {
            steps_per_period: 0,
            ..Rk4Options::default()
        },
        Rk4Options {
            record: 0,
            ..Rk4Options::default()
        },
        Rk4Options {
            divergence_bound: f64::NAN,
            ..Rk4Options::default()
        },
    ];
    for o in bad4 {
        let e = sweep_rk4(&pts, [0.0, 0.0], &o, &mut out).unwrap_err();
        assert!(matches!(e, KernelError::InvalidOption(_)), "{e}");
    }
    let mut o5 = Dp5Options::default();
    o5.tol.rtol = -1.0;
    assert!(sweep_dp5(&pts, [0.0, 0.0], &o5, &mut out).is_err());
    let e = sweep_rk4(&pts, [0.0, 0.0], &Rk4Options::default(), &mut out[..2]).unwrap_err();
    assert_eq!(e, KernelError::OutputLength { points: 3, out: 2 });
    assert!(out.iter().all(|r| view(r).status == PointStatus::Pending));
}

#[test]
fn auto_picks_the_widest_supported_kernel() {
    let k = Kernel::Auto.resolve();
    assert!(k.is_supported() && k != Kernel::Auto);
    #[cfg(target_arch = "x86_64")]
    {
        let want = if std::arch::is_x86_feature_detected!("avx512f") {
            Kernel::Avx512
        } else if std::arch::is_x86_feature_detected!("avx2")
            && std::arch::is_x86_feature_detected!("fma")
        {
            Kernel::Avx2
        } else {
            Kernel::Sse2
        };
        assert_eq!(k, want);
        // SSE2 is the x86-64 baseline; the portable and scalar kernels run everywhere.
        for k in [
            Kernel::Sse2,
            Kernel::Portable,
            Kernel::Scalar,
            Kernel::ScalarFma,
        ] {
            assert!(Kernel::available().contains(&k), "{k:?}");
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        // Off x86 the portable kernel is the widest, and the comparisons with the scalar path
        // (which loop over `available()`) run it, the scalar kernel and its FMA twin.
        assert_eq!(k, Kernel::Portable);
        assert_eq!(
            Kernel::available(),
            [Kernel::Portable, Kernel::Scalar, Kernel::ScalarFma]
        );
        assert_eq!((k.name(), k.lanes()), ("portablex4", 4));
    }
    let pts = grid(BIF, 0.5, 1.5, 3);
    let mut out = vec![PointResult::default(); 3];
    let info = sweep_rk4(&pts, [0.0, 0.0], &rk4_opts(10, 1, 1), &mut out).unwrap();
    assert_eq!(info.name, k.name());
    assert_eq!(info.lanes, k.lanes());
    assert_eq!(info.batch % info.lanes, 0);
    for k in Kernel::ALL.into_iter().filter(|k| !k.is_supported()) {
        let e = sweep_rk4_with(k, &pts, [0.0, 0.0], &rk4_opts(10, 1, 1), &mut out).unwrap_err();
        assert_eq!(e, KernelError::Unsupported(k));
    }
}

#[test]
fn dp5_matches_the_crate_dopri5_with_a_stroboscope() {
    use yawdyn::integrate::{AdaptiveOptions, Dopri5};
    let pts = grid(BIF, 0.25, 1.95, 6);
    let o = dp5_opts(1e-9, 40, 20);
    let out = run_dp5(Kernel::Auto, &pts, &o);
    for (p, r) in pts.iter().zip(&out) {
        let period = std::f64::consts::TAU / p.omega;
        let tol = AdaptiveOptions {
            rtol: 1e-9,
            atol: 1e-9,
            h_max: period,
            ..AdaptiveOptions::default()
        };
        let mut st = Dopri5::<2>::new(tol).unwrap();
        // Every period boundary, as the kernel ends a step at each (transient ones too).
        let mut s = Sampler::new(period, period, 60);
        let (_, stats) = integrate(
            p,
            &mut st,
            0.0,
            &State::<2>::zeros(),
            60.0 * period,
            &mut s,
            &DriveOptions::default(),
        )
        .unwrap();
        let sp: Vec<[f64; 2]> = s.samples[40..].iter().map(|(_, x)| [x[0], x[1]]).collect();
        let d = max_diff(&r.poincare, &sp);
        eprintln!(
            "Ω = {:.3}: max |ΔP| {d:.1e}, steps {} vs Dopri5 {}",
            p.omega, r.stats.accepted, stats.accepted
        );
        assert!(d < 1e-9, "Ω = {}: {d:e}", p.omega);
        let ds = r.stats.accepted.abs_diff(stats.accepted);
        assert!(
            ds <= stats.accepted / 100,
            "Ω = {}: {} vs {} steps",
            p.omega,
            r.stats.accepted,
            stats.accepted
        );
    }
}
