//! The time term ([`OdeSystem::time_term`]) evaluated once per distinct stage time gives the
//! same bits as the right-hand side evaluated in full at every stage.

use super::*;
use std::cell::Cell;

/// Eq 17 (γ 0.05, α1 0.1, α2 0.5, Δ 0.01, F 0.5) with its `cos Ωt` as the time term, counting
/// the cosines it takes.
struct Eq17 {
    omega: f64,
    cosines: Cell<u64>,
}

impl Eq17 {
    fn new(omega: f64) -> Self {
        Self {
            omega,
            cosines: Cell::new(0),
        }
    }
    fn with_cos(&self, x: &State<2>, c: f64) -> State<2> {
        let (y, v) = (x[0], x[1]);
        State::<2>::new(v, 0.5 * c - (0.05 * v + y * (0.1 + 0.5 * y * y) + 0.01))
    }
}

impl OdeSystem<2> for Eq17 {
    fn rhs(&self, t: f64, x: &State<2>) -> State<2> {
        self.with_cos(x, self.time_term(t))
    }
    fn time_term(&self, t: f64) -> f64 {
        self.cosines.set(self.cosines.get() + 1);
        (self.omega * t).cos()
    }
    fn rhs_with_time_term(&self, _t: f64, c: f64, x: &State<2>) -> State<2> {
        self.with_cos(x, c)
    }
}

/// The same system through `rhs` only (the default time term): a cosine per stage.
struct PerStage<'a>(&'a Eq17);

impl OdeSystem<2> for PerStage<'_> {
    fn rhs(&self, t: f64, x: &State<2>) -> State<2> {
        self.0.rhs(t, x)
    }
}

/// Integrates 30 forcing periods with an exact stroboscope and with interpolated samples
/// between steps; returns every sample's bits, the final state's bits and the counters.
fn run<S: OdeSystem<2>, St: Stepper<2>>(sys: &S, mut st: St, period: f64) -> (Vec<u64>, Stats) {
    let mut obs = (
        Sampler::new(period, period, 30),
        Sampler::interpolating(0.0, 0.37 * period, 80),
    );
    let x0 = State::<2>::new(0.3, -0.2);
    let (_, stats) = integrate(
        sys,
        &mut st,
        0.0,
        &x0,
        30.0 * period,
        &mut obs,
        &DriveOptions::default(),
    )
    .unwrap();
    let mut bits: Vec<u64> = obs
        .0
        .samples
        .iter()
        .chain(&obs.1.samples)
        .flat_map(|(t, x)| [t.to_bits(), x[0].to_bits(), x[1].to_bits()])
        .collect();
    bits.extend(st.x().iter().map(|v| v.to_bits()));
    (bits, stats)
}

fn tol(t: f64) -> AdaptiveOptions {
    AdaptiveOptions {
        rtol: t,
        atol: t,
        ..Default::default()
    }
}

/// Runs `make()` on the system with its time term and per stage, checks the bits and returns
/// (cosines with the time term, cosines per stage, stats).
fn compare<St: Stepper<2>>(make: impl Fn() -> St) -> (u64, u64, Stats) {
    let sys = Eq17::new(1.8);
    let period = std::f64::consts::TAU / sys.omega;
    let (a, sa) = run(&sys, make(), period);
    let cached = sys.cosines.replace(0);
    let (b, sb) = run(&PerStage(&sys), make(), period);
    let per_stage = sys.cosines.get();
    assert_eq!(sa, sb);
    assert_eq!(a.len(), b.len());
    for (i, (u, v)) in a.iter().zip(&b).enumerate() {
        assert_eq!(
            u,
            v,
            "value {i}: {} vs {}",
            f64::from_bits(*u),
            f64::from_bits(*v)
        );
    }
    (cached, per_stage, sa)
}

#[test]
fn rk4_takes_two_cosines_per_step_with_the_same_bits() {
    let period = std::f64::consts::TAU / 1.8;
    // Aligned to the period, and a step that does not divide it (steps shortened at samples).
    for h in [period / 200.0, period / 77.3] {
        let (cached, per_stage, s) = compare(|| Rk4::new(h).unwrap());
        assert_eq!(per_stage, s.rhs_evals);
        assert_eq!(cached, 1 + 2 * s.accepted, "h = {h}");
    }
}

#[test]
fn dopri5_takes_five_cosines_per_attempt_with_the_same_bits() {
    for t in [1e-6, 1e-10] {
        let (cached, per_stage, s) = compare(|| Dopri5::new(tol(t)).unwrap());
        assert_eq!(per_stage, s.rhs_evals);
        assert_eq!(cached, s.rhs_evals - (s.accepted + s.rejected), "tol {t}");
    }
}

#[test]
fn dop853_saves_the_fsal_cosine_with_the_same_bits() {
    for dense in [true, false] {
        let (cached, per_stage, s) =
            compare(|| Dop853::with_dense_output(tol(1e-9), dense).unwrap());
        assert_eq!(per_stage, s.rhs_evals);
        assert_eq!(cached, s.rhs_evals - s.accepted, "dense {dense}");
    }
}
