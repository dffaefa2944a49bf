use super::*;
use crate::hbm::Shooting;
use crate::integrate::{AdaptiveOptions, Dop853, Rk4};
use crate::models::{Duffing, DuffingParams, Forced};
use nalgebra::{DVector, Matrix2};
use std::f64::consts::TAU;

/// Fig 6(b)'s setting (γ 0.05, α1 0.1, α2 0.5, Δ 0.01, F 0.5).
fn fig6b() -> DuffingParams {
    DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    }
}

fn rk4_run(m: &Duffing, steps: usize, transient: u64, record: u64) -> Spectrum<2> {
    let mut st = Rk4::<6>::new(m.forcing_period() / steps as f64).unwrap();
    spectrum(
        m,
        &mut st,
        &State::<2>::zeros(),
        m.forcing_period(),
        transient,
        record,
        &LyapunovOptions::default(),
        &DriveOptions::default(),
    )
    .unwrap()
}

fn dop853_run(m: &Duffing, x0: &State<2>, tol: f64, transient: u64, record: u64) -> Spectrum<2> {
    let opts = AdaptiveOptions {
        rtol: tol,
        atol: tol,
        ..AdaptiveOptions::default()
    };
    let mut st = Dop853::<6>::new(opts).unwrap();
    spectrum(
        m,
        &mut st,
        x0,
        m.forcing_period(),
        transient,
        record,
        &LyapunovOptions::default(),
        &DriveOptions::default(),
    )
    .unwrap()
}

#[test]
fn the_variational_right_hand_side_is_the_jacobian_times_the_frame() {
    let m = Duffing::new(fig6b(), 0.8);
    let x = State::<2>::new(0.7, -0.3);
    let q = Matrix2::new(1.0, 2.0, -0.5, 0.25);
    let var = Variational::<_, 2, 6>::new(&m);
    let z = Variational::<&Duffing, 2, 6>::pack(&x, &q);
    assert_eq!(Variational::<&Duffing, 2, 6>::state(&z), x);
    assert_eq!(Variational::<&Duffing, 2, 6>::frame(&z), q);
    let dz = var.rhs(1.3, &z);
    let f = m.rhs(1.3, &x);
    let dq = m.jacobian(&x) * q;
    assert_eq!(Variational::<&Duffing, 2, 6>::state(&dz), f);
    let got = Variational::<&Duffing, 2, 6>::frame(&dz);
    assert!((got - dq).abs().max() <= 1e-15, "{got} vs {dq}");
}

#[test]
fn gram_schmidt_gives_an_orthonormal_frame_and_the_log_determinant() {
    let mut q = Matrix2::new(3.0, 1.0, 4.0, -2.0_f64);
    let det = q.determinant().abs();
    let logs = orthonormalise(&mut q).unwrap();
    assert!((q.transpose() * q - Matrix2::identity()).abs().max() <= 1e-15);
    assert!((logs[0] - 5f64.ln()).abs() <= 1e-15);
    assert!((logs[0] + logs[1] - det.ln()).abs() <= 1e-14);
    let mut dependent = Matrix2::new(1.0, 1.0 + 1e-12, 1.0, 1.0_f64);
    let (j, r) = orthonormalise(&mut dependent).unwrap_err();
    assert_eq!(j, 2);
    assert!(r <= COLLAPSE, "{r}");
    let mut fine = Matrix2::new(1.0, 1.0 + 1e-6, 1.0, 1.0_f64);
    assert!(orthonormalise(&mut fine).is_ok());
}

