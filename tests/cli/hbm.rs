//! Frequency responses of Eq 17 (issue 4): the single-harmonic balance against Eq 25 and the
//! corrected closed form, the multi-harmonic balance against time integration and shooting, and
//! the outputs.

use nalgebra::DVector;
use std::f64::consts::TAU;
use yawdyn::continuation::{ContinuationOptions, EndReason, Problem, SpecialKind, newton};
use yawdyn::figures::hbm as plot;
use yawdyn::hbm::fourier::interpolate;
use yawdyn::hbm::{
    HbmError, HbmOptions, Method, MultiHarmonic, Response, Shooting, SingleHarmonic,
    frequency_response,
};
use yawdyn::integrate::{DriveOptions, Rk4, Sampler, integrate};
use yawdyn::models::{Duffing, DuffingParams};
use yawdyn::output::{branch as output, sweep::read_summary};

fn fig3(forcing: f64, delta: f64) -> DuffingParams {
    DuffingParams {
        gamma: 0.0228,
        alpha1: 0.6457,
        alpha2: 0.0716,
        delta,
        forcing,
    }
}

fn fig4a(forcing: f64, delta: f64) -> DuffingParams {
    DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta,
        forcing,
    }
}

fn fig4b(forcing: f64, delta: f64) -> DuffingParams {
    DuffingParams {
        gamma: 0.05,
        alpha1: 0.5,
        alpha2: 0.8,
        delta,
        forcing,
    }
}

fn opts(method: Method, w0: f64, w1: f64) -> HbmOptions {
    HbmOptions {
        method,
        omega_min: w0,
        omega_max: w1,
        ..HbmOptions::default()
    }
}

fn folds(r: &Response) -> Vec<f64> {
    r.folds().map(|f| f.omega).collect()
}

/// The folds of Eq 25 from the closed form alone: the local extrema of `Ω_+(a)` (Eq 26 with the
/// + root), by a grid and golden-section refinement.
fn closed_form_folds(h: &SingleHarmonic, a_peak: f64) -> Vec<f64> {
    let w = |a: f64| h.omega_squared(a).map(|(_, hi)| hi.sqrt());
    let m = 4000;
    let grid: Vec<(f64, f64)> = (1..m)
        .filter_map(|i| {
            let a = a_peak * i as f64 / m as f64;
            w(a).map(|v| (a, v))
        })
        .collect();
    let mut out = Vec::new();
    for k in 1..grid.len() - 1 {
        let (l, c, r) = (grid[k - 1].1, grid[k].1, grid[k + 1].1);
        let is_max = c > l && c > r;
        let is_min = c < l && c < r;
        if !(is_max || is_min) {
            continue;
        }
        let sign = if is_max { 1.0 } else { -1.0 };
        let (mut lo, mut hi) = (grid[k - 1].0, grid[k + 1].0);
        let g = 0.5 * (5f64.sqrt() - 1.0);
        while hi - lo > 1e-13 {
            let (x1, x2) = (hi - g * (hi - lo), lo + g * (hi - lo));
            if sign * w(x1).unwrap() > sign * w(x2).unwrap() {
                hi = x2;
            } else {
                lo = x1;
            }
        }
        out.push(w(0.5 * (lo + hi)).unwrap());
    }
    out
}

