//! The paper's single-harmonic balance (Eqs 18-25) and its slow-flow stability (ERRATA 14).
//!
//! With `y = A_c cos Ωt + A_s sin Ωt` (Eq 18) the balance of the first harmonic of Eq 17 is
//! Eq 20:
//! ```text
//! R_c = (α1 − Ω²) A_c + γ Ω A_s + ¾ α2 (A_c³ + A_c A_s²) − F = 0
//! R_s = (α1 − Ω²) A_s − γ Ω A_c + ¾ α2 (A_s³ + A_s A_c²)     = 0
//! ```
//! whose squared sum, with `a² = A_c² + A_s²`, is Eq 25. The ansatz has no constant term, so
//! Δ does not enter (ERRATA 14); the multi-harmonic balance ([`super::MultiHarmonic`]) keeps it.
//!
//! **Stability** (ERRATA 14): Eq 25 has no dynamics of its own; the eigenvalues are those of the
//! slow flow obtained by first-order averaging with slowly varying `A_c(t), A_s(t)` (constraint
//! `A_c' cos Ωt + A_s' sin Ωt = 0`):
//! ```text
//! A_c' =  R_s / (2Ω),    A_s' = −R_c / (2Ω).
//! ```
//! Its Jacobian has trace `−γ` (like the exact Floquet exponents, whose sum is `−γ`) and
//! determinant `det(∂R/∂A) / (4Ω²)`, so a fixed point loses stability exactly at a fold of the
//! balance (a real eigenvalue through 0); there is no Hopf point.

use crate::continuation::{EvalError, Problem, Stability};
use crate::models::DuffingParams;
use nalgebra::{Complex, DMatrix, DVector, Matrix2};

/// The single-harmonic balance (Eq 20) as a continuation problem: `u = (A_c, A_s)`, `λ = Ω`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SingleHarmonic {
    /// The coefficients of Eq 17 (Δ is not used).
    pub p: DuffingParams,
}

impl SingleHarmonic {
    /// The balance for the parameters `p`.
    pub fn new(p: DuffingParams) -> Self {
        Self { p }
    }

    /// `(R_c, R_s)` of Eq 20.
    pub fn balance(&self, ac: f64, as_: f64, omega: f64) -> (f64, f64) {
        let p = &self.p;
        let lin = p.alpha1 - omega * omega;
        let cub = 0.75 * p.alpha2 * (ac * ac + as_ * as_);
        (
            (lin + cub) * ac + p.gamma * omega * as_ - p.forcing,
            (lin + cub) * as_ - p.gamma * omega * ac,
        )
    }

    /// `∂(R_c, R_s)/∂(A_c, A_s)`.
    pub fn balance_jacobian(&self, ac: f64, as_: f64, omega: f64) -> Matrix2<f64> {
        let p = &self.p;
        let lin = p.alpha1 - omega * omega;
        let go = p.gamma * omega;
        let cross = 1.5 * p.alpha2 * ac * as_;
        Matrix2::new(
            lin + 0.75 * p.alpha2 * (3.0 * ac * ac + as_ * as_),
            go + cross,
            -go + cross,
            lin + 0.75 * p.alpha2 * (3.0 * as_ * as_ + ac * ac),
        )
    }

    /// The Jacobian of the slow flow `(A_c', A_s') = (R_s, −R_c) / (2Ω)` at a fixed point.
    pub fn slow_flow_jacobian(&self, ac: f64, as_: f64, omega: f64) -> Matrix2<f64> {
        let j = self.balance_jacobian(ac, as_, omega);
        let s = 0.5 / omega;
        Matrix2::new(s * j[(1, 0)], s * j[(1, 1)], -s * j[(0, 0)], -s * j[(0, 1)])
    }

    /// Eigenvalues of [`SingleHarmonic::slow_flow_jacobian`] (the paper's Fig 3(b)).
    pub fn eigenvalues(&self, ac: f64, as_: f64, omega: f64) -> [Complex<f64>; 2] {
        eigenvalues_2x2(&self.slow_flow_jacobian(ac, as_, omega))
    }

