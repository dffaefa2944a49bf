//! Steady turns: for a fixed rudder angle δ, the states with `u̇ = v̇ = ṙ = 0` (the spiral
//! curve, paper Fig 2), their stability, and the folds of an S-shaped curve.
//!
//! The unknowns are `x = [ū, v, r]` with `ū = u − u0`. The residual is the right-hand side
//! force vector of [`Abkowitz::forces`] (the mass matrix drops out of an equilibrium):
//! - surge frozen: `R = [ū, Y − m u0 r, N − m x_G u0 r]` (the first row pins `ū = 0`);
//! - surge dynamic: `R = [X + m v r + m x_G r², Y − m u r, N − m x_G u r]`.
//!
//! Stability is decided by the eigenvalues of `M⁻¹ ∂R/∂x` restricted to the dynamic states
//! (sway-yaw, plus surge when it is dynamic): stable when every real part is negative. The heading
//! and position are cyclic and do not enter.
//!
//! Three ways to trace a curve:
//! - [`SteadyTurns::continuation`]: pseudo-arclength continuation in δ with the crate's
//!   continuation engine ([`crate::continuation`]), from the straight course (δ = 0) towards both
//!   ends of the range; it follows an S-shaped curve through its folds and locates them.
//! - [`SteadyTurns::sweep_delta`]: Newton at each δ of a grid, warm-started from the previous
//!   point. On an S-shaped curve it jumps at the folds (the hysteresis a spiral test sees).
//! - [`SteadyTurns::trace_by_yaw_rate`]: Newton at each r of a grid for the unknowns
//!   `(ū, v, δ)`. This passes the folds in δ (where `dδ/dr = 0`, equivalently `det ∂R/∂x = 0`)
//!   without difficulty as long as the curve is a graph over r, and locates them by a secant
//!   search on `dδ/dr`.

use super::model::{Abkowitz, SurgeMode};
use crate::continuation::{
    self as cont, Branch, ContinuationOptions, EvalError, Problem, SpecialKind, Stability,
};
use nalgebra::{Complex, DMatrix, DVector, Matrix2, Matrix3, Vector3};
use serde::Serialize;

/// Newton's method settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NewtonOptions {
    /// Converged when the step's max-norm is below `xtol (1 + |x|)`. Default 1e-12.
    pub xtol: f64,
    /// Iteration limit. Default 50.
    pub max_iter: usize,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self {
            xtol: 1e-12,
            max_iter: 50,
        }
    }
}

/// Why a steady turn was not found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SteadyError {
    /// Newton did not converge.
    #[error(
        "no steady turn found at delta = {delta_deg:.3} deg: Newton stopped after {iterations} \
         iterations with residual {residual:.3e}{hint}"
    )]
    NoConvergence {
        /// Rudder angle (deg).
        delta_deg: f64,
        /// Iterations done.
        iterations: usize,
        /// Residual max-norm at the end.
        residual: f64,
        /// A hint for the user.
        hint: &'static str,
    },
    /// The Jacobian is singular at the iterate.
    #[error(
        "the steady-turn Jacobian is singular at delta = {delta_deg:.3} deg, r = {r:.4} (a fold \
         or a degenerate ship)"
    )]
    Singular {
        /// Rudder angle (deg).
        delta_deg: f64,
        /// Yaw rate (prime) at the iterate.
        r: f64,
    },
    /// A rudder angle outside ±90°.
    #[error("rudder angle {delta_deg} deg is outside [-90, 90] deg")]
    RudderRange {
        /// The angle (deg).
        delta_deg: f64,
    },
    /// A grid that is empty, reversed or not finite.
    #[error("{what}")]
    BadGrid {
        /// What is wrong.
        what: String,
    },
    /// The continuation engine could not start or stalled.
    #[error("continuation of the steady-turn curve: {0}")]
    Continuation(String),
    /// No point of a sweep converged.
    #[error(
        "no steady turn in the range delta = [{from_deg}, {to_deg}] deg ({reason}); with a \
         dynamic surge the data need surge damping (X_u < 0) — use surge = \"frozen\""
    )]
    NoneInRange {
        /// Start of the range (deg).
        from_deg: f64,
        /// End of the range (deg).
        to_deg: f64,
        /// The first failure.
        reason: String,
    },
}

