//! Issue 5, "Checks that must be tests": the Abkowitz 3-DOF model against the Nomoto constants,
//! the symmetry and folds of its steady-turn curve, long time-domain runs against the steady
//! turns, and the trials.

use yawdyn::abkowitz::presets::{container_mss, container_paper, container_unstable};
use yawdyn::abkowitz::*;
use yawdyn::continuation::ContinuationOptions;
use yawdyn::integrate::{Rk4, Stepper};
use yawdyn::ship::{
    Autopilot, Chain, ChainOptions, ManeuveringCurve, Nomoto, PdLaw, Ship, T3Convention,
};

fn plant(ship: &Ship) -> Abkowitz {
    Abkowitz::new(ship, SurgeMode::Frozen).unwrap()
}

fn linearised(ship: &Ship) -> Ship {
    let mut s = ship.clone();
    s.coefficients = linear_part(&s.coefficients);
    s
}

fn newton() -> NewtonOptions {
    NewtonOptions::default()
}

/// Small-δ steady turns: r/δ = K of Eqs 27-33 to 0.5 % for the nonlinear ship at δ = 0.05°, with
/// the deviation shrinking as δ² (so K is the limit), and to rounding for the linearised ship;
/// both presets.
#[test]
fn small_rudder_steady_turn_rate_is_nomoto_k() {
    for ship in [container_paper(), container_mss()] {
        let k = Nomoto::from_ship(&ship, T3Convention::Corrected).unwrap().K;
        let st = SteadyTurns::new(plant(&ship));
        let rel = |deg: f64| {
            let d = deg.to_radians();
            let t = st.solve(d, &st.linear_guess(d), &newton()).unwrap();
            t.r / d / k - 1.0
        };
        let (e1, e2) = (rel(0.05), rel(0.025));
        assert!(e1.abs() < 0.005, "{}: r/delta / K - 1 = {e1}", ship.name);
        assert!((e1 / e2 - 4.0).abs() < 0.05, "{}: {e1} / {e2}", ship.name);
        let lin = SteadyTurns::new(plant(&linearised(&ship)));
        let d = 10f64.to_radians();
        let t = lin.solve(d, &lin.linear_guess(d), &newton()).unwrap();
        assert!((t.r / d / k - 1.0).abs() < 1e-12, "{}", ship.name);
    }
}

/// The step response of the linear 3-DOF model is Nomoto's
/// `r(t) = K δ0 [1 − (T1 − T3)/(T1 − T2) e^(−t/T1) − (T2 − T3)/(T2 − T1) e^(−t/T2)]` with the
/// corrected T3 (ERRATA 5); the printed sign of T3 does not reproduce it.
#[test]
fn linear_step_response_is_the_nomoto_transfer_function() {
    for ship in [container_paper(), container_mss()] {
        let lin = linearised(&ship);
        let n = Nomoto::from_ship(&lin, T3Convention::Corrected).unwrap();
        let d0 = 5f64.to_radians();
        let sys = InstantRudder::new(plant(&lin), FixedRudder { delta: d0 });
        let mut rk = Rk4::<6>::new(0.002).unwrap();
        let (tr, _) = simulate(&sys, &mut rk, &TrackPoint::straight(1.0, 0.0), 15.0, 0.25).unwrap();
        let nomoto = |t: f64, t3: f64| {
            n.K * d0
                * (1.0
                    - (n.T1 - t3) / (n.T1 - n.T2) * (-t / n.T1).exp()
                    - (n.T2 - t3) / (n.T2 - n.T1) * (-t / n.T2).exp())
        };
        let (mut err, mut err_paper, mut peak) = (0.0f64, 0.0f64, 0.0f64);
        for p in &tr {
            err = err.max((p.r - nomoto(p.t, n.T3)).abs());
            err_paper = err_paper.max((p.r - nomoto(p.t, -n.T3)).abs());
            peak = peak.max(p.r.abs());
        }
        assert!(
            err < 1e-9 * peak,
            "{}: max error {err} of {peak}",
            ship.name
        );
        assert!(err_paper > 0.01 * peak, "{}: {err_paper}", ship.name);
    }
}