/// The linear oscillator (α2 = 0, under-damped): the flow is `e^{−γt/2}` times a bounded
/// rotation in the eigenbasis `P`, so both exponents are `−γ/2` up to `ln cond(P) / t`.
#[test]
fn the_linear_oscillator_has_both_exponents_at_minus_half_gamma() {
    let (gamma, alpha1) = (0.1, 1.0);
    let p = DuffingParams {
        gamma,
        alpha1,
        alpha2: 0.0,
        delta: 0.0,
        forcing: 0.3,
    };
    let m = Duffing::new(p, 1.3);
    let s = rk4_run(&m, 200, 20, 200);
    let wd = (alpha1 - gamma * gamma / 4.0).sqrt();
    // Columns: real and imaginary parts of the eigenvector (1, −γ/2 + i ω_d).
    let pm = Matrix2::new(1.0, 0.0, -gamma / 2.0, wd);
    let sv = pm.singular_values();
    let bound = (sv.max() / sv.min()).ln() / s.window + 1e-9;
    for (j, l) in s.exponents.iter().enumerate() {
        assert!(
            (l + gamma / 2.0).abs() <= bound,
            "lambda{} = {l}, expected {} within {bound}",
            j + 1,
            -gamma / 2.0
        );
    }
    assert!(
        (s.sum() + gamma).abs() <= 1e-8,
        "sum + gamma = {}",
        s.sum() + gamma
    );
    assert_eq!(s.running.len(), 200);
    // The last running estimate is the final one (over the measured span, not n T: rounding).
    let last = s.running.last().unwrap().1;
    for j in 0..2 {
        assert!(
            (last[j] - s.exponents[j]).abs() <= 1e-14,
            "{last:?} vs {:?}",
            s.exponents
        );
    }
}

/// `tr J = −γ`: the two exponents, computed from independent QR diagonals, sum to −γ up to the
/// integration error of the tangent frame.
#[test]
fn the_exponents_sum_to_minus_gamma_at_a_chaotic_and_a_periodic_point() {
    let p = fig6b();
    for omega in [0.3255, 1.8] {
        let m = Duffing::new(p, omega);
        let s = dop853_run(&m, &State::<2>::zeros(), 1e-12, 50, 60);
        assert!(
            (s.sum() + p.gamma).abs() <= 1e-8,
            "Omega {omega}: lambda_sum + gamma = {:e}",
            s.sum() + p.gamma
        );
    }
}

/// On a stable periodic orbit `λ1 = ln|μ1| / T` with `μ1` the largest Floquet multiplier of
/// the monodromy matrix that shooting computes for the same orbit.
#[test]
fn a_periodic_orbit_has_lambda1_from_its_floquet_multipliers() {
    // Fig 6(a)'s model (F = 0.2) at Ω = 0.84, just before the period doubling at about 0.85:
    // the stable period-1 orbit's multipliers are real and distinct (−0.91, −0.75), so
    // λ1 > λ2 (a complex pair would give −γ/2 twice).
    let p = DuffingParams {
        forcing: 0.2,
        ..fig6b()
    };
    let omega = 0.84;
    let m = Duffing::new(p, omega);
    // Settle on the orbit, then measure from a point on it.
    let settle = dop853_run(&m, &State::<2>::zeros(), 1e-12, 400, 10);
    let x_orbit = settle.final_state;
    let shoot = Shooting::rk4(p, 4000).unwrap();
    let u = DVector::from_vec(vec![x_orbit[0], x_orbit[1]]);
    let mono = shoot.monodromy(&u, omega).unwrap();
    let eig = mono.complex_eigenvalues();
    let (mu1, mu2) = (
        eig[0].norm().max(eig[1].norm()),
        eig[0].norm().min(eig[1].norm()),
    );
    assert!(
        eig[0].im == 0.0 && (mu1 - mu2) > 0.05,
        "the test needs real distinct multipliers here: {eig:?}"
    );
    let period = TAU / omega;
    let want = mu1.ln() / period;
    // The frame aligns with the leading Floquet direction like (μ2/μ1)^n: 200 periods.
    let s = dop853_run(&m, &x_orbit, 1e-12, 200, 200);
    assert!(
        (s.exponents[0] - want).abs() <= 1e-6,
        "lambda1 = {}, ln|mu1|/T = {want}",
        s.exponents[0]
    );
    assert!((s.exponents[1] - mu2.ln() / period).abs() <= 1e-6);
}

