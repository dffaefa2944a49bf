//! Lyapunov exponents in sweeps and simulations: the diagnostics that cannot be faked, the
//! regime column, thread independence, and the CLI (outputs, bad input).

use std::path::Path;
use yawdyn::integrate::{Rk4, State};
use yawdyn::lyapunov::{LyapunovOptions, Regime};
use yawdyn::models::{Duffing, DuffingParams, Forced};
use yawdyn::sweep::{
    Grid, Mode, ReferenceRk4, SweepOptions, SweepParameter, SweepResult, WithLyapunov, run,
};

fn fig6b() -> DuffingParams {
    DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    }
}

fn sweep(grid: &Grid, steps: usize, mode: Mode, transient: u32, record: u32) -> SweepResult {
    sweep_with(
        grid,
        steps,
        mode,
        transient,
        record,
        LyapunovOptions::default(),
    )
}

fn sweep_with(
    grid: &Grid,
    steps: usize,
    mode: Mode,
    transient: u32,
    record: u32,
    lyapunov: LyapunovOptions,
) -> SweepResult {
    let make = SweepParameter::Omega.duffing_factory(fig6b(), 1.0).unwrap();
    let mut opts = SweepOptions {
        mode,
        ..SweepOptions::default()
    };
    opts.point.transient_periods = transient;
    opts.point.record_periods = record;
    let solver = WithLyapunov::new(
        ReferenceRk4::new(steps).unwrap(),
        move |m: &Duffing| Rk4::<6>::new(m.forcing_period() / steps as f64),
        lyapunov,
    );
    run(grid, &make, &solver, &opts, &|_| {})
}

/// The responses of three points that must have one (the kernel tests: plain, with the tangent
/// frame, reference).
fn responses(
    p: [&yawdyn::sweep::SweepPoint; 3],
) -> (
    &yawdyn::sweep::Response,
    &yawdyn::sweep::Response,
    &yawdyn::sweep::Response,
) {
    let r = p.map(|q| q.result.outcome.as_ref().unwrap());
    (r[0], r[1], r[2])
}

/// The frames the kernel tests run: from `t = 0` (the default) and from 20 periods before the
/// recorded window (`align_periods`, which the RK4 kernel implements by skipping the tangent
/// work before it and the reference paths by resetting the frame).
fn frame_starts() -> [LyapunovOptions; 2] {
    [
        LyapunovOptions::default(),
        LyapunovOptions {
            align_periods: Some(20),
            ..LyapunovOptions::default()
        },
    ]
}

/// `tr J = −γ`: on every point of a sweep over Fig 6(b)'s whole Ω range the two exponents
/// (from independent QR diagonals) sum to −γ within 1e-8 when the tangent frame is integrated
/// finely enough (RK4's error in the volume is O(h⁴): 1000 steps per period here).
#[test]
fn every_point_of_a_sweep_has_lambda1_plus_lambda2_equal_to_minus_gamma() {
    let grid = Grid::range(0.2, 2.0, 10).unwrap();
    let r = sweep(&grid, 1000, Mode::Independent, 40, 20);
    assert_eq!(r.points.len(), 10);
    for p in &r.points {
        let resp = p.result.outcome.as_ref().expect("every point runs");
        let e = resp.lyapunov.expect("exponents");
        assert!(
            e.sum_error.abs() <= 1e-8,
            "Omega {}: lambda1 + lambda2 + gamma = {:e}",
            p.param,
            e.sum_error
        );
    }
}

#[test]
fn exponents_do_not_depend_on_the_thread_count_and_follow_modes_have_them() {
    let grid = Grid::range(0.5, 1.9, 8).unwrap();
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    for mode in [Mode::Independent, Mode::Both] {
        let one = pool(1).install(|| sweep(&grid, 100, mode, 30, 20));
        let two = pool(2).install(|| sweep(&grid, 100, mode, 30, 20));
        assert_eq!(one, two, "{mode}");
        for p in &one.points {
            let resp = p.result.outcome.as_ref().unwrap();
            assert!(resp.lyapunov.is_some(), "{mode} {}", p.param);
        }
    }
}