/// The paper preset's steady-turn curve is odd-symmetric: r(−δ) = −r(δ), v(−δ) = −v(δ), so the
/// H(r) fit has b = d = 0 (ERRATA 7), and the fit over |δ| ≤ 35° gives a ≈ 0.44, c ≈ 3.96.
#[test]
fn paper_curve_is_odd_symmetric_and_its_fit() {
    let st = SteadyTurns::new(plant(&container_paper()));
    let dm = 35f64.to_radians();
    let sweep = st.sweep_delta(-dm, dm, 71, &newton()).unwrap();
    let pts: Vec<&SteadyTurn> = sweep.iter().map(|p| p.as_ref().unwrap()).collect();
    for i in 0..pts.len() {
        let (a, b) = (pts[i], pts[pts.len() - 1 - i]);
        assert!((a.delta + b.delta).abs() < 1e-15);
        assert!((a.r + b.r).abs() < 1e-13, "{} vs {}", a.r, b.r);
        assert!((a.v + b.v).abs() < 1e-13);
        assert!(a.stable);
    }
    let fit = fit_h(&pts.iter().map(|p| (p.r, p.delta)).collect::<Vec<_>>()).unwrap();
    assert!(fit.b.abs() < 1e-12 && fit.d.abs() < 1e-12, "{fit:?}");
    assert!(
        (fit.a - 0.44).abs() < 0.01 && (fit.c - 3.96).abs() < 0.02,
        "{fit:?}"
    );
    // The linear-limit check: the wide fit's slope is far from 1/K; a fit over |δ| <= 0.5 deg
    // approaches 1/K.
    let k = Nomoto::from_ship(&container_paper(), T3Convention::Corrected)
        .unwrap()
        .K;
    assert!(fit.linear_limit(k).relative_error > 0.3);
    let d = 0.5f64.to_radians();
    let small: Vec<(f64, f64)> = st
        .sweep_delta(-d, d, 21, &newton())
        .unwrap()
        .iter()
        .map(|p| {
            let p = p.as_ref().unwrap();
            (p.r, p.delta)
        })
        .collect();
    let local = fit_h(&small).unwrap();
    assert!(
        local.linear_limit(k).relative_error.abs() < 1e-3,
        "{local:?}"
    );
}

/// The destabilised ship (N_r = −0.0016) has an S-shaped curve: a hysteresis loop whose two
/// folds the continuation locates (agreeing with the r-parametrised trace), an unstable middle
/// branch, and natural δ sweeps up and down that jump at the folds.
#[test]
fn destabilised_ship_has_a_hysteresis_loop_with_located_folds() {
    let st = SteadyTurns::new(plant(&container_unstable()));
    let dm = 35f64.to_radians();
    let s = st
        .continuation(-dm, dm, &ContinuationOptions::default())
        .unwrap();
    assert!(s.complete, "{}", s.end);
    assert_eq!(s.folds.len(), 2);
    let (lo, hi) = s.hysteresis().unwrap();
    assert!(lo < 0.0 && hi > 0.0 && (lo + hi).abs() < 1e-10);
    let by_r = st.trace_by_yaw_rate(-0.6, 0.6, 41, &newton()).unwrap();
    assert_eq!(by_r.folds.len(), 2);
    for f in &by_r.folds {
        assert!(s.folds.iter().any(|g| (g.delta - f.delta).abs() < 1e-9));
    }
    // Between the folds there are three steady turns; the middle one is unstable.
    let inside: Vec<&SteadyTurn> = s
        .points
        .iter()
        .filter(|p| p.delta.abs() < 0.5 * hi && p.r.abs() < 0.2)
        .collect();
    assert!(inside.iter().any(|p| !p.stable));
    // Natural sweeps jump: going up, at δ = 0 the ship is still on the lower branch; going down,
    // on the upper one.
    let up = st
        .sweep_delta(-2f64.to_radians(), 2f64.to_radians(), 41, &newton())
        .unwrap();
    let down = st
        .sweep_delta(2f64.to_radians(), -2f64.to_radians(), 41, &newton())
        .unwrap();
    let at_zero = |v: &Vec<Result<SteadyTurn, SteadyError>>| v[20].as_ref().unwrap().r;
    assert!(at_zero(&up) < -0.05 && at_zero(&down) > 0.05);
    assert!(up.last().unwrap().as_ref().unwrap().r > 0.05);
}

