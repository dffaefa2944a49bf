//! Sweeps end to end: hysteresis of the paper's Fig 5(a), the periodicities the paper names for
//! Fig 6(b), determinism across thread counts, failure rows, output files.

use yawdyn::analysis::period::Periodicity;
use yawdyn::figures::sweep::{PlotOptions, amplitude, bifurcation};
use yawdyn::models::DuffingParams;
use yawdyn::output::sweep::{
    POINCARE_FILE, POINCARE_HEADER, PartialWriter, PoincareClock, SUMMARY_FILE, SUMMARY_HEADER,
    poincare_csv, summary_csv, summary_row,
};
use yawdyn::sweep::{
    BatchSolver, Direction, Grid, Mode, ReferenceRk4, Rk4Kernel, SweepOptions, SweepParameter,
    SweepResult, rk4_aligned, run,
};

/// `n`, `t` of the Poincaré rows (the exact values do not matter to these tests).
const CLOCK: PoincareClock = PoincareClock {
    first_period: 0,
    omega: Some(1.0),
};

/// Fig 5(a): the container ship in a slight sea state.
const FIG5A: DuffingParams = DuffingParams {
    gamma: 0.0228,
    alpha1: 0.6457,
    alpha2: 0.0716,
    delta: 0.0106,
    forcing: 0.0358,
};

/// Fig 6(b) with α2 = 0.5 (ERRATA 15).
const FIG6B: DuffingParams = DuffingParams {
    gamma: 0.05,
    alpha1: 0.1,
    alpha2: 0.5,
    delta: 0.01,
    forcing: 0.5,
};

fn options(mode: Mode, transient: u32, record: u32) -> SweepOptions {
    let mut o = SweepOptions {
        mode,
        ..SweepOptions::default()
    };
    o.point.transient_periods = transient;
    o.point.record_periods = record;
    o.point.period.p_max = 8;
    o
}

fn sweep_omega<P: BatchSolver<yawdyn::models::Duffing>>(
    p: DuffingParams,
    grid: &Grid,
    solver: &P,
    opts: &SweepOptions,
) -> SweepResult {
    let make = SweepParameter::Omega.duffing_factory(p, 1.0).unwrap();
    run(grid, &make, solver, opts, &|_| {})
}

fn amplitudes(r: &SweepResult, d: Direction) -> Vec<(f64, f64)> {
    r.pass(d)
        .map(|p| (p.param, p.result.outcome.as_ref().unwrap().amplitude))
        .collect()
}

#[test]
fn fig5a_forward_and_backward_sweeps_jump_at_different_omega() {
    let grid = Grid::range(0.5, 1.1, 31).unwrap();
    let r = sweep_omega(
        FIG5A,
        &grid,
        &ReferenceRk4::new(100).unwrap(),
        &options(Mode::Both, 300, 40),
    );
    assert_eq!(r.failures(), 0);
    let fw = amplitudes(&r, Direction::Forward);
    let bw = amplitudes(&r, Direction::Backward);
    assert_eq!((fw.len(), bw.len()), (31, 31));
    // The forward sweep climbs the resonance and drops at its largest downward jump; the
    // backward sweep (read from high Ω down) rises at its largest upward jump.
    let drop = (1..31)
        .max_by(|&i, &j| (fw[i - 1].1 - fw[i].1).total_cmp(&(fw[j - 1].1 - fw[j].1)))
        .unwrap();
    let rise = (1..31)
        .max_by(|&i, &j| (bw[i - 1].1 - bw[i].1).total_cmp(&(bw[j - 1].1 - bw[j].1)))
        .unwrap();
    // Forward: last point on the upper branch fw[drop - 1]; backward: last point on the lower
    // branch bw[rise], coming from above.
    let (omega_down, omega_up) = (fw[drop].0, bw[rise - 1].0);
    assert!(
        fw[drop - 1].1 > 3.0 * fw[drop].1,
        "forward jump down at Ω = {omega_down}: {:?} -> {:?}",
        fw[drop - 1],
        fw[drop]
    );
    assert!(
        bw[rise - 1].1 > 3.0 * bw[rise].1,
        "backward jump up at Ω = {omega_up}: {:?} -> {:?}",
        bw[rise],
        bw[rise - 1]
    );
    // Hysteresis: the backward sweep jumps up at a lower Ω than the forward one jumps down, and
    // in between (the bistable band) the two sit on different branches.
    assert!(
        omega_up < omega_down - 0.03,
        "jump up at {omega_up}, jump down at {omega_down}"
    );
    assert!((0.8..0.95).contains(&omega_up) && (0.8..0.95).contains(&omega_down));
    for i in 0..31 {
        let (w, a, b) = (fw[i].0, fw[i].1, bw[i].1);
        // The band: from the backward pass's last lower-branch point to the forward pass's
        // last upper-branch point.
        if w < bw[rise].0 - 1e-9 || w > fw[drop - 1].0 + 1e-9 {
            // Outside the band: the same (unique) periodic orbit.
            assert!((a - b).abs() <= 1e-6 * a, "Ω = {w}: {a} vs {b}");
        } else {
            assert!(a > 2.0 * b, "Ω = {w} in the bistable band: {a} vs {b}");
        }
    }
    // Every point is a period-1 response (the paper: "periodic throughout").
    assert!(
        r.points.iter().all(|p| {
            p.result.outcome.as_ref().unwrap().periodicity == Periodicity::Periodic(1)
        })
    );
}