    /// The Eq 25 residual `[(α1 − Ω²) + ¾ α2 a²]² a² + γ² Ω² a² − F²`.
    pub fn eq25(&self, a: f64, omega: f64) -> f64 {
        let p = &self.p;
        let k = p.alpha1 - omega * omega + 0.75 * p.alpha2 * a * a;
        k * k * a * a + (p.gamma * omega * a).powi(2) - p.forcing * p.forcing
    }

    /// The corrected closed form (Eq 26, ERRATA 13): the two values of Ω² for amplitude `a`,
    /// `α1 − γ²/2 + ¾α2a² ± sqrt(F²/a² − γ²(α1 + ¾α2a²) + γ⁴/4)`; `None` where the root is
    /// imaginary (no response of that amplitude).
    pub fn omega_squared(&self, a: f64) -> Option<(f64, f64)> {
        let p = &self.p;
        let kappa = p.alpha1 + 0.75 * p.alpha2 * a * a;
        let g2 = p.gamma * p.gamma;
        let disc = (p.forcing / a).powi(2) - g2 * kappa + 0.25 * g2 * g2;
        if disc < 0.0 {
            return None;
        }
        let mid = kappa - 0.5 * g2;
        Some((mid - disc.sqrt(), mid + disc.sqrt()))
    }

    /// The response peak of Eq 25 in closed form: where the two roots of Eq 26 merge,
    /// `F²/a² = γ²(α1 + ¾α2a²) − γ⁴/4`, at `Ω² = α1 + ¾α2a² − γ²/2`. Returns `(Ω, a)`;
    /// `None` if there is no such point (e.g. α2 < 0 with a runaway response).
    pub fn closed_form_peak(&self) -> Option<(f64, f64)> {
        // In x = a²: (3/4) γ² α2 x² + (γ² α1 − γ⁴/4) x − F² = 0.
        let p = &self.p;
        let g2 = p.gamma * p.gamma;
        let qa = 0.75 * g2 * p.alpha2;
        let qb = g2 * p.alpha1 - 0.25 * g2 * g2;
        let qc = -p.forcing * p.forcing;
        let x = if qa.abs() < 1e-300 {
            -qc / qb
        } else {
            let d = qb * qb - 4.0 * qa * qc;
            if d < 0.0 {
                return None;
            }
            // The positive root, computed without cancellation.
            let q = -0.5 * (qb + qb.signum() * d.sqrt());
            let (r1, r2) = (q / qa, qc / q);
            if r1 > 0.0 { r1 } else { r2 }
        };
        if !(x > 0.0) {
            return None;
        }
        let w2 = p.alpha1 + 0.75 * p.alpha2 * x - 0.5 * g2;
        (w2 > 0.0).then(|| (w2.sqrt(), x.sqrt()))
    }

    /// All solutions `(A_c, A_s)` of Eq 20 at Ω, by increasing amplitude: the positive roots
    /// `x = a²` of the cubic form of Eq 25, `q²x³ + 2cq x² + (c² + γ²Ω²) x − F² = 0` with
    /// `c = α1 − Ω²`, `q = ¾α2`, and the phase from Eqs 23-24 (`F cos θ = c a + q a³`,
    /// `F sin θ = γΩa`). Empty for `F = 0` (the trivial solution).
    pub fn solutions(&self, omega: f64) -> Vec<(f64, f64)> {
        let p = &self.p;
        if p.forcing == 0.0 {
            return Vec::new();
        }
        let c = p.alpha1 - omega * omega;
        let q = 0.75 * p.alpha2;
        let go = p.gamma * omega;
        let mut xs = real_cubic_roots(q * q, 2.0 * c * q, c * c + go * go, -p.forcing * p.forcing);
        xs.retain(|x| *x > 0.0);
        xs.sort_by(f64::total_cmp);
        xs.into_iter()
            .map(|x| {
                let a = x.sqrt();
                let (cos_t, sin_t) = ((c * a + q * a * a * a) / p.forcing, go * a / p.forcing);
                (a * cos_t, a * sin_t)
            })
            .collect()
    }

