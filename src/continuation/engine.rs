//! The pseudo-arclength predictor–corrector and the special-point locator.

use super::{
    Branch, BranchPoint, ContinuationError, ContinuationOptions, ContinuationStats, EndReason,
    EvalError, Problem, SpecialKind, SpecialPoint, Stability, StabilityKind,
};
use nalgebra::{DMatrix, DVector};

/// The result of [`newton`] at fixed λ.
#[derive(Debug, Clone, PartialEq)]
pub struct NewtonSolution {
    /// The solution.
    pub u: DVector<f64>,
    /// Iterations used.
    pub iters: usize,
    /// `|F|_∞` at the solution.
    pub residual: f64,
}

/// Why [`newton`] stopped without converging.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("Newton failed after {iters} iterations with |F| = {residual:.3e}: {reason}")]
pub struct NewtonFailure {
    /// Iterations done.
    pub iters: usize,
    /// The last residual norm (may be NaN).
    pub residual: f64,
    /// What went wrong.
    pub reason: String,
}

/// Newton's method for `F(u, λ) = 0` at fixed λ from the guess `u0`, with backtracking (the
/// update is halved, down to 1/1024, until `|F|_∞` decreases), converged when `|F|_∞ ≤ tol` and
/// the last update `|δ|_∞ ≤ step_tol` (or `|F|_∞ ≤ tol` at the guess).
pub fn newton<P: Problem + ?Sized>(
    p: &P,
    u0: &DVector<f64>,
    lambda: f64,
    tol: f64,
    step_tol: f64,
    max_iters: usize,
) -> Result<NewtonSolution, NewtonFailure> {
    let mut stats = ContinuationStats::default();
    newton_fixed(p, u0, lambda, tol, step_tol, max_iters, &mut stats)
}

fn newton_fixed<P: Problem + ?Sized>(
    p: &P,
    u0: &DVector<f64>,
    lambda: f64,
    tol: f64,
    step_tol: f64,
    max_iters: usize,
    stats: &mut ContinuationStats,
) -> Result<NewtonSolution, NewtonFailure> {
    let n = p.dim();
    let mut u = u0.clone();
    let mut f = DVector::zeros(n);
    let mut jac = DMatrix::zeros(n, n + 1);
    let fail = |iters, residual, reason: String| NewtonFailure {
        iters,
        residual,
        reason,
    };
    stats.residual_evals += 1;
    p.residual(&u, lambda, &mut f)
        .map_err(|e| fail(0, f64::NAN, format!("residual: {e}")))?;
    let mut norm = f.amax();
    if !norm.is_finite() {
        return Err(fail(0, norm, "residual not finite".into()));
    }
    if norm <= tol {
        return Ok(NewtonSolution {
            u,
            iters: 0,
            residual: norm,
        });
    }
    for it in 1..=max_iters {
        stats.jacobian_evals += 1;
        stats.newton_iters += 1;
        p.jacobian(&u, lambda, &mut jac)
            .map_err(|e| fail(it, norm, format!("Jacobian: {e}")))?;
        let ju = jac.columns(0, n).into_owned();
        let delta = ju
            .lu()
            .solve(&(-&f))
            .ok_or_else(|| fail(it, norm, "singular Jacobian".into()))?;
        // Backtracking: halve the update (at most 12 times) until |F| decreases.
        let mut t = 1.0;
        let mut trial = &u + &delta;
        loop {
            stats.residual_evals += 1;
            let ok = p.residual(&trial, lambda, &mut f).is_ok() && f.amax() < norm;
            if ok || t < 1e-3 {
                break;
            }
            t *= 0.5;
            trial = &u + &delta * t;
        }
        let step = delta.amax() * t;
        u = trial;
        p.residual(&u, lambda, &mut f)
            .map_err(|e| fail(it, norm, format!("residual: {e}")))?;
        norm = f.amax();
        if !norm.is_finite() {
            return Err(fail(it, norm, "residual not finite".into()));
        }
        if norm <= tol && step <= step_tol {
            return Ok(NewtonSolution {
                u,
                iters: it,
                residual: norm,
            });
        }
    }
    Err(fail(max_iters, norm, "iteration limit reached".into()))
}