#[test]
fn single_harmonic_branch_satisfies_eq25_and_the_closed_form() {
    for forcing in [0.0143, 0.0358] {
        let p = fig3(forcing, 0.0);
        let h = SingleHarmonic::new(p);
        let r = frequency_response(&p, &opts(Method::Single, 0.4, 1.4)).unwrap();
        assert_eq!(r.end, EndReason::LeftRange { lambda: 1.4 });
        assert!(r.points.len() > 50);
        for pt in &r.points {
            let a = pt.amplitude;
            assert!(
                h.eq25(a, pt.omega).abs() <= 1e-10,
                "Eq 25 at Ω = {}",
                pt.omega
            );
            // Corrected Eq 26: Ω² is one of its two roots.
            let (lo, hi) = h
                .omega_squared(a)
                .expect("a response of this amplitude exists");
            let w2 = pt.omega * pt.omega;
            let d = (w2 - lo).abs().min((w2 - hi).abs());
            assert!(d < 1e-9, "Ω² = {w2} vs Eq 26 roots {lo}, {hi}");
        }
        // Peak against the closed form (where the two roots of Eq 26 merge).
        let (wp, ap) = h.closed_form_peak().unwrap();
        let pk = r.peak.unwrap();
        assert!(pk.refined);
        assert!((pk.omega - wp).abs() < 1e-7, "{} vs {wp}", pk.omega);
        assert!((pk.amplitude - ap).abs() < 1e-9, "{} vs {ap}", pk.amplitude);
        // Folds: the extrema of Ω_+(a), to 1e-8 (the issue asks 1e-6).
        let want = closed_form_folds(&h, ap);
        let got = folds(&r);
        assert_eq!(got.len(), 2, "{got:?}");
        assert_eq!(want.len(), 2, "{want:?}");
        for w in &want {
            let d = got
                .iter()
                .map(|g| (g - w).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-8, "fold {w}: continuation {got:?}");
        }
        // The unstable middle branch lies between the folds, in arclength order.
        let fold_s: Vec<usize> = r
            .folds()
            .map(|f| {
                r.points
                    .iter()
                    .position(|p| (p.omega - f.omega).abs() < 0.02 && p.stable == Some(false))
                    .unwrap()
            })
            .collect();
        assert!(!fold_s.is_empty());
        let n_unstable = r.points.iter().filter(|p| p.stable == Some(false)).count();
        assert!(n_unstable >= 5, "{n_unstable} unstable points");
        // Slow-flow eigenvalues: trace −γ everywhere; one positive real eigenvalue when unstable.
        for pt in &r.points {
            let st = pt.stability.as_ref().unwrap();
            let tr = st.values[0].re + st.values[1].re;
            assert!((tr + p.gamma).abs() < 1e-12);
            if pt.stable == Some(false) {
                assert_eq!(pt.n_unstable, 1);
                assert!(st.values.iter().all(|v| v.im == 0.0));
            }
        }
    }
}

/// Shoots from `x0` at fixed Ω and returns the periodic orbit's initial state, amplitude and
/// whether its multipliers are inside the unit circle.
fn shoot_at(
    p: &DuffingParams,
    omega: f64,
    x0: [f64; 2],
    steps: usize,
) -> (DVector<f64>, f64, bool) {
    let sh = Shooting::rk4(*p, steps).unwrap();
    let u = newton(
        &sh,
        &DVector::from_vec(x0.to_vec()),
        omega,
        1e-11,
        1e-10,
        40,
    )
    .unwrap()
    .u;
    let st = sh.stability(&u, omega).unwrap();
    let a = sh.orbit(&u, omega, 64).unwrap().amplitude();
    (u, a, st.is_stable())
}

#[test]
fn single_harmonic_stability_agrees_with_shooting_floquet_multipliers() {
    let p = fig3(0.0358, 0.0);
    let r = frequency_response(&p, &opts(Method::Single, 0.6, 1.1)).unwrap();
    let fold_w = folds(&r);
    let (mut compared, mut unstable) = (0, 0);
    for pt in r.points.iter().step_by(3) {
        if fold_w.iter().any(|f| (f - pt.omega).abs() < 5e-3) {
            continue;
        }
        // y(0) = A_c, y'(0) = Ω A_s.
        let x0 = [pt.series.cos[0], pt.omega * pt.series.sin[0]];
        let (_, a, stable) = shoot_at(&p, pt.omega, x0, 256);
        assert!(
            (a - pt.amplitude).abs() < 0.03 * pt.amplitude,
            "Ω = {}: shooting found amplitude {a}, HB {}",
            pt.omega,
            pt.amplitude
        );
        assert_eq!(Some(stable), pt.stable, "Ω = {}, a = {}", pt.omega, a);
        compared += 1;
        unstable += usize::from(!stable);
    }
    assert!(
        compared > 20 && unstable >= 3,
        "{compared} compared, {unstable} unstable"
    );
}

/// The multi-harmonic solution at Ω on the branch of the largest (or smallest) one-harmonic
/// response.
fn hb_point(
    p: &DuffingParams,
    h: usize,
    omega: f64,
    largest: bool,
) -> (MultiHarmonic, DVector<f64>) {
    let mh = MultiHarmonic::new(*p, h).unwrap();
    let mut u = mh.initial_guess(omega);
    let sols = SingleHarmonic::new(*p).solutions(omega);
    let (ac, as_) = if largest {
        *sols.last().unwrap()
    } else {
        sols[0]
    };
    u[1] = ac;
    u[2] = as_;
    let u = newton(&mh, &u, omega, 1e-12, 1e-12, 60).unwrap().u;
    (mh, u)
}