#[test]
fn fig6b_periodicities_named_in_the_paper() {
    // Sec 4: chaotic at Ω = 0.3255, period 3 at 0.633, period 2 at 1.1, period 1 at 1.8
    // (from rest, α2 = 0.5). At Ω = 1.1 exactly, the trajectory from rest falls onto a
    // coexisting period-1 orbit close to its period doubling (after a slowly decaying
    // alternation: "not periodic" after 500 periods, P1 after 3000), while Ω = 1.095 and 1.105
    // settle on the period-2 attractor of amplitude ≈ 0.7; the test takes 1.105.
    let grid = Grid::list(vec![0.3255, 0.633, 1.105, 1.8]).unwrap();
    let r = sweep_omega(
        FIG6B,
        &grid,
        &ReferenceRk4::new(200).unwrap(),
        &options(Mode::Independent, 500, 200),
    );
    let got: Vec<Periodicity> = r
        .points
        .iter()
        .map(|p| p.result.outcome.as_ref().unwrap().periodicity)
        .collect();
    assert_eq!(
        got,
        vec![
            Periodicity::NotPeriodic,
            Periodicity::Periodic(3),
            Periodicity::Periodic(2),
            Periodicity::Periodic(1),
        ]
    );
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn results_are_byte_identical_for_1_and_4_threads() {
    let grid = Grid::range(0.2, 2.0, 23).unwrap();
    let fast = ReferenceRk4::new(40).unwrap();
    let generic = rk4_aligned(40);
    for mode in [Mode::Independent, Mode::Both, Mode::Backward] {
        let o = options(mode, 60, 20);
        let one = in_pool(1, || sweep_omega(FIG6B, &grid, &fast, &o));
        let four = in_pool(4, || sweep_omega(FIG6B, &grid, &fast, &o));
        assert_eq!(summary_csv(&one), summary_csv(&four), "{mode}");
        assert_eq!(
            poincare_csv(&one, &CLOCK),
            poincare_csv(&four, &CLOCK),
            "{mode}"
        );
        let expect = if mode == Mode::Both { 46 } else { 23 };
        assert_eq!(one.points.len(), expect);
        // Ordered by pass, then by grid index.
        for w in one.points.windows(2) {
            assert!((w[0].direction, w[0].index) < (w[1].direction, w[1].index));
        }
    }
    let o = options(Mode::Independent, 60, 20);
    let one = in_pool(1, || sweep_omega(FIG6B, &grid, &generic, &o));
    let four = in_pool(4, || sweep_omega(FIG6B, &grid, &generic, &o));
    assert_eq!(summary_csv(&one), summary_csv(&four));
    assert_eq!(poincare_csv(&one, &CLOCK), poincare_csv(&four, &CLOCK));
}

/// The points `run` hands to its sink, as `(direction, index)`, in call order.
fn sink_order<P: BatchSolver<yawdyn::models::Duffing>>(
    grid: &Grid,
    solver: &P,
    o: &SweepOptions,
) -> Vec<(Direction, usize)> {
    let make = SweepParameter::Omega.duffing_factory(FIG6B, 1.0).unwrap();
    let seen = std::sync::Mutex::new(Vec::new());
    let r = run(grid, &make, solver, o, &|p| {
        seen.lock().unwrap().push((p.direction, p.index))
    });
    let seen = seen.into_inner().unwrap();
    // The sink saw exactly the result's points.
    let mut got = seen.clone();
    got.sort();
    let mut want: Vec<_> = r.points.iter().map(|p| (p.direction, p.index)).collect();
    want.sort();
    assert_eq!(got, want);
    seen
}

#[test]
fn the_driver_streams_points_in_grid_order_on_every_batch_solver() {
    // 37 points: many chunks on every solver (1, 4, and the kernels' 16 or more points), in
    // parallel on 3 threads; each pass reaches the sink in its own grid order.
    let grid = Grid::range(0.2, 2.0, 37).unwrap();
    let o = options(Mode::Independent, 20, 8);
    let reference = ReferenceRk4::new(40).unwrap();
    let kernel = Rk4Kernel::new(yawdyn::simd::Kernel::Auto, 40).unwrap();
    let generic = rk4_aligned(40);
    let increasing: Vec<_> = (0..37).map(|i| (Direction::Independent, i)).collect();
    in_pool(3, || {
        assert_eq!(sink_order(&grid, &reference, &o), increasing);
        assert_eq!(sink_order(&grid, &kernel, &o), increasing);
        assert_eq!(sink_order(&grid, &generic, &o), increasing);
        let o = options(Mode::Backward, 20, 8);
        let decreasing: Vec<_> = (0..37).rev().map(|i| (Direction::Backward, i)).collect();
        assert_eq!(sink_order(&grid, &reference, &o), decreasing);
        // Both passes run concurrently: each in its own order.
        let o = options(Mode::Both, 20, 8);
        let seen = sink_order(&grid, &reference, &o);
        let pass = |d| {
            seen.iter()
                .filter(|p| p.0 == d)
                .map(|p| p.1)
                .collect::<Vec<_>>()
        };
        assert_eq!(pass(Direction::Forward), (0..37).collect::<Vec<_>>());
        assert_eq!(pass(Direction::Backward), (0..37).rev().collect::<Vec<_>>());
    });
}

#[test]
fn a_diverging_point_becomes_a_failure_row_and_the_sweep_goes_on() {
    // Negative cubic stiffness with strong forcing escapes the potential well.
    let base = DuffingParams {
        forcing: 5.0,
        ..FIG6B
    };
    let grid = Grid::list(vec![-0.5, 0.1, 0.5]).unwrap();
    let make = SweepParameter::Alpha2.duffing_factory(base, 1.0).unwrap();
    for mode in [Mode::Independent, Mode::Forward] {
        let o = options(mode, 50, 20);
        let r = run(&grid, &make, &ReferenceRk4::new(50).unwrap(), &o, &|_| {});
        assert_eq!(r.points.len(), 3);
        assert_eq!(r.failures(), 1);
        assert_eq!(r.points[0].result.status(), "diverged");
        assert!(r.points[0].result.stats.rhs_evals > 0);
        assert_eq!(r.points[1].result.status(), "ok");
        assert_eq!(r.points[2].result.status(), "ok");
        // After a failure, the next point starts again from the initial state.
        assert_eq!(r.points[1].x0, o.x0);
        let summary = summary_csv(&r);
        let rows: Vec<&str> = summary.lines().collect();
        assert_eq!(rows[0], SUMMARY_HEADER);
        assert_eq!(rows.len(), 4);
        assert!(rows[1].starts_with("-0.5,"), "{}", rows[1]);
        assert!(rows[1].contains(",,diverged,NaN,NaN,"), "{}", rows[1]);
        assert!(
            rows[1].contains(",diverged,trajectory diverged at t = "),
            "{}",
            rows[1]
        );
        assert!(rows[2].ends_with(",ok,"), "{}", rows[2]);
        // Poincaré rows only for the two good points.
        let poincare = poincare_csv(&r, &CLOCK);
        assert_eq!(poincare.lines().count(), 1 + 2 * 20);
        assert!(!poincare.lines().any(|l| l.starts_with("-0.5,")));
    }
    // A model that cannot be built (Ω ≤ 0) is a failed row too.
    let make = SweepParameter::Omega.duffing_factory(FIG6B, 1.0).unwrap();
    let grid = Grid::list(vec![-1.0, 1.8]).unwrap();
    let r = run(
        &grid,
        &make,
        &ReferenceRk4::new(50).unwrap(),
        &options(Mode::Independent, 50, 20),
        &|_| {},
    );
    assert_eq!(r.points[0].result.status(), "failed");
    assert!(summary_csv(&r).contains("must be finite and > 0"));
    assert_eq!(r.points[1].result.status(), "ok");
}

#[test]
fn partial_rows_as_points_finish_then_complete_ordered_files() {
    let dir = tempfile::tempdir().unwrap();
    let grid = Grid::range(0.4, 1.6, 9).unwrap();
    let o = options(Mode::Both, 40, 16);
    let make = SweepParameter::Omega.duffing_factory(FIG6B, 1.0).unwrap();
    let clock = PoincareClock {
        first_period: 40,
        omega: None,
    };
    let writer = PartialWriter::create(dir.path(), clock).unwrap();
    let partial_path = dir.path().join("summary.csv.partial");
    let r = run(&grid, &make, &ReferenceRk4::new(40).unwrap(), &o, &|p| {
        writer.record(p);
        // The finished point is on disk as soon as it is recorded.
        let mut row = String::new();
        summary_row(&mut row, p);
        assert!(
            std::fs::read_to_string(&partial_path)
                .unwrap()
                .contains(&row)
        );
    });
    let partial = std::fs::read_to_string(&partial_path).unwrap();
    assert_eq!(partial.lines().count(), 1 + 18);
    assert_eq!(partial.lines().next(), Some(SUMMARY_HEADER));
    let partial_p = std::fs::read_to_string(dir.path().join("poincare.csv.partial")).unwrap();
    assert_eq!(partial_p.lines().next(), Some(POINCARE_HEADER));
    assert_eq!(partial_p.lines().count(), 1 + 18 * 16);
    writer.finish(&r).unwrap();
    let summary = std::fs::read_to_string(dir.path().join(SUMMARY_FILE)).unwrap();
    assert_eq!(summary, summary_csv(&r));
    let poincare = std::fs::read_to_string(dir.path().join(POINCARE_FILE)).unwrap();
    assert_eq!(poincare, poincare_csv(&r, &clock));
    // The same rows as the partial file, now in order.
    let mut a: Vec<&str> = partial.lines().collect();
    let mut b: Vec<&str> = summary.lines().collect();
    a.sort();
    b.sort();
    assert_eq!(a, b);
    let names: Vec<String> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let mut names = names;
    names.sort();
    assert_eq!(names, vec![POINCARE_FILE, SUMMARY_FILE]);
    // Forward rows first, then backward, each in increasing Ω.
    let dirs: Vec<&str> = summary
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap())
        .collect();
    assert!(dirs[..9].iter().all(|d| *d == "forward"));
    assert!(dirs[9..].iter().all(|d| *d == "backward"));
}

