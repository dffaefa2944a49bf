//! Workload BIF on the lane-batched kernels of `yawdyn::simd`, for benchmarks.
//!
//! Eq 17 with γ 0.05, α1 0.1, α2 0.5, Δ 0.01, F 0.5; `N` values Ω_i = 0.2 + 1.8 i/(N−1); from
//! rest; 500 transient + 200 recorded periods. Variant B: RK4 with 200 steps per period;
//! variant A: Dormand–Prince 5(4), rtol = atol = 1e-9.
//!
//! ```text
//! cargo build --release --example bif
//! RAYON_NUM_THREADS=1 target/release/examples/bif --variant B --n 1000 --dump p18.txt
//! ```
//!
//! Prints one `RESULT key=value ...` line (CPU seconds of all threads during the sweep, from
//! `/proc/self/task/*/schedstat`; wall seconds; steps; ns per step) and, with `--dump FILE`,
//! writes the Poincaré points `y y'` of the grid point nearest Ω = 1.8 (`--omega` to change).
//! `--no-range` skips the location of the extrema of `y` (the amplitude).

use std::time::Instant;
use yawdyn::models::{Duffing, DuffingParams};
use yawdyn::simd::{Dp5Options, Kernel, Rk4Options, sweep_dp5_with, sweep_rk4_with};
use yawdyn::sweep::PointResult;

fn usage() -> ! {
    eprintln!(
        "usage: bif [--variant A|B] [--n N] [--kernel auto|avx512|avx2|sse2|portable|scalar|scalar-fma]\n\
         \x20          [--transient P] [--record P] [--steps S] [--tol TOL] [--repeat R]\n\
         \x20          [--omega W] [--dump FILE] [--no-range]"
    );
    std::process::exit(2)
}

/// CPU nanoseconds used so far by all threads of this process (Linux), if readable.
fn cpu_ns() -> Option<u64> {
    let mut total = 0u64;
    for e in std::fs::read_dir("/proc/self/task").ok()? {
        let p = e.ok()?.path().join("schedstat");
        let s = std::fs::read_to_string(p).ok()?;
        total += s.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(total)
}

fn main() {
    let mut variant = "B".to_string();
    let mut n = 1000usize;
    let mut kernel = Kernel::Auto;
    let (mut transient, mut record, mut steps, mut tol) = (500u32, 200u32, 200u32, 1e-9f64);
    let mut repeat = 1usize;
    let mut omega_dump = 1.8f64;
    let mut dump: Option<String> = None;
    let mut track_range = true;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut val = || args.next().unwrap_or_else(|| usage());
        match a.as_str() {
            "--variant" => variant = val().to_uppercase(),
            "--n" => n = val().parse().unwrap_or_else(|_| usage()),
            "--kernel" => {
                kernel = match val().as_str() {
                    "auto" => Kernel::Auto,
                    "avx512" => Kernel::Avx512,
                    "avx2" => Kernel::Avx2,
                    "sse2" => Kernel::Sse2,
                    "portable" => Kernel::Portable,
                    "scalar" => Kernel::Scalar,
                    "scalar-fma" => Kernel::ScalarFma,
                    _ => usage(),
                }
            }
            "--transient" => transient = val().parse().unwrap_or_else(|_| usage()),
            "--record" => record = val().parse().unwrap_or_else(|_| usage()),
            "--steps" => steps = val().parse().unwrap_or_else(|_| usage()),
            "--tol" => tol = val().parse().unwrap_or_else(|_| usage()),
            "--repeat" => repeat = val().parse().unwrap_or_else(|_| usage()),
            "--omega" => omega_dump = val().parse().unwrap_or_else(|_| usage()),
            "--dump" => dump = Some(val()),
            "--no-range" => track_range = false,
            _ => usage(),
        }
    }
    if n < 1 || repeat < 1 || !(variant == "A" || variant == "B") {
        usage();
    }
    let p = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    };
    let points: Vec<Duffing> = if n == 1 {
        vec![Duffing::new(p, omega_dump)]
    } else {
        (0..n)
            .map(|i| Duffing::new(p, 0.2 + 1.8 * i as f64 / (n - 1) as f64))
            .collect()
    };
    let mut out = vec![PointResult::default(); n];
    let mut best: Option<(f64, f64)> = None;
    let mut name = "";
    for _ in 0..repeat {
        let (c0, w0) = (cpu_ns(), Instant::now());
        let info = if variant == "B" {
            let o = Rk4Options {
                steps_per_period: steps,
                transient,
                record,
                track_range,
                ..Rk4Options::default()
            };
            sweep_rk4_with(kernel, &points, [0.0, 0.0], &o, &mut out)
        } else {
            let mut o = Dp5Options {
                transient,
                record,
                track_range,
                ..Dp5Options::default()
            };
            o.tol.rtol = tol;
            o.tol.atol = tol;
            sweep_dp5_with(kernel, &points, [0.0, 0.0], &o, &mut out)
        };
        let wall = w0.elapsed().as_secs_f64();
        let info = info.unwrap_or_else(|e| {
            eprintln!("error: {e}");
            std::process::exit(2)
        });
        name = info.name;
        let cpu = match (c0, cpu_ns()) {
            (Some(a), Some(b)) => (b - a) as f64 * 1e-9,
            _ => wall,
        };
        best = Some(match best {
            Some((c, w)) if c <= cpu => (c, w),
            _ => (cpu, wall),
        });
    }
    let (cpu, wall) = best.unwrap();
    let steps_total: u64 = out.iter().map(|r| r.stats.accepted).sum();
    let attempts: u64 = out
        .iter()
        .map(|r| r.stats.accepted + r.stats.rejected)
        .sum();
    let rhs: u64 = out.iter().map(|r| r.stats.rhs_evals).sum();
    let failed = out.iter().filter(|r| r.outcome.is_err()).count();
    println!(
        "RESULT tool=yawdyn variant={variant} kernel={name} range={track_range} n={n} threads={} \
         steps={steps_total} attempts={attempts} rhs={rhs} failed={failed} cpu_s={cpu:.4} \
         wall_s={wall:.4} ns_per_step={:.3}",
        rayon::current_num_threads(),
        cpu * 1e9 / steps_total.max(1) as f64
    );
    if let Some(path) = dump {
        let i = (0..n)
            .min_by(|&a, &b| {
                let da = (points[a].omega - omega_dump).abs();
                let db = (points[b].omega - omega_dump).abs();
                da.total_cmp(&db)
            })
            .unwrap();
        let samples = match &out[i].outcome {
            Ok(resp) => resp.poincare.as_slice(),
            Err(_) => &[],
        };
        let text: String = samples
            .iter()
            .map(|x| format!("{:.17e} {:.17e}\n", x[0], x[1]))
            .collect();
        std::fs::write(&path, text).unwrap_or_else(|e| {
            eprintln!("error: cannot write {path}: {e}");
            std::process::exit(2)
        });
    }
}
