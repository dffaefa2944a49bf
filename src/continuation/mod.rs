//! One continuation engine for every residual `F(u, λ) = 0` (harmonic balance, shooting,
//! steady turns), in the manner of BifurcationKit.jl: a [`Problem`] says *what* is solved,
//! [`ContinuationOptions`] say *how*, [`continuation`] drives, and the result is a plain-data
//! [`Branch`] (points with stability, special points, the reason it ended).
//!
//! # Method
//! Pseudo-arclength predictor–corrector on the curve `X(s) = (u(s), λ(s))` in `R^(n+1)`:
//! - **tangent** `τ`: the null vector of the extended Jacobian `J = [F_u | F_λ]` (`n × (n+1)`),
//!   from the bordered system `[J; τ_prevᵀ] z = e_(n+1)`, normalised, oriented so that
//!   `τ · τ_prev > 0` (the first tangent points towards increasing λ, or decreasing with
//!   [`ContinuationOptions::direction`] `= -1`);
//! - **predictor** `X_i + ds τ_i`; **corrector**: Newton on `F(X) = 0`,
//!   `τ_i · (X − X_i) = ds` with the bordered Jacobian `[J; τ_iᵀ]`;
//! - **step control**: a step is rejected (and `ds` halved) when Newton fails, the residual
//!   cannot be evaluated, or the tangent turns by more than [`ContinuationOptions::max_turn`];
//!   an accepted step grows `ds` by [`ContinuationOptions::grow`] when Newton needed at most
//!   [`ContinuationOptions::newton_target`] iterations and shrinks it by 0.7 when it needed
//!   more than `newton_target + 2`. Below [`ContinuationOptions::ds_min`] the branch ends with
//!   [`EndReason::StepTooSmall`] — a stall is a clearly marked end, never a silent truncation.
//!
//! Because the parameter is an unknown, the branch passes through turning points (folds).
//!
//! # Special points
//! Test functions are evaluated at every accepted point; a sign change between two points is
//! located by Illinois regula falsi (bisection for counts) on the arclength of the step, each
//! trial point corrected onto the curve, until the arclength bracket is below
//! [`ContinuationOptions::locate_tol`]. Near a fold `λ(s)` is quadratic in `s`, so the fold's λ is
//! accurate to far better than the bracket.
//! - [`SpecialKind::Fold`]: the λ-component of the tangent changes sign.
//! - [`SpecialKind::BranchPoint`]: `det [J; τᵀ]` changes sign (a simple branch point).
//! - From [`Problem::stability`] (if supplied): [`SpecialKind::SaddleNode`] (a real eigenvalue
//!   through 0, test `Re Π λ_i`, or a real multiplier through +1, test `Re Π (μ_i − 1)`),
//!   [`SpecialKind::PeriodDoubling`] (a multiplier through −1, test `Re Π (μ_i + 1)`),
//!   [`SpecialKind::Hopf`] / [`SpecialKind::NeimarkSacker`] (a change in the number of complex
//!   eigenvalues with `Re λ > 0` / complex multipliers with `|μ| > 1`).
//!
//! A trial point whose tangent turns by more than `max_turn` is rejected (a likely jump to
//! another branch), so near a branch point — where Newton may land on either branch — location
//! stops about `√newton_tol` from it and the point is marked `converged: false`.
//!
//! For an exact problem a saddle-node coincides with a fold or a branch point; for an
//! approximate one (a truncated harmonic balance whose multipliers come from a time
//! integration) the two are reported separately, and their distance measures the truncation.

mod engine;
#[cfg(test)]
mod tests;

pub use engine::{NewtonFailure, NewtonSolution, continuation, newton, point_along};

use nalgebra::{Complex, DMatrix, DVector};
use std::fmt;

/// A failure to evaluate the residual or Jacobian at one point (e.g. a time integration inside a
/// shooting residual diverged). The engine treats it like a failed Newton step: it shortens the
/// step.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct EvalError(pub String);

/// A parametrised nonlinear system `F(u, λ) = 0`, `F: R^n × R → R^n`.
pub trait Problem {
    /// The number of unknowns `n` (and of equations).
    fn dim(&self) -> usize;

    /// Writes `F(u, λ)` into `out` (length [`Problem::dim`]).
    fn residual(
        &self,
        u: &DVector<f64>,
        lambda: f64,
        out: &mut DVector<f64>,
    ) -> Result<(), EvalError>;

