//! The integrators against problems with known answers: observed orders of convergence (fixed
//! steps), dense-output accuracy, tolerance proportionality of the adaptive methods, agreement of
//! RK4, DP5 and DOP853 on Eq 17 (Poincaré points), typed errors, option validation and work
//! counts.

use std::f64::consts::TAU;
use yawdyn::integrate::{
    AdaptiveOptions, Dop853, Dopri5, DriveOptions, Finish, IntegrationError, NoObserver, OdeSystem,
    Rk4, Sampler, State, Stats, Stepper, integrate,
};
use yawdyn::models::Forced;
use yawdyn::models::reference::{ForcedOscillator, QuadraticBlowup, duffing_eq17};

// ---------------------------------------------------------------------------------------------
// Helpers

/// The linear reference problem: lightly damped (ζ = 0.1, ω0 = 1), forced off resonance
/// (F = 0.5, Ω = 1.3), from x = 1 at rest; its exact solution is transient + steady state.
fn oscillator() -> ForcedOscillator {
    ForcedOscillator::new(0.1, 1.0, 0.5, 1.3).unwrap()
}
const T_END: f64 = 10.0;
fn x0() -> State<2> {
    State::<2>::new(1.0, 0.0)
}

fn tol(tol: f64) -> AdaptiveOptions {
    AdaptiveOptions {
        rtol: tol,
        atol: tol,
        ..Default::default()
    }
}

/// Options under which an adaptive method takes exactly the steps it is asked for: first step
/// `h`, tolerances so loose that no step is rejected. The proposal then only grows, and every
/// `step(sys, t_k)` is clamped to end exactly at `t_k` (checked in [`fixed_step_errors`]).
fn fixed(h: f64) -> AdaptiveOptions {
    AdaptiveOptions {
        rtol: 1e6,
        atol: 1e6,
        h0: h,
        ..Default::default()
    }
}

/// Least-squares slope of `ln y` against `ln x`.
fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len() as f64;
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let ly: Vec<f64> = y.iter().map(|v| v.ln()).collect();
    let mx = lx.iter().sum::<f64>() / n;
    let my = ly.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&ly).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx) * (a - mx)).sum();
    sxy / sxx
}

/// Max-norm errors of a run of `n` equal steps over `[0, T_END]` on the oscillator:
/// `(at T_END, dense output at θ = 1/4, 1/2, 3/4 of every step vs the exact solution, the same
/// vs the exact solution through the step's start)`. The last one isolates the interpolation
/// error from the propagated global error.
fn fixed_step_errors<St: Stepper<2>>(st: &mut St, n: usize) -> [f64; 3] {
    let osc = oscillator();
    let exact = osc.solution(0.0, &x0());
    st.init(&osc, 0.0, &x0());
    let (mut dense_global, mut dense_local) = (0.0f64, 0.0f64);
    for k in 1..=n {
        let tk = T_END * (k as f64 / n as f64);
        st.step(&osc, tk).unwrap();
        assert_eq!(st.t(), tk, "{}: step {k} did not end at t_k", st.name());
        let local = osc.solution(st.t_prev(), st.x_prev());
        for th in [0.25, 0.5, 0.75] {
            let t = st.t_prev() + th * (st.t() - st.t_prev());
            let d = st.dense(t);
            dense_global = dense_global.max((d - exact.at(t)).amax());
            dense_local = dense_local.max((d - local.at(t)).amax());
        }
    }
    assert_eq!(st.stats().accepted, n as u64, "{}", st.name());
    assert_eq!(st.stats().rejected, 0, "{}", st.name());
    [(st.x() - exact.at(T_END)).amax(), dense_global, dense_local]
}

