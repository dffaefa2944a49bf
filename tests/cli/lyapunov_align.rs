//! `[lyapunov] align_periods`: the tangent frame starts as the identity a given number of
//! periods before the recorded window. Every path (the reference integrator, the SIMD RK4 and
//! DP5 kernels on every ISA this CPU runs) implements the same definition (the kernels against
//! the reference paths: `lyapunov::the_simd_kernels_agree_with_the_reference_path` and
//! `lyapunov::the_dp5_kernels_agree_with_the_reference_path` run both frames), the RK4 kernel's
//! lanes do not depend on their neighbours (lanes that have not reached their frame's start
//! skip it while others run theirs), and the exponents agree with those of a frame aligned over
//! the whole transient.

use yawdyn::integrate::Rk4;
use yawdyn::lyapunov::{Exponents, LyapunovOptions};
use yawdyn::models::{Duffing, DuffingParams, Forced as _};
use yawdyn::simd::Kernel;
use yawdyn::sweep::{
    BatchSolver, Grid, ReferenceRk4, Rk4Kernel, SweepOptions, SweepParameter, SweepResult,
    WithLyapunov, run,
};

const TRANSIENT: u32 = 150;
const RECORD: u32 = 60;

fn fig6b() -> DuffingParams {
    DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    }
}

fn aligned(periods: u64) -> LyapunovOptions {
    LyapunovOptions {
        align_periods: Some(periods),
        ..LyapunovOptions::default()
    }
}

fn sweep_with<S: BatchSolver<Duffing>>(grid: &Grid, solver: &S) -> SweepResult {
    let make = SweepParameter::Omega.duffing_factory(fig6b(), 1.0).unwrap();
    let mut opts = SweepOptions::default();
    opts.point.transient_periods = TRANSIENT;
    opts.point.record_periods = RECORD;
    run(grid, &make, solver, &opts, &|_| {})
}

fn reference_rk4(l: LyapunovOptions) -> impl BatchSolver<Duffing> {
    WithLyapunov::new(
        ReferenceRk4::new(200).unwrap(),
        |m: &Duffing| Rk4::<6>::new(m.forcing_period() / 200.0),
        l,
    )
}

fn exponents(r: &SweepResult) -> Vec<Option<Exponents>> {
    r.points
        .iter()
        .map(|p| p.result.outcome.as_ref().ok().and_then(|o| o.lyapunov))
        .collect()
}

/// Periodic (1, 3 and 2) and chaotic points of Fig 6(b).
fn grid() -> Grid {
    Grid::list(vec![0.3255, 0.5, 0.8, 1.25, 1.6, 1.9]).unwrap()
}

#[test]
fn an_alignment_over_the_whole_transient_is_the_default_bit_for_bit() {
    let g = grid();
    for k in Kernel::available() {
        let plain = Rk4Kernel::new(k, 200).unwrap();
        let a = sweep_with(
            &g,
            &plain.with_lyapunov(LyapunovOptions::default()).unwrap(),
        );
        let b = sweep_with(&g, &plain.with_lyapunov(aligned(TRANSIENT as u64)).unwrap());
        assert_eq!(exponents(&a), exponents(&b), "{k:?}");
        // Longer than the transient is refused by the config; the library clamps it.
        assert_eq!(
            aligned(10 * TRANSIENT as u64).frame_start(TRANSIENT as u64),
            0
        );
    }
    let a = sweep_with(&g, &reference_rk4(LyapunovOptions::default()));
    let b = sweep_with(&g, &reference_rk4(aligned(TRANSIENT as u64)));
    assert_eq!(exponents(&a), exponents(&b));
}

/// 20 periods of alignment give the exponents of a frame aligned over 150, to the finite-time
/// scatter of the estimate: two frames of different orientation at the window's start differ
/// in `ln |M a|` by at most the log of the condition of the window's propagator `M`, O(1) on
/// a periodic orbit (on a stable focus, where `λ1 = λ2 = −γ/2`, the estimates oscillate about
/// `−γ/2` by that much), so by at most `2 / (record · T)` here; on the chaotic point they agree
/// within 4 standard errors. The regimes are the same and `λ1 + λ2 = −γ` holds as before.
#[test]
fn a_short_alignment_gives_the_exponents_of_a_long_one() {
    let g = grid();
    let k = Rk4Kernel::new(Kernel::Auto, 200).unwrap();
    let long = sweep_with(&g, &k.with_lyapunov(LyapunovOptions::default()).unwrap());
    let short = sweep_with(&g, &k.with_lyapunov(aligned(20)).unwrap());
    for (pl, ps) in long.points.iter().zip(&short.points) {
        let (rl, rs) = (
            pl.result.outcome.as_ref().unwrap(),
            ps.result.outcome.as_ref().unwrap(),
        );
        let (el, es) = (rl.lyapunov.unwrap(), rs.lyapunov.unwrap());
        let d = (el.lambda[0] - es.lambda[0]).abs();
        let tol = if rl.periodicity.period().is_some() {
            2.0 / (RECORD as f64 * std::f64::consts::TAU / pl.param)
        } else {
            4.0 * el.stderr[0].hypot(es.stderr[0])
        };
        assert!(
            d <= tol,
            "Omega {}: lambda1 {} (aligned over {TRANSIENT}) vs {} (over 20)",
            pl.param,
            el.lambda[0],
            es.lambda[0]
        );
        assert_eq!(rl.regime(), rs.regime(), "Omega {}", pl.param);
        assert!(es.sum_error.abs() <= 1e-6, "Omega {}: {es:?}", pl.param);
    }
}

/// A point's exponents do not depend on the points beside it in the lanes: with a point that
/// diverges early (so its lane takes the next point in the middle of the others' transients,
/// and lanes reach their frame's start at different periods), each point gives the bits of a
/// run of that point alone.
#[test]
fn each_lane_starts_its_own_frame() {
    let mut omegas = vec![0.5, 0.8, 1.25, 1.6, 1.9, 0.6, 0.9, 1.1];
    omegas.extend([
        1.3, 1.4, 1.5, 1.7, 0.7, 1.0, 1.2, 1.8, 0.55, 0.65, 0.75, 0.85,
    ]);
    omegas.sort_by(f64::total_cmp);
    let make = |w: f64| {
        // F = 40 diverges at once at Omega = 0.5 (a big forcing on a softening spring).
        let p = DuffingParams {
            forcing: if w == 0.5 { 40.0 } else { 0.5 },
            alpha2: if w == 0.5 { -0.5 } else { 0.5 },
            ..fig6b()
        };
        Ok::<_, yawdyn::sweep::ModelError>(Duffing::new(p, w))
    };
    let mut opts = SweepOptions::default();
    opts.point.transient_periods = TRANSIENT;
    opts.point.record_periods = RECORD;
    for k in Kernel::available() {
        let solver = Rk4Kernel::new(k, 200)
            .unwrap()
            .with_lyapunov(aligned(20))
            .unwrap();
        let all = run(
            &Grid::list(omegas.clone()).unwrap(),
            &make,
            &solver,
            &opts,
            &|_| {},
        );
        assert!(
            all.points[0].result.outcome.is_err(),
            "the first point diverges"
        );
        for p in &all.points[1..] {
            let one = run(
                &Grid::list(vec![p.param]).unwrap(),
                &make,
                &solver,
                &opts,
                &|_| {},
            );
            assert_eq!(
                p.result.outcome.as_ref().unwrap().lyapunov,
                one.points[0].result.outcome.as_ref().unwrap().lyapunov,
                "{k:?} Omega {}",
                p.param
            );
        }
    }
}
