//! `yawdyn sweep` on the SIMD kernels against the scalar sweep path: the same small sweeps both
//! ways, point by point (Poincaré points, amplitude, mean, period, status), on every kernel this
//! CPU supports; failure rows; the CLI's `kernel` option and `run.toml`.

use assert_cmd::Command;
use std::path::Path;
use yawdyn::analysis::period::Periodicity;
use yawdyn::integrate::{AdaptiveOptions, Dopri5, IntegrationError};
use yawdyn::models::reference::LinearEq17;
use yawdyn::models::{Duffing, DuffingParams, Forced};
use yawdyn::simd::Kernel;
use yawdyn::sweep::{
    Dp5Kernel, Grid, Mode, ModelError, ReferenceRk4, Rk4Kernel, StepperSolver, SweepOptions,
    SweepParameter, SweepPoint, SweepResult, run,
};

type Make<'a> = &'a (dyn Fn(f64) -> Result<Duffing, ModelError> + Sync);

/// An independent sweep on the RK4 kernel `k` through the one driver.
fn run_rk4(
    k: Kernel,
    grid: &Grid,
    make: Make<'_>,
    steps: u64,
    o: &SweepOptions,
    on: &(dyn Fn(&SweepPoint) + Sync),
) -> Result<SweepResult, IntegrationError> {
    Ok(run(grid, make, &Rk4Kernel::new(k, steps)?, o, on))
}

/// An independent sweep on the DP5 kernel `k` through the one driver.
fn run_dp5(
    k: Kernel,
    grid: &Grid,
    make: Make<'_>,
    tol: AdaptiveOptions,
    o: &SweepOptions,
    on: &(dyn Fn(&SweepPoint) + Sync),
) -> Result<SweepResult, IntegrationError> {
    Ok(run(grid, make, &Dp5Kernel::new(k, tol)?, o, on))
}

const BIF: DuffingParams = DuffingParams {
    gamma: 0.05,
    alpha1: 0.1,
    alpha2: 0.5,
    delta: 0.01,
    forcing: 0.5,
};

fn opts(transient: u32, record: u32) -> SweepOptions {
    let mut o = SweepOptions {
        mode: Mode::Independent,
        ..SweepOptions::default()
    };
    o.point.transient_periods = transient;
    o.point.record_periods = record;
    o.point.period.p_max = 8;
    o
}

/// The largest differences (Poincaré, amplitude, mean, max |y'|) between two sweeps, after
/// checking that they have the same points, statuses and periods.
fn compare(a: &SweepResult, b: &SweepResult) -> [f64; 4] {
    assert_eq!(a.points.len(), b.points.len());
    let mut d = [0.0f64; 4];
    for (p, q) in a.points.iter().zip(&b.points) {
        assert_eq!((p.index, p.param), (q.index, q.param));
        assert_eq!(p.result.status(), q.result.status(), "at {}", p.param);
        let (Ok(r), Ok(s)) = (&p.result.outcome, &q.result.outcome) else {
            continue;
        };
        assert_eq!(r.periodicity, s.periodicity, "period at Ω = {}", p.param);
        assert_eq!(r.poincare.len(), s.poincare.len());
        for (x, y) in r.poincare.iter().zip(&s.poincare) {
            d[0] = d[0].max((x[0] - y[0]).abs()).max((x[1] - y[1]).abs());
        }
        d[1] = d[1].max((r.amplitude - s.amplitude).abs());
        d[2] = d[2].max((r.mean - s.mean).abs());
        d[3] = d[3].max((r.max_abs_ydot - s.max_abs_ydot).abs());
    }
    d
}