/// Observed orders `[end, dense, local dense]` (slopes of log error vs log h) over `ns` steps.
fn observed_orders<St: Stepper<2>>(mut make: impl FnMut(f64) -> St, ns: &[usize]) -> [f64; 3] {
    let hs: Vec<f64> = ns.iter().map(|&n| T_END / n as f64).collect();
    let mut errs = [vec![], vec![], vec![]];
    let mut name = "";
    for (&n, &h) in ns.iter().zip(&hs) {
        let mut st = make(h);
        name = st.name();
        let e = fixed_step_errors(&mut st, n);
        eprintln!(
            "{name:7} n = {n:4}: end {:.3e}, dense {:.3e}, local dense {:.3e}",
            e[0], e[1], e[2]
        );
        for (v, e) in errs.iter_mut().zip(e) {
            v.push(e);
        }
    }
    let o = [0, 1, 2].map(|i| slope(&hs, &errs[i]));
    eprintln!(
        "{name:7} orders: end {:.2}, dense {:.2}, local dense {:.2}",
        o[0], o[1], o[2]
    );
    o
}

fn in_range(what: &str, v: f64, lo: f64, hi: f64) {
    assert!(v >= lo && v <= hi, "{what} = {v:.3} not in [{lo}, {hi}]");
}

// ---------------------------------------------------------------------------------------------
// Orders of convergence (fixed steps)

#[test]
fn rk4_is_fourth_order_with_fourth_order_hermite_output() {
    let [end, dense, local] = observed_orders(|h| Rk4::new(h).unwrap(), &[50, 100, 200, 400]);
    in_range("RK4 order", end, 3.8, 4.3);
    // Cubic Hermite through O(h^5)-accurate ends: interpolation error O(h^4).
    in_range("RK4 dense order", dense, 3.7, 4.3);
    in_range("RK4 local dense order", local, 3.7, 4.3);
}

#[test]
fn dopri5_is_fifth_order_with_fourth_order_dense_output() {
    let [end, dense, local] =
        observed_orders(|h| Dopri5::new(fixed(h)).unwrap(), &[25, 50, 100, 200]);
    in_range("DP5 order", end, 4.8, 5.4);
    // A continuous extension of order 4 has interpolation error O(h^5), which does not
    // accumulate: the dense output is as accurate as the step ends.
    in_range("DP5 dense order", dense, 4.7, 5.4);
    in_range("DP5 local dense order", local, 4.7, 5.4);
}

#[test]
fn dop853_is_eighth_order_with_seventh_order_dense_output() {
    let ns = [10, 14, 20, 28, 40];
    let [end, dense, local] = observed_orders(|h| Dop853::new(fixed(h)).unwrap(), &ns);
    in_range("DOP853 order", end, 7.6, 8.6);
    in_range("DOP853 dense order", dense, 7.5, 8.6);
    in_range("DOP853 local dense order", local, 7.5, 8.6);
    // Without its dense output the same steps, but Hermite interpolation (O(h^4)).
    let [end_nd, dense_nd, _] =
        observed_orders(|h| Dop853::with_dense_output(fixed(h), false).unwrap(), &ns);
    assert_eq!(end_nd, end);
    in_range("DOP853 Hermite order", dense_nd, 3.6, 4.3);
}

// ---------------------------------------------------------------------------------------------
// Tolerance proportionality

/// Max error over samples every 0.25 on [0, T_END] (from the dense output) and the steps taken.
fn tolerance_run<St: Stepper<2>>(st: &mut St) -> (f64, Stats) {
    let osc = oscillator();
    let exact = osc.solution(0.0, &x0());
    let mut s = Sampler::interpolating(0.0, 0.25, 41);
    let (finish, stats) = integrate(
        &osc,
        st,
        0.0,
        &x0(),
        T_END,
        &mut s,
        &DriveOptions::default(),
    )
    .unwrap();
    assert_eq!(finish, Finish::EndReached);
    assert_eq!(s.samples.len(), 41);
    let e = s
        .samples
        .iter()
        .map(|(t, x)| (x - exact.at(*t)).amax())
        .fold(0.0, f64::max);
    (e, stats)
}

fn check_proportionality<St: Stepper<2>>(mut make: impl FnMut(AdaptiveOptions) -> St) {
    let tols: Vec<f64> = (4..=11).map(|k| 10f64.powi(-k)).collect();
    let mut errs = vec![];
    let mut name = "";
    for &t in &tols {
        let mut st = make(tol(t));
        name = st.name();
        let (e, stats) = tolerance_run(&mut st);
        eprintln!(
            "{name:7} tol {t:.0e}: error {e:.3e} = {:.2} tol; {stats}",
            e / t
        );
        // Local extrapolation with per-step control: the global error is a small multiple of
        // the tolerance on this problem (measured 2-5).
        in_range("error / tol", e / t, 0.1, 20.0);
        errs.push(e);
    }
    let p = slope(&tols, &errs);
    eprintln!("{name:7} slope of log error vs log tol: {p:.3}");
    in_range("tolerance proportionality slope", p, 0.9, 1.1);
}

