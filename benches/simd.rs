//! Criterion benches of the lane-batched kernels (`yawdyn::simd`): a shortened workload BIF
//! (Eq 17, γ 0.05, α1 0.1, α2 0.5, Δ 0.01, F 0.5, Ω over [0.2, 2.0], from rest) on every kernel
//! this CPU supports. Throughput is in integration steps. Short groups, so CI can afford them;
//! the full workload and the comparison with Boost.Odeint and scipy are in benches/peers/run.sh.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use yawdyn::models::{Duffing, DuffingParams};
use yawdyn::simd::{Dp5Options, Kernel, Rk4Options, sweep_dp5_with, sweep_rk4_with};
use yawdyn::sweep::PointResult;

fn points(n: usize) -> Vec<Duffing> {
    let p = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    };
    (0..n)
        .map(|i| Duffing::new(p, 0.2 + 1.8 * i as f64 / (n - 1) as f64))
        .collect()
}

fn one_thread() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
}

fn rk4(c: &mut Criterion) {
    let pts = points(80);
    let opts = Rk4Options {
        transient: 20,
        record: 10,
        ..Rk4Options::default()
    };
    let pool = one_thread();
    let mut g = c.benchmark_group("simd_rk4_bif_80x30periods");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(80 * 30 * 200));
    for k in Kernel::available() {
        let mut out = vec![PointResult::default(); pts.len()];
        g.bench_with_input(BenchmarkId::from_parameter(k.name()), &k, |b, &k| {
            b.iter(|| {
                pool.install(|| sweep_rk4_with(k, black_box(&pts), [0.0, 0.0], &opts, &mut out))
                    .unwrap()
            })
        });
    }
    g.finish();
}

/// The RK4 kernel with the Lyapunov observer (tangent dynamics in the lanes, QR per period) on
/// the workload of [`rk4`], beside the plain kernel (issue 11's bound: at most 2.5x per step).
fn rk4_lyapunov(c: &mut Criterion) {
    let pts = points(80);
    let opts = Rk4Options {
        transient: 20,
        record: 10,
        lyapunov: Some(yawdyn::lyapunov::LyapunovOptions {
            qr_per_period: 1,
            blocks: 5,
            align_periods: None,
        }),
        ..Rk4Options::default()
    };
    let pool = one_thread();
    let mut g = c.benchmark_group("simd_rk4_lyapunov_bif_80x30periods");
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(80 * 30 * 200));
    for k in Kernel::available() {
        let mut out = vec![PointResult::default(); pts.len()];
        g.bench_with_input(BenchmarkId::from_parameter(k.name()), &k, |b, &k| {
            b.iter(|| {
                pool.install(|| sweep_rk4_with(k, black_box(&pts), [0.0, 0.0], &opts, &mut out))
                    .unwrap()
            })
        });
    }
    g.finish();
}

fn dp5(c: &mut Criterion) {
    dp5_group(c, "simd_dp5_bif_256x6periods", None);
}

/// The DP5 kernel with the Lyapunov observer in the lanes on the workload of [`dp5`] (the same
/// steps: the step size is the state's), beside the plain kernel (issue 11's bound: 2.5x).
fn dp5_lyapunov(c: &mut Criterion) {
    let l = yawdyn::lyapunov::LyapunovOptions {
        qr_per_period: 1,
        blocks: 2,
        align_periods: None,
    };
    dp5_group(c, "simd_dp5_lyapunov_bif_256x6periods", Some(l));
}

fn dp5_group(c: &mut Criterion, name: &str, lyapunov: Option<yawdyn::lyapunov::LyapunovOptions>) {
    // Enough points per lane that the refill keeps the lanes busy (with one point per lane
    // the slowest, low-Ω lanes would dominate).
    let pts = points(256);
    let mut opts = Dp5Options {
        transient: 4,
        record: 2,
        lyapunov,
        ..Dp5Options::default()
    };
    opts.tol.rtol = 1e-9;
    opts.tol.atol = 1e-9;
    let pool = one_thread();
    // Steps of this workload (the same on every kernel).
    let mut out = vec![PointResult::default(); pts.len()];
    sweep_dp5_with(Kernel::Scalar, &pts, [0.0, 0.0], &opts, &mut out).unwrap();
    let steps: u64 = out.iter().map(|r| r.stats.accepted).sum();
    let mut g = c.benchmark_group(name);
    g.sample_size(10)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    g.throughput(Throughput::Elements(steps));
    for k in Kernel::available() {
        g.bench_with_input(BenchmarkId::from_parameter(k.name()), &k, |b, &k| {
            b.iter(|| {
                pool.install(|| sweep_dp5_with(k, black_box(&pts), [0.0, 0.0], &opts, &mut out))
                    .unwrap()
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // No HTML plots: they need a registered font (plotters without system fonts) and CI time.
    config = Criterion::default().without_plots();
    targets = rk4, rk4_lyapunov, dp5, dp5_lyapunov
}
criterion_main!(benches);