#[test]
fn rk4_kernels_match_the_scalar_sweep_to_1e9() {
    // Ω over P1, P2, P3 and chaotic regions of Fig 6(b), 70 periods.
    let make = SweepParameter::Omega.duffing_factory(BIF, 1.0).unwrap();
    let grid = Grid::range(0.3, 2.0, 37).unwrap();
    let o = opts(200, 20);
    let scalar = run(&grid, &make, &ReferenceRk4::new(100).unwrap(), &o, &|_| {});
    assert_eq!(scalar.failures(), 0);
    let periodic = scalar
        .points
        .iter()
        .filter(
            |p| matches!(p.result.outcome, Ok(ref r) if r.periodicity != Periodicity::NotPeriodic),
        )
        .count();
    assert!(periodic > 15, "{periodic} periodic points");
    for k in Kernel::available() {
        let r = run_rk4(k, &grid, &make, 100, &o, &|_| {}).unwrap();
        let d = compare(&scalar, &r);
        eprintln!(
            "rk4 {}: max |Δ| poincare {:.1e}, amplitude {:.1e}, mean {:.1e}, max|y'| {:.1e}",
            k.name(),
            d[0],
            d[1],
            d[2],
            d[3]
        );
        // The issue's bound for RK4: the kernel is the scalar path to within 1e-12; the peak of
        // |y'| to 1e-11 (the kernel's two Newton steps on its turn against the reference's
        // iteration to convergence).
        assert!(d[..3].iter().all(|&x| x <= 1e-12), "{}: {d:?}", k.name());
        assert!(d[3] <= 1e-11, "{}: {d:?}", k.name());
        // The work counters follow ReferenceRk4.
        for (p, q) in scalar.points.iter().zip(&r.points) {
            assert_eq!(p.result.stats, q.result.stats);
        }
    }
}

#[test]
fn the_kernel_mean_is_the_scalar_quadrature_and_the_linear_exact_mean() {
    // α2 = 0: y settles on the harmonic response around the offset −Δ/α1 exactly.
    let lin = DuffingParams {
        gamma: 0.3,
        alpha1: 1.0,
        alpha2: 0.0,
        delta: 0.2,
        forcing: 0.5,
    };
    let make = SweepParameter::Omega.duffing_factory(lin, 1.0).unwrap();
    let grid = Grid::range(0.5, 2.0, 9).unwrap();
    let o = opts(60, 16);
    let r = run_rk4(Kernel::Auto.resolve(), &grid, &make, 200, &o, &|_| {}).unwrap();
    let d = run_dp5(
        Kernel::Auto.resolve(),
        &grid,
        &make,
        tol(1e-10),
        &o,
        &|_| {},
    )
    .unwrap();
    for res in [&r, &d] {
        for p in &res.points {
            let exact =
                LinearEq17::new(lin.gamma, lin.alpha1, lin.delta, lin.forcing, p.param).unwrap();
            let resp = p.result.outcome.as_ref().unwrap();
            let m = resp.mean;
            assert!(
                (m - exact.offset()).abs() < 1e-8,
                "mean {m} at Ω = {}",
                p.param
            );
            // The window observers against the exact steady state (60 periods of transient
            // at γ = 0.3 leave e^(−0.15·60·T) of it).
            let (a, v) = (exact.steady_amplitude(), exact.steady_peak_ydot());
            assert!(
                (resp.amplitude - a).abs() < 1e-7,
                "{} vs {a}",
                resp.amplitude
            );
            assert!(
                (resp.max_abs_ydot - v).abs() < 1e-7,
                "{} vs {v}",
                resp.max_abs_ydot
            );
        }
    }
}

fn tol(t: f64) -> AdaptiveOptions {
    AdaptiveOptions {
        rtol: t,
        atol: t,
        ..AdaptiveOptions::default()
    }
}

#[test]
fn dp5_kernels_match_the_scalar_dopri5_sweep_to_the_tolerance() {
    // Period-1 region of Fig 6(b) (the response is not sensitive there).
    let make = SweepParameter::Omega.duffing_factory(BIF, 1.0).unwrap();
    let grid = Grid::range(1.4, 2.0, 13).unwrap();
    let o = opts(40, 16);
    let t = tol(1e-9);
    let solver = StepperSolver::new("dopri5", move |m: &Duffing| {
        let mut a = t;
        a.h_max = m.forcing_period() / 10.0;
        Dopri5::new(a)
    });
    let scalar = run(&grid, &make, &solver, &o, &|_| {});
    assert_eq!(scalar.failures(), 0);
    for k in Kernel::available() {
        let r = run_dp5(k, &grid, &make, t, &o, &|_| {}).unwrap();
        let d = compare(&scalar, &r);
        eprintln!(
            "dp5 {}: max |Δ| poincare {:.1e}, amplitude {:.1e}, mean {:.1e}, max|y'| {:.1e}",
            k.name(),
            d[0],
            d[1],
            d[2],
            d[3]
        );
        assert!(d.iter().all(|&x| x <= 1e-7), "{}: {d:?}", k.name());
    }
}