#[test]
fn dopri5_error_is_proportional_to_tolerance() {
    check_proportionality(|o| Dopri5::new(o).unwrap());
}

#[test]
fn dop853_error_is_proportional_to_tolerance() {
    check_proportionality(|o| Dop853::new(o).unwrap());
}

// ---------------------------------------------------------------------------------------------
// Agreement on Eq 17

const PERIODS: usize = 50;

/// Poincaré points `x(2πn/Ω)`, n = 0..=50, of Eq 17 from rest, with the work counters.
fn poincare<St: Stepper<2>>(st: &mut St) -> (Vec<(f64, State<2>)>, Stats) {
    let sys = duffing_eq17();
    let period = TAU / sys.omega;
    let mut s = Sampler::new(0.0, period, PERIODS + 1);
    let (finish, stats) = integrate(
        &sys,
        st,
        0.0,
        &State::<2>::zeros(),
        PERIODS as f64 * period,
        &mut s,
        &DriveOptions::default(),
    )
    .unwrap();
    assert_eq!(finish, Finish::EndReached);
    assert_eq!(s.samples.len(), PERIODS + 1);
    (s.samples, stats)
}

/// Max over the Poincaré points of the max-norm difference.
fn max_diff(a: &[(f64, State<2>)], b: &[(f64, State<2>)]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| {
            assert_eq!(p.0, q.0, "sample times must be identical");
            (p.1 - q.1).amax()
        })
        .fold(0.0, f64::max)
}

/// Eq 17 with γ = 0.05, α1 = 0.1, α2 = 0.5, Δ = 0.01, F = 0.5, Ω = 1.8 from rest settles on a
/// stable period-1 orbit (the Poincaré points converge, see the last assertion): the flow
/// contracts phase volume like e^{−γt}, so integration errors are not amplified exponentially
/// and each method's global error stays a small multiple of its local error control. Hence:
/// - the reference, DOP853 at tol 1e-13, is accurate to ~1e-12; it is itself checked against
///   RK4 with Richardson extrapolation (error O(h^6) ≈ 1e-12 at h = T/400);
/// - RK4's error at h = T/200 must match its Richardson estimate |x_h − x_{h/2}| · 16/15 to
///   within a factor 2 (it is an O(h^4) error, nothing else);
/// - DP5 and DOP853 at tol 1e-10 must agree with the reference to 30 tol: on the linear problem
///   the error/tol ratio is 2-5 (test above); the factor 30 leaves room for the nonlinearity.
#[test]
fn all_methods_agree_on_eq17_poincare_points() {
    let period = TAU / duffing_eq17().omega;
    let (reference, ref_stats) = poincare(&mut Dop853::new(tol(1e-13)).unwrap());
    let (rk_h, rk_h_stats) = poincare(&mut Rk4::new(period / 200.0).unwrap());
    let (rk_h2, _) = poincare(&mut Rk4::new(period / 400.0).unwrap());
    let (dp5, dp5_stats) = poincare(&mut Dopri5::new(tol(1e-10)).unwrap());
    let (d853, d853_stats) = poincare(&mut Dop853::new(tol(1e-10)).unwrap());
    let (d853_nd, d853_nd_stats) =
        poincare(&mut Dop853::with_dense_output(tol(1e-10), false).unwrap());

    // RK4 hits the sample times by index: 200 steps per period, never shortened.
    assert_eq!(rk_h_stats.accepted, 200 * PERIODS as u64);

    let richardson: Vec<(f64, State<2>)> = rk_h2
        .iter()
        .zip(&rk_h)
        .map(|(a, b)| (a.0, a.1 + (a.1 - b.1) / 15.0))
        .collect();
    let e_ref = max_diff(&reference, &richardson);
    let e_rk = max_diff(&rk_h, &reference);
    let est_rk = max_diff(&rk_h, &rk_h2) * 16.0 / 15.0;
    let e_dp5 = max_diff(&dp5, &reference);
    let e_853 = max_diff(&d853, &reference);
    let e_853_nd = max_diff(&d853_nd, &reference);
    eprintln!("reference DOP853 1e-13 ({ref_stats}) vs extrapolated RK4: {e_ref:.3e}");
    eprintln!("RK4 T/200 ({rk_h_stats}): {e_rk:.3e}, Richardson estimate {est_rk:.3e}");
    eprintln!("DP5 1e-10 ({dp5_stats}): {e_dp5:.3e}");
    eprintln!("DOP853 1e-10 ({d853_stats}): {e_853:.3e}");
    eprintln!("DOP853 1e-10 without dense output ({d853_nd_stats}): {e_853_nd:.3e}");
    assert!(e_ref < 1e-11, "reference vs extrapolated RK4: {e_ref:e}");
    in_range("RK4 error / Richardson estimate", e_rk / est_rk, 0.5, 2.0);
    assert!(e_dp5 < 30.0 * 1e-10, "DP5: {e_dp5:e}");
    assert!(e_853 < 30.0 * 1e-10, "DOP853: {e_853:e}");
    assert!(e_853_nd < 30.0 * 1e-10, "DOP853 (no dense): {e_853_nd:e}");
    // DOP853 needs far fewer steps than DP5 at the same tolerance.
    assert!(d853_stats.accepted * 3 < dp5_stats.accepted);

    // The attractor: the Poincaré points converge (period-1 orbit), which is what makes the
    // error bounds above meaningful.
    let last = reference[PERIODS].1;
    let jump_late = (reference[PERIODS].1 - reference[PERIODS - 1].1).amax();
    let jump_early = (reference[11].1 - reference[10].1).amax();
    eprintln!("last Poincaré point {last:?}, late jump {jump_late:.2e}, early {jump_early:.2e}");
    assert!(jump_late < 0.1 * jump_early);
}

