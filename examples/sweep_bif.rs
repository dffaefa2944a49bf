//! The standard workload BIF: Eq 17 with γ 0.05, α1 0.1, α2 0.5, Δ 0.01, F 0.5, N Ω values
//! in [0.2, 2.0], from rest, 500 transient + 200 recorded periods, independent points.
//!
//! - variant B (default): RK4 with 200 steps per forcing period, the lane-batched fast path
//!   ([`ReferenceRk4`]);
//! - variant A: Dormand–Prince 5(4), rtol = atol = 1e-9, through the generic driver.
//!
//! `cargo run --release --example sweep_bif -- [N] [b|a]`; prints wall time, steps and
//! ns per step. For CPU seconds run it under `time` (user + sys), e.g.
//! `RAYON_NUM_THREADS=1 /usr/bin/time -f "%U s user" target/release/examples/sweep_bif 1000`.

use std::time::Instant;
use yawdyn::integrate::{AdaptiveOptions, Dopri5};
use yawdyn::models::{Duffing, DuffingParams};
use yawdyn::sweep::{
    BatchSolver, Grid, Mode, ReferenceRk4, StepperSolver, SweepOptions, SweepParameter, run,
};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map_or(1000, |s| s.parse().expect("N"));
    let variant = args.next().unwrap_or_else(|| "b".into());
    let p = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    };
    match variant.as_str() {
        "b" => bif(
            n,
            "B (rk4, 200 steps/period)",
            p,
            &ReferenceRk4::new(200).expect("steps"),
        ),
        "a" => {
            let opts = AdaptiveOptions {
                rtol: 1e-9,
                atol: 1e-9,
                ..AdaptiveOptions::default()
            };
            let solver = StepperSolver::new("dopri5", move |_: &Duffing| Dopri5::new(opts));
            bif(n, "A (dopri5, rtol = atol = 1e-9)", p, &solver)
        }
        v => panic!("unknown variant {v:?}: use b or a"),
    }
}

fn bif<P: BatchSolver<Duffing>>(n: usize, name: &str, p: DuffingParams, solver: &P) {
    let make = SweepParameter::Omega
        .duffing_factory(p, 1.0)
        .expect("Eq 17 parameter");
    let grid = Grid::range(0.2, 2.0, n).expect("grid");
    let opts = SweepOptions {
        mode: Mode::Independent,
        ..SweepOptions::default()
    };
    let t0 = Instant::now();
    let r = run(&grid, &make, solver, &opts, &|_| {});
    let wall = t0.elapsed().as_secs_f64();
    let s = r.totals();
    let threads = rayon::current_num_threads();
    println!(
        "BIF variant {name}: N = {n}, {threads} threads: {wall:.3} s wall, {} accepted + {} \
         rejected steps, {} RHS evaluations, {:.2} ns/step (wall x threads / accepted steps), {} \
         failures",
        s.accepted,
        s.rejected,
        s.rhs_evals,
        wall * threads as f64 * 1e9 / s.accepted as f64,
        r.failures()
    );
}
