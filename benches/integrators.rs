//! Cost of the integrators on Eq 17 (the `reference::duffing_eq17` case: γ 0.05, α1 0.1,
//! α2 0.5, Δ 0.01, F 0.5, Ω 1.8).
//!
//! - `step/*`: one accepted step (rejected attempts included), on the attractor; ns per step.
//! - `period/*`: ten forcing periods with a stroboscope, at settings that give about 1e-10
//!   accuracy on the Poincaré points (see `tests/cli/integrators.rs`); the work per accuracy.
//!
//! Short enough for CI: `cargo bench --bench integrators` takes well under a minute.

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use std::time::Duration;
use yawdyn::integrate::{
    AdaptiveOptions, Dop853, Dopri5, DriveOptions, NoObserver, Rk4, Sampler, State, Stepper,
    integrate,
};
use yawdyn::models::reference::duffing_eq17;
use yawdyn::models::{Duffing, Forced};

fn tol(t: f64) -> AdaptiveOptions {
    AdaptiveOptions {
        rtol: t,
        atol: t,
        ..Default::default()
    }
}

/// A state on the attractor: 40 periods from rest with a tight DOP853.
fn on_attractor(sys: &Duffing) -> State<2> {
    let mut st = Dop853::new(tol(1e-12)).unwrap();
    let t_end = 40.0 * sys.forcing_period();
    let x0 = State::<2>::zeros();
    integrate(
        sys,
        &mut st,
        0.0,
        &x0,
        t_end,
        &mut NoObserver,
        &DriveOptions::default(),
    )
    .unwrap();
    *st.x()
}

fn bench_step<St: Stepper<2>>(c: &mut Criterion, label: &str, mut st: St) {
    let sys = duffing_eq17();
    let x0 = on_attractor(&sys);
    st.init(&sys, 0.0, &x0);
    let mut g = c.benchmark_group("step");
    g.sample_size(30)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    g.bench_function(label, |b| {
        b.iter(|| {
            st.step(black_box(&sys), f64::INFINITY).unwrap();
            black_box(st.x()[0])
        })
    });
    g.finish();
    let s = st.stats();
    eprintln!(
        "step/{label}: {:.2} RHS evaluations and {:.4} rejections per accepted step",
        s.rhs_evals as f64 / s.accepted as f64,
        s.rejected as f64 / s.accepted as f64
    );
}

fn bench_periods<St: Stepper<2>>(c: &mut Criterion, label: &str, mut st: St) {
    let sys = duffing_eq17();
    let x0 = on_attractor(&sys);
    let period = sys.forcing_period();
    let mut g = c.benchmark_group("period");
    g.sample_size(20)
        .warm_up_time(Duration::from_millis(300))
        .measurement_time(Duration::from_secs(2));
    g.bench_function(label, |b| {
        b.iter_batched(
            || Sampler::new(period, period, 10),
            |mut s| {
                integrate(
                    black_box(&sys),
                    &mut st,
                    0.0,
                    &x0,
                    10.0 * period,
                    &mut s,
                    &DriveOptions::default(),
                )
                .unwrap();
                black_box(s.samples.len())
            },
            BatchSize::SmallInput,
        )
    });
    g.finish();
    eprintln!("period/{label}: per 10 periods {}", st.stats());
}

fn integrators(c: &mut Criterion) {
    let period = duffing_eq17().forcing_period();
    bench_step(c, "rk4", Rk4::new(period / 200.0).unwrap());
    bench_step(c, "dopri5", Dopri5::new(tol(1e-10)).unwrap());
    bench_step(c, "dop853", Dop853::new(tol(1e-10)).unwrap());
    bench_step(
        c,
        "dop853_nodense",
        Dop853::with_dense_output(tol(1e-10), false).unwrap(),
    );

    bench_periods(c, "rk4_h=T/200", Rk4::new(period / 200.0).unwrap());
    bench_periods(c, "dopri5_tol=1e-10", Dopri5::new(tol(1e-10)).unwrap());
    bench_periods(c, "dop853_tol=1e-10", Dop853::new(tol(1e-10)).unwrap());
    bench_periods(
        c,
        "dop853_nodense_tol=1e-10",
        Dop853::with_dense_output(tol(1e-10), false).unwrap(),
    );
}

criterion_group! {
    name = benches;
    // No HTML plots: they need a registered font (plotters without system fonts) and CI time.
    config = Criterion::default().without_plots();
    targets = integrators
}
criterion_main!(benches);