/// A point corrected onto the curve, with everything the test functions need.
#[derive(Debug, Clone)]
struct Solved {
    /// `(u, λ)`.
    x: DVector<f64>,
    tau: DVector<f64>,
    det: f64,
    iters: usize,
    residual: f64,
    stability: Option<Stability>,
}

/// The values of the test functions at one point.
#[derive(Debug, Clone, Copy)]
enum Test {
    /// A continuous function; a special point where it changes sign.
    Value(f64),
    /// A count; a special point where it changes.
    Count(usize),
    /// Not available at this point.
    None,
}

impl Test {
    fn changed(a: Test, b: Test) -> bool {
        match (a, b) {
            (Test::Value(x), Test::Value(y)) => (x < 0.0) != (y < 0.0),
            (Test::Count(x), Test::Count(y)) => x != y,
            _ => false,
        }
    }
}

const KINDS: [SpecialKind; 6] = [
    SpecialKind::Fold,
    SpecialKind::BranchPoint,
    SpecialKind::SaddleNode,
    SpecialKind::PeriodDoubling,
    SpecialKind::Hopf,
    SpecialKind::NeimarkSacker,
];

fn test_value(kind: SpecialKind, s: &Solved) -> Test {
    let n = s.x.len() - 1;
    let st = s.stability.as_ref();
    match kind {
        SpecialKind::Fold => Test::Value(s.tau[n]),
        SpecialKind::BranchPoint => Test::Value(s.det),
        SpecialKind::SaddleNode => st.map_or(Test::None, |st| Test::Value(st.saddle_node_test())),
        SpecialKind::PeriodDoubling => st
            .and_then(|st| st.period_doubling_test())
            .map_or(Test::None, Test::Value),
        SpecialKind::Hopf => match st {
            Some(st) if st.kind == StabilityKind::Eigenvalues => Test::Count(st.complex_unstable()),
            _ => Test::None,
        },
        SpecialKind::NeimarkSacker => match st {
            Some(st) if st.kind == StabilityKind::Multipliers => Test::Count(st.complex_unstable()),
            _ => Test::None,
        },
    }
}

/// Why a corrector step failed (all lead to a shorter step).
enum StepFail {
    /// The residual or Jacobian could not be evaluated.
    Eval,
    /// Newton did not converge.
    Newton,
    /// A bordered Jacobian was singular.
    Singular,
    /// The tangent turned by more than `max_turn` (a likely branch jump).
    Turn,
}

struct Engine<'a, P: Problem> {
    p: &'a P,
    n: usize,
    o: &'a ContinuationOptions,
    stats: ContinuationStats,
    f: DVector<f64>,
    jac: DMatrix<f64>,
    bordered: DMatrix<f64>,
}

impl<'a, P: Problem> Engine<'a, P> {
    fn residual(&mut self, x: &DVector<f64>) -> Result<f64, EvalError> {
        let n = self.n;
        self.stats.residual_evals += 1;
        let u = x.rows(0, n).into_owned();
        self.p.residual(&u, x[n], &mut self.f)?;
        Ok(self.f.amax())
    }

    fn jacobian(&mut self, x: &DVector<f64>) -> Result<(), EvalError> {
        let n = self.n;
        self.stats.jacobian_evals += 1;
        let u = x.rows(0, n).into_owned();
        self.p.jacobian(&u, x[n], &mut self.jac)
    }

    /// Fills `bordered = [J; rowᵀ]` from the current `jac`.
    fn border(&mut self, row: &DVector<f64>) {
        let n = self.n;
        self.bordered.rows_mut(0, n).copy_from(&self.jac);
        self.bordered.row_mut(n).copy_from(&row.transpose());
    }

