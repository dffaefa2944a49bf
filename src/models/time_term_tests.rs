//! Every model's split right-hand side (`rhs_with_time_term(t, time_term(t), x)`) gives the
//! bits of its `rhs(t, x)`, so the steppers may evaluate the forcing once per stage time.

use super::*;
use crate::integrate::{OdeSystem, State};
use crate::waves::WaveForcing;

fn check<S: OdeSystem<2>>(name: &str, sys: &S) {
    for i in 0..40 {
        let t = 0.37 * i as f64 + 1e-3 * (i * i) as f64;
        let x = State::<2>::new((0.3 * i as f64).sin() * 1.7, (0.7 * i as f64).cos() - 0.4);
        let a = sys.rhs(t, &x);
        let b = sys.rhs_with_time_term(t, sys.time_term(t), &x);
        for k in 0..2 {
            assert_eq!(
                a[k].to_bits(),
                b[k].to_bits(),
                "{name}: t = {t}, component {k}"
            );
        }
    }
}

#[test]
fn the_split_rhs_has_the_bits_of_rhs() {
    let p = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    };
    check("Duffing", &Duffing::new(p, 1.8));
    let reduced = ReducedYaw {
        a: [1.3, 0.2, 0.7, -0.05, 0.4, 0.01],
        f: 0.8,
        omega_bar: 0.9,
    };
    check("ReducedYaw", &reduced);
    let nomoto = NomotoPd {
        a11: 1.3,
        a12: 0.2,
        a13: 0.7,
        f: 0.8,
        omega_bar: 0.9,
    };
    check("NomotoPd", &nomoto);
    let wave = || WaveForcing::new(vec![0.3, 0.2], vec![0.8, 1.3], vec![0.1, 2.0]).unwrap();
    check("IrregularDuffing", &IrregularDuffing::new(p, wave()));
    check(
        "IrregularReducedYaw",
        &IrregularReducedYaw::new(&reduced, wave()),
    );
}
