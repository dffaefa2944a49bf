//! Reference problems with known branches and special points.

use super::*;
use nalgebra::{Complex, DMatrix, DVector};
use proptest::prelude::*;

/// `u³ − u − λ = 0`: folds at `u = ±1/√3`, `λ = ∓2/(3√3)`.
struct Cubic;

impl Problem for Cubic {
    fn dim(&self) -> usize {
        1
    }
    fn residual(&self, u: &DVector<f64>, l: f64, out: &mut DVector<f64>) -> Result<(), EvalError> {
        out[0] = u[0].powi(3) - u[0] - l;
        Ok(())
    }
    fn jacobian(&self, u: &DVector<f64>, _l: f64, out: &mut DMatrix<f64>) -> Result<(), EvalError> {
        out[(0, 0)] = 3.0 * u[0] * u[0] - 1.0;
        out[(0, 1)] = -1.0;
        Ok(())
    }
    /// As the equilibria of `u' = −F`: eigenvalue `−(3u² − 1)`.
    fn stability(&self, u: &DVector<f64>, _l: f64) -> Option<Stability> {
        Some(Stability::eigenvalues(vec![Complex::new(
            1.0 - 3.0 * u[0] * u[0],
            0.0,
        )]))
    }
}

/// `u² + λ² = 1`, a closed curve with folds at `λ = ±1`.
struct Circle;

impl Problem for Circle {
    fn dim(&self) -> usize {
        1
    }
    fn residual(&self, u: &DVector<f64>, l: f64, out: &mut DVector<f64>) -> Result<(), EvalError> {
        out[0] = u[0] * u[0] + l * l - 1.0;
        Ok(())
    }
    fn jacobian(&self, u: &DVector<f64>, l: f64, out: &mut DMatrix<f64>) -> Result<(), EvalError> {
        out[(0, 0)] = 2.0 * u[0];
        out[(0, 1)] = 2.0 * l;
        Ok(())
    }
}

/// Fixed points of the logistic map `g(u) = λ u (1 − u)`: residual `g(u) − u`, multiplier
/// `g'(u)`. The nontrivial branch `u = 1 − 1/λ` has multiplier `2 − λ`: period doubling at
/// `λ = 3`, and it crosses the trivial branch `u = 0` at the transcritical branch point `λ = 1`.
struct Logistic;

impl Problem for Logistic {
    fn dim(&self) -> usize {
        1
    }
    fn residual(&self, u: &DVector<f64>, l: f64, out: &mut DVector<f64>) -> Result<(), EvalError> {
        out[0] = l * u[0] * (1.0 - u[0]) - u[0];
        Ok(())
    }
    fn jacobian(&self, u: &DVector<f64>, l: f64, out: &mut DMatrix<f64>) -> Result<(), EvalError> {
        out[(0, 0)] = l * (1.0 - 2.0 * u[0]) - 1.0;
        out[(0, 1)] = u[0] * (1.0 - u[0]);
        Ok(())
    }
    fn stability(&self, u: &DVector<f64>, l: f64) -> Option<Stability> {
        Some(Stability::multipliers(vec![Complex::new(
            l * (1.0 - 2.0 * u[0]),
            0.0,
        )]))
    }
}

/// A trivial 2-D branch `u = (λ, λ²)` whose supplied eigenvalues `(λ − 0.3) ± i` (or multipliers
/// `(0.7 + λ) e^{±i}`) cross at `λ = 0.3`: a Hopf (Neimark–Sacker) test.
struct Pair {
    multipliers: bool,
}

impl Problem for Pair {
    fn dim(&self) -> usize {
        2
    }
    fn residual(&self, u: &DVector<f64>, l: f64, out: &mut DVector<f64>) -> Result<(), EvalError> {
        out[0] = u[0] - l;
        out[1] = u[1] - l * l;
        Ok(())
    }
    fn stability(&self, _u: &DVector<f64>, l: f64) -> Option<Stability> {
        if self.multipliers {
            let m = Complex::from_polar(0.7 + l, 1.0);
            Some(Stability::multipliers(vec![m, m.conj()]))
        } else {
            let e = Complex::new(l - 0.3, 1.0);
            Some(Stability::eigenvalues(vec![e, e.conj()]))
        }
    }
}

/// A residual that cannot be solved beyond λ = 0.5 (evaluation fails there): a stall.
struct Wall;

impl Problem for Wall {
    fn dim(&self) -> usize {
        1
    }
    fn residual(&self, u: &DVector<f64>, l: f64, out: &mut DVector<f64>) -> Result<(), EvalError> {
        if l > 0.5 {
            return Err(EvalError(format!("no model beyond λ = 0.5 (λ = {l})")));
        }
        out[0] = u[0] - l;
        Ok(())
    }
}

fn v(x: f64) -> DVector<f64> {
    DVector::from_element(1, x)
}