/// The Poincaré points of Eq 17 (as above) over `periods` periods, the sampler ending a step at
/// each (`exact`) or interpolating.
fn strobe<St: Stepper<2>>(st: &mut St, periods: usize, exact: bool) -> Vec<(f64, State<2>)> {
    let sys = duffing_eq17();
    let period = TAU / sys.omega;
    let mut s = if exact {
        Sampler::new(period, period, periods)
    } else {
        Sampler::interpolating(period, period, periods)
    };
    let end = periods as f64 * period;
    integrate(
        &sys,
        st,
        0.0,
        &State::<2>::zeros(),
        end,
        &mut s,
        &DriveOptions::default(),
    )
    .unwrap();
    assert_eq!(s.samples.len(), periods);
    s.samples
}

/// Why the driver ends a step at every exact sample time even for methods with dense output:
/// DP5's step result is of order 5, its continuous extension of order 4 with an error of the
/// size of the tolerance, which then dominates stroboscopic samples. Over a range of tolerances
/// the step-end Poincaré points are several times closer to the reference (summed: 0.12 of the
/// interpolated errors when this was written) and within the tolerance, while the interpolated
/// ones exceed it (at Ω = 1.8 of workload BIF, 700 periods: 2.9e-9 at tol 1e-9).
#[test]
fn poincare_points_from_step_ends_beat_the_dense_output() {
    // The last 100 of 400 periods: the transient has decayed (e^(−γt/2) ≈ 1e-7), the numerical
    // solutions sit on their period maps' fixed points.
    const N: usize = 400;
    let last = |v: Vec<(f64, State<2>)>| v[N - 100..].to_vec();
    let reference = last(strobe(&mut Dop853::new(tol(1e-13)).unwrap(), N, true));
    let (mut sum_exact, mut sum_dense) = (0.0, 0.0);
    for t in [2e-9, 1e-9, 5e-10, 2e-10] {
        let run = |exact| last(strobe(&mut Dopri5::new(tol(t)).unwrap(), N, exact));
        let e_exact = max_diff(&run(true), &reference);
        let e_dense = max_diff(&run(false), &reference);
        eprintln!("DP5 tol {t:e}: step ends {e_exact:.3e}, dense output {e_dense:.3e}");
        assert!(e_exact < 1.5 * t, "tol {t:e}: step-end error {e_exact:e}");
        sum_exact += e_exact;
        sum_dense += e_dense;
    }
    eprintln!(
        "summed: step ends / dense output = {:.3}",
        sum_exact / sum_dense
    );
    assert!(
        sum_exact < 0.4 * sum_dense,
        "{sum_exact:e} vs {sum_dense:e}"
    );
}

