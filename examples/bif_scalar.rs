//! Workload BIF on the scalar path: `yawdyn::integrate`'s generic steppers (the ones `simulate`,
//! the follow modes, shooting and DOP853 sweeps use), one grid point after the other on one
//! thread, as Boost.Odeint's program in `benches/peers/bif_odeint.cpp` does, so that the two
//! compare per step.
//!
//! ```text
//! cargo build --release --example bif_scalar
//! target/release/examples/bif_scalar --variant A --n 100 --dump p18.txt
//! ```
//!
//! Variant B: [`Rk4`] with `h = T / steps` and an exact stroboscope ([`Sampler`]); variant A:
//! [`Dopri5`] at `rtol = atol = tol` with the same stroboscope (every `t_n` a step end, as the
//! sweeps do). Prints one `RESULT tool=yawdyn-scalar ...` line (process CPU seconds of the
//! integration, `std::time` fallback) and, with `--dump FILE`, the Poincaré points `y y'` of the
//! grid point nearest Ω = 1.8 (`--omega`). `--per-stage` hides Eq 17's time term from the
//! steppers ([`OdeSystem::time_term`]), so that they take a cosine at every stage as before
//! (the same bits, more cosines): the before/after comparison in one binary.

use std::hint::black_box;
use std::time::Instant;
use yawdyn::integrate::{
    AdaptiveOptions, Dopri5, DriveOptions, OdeSystem, Rk4, Sampler, State, Stepper, integrate,
};
use yawdyn::models::{Duffing, DuffingParams, Forced};

fn usage() -> ! {
    eprintln!(
        "usage: bif_scalar [--variant A|B] [--n N] [--transient P] [--record P] [--steps S]\n\
         \x20                 [--tol TOL] [--omega W] [--dump FILE] [--per-stage]"
    );
    std::process::exit(2)
}

/// CPU time of this process (all threads) in ns, from `/proc/self/schedstat`-like task files.
fn cpu_ns() -> Option<u64> {
    let mut total = 0u64;
    for e in std::fs::read_dir("/proc/self/task").ok()? {
        let s = std::fs::read_to_string(e.ok()?.path().join("schedstat")).ok()?;
        total += s.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(total)
}

/// Eq 17 through `rhs` only: the default time term, so a cosine at every stage.
struct PerStage(Duffing);

impl OdeSystem<2> for PerStage {
    #[inline(always)]
    fn rhs(&self, t: f64, x: &State<2>) -> State<2> {
        self.0.rhs(t, x)
    }
}

/// Integrates one grid point from rest and returns its recorded Poincaré points and steps.
fn run_point<S: OdeSystem<2>, St: Stepper<2>>(
    sys: &S,
    period: f64,
    st: &mut St,
    transient: usize,
    record: usize,
) -> (Vec<(f64, State<2>)>, u64) {
    let mut s = Sampler::new((transient + 1) as f64 * period, period, record);
    let t_end = (transient + record) as f64 * period;
    let (_, stats) = integrate(
        sys,
        st,
        0.0,
        &State::<2>::zeros(),
        t_end,
        &mut s,
        &DriveOptions::default(),
    )
    .unwrap_or_else(|e| {
        eprintln!("error at T = {period}: {e}");
        std::process::exit(2)
    });
    (s.samples, stats.accepted)
}

fn main() {
    let mut variant = "B".to_string();
    let (mut n, mut transient, mut record, mut steps) = (1000usize, 500usize, 200usize, 200u32);
    let (mut tol, mut omega_dump) = (1e-9f64, 1.8f64);
    let mut dump: Option<String> = None;
    let mut per_stage = false;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().unwrap_or_else(|| usage());
        match a.as_str() {
            "--variant" => variant = val().to_uppercase(),
            "--n" => n = val().parse().unwrap_or_else(|_| usage()),
            "--transient" => transient = val().parse().unwrap_or_else(|_| usage()),
            "--record" => record = val().parse().unwrap_or_else(|_| usage()),
            "--steps" => steps = val().parse().unwrap_or_else(|_| usage()),
            "--tol" => tol = val().parse().unwrap_or_else(|_| usage()),
            "--omega" => omega_dump = val().parse().unwrap_or_else(|_| usage()),
            "--dump" => dump = Some(val()),
            "--per-stage" => per_stage = true,
            _ => usage(),
        }
    }
    if n < 1 || steps < 1 || record < 1 || !(variant == "A" || variant == "B") {
        usage();
    }
    let p = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    };
    let omegas: Vec<f64> = if n == 1 {
        vec![omega_dump]
    } else {
        (0..n)
            .map(|i| 0.2 + 1.8 * i as f64 / (n - 1) as f64)
            .collect()
    };
    let idump = (0..n)
        .min_by(|&a, &b| {
            (omegas[a] - omega_dump)
                .abs()
                .total_cmp(&(omegas[b] - omega_dump).abs())
        })
        .unwrap();
    let opts = AdaptiveOptions {
        rtol: tol,
        atol: tol,
        ..Default::default()
    };
    let (c0, w0) = (cpu_ns(), Instant::now());
    let mut total_steps = 0u64;
    let mut sink = 0.0;
    let mut dumped = Vec::new();
    for (i, &w) in omegas.iter().enumerate() {
        let sys = Duffing::new(p, w);
        let period = sys.forcing_period();
        let (pts, accepted) = match (variant == "B", per_stage) {
            (true, false) => {
                let mut st = Rk4::new(period / steps as f64).unwrap();
                run_point(black_box(&sys), period, &mut st, transient, record)
            }
            (true, true) => {
                let mut st = Rk4::new(period / steps as f64).unwrap();
                let sys = PerStage(sys);
                run_point(black_box(&sys), period, &mut st, transient, record)
            }
            (false, false) => {
                let mut st = Dopri5::new(opts).unwrap();
                run_point(black_box(&sys), period, &mut st, transient, record)
            }
            (false, true) => {
                let mut st = Dopri5::new(opts).unwrap();
                let sys = PerStage(sys);
                run_point(black_box(&sys), period, &mut st, transient, record)
            }
        };
        total_steps += accepted;
        sink += pts.last().map_or(0.0, |(_, x)| x[0]);
        if i == idump {
            dumped = pts;
        }
    }
    let wall = w0.elapsed().as_secs_f64();
    let cpu = match (c0, cpu_ns()) {
        (Some(a), Some(b)) => (b - a) as f64 * 1e-9,
        _ => wall,
    };
    let method = if variant == "B" { "rk4" } else { "dopri5" };
    println!(
        "RESULT tool=yawdyn-scalar variant={variant} method={method} per_stage={per_stage} n={n} \
         threads=1 steps={total_steps} cpu_s={cpu:.4} wall_s={wall:.4} ns_per_step={:.3} sink={sink:.6}",
        cpu * 1e9 / total_steps.max(1) as f64
    );
    if let Some(path) = dump {
        let text: String = dumped
            .iter()
            .map(|(_, x)| format!("{:.17e} {:.17e}\n", x[0], x[1]))
            .collect();
        std::fs::write(&path, text).unwrap_or_else(|e| {
            eprintln!("error: cannot write {path}: {e}");
            std::process::exit(2)
        });
    }
}
