//! The standard workload BIF, variant B: Eq 17 with γ 0.05, α1 0.1, α2 0.5, Δ 0.01, F 0.5,
//! N Ω values in [0.2, 2.0], from rest, 500 transient + 200 recorded periods, RK4 with 200
//! steps per forcing period (the fast path, [`ForcedRk4`]).
//!
//! `cargo run --release --example sweep_bif -- [N] [steps]`; prints wall time, steps and
//! ns per step. For CPU seconds run it under `time` (user + sys).

use std::time::Instant;
use yawdyn::models::DuffingParams;
use yawdyn::sweep::{ForcedRk4, Grid, Mode, SweepOptions, SweepParameter, run};

fn main() {
    let mut args = std::env::args().skip(1);
    let n: usize = args.next().map_or(1000, |s| s.parse().expect("N"));
    let steps: usize = args.next().map_or(200, |s| s.parse().expect("steps"));
    let p = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    };
    let make = SweepParameter::Omega
        .duffing_factory(p, 1.0)
        .expect("Eq 17 parameter");
    let grid = Grid::range(0.2, 2.0, n).expect("grid");
    let opts = SweepOptions {
        mode: Mode::Independent,
        ..SweepOptions::default()
    };
    let solver = ForcedRk4::new(steps).expect("steps");
    let t0 = Instant::now();
    let r = run(&grid, &make, &solver, &opts, &|_| {});
    let wall = t0.elapsed().as_secs_f64();
    let s = r.totals();
    let threads = rayon::current_num_threads();
    println!(
        "BIF variant B: N = {n}, {steps} steps/period, {threads} threads: {wall:.3} s wall, {} steps, \
         {} RHS evaluations, {:.2} ns/step (wall x threads / steps), {} failures",
        s.accepted,
        s.rhs_evals,
        wall * threads as f64 * 1e9 / s.accepted as f64,
        r.failures()
    );
}