#[test]
fn cubic_passes_both_folds_to_1e9() {
    let o = ContinuationOptions {
        lambda_min: -1.0,
        lambda_max: 1.0,
        ..Default::default()
    };
    // Start on the lower branch u ≈ -1.3 at λ = -1 and go right.
    let b = continuation(&Cubic, &v(-1.3), -1.0, &o).unwrap();
    assert_eq!(b.end, EndReason::LeftRange { lambda: 1.0 });
    let folds: Vec<_> = b.special_of(SpecialKind::Fold).collect();
    assert_eq!(folds.len(), 2, "{:?}", b.special);
    let lf = 2.0 / (3.0 * 3f64.sqrt());
    assert!((folds[0].lambda - lf).abs() < 1e-9, "{}", folds[0].lambda);
    assert!((folds[0].u[0] + 1.0 / 3f64.sqrt()).abs() < 1e-6);
    assert!((folds[1].lambda + lf).abs() < 1e-9, "{}", folds[1].lambda);
    assert!((folds[1].u[0] - 1.0 / 3f64.sqrt()).abs() < 1e-6);
    assert!(folds.iter().all(|f| f.converged));
    // Saddle-nodes (the eigenvalue through 0) at the same places.
    let sn: Vec<_> = b.special_of(SpecialKind::SaddleNode).collect();
    assert_eq!(sn.len(), 2);
    assert!((sn[0].lambda - lf).abs() < 1e-9 && (sn[1].lambda + lf).abs() < 1e-9);
    // Every point on the curve; the middle branch unstable, the outer ones stable.
    for pt in &b.points {
        let r = pt.u[0].powi(3) - pt.u[0] - pt.lambda;
        assert!(r.abs() <= 1e-11, "{r}");
        let middle = pt.u[0].abs() < 1.0 / 3f64.sqrt() - 1e-9;
        let outer = pt.u[0].abs() > 1.0 / 3f64.sqrt() + 1e-9;
        if middle {
            assert_eq!(pt.stable, Some(false));
            assert_eq!(pt.n_unstable, 1);
        } else if outer {
            assert_eq!(pt.stable, Some(true));
        }
    }
    let last = b.points.last().unwrap();
    assert_eq!(last.lambda, 1.0);
    assert!(last.u[0] > 1.0);
    // Arclength grows, Newton work counted.
    assert!(b.points.windows(2).all(|w| w[1].s > w[0].s));
    assert!(b.stats.newton_iters > 0 && b.stats.jacobian_evals > 0);
    assert!(b.special_of(SpecialKind::BranchPoint).next().is_none());
}

#[test]
fn circle_closes_with_two_folds() {
    let b = continuation(&Circle, &v(1.0), 0.0, &ContinuationOptions::default()).unwrap();
    assert_eq!(b.end, EndReason::ClosedLoop);
    let folds: Vec<_> = b.special_of(SpecialKind::Fold).collect();
    assert_eq!(folds.len(), 2);
    assert!((folds[0].lambda - 1.0).abs() < 1e-12);
    assert!((folds[1].lambda + 1.0).abs() < 1e-12);
    let len = b.points.last().unwrap().s;
    assert!((len - std::f64::consts::TAU).abs() < 0.1, "length {len}");
    for pt in &b.points {
        assert!((pt.u[0].hypot(pt.lambda) - 1.0).abs() < 1e-11);
    }
    assert!(b.points.iter().all(|p| p.stable.is_none()));
}

#[test]
fn logistic_period_doubling_and_branch_point() {
    let o = ContinuationOptions {
        lambda_min: 0.5,
        lambda_max: 3.5,
        direction: -1.0,
        ..Default::default()
    };
    let b = continuation(&Logistic, &v(0.5), 2.0, &o).unwrap();
    assert_eq!(b.end, EndReason::LeftRange { lambda: 0.5 });
    let bp: Vec<_> = b.special_of(SpecialKind::BranchPoint).collect();
    assert_eq!(bp.len(), 1, "{:?}", b.special);
    // Near a branch point Newton can land on either branch, so the locator stops where the
    // corrector becomes ambiguous: about √newton_tol from it.
    assert!((bp[0].lambda - 1.0).abs() < 1e-6, "{:?}", bp[0]);
    assert!((bp[0].u[0] - (1.0 - 1.0 / bp[0].lambda)).abs() < 1e-12);
    let sn: Vec<_> = b.special_of(SpecialKind::SaddleNode).collect();
    assert_eq!(sn.len(), 1);
    assert!((sn[0].lambda - 1.0).abs() < 1e-6, "{:?}", sn[0]);
    assert!(b.special_of(SpecialKind::Fold).next().is_none());
    // Now upwards through the period doubling at λ = 3.
    let o = ContinuationOptions {
        direction: 1.0,
        ..o
    };
    let b = continuation(&Logistic, &v(0.5), 2.0, &o).unwrap();
    let pd: Vec<_> = b.special_of(SpecialKind::PeriodDoubling).collect();
    assert_eq!(pd.len(), 1);
    assert!((pd[0].lambda - 3.0).abs() < 1e-9, "{}", pd[0].lambda);
    let st = pd[0].stability.as_ref().unwrap();
    assert!((st.values[0].re + 1.0).abs() < 1e-8);
    for pt in &b.points {
        assert_eq!(pt.stable, Some(pt.lambda < 3.0), "λ = {}", pt.lambda);
    }
}