    /// Newton on `F(X) = 0`, `τ·(X − base) = s` from `pred`.
    fn correct(
        &mut self,
        pred: DVector<f64>,
        base: &DVector<f64>,
        tau: &DVector<f64>,
        s: f64,
    ) -> Result<(DVector<f64>, usize, f64), StepFail> {
        let n = self.n;
        let mut x = pred;
        let mut norm = self.residual(&x).map_err(|_| StepFail::Eval)?;
        if !norm.is_finite() {
            return Err(StepFail::Newton);
        }
        for it in 1..=self.o.max_newton_iters {
            self.stats.newton_iters += 1;
            self.jacobian(&x).map_err(|_| StepFail::Eval)?;
            self.border(tau);
            let mut rhs = DVector::zeros(n + 1);
            rhs.rows_mut(0, n).copy_from(&(-&self.f));
            rhs[n] = s - tau.dot(&(&x - base));
            let lu = self.bordered.clone().lu();
            let delta = lu.solve(&rhs).ok_or(StepFail::Singular)?;
            let step = delta.amax();
            x += delta;
            norm = self.residual(&x).map_err(|_| StepFail::Eval)?;
            if !norm.is_finite() || norm > 1e10 {
                return Err(StepFail::Newton);
            }
            if norm <= self.o.newton_tol && step <= self.o.newton_step_tol {
                return Ok((x, it, norm));
            }
        }
        Err(StepFail::Newton)
    }

    /// Tangent at `x`, oriented along `reference`, and `det [J; referenceᵀ]` (whose sign equals
    /// that of `det [J; τᵀ]`).
    fn tangent(
        &mut self,
        x: &DVector<f64>,
        reference: &DVector<f64>,
    ) -> Result<(DVector<f64>, f64), StepFail> {
        let n = self.n;
        self.jacobian(x).map_err(|_| StepFail::Eval)?;
        self.border(reference);
        let lu = self.bordered.clone().lu();
        let det = lu.determinant();
        let mut e = DVector::zeros(n + 1);
        e[n] = 1.0;
        let z = lu.solve(&e).ok_or(StepFail::Singular)?;
        let norm = z.norm();
        if !(norm.is_finite() && norm > 0.0) {
            return Err(StepFail::Singular);
        }
        // z·reference = 1 > 0, so z/|z| is already oriented along the reference.
        Ok((z / norm, det))
    }

    fn stability(&self, x: &DVector<f64>) -> Option<Stability> {
        let n = self.n;
        let u = x.rows(0, n).into_owned();
        self.p.stability(&u, x[n])
    }

    /// Predict from `base` along `tau` by `s`, correct, and compute the tangent (and stability).
    fn solve_at(
        &mut self,
        base: &DVector<f64>,
        tau: &DVector<f64>,
        s: f64,
        with_stability: bool,
    ) -> Result<Solved, StepFail> {
        let pred = base + tau * s;
        let (x, iters, residual) = self.correct(pred, base, tau, s)?;
        let (tau_new, det) = self.tangent(&x, tau)?;
        if tau_new.dot(tau) < self.o.max_turn.cos() {
            return Err(StepFail::Turn);
        }
        let stability = if with_stability {
            self.stability(&x)
        } else {
            None
        };
        Ok(Solved {
            x,
            tau: tau_new,
            det,
            iters,
            residual,
            stability,
        })
    }