/// The steady-state amplitude and mean of Eq 17 by RK4 over `periods` forcing periods from
/// `x0`, from 128 samples of the last period.
fn long_run(p: &DuffingParams, omega: f64, x0: [f64; 2], periods: usize) -> (f64, f64) {
    let t = TAU / omega;
    let mut rk = Rk4::<2>::new(t / 512.0).unwrap();
    let m = 128;
    let t_first = (periods - 1) as f64 * t;
    let mut obs = Sampler::<2>::new(t_first, t / m as f64, m);
    integrate(
        &Duffing::new(*p, omega),
        &mut rk,
        0.0,
        &x0.into(),
        periods as f64 * t,
        &mut obs,
        &DriveOptions::default(),
    )
    .unwrap();
    let y: Vec<f64> = obs.samples.iter().map(|(_, x)| x[0]).collect();
    let s = interpolate(&y, m / 2 - 1);
    (s.amplitude(), s.a0)
}

#[test]
fn multi_harmonic_amplitude_converges_with_h_and_matches_time_integration() {
    // Fig 4b, F = 0.2, Δ = 0.01: a strongly nonlinear upper-branch orbit (a ≈ 1.7) and a
    // lower-branch one.
    let p = fig4b(0.2, 0.01);
    for (omega, largest) in [(1.5, true), (0.6, false)] {
        let (_, u_ref) = hb_point(&p, 21, omega, largest);
        let a_ref = yawdyn::hbm::Harmonics::from_unknowns(u_ref.as_slice()).amplitude();
        let errs: Vec<f64> = [1, 3, 5, 7, 9, 11]
            .iter()
            .map(|&h| {
                let (mh, u) = hb_point(&p, h, omega, largest);
                (mh.series(&u).amplitude() - a_ref).abs() / a_ref
            })
            .collect();
        for w in errs.windows(2) {
            assert!(
                w[1] < w[0] || w[1] < 1e-13,
                "Ω = {omega}: not converging {errs:?}"
            );
        }
        assert!(
            errs[0] > 1e-4,
            "the one-harmonic error should be visible: {errs:?}"
        );
        assert!(errs[5] < 1e-8, "{errs:?}");
        // Against a long time integration from a perturbed state (transient e^{-γt/2}).
        let (mh, u) = hb_point(&p, 15, omega, largest);
        let x0 = mh.initial_state(&u, omega);
        let s = mh.series(&u);
        assert!(mh.time_residual(&u, omega) < 1e-8);
        let (a_ti, mean_ti) = long_run(&p, omega, [x0[0] + 0.01, x0[1]], 200);
        let rel = (a_ti - s.amplitude()).abs() / s.amplitude();
        assert!(
            rel < 1e-6,
            "Ω = {omega}: HB {} vs time integration {a_ti} ({rel:.2e})",
            s.amplitude()
        );
        assert!(
            (mean_ti - s.a0).abs() < 1e-6,
            "mean {mean_ti} vs A0 {}",
            s.a0
        );
        assert!(s.a0.abs() > 1e-3, "Δ must produce a mean");
    }
}

#[test]
fn hb_folds_match_shooting_and_one_harmonic_error_for_fig3() {
    let shoot = |method: Method, p: &DuffingParams, w0: f64, w1: f64| {
        let o = HbmOptions {
            harmonics: 9,
            steps_per_period: 512,
            orbit_samples: 64,
            continuation: ContinuationOptions {
                ds_max: 0.05,
                ..ContinuationOptions::default()
            },
            ..opts(method, w0, w1)
        };
        frequency_response(p, &o).unwrap()
    };
    for forcing in [0.0143, 0.0358] {
        for delta in [0.0, 0.0106] {
            let p = fig3(forcing, delta);
            let (w0, w1) = if forcing < 0.02 {
                (0.8, 0.85)
            } else {
                (0.82, 0.95)
            };
            let hb1 = folds(&shoot(Method::Single, &p, w0, w1));
            let hb = folds(&shoot(Method::Multi, &p, w0, w1));
            let sh = shoot(Method::Shooting, &p, w0, w1);
            assert!(sh.end.is_complete());
            let ex = folds(&sh);
            assert_eq!(ex.len(), 2);
            assert_eq!(hb.len(), 2);
            for (a, b) in hb.iter().zip(&ex) {
                assert!(
                    (a - b).abs() < 1e-5,
                    "F = {forcing}, Δ = {delta}: HB {a} vs shooting {b}"
                );
            }
            // The closing note of issue 4: how far the paper's one-harmonic folds are.
            println!(
                "Fig 3 F = {forcing} Δ = {delta}: one-harmonic folds {:.6?}, exact (shooting) \
                 {:.6?}, differences {:.2e} {:.2e}",
                hb1,
                ex,
                hb1[0] - ex[0],
                hb1[1] - ex[1]
            );
            assert!((hb1[0] - ex[0]).abs() < 1e-3 && (hb1[1] - ex[1]).abs() < 1e-4);
        }
    }
}