#[test]
fn dp5_kernel_takes_the_per_point_h_max_of_a_tenth_period() {
    // With a loose tolerance the step is limited by h_max: at least 10 accepted steps per
    // period (14 periods), where the kernel's own default (h_max = T) takes far fewer; an
    // explicit h_max is used as given.
    let make = SweepParameter::Omega.duffing_factory(BIF, 1.0).unwrap();
    let grid = Grid::list(vec![0.5, 1.0, 2.0]).unwrap();
    let o = opts(10, 4);
    let r = run_dp5(Kernel::Auto.resolve(), &grid, &make, tol(1e-2), &o, &|_| {}).unwrap();
    let models: Vec<Duffing> = [0.5, 1.0, 2.0].map(|w| Duffing::new(BIF, w)).to_vec();
    let mut raw = vec![yawdyn::sweep::PointResult::default(); 3];
    let ko = yawdyn::simd::Dp5Options {
        tol: tol(1e-2),
        transient: 10,
        record: 4,
        ..Default::default()
    };
    yawdyn::simd::sweep_dp5(&models, [0.0, 0.0], &ko, &mut raw).unwrap();
    for (p, q) in r.points.iter().zip(&raw) {
        let acc = p.result.stats.accepted;
        assert!(acc >= 140, "{acc} steps at Ω = {}", p.param);
        assert!(
            q.stats.accepted < acc,
            "{} steps with h_max = T, {acc} with T/10",
            q.stats.accepted
        );
    }
    let mut t = tol(1e-2);
    t.h_max = 0.05;
    let r = run_dp5(Kernel::Auto.resolve(), &grid, &make, t, &o, &|_| {}).unwrap();
    for p in &r.points {
        let need = (14.0 * std::f64::consts::TAU / p.param / 0.05) as u64;
        assert!(p.result.stats.accepted >= need, "at Ω = {}", p.param);
    }
}

#[test]
fn diverging_and_unbuildable_points_are_failure_rows_and_rows_stream_in_order() {
    // Softening cubic stiffness: weak forcing stays in the well, strong forcing escapes.
    let soft = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: -0.5,
        delta: 0.0,
        forcing: 0.01,
    };
    let make = SweepParameter::Forcing.duffing_factory(soft, 1.0).unwrap();
    let grid = Grid::list(vec![0.001, 0.01, 2.0, 3.0]).unwrap();
    let o = opts(20, 8);
    let seen = std::sync::Mutex::new(Vec::new());
    let on = |p: &SweepPoint| seen.lock().unwrap().push(p.index);
    let r = run_rk4(Kernel::Auto.resolve(), &grid, &make, 100, &o, &on).unwrap();
    let st: Vec<&str> = r.points.iter().map(|p| p.result.status()).collect();
    assert_eq!(st, ["ok", "ok", "diverged", "diverged"]);
    let e = r.points[2].result.outcome.as_ref().unwrap_err().to_string();
    assert!(e.contains("diverge") || e.contains("bound"), "{e}");
    assert_eq!(*seen.lock().unwrap(), vec![0, 1, 2, 3]);
    let d = run_dp5(Kernel::Auto.resolve(), &grid, &make, tol(1e-8), &o, &|_| {}).unwrap();
    let st: Vec<&str> = d.points.iter().map(|p| p.result.status()).collect();
    assert_eq!(st, ["ok", "ok", "diverged", "diverged"]);

    // A model that cannot be built is a failed row too.
    let make = |v: f64| -> Result<Duffing, ModelError> {
        if v == 1.0 {
            Err(ModelError::Message("no model here".into()))
        } else {
            Ok(Duffing::new(BIF, v))
        }
    };
    let grid = Grid::list(vec![0.5, 1.0, 1.5]).unwrap();
    let r = run_rk4(Kernel::Auto.resolve(), &grid, &make, 50, &o, &|_| {}).unwrap();
    let st: Vec<&str> = r.points.iter().map(|p| p.result.status()).collect();
    assert_eq!(st, ["ok", "failed", "ok"]);
}

const CFG: &str = r#"
title = "kernel"
[duffing]
gamma = 0.05
alpha1 = 0.1
alpha2 = 0.5
delta = 0.01
F = 0.5
[integrator]
method = "METHOD"
[sweep]
range = [0.3, 2.0]
points = 50
mode = "independent"
transient_periods = 30
record_periods = 16
p_max = 8
kernel = "KERNEL"
[output]
png = false
"#;

/// The config with `method` (its integrator keys) and `kernel`.
fn cfg(method: &str, kernel: &str) -> String {
    let keys = if method == "rk4" {
        "rk4\"\nsteps_per_period = 60"
    } else {
        "METHOD\"\nrtol = 1e-9\natol = 1e-9"
    };
    CFG.replace("METHOD\"", keys)
        .replace("METHOD", method)
        .replace("KERNEL", kernel)
}