/// Long time-domain runs settle on the Newton steady turns (both branches inside the hysteresis
/// loop of the destabilised ship; the paper ship at 10° and 25°).
#[test]
fn long_runs_settle_on_the_steady_turns() {
    let check = |ship: &Ship, d: f64, r_start: f64| {
        let p = plant(ship);
        let st = SteadyTurns::new(p);
        let mut rk = Rk4::<6>::new(0.02).unwrap();
        let sys = InstantRudder::new(p, FixedRudder { delta: d });
        let mut start = TrackPoint::straight(1.0, 0.0);
        start.r = r_start;
        let (tr, _) = simulate(&sys, &mut rk, &start, 150.0, 5.0).unwrap();
        let end = tr.last().unwrap();
        let t = st
            .solve(d, &nalgebra::Vector3::new(0.0, end.v, end.r), &newton())
            .unwrap();
        assert!(t.stable);
        assert!(
            (end.r - t.r).abs() < 1e-8,
            "{}: {} vs {}",
            ship.name,
            end.r,
            t.r
        );
        assert!((end.v - t.v).abs() < 1e-8);
        t.r
    };
    let unstable = container_unstable();
    let d = 0.1f64.to_radians();
    let up = check(&unstable, d, 0.3);
    let down = check(&unstable, d, -0.3);
    assert!(up > 0.05 && down < -0.05, "{up} {down}");
    check(&container_paper(), 10f64.to_radians(), 0.0);
    check(&container_paper(), 25f64.to_radians(), 0.0);
}

/// The turning circle of the paper ship: the steady diameter from the track's circle fit equals
/// 2 U/r of the Newton steady turn, and the trial's steady yaw rate equals the Newton r.
#[test]
fn turning_circle_agrees_with_the_steady_turn() {
    let p = plant(&container_paper());
    let mut sys = InstantRudder::new(p, FixedRudder::default());
    let mut rk = Rk4::<6>::new(0.01).unwrap();
    let opts = TurningOptions::default();
    let (track, m, _) = turning_circle(&mut sys, &mut rk, &opts).unwrap();
    let st = SteadyTurns::new(p);
    let t = st
        .solve(opts.delta, &st.linear_guess(opts.delta), &newton())
        .unwrap();
    let speed = (1.0 + t.du).hypot(t.v);
    assert!((m.steady_yaw_rate.unwrap() - t.r).abs() < 1e-9);
    assert!((m.steady_speed.unwrap() - speed).abs() < 1e-9);
    assert!((m.steady_diameter.unwrap() - 2.0 * speed / t.r).abs() < 1e-6);
    // The measures are ordered as a turning circle's are.
    let (adv, tr, td) = (
        m.advance.unwrap(),
        m.transfer.unwrap(),
        m.tactical_diameter.unwrap(),
    );
    assert!(tr < td && adv > tr && td > 0.9 * m.steady_diameter.unwrap());
    assert!((m.max_heading_change - opts.heading_change).abs() < 1e-6);
    assert!(track.len() > 100);
}

/// The trials are generic over the integrator: Dormand–Prince 5(4) with dense output gives the
/// same turning-circle and zig-zag measures as fixed-step RK4.
#[test]
fn trials_agree_between_rk4_and_dopri5() {
    use yawdyn::integrate::{AdaptiveOptions, Dopri5};
    let p = plant(&container_paper());
    let mut sys = InstantRudder::new(p, FixedRudder::default());
    let mut rk = Rk4::<6>::new(0.005).unwrap();
    let opts = AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-10,
        ..AdaptiveOptions::default()
    };
    let mut dp = Dopri5::<6>::new(opts).unwrap();
    let t_opts = TurningOptions::default();
    let (_, a, _) = turning_circle(&mut sys, &mut rk, &t_opts).unwrap();
    let (_, b, sb) = turning_circle(&mut sys, &mut dp, &t_opts).unwrap();
    for (x, y) in [
        (a.advance, b.advance),
        (a.transfer, b.transfer),
        (a.tactical_diameter, b.tactical_diameter),
        (a.steady_diameter, b.steady_diameter),
    ] {
        assert!((x.unwrap() - y.unwrap()).abs() < 1e-6, "{x:?} vs {y:?}");
    }
    assert!(sb.accepted < 2000, "{sb}");
    let z = ZigZagOptions::default();
    let (_, za, _) = zigzag(&mut sys, &mut rk, &z).unwrap();
    let (_, zb, _) = zigzag(&mut sys, &mut dp, &z).unwrap();
    let (ZigZagOutcome::Completed(za), ZigZagOutcome::Completed(zb)) = (za, zb) else {
        panic!("zig-zag did not complete");
    };
    for (x, y) in za.overshoots.iter().zip(&zb.overshoots) {
        assert!((x - y).abs() < 1e-7, "{x} vs {y}");
    }
    for (x, y) in za.reversal_times.iter().zip(&zb.reversal_times) {
        assert!((x - y).abs() < 1e-7, "{x} vs {y}");
    }
}