#[test]
fn period_doublings_from_hb_floquet_match_shooting() {
    // Fig 4a, F = 0.2, Δ = 0.01: the lower branch doubles its period near Ω ≈ 0.847 and 0.886.
    let p = fig4a(0.2, 0.01);
    let run = |method| {
        let o = HbmOptions {
            harmonics: 15,
            steps_per_period: 512,
            orbit_samples: 64,
            ..opts(method, 0.8, 0.95)
        };
        frequency_response(&p, &o).unwrap()
    };
    let pd = |r: &Response| -> Vec<f64> {
        r.special
            .iter()
            .filter(|s| s.kind == SpecialKind::PeriodDoubling)
            .map(|s| s.omega)
            .collect()
    };
    let hb = run(Method::Multi);
    let sh = run(Method::Shooting);
    let (a, b) = (pd(&hb), pd(&sh));
    assert_eq!(a.len(), 2, "{a:?}");
    assert_eq!(b.len(), 2, "{b:?}");
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-5, "PD: HB {x} vs shooting {y}");
    }
    // Between them the orbit is unstable with a multiplier below −1.
    let mid = sh
        .points
        .iter()
        .find(|p| p.omega > b[0] + 1e-3 && p.omega < b[1] - 1e-3)
        .unwrap();
    assert_eq!(mid.stable, Some(false));
    assert!(
        mid.stability
            .as_ref()
            .unwrap()
            .values
            .iter()
            .any(|m| m.re < -1.0)
    );
    assert!(hb.max_relative_highest_harmonic() < 1e-6);
}

