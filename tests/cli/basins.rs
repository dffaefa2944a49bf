//! `yawdyn basins`: basin fractions sum to 1, the bistable orbits of Fig 5(a)'s hysteresis band
//! are the forward and backward sweeps' branches, Fig 6(a)'s Omega = 1.2 has a period-3
//! attractor, the results do not depend on the thread count, and bad `[basins]` tables are
//! refused (exit 2) before any work.

use std::path::Path;
use yawdyn::config::{self, Task};
use yawdyn::lyapunov::Regime;
use yawdyn::output::basins::{attractors_csv, basins_csv};
use yawdyn::run::basins::{BasinsRun, run_basins};

use crate::common::{sweep_points, yawdyn};
const FIG5A: &str = "[duffing]\ngamma = 0.0228\nalpha1 = 0.6457\nalpha2 = 0.0716\n\
                     delta = 0.0106\nF = 0.0358\n[integrator]\nmethod = \"rk4\"\n\
                     steps_per_period = 200\n";

const FIG6A: &str = "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\n\
                     F = 0.2\n[forcing]\nomega = 1.2\n[integrator]\nmethod = \"rk4\"\n\
                     steps_per_period = 200\n";

fn load(text: &str) -> (config::RunSpec, config::BasinsSpec) {
    match config::load_str(Path::new("t.toml"), text, config::Command::Basins)
        .unwrap()
        .task
    {
        Task::Basins { run, basins } => (run, basins),
        other => panic!("not a basins task: {other:?}"),
    }
}

fn basins(text: &str) -> BasinsRun {
    let (run, b) = load(text);
    run_basins(&run, &b, &|| {}).unwrap()
}

/// Omega = 0.87 lies inside Fig 5(a)'s hysteresis band: the forward sweep (from rest at
/// Omega = 0.5) is on the large orbit there, the backward sweep (from rest at 1.1) on the small
/// one. A grid of initial states finds exactly these two period-1 attractors.
#[test]
fn the_hysteresis_band_has_two_attractors_the_two_sweep_branches() {
    // Grid value 74 of configs/paper/fig5a.toml (0.87 to rounding).
    let omega = yawdyn::sweep::Grid::range(0.5, 1.1, 121).unwrap().value(74);
    let text = format!(
        "{FIG5A}[forcing]\nomega = {omega:?}\n[basins]\ny0 = {{ range = [-3.0, 3.0], points = 5 }}\n\
         ydot0 = {{ range = [-3.0, 3.0], points = 5 }}\ntransient_periods = 400\n\
         record_periods = 16\np_max = 4\n"
    );
    let r = basins(&text);
    assert_eq!(r.attractors.len(), 2, "{}", attractors_csv(&r.rows));
    assert!(
        r.attractors
            .iter()
            .all(|a| a.period == Some(1) && a.regime == Regime::Periodic)
    );
    let total: f64 = r.rows.iter().map(|a| a.fraction).sum();
    assert!((total - 1.0).abs() < 1e-12, "{total}");
    assert_eq!(r.rows.iter().map(|a| a.count).sum::<usize>(), 25);
    // The forward and backward sweeps of Fig 5(a).
    let sweep = format!(
        "{FIG5A}[sweep]\nparameter = \"omega\"\nrange = [0.5, 1.1]\npoints = 121\nmode = \"both\"\n\
         transient_periods = 500\nrecord_periods = 200\np_max = 16\n"
    );
    let pts = sweep_points(&sweep);
    let at = |d: yawdyn::sweep::Direction| {
        let p = pts
            .iter()
            .find(|p| p.direction == d && p.index == 74)
            .unwrap();
        assert_eq!(p.param, omega);
        p.result.outcome.as_ref().unwrap().amplitude
    };
    let (fwd, bwd) = (
        at(yawdyn::sweep::Direction::Forward),
        at(yawdyn::sweep::Direction::Backward),
    );
    assert!(fwd > 3.0 * bwd, "a real hysteresis: {fwd} vs {bwd}");
    let mut amps: Vec<f64> = r.attractors.iter().map(|a| a.amplitude).collect();
    amps.sort_by(f64::total_cmp);
    for (a, want) in amps.iter().zip([bwd, fwd]) {
        assert!((a - want).abs() <= 1e-6 * want, "{a} vs the sweep's {want}");
    }
}