/// One steady turn.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SteadyTurn {
    /// Rudder angle δ (rad).
    pub delta: f64,
    /// Surge perturbation ū = u − u0 (prime).
    pub du: f64,
    /// Sway speed v (prime).
    pub v: f64,
    /// Yaw rate r (prime).
    pub r: f64,
    /// All eigenvalues have negative real parts.
    pub stable: bool,
    /// Number of eigenvalues with positive real part.
    pub n_unstable: usize,
    /// Eigenvalues `[re, im]` of the linearised sway-yaw (and surge) dynamics, prime units.
    pub eigenvalues: Vec<[f64; 2]>,
    /// Newton iterations used.
    pub iterations: usize,
}

/// A fold (limit point) of the δ–r curve: `dδ/dr = 0`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fold {
    /// Rudder angle at the fold (rad).
    pub delta: f64,
    /// Yaw rate at the fold (prime).
    pub r: f64,
    /// Sway speed at the fold (prime).
    pub v: f64,
    /// Surge perturbation at the fold (prime).
    pub du: f64,
}

/// A traced steady-turn curve: points in order along the curve and the folds found on it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Spiral {
    /// Points in order along the curve.
    pub points: Vec<SteadyTurn>,
    /// Folds, in order along the curve.
    pub folds: Vec<Fold>,
    /// Whether the curve was traced over the whole range requested.
    pub complete: bool,
    /// How the trace ended (for reports).
    pub end: String,
}

impl Spiral {
    /// The hysteresis loop's rudder-angle interval `[min, max]` of the fold angles, if the curve
    /// has at least two folds.
    pub fn hysteresis(&self) -> Option<(f64, f64)> {
        if self.folds.len() < 2 {
            return None;
        }
        let lo = self
            .folds
            .iter()
            .map(|f| f.delta)
            .fold(f64::INFINITY, f64::min);
        let hi = self
            .folds
            .iter()
            .map(|f| f.delta)
            .fold(f64::NEG_INFINITY, f64::max);
        Some((lo, hi))
    }
}

/// The steady-turn problem of one ship (the plant's wave is ignored).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyTurns {
    plant: Abkowitz,
}

const HALF_PI: f64 = std::f64::consts::FRAC_PI_2;

fn check_delta(d: f64) -> Result<(), SteadyError> {
    if d.is_finite() && d.abs() <= HALF_PI * (1.0 + 1e-12) {
        Ok(())
    } else {
        Err(SteadyError::RudderRange {
            delta_deg: d.to_degrees(),
        })
    }
}

impl SteadyTurns {
    /// The steady-turn problem for `plant`.
    pub fn new(plant: Abkowitz) -> Self {
        Self { plant }
    }

    /// The plant.
    pub fn plant(&self) -> &Abkowitz {
        &self.plant
    }

    fn frozen(&self) -> bool {
        self.plant.surge_mode() == SurgeMode::Frozen
    }

    /// The residual `R(x, δ)` at `x = [ū, v, r]`.
    #[inline]
    pub fn residual(&self, x: &Vector3<f64>, delta: f64) -> Vector3<f64> {
        let mut f = self.plant.forces(x[0], x[1], x[2], delta);
        if self.frozen() {
            f[0] = x[0];
        }
        f
    }

    /// `∂R/∂x` and `∂R/∂δ`.
    #[inline]
    pub fn jacobian(&self, x: &Vector3<f64>, delta: f64) -> (Matrix3<f64>, Vector3<f64>) {
        let (mut j, mut jd) = self.plant.forces_jacobian(x[0], x[1], x[2], delta);
        if self.frozen() {
            j.set_row(0, &nalgebra::RowVector3::new(1.0, 0.0, 0.0));
            jd[0] = 0.0;
        }
        (j, jd)
    }