    /// Locates the zero of test `kind` between `a` (s = 0 from `base`) and `b` (s = ds).
    fn locate(
        &mut self,
        kind: SpecialKind,
        base: &Solved,
        b: &Solved,
        ds: f64,
    ) -> (Solved, f64, bool, f64) {
        let with_stab = !matches!(kind, SpecialKind::Fold | SpecialKind::BranchPoint);
        let ta = test_value(kind, base);
        let (mut sa, mut sb) = (0.0, ds);
        let n = self.n;
        let (mut la, mut lb) = (base.x[n], b.x[n]);
        let mut best = (b.clone(), ds);
        let tol = self.o.locate_tol;
        let err = |best: &(Solved, f64), la: f64, lb: f64| {
            let l = best.0.x[n];
            (l - la).abs().max((l - lb).abs())
        };
        match ta {
            Test::Value(fa0) => {
                let Test::Value(fb0) = test_value(kind, b) else {
                    return (best.0, best.1, false, f64::NAN);
                };
                let (mut fa, mut fb) = (fa0, fb0);
                let mut side = 0i8;
                let mut last_c = f64::NAN;
                for it in 0..self.o.locate_max_iters {
                    // Illinois regula falsi, with a bisection every fourth iteration as a
                    // safeguard against one-sided convergence.
                    let mut c = if it % 4 == 3 || fa == fb {
                        0.5 * (sa + sb)
                    } else {
                        (fa * sb - fb * sa) / (fa - fb)
                    };
                    if !(c > sa.min(sb) && c < sa.max(sb)) {
                        c = 0.5 * (sa + sb);
                    }
                    let sc = match self.solve_at(&base.x, &base.tau, c, with_stab) {
                        Ok(sc) => sc,
                        Err(_) => {
                            // Fall back to bisection once (the corrector can fail close to a
                            // branch point).
                            c = 0.5 * (sa + sb);
                            match self.solve_at(&base.x, &base.tau, c, with_stab) {
                                Ok(sc) => sc,
                                Err(_) => return (best.0, best.1, false, f64::NAN),
                            }
                        }
                    };
                    let Test::Value(fc) = test_value(kind, &sc) else {
                        return (best.0, best.1, false, f64::NAN);
                    };
                    best = (sc, c);
                    if fc == 0.0 {
                        return (best.0.clone(), best.1, true, err(&best, la, lb));
                    }
                    if (fc < 0.0) == (fb < 0.0) {
                        sb = c;
                        lb = best.0.x[n];
                        fb = fc;
                        if side == -1 {
                            fa *= 0.5;
                        }
                        side = -1;
                    } else {
                        sa = c;
                        la = best.0.x[n];
                        fa = fc;
                        if side == 1 {
                            fb *= 0.5;
                        }
                        side = 1;
                    }
                    if (sb - sa).abs() <= tol || (c - last_c).abs() <= 0.1 * tol {
                        return (best.0.clone(), best.1, true, err(&best, la, lb));
                    }
                    last_c = c;
                }
                let e = err(&best, la, lb);
                (best.0, best.1, false, e)
            }
            Test::Count(ca) => {
                for _ in 0..self.o.locate_max_iters {
                    let c = 0.5 * (sa + sb);
                    let Ok(sc) = self.solve_at(&base.x, &base.tau, c, with_stab) else {
                        return (best.0, best.1, false, f64::NAN);
                    };
                    let Test::Count(cc) = test_value(kind, &sc) else {
                        return (best.0, best.1, false, f64::NAN);
                    };
                    if cc == ca {
                        sa = c;
                        la = sc.x[n];
                    } else {
                        sb = c;
                        lb = sc.x[n];
                        best = (sc, c);
                    }
                    if (sb - sa).abs() <= tol {
                        return (best.0.clone(), best.1, true, err(&best, la, lb));
                    }
                }
                let e = err(&best, la, lb);
                (best.0, best.1, false, e)
            }
            Test::None => (best.0, best.1, false, f64::NAN),
        }
    }

    fn point(&self, s: &Solved, arclength: f64, ds: f64) -> BranchPoint {
        let n = self.n;
        let (stable, n_unstable) = match &s.stability {
            Some(st) => (Some(st.is_stable()), st.n_unstable()),
            None => (None, 0),
        };
        BranchPoint {
            lambda: s.x[n],
            u: s.x.rows(0, n).into_owned(),
            s: arclength,
            tangent: s.tau.clone(),
            stable,
            n_unstable,
            stability: s.stability.clone(),
            newton_iters: s.iters,
            ds,
            residual_norm: s.residual,
        }
    }
}