fn sweep_cli(dir: &Path, method: &str, kernel: &str) -> (String, String, String) {
    let cfg_path = dir.join(format!("{method}-{kernel}.toml"));
    std::fs::write(&cfg_path, cfg(method, kernel)).unwrap();
    let cfg = cfg_path;
    let out = dir.join(format!("out-{method}-{kernel}"));
    Command::cargo_bin("yawdyn")
        .unwrap()
        .arg("sweep")
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .assert()
        .success();
    let rd = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
    (rd("summary.csv"), rd("poincare.csv"), rd("run.toml"))
}

/// Parses the numeric columns of a CSV (the text columns must be equal).
fn max_csv_diff(a: &str, b: &str) -> f64 {
    let (la, lb): (Vec<&str>, Vec<&str>) = (a.lines().collect(), b.lines().collect());
    assert_eq!(la.len(), lb.len());
    assert_eq!(la[0], lb[0], "same header");
    let mut d = 0.0f64;
    for (x, y) in la.iter().zip(&lb).skip(1) {
        for (u, v) in x.split(',').zip(y.split(',')) {
            match (u.parse::<f64>(), v.parse::<f64>()) {
                (Ok(u), Ok(v)) => d = d.max((u - v).abs()),
                _ => assert_eq!(u, v, "{x} vs {y}"),
            }
        }
    }
    d
}

#[test]
fn cli_kernel_and_reference_write_the_same_csvs_and_name_the_kernel() {
    let dir = tempfile::tempdir().unwrap();
    let auto = Kernel::Auto.resolve().name();
    let (s1, p1, r1) = sweep_cli(dir.path(), "rk4", "reference");
    let (s2, p2, r2) = sweep_cli(dir.path(), "rk4", "auto");
    assert!(r1.contains("kernel = \"reference\""), "{r1}");
    assert!(r2.contains(&format!("kernel = \"{auto}\"")), "{r2}");
    // rhs_evals are equal too; every numeric column within 1e-9.
    assert!(max_csv_diff(&s1, &s2) <= 1e-9);
    assert!(max_csv_diff(&p1, &p2) <= 1e-9);
    let (s3, p3, r3) = sweep_cli(dir.path(), "dopri5", "reference");
    let (s4, p4, r4) = sweep_cli(dir.path(), "dopri5", "auto");
    assert!(r3.contains("kernel = \"reference\""));
    assert!(r4.contains(&format!("kernel = \"{auto}\"")));
    // Same rows and periods; values to the tolerance (chaotic points excepted: compare the
    // header and row count only there), so check the summary's text columns and row count.
    assert_eq!(s3.lines().count(), s4.lines().count());
    assert_eq!(p3.lines().count(), p4.lines().count());
    for (x, y) in s3.lines().zip(s4.lines()) {
        let (a, b): (Vec<&str>, Vec<&str>) = (x.split(',').collect(), y.split(',').collect());
        assert_eq!(
            (a[0], a[1], a[7]),
            (b[0], b[1], b[7]),
            "param, direction, status"
        );
    }
}

#[test]
fn cli_rejects_a_kernel_the_sweep_or_cpu_cannot_use() {
    let dir = tempfile::tempdir().unwrap();
    let bad = [
        (cfg("rk4", "avx9"), "unknown kernel"),
        (cfg("dop853", "portable"), "dop853"),
        (
            cfg("rk4", "portable").replace("\"independent\"", "\"both\""),
            "independent",
        ),
    ];
    let mut bad: Vec<(String, &str)> = bad.into_iter().collect();
    // On x86-64 SSE2 is always there; off x86 all three are rejected.
    for (k, name) in [
        (Kernel::Avx512, "avx512"),
        (Kernel::Avx2, "avx2"),
        (Kernel::Sse2, "sse2"),
    ] {
        if !k.is_supported() {
            bad.push((cfg("rk4", name), "lacks"));
        }
    }
    for (i, (text, want)) in bad.iter().enumerate() {
        let cfg = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&cfg, text).unwrap();
        let out = Command::cargo_bin("yawdyn")
            .unwrap()
            .arg("sweep")
            .arg(&cfg)
            .arg("--out")
            .arg(dir.path().join(format!("o{i}")))
            .arg("--quiet")
            .assert()
            .code(2);
        let err = String::from_utf8_lossy(&out.get_output().stderr).into_owned();
        assert!(err.contains(want) && err.contains("kernel"), "{err}");
    }
}