    /// The linear steady turn `x = −(∂R/∂x)⁻¹ (R(0, 0) + ∂R/∂δ δ)` about the straight course.
    pub fn linear_guess(&self, delta: f64) -> Vector3<f64> {
        let z = Vector3::zeros();
        let (j, jd) = self.jacobian(&z, 0.0);
        let rhs = -(self.residual(&z, 0.0) + jd * delta);
        j.lu().solve(&rhs).unwrap_or(z)
    }

    /// Newton's method for the steady turn at rudder angle `delta` from `guess`.
    pub fn solve(
        &self,
        delta: f64,
        guess: &Vector3<f64>,
        opts: &NewtonOptions,
    ) -> Result<SteadyTurn, SteadyError> {
        check_delta(delta)?;
        let mut x = *guess;
        let mut res = self.residual(&x, delta);
        for it in 1..=opts.max_iter {
            let (j, _) = self.jacobian(&x, delta);
            let step = j.lu().solve(&(-res)).ok_or(SteadyError::Singular {
                delta_deg: delta.to_degrees(),
                r: x[2],
            })?;
            // Damped step: halve until the residual does not grow (at most 30 halvings).
            let n0 = res.amax();
            let mut lambda = 1.0;
            let mut xn = x + step;
            let mut rn = self.residual(&xn, delta);
            let mut k = 0;
            while !(rn.amax() <= n0) && k < 30 && n0 > 0.0 {
                lambda *= 0.5;
                xn = x + step * lambda;
                rn = self.residual(&xn, delta);
                k += 1;
            }
            x = xn;
            res = rn;
            if !x.iter().all(|v| v.is_finite()) {
                break;
            }
            if (step * lambda).amax() <= opts.xtol * (1.0 + x.amax()) {
                return Ok(self.point(delta, &x, it));
            }
        }
        Err(SteadyError::NoConvergence {
            delta_deg: delta.to_degrees(),
            iterations: opts.max_iter,
            residual: res.amax(),
            hint: if self.frozen() {
                ""
            } else {
                "; with a dynamic surge a steady speed needs surge damping"
            },
        })
    }

    /// The eigenvalues of the linearised dynamics at `(x, δ)`, `[re, im]`, and the count of
    /// unstable ones.
    pub fn eigenvalues(&self, x: &Vector3<f64>, delta: f64) -> (Vec<[f64; 2]>, usize) {
        let (j, _) = self.plant.forces_jacobian(x[0], x[1], x[2], delta);
        let a = self.plant.mass_inverse() * j;
        let eig: Vec<[f64; 2]> = if self.frozen() {
            // The sway-yaw block (the mass matrix has no surge coupling).
            let b = Matrix2::new(a[(1, 1)], a[(1, 2)], a[(2, 1)], a[(2, 2)]);
            let tr = b.trace();
            let det = b.determinant();
            let disc = 0.25 * tr * tr - det;
            if disc >= 0.0 {
                let s = disc.sqrt();
                // Stable evaluation of the two real roots.
                let q = 0.5 * tr + s.copysign(tr);
                let (l1, l2) = if q == 0.0 { (s, -s) } else { (q, det / q) };
                vec![[l1, 0.0], [l2, 0.0]]
            } else {
                let s = (-disc).sqrt();
                vec![[0.5 * tr, s], [0.5 * tr, -s]]
            }
        } else {
            a.complex_eigenvalues()
                .iter()
                .map(|c| [c.re, c.im])
                .collect()
        };
        let n_unstable = eig.iter().filter(|e| e[0] > 0.0).count();
        (eig, n_unstable)
    }