    /// The linear response `(A_c, A_s)` at Ω (a starting guess far from resonance).
    pub fn linear_guess(&self, omega: f64) -> (f64, f64) {
        let p = &self.p;
        let re = p.alpha1 - omega * omega;
        let im = p.gamma * omega;
        let d = re * re + im * im;
        (p.forcing * re / d, p.forcing * im / d)
    }
}

/// The real roots of `a x³ + b x² + c x + d` (a quadratic or linear when `a = 0`), each polished
/// by Newton.
pub fn real_cubic_roots(a: f64, b: f64, c: f64, d: f64) -> Vec<f64> {
    let mut roots = Vec::new();
    if a == 0.0 {
        if b == 0.0 {
            if c != 0.0 {
                roots.push(-d / c);
            }
        } else {
            let disc = c * c - 4.0 * b * d;
            if disc >= 0.0 {
                let q = -0.5 * (c + c.signum() * disc.sqrt());
                roots.push(q / b);
                if q != 0.0 {
                    roots.push(d / q);
                }
            }
        }
        return roots;
    }
    // Depressed cubic t³ + P t + Q with x = t − b/(3a).
    let (b1, c1, d1) = (b / a, c / a, d / a);
    let shift = b1 / 3.0;
    let pp = c1 - b1 * b1 / 3.0;
    let qq = 2.0 * b1 * b1 * b1 / 27.0 - b1 * c1 / 3.0 + d1;
    let disc = (qq / 2.0).powi(2) + (pp / 3.0).powi(3);
    if disc > 0.0 {
        let sq = disc.sqrt();
        let u = (-qq / 2.0 + sq).cbrt();
        let v = (-qq / 2.0 - sq).cbrt();
        roots.push(u + v - shift);
    } else if pp == 0.0 {
        roots.push(-shift);
    } else {
        let r = 2.0 * (-pp / 3.0).sqrt();
        let arg = (3.0 * qq / (pp * r)).clamp(-1.0, 1.0);
        let phi = arg.acos() / 3.0;
        for k in 0..3 {
            roots.push(r * (phi - std::f64::consts::TAU * k as f64 / 3.0).cos() - shift);
        }
    }
    for x in roots.iter_mut() {
        for _ in 0..3 {
            let f = ((a * *x + b) * *x + c) * *x + d;
            let df = (3.0 * a * *x + 2.0 * b) * *x + c;
            if df == 0.0 {
                break;
            }
            *x -= f / df;
        }
    }
    roots
}

/// The eigenvalues of a real 2×2 matrix, ordered by increasing real part (then imaginary part).
pub fn eigenvalues_2x2(m: &Matrix2<f64>) -> [Complex<f64>; 2] {
    let tr = m[(0, 0)] + m[(1, 1)];
    let det = m[(0, 0)] * m[(1, 1)] - m[(0, 1)] * m[(1, 0)];
    let half = 0.5 * tr;
    let disc = half * half - det;
    if disc >= 0.0 {
        let r = disc.sqrt();
        // The larger-magnitude root first, then the other from the product (no cancellation).
        let big = if half >= 0.0 { half + r } else { half - r };
        let small = if big != 0.0 { det / big } else { 0.0 };
        let (a, b) = if big <= small {
            (big, small)
        } else {
            (small, big)
        };
        [Complex::new(a, 0.0), Complex::new(b, 0.0)]
    } else {
        let i = (-disc).sqrt();
        [Complex::new(half, -i), Complex::new(half, i)]
    }
}

impl Problem for SingleHarmonic {
    fn dim(&self) -> usize {
        2
    }

    fn residual(
        &self,
        u: &DVector<f64>,
        omega: f64,
        out: &mut DVector<f64>,
    ) -> Result<(), EvalError> {
        let (rc, rs) = self.balance(u[0], u[1], omega);
        out[0] = rc;
        out[1] = rs;
        Ok(())
    }

    fn jacobian(
        &self,
        u: &DVector<f64>,
        omega: f64,
        out: &mut DMatrix<f64>,
    ) -> Result<(), EvalError> {
        let (ac, as_) = (u[0], u[1]);
        let j = self.balance_jacobian(ac, as_, omega);
        out.view_mut((0, 0), (2, 2)).copy_from(&j);
        out[(0, 2)] = -2.0 * omega * ac + self.p.gamma * as_;
        out[(1, 2)] = -2.0 * omega * as_ - self.p.gamma * ac;
        Ok(())
    }