// ---------------------------------------------------------------------------------------------
// Typed errors

/// Runs `x' = x²`, x(0) = 1 to t = 2 (blow-up at t = 1).
fn blowup<St: Stepper<1>>(st: &mut St, bound: f64) -> IntegrationError {
    let opts = DriveOptions {
        divergence_bound: bound,
        ..Default::default()
    };
    let x0 = State::<1>::new(1.0);
    integrate(&QuadraticBlowup, st, 0.0, &x0, 2.0, &mut NoObserver, &opts).unwrap_err()
}

fn check_underflow(e: IntegrationError, h_min: f64) {
    match e {
        IntegrationError::StepSizeUnderflow { t, h } => {
            eprintln!(
                "underflow at t = {t} (1 - t = {:.3e}), h = {h:.3e}",
                1.0 - t
            );
            // The numerical singularity sits within about the tolerance of t = 1.
            assert!((t - 1.0).abs() < 1e-6, "t = {t}");
            assert!(h < h_min, "h = {h:e}");
        }
        e => panic!("expected StepSizeUnderflow, got {e:?}"),
    }
}

#[test]
fn finite_time_blowup_gives_step_size_underflow_near_t_1() {
    let o = tol(1e-9);
    check_underflow(blowup(&mut Dopri5::new(o).unwrap(), f64::INFINITY), o.h_min);
    check_underflow(blowup(&mut Dop853::new(o).unwrap(), f64::INFINITY), o.h_min);
    // A larger h_min stops earlier, still before and near t = 1.
    let o = AdaptiveOptions { h_min: 1e-8, ..o };
    check_underflow(blowup(&mut Dopri5::new(o).unwrap(), f64::INFINITY), o.h_min);
}

#[test]
fn finite_time_blowup_gives_diverged_with_the_default_bound() {
    let bound = DriveOptions::default().divergence_bound;
    let mut runs: Vec<(&str, IntegrationError)> = vec![
        (
            "dopri5",
            blowup(&mut Dopri5::new(tol(1e-9)).unwrap(), bound),
        ),
        (
            "dop853",
            blowup(&mut Dop853::new(tol(1e-9)).unwrap(), bound),
        ),
    ];
    runs.push(("rk4", blowup(&mut Rk4::new(1e-3).unwrap(), bound)));
    for (name, e) in runs {
        match e {
            IntegrationError::Diverged { t, norm, bound: b } => {
                eprintln!("{name}: diverged at t = {t}, |x| = {norm:.3e}");
                assert_eq!(b, bound);
                assert!(norm > bound || !norm.is_finite(), "{name}: {norm}");
                // RK4 (h = 1e-3) may step over the singularity.
                assert!((t - 1.0).abs() <= 1.1e-3, "{name}: t = {t}");
                if name != "rk4" {
                    // The adaptive methods follow the exact solution up to the bound: x = norm
                    // is reached at t = 1 − 1/norm, up to a shift of the singularity of about
                    // the tolerance.
                    let t_exact = 1.0 - 1.0 / norm;
                    assert!((t - t_exact).abs() < 1e-9, "{name}: t = {t} vs {t_exact}");
                }
            }
            e => panic!("{name}: expected Diverged, got {e:?}"),
        }
    }
}

