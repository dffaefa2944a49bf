//! The standard workload BIF (issue 3): Eq 17 with γ 0.05, α1 0.1, α2 0.5, Δ 0.01, F 0.5,
//! Ω in [0.2, 2.0], from rest, 500 transient + 200 recorded periods.
//!
//! - `bif_b/N=8`: variant B (RK4, 200 steps per forcing period, the lane-batched fast path)
//!   with a small N that CI can afford; the throughput is in RK4 steps, so criterion's
//!   "elem/s" is steps per second (ns per step = 1e9 / that).
//! - `bif_a/N=2`: variant A (Dormand–Prince 5(4), rtol = atol = 1e-9, through the generic
//!   driver and observers); the throughput is an estimate fixed in the code (the accepted steps
//!   of these two points, counted once before timing), so "elem/s" is again steps per second.
//! - `point/*`: one point (Ω = 1.1): the fast path on a single lane, a batch of
//!   `ReferenceRk4::LANES` points, and the same RK4 through the generic `integrate` driver.
//!
//! - `output/*` (issue 16): the sweep's outputs of fig6b's 1000 points (computed once, outside
//!   the timed closures): `poincare_csv` and `summary_csv` (the tables, formatted in parallel
//!   chunks), `partial_then_final` (every point streamed to the `.partial` files as a sweep
//!   does, then the final files renamed into place), `figures` (`bifurcation.png` and
//!   `amplitude.png`); "elem/s" is Poincaré rows per second.
//!
//! The full N = 1000 variant B: `cargo run --release --example sweep_bif -- 1000` (run it
//! under `time` for CPU seconds); end to end, `yawdyn sweep configs/paper/fig6b.toml`.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use yawdyn::integrate::{AdaptiveOptions, Dopri5, State};
use yawdyn::models::{Duffing, DuffingParams};
use yawdyn::sweep::{
    BatchSolver, Grid, Mode, PointOptions, ReferenceRk4, StepperSolver, SweepOptions,
    SweepParameter, rk4_aligned, run,
};

const BIF: DuffingParams = DuffingParams {
    gamma: 0.05,
    alpha1: 0.1,
    alpha2: 0.5,
    delta: 0.01,
    forcing: 0.5,
};
const STEPS: usize = 200;
const PERIODS: u64 = 700;

fn bif_b(c: &mut Criterion) {
    let mut g = c.benchmark_group("bif_b");
    g.sample_size(10);
    let n = 8;
    g.throughput(Throughput::Elements(n as u64 * PERIODS * STEPS as u64));
    let grid = Grid::range(0.2, 2.0, n).unwrap();
    let make = SweepParameter::Omega.duffing_factory(BIF, 1.0).unwrap();
    let solver = ReferenceRk4::new(STEPS).unwrap();
    let opts = SweepOptions {
        mode: Mode::Independent,
        ..SweepOptions::default()
    };
    g.bench_function("N=8", |b| {
        b.iter(|| black_box(run(black_box(&grid), &make, &solver, &opts, &|_| {})))
    });
    g.finish();
}

fn bif_a(c: &mut Criterion) {
    let mut g = c.benchmark_group("bif_a");
    g.sample_size(10);
    let grid = Grid::range(0.2, 2.0, 2).unwrap();
    let make = SweepParameter::Omega.duffing_factory(BIF, 1.0).unwrap();
    let adaptive = AdaptiveOptions {
        rtol: 1e-9,
        atol: 1e-9,
        ..AdaptiveOptions::default()
    };
    let solver = StepperSolver::new("dopri5", move |_: &Duffing| Dopri5::new(adaptive));
    let opts = SweepOptions {
        mode: Mode::Independent,
        ..SweepOptions::default()
    };
    // Count the steps once (setup, outside the timed closure).
    let steps = run(&grid, &make, &solver, &opts, &|_| {}).totals().accepted;
    g.throughput(Throughput::Elements(steps));
    g.bench_function("N=2", |b| {
        b.iter(|| black_box(run(black_box(&grid), &make, &solver, &opts, &|_| {})))
    });
    g.finish();
}

fn point(c: &mut Criterion) {
    let mut g = c.benchmark_group("point");
    g.sample_size(10);
    let opts = PointOptions::default();
    let x0 = State::<2>::zeros();
    let m = Duffing::new(BIF, 1.1);
    let fast = ReferenceRk4::new(STEPS).unwrap();
    let steps = PERIODS * STEPS as u64;
    g.throughput(Throughput::Elements(steps));
    g.bench_function("forced_rk4_1_lane", |b| {
        b.iter(|| black_box(fast.solve_point(black_box(&m), &x0, &opts)))
    });
    let models: Vec<Duffing> = (0..ReferenceRk4::LANES)
        .map(|i| Duffing::new(BIF, 1.1 + 0.01 * i as f64))
        .collect();
    g.throughput(Throughput::Elements(steps * models.len() as u64));
    g.bench_function("forced_rk4_batch", |b| {
        b.iter(|| black_box(fast.solve(black_box(&models), &x0, &opts)))
    });
    let generic = rk4_aligned::<Duffing>(STEPS);
    g.throughput(Throughput::Elements(steps));
    g.bench_function("rk4_generic_driver", |b| {
        b.iter(|| black_box(generic.solve_point(black_box(&m), &x0, &opts)))
    });
    g.finish();
}

fn output(c: &mut Criterion) {
    use yawdyn::output::sweep::{
        PartialWriter, PoincareClock, PoincareRows, poincare_table, summary_csv,
    };
    let spec = yawdyn::config::load(
        std::path::Path::new("configs/paper/fig6b.toml"),
        yawdyn::config::Command::Sweep,
    )
    .unwrap();
    let yawdyn::config::Task::Sweep { run, sweep } = &spec.task else {
        panic!("fig6b.toml is a sweep config")
    };
    let result = yawdyn::run::run_config(run, sweep, &|_| {}).unwrap();
    let clock = PoincareClock {
        first_period: sweep.point.transient_periods,
        omega: None,
    };
    let rows: usize = result
        .points
        .iter()
        .map(|p| p.result.outcome.as_ref().map_or(0, |r| r.poincare.len()))
        .sum();
    let mut g = c.benchmark_group("output");
    g.sample_size(10);
    g.throughput(Throughput::Elements(rows as u64));
    g.bench_function("poincare_csv", |b| {
        b.iter(|| black_box(poincare_table(&result, &clock, PoincareRows::All)))
    });
    g.bench_function("poincare_csv_distinct", |b| {
        b.iter(|| black_box(poincare_table(&result, &clock, PoincareRows::Distinct)))
    });
    g.bench_function("summary_csv", |b| {
        b.iter(|| black_box(summary_csv(&result)))
    });
    let dir = tempfile::tempdir().unwrap();
    g.bench_function("partial_then_final", |b| {
        b.iter(|| {
            let w = PartialWriter::create(dir.path(), clock).unwrap();
            for p in &result.points {
                w.record(p);
            }
            w.finish(&result).unwrap()
        })
    });
    #[cfg(feature = "plot")]
    {
        let opts = yawdyn::figures::sweep::PlotOptions::default();
        g.bench_function("figures", |b| {
            b.iter(|| yawdyn::figures::sweep::draw_all(dir.path(), "png", &result, &opts).unwrap())
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: they need a registered font (plotters without system fonts) and CI time.
    config = Criterion::default().without_plots();
    targets = bif_b, bif_a, point, output
}
criterion_main!(benches);