    /// Writes the extended Jacobian `[∂F/∂u | ∂F/∂λ]` (`n × (n+1)`) into `out`.
    ///
    /// The default uses central differences with step `ε^(1/3) · max(1, |x_j|)`; override it with
    /// the exact Jacobian where one is available (and test it against this default).
    fn jacobian(
        &self,
        u: &DVector<f64>,
        lambda: f64,
        out: &mut DMatrix<f64>,
    ) -> Result<(), EvalError> {
        finite_difference_jacobian(self, u, lambda, out)
    }

    /// The linear stability of the solution `(u, λ)`, if the problem knows it (eigenvalues of a
    /// flow's Jacobian or Floquet multipliers of a periodic orbit). `None` by default: the branch
    /// then carries no stability labels and no stability-based special points.
    fn stability(&self, _u: &DVector<f64>, _lambda: f64) -> Option<Stability> {
        None
    }
}

/// Central-difference extended Jacobian `[∂F/∂u | ∂F/∂λ]` of any [`Problem`].
pub fn finite_difference_jacobian<P: Problem + ?Sized>(
    p: &P,
    u: &DVector<f64>,
    lambda: f64,
    out: &mut DMatrix<f64>,
) -> Result<(), EvalError> {
    let n = p.dim();
    let h0 = f64::EPSILON.cbrt();
    let mut up = u.clone();
    let mut fp = DVector::zeros(n);
    let mut fm = DVector::zeros(n);
    for j in 0..=n {
        let xj = if j < n { u[j] } else { lambda };
        let h = h0 * xj.abs().max(1.0);
        if j < n {
            up[j] = xj + h;
            p.residual(&up, lambda, &mut fp)?;
            up[j] = xj - h;
            p.residual(&up, lambda, &mut fm)?;
            up[j] = xj;
        } else {
            p.residual(u, lambda + h, &mut fp)?;
            p.residual(u, lambda - h, &mut fm)?;
        }
        for i in 0..n {
            out[(i, j)] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    Ok(())
}

/// What the stability values are.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum StabilityKind {
    /// Eigenvalues of a flow's Jacobian at an equilibrium: stable when all `Re λ < 0`.
    Eigenvalues,
    /// Floquet multipliers of a periodic orbit: stable when all `|μ| < 1`.
    Multipliers,
}

/// Linear stability of one solution.
#[derive(Debug, Clone, PartialEq)]
pub struct Stability {
    /// Eigenvalues or multipliers.
    pub kind: StabilityKind,
    /// The values, in the order the problem supplies them.
    pub values: Vec<Complex<f64>>,
}

impl Stability {
    /// Stability from the eigenvalues of a flow's Jacobian.
    pub fn eigenvalues(values: Vec<Complex<f64>>) -> Self {
        Self {
            kind: StabilityKind::Eigenvalues,
            values,
        }
    }

    /// Stability from Floquet multipliers.
    pub fn multipliers(values: Vec<Complex<f64>>) -> Self {
        Self {
            kind: StabilityKind::Multipliers,
            values,
        }
    }

    /// How many values are on the unstable side (`Re λ > 0` or `|μ| > 1`).
    pub fn n_unstable(&self) -> usize {
        self.values.iter().filter(|v| self.is_unstable(v)).count()
    }

    /// Whether no value is on the unstable side.
    pub fn is_stable(&self) -> bool {
        self.n_unstable() == 0
    }

    fn is_unstable(&self, v: &Complex<f64>) -> bool {
        match self.kind {
            StabilityKind::Eigenvalues => v.re > 0.0,
            StabilityKind::Multipliers => v.norm() > 1.0,
        }
    }

    /// The saddle-node test: `Re Π λ_i` or `Re Π (μ_i − 1)`.
    pub fn saddle_node_test(&self) -> f64 {
        let one = Complex::new(1.0, 0.0);
        let prod = self.values.iter().fold(one, |acc, v| match self.kind {
            StabilityKind::Eigenvalues => acc * v,
            StabilityKind::Multipliers => acc * (v - one),
        });
        prod.re
    }

    /// The period-doubling test `Re Π (μ_i + 1)` (multipliers only).
    pub fn period_doubling_test(&self) -> Option<f64> {
        match self.kind {
            StabilityKind::Eigenvalues => None,
            StabilityKind::Multipliers => {
                let one = Complex::new(1.0, 0.0);
                Some(self.values.iter().fold(one, |acc, v| acc * (v + one)).re)
            }
        }
    }

    /// The number of non-real values on the unstable side (Hopf / Neimark–Sacker count).
    pub fn complex_unstable(&self) -> usize {
        self.values
            .iter()
            .filter(|v| v.im.abs() > 1e-12 * v.norm().max(1e-300) && self.is_unstable(v))
            .count()
    }
}

/// Options of [`continuation`]. Arclength is measured in the Euclidean norm of `(u, λ)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContinuationOptions {
    /// First arclength step. Default 0.01.
    pub ds0: f64,
    /// Smallest step before the branch ends with [`EndReason::StepTooSmall`]. Default 1e-8.
    pub ds_min: f64,
    /// Largest step. Default 0.05.
    pub ds_max: f64,
    /// Lower end of the parameter range. Default −∞.
    pub lambda_min: f64,
    /// Upper end of the parameter range. Default +∞.
    pub lambda_max: f64,
    /// +1: start towards increasing λ; −1: towards decreasing λ. Default +1.
    pub direction: f64,
    /// The branch ends with [`EndReason::LeftBounds`] when `|u|_∞` exceeds this. Default 1e8.
    pub u_max: f64,
    /// Maximum number of branch points (including the first). Default 2000.
    pub max_points: usize,
    /// Newton converges when `|F|_∞ ≤ newton_tol` and the last update `|δ|_∞ ≤ newton_step_tol`.
    /// Default 1e-11.
    pub newton_tol: f64,
    /// See `newton_tol`; the update criterion keeps solutions accurate where `F` is flat (near
    /// branch points a residual of ε means an error of √ε). Default 1e-9.
    pub newton_step_tol: f64,
    /// Newton iterations per corrector before the step counts as failed. Default 12.
    pub max_newton_iters: usize,
    /// Accepted steps that needed at most this many Newton iterations grow the step. Default 3.
    pub newton_target: usize,
    /// Growth factor of the step after an easy corrector. Default 1.5.
    pub grow: f64,
    /// Largest angle (radians) between consecutive tangents; a sharper turn rejects the step.
    /// Default 0.3.
    pub max_turn: f64,
    /// Arclength bracket below which a special point counts as located. Default 1e-10.
    pub locate_tol: f64,
    /// Maximum iterations of the special-point locator. Default 80.
    pub locate_max_iters: usize,
    /// Whether to detect and locate special points at all. Default true.
    pub detect_special: bool,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        Self {
            ds0: 0.01,
            ds_min: 1e-8,
            ds_max: 0.05,
            lambda_min: f64::NEG_INFINITY,
            lambda_max: f64::INFINITY,
            direction: 1.0,
            u_max: 1e8,
            max_points: 2000,
            newton_tol: 1e-11,
            newton_step_tol: 1e-9,
            max_newton_iters: 12,
            newton_target: 3,
            grow: 1.5,
            max_turn: 0.3,
            locate_tol: 1e-10,
            locate_max_iters: 80,
            detect_special: true,
        }
    }
}