/// The solution at arclength `ds` from the branch point `from` along its tangent (pseudo-arclength
/// corrector, the same as a continuation step), as `(u, λ)`; `None` if the corrector fails.
///
/// Used to refine points between two branch points, e.g. the maximum of a functional along the
/// branch.
pub fn point_along<P: Problem>(
    p: &P,
    from: &BranchPoint,
    ds: f64,
    o: &ContinuationOptions,
) -> Option<(DVector<f64>, f64)> {
    let n = p.dim();
    if from.u.len() != n || from.tangent.len() != n + 1 {
        return None;
    }
    let mut e = Engine {
        p,
        n,
        o,
        stats: ContinuationStats::default(),
        f: DVector::zeros(n),
        jac: DMatrix::zeros(n, n + 1),
        bordered: DMatrix::zeros(n + 1, n + 1),
    };
    let mut base = DVector::zeros(n + 1);
    base.rows_mut(0, n).copy_from(&from.u);
    base[n] = from.lambda;
    let pred = &base + &from.tangent * ds;
    let (x, _, _) = e.correct(pred, &base, &from.tangent, ds).ok()?;
    Some((x.rows(0, n).into_owned(), x[n]))
}

/// Traces the branch of `F(u, λ) = 0` through `(u0, λ0)`.
///
/// `u0` is first corrected by Newton at fixed `λ0`; failing that is an error
/// ([`ContinuationError::NoStartingSolution`]). Afterwards every outcome is a [`Branch`] whose
/// [`Branch::end`] says why it stopped.
pub fn continuation<P: Problem>(
    p: &P,
    u0: &DVector<f64>,
    lambda0: f64,
    o: &ContinuationOptions,
) -> Result<Branch, ContinuationError> {
    o.validate()?;
    let n = p.dim();
    if u0.len() != n {
        return Err(ContinuationError::DimensionMismatch {
            expected: n,
            got: u0.len(),
        });
    }
    if !(lambda0 >= o.lambda_min && lambda0 <= o.lambda_max) {
        return Err(ContinuationError::StartOutsideRange {
            lambda: lambda0,
            min: o.lambda_min,
            max: o.lambda_max,
        });
    }
    let mut e = Engine {
        p,
        n,
        o,
        stats: ContinuationStats::default(),
        f: DVector::zeros(n),
        jac: DMatrix::zeros(n, n + 1),
        bordered: DMatrix::zeros(n + 1, n + 1),
    };
    let start = newton_fixed(
        p,
        u0,
        lambda0,
        o.newton_tol,
        o.newton_step_tol,
        o.max_newton_iters.max(30),
        &mut e.stats,
    )
    .map_err(|f| ContinuationError::NoStartingSolution {
        lambda: lambda0,
        iters: f.iters,
        residual: f.residual,
        reason: f.reason,
    })?;
    let mut x0 = DVector::zeros(n + 1);
    x0.rows_mut(0, n).copy_from(&start.u);
    x0[n] = lambda0;
    let mut e_lambda = DVector::zeros(n + 1);
    e_lambda[n] = o.direction;
    let (tau0, det0) = e
        .tangent(&x0, &e_lambda)
        .map_err(|_| ContinuationError::SingularStart { lambda: lambda0 })?;
    let first = Solved {
        stability: e.stability(&x0),
        x: x0.clone(),
        tau: tau0.clone(),
        det: det0,
        iters: start.iters,
        residual: start.residual,
    };
    let mut points = vec![e.point(&first, 0.0, 0.0)];
    let mut special: Vec<SpecialPoint> = Vec::new();
    let mut prev = first;
    let mut ds = o.ds0;
    let mut arclength = 0.0;
    let in_range = |l: f64| l >= o.lambda_min && l <= o.lambda_max;

    let end = loop {
        if points.len() >= o.max_points {
            break EndReason::MaxPoints;
        }
        // One step, shortened until it is accepted.
        let next = loop {
            match e.solve_at(&prev.x, &prev.tau, ds, true) {
                Ok(sv) => break Some(sv),
                _ => {
                    e.stats.rejected_steps += 1;
                    ds *= 0.5;
                    if ds < o.ds_min {
                        break None;
                    }
                }
            }
        };
        let Some(next) = next else {
            break EndReason::StepTooSmall {
                lambda: prev.x[n],
                ds,
            };
        };
        let lam = next.x[n];
        let norm_u = next.x.rows(0, n).amax();
        if !(norm_u <= o.u_max) {
            break EndReason::LeftBounds {
                lambda: lam,
                norm: norm_u,
            };
        }
        // Special points between prev and next.
        if o.detect_special {
            let mut found = Vec::new();
            for kind in KINDS {
                if Test::changed(test_value(kind, &prev), test_value(kind, &next)) {
                    let (mut sv, s, ok, lambda_error) = e.locate(kind, &prev, &next, ds);
                    if sv.stability.is_none() {
                        sv.stability = e.stability(&sv.x);
                    }
                    if in_range(sv.x[n]) {
                        found.push(SpecialPoint {
                            kind,
                            lambda: sv.x[n],
                            u: sv.x.rows(0, n).into_owned(),
                            index: points.len() - 1,
                            s: arclength + s,
                            converged: ok,
                            lambda_error,
                            stability: sv.stability.clone(),
                        });
                    }
                }
            }
            found.sort_by(|a, b| a.s.total_cmp(&b.s));
            special.extend(found);
        }
        if !in_range(lam) {
            // Finish exactly on the boundary that was crossed.
            let bound = if lam > o.lambda_max {
                o.lambda_max
            } else {
                o.lambda_min
            };
            let l0 = prev.x[n];
            let t = (bound - l0) / (lam - l0);
            let guess = prev.x.rows(0, n) + (next.x.rows(0, n) - prev.x.rows(0, n)) * t;
            if let Ok(sol) = newton_fixed(
                p,
                &guess.into_owned(),
                bound,
                o.newton_tol,
                o.newton_step_tol,
                o.max_newton_iters,
                &mut e.stats,
            ) {
                let mut xb = DVector::zeros(n + 1);
                xb.rows_mut(0, n).copy_from(&sol.u);
                xb[n] = bound;
                if let Ok((tau_b, det_b)) = e.tangent(&xb, &prev.tau) {
                    let step = (&xb - &prev.x).norm();
                    let sv = Solved {
                        stability: e.stability(&xb),
                        x: xb,
                        tau: tau_b,
                        det: det_b,
                        iters: sol.iters,
                        residual: sol.residual,
                    };
                    points.push(e.point(&sv, arclength + step, step));
                }
            }
            break EndReason::LeftRange { lambda: bound };
        }
        arclength += ds;
        points.push(e.point(&next, arclength, ds));
        // Back at the start of a closed curve?
        if arclength > 2.0 * ds && next.tau.dot(&tau0) > 0.0 {
            let d = segment_distance(&x0, &prev.x, &next.x);
            if d <= 0.1 * ds {
                break EndReason::ClosedLoop;
            }
        }
        // Step control.
        if next.iters <= o.newton_target {
            ds = (ds * o.grow).min(o.ds_max);
        } else if next.iters > o.newton_target + 2 {
            ds = (ds * 0.7).max(o.ds_min);
        }
        prev = next;
    };
    Ok(Branch {
        points,
        special,
        end,
        stats: e.stats,
    })
}

/// Euclidean distance from `p` to the segment `[a, b]`.
fn segment_distance(p: &DVector<f64>, a: &DVector<f64>, b: &DVector<f64>) -> f64 {
    let ab = b - a;
    let len2 = ab.norm_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(&ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).norm()
}