/// Fig 6(a) at Omega = 1.2: a period-3 attractor among the attractors of a small grid that
/// holds (-1, -1.5) (the state of configs/paper/fig7-1.2.toml), and rest reaches another one.
#[test]
fn fig6a_at_omega_1_2_has_a_period_3_attractor() {
    let text = format!(
        "{FIG6A}[basins]\ny0 = {{ range = [-1.0, 1.0], points = 3 }}\n\
         ydot0 = {{ range = [-1.5, 1.5], points = 3 }}\ntransient_periods = 600\n\
         record_periods = 24\np_max = 8\n"
    );
    let r = basins(&text);
    let p3 = r
        .attractors
        .iter()
        .find(|a| a.period == Some(3))
        .unwrap_or_else(|| panic!("no period 3: {}", attractors_csv(&r.rows)));
    assert_eq!(p3.points.len(), 3);
    // (-1, -1.5) is state 0 of the grid; rest is state 4 (the centre).
    assert_eq!(r.cells[0].label, p3.label);
    assert_eq!((r.cells[4].y0, r.cells[4].ydot0), (0.0, 0.0));
    assert_ne!(
        r.cells[4].label, p3.label,
        "rest reaches the period-1 orbit"
    );
    let total: f64 = r.rows.iter().map(|a| a.fraction).sum();
    assert!((total - 1.0).abs() < 1e-12);
}

#[test]
fn results_do_not_depend_on_the_thread_count() {
    let text = format!(
        "{FIG6A}[basins]\ny0 = {{ range = [-2.0, 2.0], points = 6 }}\n\
         ydot0 = {{ range = [-2.0, 2.0], points = 7 }}\ntransient_periods = 100\n\
         record_periods = 16\np_max = 8\n"
    );
    let (run, b) = load(&text);
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                let r = run_basins(&run, &b, &|| {}).unwrap();
                (basins_csv(&r.cells), attractors_csv(&r.rows))
            })
    };
    assert_eq!(on(1), on(2));
}

#[test]
fn a_basins_run_writes_its_tables_record_and_figure() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("b.toml");
    std::fs::write(
        &cfg,
        format!(
            "{FIG6A}[basins]\ny0 = {{ range = [-1.0, 1.0], points = 3 }}\n\
             ydot0 = {{ range = [-1.5, 1.5], points = 2 }}\ntransient_periods = 100\n\
             record_periods = 16\np_max = 8\n[output]\nfigures = [\"png\", \"svg\"]\n"
        ),
    )
    .unwrap();
    let out = dir.path().join("out");
    let o = yawdyn()
        .args([
            "basins",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .env("YAWDYN_PROGRESS_SECS", "0")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(err.contains("basins: 3 x 2 initial states"), "{err}");
    // Progress counts initial states, not sweep points.
    assert!(err.contains("/6 initial states ("), "{err}");
    let csv = std::fs::read_to_string(out.join("basins.csv")).unwrap();
    assert_eq!(csv.lines().count(), 7);
    assert!(csv.starts_with("y0,ydot0,label,period,regime,lambda1\n-1.0,-1.5,0,"));
    let att = std::fs::read_to_string(out.join("attractors.csv")).unwrap();
    assert!(att.starts_with("label,period,regime,poincare_y,poincare_ydot,fraction,"));
    let record: toml::Table = std::fs::read_to_string(out.join("run.toml"))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(record["producer"]["command"].as_str(), Some("basins"));
    assert_eq!(record["totals"]["states"].as_integer(), Some(6));
    for f in ["basins.png", "basins.svg"] {
        assert!(out.join(f).is_file(), "{f}");
    }
}

#[test]
fn bad_basins_tables_exit_2_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let y = "y0 = { range = [-1.0, 1.0], points = 3 }\n";
    let cases = [
        (
            format!("[basins]\n{y}ydot0 = {{ range = [-1.0, 1.0], points = 1 }}\n"),
            "basins.ydot0.points",
        ),
        (
            format!("[basins]\n{y}ydot0 = {{ range = [0.5, 0.5], points = 3 }}\n"),
            "basins.ydot0.range",
        ),
        (
            "[basins]\ny0 = { range = [-1.0, 1.0], points = 2100 }\n\
             ydot0 = { range = [-1.0, 1.0], points = 2100 }\n"
                .to_string(),
            "basins.y0.points",
        ),
        (
            format!(
                "[basins]\n{y}ydot0 = {{ range = [-1.0, 1.0], points = 3 }}\nkernel = \"fast\"\n"
            ),
            "basins.kernel",
        ),
    ];
    for (i, (table, key)) in cases.iter().enumerate() {
        let cfg = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&cfg, format!("{FIG6A}{table}")).unwrap();
        let out = dir.path().join(format!("out{i}"));
        let o = yawdyn()
            .args([
                "basins",
                cfg.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{table}: {err}");
        assert!(err.contains(&format!("key `{key}`")), "{table}: {err}");
        assert!(err.contains(&format!("bad{i}.toml:")), "{err}");
        assert!(!out.exists(), "nothing written for bad input");
    }
    // No Omega: the key to add.
    let cfg = dir.path().join("noomega.toml");
    std::fs::write(
        &cfg,
        format!(
            "{}[basins]\n{y}ydot0 = {{ range = [-1.0, 1.0], points = 3 }}\n",
            FIG6A.replace("[forcing]\nomega = 1.2\n", "")
        ),
    )
    .unwrap();
    let o = yawdyn()
        .args(["basins", cfg.to_str().unwrap()])
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("omega"));
}