/// Zig-zag 10/10 and 20/20 with a rate-limited steering machine: reversals alternate, the
/// overshoot angles are positive, and the first reversal happens when the heading is at the
/// checking angle. A zig-zag that cannot reach its checking heading in time is an outcome.
#[test]
fn zigzag_trials_and_the_unreached_check() {
    let p = plant(&container_mss());
    let u = Units::of(&p);
    let rudder = Rudder::from_dimensional(Some(35.0), Some(2.3), 1.0, u.time_s()).unwrap();
    let mut sys = ServoRudder::new(p, FixedRudder::default(), rudder);
    let mut rk = Rk4::<7>::new(0.01).unwrap();
    for a in [10.0f64, 20.0] {
        let o = ZigZagOptions {
            delta: a.to_radians(),
            check: a.to_radians(),
            ..ZigZagOptions::default()
        };
        let (track, out, _) = zigzag(&mut sys, &mut rk, &o).unwrap();
        let ZigZagOutcome::Completed(z) = out else {
            panic!("{a}/{a} did not complete: {out:?}");
        };
        assert_eq!(z.reversal_times.len(), 4, "{z:?}");
        assert!(z.overshoots.len() >= 4 && z.overshoots.iter().all(|&o| o > 0.0));
        assert!(z.period.unwrap() > 0.0);
        // Rudder signs alternate between the reversals, and the heading at each is ±check.
        for (k, &t) in z.reversal_times.iter().enumerate() {
            let i = track.iter().position(|q| q.t >= t).unwrap();
            let psi = track[i].psi;
            let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
            assert!(
                (psi - sign * o.check).abs() < 1e-6,
                "reversal {k}: psi {psi}"
            );
        }
    }
    let o = ZigZagOptions {
        max_time: 1.0,
        ..ZigZagOptions::default()
    };
    let (_, out, _) = zigzag(&mut sys, &mut rk, &o).unwrap();
    assert!(
        matches!(out, ZigZagOutcome::NeverReachedCheck { .. }),
        "{out:?}"
    );
}

/// Reduced model vs full model under the same autopilot and wave: with the fitted H(r) and the
/// corrected T3 the yaw rates agree within a few percent at small and moderate amplitude; with
/// the paper's printed T3 (ERRATA 5) the reduced model is nearly undamped and is far off.
#[test]
fn reduced_model_against_the_full_model() {
    let ship = container_paper();
    let p = plant(&ship);
    let st = SteadyTurns::new(p);
    let dm = 35f64.to_radians();
    let pts: Vec<(f64, f64)> = st
        .sweep_delta(-dm, dm, 36, &newton())
        .unwrap()
        .iter()
        .map(|q| {
            let q = q.as_ref().unwrap();
            (q.r, q.delta)
        })
        .collect();
    let h = fit_h(&pts).unwrap().curve();
    let ap = Autopilot {
        kp: 1.9,
        kd: 0.1986,
        law: PdLaw::Paper,
    };
    let ch = Chain::new(
        &ship,
        &ap,
        &h,
        &ChainOptions {
            t3: T3Convention::Corrected,
        },
    )
    .unwrap();
    let mut o = CompareOptions {
        autopilot: ap,
        curve: h,
        t3: T3Convention::Corrected,
        omega: 0.85 * ch.duffing.omega,
        amplitudes: vec![0.1, 2.0],
        duration: 40.0,
        transient: 20.0,
        dt: 0.05,
        lyapunov: None,
    };
    let mut f6 = Rk4::<6>::new(0.01).unwrap();
    let mut f2 = Rk4::<2>::new(0.01).unwrap();
    let c = compare(&ship, &p, &o, &mut f6, &mut f2).unwrap();
    for r in &c.rows {
        assert!(r.rms_diff < 0.05 * r.rms_full, "{r:?}");
    }
    assert!(f6.stats().accepted > 0);
    o.t3 = T3Convention::Paper;
    let c = compare(&ship, &p, &o, &mut f6, &mut f2).unwrap();
    for r in &c.rows {
        assert!(r.rms_reduced > 3.0 * r.rms_full, "{r:?}");
    }
    // The paper's own H(r) has b, d != 0: a mean yaw rate the symmetric ship does not have.
    o.t3 = T3Convention::Corrected;
    o.curve = ManeuveringCurve::PAPER;
    let c = compare(&ship, &p, &o, &mut f6, &mut f2).unwrap();
    assert!(
        c.rows[0].rms_diff > 0.1 * c.rows[0].rms_full,
        "{:?}",
        c.rows[0]
    );
}