/// The special points of `kind` on `r`, by Ω.
fn special_of(r: &Response, kind: SpecialKind) -> Vec<f64> {
    let mut v: Vec<f64> = r
        .special
        .iter()
        .filter(|s| s.kind == kind)
        .map(|s| s.omega)
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

#[test]
fn fig4a_lower_branch_and_both_period_doublings_are_found() {
    // Issue 14: Fig 4(a), F = 0.2 (Δ = 0.01 as in Figs 6-7). First with the range cut to
    // [0.8, 0.95], so that the lower branch and its two period doublings (Ω ≈ 0.8468, 0.8857)
    // connect to the ends only through excursions out of the range (started only at
    // omega_min the lower branch would be reached through the upper one), and the resonant
    // upper branch is found as well; then on configs/paper/fig4a.toml's range [0.1, 2.5] with
    // the default options (adaptive harmonics, orbit search).
    let p = fig4a(0.2, 0.01);
    let o = HbmOptions {
        harmonics: 15,
        harmonics_tol: None,
        steps_per_period: 512,
        ..opts(Method::Multi, 0.8, 0.95)
    };
    let r = frequency_response(&p, &o).unwrap();
    let pd = special_of(&r, SpecialKind::PeriodDoubling);
    assert_eq!(pd.len(), 2, "{pd:?}");
    assert!(
        (pd[0] - 0.846783).abs() < 1e-5 && (pd[1] - 0.885716).abs() < 1e-5,
        "{pd:?}"
    );
    // Three coexisting orbits at Ω = 0.9: lower (a ≈ 0.3), middle and upper (a > 1).
    let at = |w: f64| -> Vec<f64> {
        let mut a: Vec<f64> = r
            .points
            .windows(2)
            .filter(|q| q[0].branch == q[1].branch)
            .filter(|q| (q[0].omega - w) * (q[1].omega - w) <= 0.0)
            .map(|q| q[0].amplitude)
            .collect();
        a.sort_by(f64::total_cmp);
        a
    };
    let a = at(0.9);
    assert_eq!(a.len(), 3, "{a:?}");
    assert!(a[0] < 0.4 && a[2] > 1.0, "{a:?}");
    assert!(r.branches.len() >= 2, "{:?}", r.branches);
    // The figure's whole range, default options: both PDs of the lower branch, once each
    // (other period doublings, of the low-Ω superharmonic resonances, may be found too).
    let r = frequency_response(&p, &opts(Method::Multi, 0.1, 2.5)).unwrap();
    let pd = special_of(&r, SpecialKind::PeriodDoubling);
    for w in [0.846783, 0.885716] {
        let n = pd.iter().filter(|&&q| (q - w).abs() < 1e-5).count();
        assert_eq!(n, 1, "PD at {w}: {pd:?}");
    }
    assert!(
        r.points
            .iter()
            .any(|q| (q.omega - 0.866).abs() < 0.01 && q.amplitude < 0.4)
    );
}

#[test]
fn special_points_are_listed_once() {
    // Fig 4(a), F = 0.2, Δ = 0: every fold once (not also as `saddle_node`), and the +1
    // crossings of the symmetric branch (pitchforks) once each, also where an asymmetric
    // branch found by time integration meets it.
    let p = fig4a(0.2, 0.0);
    let o = HbmOptions {
        harmonics: 15,
        harmonics_tol: None,
        steps_per_period: 512,
        ..opts(Method::Multi, 0.15, 0.4)
    };
    let r = frequency_response(&p, &o).unwrap();
    assert!(
        special_of(&r, SpecialKind::SaddleNode).is_empty(),
        "{:?}",
        r.special
    );
    for (i, a) in r.special.iter().enumerate() {
        for b in &r.special[i + 1..] {
            assert!(
                (a.omega - b.omega).abs() > 1e-5 || (a.amplitude - b.amplitude).abs() > 1e-3,
                "listed twice: {a:?} / {b:?}"
            );
        }
    }
    assert_eq!(r.folds().count(), 2, "{:?}", r.special);
    assert_eq!(
        special_of(&r, SpecialKind::BranchPoint).len(),
        4,
        "{:?}",
        r.special
    );
    // The asymmetric orbits (from time integration) meet the symmetric branch at its
    // pitchforks: a second branch, connected, not isolated.
    assert!(r.branches.len() >= 2, "{:?}", r.branches);
    assert!(r.branches.iter().all(|b| !b.isolated), "{:?}", r.branches);
    assert!(
        r.points
            .iter()
            .any(|q| q.branch == 1 && q.series.a0.abs() > 1e-3)
    );
}

#[test]
fn adaptive_harmonics_converge() {
    // Fig 4(a), F = 0.2, Δ = 0.01 on [0.2, 0.3] (superharmonic resonances): H is raised until
    // the highest harmonic is below 1e-6 of the amplitude, and the amplitude no longer changes
    // with more harmonics.
    let p = fig4a(0.2, 0.01);
    let o = HbmOptions {
        orbit_search: false,
        steps_per_period: 512,
        ..opts(Method::Multi, 0.24, 0.3)
    };
    assert_eq!(o.harmonics_tol, Some(1e-6));
    let r = frequency_response(&p, &o).unwrap();
    let b0 = &r.branches[0];
    assert!(b0.harmonics > 7, "{b0:?}");
    assert!(b0.highest_share <= 1e-6, "{b0:?}");
    let pinned = HbmOptions {
        harmonics: b0.harmonics + 10,
        harmonics_tol: None,
        ..o
    };
    let mh = MultiHarmonic::new(p, pinned.harmonics).unwrap();
    for q in r.points.iter().step_by(25) {
        let mut u = DVector::zeros(2 * pinned.harmonics + 1);
        u[0] = q.series.a0;
        for k in 0..q.series.order() {
            u[2 * k + 1] = q.series.cos[k];
            u[2 * k + 2] = q.series.sin[k];
        }
        let s = newton(&mh, &u, q.omega, 1e-12, 1e-10, 30).unwrap();
        let a = mh.series(&s.u).amplitude();
        assert!(
            (a - q.amplitude).abs() <= 1e-5 * q.amplitude,
            "{a} vs {}",
            q.amplitude
        );
    }
}

#[test]
fn located_pd_and_plus_one_points_agree_between_hb_and_shooting() {
    // Fig 4(a), F = 0.2: the period doublings of the lower branch (Δ = 0.01) and the +1
    // crossings (pitchforks) of the symmetric branch (Δ = 0), by adaptive multi-harmonic balance
    // and by shooting (refined in Ω by regula falsi on the multipliers), each with its accuracy.
    let run = |delta: f64, method, w0, w1| {
        let o = HbmOptions {
            steps_per_period: 2048,
            orbit_search: false,
            ..opts(method, w0, w1)
        };
        frequency_response(&fig4a(0.2, delta), &o).unwrap()
    };
    for (delta, kind, w0, w1, n) in [
        (0.01, SpecialKind::PeriodDoubling, 0.8, 0.95, 2),
        (0.0, SpecialKind::BranchPoint, 0.16, 0.18, 2),
    ] {
        let hb = run(delta, Method::Multi, w0, w1);
        let sh = run(delta, Method::Shooting, w0, w1);
        let (a, b) = (special_of(&hb, kind), special_of(&sh, kind));
        assert_eq!(a.len(), n, "{:?}", hb.special);
        assert_eq!(b.len(), n, "{:?}", sh.special);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() < 1e-6, "{kind}: HB {x} vs shooting {y}");
        }
        for s in hb
            .special
            .iter()
            .chain(&sh.special)
            .filter(|s| s.kind == kind)
        {
            assert!(s.converged && s.omega_error <= 1e-8, "{s:?}");
        }
    }
}