    fn stability(&self, u: &DVector<f64>, omega: f64) -> Option<Stability> {
        Some(Stability::eigenvalues(
            self.eigenvalues(u[0], u[1], omega).to_vec(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::continuation::finite_difference_jacobian;
    use proptest::prelude::*;

    fn fig3(forcing: f64) -> DuffingParams {
        DuffingParams {
            gamma: 0.0228,
            alpha1: 0.6457,
            alpha2: 0.0716,
            delta: 0.0,
            forcing,
        }
    }

    #[test]
    fn eigenvalues_2x2_cases() {
        let e = eigenvalues_2x2(&Matrix2::new(1.0, 2.0, 3.0, 4.0));
        let s = 33f64.sqrt();
        assert!((e[0].re - (5.0 - s) / 2.0).abs() < 1e-15 && e[0].im == 0.0);
        assert!((e[1].re - (5.0 + s) / 2.0).abs() < 1e-14);
        let e = eigenvalues_2x2(&Matrix2::new(-0.1, 1.0, -1.0, -0.1));
        assert_eq!(e[0], Complex::new(-0.1, -1.0));
        assert_eq!(e[1], Complex::new(-0.1, 1.0));
    }

    #[test]
    fn slow_flow_trace_is_minus_gamma_and_det_follows_the_balance() {
        let h = SingleHarmonic::new(fig3(0.0358));
        let (ac, as_, w) = (0.3, -0.2, 0.9);
        let j = h.slow_flow_jacobian(ac, as_, w);
        assert!((j.trace() + 0.0228).abs() < 1e-15);
        let d = h.balance_jacobian(ac, as_, w).determinant() / (4.0 * w * w);
        assert!((j.determinant() - d).abs() < 1e-15);
        let e = h.eigenvalues(ac, as_, w);
        assert!((e[0].re + e[1].re + 0.0228).abs() < 1e-15);
    }

    #[test]
    fn solutions_at_fixed_omega_solve_eq20() {
        let h = SingleHarmonic::new(fig3(0.0358));
        // Inside the hysteresis window there are three; outside one.
        let three = h.solutions(0.87);
        assert_eq!(three.len(), 3);
        for (ac, as_) in three {
            let (rc, rs) = h.balance(ac, as_, 0.87);
            assert!(rc.abs() < 1e-14 && rs.abs() < 1e-14, "{rc} {rs}");
        }
        assert_eq!(h.solutions(0.5).len(), 1);
        let r = real_cubic_roots(1.0, -6.0, 11.0, -6.0);
        assert_eq!(r.len(), 3);
        for want in [1.0, 2.0, 3.0] {
            assert!(r.iter().any(|x| (x - want).abs() < 1e-14));
        }
    }

    #[test]
    fn closed_form_peak_satisfies_eq25_at_a_double_root() {
        let h = SingleHarmonic::new(fig3(0.0358));
        let (w, a) = h.closed_form_peak().unwrap();
        assert!(h.eq25(a, w).abs() < 1e-15);
        let (w1, w2) = h.omega_squared(a).unwrap();
        assert!((w1 - w2).abs() < 1e-9, "{w1} {w2}");
        // Slightly larger amplitudes have no response.
        assert!(h.omega_squared(a * (1.0 + 1e-6)).is_none());
    }

    proptest! {
        #[test]
        fn jacobian_matches_finite_differences(
            ac in -2.0f64..2.0, as_ in -2.0f64..2.0, w in 0.1f64..2.0, f in 0.0f64..0.5,
        ) {
            let h = SingleHarmonic::new(fig3(f));
            let u = DVector::from_vec(vec![ac, as_]);
            let mut a = DMatrix::zeros(2, 3);
            let mut b = DMatrix::zeros(2, 3);
            h.jacobian(&u, w, &mut a).unwrap();
            finite_difference_jacobian(&h, &u, w, &mut b).unwrap();
            prop_assert!((a - b).amax() < 1e-8);
        }
    }
}