#[test]
fn step_limit_gives_max_steps_exceeded() {
    let sys = duffing_eq17();
    let opts = DriveOptions {
        max_steps: 50,
        ..Default::default()
    };
    let x0 = State::<2>::zeros();
    let t_end = 100.0 * sys.forcing_period();
    let mut st = Dopri5::new(tol(1e-9)).unwrap();
    let e = integrate(&sys, &mut st, 0.0, &x0, t_end, &mut NoObserver, &opts).unwrap_err();
    match e {
        IntegrationError::MaxStepsExceeded { t, h, max_steps } => {
            assert_eq!(max_steps, 50);
            assert_eq!(t, st.t());
            assert_eq!(h, st.h());
            assert!(t > 0.0 && t < t_end && h > 0.0);
            assert_eq!(st.stats().accepted + st.stats().rejected, 50);
        }
        e => panic!("expected MaxStepsExceeded, got {e:?}"),
    }
    let mut rk = Rk4::new(0.01).unwrap();
    let e = integrate(&sys, &mut rk, 0.0, &x0, t_end, &mut NoObserver, &opts).unwrap_err();
    assert!(matches!(
        e,
        IntegrationError::MaxStepsExceeded { max_steps: 50, t, .. } if (t - 0.5).abs() < 1e-12
    ));
}

/// A right-hand side that is NaN everywhere: the adaptive methods reject every attempt (by the
/// largest factor) until the step underflows; RK4 produces a NaN state, reported as Diverged.
#[test]
fn non_finite_rhs_gives_typed_errors() {
    struct Nan;
    impl OdeSystem<1> for Nan {
        fn rhs(&self, _t: f64, x: &State<1>) -> State<1> {
            State::<1>::new(x[0] * f64::NAN)
        }
    }
    let x0 = State::<1>::new(1.0);
    let d = DriveOptions::default();
    let mut dp = Dopri5::new(AdaptiveOptions {
        h0: 0.1,
        ..tol(1e-9)
    })
    .unwrap();
    let e = integrate(&Nan, &mut dp, 0.0, &x0, 1.0, &mut NoObserver, &d).unwrap_err();
    assert!(
        matches!(e, IntegrationError::StepSizeUnderflow { t: 0.0, .. }),
        "{e:?}"
    );
    // Each rejection shrinks by 0.2: 0.1 · 0.2^k < 1e-14 first for k = 19.
    assert_eq!(dp.stats().rejected, 19);
    let mut d8 = Dop853::new(AdaptiveOptions {
        h0: 0.1,
        ..tol(1e-9)
    })
    .unwrap();
    let e = integrate(&Nan, &mut d8, 0.0, &x0, 1.0, &mut NoObserver, &d).unwrap_err();
    assert!(
        matches!(e, IntegrationError::StepSizeUnderflow { t: 0.0, .. }),
        "{e:?}"
    );
    let mut rk = Rk4::new(0.1).unwrap();
    let e = integrate(&Nan, &mut rk, 0.0, &x0, 1.0, &mut NoObserver, &d).unwrap_err();
    assert!(
        matches!(e, IntegrationError::Diverged { norm, .. } if norm.is_nan()),
        "{e:?}"
    );
}

#[test]
fn invalid_options_are_rejected() {
    let ok = AdaptiveOptions::default();
    let bad = [
        AdaptiveOptions { rtol: 0.0, ..ok },
        AdaptiveOptions { rtol: -1e-6, ..ok },
        AdaptiveOptions {
            rtol: f64::NAN,
            ..ok
        },
        AdaptiveOptions {
            rtol: f64::INFINITY,
            ..ok
        },
        AdaptiveOptions { atol: 0.0, ..ok },
        AdaptiveOptions {
            atol: f64::NAN,
            ..ok
        },
        AdaptiveOptions { h0: -0.1, ..ok },
        AdaptiveOptions { h0: f64::NAN, ..ok },
        AdaptiveOptions { h_max: 0.0, ..ok },
        AdaptiveOptions {
            h_max: f64::NAN,
            ..ok
        },
        AdaptiveOptions { h_min: 0.0, ..ok },
        AdaptiveOptions {
            h_min: 1.0,
            h_max: 0.5,
            ..ok
        },
        AdaptiveOptions { safety: 0.0, ..ok },
        AdaptiveOptions { safety: 1.0, ..ok },
        AdaptiveOptions {
            safety: f64::NAN,
            ..ok
        },
    ];
    for o in bad {
        for r in [
            Dopri5::<2>::new(o).map(|_| ()),
            Dop853::<2>::new(o).map(|_| ()),
            Dop853::<2>::with_dense_output(o, false).map(|_| ()),
        ] {
            match r {
                Err(IntegrationError::InvalidOption(msg)) => assert!(!msg.is_empty()),
                r => panic!("{o:?} accepted: {r:?}"),
            }
        }
    }
    assert!(Dopri5::<2>::new(ok).is_ok() && Dop853::<2>::new(ok).is_ok());
    for h in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            Rk4::<2>::new(h),
            Err(IntegrationError::InvalidOption(_))
        ));
    }
    // The driver rejects a reversed or non-finite time span and a non-finite initial state.
    let osc = oscillator();
    let mut st = Dopri5::new(ok).unwrap();
    let d = DriveOptions::default();
    let e = integrate(&osc, &mut st, 1.0, &x0(), 0.0, &mut NoObserver, &d).unwrap_err();
    assert!(matches!(e, IntegrationError::InvalidOption(_)));
    let e = integrate(&osc, &mut st, 0.0, &x0(), f64::NAN, &mut NoObserver, &d).unwrap_err();
    assert!(matches!(e, IntegrationError::InvalidOption(_)));
    let nan = State::<2>::new(f64::NAN, 0.0);
    let e = integrate(&osc, &mut st, 0.0, &nan, 1.0, &mut NoObserver, &d).unwrap_err();
    assert!(matches!(e, IntegrationError::Diverged { t: 0.0, .. }));
}