/// Bad input is an error, never a panic: missing mass, rudder beyond 90°, no steady turn.
#[test]
fn bad_input_is_an_error() {
    let mut s = container_paper();
    s.Iz = 0.0;
    let e = Abkowitz::new(&s, SurgeMode::Frozen).unwrap_err();
    assert!(e.to_string().contains("Iz"), "{e}");
    assert!(matches!(
        Rudder::from_dimensional(Some(120.0), None, 1.0, 10.0),
        Err(RudderError::AngleLimit { .. })
    ));
    let st = SteadyTurns::new(plant(&container_paper()));
    assert!(matches!(
        st.continuation(-2.0, 0.5, &ContinuationOptions::default()),
        Err(SteadyError::RudderRange { .. })
    ));
    let dynamic = SteadyTurns::new(Abkowitz::new(&container_paper(), SurgeMode::Dynamic).unwrap());
    let e = dynamic
        .continuation(0.1, 0.6, &ContinuationOptions::default())
        .unwrap_err();
    assert!(matches!(e, SteadyError::NoneInRange { .. }), "{e}");
}

// ---- The command line: `yawdyn turn`, `yawdyn trial`, `yawdyn compare`. ----

mod cli {

    use std::path::Path;

    use crate::common::repo;
    use crate::common::yawdyn;
    fn csv_rows(p: &Path) -> (Vec<String>, Vec<Vec<String>>) {
        let text = std::fs::read_to_string(p).unwrap();
        let mut rdr = csv::Reader::from_reader(text.as_bytes());
        let header = rdr.headers().unwrap().iter().map(String::from).collect();
        let rows = rdr
            .records()
            .map(|r| r.unwrap().iter().map(String::from).collect())
            .collect();
        (header, rows)
    }

    fn toml_of(p: &Path) -> toml::Table {
        std::fs::read_to_string(p).unwrap().parse().unwrap()
    }