#[test]
fn a_failed_start_is_retried_nearby() {
    // Issue 14: Ω = 0.2 for α2 = 0.7, F = 0.5 (Fig 6's caption) has no solution from the
    // default guess; the start moves to a nearby Ω, the branch is traced both ways, and a note
    // says so.
    let p = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.7,
        delta: 0.01,
        forcing: 0.5,
    };
    let o = HbmOptions {
        orbit_search: false,
        harmonics: 9,
        harmonics_tol: None,
        steps_per_period: 256,
        ..opts(Method::Multi, 0.2, 0.6)
    };
    let r = frequency_response(&p, &o).unwrap();
    assert!(
        r.notes.iter().any(|n| n.contains("started at Omega")),
        "{:?}",
        r.notes
    );
    assert!(r.points.iter().any(|q| q.omega <= 0.2 + 1e-12));
}

#[test]
fn bad_input_is_an_error_or_a_marked_end() {
    let p = fig3(0.0358, 0.0);
    let neg = DuffingParams { gamma: -0.01, ..p };
    let e = frequency_response(&neg, &opts(Method::Single, 0.4, 1.4)).unwrap_err();
    assert!(matches!(e, HbmError::InvalidParameter(_)));
    assert!(e.to_string().contains("damping gamma = -0.01"), "{e}");
    let zero_h = HbmOptions {
        harmonics: 0,
        ..opts(Method::Multi, 0.4, 1.4)
    };
    let e = frequency_response(&p, &zero_h).unwrap_err();
    assert!(e.to_string().contains("H = 0"), "{e}");
    let e = frequency_response(&p, &opts(Method::Single, 1.4, 0.4)).unwrap_err();
    assert!(e.to_string().contains("omega_max"), "{e}");
    let e = frequency_response(&p, &opts(Method::Single, -1.0, 0.4)).unwrap_err();
    assert!(e.to_string().contains("omega_min"), "{e}");
    // A stall: one Newton iteration per step and a large minimum step.
    let stall = HbmOptions {
        continuation: ContinuationOptions {
            max_newton_iters: 1,
            ds_min: 1e-3,
            ds0: 1e-2,
            ..ContinuationOptions::default()
        },
        ..opts(Method::Single, 0.4, 1.4)
    };
    let r = frequency_response(&p, &stall).unwrap();
    assert!(
        matches!(r.end, EndReason::StepTooSmall { .. }),
        "{:?}",
        r.end
    );
    assert!(!r.end.is_complete());
    assert!(r.end.to_string().contains("STALLED"));
    // No starting solution: an unreachable tolerance.
    let hopeless = HbmOptions {
        continuation: ContinuationOptions {
            newton_tol: 1e-300,
            ..ContinuationOptions::default()
        },
        ..opts(Method::Multi, 0.4, 1.4)
    };
    match frequency_response(&p, &hopeless) {
        Err(e) => assert!(
            e.to_string().contains("no solution found at the start"),
            "{e}"
        ),
        Ok(r) => panic!(
            "expected no starting solution, got a branch ending {:?}",
            r.end
        ),
    }
}

#[test]
fn outputs_tables_and_figures() {
    let dir = tempfile::tempdir().unwrap();
    let rs: Vec<Response> = [0.0143, 0.0358]
        .iter()
        .map(|&f| frequency_response(&fig3(f, 0.0), &opts(Method::Single, 0.4, 1.4)).unwrap())
        .collect();
    output::write_tables(dir.path(), &rs).unwrap();
    let branch = std::fs::read_to_string(dir.path().join("branch.csv")).unwrap();
    let mut lines = branch.lines();
    assert_eq!(
        lines.next().unwrap(),
        "forcing,point,omega,amplitude,mean,a1,b1,stable,n_unstable,eig1_re,eig1_im,eig2_re,\
         eig2_im,highest_harmonic,time_residual,newton_iters,branch"
    );
    let n: usize = rs.iter().map(|r| r.points.len()).sum();
    assert_eq!(lines.clone().count(), n);
    assert!(lines.any(|l| l.contains(",false,1,")));
    let sp = std::fs::read_to_string(dir.path().join("special_points.csv")).unwrap();
    assert_eq!(sp.lines().filter(|l| l.contains(",fold,")).count(), 4);
    // A sweep summary to overlay (as written by `yawdyn sweep`).
    let summary = dir.path().join("summary.csv");
    let mut csv = String::from("param,direction,period,amplitude,mean,rhs_evals,status\n");
    for pt in rs[1].points.iter().step_by(10) {
        csv.push_str(&format!(
            "{},forward,1,{},0,1000,ok\n",
            pt.omega, pt.amplitude
        ));
    }
    csv.push_str("0.9,backward,,NaN,NaN,10,diverged\n");
    std::fs::write(&summary, csv).unwrap();
    let sweep = read_summary(&summary).unwrap();
    assert_eq!(sweep.last().unwrap().status, "diverged");
    assert!(sweep.last().unwrap().period.is_nan());
    let fr = dir.path().join("frequency_response.png");
    plot::frequency_response(&fr, &rs, Some(&sweep), "Fig 3(a)").unwrap();
    let st = dir.path().join("stability.png");
    plot::stability(&st, &rs, "Fig 3(b)").unwrap();
    for f in [&fr, &st] {
        let b = std::fs::read(f).unwrap();
        assert_eq!(&b[..8], b"\x89PNG\r\n\x1a\n");
        assert!(b.len() > 10_000);
    }
    let left: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
    // A summary without the amplitude column is a clear error.
    std::fs::write(&summary, "param,direction\n1,forward\n").unwrap();
    let e = read_summary(&summary).unwrap_err();
    assert!(e.to_string().contains("missing column `period`"), "{e}");
}