#[test]
fn a_chaotic_point_is_chaotic_and_a_periodic_one_periodic() {
    // Ω = 0.3255 of Fig 6(b) (the paper's chaotic point) and Ω = 1.8 (period 1).
    let grid = Grid::list(vec![0.3255, 1.8]).unwrap();
    let r = sweep(&grid, 200, Mode::Independent, 300, 300);
    let regimes: Vec<Regime> = r
        .points
        .iter()
        .map(|p| p.result.outcome.as_ref().unwrap().regime())
        .collect();
    assert_eq!(regimes, [Regime::Chaotic, Regime::Periodic]);
}

#[test]
fn regimes_follow_the_documented_thresholds() {
    use yawdyn::lyapunov::{Exponents, LAMBDA_FLOOR, ZERO_SIGMAS};
    let e = |l: f64, se: f64| Exponents {
        lambda: [l, -0.05 - l],
        stderr: [se, se],
        sum_error: 0.0,
    };
    let band = |se: f64| ZERO_SIGMAS * se + LAMBDA_FLOOR;
    assert_eq!(
        Regime::classify(Some(1), Some(&e(-0.02, 1e-3))),
        Regime::Periodic
    );
    assert_eq!(
        Regime::classify(Some(3), Some(&e(0.05, 1e-3))),
        Regime::Undecided
    );
    let se = 1e-3;
    assert_eq!(
        Regime::classify(None, Some(&e(band(se) * 1.01, se))),
        Regime::Chaotic
    );
    assert_eq!(
        Regime::classify(None, Some(&e(band(se) * 0.99, se))),
        Regime::QuasiPeriodic
    );
    assert_eq!(
        Regime::classify(None, Some(&e(-band(se) * 0.99, se))),
        Regime::QuasiPeriodic
    );
    assert_eq!(
        Regime::classify(None, Some(&e(-0.01, se))),
        Regime::Undecided
    );
    // A focus still converging: λ1 ≈ λ2 ≈ −γ/2 with a large scatter is not a torus.
    assert_eq!(
        Regime::classify(None, Some(&e(-0.02, 1e-2))),
        Regime::Undecided
    );
    assert_eq!(Regime::classify(None, None), Regime::Undecided);
    assert_eq!(Regime::classify(Some(2), None), Regime::Periodic);
}

use crate::common::repo;
use crate::common::yawdyn;
const SMALL_SWEEP: &str = r#"
[duffing]
gamma = 0.05
alpha1 = 0.1
alpha2 = 0.5
delta = 0.01
F = 0.5

[integrator]
method = "rk4"
steps_per_period = 100

[sweep]
parameter = "omega"
range = [0.3, 1.9]
points = 6
transient_periods = 40
record_periods = 40
p_max = 8

[lyapunov]
enabled = true
"#;

#[test]
fn the_sweep_writes_the_exponent_columns_and_the_two_panel_figure() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("s.toml");
    std::fs::write(&cfg, SMALL_SWEEP).unwrap();
    let out = dir.path().join("out");
    yawdyn()
        .args(["sweep", cfg.to_str().unwrap(), "--quiet", "--out"])
        .arg(&out)
        .assert()
        .success();
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let mut rd = csv::Reader::from_reader(summary.as_bytes());
    let h = rd.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|c| c == n).unwrap();
    let (l1, l2, s) = (col("lambda1"), col("lambda2"), col("lambda_sum_plus_gamma"));
    let mut rows = 0;
    for r in rd.records() {
        let r = r.unwrap();
        let v = |i: usize| r[i].parse::<f64>().unwrap();
        assert!(v(l1).is_finite() && v(l2).is_finite());
        // RK4 with 100 steps per period: the volume error is small but not 1e-8.
        assert!(v(s).abs() < 1e-4, "{}", &r[s]);
        assert!(!r[col("regime")].is_empty());
        rows += 1;
    }
    assert_eq!(rows, 6);
    let rec = std::fs::read_to_string(out.join("run.toml")).unwrap();
    assert!(rec.contains("[resolved.lyapunov]"), "{rec}");
    assert!(rec.contains("[totals.regimes]"), "{rec}");
    let png = image_size(&out.join("bifurcation.png"));
    assert_eq!(png, (1600, 1400), "two panels of 1600 x 700");
}

fn image_size(p: &Path) -> (u32, u32) {
    let b = std::fs::read(p).unwrap();
    assert_eq!(&b[1..4], b"PNG");
    let be = |i: usize| u32::from_be_bytes([b[i], b[i + 1], b[i + 2], b[i + 3]]);
    (be(16), be(20))
}