    fn point(&self, delta: f64, x: &Vector3<f64>, iterations: usize) -> SteadyTurn {
        let (eigenvalues, n_unstable) = self.eigenvalues(x, delta);
        let stable = eigenvalues.iter().all(|e| e[0] < 0.0);
        SteadyTurn {
            delta,
            du: x[0],
            v: x[1],
            r: x[2],
            stable,
            n_unstable,
            eigenvalues,
            iterations,
        }
    }

    /// Steady turns on a uniform grid of `n ≥ 2` rudder angles from `from` to `to` (rad), each
    /// warm-started from the previous converged point (the first from the linear solution). A
    /// point that fails is kept as its error; the next point restarts from the last success.
    pub fn sweep_delta(
        &self,
        from: f64,
        to: f64,
        n: usize,
        opts: &NewtonOptions,
    ) -> Result<Vec<Result<SteadyTurn, SteadyError>>, SteadyError> {
        self.sweep_delta_from(from, to, n, &self.linear_guess(from), opts)
    }

    /// [`SteadyTurns::sweep_delta`] with the first point's Newton guess `[ū, v, r]` given.
    pub fn sweep_delta_from(
        &self,
        from: f64,
        to: f64,
        n: usize,
        first_guess: &Vector3<f64>,
        opts: &NewtonOptions,
    ) -> Result<Vec<Result<SteadyTurn, SteadyError>>, SteadyError> {
        check_delta(from)?;
        check_delta(to)?;
        if n < 2 {
            return Err(SteadyError::BadGrid {
                what: format!("a rudder sweep needs at least 2 points, got {n}"),
            });
        }
        let mut out = Vec::with_capacity(n);
        let mut guess = *first_guess;
        for k in 0..n {
            let d = from + (to - from) * k as f64 / (n - 1) as f64;
            let res = self.solve(d, &guess, opts);
            if let Ok(p) = &res {
                guess = Vector3::new(p.du, p.v, p.r);
            }
            out.push(res);
        }
        if out.iter().all(|p| p.is_err()) {
            let reason = match &out[0] {
                Err(e) => e.to_string(),
                Ok(_) => unreachable!(),
            };
            return Err(SteadyError::NoneInRange {
                from_deg: from.to_degrees(),
                to_deg: to.to_degrees(),
                reason,
            });
        }
        Ok(out)
    }

    /// The whole steady-turn curve for `δ ∈ [from, to]` (rad) by pseudo-arclength continuation,
    /// started from the steady state at the rudder angle nearest to 0 and continued towards both
    /// ends; folds are located by the engine. `opts.lambda_min`, `lambda_max` and `direction`
    /// are set here.
    pub fn continuation(
        &self,
        from: f64,
        to: f64,
        opts: &ContinuationOptions,
    ) -> Result<Spiral, SteadyError> {
        check_delta(from)?;
        check_delta(to)?;
        if !(from < to) {
            return Err(SteadyError::BadGrid {
                what: format!(
                    "the rudder range [{}, {}] deg must be increasing",
                    from.to_degrees(),
                    to.to_degrees()
                ),
            });
        }
        let d0 = 0f64.clamp(from, to);
        let start = self
            .solve(d0, &self.linear_guess(d0), &NewtonOptions::default())
            .map_err(|e| SteadyError::NoneInRange {
                from_deg: from.to_degrees(),
                to_deg: to.to_degrees(),
                reason: e.to_string(),
            })?;
        let prob = SpiralProblem { turns: self };
        let u0 = prob.pack(&Vector3::new(start.du, start.v, start.r));
        let mut o = *opts;
        o.lambda_min = from;
        o.lambda_max = to;
        let run = |direction: f64| -> Result<Option<Branch>, SteadyError> {
            if (direction < 0.0 && d0 <= from) || (direction > 0.0 && d0 >= to) {
                return Ok(None);
            }
            let mut oo = o;
            oo.direction = direction;
            cont::continuation(&prob, &u0, d0, &oo)
                .map(Some)
                .map_err(|e| SteadyError::Continuation(e.to_string()))
        };
        let lower = run(-1.0)?;
        let upper = run(1.0)?;
        // Branch A reversed, then branch B without its (shared) first point: one connected
        // curve, whichever ends each branch reached (on an S-curve the branch started towards
        // decreasing δ turns at a fold and ends at the upper end of the range).
        let mut points = Vec::new();
        let mut folds = Vec::new();
        let mut complete = true;
        let mut end = Vec::new();
        if let Some(b) = &lower {
            complete &= b.end.is_complete();
            end.push(format!("started towards decreasing delta: {}", b.end));
            for p in b.points.iter().rev() {
                let x = prob.unpack(&p.u);
                points.push(self.point(p.lambda, &x, p.newton_iters));
            }
            let f: Vec<_> = b.special_of(SpecialKind::Fold).collect();
            for f in f.iter().rev() {
                folds.push(prob.fold(f.lambda, &f.u));
            }
        }
        if let Some(b) = &upper {
            complete &= b.end.is_complete();
            end.push(format!("started towards increasing delta: {}", b.end));
            let skip = usize::from(lower.is_some());
            for p in b.points.iter().skip(skip) {
                let x = prob.unpack(&p.u);
                points.push(self.point(p.lambda, &x, p.newton_iters));
            }
            for f in b.special_of(SpecialKind::Fold) {
                folds.push(prob.fold(f.lambda, &f.u));
            }
        }
        // Orient the curve by increasing r.
        if points.len() > 1 && points[0].r > points[points.len() - 1].r {
            points.reverse();
            folds.reverse();
        }
        Ok(Spiral {
            points,
            folds,
            complete,
            end: end.join("; "),
        })
    }