impl ContinuationOptions {
    /// Checks every option; the message names the option and its value.
    pub fn validate(&self) -> Result<(), ContinuationError> {
        let bad = |s: String| Err(ContinuationError::InvalidOption(s));
        if !(self.ds_min.is_finite() && self.ds_min > 0.0) {
            return bad(format!("ds_min = {} must be finite and > 0", self.ds_min));
        }
        if !(self.ds_max.is_finite() && self.ds_max >= self.ds_min) {
            return bad(format!(
                "ds_max = {} must be finite and >= ds_min = {}",
                self.ds_max, self.ds_min
            ));
        }
        if !(self.ds0 >= self.ds_min && self.ds0 <= self.ds_max) {
            return bad(format!(
                "ds0 = {} must lie in [ds_min, ds_max] = [{}, {}]",
                self.ds0, self.ds_min, self.ds_max
            ));
        }
        if !(self.lambda_min < self.lambda_max) {
            return bad(format!(
                "lambda_min = {} must be < lambda_max = {}",
                self.lambda_min, self.lambda_max
            ));
        }
        if !(self.direction == 1.0 || self.direction == -1.0) {
            return bad(format!("direction = {} must be +1 or -1", self.direction));
        }
        if !(self.u_max > 0.0) {
            return bad(format!("u_max = {} must be > 0", self.u_max));
        }
        if self.max_points < 2 {
            return bad(format!("max_points = {} must be >= 2", self.max_points));
        }
        if !(self.newton_tol.is_finite() && self.newton_tol > 0.0) {
            return bad(format!(
                "newton_tol = {} must be finite and > 0",
                self.newton_tol
            ));
        }
        if !(self.newton_step_tol > 0.0) {
            return bad(format!(
                "newton_step_tol = {} must be > 0",
                self.newton_step_tol
            ));
        }
        if self.max_newton_iters == 0 {
            return bad("max_newton_iters must be >= 1".into());
        }
        if !(self.grow >= 1.0 && self.grow.is_finite()) {
            return bad(format!("grow = {} must be finite and >= 1", self.grow));
        }
        if !(self.max_turn > 0.0 && self.max_turn <= std::f64::consts::PI) {
            return bad(format!("max_turn = {} must be in (0, π]", self.max_turn));
        }
        if !(self.locate_tol.is_finite() && self.locate_tol > 0.0) {
            return bad(format!(
                "locate_tol = {} must be finite and > 0",
                self.locate_tol
            ));
        }
        Ok(())
    }
}