mod jacobians {
    use super::*;
    use nalgebra::DMatrix;
    use proptest::prelude::*;
    use yawdyn::continuation::finite_difference_jacobian;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        #[test]
        fn shooting_jacobian_matches_finite_differences(
            y0 in -1.0f64..1.0, v0 in -1.0f64..1.0, w in 0.3f64..2.0, delta in -0.05f64..0.05,
        ) {
            let sh = Shooting::rk4(fig4a(0.2, delta), 256).unwrap();
            let u = DVector::from_vec(vec![y0, v0]);
            let mut a = DMatrix::zeros(2, 3);
            let mut b = DMatrix::zeros(2, 3);
            sh.jacobian(&u, w, &mut a).unwrap();
            finite_difference_jacobian(&sh, &u, w, &mut b).unwrap();
            prop_assert!((&a - &b).amax() < 1e-6 * a.amax().max(1.0), "{}", (a - b).amax());
        }

        #[test]
        fn multi_harmonic_jacobian_matches_finite_differences(
            h in 1usize..10, coeffs in proptest::collection::vec(-0.6f64..0.6, 19),
            w in 0.1f64..2.5, delta in -0.05f64..0.05,
        ) {
            let mh = MultiHarmonic::new(fig4b(0.2, delta), h).unwrap();
            let n = 2 * h + 1;
            let u = DVector::from_iterator(n, coeffs.iter().take(n).copied());
            let mut a = DMatrix::zeros(n, n + 1);
            let mut b = DMatrix::zeros(n, n + 1);
            mh.jacobian(&u, w, &mut a).unwrap();
            finite_difference_jacobian(&mh, &u, w, &mut b).unwrap();
            prop_assert!((&a - &b).amax() < 1e-8 * a.amax().max(1.0), "{}", (a - b).amax());
        }
    }
}

mod cli {

    use std::path::{Path, PathBuf};