/// Benettin's two-trajectory estimate: a neighbour at distance `d0`, renormalised every period.
fn two_trajectory(m: &Duffing, steps: usize, transient: u64, record: u64) -> f64 {
    let h = m.forcing_period() / steps as f64;
    let step = |x: &mut State<2>, t: f64| {
        let k1 = m.rhs(t, x);
        let k2 = m.rhs(t + 0.5 * h, &(*x + k1 * (0.5 * h)));
        let k3 = m.rhs(t + 0.5 * h, &(*x + k2 * (0.5 * h)));
        let k4 = m.rhs(t + h, &(*x + k3 * h));
        *x += (k1 + (k2 + k3) * 2.0 + k4) * (h / 6.0);
    };
    let d0 = 1e-9;
    let mut a = State::<2>::zeros();
    let mut b = State::<2>::new(d0 / 2f64.sqrt(), d0 / 2f64.sqrt());
    let mut sum = 0.0;
    for n in 0..transient + record {
        for k in 0..steps {
            let t = n as f64 * m.forcing_period() + k as f64 * h;
            step(&mut a, t);
            step(&mut b, t);
        }
        let d = (b - a).norm();
        if n >= transient {
            sum += (d / d0).ln();
        }
        b = a + (b - a) * (d0 / d);
    }
    sum / (record as f64 * m.forcing_period())
}

#[test]
fn a_chaotic_point_agrees_with_the_two_trajectory_estimate() {
    let m = Duffing::new(fig6b(), 0.3255);
    let s = rk4_run(&m, 200, 100, 300);
    assert!(
        s.exponents[0] > 5.0 * s.stderr[0],
        "Omega 0.3255 of Fig 6(b) is chaotic: lambda1 = {} +- {}",
        s.exponents[0],
        s.stderr[0]
    );
    let two = two_trajectory(&m, 200, 100, 300);
    assert!(
        (two - s.exponents[0]).abs() <= s.stderr[0],
        "two-trajectory {two} vs variational {} +- {}",
        s.exponents[0],
        s.stderr[0]
    );
}

#[test]
fn bad_options_and_a_diverging_run_are_errors() {
    let m = Duffing::new(fig6b(), 1.0);
    let mut st = Rk4::<6>::new(m.forcing_period() / 100.0).unwrap();
    let x0 = State::<2>::zeros();
    let run = |st: &mut Rk4<6>, opts: LyapunovOptions, record: u64, drive: DriveOptions| {
        spectrum(&m, st, &x0, m.forcing_period(), 5, record, &opts, &drive)
    };
    let zero = LyapunovOptions {
        qr_per_period: 0,
        ..LyapunovOptions::default()
    };
    let e = run(&mut st, zero, 50, DriveOptions::default()).unwrap_err();
    assert!(e.to_string().contains("qr_per_period = 0"), "{e}");
    let e = run(
        &mut st,
        LyapunovOptions::default(),
        5,
        DriveOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("too short"), "{e}");
    let tight = DriveOptions {
        divergence_bound: 0.1,
        ..DriveOptions::default()
    };
    let e = run(&mut st, LyapunovOptions::default(), 50, tight).unwrap_err();
    assert!(
        matches!(
            e,
            LyapunovError::Integration(IntegrationError::Diverged { .. })
        ),
        "{e:?}"
    );
}

#[test]
fn more_qr_per_period_gives_the_same_exponents() {
    let m = Duffing::new(fig6b(), 0.633);
    let one = rk4_run(&m, 200, 50, 100);
    let mut st = Rk4::<6>::new(m.forcing_period() / 200.0).unwrap();
    let four = spectrum(
        &m,
        &mut st,
        &State::<2>::zeros(),
        m.forcing_period(),
        50,
        100,
        &LyapunovOptions {
            qr_per_period: 4,
            ..LyapunovOptions::default()
        },
        &DriveOptions::default(),
    )
    .unwrap();
    for j in 0..2 {
        assert!(
            (one.exponents[j] - four.exponents[j]).abs() <= 1e-12,
            "{:?} vs {:?}",
            one.exponents,
            four.exponents
        );
    }
    // The trajectory is the plain run's: QR does not change the steps.
    assert_eq!(one.final_state, four.final_state);
}
