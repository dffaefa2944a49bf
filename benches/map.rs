//! `yawdyn map` and `yawdyn basins` throughput (issue 12): map cells and basin states per
//! second, end to end through the library (config text -> validated spec -> `run_map` /
//! `run_basins`), on the default kernel of this CPU and all rayon threads.
//!
//! - `map/omega_F_32x16`: a 32 × 16 Ω × F map of Fig 6's model (γ 0.05, α1 0.1, α2 0.5,
//!   Δ 0.01), RK4 with 100 steps per period, 100 transient + 50 recorded periods, one initial
//!   state, λ1 per cell; criterion's "elem/s" is cells per second.
//! - `basins/fig6a_16x16`: 16 × 16 initial states at Ω = 1.2 of Fig 6(a) (F = 0.2), the same
//!   settings; "elem/s" is states per second (all in the kernel's lanes, several per call).
//!
//! The 10^6-cell end-to-end run: `yawdyn map configs/maps/scale/omega-F-1000.toml` (BENCHMARKS.md).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use std::path::Path;
use yawdyn::config::{self, Command, Task};

const FIG6: &str = "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\n\
                    F = 0.2\n[integrator]\nmethod = \"rk4\"\nsteps_per_period = 100\n";

fn map(c: &mut Criterion) {
    let text = format!(
        "{FIG6}[map]\nx = {{ parameter = \"omega\", range = [0.2, 2.0], points = 32 }}\n\
         y = {{ parameter = \"F\", range = [0.05, 0.6], points = 16 }}\n\
         transient_periods = 100\nrecord_periods = 50\np_max = 16\n"
    );
    let Task::Map { run, map } = config::load_str(Path::new("map.toml"), &text, Command::Map)
        .expect("a valid map")
        .task
    else {
        unreachable!("a map config")
    };
    let mut g = c.benchmark_group("map");
    g.sample_size(10);
    g.throughput(Throughput::Elements(map.cells() as u64));
    g.bench_function("omega_F_32x16", |b| {
        b.iter(|| {
            black_box(yawdyn::run::map::run_map(
                black_box(&run),
                &map,
                &|_, _| {},
                &|| {},
            ))
        })
    });
    g.finish();
}

fn basins(c: &mut Criterion) {
    let text = format!(
        "{FIG6}[forcing]\nomega = 1.2\n[basins]\ny0 = {{ range = [-3.0, 3.0], points = 16 }}\n\
         ydot0 = {{ range = [-3.0, 3.0], points = 16 }}\ntransient_periods = 100\n\
         record_periods = 50\np_max = 8\n"
    );
    let Task::Basins { run, basins } =
        config::load_str(Path::new("basins.toml"), &text, Command::Basins)
            .expect("a valid basins table")
            .task
    else {
        unreachable!("a basins config")
    };
    let mut g = c.benchmark_group("basins");
    g.sample_size(10);
    g.throughput(Throughput::Elements(basins.states.len() as u64));
    g.bench_function("fig6a_16x16", |b| {
        b.iter(|| {
            black_box(yawdyn::run::basins::run_basins(
                black_box(&run),
                &basins,
                &|| {},
            ))
        })
    });
    g.finish();
}

criterion_group!(benches, map, basins);
criterion_main!(benches);