#[test]
fn simulate_writes_lyapunov_csv_by_default_and_not_when_disabled() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    let cfg = repo("configs/paper/fig8-1.8.toml");
    let a = yawdyn()
        .args(["simulate", cfg.to_str().unwrap(), "--out"])
        .arg(&out)
        .assert()
        .success();
    let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
    assert!(err.contains("lambda1 = "), "{err}");
    let csv = std::fs::read_to_string(out.join("lyapunov.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("t,lambda1,lambda2"));
    let rec: toml::Table = std::fs::read_to_string(out.join("run.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let l = rec["lyapunov"].as_table().unwrap();
    let sum = l["lambda_sum_plus_gamma"].as_float().unwrap();
    assert!(sum.abs() < 1e-9, "{sum}");
    yawdyn()
        .args(["simulate", cfg.to_str().unwrap(), "--quiet", "--out"])
        .arg(&out)
        .args(["--set", "lyapunov.enabled=false"])
        .assert()
        .success();
    assert!(
        !out.join("lyapunov.csv").exists(),
        "a stale lyapunov.csv is removed"
    );
}

#[test]
fn simulate_of_a_ship_reports_exponents_per_second() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    yawdyn()
        .args([
            "simulate",
            repo("configs/paper/table2.toml").to_str().unwrap(),
            "--quiet",
            "--set",
            "time.transient_periods=20",
            "--set",
            "time.record_periods=20",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    let csv = std::fs::read_to_string(out.join("lyapunov.csv")).unwrap();
    assert_eq!(
        csv.lines().next(),
        Some("t,lambda1,lambda2,lambda1_per_s,lambda2_per_s")
    );
}

#[test]
fn bad_lyapunov_options_are_refused_with_the_key_and_the_range() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("s.toml");
    std::fs::write(&cfg, SMALL_SWEEP).unwrap();
    for (set, want) in [
        ("lyapunov.qr_per_period=0", "lyapunov.qr_per_period"),
        ("lyapunov.qr_per_period=-3", "1..=10000"),
        ("lyapunov.blocks=1", "2..=1000"),
        ("lyapunov.blocks=50", "too short to estimate"),
        ("lyapunov.blocks=500", "lyapunov.blocks"),
        ("lyapunov.align_periods=41", "0..=40"),
        ("lyapunov.align_periods=-1", "lyapunov.align_periods"),
    ] {
        let out = dir.path().join("never");
        let a = yawdyn()
            .args(["sweep", cfg.to_str().unwrap(), "--set", set, "--out"])
            .arg(&out)
            .assert()
            .code(2);
        let err = String::from_utf8_lossy(&a.get_output().stderr).to_string();
        assert!(err.contains(want), "{set}: {err}");
        assert!(!out.exists(), "{set}: nothing written");
    }
}

#[test]
fn lyapunov_off_leaves_the_state_columns_and_adds_nan_exponents() {
    let r = sweep(
        &Grid::list(vec![1.0]).unwrap(),
        50,
        Mode::Independent,
        10,
        20,
    );
    let p = &r.points[0];
    let mut row = String::new();
    yawdyn::output::sweep::summary_row(&mut row, p);
    assert!(
        row.contains(",undecided,"),
        "a point not yet converged: {row}"
    );
    // And a point without exponents writes NaN in their columns.
    let mut q = p.clone();
    if let Ok(resp) = &mut q.result.outcome {
        resp.lyapunov = None;
    }
    let mut row = String::new();
    yawdyn::output::sweep::summary_row(&mut row, &q);
    assert_eq!(row.matches("NaN").count(), 5, "{row}");
    let _ = State::<2>::zeros();
}

/// The tangent dynamics in the SIMD lanes (every kernel this CPU runs, the portable and scalar
/// ones included) give the reference path's exponents: to 1e-10 on periodic points (where the
/// rounding differences of the two trajectories are contracted), with the same Poincaré points
/// as the kernel without tangent dynamics bit for bit; for a frame from `t = 0` and for one
/// aligned over the last 20 transient periods.
#[test]
fn the_simd_kernels_agree_with_the_reference_path() {
    use yawdyn::simd::Kernel;
    use yawdyn::sweep::Rk4Kernel;
    let grid = Grid::list(vec![0.5, 0.8, 1.25, 1.6, 1.9]).unwrap();
    let make = SweepParameter::Omega.duffing_factory(fig6b(), 1.0).unwrap();
    let mut opts = SweepOptions::default();
    opts.point.transient_periods = 150;
    opts.point.record_periods = 50;
    let mut compared = 0;
    for (l, k) in frame_starts()
        .into_iter()
        .flat_map(|l| Kernel::available().into_iter().map(move |k| (l, k)))
    {
        let reference = sweep_with(&grid, 200, Mode::Independent, 150, 50, l);
        let plain = Rk4Kernel::new(k, 200).unwrap();
        let tangent = plain.with_lyapunov(l).unwrap();
        let a = run(&grid, &make, &plain, &opts, &|_| {});
        let b = run(&grid, &make, &tangent, &opts, &|_| {});
        for ((pa, pb), pr) in a.points.iter().zip(&b.points).zip(&reference.points) {
            let (ra, rb, rr) = responses([pa, pb, pr]);
            assert_eq!(ra.poincare, rb.poincare, "{k:?} {}", pa.param);
            assert_eq!(ra.periodicity, rr.periodicity, "{k:?} {}", pa.param);
            if ra.periodicity.period().is_none() {
                continue;
            }
            compared += 1;
            let (eb, er) = (rb.lyapunov.unwrap(), rr.lyapunov.unwrap());
            for j in 0..2 {
                assert!(
                    (eb.lambda[j] - er.lambda[j]).abs() <= 1e-10,
                    "{k:?} {l:?} Omega {}: lambda{} {} vs reference {}",
                    pa.param,
                    j + 1,
                    eb.lambda[j],
                    er.lambda[j]
                );
                assert!((eb.stderr[j] - er.stderr[j]).abs() <= 1e-10);
            }
            assert!((eb.sum_error - er.sum_error).abs() <= 1e-10);
        }
    }
    assert!(
        compared >= 2 * 3 * Kernel::available().len(),
        "{compared} periodic points compared"
    );
}

#[test]
fn every_kernel_point_has_lambda1_plus_lambda2_equal_to_minus_gamma() {
    use yawdyn::sweep::Rk4Kernel;
    let grid = Grid::range(0.2, 2.0, 24).unwrap();
    let make = SweepParameter::Omega.duffing_factory(fig6b(), 1.0).unwrap();
    let mut opts = SweepOptions::default();
    opts.point.transient_periods = 60;
    opts.point.record_periods = 40;
    let k = Rk4Kernel::new(yawdyn::simd::Kernel::Auto, 1000)
        .unwrap()
        .with_lyapunov(LyapunovOptions::default())
        .unwrap();
    let r = run(&grid, &make, &k, &opts, &|_| {});
    for p in &r.points {
        let e = p.result.outcome.as_ref().unwrap().lyapunov.unwrap();
        assert!(
            e.sum_error.abs() <= 1e-8,
            "Omega {}: lambda1 + lambda2 + gamma = {:e}",
            p.param,
            e.sum_error
        );
    }
}

/// The DP5 kernels with the tangent frame in the lanes: the same Poincaré points as without it
/// bit for bit (the step size is controlled by the state alone), and the exponents of the
/// reference path (the scalar Dormand–Prince stepper of the variational system controlling the
/// state, [`yawdyn::integrate::Dopri5::controlling`]) to the integration tolerance on periodic
/// points, where the two paths' trajectories differ by the controllers' rounding only; λ1 + λ2
/// = −γ on every point; for a frame from `t = 0` and for one aligned over the last 20
/// transient periods (the kernels and the reference path reset it at the same period).
#[test]
fn the_dp5_kernels_agree_with_the_reference_path() {
    use yawdyn::integrate::{AdaptiveOptions, Dopri5};
    use yawdyn::simd::Kernel;
    use yawdyn::sweep::{Dp5Kernel, StepperSolver};
    let grid = Grid::list(vec![0.5, 0.8, 1.25, 1.6, 1.9]).unwrap();
    let make = SweepParameter::Omega.duffing_factory(fig6b(), 1.0).unwrap();
    let mut opts = SweepOptions::default();
    opts.point.transient_periods = 150;
    opts.point.record_periods = 50;
    let tol = AdaptiveOptions {
        rtol: 1e-11,
        atol: 1e-11,
        ..AdaptiveOptions::default()
    };
    let for_period = move |m: &Duffing| AdaptiveOptions {
        h_max: m.forcing_period() / 10.0,
        ..tol
    };
    let mut compared = 0;
    for l in frame_starts() {
        let reference = WithLyapunov::new(
            StepperSolver::new("dopri5", move |m: &Duffing| Dopri5::new(for_period(m))),
            move |m: &Duffing| Dopri5::<6>::new(for_period(m)).map(|s| s.controlling(2)),
            l,
        );
        let reference = run(&grid, &make, &reference, &opts, &|_| {});
        for k in Kernel::available() {
            let plain = Dp5Kernel::new(k, tol).unwrap();
            let tangent = plain.with_lyapunov(l).unwrap();
            let a = run(&grid, &make, &plain, &opts, &|_| {});
            let b = run(&grid, &make, &tangent, &opts, &|_| {});
            for ((pa, pb), pr) in a.points.iter().zip(&b.points).zip(&reference.points) {
                let (ra, rb, rr) = responses([pa, pb, pr]);
                assert_eq!(ra.poincare, rb.poincare, "{k:?} {}", pa.param);
                assert_eq!(pa.result.stats, pb.result.stats, "{k:?} {}", pa.param);
                assert_eq!(ra.periodicity, rr.periodicity, "{k:?} {}", pa.param);
                let (eb, er) = (rb.lyapunov.unwrap(), rr.lyapunov.unwrap());
                assert!(eb.sum_error.abs() <= 1e-8, "{k:?} {}: {eb:?}", pa.param);
                if ra.periodicity.period().is_none() {
                    continue;
                }
                compared += 1;
                for j in 0..2 {
                    assert!(
                        (eb.lambda[j] - er.lambda[j]).abs() <= 1e-8,
                        "{k:?} {l:?} Omega {}: lambda{} {} vs reference {}",
                        pa.param,
                        j + 1,
                        eb.lambda[j],
                        er.lambda[j]
                    );
                }
            }
        }
    }
    assert!(
        compared >= 2 * 3 * Kernel::available().len(),
        "{compared} periodic points compared"
    );
}

/// A variational stepper controlling the state alone takes the steps of the state integrated
/// alone: the same Poincaré points bit for bit, for Dormand–Prince and DOP853.
#[test]
fn a_stepper_controlling_the_state_takes_the_plain_runs_steps() {
    use yawdyn::integrate::{AdaptiveOptions, Dop853, Dopri5, OdeSystem, Stepper};
    use yawdyn::lyapunov::Variational;
    let m = Duffing::new(fig6b(), 0.3255);
    let tol = AdaptiveOptions {
        rtol: 1e-9,
        atol: 1e-9,
        ..AdaptiveOptions::default()
    };
    fn poincare<S: OdeSystem<N>, St: Stepper<N>, const N: usize>(
        sys: &S,
        st: &mut St,
        x0: State<N>,
        period: f64,
    ) -> Vec<[f64; 2]> {
        st.init(sys, 0.0, &x0);
        (1..=40)
            .map(|n| {
                let t = n as f64 * period;
                while st.t() < t {
                    st.step(sys, t).unwrap();
                }
                [st.x()[0], st.x()[1]]
            })
            .collect()
    }
    let p = m.forcing_period();
    let var = Variational::<&Duffing, 2, 6>::new(&m);
    let z0 = Variational::<&Duffing, 2, 6>::pack(
        &State::<2>::new(0.0, 0.0),
        &nalgebra::Matrix2::identity(),
    );
    let plain = poincare(
        &m,
        &mut Dopri5::<2>::new(tol).unwrap(),
        State::<2>::new(0.0, 0.0),
        p,
    );
    let controlled = poincare(
        &var,
        &mut Dopri5::<6>::new(tol).unwrap().controlling(2),
        z0,
        p,
    );
    let full = poincare(&var, &mut Dopri5::<6>::new(tol).unwrap(), z0, p);
    assert_eq!(plain, controlled);
    assert_ne!(
        plain, full,
        "the tangent components change the full norm's steps"
    );
    let plain = poincare(
        &m,
        &mut Dop853::<2>::new(tol).unwrap(),
        State::<2>::new(0.0, 0.0),
        p,
    );
    let controlled = poincare(
        &var,
        &mut Dop853::<6>::new(tol).unwrap().controlling(2),
        z0,
        p,
    );
    assert_eq!(plain, controlled);
}