    /// Newton for `(ū, v, δ)` at fixed yaw rate `r`.
    fn solve_at_r(
        &self,
        r: f64,
        guess: &Vector3<f64>,
        opts: &NewtonOptions,
    ) -> Result<(Vector3<f64>, usize), SteadyError> {
        // y = [ū, v, δ]
        let mut y = *guess;
        let res_of = |y: &Vector3<f64>| self.residual(&Vector3::new(y[0], y[1], r), y[2]);
        let mut res = res_of(&y);
        for it in 1..=opts.max_iter {
            let (j, jd) = self.jacobian(&Vector3::new(y[0], y[1], r), y[2]);
            let mut jy = j;
            jy.set_column(2, &jd);
            let step = jy.lu().solve(&(-res)).ok_or(SteadyError::Singular {
                delta_deg: y[2].to_degrees(),
                r,
            })?;
            let n0 = res.amax();
            let mut lambda = 1.0;
            let mut yn = y + step;
            let mut rn = res_of(&yn);
            let mut k = 0;
            while !(rn.amax() <= n0) && k < 30 && n0 > 0.0 {
                lambda *= 0.5;
                yn = y + step * lambda;
                rn = res_of(&yn);
                k += 1;
            }
            y = yn;
            res = rn;
            if !y.iter().all(|v| v.is_finite()) {
                break;
            }
            if (step * lambda).amax() <= opts.xtol * (1.0 + y.amax()) {
                return Ok((y, it));
            }
        }
        Err(SteadyError::NoConvergence {
            delta_deg: y[2].to_degrees(),
            iterations: opts.max_iter,
            residual: res.amax(),
            hint: " (at a prescribed yaw rate)",
        })
    }

    /// `dδ/dr` along the curve at a solution `y = [ū, v, δ]` for yaw rate `r`.
    fn ddelta_dr(&self, r: f64, y: &Vector3<f64>) -> Option<f64> {
        let (j, jd) = self.jacobian(&Vector3::new(y[0], y[1], r), y[2]);
        let jr = j.column(2).into_owned();
        let mut jy = j;
        jy.set_column(2, &jd);
        jy.lu().solve(&(-jr)).map(|t| t[2])
    }