/// One point of a branch.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// The parameter λ.
    pub lambda: f64,
    /// The solution `u`.
    pub u: DVector<f64>,
    /// Arclength from the first point.
    pub s: f64,
    /// The unit tangent `(du/ds, dλ/ds)` (length n+1).
    pub tangent: DVector<f64>,
    /// Whether the solution is stable (`None` when the problem supplies no stability).
    pub stable: Option<bool>,
    /// Eigenvalues or multipliers on the unstable side (0 when unknown).
    pub n_unstable: usize,
    /// The stability values, when supplied.
    pub stability: Option<Stability>,
    /// Newton iterations of the corrector that produced this point.
    pub newton_iters: usize,
    /// The arclength step that led here (0 for the first point).
    pub ds: f64,
    /// `|F|_∞` at the point.
    pub residual_norm: f64,
}

/// Kinds of special points.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
pub enum SpecialKind {
    /// Turning point in λ (the λ-component of the tangent changes sign).
    Fold,
    /// Simple branch point (the bordered Jacobian determinant changes sign).
    BranchPoint,
    /// A real eigenvalue through 0 or a real multiplier through +1.
    SaddleNode,
    /// A real multiplier through −1.
    PeriodDoubling,
    /// A complex pair of eigenvalues crosses the imaginary axis.
    Hopf,
    /// A complex pair of multipliers crosses the unit circle.
    NeimarkSacker,
}

impl SpecialKind {
    /// Lower-case name for tables (`fold`, `branch_point`, ...).
    pub fn name(&self) -> &'static str {
        match self {
            SpecialKind::Fold => "fold",
            SpecialKind::BranchPoint => "branch_point",
            SpecialKind::SaddleNode => "saddle_node",
            SpecialKind::PeriodDoubling => "period_doubling",
            SpecialKind::Hopf => "hopf",
            SpecialKind::NeimarkSacker => "neimark_sacker",
        }
    }
}

impl fmt::Display for SpecialKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A located special point.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialPoint {
    /// What it is.
    pub kind: SpecialKind,
    /// The parameter λ at the point.
    pub lambda: f64,
    /// The solution at the point.
    pub u: DVector<f64>,
    /// Index in [`Branch::points`] of the point just before it.
    pub index: usize,
    /// Arclength from the first point.
    pub s: f64,
    /// Whether the locator reached [`ContinuationOptions::locate_tol`] (otherwise the point is
    /// the best estimate when it stopped).
    pub converged: bool,
    /// The achieved accuracy in λ: the largest distance from `lambda` to λ at the ends of the
    /// locator's final bracket (NaN when the locator never bracketed the point).
    pub lambda_error: f64,
    /// Stability at the located point, when supplied.
    pub stability: Option<Stability>,
}

