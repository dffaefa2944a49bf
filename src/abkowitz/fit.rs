//! The maneuvering characteristic `H(r)` (Eq 12) fitted to steady turns:
//! least squares of `δ = a r + b r² + c r³ + d` (δ in rad, r prime).
//!
//! ERRATA 7: the paper's printed `a = 1.6, b = −0.052, c = 2.7, d = −0.00057` cannot be
//! reproduced from Table 1 in any combination of units. The Abkowitz model with Table 1 data is
//! odd-symmetric (no `Y_0`, `N_0` or even-order terms in v, r, δ), so its steady-turn curve has
//! `b = d = 0` exactly; a fit over `|δ| ≤ 35°` gives roughly `a = 0.44, c = 3.97`. The slope at
//! `r = 0` of the true curve is `1/K` (Nomoto's K); the fitted `a` differs from it because a cubic
//! fitted over a wide range trades slope at the origin for the fit at large r — the
//! [`HFit::linear_limit`] check reports both.

use crate::ship::ManeuveringCurve;
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// Why a fit cannot be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Fewer than 4 distinct points.
    #[error("the H(r) fit needs at least 4 steady turns with distinct r; got {n}")]
    TooFewPoints {
        /// Points supplied.
        n: usize,
    },
    /// A point is not finite.
    #[error("steady turn {index} is not finite (r = {r}, delta = {delta})")]
    NonFinite {
        /// Its index.
        index: usize,
        /// Its r.
        r: f64,
        /// Its δ.
        delta: f64,
    },
    /// The least-squares problem is rank deficient.
    #[error("the H(r) least-squares problem is rank deficient (the r values span too little)")]
    RankDeficient,
}

/// The result of the H(r) fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct HFit {
    /// Linear coefficient a.
    pub a: f64,
    /// Quadratic coefficient b.
    pub b: f64,
    /// Cubic coefficient c.
    pub c: f64,
    /// Constant d.
    pub d: f64,
    /// Root-mean-square residual of δ (rad).
    pub rms_residual: f64,
    /// Largest |residual| of δ (rad).
    pub max_residual: f64,
    /// Number of points.
    pub n_points: usize,
    /// Smallest r fitted.
    pub r_min: f64,
    /// Largest r fitted.
    pub r_max: f64,
}

/// The linear-limit check: the fit's slope at `r = 0` against `1/K`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LinearLimit {
    /// `dH/dr` at 0 = a.
    pub slope_at_zero: f64,
    /// `1/K` from the Nomoto constants.
    pub inverse_k: f64,
    /// `a K − 1`.
    pub relative_error: f64,
}

impl HFit {
    /// The fitted curve as the parameter chain's [`ManeuveringCurve`].
    pub fn curve(&self) -> ManeuveringCurve {
        ManeuveringCurve {
            a: self.a,
            b: self.b,
            c: self.c,
            d: self.d,
        }
    }

    /// The slope at 0 against `1/K`.
    pub fn linear_limit(&self, k: f64) -> LinearLimit {
        LinearLimit {
            slope_at_zero: self.a,
            inverse_k: 1.0 / k,
            relative_error: self.a * k - 1.0,
        }
    }
}

/// Least squares of `δ = a r + b r² + c r³ + d` over the points `(r, δ)` (by SVD of the column-
/// scaled design matrix).
pub fn fit_h(points: &[(f64, f64)]) -> Result<HFit, FitError> {
    let n = points.len();
    for (i, &(r, d)) in points.iter().enumerate() {
        if !(r.is_finite() && d.is_finite()) {
            return Err(FitError::NonFinite {
                index: i,
                r,
                delta: d,
            });
        }
    }
    let mut rs: Vec<f64> = points.iter().map(|p| p.0).collect();
    rs.sort_by(|a, b| a.total_cmp(b));
    rs.dedup();
    if rs.len() < 4 {
        return Err(FitError::TooFewPoints { n: rs.len() });
    }
    let scale = points.iter().map(|p| p.0.abs()).fold(0.0, f64::max);
    // Columns: 1, s, s², s³ with s = r / scale.
    let a = DMatrix::from_fn(n, 4, |i, j| (points[i].0 / scale).powi(j as i32));
    let y = DVector::from_iterator(n, points.iter().map(|p| p.1));
    let svd = a.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let smin = svd.singular_values.min();
    if !(smin > 1e-12 * smax) {
        return Err(FitError::RankDeficient);
    }
    let coef = svd
        .solve(&y, 1e-14 * smax)
        .map_err(|_| FitError::RankDeficient)?;
    let res = &a * &coef - &y;
    let rms = (res.norm_squared() / n as f64).sqrt();
    let max = res.amax();
    Ok(HFit {
        d: coef[0],
        a: coef[1] / scale,
        b: coef[2] / (scale * scale),
        c: coef[3] / (scale * scale * scale),
        rms_residual: rms,
        max_residual: max,
        n_points: n,
        r_min: rs[0],
        r_max: rs[rs.len() - 1],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_an_exact_cubic() {
        let (a, b, c, d) = (0.44, -0.05, 3.97, 0.001);
        let pts: Vec<(f64, f64)> = (0..41)
            .map(|i| {
                let r = -0.6 + 0.03 * i as f64;
                (r, a * r + b * r * r + c * r * r * r + d)
            })
            .collect();
        let f = fit_h(&pts).unwrap();
        assert!((f.a - a).abs() < 1e-12 && (f.b - b).abs() < 1e-12);
        assert!((f.c - c).abs() < 1e-11 && (f.d - d).abs() < 1e-13);
        assert!(f.rms_residual < 1e-14);
    }

    #[test]
    fn least_squares_of_a_quintic_is_orthogonal() {
        // Normal equations: the residual is orthogonal to every basis function.
        let pts: Vec<(f64, f64)> = (0..30)
            .map(|i| {
                let r = -0.5 + i as f64 / 29.0;
                (r, r + r.powi(5))
            })
            .collect();
        let f = fit_h(&pts).unwrap();
        for k in 0..4 {
            let dot: f64 = pts
                .iter()
                .map(|&(r, d)| (f.curve().eval(r) - d) * r.powi(k))
                .sum();
            assert!(dot.abs() < 1e-13, "k = {k}: {dot}");
        }
        assert!(f.rms_residual > 1e-4);
    }

    #[test]
    fn too_few_points() {
        let e = fit_h(&[(0.0, 0.0), (0.1, 0.1), (0.1, 0.1), (0.2, 0.3)]).unwrap_err();
        assert_eq!(e, FitError::TooFewPoints { n: 3 });
    }
}