    #[test]
    fn turn_writes_the_spiral_curve_and_the_fit() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("t");
        yawdyn()
            .args([
                "turn",
                repo("configs/abkowitz/turn-paper.toml").to_str().unwrap(),
                "-q",
                "--out",
            ])
            .arg(&out)
            .assert()
            .success();
        let (h, rows) = csv_rows(&out.join("spiral.csv"));
        assert_eq!(&h[..5], ["delta_deg", "r", "v", "u", "stable"]);
        assert!(rows.len() > 50);
        let f = |row: &Vec<String>, i: usize| row[i].parse::<f64>().unwrap();
        // Odd symmetry end to end, and every point stable.
        let (a, b) = (&rows[0], &rows[rows.len() - 1]);
        assert!((f(a, 0) + f(b, 0)).abs() < 1e-9 && (f(a, 1) + f(b, 1)).abs() < 1e-9);
        assert!(rows.iter().all(|r| r[4] == "true"));
        assert!(std::fs::metadata(out.join("spiral.png")).unwrap().len() > 1000);
        let rec = toml_of(&out.join("run.toml"));
        let fit = rec["fit"].as_table().unwrap();
        let a = fit["a"].as_float().unwrap();
        let c = fit["c"].as_float().unwrap();
        assert!(
            (a - 0.4435).abs() < 1e-3 && (c - 3.964).abs() < 1e-2,
            "{fit:?}"
        );
        assert!((fit["inverse_k"].as_float().unwrap() - 1.0 / 3.5728).abs() < 1e-4);
    }

    #[test]
    fn turn_of_the_unstable_ship_lists_its_folds() {
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join("u");
        yawdyn()
            .args([
                "turn",
                repo("configs/abkowitz/turn-unstable.toml")
                    .to_str()
                    .unwrap(),
                "-q",
                "--out",
            ])
            .arg(&out)
            .assert()
            .success();
        let (_, folds) = csv_rows(&out.join("folds.csv"));
        assert_eq!(folds.len(), 2);
        let d: Vec<f64> = folds.iter().map(|r| r[0].parse().unwrap()).collect();
        assert!((d[0] + d[1]).abs() < 1e-9 && d[0].abs() > 0.1, "{d:?}");
        let (_, rows) = csv_rows(&out.join("spiral.csv"));
        assert!(rows.iter().any(|r| r[4] == "false"));
    }

    #[test]
    fn trial_runs_both_presets() {
        for (cfg, name) in [
            ("configs/abkowitz/trial-mss.toml", "mss"),
            ("configs/ships/container-paper.toml", "paper"),
        ] {
            let tmp = tempfile::tempdir().unwrap();
            let out = tmp.path().join(name);
            yawdyn()
                .args(["trial", repo(cfg).to_str().unwrap(), "-q", "--out"])
                .arg(&out)
                .assert()
                .success();
            for f in [
                "turning.csv",
                "track.png",
                "turning_history.png",
                "zigzag_10_10.csv",
                "zigzag_10_10.png",
                "zigzag_20_20_track.png",
                "run.toml",
            ] {
                assert!(out.join(f).exists(), "{name}: {f}");
            }
            let rec = toml_of(&out.join("run.toml"));
            let tc = rec["turning_circle"].as_table().unwrap();
            let td = tc["tactical_diameter_m"].as_float().unwrap();
            let sd = tc["steady_diameter_m"].as_float().unwrap();
            assert!(td > 0.0 && (td / sd - 1.0).abs() < 0.1, "{name}: {tc:?}");
            let zz = rec["zigzag"].as_array().unwrap();
            assert_eq!(zz.len(), 2);
            for z in zz {
                assert_eq!(z["outcome"].as_str(), Some("completed"), "{name}: {z:?}");
            }
        }
    }

    #[test]
    fn trial_that_cannot_reach_its_check_reports_it() {
        let tmp = tempfile::tempdir().unwrap();
        let cfg = tmp.path().join("short.toml");
        std::fs::write(
            &cfg,
            format!(
                "[ship]\nfile = \"{}\"\n[trial]\nmax_time_s = 5.0\ndt_s = 0.5\nzigzag = [[10.0, 10.0]]\n",
                repo("configs/ships/container-paper.toml").display()
            ),
        )
        .unwrap();
        let out = tmp.path().join("o");
        yawdyn()
            .arg("trial")
            .arg(&cfg)
            .arg("-q")
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        let rec = toml_of(&out.join("run.toml"));
        let z = &rec["zigzag"].as_array().unwrap()[0];
        assert_eq!(
            z["outcome"].as_str(),
            Some("never-reached-checking-heading")
        );
        assert!(rec["turning_circle"].get("advance_m").is_none());
        let (_, rows) = csv_rows(&out.join("zigzag_10_10.csv"));
        assert!(rows.iter().flatten().all(|v| !v.contains("NaN")));
    }

    #[test]
    fn compare_runs_both_t3_conventions() {
        let tmp = tempfile::tempdir().unwrap();
        let cfg = tmp.path().join("cmp.toml");
        let text = std::fs::read_to_string(repo("configs/abkowitz/compare-paper.toml"))
            .unwrap()
            .replace(
                "../ships/",
                &format!("{}/", repo("configs/ships").display()),
            )
            .replace("periods = 60", "periods = 16\namplitudes = [0.1, 2.0]")
            .replace("transient_periods = 30", "transient_periods = 8");
        std::fs::write(&cfg, text).unwrap();
        let out = tmp.path().join("o");
        yawdyn()
            .arg("compare")
            .arg(&cfg)
            .arg("-q")
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        let (h, rows) = csv_rows(&out.join("compare.csv"));
        assert_eq!(h[0], "t3");
        // 0.1, 0.5 (the config's slight sea) and 2.0, for both conventions.
        assert_eq!(rows.len(), 6, "{rows:?}");
        let rel = h.iter().position(|c| c == "relative_rms_diff").unwrap();
        for r in &rows {
            let v: f64 = r[rel].parse().unwrap();
            if r[0] == "corrected" {
                assert!(v < 0.05, "{r:?}");
            } else {
                assert!(v > 1.0, "{r:?}");
            }
        }
        assert!(
            out.join("compare_corrected.png").exists() && out.join("compare_paper.png").exists()
        );
    }

    #[test]
    fn maneuvering_source_fit_feeds_the_chain() {
        let tmp = tempfile::tempdir().unwrap();
        let cfg = tmp.path().join("fit.toml");
        std::fs::write(
            &cfg,
            format!(
                "[ship]\nfile = \"{}\"\n[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\nsource = \"fit\"\n\
                 [wave]\nf = 0.5\n[forcing]\nomega = 0.85\n",
                repo("configs/ships/container-paper.toml").display()
            ),
        )
        .unwrap();
        let out = yawdyn()
            .arg("params")
            .arg(&cfg)
            .arg("--json")
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        let a = v["maneuvering"]["a"].as_f64().unwrap();
        let b = v["maneuvering"]["b"].as_f64().unwrap();
        assert!(
            (a - 0.4435).abs() < 1e-3 && b.abs() < 1e-12,
            "{}",
            v["maneuvering"]
        );
        // The fitted curve is symmetric, so Eq 17's offset Delta vanishes.
        assert!(v["duffing"]["delta"].as_f64().unwrap().abs() < 1e-12);
    }

    /// Bad input: exit code 2, one clear message, nothing written.
    #[test]
    fn bad_input_exits_with_code_2() {
        let ship = repo("configs/ships/container-paper.toml");
        let with_ship = |extra: &str| format!("[ship]\nfile = \"{}\"\n{extra}", ship.display());
        let cases: Vec<(&str, &str, String, &str)> = vec![
            ("turn", "missing mass", "[ship]\nIz = 0.000456\nlength_m = 175.0\nspeed_mps = 15.0\n".into(), "missing `m`"),
            ("trial", "zero inertia", "[ship]\nm = 0.00792\nIz = 0.0\nlength_m = 175.0\nspeed_mps = 15.0\n".into(), "ship.Iz"),
            ("turn", "rudder beyond 90", with_ship("[turn]\nrudder_max_deg = 120.0\n"), "within [-90, 90] deg"),
            ("trial", "rudder limit beyond 90", with_ship("[trial]\nmax_rudder_deg = 95.0\n"), "trial.max_rudder_deg"),
            ("turn", "no steady turn", with_ship("[turn]\nsurge = \"dynamic\"\n"), "no steady turn"),
            ("turn", "misspelled key", with_ship("[turn]\nrudder_max = 30.0\n"), "unknown field `rudder_max`"),
            ("compare", "duffing config", "[duffing]\ngamma = 0.1\nalpha1 = 1.0\nalpha2 = 0.5\nF = 0.1\n[forcing]\nomega = 1.0\n".into(), "ship-derived"),
            ("compare", "fit with coefficients", with_ship("[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\nsource = \"fit\"\na = 1.0\n[wave]\nf = 0.5\n[forcing]\nomega = 0.85\n"), "maneuvering.a"),
        ];
        for (cmd, what, text, needle) in cases {
            let tmp = tempfile::tempdir().unwrap();
            let p = tmp.path().join("bad.toml");
            std::fs::write(&p, text).unwrap();
            let out_dir = tmp.path().join("out");
            let out = yawdyn()
                .arg(cmd)
                .arg(&p)
                .arg("--out")
                .arg(&out_dir)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&out.stderr);
            assert_eq!(out.status.code(), Some(2), "{what}: {err}");
            assert!(
                err.contains(needle),
                "{what}: expected {needle:?} in {err:?}"
            );
            assert!(!err.contains("panicked"), "{what}: {err}");
            assert!(!out_dir.exists(), "{what}: output directory was created");
        }
    }
}