#[test]
fn hopf_and_neimark_sacker_by_count() {
    let o = ContinuationOptions {
        lambda_min: 0.0,
        lambda_max: 1.0,
        ..Default::default()
    };
    for (m, kind) in [
        (false, SpecialKind::Hopf),
        (true, SpecialKind::NeimarkSacker),
    ] {
        let b = continuation(&Pair { multipliers: m }, &DVector::zeros(2), 0.0, &o).unwrap();
        let h: Vec<_> = b.special_of(kind).collect();
        assert_eq!(h.len(), 1, "{:?}", b.special);
        assert!((h[0].lambda - 0.3).abs() < 1e-8, "{}", h[0].lambda);
        assert!(h[0].converged);
    }
}

#[test]
fn a_stall_is_a_marked_end() {
    let o = ContinuationOptions {
        lambda_min: 0.0,
        lambda_max: 1.0,
        ..Default::default()
    };
    let b = continuation(&Wall, &v(0.0), 0.0, &o).unwrap();
    match b.end {
        EndReason::StepTooSmall { lambda, ds } => {
            assert!(lambda <= 0.5 && lambda > 0.5 - 1e-4, "{lambda}");
            assert!(ds < o.ds_min);
        }
        other => panic!("expected a stall, got {other:?}"),
    }
    assert!(!b.end.is_complete());
    assert!(b.end.to_string().contains("STALLED"));
}

#[test]
fn max_points_ends_the_circle() {
    let o = ContinuationOptions {
        max_points: 10,
        ..Default::default()
    };
    let b = continuation(&Circle, &v(1.0), 0.0, &o).unwrap();
    assert_eq!(b.end, EndReason::MaxPoints);
    assert_eq!(b.points.len(), 10);
}

#[test]
fn bad_start_and_options_are_errors() {
    // No solution: u² + λ² = 1 at λ = 2.
    let e = continuation(&Circle, &v(1.0), 2.0, &ContinuationOptions::default()).unwrap_err();
    assert!(
        matches!(e, ContinuationError::NoStartingSolution { .. }),
        "{e}"
    );
    let e = continuation(
        &Circle,
        &DVector::zeros(2),
        0.0,
        &ContinuationOptions::default(),
    );
    assert!(matches!(
        e,
        Err(ContinuationError::DimensionMismatch {
            expected: 1,
            got: 2
        })
    ));
    let o = ContinuationOptions {
        ds_min: 0.0,
        ..Default::default()
    };
    assert!(matches!(
        continuation(&Circle, &v(1.0), 0.0, &o),
        Err(ContinuationError::InvalidOption(_))
    ));
    let o = ContinuationOptions {
        lambda_min: 1.0,
        lambda_max: 0.0,
        ..Default::default()
    };
    assert!(o.validate().is_err());
    let o = ContinuationOptions {
        lambda_max: -0.5,
        ..Default::default()
    };
    assert!(matches!(
        continuation(&Circle, &v(1.0), 0.0, &o),
        Err(ContinuationError::StartOutsideRange { .. })
    ));
}

#[test]
fn newton_at_fixed_lambda() {
    let s = newton(&Cubic, &v(2.0), 0.0, 1e-13, 1e-12, 30).unwrap();
    assert!((s.u[0] - 1.0).abs() < 1e-12);
    assert!(s.iters > 0);
    let f = newton(&Circle, &v(0.5), 3.0, 1e-13, 1e-12, 20).unwrap_err();
    assert_eq!(f.iters, 20);
}

fn max_jac_diff<P: Problem>(p: &P, u: &DVector<f64>, l: f64) -> f64 {
    let n = p.dim();
    let mut a = DMatrix::zeros(n, n + 1);
    let mut b = DMatrix::zeros(n, n + 1);
    p.jacobian(u, l, &mut a).unwrap();
    finite_difference_jacobian(p, u, l, &mut b).unwrap();
    (a - b).amax()
}

proptest! {
    #[test]
    fn analytic_jacobians_match_finite_differences(u in -3.0f64..3.0, l in -3.0f64..3.0) {
        let x = v(u);
        prop_assert!(max_jac_diff(&Cubic, &x, l) < 1e-8 * (1.0 + 3.0 * u * u));
        prop_assert!(max_jac_diff(&Circle, &x, l) < 1e-8);
        prop_assert!(max_jac_diff(&Logistic, &x, l) < 1e-8 * (1.0 + l.abs()));
    }
}