/// Why a branch ended.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EndReason {
    /// λ left `[lambda_min, lambda_max]`; the last point lies on the boundary `lambda`.
    LeftRange {
        /// The boundary value reached.
        lambda: f64,
    },
    /// `|u|_∞` exceeded [`ContinuationOptions::u_max`].
    LeftBounds {
        /// λ where it happened.
        lambda: f64,
        /// The norm reached.
        norm: f64,
    },
    /// [`ContinuationOptions::max_points`] points were computed.
    MaxPoints,
    /// The step fell below [`ContinuationOptions::ds_min`] (Newton kept failing or the branch
    /// turned too sharply) — the continuation stalled here.
    StepTooSmall {
        /// λ of the last accepted point.
        lambda: f64,
        /// The step that was too small.
        ds: f64,
    },
    /// The branch came back to its first point (a closed curve).
    ClosedLoop,
}

impl EndReason {
    /// Whether the branch ended normally (left the range or closed), as opposed to a stall, a
    /// point limit or a blow-up.
    pub fn is_complete(&self) -> bool {
        matches!(self, EndReason::LeftRange { .. } | EndReason::ClosedLoop)
    }
}

impl fmt::Display for EndReason {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EndReason::LeftRange { lambda } => write!(f, "reached the range end λ = {lambda}"),
            EndReason::LeftBounds { lambda, norm } => write!(
                f,
                "solution norm {norm:.3e} exceeded u_max at λ = {lambda}; raise u_max or \
                 narrow the range"
            ),
            EndReason::MaxPoints => write!(f, "point limit reached; raise max_points"),
            EndReason::StepTooSmall { lambda, ds } => write!(
                f,
                "STALLED at λ = {lambda}: step {ds:.3e} below ds_min (Newton failed or the \
                 branch turned too sharply); lower ds_min or loosen newton_tol"
            ),
            EndReason::ClosedLoop => write!(f, "the branch closed on itself"),
        }
    }
}

/// A computed branch: plain data.
#[derive(Debug, Clone, PartialEq)]
pub struct Branch {
    /// The points in arclength order.
    pub points: Vec<BranchPoint>,
    /// The special points in arclength order.
    pub special: Vec<SpecialPoint>,
    /// Why the continuation stopped.
    pub end: EndReason,
    /// Work counters.
    pub stats: ContinuationStats,
}

impl Branch {
    /// The special points of one kind.
    pub fn special_of(&self, kind: SpecialKind) -> impl Iterator<Item = &SpecialPoint> {
        self.special.iter().filter(move |s| s.kind == kind)
    }
}

/// Work counters of a continuation.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize)]
pub struct ContinuationStats {
    /// Newton iterations in total (steps, initial solve and special-point location).
    pub newton_iters: u64,
    /// Residual evaluations.
    pub residual_evals: u64,
    /// Jacobian evaluations.
    pub jacobian_evals: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
}

impl fmt::Display for ContinuationStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} Newton iterations, {} residual and {} Jacobian evaluations, {} rejected steps",
            self.newton_iters, self.residual_evals, self.jacobian_evals, self.rejected_steps
        )
    }
}

/// Why a continuation could not start.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ContinuationError {
    /// An option is out of range.
    #[error("invalid continuation option: {0}")]
    InvalidOption(String),
    /// The starting guess has the wrong length.
    #[error("starting point has {got} components, the problem has {expected} unknowns")]
    DimensionMismatch {
        /// Problem dimension.
        expected: usize,
        /// Length supplied.
        got: usize,
    },
    /// λ0 lies outside the range.
    #[error("starting parameter λ0 = {lambda} lies outside [{min}, {max}]")]
    StartOutsideRange {
        /// λ0.
        lambda: f64,
        /// lambda_min.
        min: f64,
        /// lambda_max.
        max: f64,
    },
    /// Newton at fixed λ0 did not converge from the starting guess.
    #[error(
        "no solution found at the start λ0 = {lambda}: Newton stopped after {iters} iterations \
         with |F| = {residual:.3e} ({reason}); give a better starting guess or another range"
    )]
    NoStartingSolution {
        /// λ0.
        lambda: f64,
        /// Iterations done.
        iters: usize,
        /// The residual norm reached.
        residual: f64,
        /// Why Newton stopped.
        reason: String,
    },
    /// The Jacobian at the starting solution is singular (no unique tangent).
    #[error("the extended Jacobian at the starting point λ0 = {lambda} is singular")]
    SingularStart {
        /// λ0.
        lambda: f64,
    },
}