#[test]
fn figures_are_written_as_png_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let grid = Grid::range(0.5, 1.1, 13).unwrap();
    let r = sweep_omega(
        FIG5A,
        &grid,
        &ReferenceRk4::new(50).unwrap(),
        &options(Mode::Both, 100, 20),
    );
    let opts = PlotOptions {
        width: 640,
        height: 400,
        title: "test".into(),
        ..PlotOptions::default()
    };
    let b = dir.path().join("bifurcation.png");
    let a = dir.path().join("amplitude.png");
    bifurcation(&b, &r, &opts).unwrap();
    amplitude(&a, &r, &opts).unwrap();
    for f in [&a, &b] {
        let bytes = std::fs::read(f).unwrap();
        assert!(bytes.len() > 1000);
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        2,
        "no temporary files left"
    );
    // A directory that does not exist is an error naming the file.
    let bad = dir.path().join("missing").join("bifurcation.png");
    let e = bifurcation(&bad, &r, &opts).unwrap_err().to_string();
    assert!(e.contains("bifurcation.png"), "{e}");
    // The same figure as SVG: the PNG's size, vector text, one element per dot.
    let svg = dir.path().join("bifurcation.svg");
    bifurcation(&svg, &r, &opts).unwrap();
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg") && text.trim_end().ends_with("</svg>"));
    assert!(text.contains(r#"width="640""#) && text.contains(r#"height="400""#));
    assert!(text.contains(">test</text>"), "the title is an SVG <text>");
    assert!(text.matches("<text").count() > 10, "tick labels are text");
    assert!(text.contains("<rect"), "dots are squares");
}

// ---------------------------------------------------------------------------------------------
// The binary: `yawdyn sweep CONFIG [--out DIR] [--quiet]`.

mod cli {

    use std::path::{Path, PathBuf};
    use yawdyn::sweep::{Grid, Mode, SweepParameter};

    use crate::common::repo;
    use crate::common::yawdyn;
    const SMALL: &str = r#"
title = "small"
[duffing]
gamma = 0.05
alpha1 = 0.1
alpha2 = 0.5
delta = 0.01
F = 0.5
[integrator]
method = "rk4"
steps_per_period = 40
[sweep]
range = [0.3, 1.9]
points = 13
mode = "both"
transient_periods = 40
record_periods = 16
p_max = 8
"#;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn shipped_configs_parse() {
        let want = [
            ("fig5a", Mode::Both, (0.5, 1.1), 0.0358, 0.0716),
            ("fig6a", Mode::Independent, (0.2, 2.0), 0.2, 0.5),
            ("fig6b", Mode::Independent, (0.2, 2.0), 0.5, 0.5),
            ("fig6b-dopri5", Mode::Independent, (0.2, 2.0), 0.5, 0.5),
            ("fig11a", Mode::Independent, (0.2, 2.0), 0.3, 0.7),
            ("fig11b", Mode::Independent, (0.2, 2.0), 0.6, 0.7),
        ];
        for (name, mode, bounds, forcing, alpha2) in want {
            let loaded = yawdyn::config::load(
                &repo(&format!("configs/paper/{name}.toml")),
                yawdyn::config::Command::Sweep,
            )
            .unwrap_or_else(|e| panic!("{name}: {e}"));
            let yawdyn::config::Task::Sweep {
                run: spec,
                sweep: s,
            } = loaded.task
            else {
                panic!("{name}: not a sweep task")
            };
            assert_eq!(s.parameter, SweepParameter::Omega, "{name}");
            assert_eq!(s.mode, mode, "{name}");
            assert_eq!(s.grid.bounds(), bounds, "{name}");
            assert!(
                matches!(s.grid, Grid::Range { points, .. } if points >= 121),
                "{name}"
            );
            let p = spec.model.duffing();
            assert_eq!((p.forcing, p.alpha2), (forcing, alpha2), "{name}");
            assert_eq!(s.point.transient_periods, 500, "{name}");
            assert_eq!(s.point.record_periods, 200, "{name}");
        }
        // The two BIF variants of BENCHMARKS.md differ only in the integrator.
        let a = std::fs::read_to_string(repo("configs/paper/fig6b-dopri5.toml")).unwrap();
        let b = std::fs::read_to_string(repo("configs/paper/fig6b.toml")).unwrap();
        let body = |t: &str| t[t.find("[duffing]").unwrap()..].replace("[integrator]", "");
        let (a, b) = (body(&a), body(&b));
        let int_a = "method = \"dopri5\"\nrtol = 1e-9\natol = 1e-9\n";
        let int_b = "method = \"rk4\"\nsteps_per_period = 200\n";
        assert_eq!(a.replace(int_a, ""), b.replace(int_b, ""));
    }

    /// The bytes of an output file; of `run.toml` without its last table, `[machine]` (wall
    /// time and thread count differ between runs).
    fn comparable(p: &std::path::Path) -> Vec<u8> {
        let mut bytes = std::fs::read(p).unwrap();
        if p.ends_with("run.toml") {
            let text = String::from_utf8(bytes).unwrap();
            let cut = text.find("\n[machine]").expect("run.toml has [machine]");
            bytes = text.as_bytes()[..cut].to_vec();
        }
        bytes
    }

    #[test]
    fn one_and_two_threads_write_identical_files() {
        let dir = tempfile::tempdir().unwrap();
        let cfg = write(dir.path(), "small.toml", SMALL);
        let mut outs = Vec::new();
        for threads in ["1", "2"] {
            let out = dir.path().join(format!("out{threads}"));
            yawdyn()
                .env("RAYON_NUM_THREADS", threads)
                .arg("sweep")
                .arg(&cfg)
                .arg("--out")
                .arg(&out)
                .arg("--quiet")
                .assert()
                .success()
                .stderr("");
            outs.push(out);
        }
        let files = [
            "summary.csv",
            "poincare.csv",
            "run.toml",
            "bifurcation.png",
            "amplitude.png",
        ];
        for f in files {
            let a = comparable(&outs[0].join(f));
            let b = comparable(&outs[1].join(f));
            assert!(!a.is_empty(), "{f}");
            assert!(a == b, "{f} differs between 1 and 2 threads");
        }
        let mut names: Vec<String> = std::fs::read_dir(&outs[0])
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        let mut want: Vec<String> = files.iter().map(|s| s.to_string()).collect();
        want.sort();
        assert_eq!(names, want, "no partial or temporary files left");
        let summary = std::fs::read_to_string(outs[0].join("summary.csv")).unwrap();
        assert_eq!(summary.lines().count(), 1 + 26);
        let record = std::fs::read_to_string(outs[0].join("run.toml")).unwrap();
        for k in [
            "command = \"sweep\"",
            "version = ",
            "points = 26",
            "rhs_evals = ",
            "mode = \"both\"",
            "[config]",
        ] {
            assert!(record.contains(k), "run.toml lacks {k}:\n{record}");
        }
    }

    /// The same on the SIMD kernel path: an independent sweep of 200 points (several kernel
    /// chunks, rk4 and dopri5).
    #[test]
    fn one_and_two_threads_write_identical_files_on_the_kernel_path() {
        let dir = tempfile::tempdir().unwrap();
        let rk4 = SMALL
            .replace("\"both\"", "\"independent\"")
            .replace("points = 13", "points = 200");
        let dp5 = rk4.replace(
            "method = \"rk4\"\nsteps_per_period = 40",
            "method = \"dopri5\"\nrtol = 1e-8\natol = 1e-8",
        );
        for (name, text) in [("rk4", rk4), ("dp5", dp5)] {
            let cfg = write(dir.path(), &format!("{name}.toml"), &text);
            let mut outs = Vec::new();
            for threads in ["1", "2"] {
                let out = dir.path().join(format!("{name}{threads}"));
                yawdyn()
                    .env("RAYON_NUM_THREADS", threads)
                    .arg("sweep")
                    .arg(&cfg)
                    .arg("--out")
                    .arg(&out)
                    .arg("--quiet")
                    .assert()
                    .success()
                    .stderr("");
                outs.push(out);
            }
            for f in ["summary.csv", "poincare.csv", "run.toml", "bifurcation.png"] {
                let a = comparable(&outs[0].join(f));
                let b = comparable(&outs[1].join(f));
                assert!(a == b, "{name}: {f} differs between 1 and 2 threads");
            }
            let record = std::fs::read_to_string(outs[0].join("run.toml")).unwrap();
            let k = yawdyn::simd::Kernel::Auto.name();
            assert!(
                record.contains(&format!("kernel = \"{k}\"")),
                "{name}: run.toml does not name kernel {k}:\n{record}"
            );
            let summary = std::fs::read_to_string(outs[0].join("summary.csv")).unwrap();
            assert_eq!(summary.lines().count(), 1 + 200);
        }
    }

    #[test]
    fn summary_line_unless_quiet() {
        let dir = tempfile::tempdir().unwrap();
        let cfg = write(dir.path(), "small.toml", SMALL);
        let out = yawdyn()
            .arg("sweep")
            .arg(&cfg)
            .arg("--out")
            .arg(dir.path().join("o"))
            .output()
            .unwrap();
        assert!(out.status.success());
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains("sweep: omega over 13 points"), "{err}");
        assert!(err.contains("26 points"), "{err}");
    }

    #[test]
    fn a_diverging_point_is_a_row_and_the_run_succeeds() {
        let dir = tempfile::tempdir().unwrap();
        let text = SMALL
            .replace("F = 0.5", "F = 5.0")
            .replace(
                "range = [0.3, 1.9]\npoints = 13",
                "parameter = \"alpha2\"\nvalues = [-0.5, 0.5]",
            )
            .replace("mode = \"both\"", "mode = \"forward\"")
            + "[forcing]\nomega = 1.0\n";
        let cfg = write(dir.path(), "div.toml", &text);
        let out = dir.path().join("o");
        yawdyn()
            .arg("sweep")
            .arg(&cfg)
            .arg("--out")
            .arg(&out)
            .arg("-q")
            .assert()
            .success();
        let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
        let rows: Vec<&str> = summary.lines().collect();
        assert_eq!(rows.len(), 3);
        assert!(
            rows[1].contains(",diverged,trajectory diverged at t = "),
            "{}",
            rows[1]
        );
        assert!(rows[2].contains(",ok,"), "{}", rows[2]);
        let record = std::fs::read_to_string(out.join("run.toml")).unwrap();
        assert!(record.contains("diverged = 1"), "{record}");
    }

    #[test]
    fn bad_input_exits_with_2_before_any_work() {
        let dir = tempfile::tempdir().unwrap();
        let cases: Vec<(&str, String, &str)> = vec![
            (
                "zero points",
                SMALL.replace("points = 13", "points = 0"),
                "sweep.points",
            ),
            (
                "negative points",
                SMALL.replace("points = 13", "points = -3"),
                "sweep.points",
            ),
            (
                "inverted",
                SMALL.replace("[0.3, 1.9]", "[1.9, 0.3]"),
                "inverted",
            ),
            ("empty", SMALL.replace("[0.3, 1.9]", "[0.3, 0.3]"), "empty"),
            (
                "unknown parameter",
                SMALL.replace("[sweep]\n", "[sweep]\nparameter = \"beta\"\n"),
                "unknown sweep parameter",
            ),
            (
                "ship parameter on Eq 17",
                SMALL.replace("[sweep]\n", "[sweep]\nparameter = \"kp\"\n"),
                "ship-derived",
            ),
            (
                "no transient",
                SMALL.replace("transient_periods = 40", "transient_periods = 0"),
                "sweep.transient_periods",
            ),
            (
                "no record",
                SMALL.replace("record_periods = 16", "record_periods = 0"),
                "sweep.record_periods",
            ),
            (
                "misspelled key",
                SMALL.replace("p_max = 8", "pmax = 8"),
                "unknown field `pmax`",
            ),
            (
                "no sweep table",
                SMALL[..SMALL.find("[sweep]").unwrap()].to_string(),
                "[sweep]",
            ),
        ];
        for (what, text, msg) in cases {
            let cfg = write(dir.path(), "bad.toml", &text);
            let out = dir.path().join("never");
            let o = yawdyn()
                .arg("sweep")
                .arg(&cfg)
                .arg("--out")
                .arg(&out)
                .output()
                .unwrap();
            assert_eq!(o.status.code(), Some(2), "{what}");
            let err = String::from_utf8_lossy(&o.stderr);
            assert!(err.contains(msg), "{what}: {err}");
            assert!(err.contains("bad.toml"), "{what}: {err}");
            assert!(!out.exists(), "{what}: nothing is written");
        }
        // An output directory that cannot be created (a regular file is in the way).
        let cfg = write(dir.path(), "ok.toml", SMALL);
        let blocker = write(dir.path(), "file", "");
        let o = yawdyn()
            .arg("sweep")
            .arg(&cfg)
            .arg("--out")
            .arg(blocker.join("sub"))
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains("cannot write"));
        // A missing config file.
        yawdyn()
            .arg("sweep")
            .arg(dir.path().join("missing.toml"))
            .assert()
            .code(2);
    }
}