    /// The steady-turn curve traced over a uniform grid of `n ≥ 2` yaw rates from `r_from` to
    /// `r_to` (prime), with its folds located to `xtol` by a secant search on `dδ/dr`.
    pub fn trace_by_yaw_rate(
        &self,
        r_from: f64,
        r_to: f64,
        n: usize,
        opts: &NewtonOptions,
    ) -> Result<Spiral, SteadyError> {
        if n < 2 || !(r_from.is_finite() && r_to.is_finite()) || r_from == r_to {
            return Err(SteadyError::BadGrid {
                what: format!(
                    "a yaw-rate grid needs n >= 2 finite, distinct end points: r = [{r_from}, \
                     {r_to}], n = {n}"
                ),
            });
        }
        let mut pts: Vec<(f64, Vector3<f64>, usize, f64)> = Vec::with_capacity(n);
        // Start from the linear relation δ = r / K about the straight course.
        let k = self.plant.linear_gain().unwrap_or(1.0);
        let mut guess = {
            let d0 = r_from / k;
            let g = self.linear_guess(d0);
            Vector3::new(g[0], g[1], d0)
        };
        for i in 0..n {
            let r = r_from + (r_to - r_from) * i as f64 / (n - 1) as f64;
            let (y, it) = self.solve_at_r(r, &guess, opts)?;
            check_delta(y[2])?;
            let slope = self.ddelta_dr(r, &y).unwrap_or(f64::NAN);
            pts.push((r, y, it, slope));
            guess = y;
        }
        let mut folds = Vec::new();
        for w in pts.windows(2) {
            let (ra, ya, _, sa) = w[0];
            let (rb, yb, _, sb) = w[1];
            if sa.is_finite() && sb.is_finite() && sa * sb < 0.0 {
                folds.push(self.refine_fold(ra, ya, sa, rb, yb, sb, opts)?);
            }
        }
        let points = pts
            .iter()
            .map(|(r, y, it, _)| self.point(y[2], &Vector3::new(y[0], y[1], *r), *it))
            .collect();
        Ok(Spiral {
            points,
            folds,
            complete: true,
            end: format!("yaw-rate grid r = [{r_from}, {r_to}] with {n} points"),
        })
    }

    /// Secant-bisection (Illinois) on `g(r) = dδ/dr` between two bracketing points.
    #[allow(clippy::too_many_arguments)]
    fn refine_fold(
        &self,
        mut ra: f64,
        mut ya: Vector3<f64>,
        mut ga: f64,
        mut rb: f64,
        mut yb: Vector3<f64>,
        mut gb: f64,
        opts: &NewtonOptions,
    ) -> Result<Fold, SteadyError> {
        let mut side = 0;
        for _ in 0..100 {
            let rc = (ra * gb - rb * ga) / (gb - ga);
            let guess = ya + (yb - ya) * ((rc - ra) / (rb - ra));
            let (yc, _) = self.solve_at_r(rc, &guess, opts)?;
            let gc = self.ddelta_dr(rc, &yc).unwrap_or(0.0);
            if gc == 0.0 || (rb - ra).abs() <= opts.xtol * (1.0 + rc.abs()) {
                ra = rc;
                ya = yc;
                break;
            }
            if gc * gb < 0.0 {
                ra = rb;
                ya = yb;
                ga = gb;
                rb = rc;
                yb = yc;
                gb = gc;
                side = 0;
            } else {
                rb = rc;
                yb = yc;
                gb = gc;
                if side == 1 {
                    ga *= 0.5;
                }
                side = 1;
            }
            if (rb - ra).abs() <= opts.xtol * (1.0 + rb.abs()) {
                ra = rb;
                ya = yb;
                break;
            }
        }
        Ok(Fold {
            delta: ya[2],
            r: ra,
            v: ya[1],
            du: ya[0],
        })
    }
}

/// The steady-turn residual as a continuation [`Problem`] in `λ = δ`: unknowns `[v, r]` (surge
/// frozen) or `[ū, v, r]`, residual rows divided by the mass `m` so that they are of the order of
/// the unknowns (the engine's tolerances are absolute).
struct SpiralProblem<'a> {
    turns: &'a SteadyTurns,
}