// ---------------------------------------------------------------------------------------------
// Work counts, step clamping, step limits

/// Eq 17 over 10 periods, with a first step so large that it is rejected.
fn counted<St: Stepper<2>>(st: &mut St) -> Stats {
    let sys = duffing_eq17();
    let mut s = Sampler::new(0.0, sys.forcing_period(), 11);
    let (_, stats) = integrate(
        &sys,
        st,
        0.0,
        &State::<2>::new(0.3, 0.0),
        10.0 * sys.forcing_period(),
        &mut s,
        &DriveOptions::default(),
    )
    .unwrap();
    assert_eq!(stats, st.stats());
    eprintln!("{}: {stats}", st.name());
    stats
}

#[test]
fn rhs_evaluation_counts() {
    let big = AdaptiveOptions {
        h0: 3.0,
        ..tol(1e-9)
    };
    // DP5: 1 (f at t0) + 6 per attempt (FSAL: the 7th stage is the next step's first).
    let s = counted(&mut Dopri5::new(big).unwrap());
    assert!(s.rejected >= 1);
    assert_eq!(s.rhs_evals, 1 + 6 * (s.accepted + s.rejected));
    // ... + 1 for the automatic initial step.
    let s = counted(&mut Dopri5::new(tol(1e-9)).unwrap());
    assert_eq!(s.rhs_evals, 2 + 6 * (s.accepted + s.rejected));
    // DOP853: 11 stages per attempt, the FSAL stage only when accepted, 3 dense stages.
    let s = counted(&mut Dop853::new(big).unwrap());
    assert!(s.rejected >= 1);
    assert_eq!(s.rhs_evals, 1 + 15 * s.accepted + 11 * s.rejected);
    let s = counted(&mut Dop853::with_dense_output(big, false).unwrap());
    assert!(s.rejected >= 1);
    assert_eq!(s.rhs_evals, 1 + 12 * s.accepted + 11 * s.rejected);
    let s = counted(&mut Dop853::new(tol(1e-9)).unwrap());
    assert_eq!(s.rhs_evals, 2 + 15 * s.accepted + 11 * s.rejected);
    // RK4: 1 + 4 per step.
    let s = counted(&mut Rk4::new(0.05).unwrap());
    assert_eq!((s.rejected, s.rhs_evals), (0, 1 + 4 * s.accepted));
}