/// The kernels with one initial state per point ([`yawdyn::simd::Starts::Each`]) give each
/// point exactly what a call with its state alone gives, bit for bit (RK4 and DP5, with and
/// without the tangent dynamics in the lanes, several chunks and a chunk shorter than the
/// lanes); a list of the wrong length is refused.
#[test]
fn per_lane_initial_states_are_the_one_state_calls_bit_for_bit() {
    use yawdyn::lyapunov::LyapunovOptions;
    use yawdyn::models::{Duffing, DuffingParams};
    use yawdyn::simd::{Dp5Options, Kernel, Rk4Options, Starts, sweep_dp5_from, sweep_rk4_from};
    use yawdyn::sweep::PointResult;
    let p = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.2,
    };
    let n = 23;
    let models = vec![Duffing::new(p, 1.2); n];
    let states: Vec<[f64; 2]> = (0..n)
        .map(|i| [-3.0 + 0.27 * i as f64, 2.5 - 0.31 * (i % 7) as f64])
        .collect();
    let lyap = Some(LyapunovOptions::default());
    for lyapunov in [None, lyap] {
        let rk4 = Rk4Options {
            steps_per_period: 64,
            transient: 30,
            record: 12,
            chunk: 7,
            lyapunov,
            ..Rk4Options::default()
        };
        let dp5 = Dp5Options {
            transient: 30,
            record: 12,
            chunk: 7,
            lyapunov,
            ..Dp5Options::default()
        };
        for kernel in Kernel::available() {
            let mut each = vec![PointResult::default(); n];
            sweep_rk4_from(kernel, &models, Starts::Each(&states), &rk4, &mut each).unwrap();
            let mut each5 = vec![PointResult::default(); n];
            sweep_dp5_from(kernel, &models, Starts::Each(&states), &dp5, &mut each5).unwrap();
            for (i, x0) in states.iter().enumerate() {
                let mut one = vec![PointResult::default()];
                sweep_rk4_from(kernel, &models[..1], Starts::Same(*x0), &rk4, &mut one).unwrap();
                assert_eq!(each[i], one[0], "rk4 {kernel:?} state {i}");
                sweep_dp5_from(kernel, &models[..1], Starts::Same(*x0), &dp5, &mut one).unwrap();
                assert_eq!(each5[i], one[0], "dp5 {kernel:?} state {i}");
            }
            // Different states give different results (the states reach the lanes).
            assert_ne!(each[0], each[1]);
        }
    }
    let mut out = vec![PointResult::default(); n];
    let e = sweep_rk4_from(
        Kernel::Auto,
        &models,
        Starts::Each(&states[..3]),
        &Rk4Options::default(),
        &mut out,
    )
    .unwrap_err();
    assert!(
        e.to_string().contains("3 initial states for 23 points"),
        "{e}"
    );
}

/// A basins run (its states in the kernel's lanes, several per call) gives every state what a
/// one-point sweep from that state as `[initial]` gives, bit for bit: on the SIMD kernel and on
/// the reference path (one call per state there), with lambda1.
#[test]
fn basin_cells_are_the_one_point_sweeps_from_their_states() {
    for kernel in ["auto", "reference"] {
        let text = format!(
            "{FIG6A}[basins]\ny0 = {{ range = [-3.0, 3.0], points = 6 }}\n\
             ydot0 = {{ range = [-3.0, 3.0], points = 5 }}\ntransient_periods = 60\n\
             record_periods = 12\np_max = 4\nkernel = \"{kernel}\"\n"
        );
        let r = basins(&text);
        assert_eq!(r.cells.len(), 30);
        for c in r.cells.iter().step_by(7) {
            let sweep_text = format!(
                "{FIG6A}[initial]\ny = {:?}\nydot = {:?}\n[lyapunov]\nenabled = true\n\
                 [sweep]\nparameter = \"omega\"\nvalues = [1.2]\ntransient_periods = 60\n\
                 record_periods = 12\np_max = 4\nkernel = \"{kernel}\"\n",
                c.y0, c.ydot0
            )
            .replace("[forcing]\nomega = 1.2\n", "");
            let p = &sweep_points(&sweep_text)[0];
            let resp = p.result.outcome.as_ref().unwrap();
            assert_eq!(c.period, resp.periodicity.period());
            assert_eq!(c.regime, resp.regime());
            let l1 = resp.lyapunov.unwrap().lambda[0];
            assert_eq!(
                c.lambda1.to_bits(),
                l1.to_bits(),
                "{kernel}: {} vs {l1}",
                c.lambda1
            );
        }
    }
}