impl SpiralProblem<'_> {
    fn frozen(&self) -> bool {
        self.turns.frozen()
    }
    fn pack(&self, x: &Vector3<f64>) -> DVector<f64> {
        if self.frozen() {
            DVector::from_column_slice(&[x[1], x[2]])
        } else {
            DVector::from_column_slice(x.as_slice())
        }
    }
    fn unpack(&self, u: &DVector<f64>) -> Vector3<f64> {
        if self.frozen() {
            Vector3::new(0.0, u[0], u[1])
        } else {
            Vector3::new(u[0], u[1], u[2])
        }
    }
    fn fold(&self, delta: f64, u: &DVector<f64>) -> Fold {
        let x = self.unpack(u);
        Fold {
            delta,
            r: x[2],
            v: x[1],
            du: x[0],
        }
    }
}

impl Problem for SpiralProblem<'_> {
    fn dim(&self) -> usize {
        if self.frozen() { 2 } else { 3 }
    }

    fn residual(
        &self,
        u: &DVector<f64>,
        lambda: f64,
        out: &mut DVector<f64>,
    ) -> Result<(), EvalError> {
        let x = self.unpack(u);
        let f = self.turns.residual(&x, lambda) / self.turns.plant.mass_m();
        let off = if self.frozen() { 1 } else { 0 };
        for i in 0..self.dim() {
            out[i] = f[i + off];
        }
        if out.iter().all(|v| v.is_finite()) {
            Ok(())
        } else {
            Err(EvalError(format!(
                "non-finite steady-turn residual at delta = {lambda}"
            )))
        }
    }

    fn jacobian(
        &self,
        u: &DVector<f64>,
        lambda: f64,
        out: &mut DMatrix<f64>,
    ) -> Result<(), EvalError> {
        let x = self.unpack(u);
        let (j, jd) = self.turns.jacobian(&x, lambda);
        let s = 1.0 / self.turns.plant.mass_m();
        let off = if self.frozen() { 1 } else { 0 };
        let n = self.dim();
        for i in 0..n {
            for k in 0..n {
                out[(i, k)] = j[(i + off, k + off)] * s;
            }
            out[(i, n)] = jd[i + off] * s;
        }
        Ok(())
    }

    fn stability(&self, u: &DVector<f64>, lambda: f64) -> Option<Stability> {
        let (eig, _) = self.turns.eigenvalues(&self.unpack(u), lambda);
        Some(Stability::eigenvalues(
            eig.iter().map(|e| Complex::new(e[0], e[1])).collect(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::abkowitz::presets::{container_paper, container_unstable};
    use crate::continuation::ContinuationOptions;

    fn paper() -> SteadyTurns {
        SteadyTurns::new(Abkowitz::new(&container_paper(), SurgeMode::Frozen).unwrap())
    }

    #[test]
    fn a_steady_turn_has_zero_residual_and_matches_the_r_parametrisation() {
        let p = paper();
        let d = 20f64.to_radians();
        let t = p
            .solve(d, &p.linear_guess(d), &NewtonOptions::default())
            .unwrap();
        let res = p.residual(&Vector3::new(t.du, t.v, t.r), d);
        assert!(res.amax() < 1e-15, "{res:?}");
        assert!(t.stable);
        let (y, _) = p
            .solve_at_r(t.r, &Vector3::new(0.0, 0.0, 0.1), &NewtonOptions::default())
            .unwrap();
        assert!((y[2] - d).abs() < 1e-10 && (y[1] - t.v).abs() < 1e-10);
    }

    #[test]
    fn unstable_ship_has_folds_with_singular_jacobian() {
        let p = SteadyTurns::new(Abkowitz::new(&container_unstable(), SurgeMode::Frozen).unwrap());
        let s = p
            .trace_by_yaw_rate(-0.6, 0.6, 61, &NewtonOptions::default())
            .unwrap();
        assert_eq!(s.folds.len(), 2, "{:?}", s.folds);
        for f in &s.folds {
            let (j, _) = p.jacobian(&Vector3::new(f.du, f.v, f.r), f.delta);
            // det of the sway-yaw block vanishes at a fold; compare with its size elsewhere.
            let (j0, _) = p.jacobian(&Vector3::zeros(), 0.0);
            assert!(
                j.determinant().abs() < 1e-8 * j0.determinant().abs(),
                "{f:?}"
            );
        }
        // Odd symmetry of the folds.
        assert!((s.folds[0].delta + s.folds[1].delta).abs() < 1e-10);
        // The middle branch (through r = 0) is unstable, the outer ones stable.
        let mid = s.points.iter().find(|p| p.r.abs() < 1e-12).unwrap();
        assert!(!mid.stable && mid.n_unstable == 1);
        assert!(s.points[0].stable && s.points.last().unwrap().stable);
    }

    #[test]
    fn continuation_traces_the_s_curve_through_both_folds() {
        let p = SteadyTurns::new(Abkowitz::new(&container_unstable(), SurgeMode::Frozen).unwrap());
        let d = 35f64.to_radians();
        let s = p
            .continuation(-d, d, &ContinuationOptions::default())
            .unwrap();
        assert!(s.complete, "{}", s.end);
        assert_eq!(s.folds.len(), 2, "{:?}", s.folds);
        let by_r = p
            .trace_by_yaw_rate(-0.6, 0.6, 61, &NewtonOptions::default())
            .unwrap();
        for (a, b) in s.folds.iter().zip(&by_r.folds) {
            assert!((a.delta - b.delta).abs() < 1e-9, "{a:?} vs {b:?}");
            assert!((a.r - b.r).abs() < 1e-5, "{a:?} vs {b:?}");
        }
        // Ends of the curve at the ends of the range, r increasing along it.
        let first = &s.points[0];
        let last = s.points.last().unwrap();
        assert!((first.delta + d).abs() < 1e-9 && (last.delta - d).abs() < 1e-9);
        assert!(first.r < -0.5 && last.r > 0.5);
        assert!(s.points.windows(2).all(|w| w[1].r > w[0].r));
    }

    #[test]
    fn rudder_beyond_90_deg_is_an_error() {
        let p = paper();
        let e = p
            .sweep_delta(-1.7, 0.5, 3, &NewtonOptions::default())
            .unwrap_err();
        assert!(matches!(e, SteadyError::RudderRange { .. }), "{e}");
    }

    #[test]
    fn dynamic_surge_without_surge_damping_has_no_steady_turn() {
        // The paper data: X_u = 0 and X_uu < 0, so the surge force in a turn is never balanced.
        let p = SteadyTurns::new(Abkowitz::new(&container_paper(), SurgeMode::Dynamic).unwrap());
        let d = 10f64.to_radians();
        let e = p
            .sweep_delta(d, 2.0 * d, 3, &NewtonOptions::default())
            .unwrap_err();
        assert!(matches!(e, SteadyError::NoneInRange { .. }), "{e}");
        assert!(e.to_string().contains("frozen"));
    }

    #[test]
    fn dynamic_surge_with_damping_loses_speed_in_a_turn() {
        let mut s = container_paper();
        // Resistance on the total speed: X_uu (u0 + ū)^2 - X_uu u0^2 => X_u = 2 X_uu u0.
        s.coefficients.X_u = 2.0 * s.coefficients.X_uu;
        let p = SteadyTurns::new(Abkowitz::new(&s, SurgeMode::Dynamic).unwrap());
        let d = 20f64.to_radians();
        let t = p
            .solve(d, &p.linear_guess(d), &NewtonOptions::default())
            .unwrap();
        assert!(t.du < -0.05, "speed loss {}", t.du);
        assert!(t.stable && t.eigenvalues.len() == 3, "{t:?}");
    }
}