/// A step clamped to a nearby `t_stop` ends exactly there and leaves the proposal intact.
fn check_clamp<St: Stepper<2>>(mut st: St) {
    let osc = oscillator();
    st.init(&osc, 0.0, &x0());
    for _ in 0..5 {
        st.step(&osc, f64::INFINITY).unwrap();
    }
    let h = st.h();
    let t = st.t();
    let target = t + 1e-3 * h;
    st.step(&osc, target).unwrap();
    assert_eq!(st.t(), target, "{}", st.name());
    assert!(
        st.h() >= h,
        "{}: proposal {} shrank from {h}",
        st.name(),
        st.h()
    );
    // The next unclamped step uses the remembered proposal.
    let h2 = st.h();
    st.step(&osc, f64::INFINITY).unwrap();
    let taken = st.t() - st.t_prev();
    assert!(
        (taken - h2).abs() <= 1e-14 * h2,
        "{}: {taken} vs {h2}",
        st.name()
    );
    // A stop within 1 % beyond the proposal is reached in one step.
    let t = st.t();
    let h = st.h();
    st.step(&osc, t + 1.005 * h).unwrap();
    assert_eq!(st.t(), t + 1.005 * h);
}

#[test]
fn clamping_to_t_stop_keeps_the_proposed_step() {
    check_clamp(Dopri5::new(tol(1e-8)).unwrap());
    check_clamp(Dop853::new(tol(1e-8)).unwrap());
}

fn check_t_stop_not_ahead<St: Stepper<2>>(mut st: St) {
    let osc = oscillator();
    st.init(&osc, 1.0, &x0());
    for t_stop in [1.0, 0.5, f64::NAN] {
        let e = st.step(&osc, t_stop).unwrap_err();
        assert!(matches!(e, IntegrationError::InvalidOption(_)), "{e:?}");
    }
    assert_eq!((st.t(), st.stats().accepted), (1.0, 0));
}

#[test]
fn a_stop_time_not_ahead_is_rejected() {
    check_t_stop_not_ahead(Dopri5::new(tol(1e-8)).unwrap());
    check_t_stop_not_ahead(Dop853::new(tol(1e-8)).unwrap());
}

fn check_h_max<St: Stepper<2>>(mut st: St, h_max: f64) {
    let osc = oscillator();
    st.init(&osc, 0.0, &x0());
    while st.t() < 1.0 {
        st.step(&osc, 1.0).unwrap();
        assert!(st.h() <= h_max, "{}: proposal {}", st.name(), st.h());
        // A step that ends at t_stop may be stretched by up to 1 % to get there.
        let taken = st.t() - st.t_prev();
        assert!(taken <= 1.01 * h_max, "{}: step {taken}", st.name());
    }
    assert!(st.stats().accepted >= 99, "{}", st.name());
}

#[test]
fn h_max_bounds_every_step() {
    let o = AdaptiveOptions {
        h_max: 0.01,
        ..tol(1e-6)
    };
    check_h_max(Dopri5::new(o).unwrap(), 0.01);
    check_h_max(Dop853::new(o).unwrap(), 0.01);
    // Also the user's first step.
    check_h_max(Dopri5::new(AdaptiveOptions { h0: 1.0, ..o }).unwrap(), 0.01);
}

/// DOP853 without dense output: the driver ends steps at the sample times, so every sample is a
/// step end and exact to the tolerance.
#[test]
fn dop853_without_dense_output_steps_to_sample_times() {
    let osc = oscillator();
    let exact = osc.solution(0.0, &x0());
    let mut st = Dop853::with_dense_output(tol(1e-10), false).unwrap();
    struct EndTimes(Vec<f64>);
    impl<const N: usize> yawdyn::integrate::Observer<N> for EndTimes {
        fn on_step<St: Stepper<N>>(&mut self, st: &St) -> std::ops::ControlFlow<()> {
            self.0.push(st.t());
            std::ops::ControlFlow::Continue(())
        }
    }
    let mut obs = (Sampler::new(0.1, 0.1, 99), EndTimes(vec![]));
    integrate(
        &osc,
        &mut st,
        0.0,
        &x0(),
        T_END,
        &mut obs,
        &DriveOptions::default(),
    )
    .unwrap();
    let (s, EndTimes(ends)) = obs;
    let mut steps_at_samples = 0;
    assert_eq!(s.samples.len(), 99);
    for (k, (t, x)) in s.samples.iter().enumerate() {
        if ends.contains(t) {
            steps_at_samples += 1;
        }
        assert!((x - exact.at(*t)).amax() < 1e-9, "sample {k} at t = {t}");
    }
    assert_eq!(steps_at_samples, 99);
}