    use crate::common::repo;
    use crate::common::yawdyn;
    fn run(args: &[&std::ffi::OsStr]) -> (i32, String) {
        let out = yawdyn().args(args).output().unwrap();
        (
            out.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&out.stderr).into_owned(),
        )
    }

    #[test]
    fn shipped_paper_configs_run_and_write_everything() {
        for (name, folds) in [("fig3", 4), ("fig4a", 4), ("fig4b", 4)] {
            let dir = tempfile::tempdir().unwrap();
            let cfg = repo(&format!("configs/paper/{name}.toml"));
            let (code, err) = run(&[
                "hbm".as_ref(),
                cfg.as_os_str(),
                "--out".as_ref(),
                dir.path().as_os_str(),
            ]);
            assert_eq!(code, 0, "{name}: {err}");
            for f in [
                "branch.csv",
                "special_points.csv",
                "frequency_response.png",
                "stability.png",
                "run.toml",
            ] {
                assert!(dir.path().join(f).is_file(), "{name}: missing {f}");
            }
            let sp = std::fs::read_to_string(dir.path().join("special_points.csv")).unwrap();
            assert_eq!(
                sp.lines().filter(|l| l.contains(",fold,")).count(),
                folds,
                "{name}"
            );
            let rec: toml::Table =
                toml::from_str(&std::fs::read_to_string(dir.path().join("run.toml")).unwrap())
                    .unwrap();
            let branches = rec["branch"].as_array().unwrap();
            assert_eq!(branches.len(), 2);
            assert!(
                branches
                    .iter()
                    .all(|b| b["complete"].as_bool() == Some(true))
            );
            assert_eq!(rec["resolved"]["method"].as_str(), Some("single"));
            assert!(err.contains("folds at Omega"), "{err}");
        }
    }

    fn write_cfg(dir: &Path, body: &str) -> PathBuf {
        let p = dir.join("run.toml.in");
        std::fs::write(&p, body).unwrap();
        p
    }

    const BASE: &str = "[duffing]\ngamma = 0.0228\nalpha1 = 0.6457\nalpha2 = 0.0716\n\
                        delta = 0.0106\nF = 0.0358\n";

    #[test]
    fn multi_with_dop853_and_an_overlay() {
        let dir = tempfile::tempdir().unwrap();
        let summary = dir.path().join("summary.csv");
        std::fs::write(
            &summary,
            "param,direction,period,amplitude,mean,rhs_evals,status\n\
             0.85,forward,1,1.2,0.01,1000,ok\n0.9,forward,1,0.3,0.01,1000,ok\n",
        )
        .unwrap();
        let cfg = write_cfg(
            dir.path(),
            &format!(
                "{BASE}[integrator]\nmethod = \"dop853\"\n[hbm]\nmethod = \"multi\"\n\
                 harmonics = 5\nomega_min = 0.82\nomega_max = 0.95\noverlay = \"summary.csv\"\n"
            ),
        );
        let out = dir.path().join("out");
        let (code, err) = run(&[
            "hbm".as_ref(),
            cfg.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ]);
        assert_eq!(code, 0, "{err}");
        assert!(err.contains("balance: highest harmonic"), "{err}");
        let branch = std::fs::read_to_string(out.join("branch.csv")).unwrap();
        let head = branch.lines().next().unwrap();
        assert!(head.contains("a5,b5,stable,n_unstable,mu1_re"), "{head}");
        let rec = std::fs::read_to_string(out.join("run.toml")).unwrap();
        assert!(rec.contains("integrator = \"dop853\""), "{rec}");
        assert!(rec.contains("summary.csv"));
    }

    #[test]
    fn bad_hbm_input_exits_2_and_a_stall_exits_1_with_data() {
        let dir = tempfile::tempdir().unwrap();
        for (body, want) in [
            ("[hbm]\nharmonics = 0\n", "key `hbm.harmonics`"),
            ("[hbm]\nharmonic = 3\n", "unknown field `harmonic`"),
            (
                "[hbm]\nomega_min = 1.0\nomega_max = 0.5\n",
                "key `hbm.omega_max`",
            ),
            ("[hbm]\nmethod = \"double\"\n", "unknown variant `double`"),
            (
                "[hbm]\nforcing_levels = [0.01, -0.02]\n",
                "key `hbm.forcing_levels`",
            ),
        ] {
            let cfg = write_cfg(dir.path(), &format!("{BASE}{body}"));
            let out = dir.path().join("bad");
            let (code, err) = run(&[
                "hbm".as_ref(),
                cfg.as_os_str(),
                "--out".as_ref(),
                out.as_os_str(),
            ]);
            assert_eq!(code, 2, "{body}: {err}");
            assert!(err.contains(want), "{body}: {err}");
            assert!(!out.join("branch.csv").exists());
        }
        let zero_damping = BASE.replace("gamma = 0.0228", "gamma = 0.0");
        let cfg = write_cfg(dir.path(), &zero_damping);
        let (code, err) = run(&[
            "hbm".as_ref(),
            cfg.as_os_str(),
            "--out".as_ref(),
            dir.path().join("z").as_os_str(),
        ]);
        assert_eq!(code, 2, "{err}");
        assert!(
            err.contains("key `duffing.gamma`") && err.contains("must be > 0"),
            "{err}"
        );
        // A stalled branch: reported, marked in run.toml, data written, exit code 1.
        let cfg = write_cfg(
            dir.path(),
            &format!(
                "{BASE}[hbm]\nomega_min = 0.4\nomega_max = 1.4\nds_min = 1e-3\nds0 = 0.01\nmax_newton_iters = 1\n"
            ),
        );
        let out = dir.path().join("stall");
        let (code, err) = run(&[
            "hbm".as_ref(),
            cfg.as_os_str(),
            "--out".as_ref(),
            out.as_os_str(),
        ]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("STALLED"), "{err}");
        assert!(out.join("branch.csv").is_file());
        let rec = std::fs::read_to_string(out.join("run.toml")).unwrap();
        assert!(rec.contains("complete = false"), "{rec}");
    }
}
