//! Multi-harmonic balance of Eq 17 with a 0th harmonic, by alternating frequency–time (AFT)
//! evaluation of the cubic term.
//!
//! Ansatz `y(θ) = A0 + Σ_{k=1..H} (a_k cos kθ + b_k sin kθ)`, `θ = Ω t`; unknowns
//! `u = [A0, a1, b1, ..., aH, bH]` (2H + 1), parameter `λ = Ω`. The residual is the Galerkin
//! projection of `r(θ) = Ω² y'' + γ Ω y' + α1 y + α2 y³ + Δ − F cos θ` (primes in θ) onto
//! `1, cos kθ, sin kθ`:
//! ```text
//! R_0   = α1 A0 + Δ + α2 ⟨y³⟩_0
//! R_c,k = (α1 − k²Ω²) a_k + γkΩ b_k + α2 ⟨y³⟩_c,k − F δ_k1
//! R_s,k = (α1 − k²Ω²) b_k − γkΩ a_k + α2 ⟨y³⟩_s,k
//! ```
//! with `⟨g⟩_0 = mean g`, `⟨g⟩_c,k = 2 mean(g cos kθ)`, `⟨g⟩_s,k = 2 mean(g sin kθ)`. The cubic
//! is sampled on `N ≥ 4H + 1` phases (a power of two) and transformed by an FFT; because `y³` has
//! harmonics up to 3H and `3 y² φ` up to 3H as well, this N makes the projections exact (no
//! aliasing), so the balance is the exact Galerkin system.
//!
//! **Exact Jacobian**: `∂⟨y³⟩/∂u_m = ⟨3y² φ_m⟩`; with `ĝc_l, ĝs_l` the (un-doubled) Fourier
//! coefficients of `g = 3α2 y²` (one more FFT), product-to-sum formulas give, for k, m ≥ 1,
//! ```text
//! ∂R_c,k/∂a_m = ĝc_{k−m} + ĝc_{k+m}   ∂R_c,k/∂b_m = ĝs_{m+k} + ĝs_{m−k}
//! ∂R_s,k/∂a_m = ĝs_{k+m} + ĝs_{k−m}   ∂R_s,k/∂b_m = ĝc_{k−m} − ĝc_{k+m}
//! ```
//! (`ĝc_{−l} = ĝc_l`, `ĝs_{−l} = −ĝs_l`), plus the mean row and column and the linear part.
//!
//! **Stability**: Floquet multipliers from the variational equations integrated over one period
//! from the balance's initial state `(y(0), Ω y_θ(0))` ([`super::floquet`]).

use super::HbmError;
use super::floquet::floquet_multipliers;
use super::fourier::{Aft, Harmonics};
use super::single::SingleHarmonic;
use crate::continuation::{EvalError, Problem, Stability};
use crate::integrate::{Rk4, Stepper};
use crate::models::DuffingParams;
use nalgebra::{DMatrix, DVector, Vector2};
use std::cell::RefCell;

#[derive(Debug, Clone)]
struct Work {
    aft: Aft,
    y: Vec<f64>,
    g: Vec<f64>,
    c: Vec<f64>,
    s: Vec<f64>,
}

/// The multi-harmonic balance of Eq 17 (with Δ and the 0th harmonic) as a continuation
/// problem, with Floquet stability from a time integration by `St`.
#[derive(Debug, Clone)]
pub struct MultiHarmonic<St: Stepper<6> + Clone = Rk4<6>> {
    p: DuffingParams,
    h: usize,
    n: usize,
    /// `cos((k+1) θ_j)` at `j·H + k`.
    cos_tab: Vec<f64>,
    sin_tab: Vec<f64>,
    work: RefCell<Work>,
    floquet: Option<St>,
}

impl MultiHarmonic<Rk4<6>> {
    /// The balance with `harmonics` harmonics, without stability.
    pub fn new(p: DuffingParams, harmonics: usize) -> Result<Self, HbmError> {
        Self::build(p, harmonics, None)
    }
}

impl<St: Stepper<6> + Clone> MultiHarmonic<St> {
    /// The balance with Floquet stability computed with `stepper` (started afresh each time; for
    /// RK4 give it the step `2π / steps_per_period`: the integration runs in the phase θ).
    pub fn with_floquet(p: DuffingParams, harmonics: usize, stepper: St) -> Result<Self, HbmError> {
        Self::build(p, harmonics, Some(stepper))
    }

    /// The balance, with Floquet stability when `floquet` is given.
    pub fn build(p: DuffingParams, h: usize, floquet: Option<St>) -> Result<Self, HbmError> {
        if h == 0 {
            return Err(HbmError::InvalidOption(
                "harmonics H = 0: the balance needs at least one harmonic (H >= 1)".into(),
            ));
        }
        if h > 512 {
            return Err(HbmError::InvalidOption(format!(
                "harmonics H = {h} is too large (at most 512)"
            )));
        }
        let n = (4 * h + 1).next_power_of_two().max(8);
        let aft = Aft::new(n);
        let mut cos_tab = vec![0.0; n * h];
        let mut sin_tab = vec![0.0; n * h];
        for j in 0..n {
            let th = aft.theta(j);
            for k in 0..h {
                let (s, c) = ((k + 1) as f64 * th).sin_cos();
                cos_tab[j * h + k] = c;
                sin_tab[j * h + k] = s;
            }
        }
        let work = Work {
            aft,
            y: vec![0.0; n],
            g: vec![0.0; n],
            c: vec![0.0; 2 * h + 1],
            s: vec![0.0; 2 * h + 1],
        };
        Ok(Self {
            p,
            h,
            n,
            cos_tab,
            sin_tab,
            work: RefCell::new(work),
            floquet,
        })
    }

    /// The number of harmonics H.
    pub fn harmonics(&self) -> usize {
        self.h
    }

    /// The FFT length N.
    pub fn fft_len(&self) -> usize {
        self.n
    }

    /// The parameters.
    pub fn params(&self) -> &DuffingParams {
        &self.p
    }

    fn sample(&self, u: &DVector<f64>, y: &mut [f64]) {
        let h = self.h;
        for (j, yj) in y.iter_mut().enumerate() {
            let mut v = u[0];
            let (ct, st) = (&self.cos_tab[j * h..], &self.sin_tab[j * h..]);
            for k in 0..h {
                v += u[2 * k + 1] * ct[k] + u[2 * k + 2] * st[k];
            }
            *yj = v;
        }
    }

    /// A starting guess at Ω: the mean from `α1 A0 + α2 A0³ + Δ = 0` (Newton from `−Δ/α1`) and
    /// the first harmonic from the smallest one-harmonic response about it.
    pub fn initial_guess(&self, omega: f64) -> DVector<f64> {
        let p = &self.p;
        let mut a0 = if p.alpha1 != 0.0 {
            -p.delta / p.alpha1
        } else {
            0.0
        };
        for _ in 0..50 {
            let f = p.alpha1 * a0 + p.alpha2 * a0.powi(3) + p.delta;
            let d = p.alpha1 + 3.0 * p.alpha2 * a0 * a0;
            if d == 0.0 {
                break;
            }
            a0 -= f / d;
        }
        if !a0.is_finite() {
            a0 = 0.0;
        }
        // The smallest one-harmonic response about the mean (stiffness α1 + 3α2A0²).
        let eff = DuffingParams {
            alpha1: p.alpha1 + 3.0 * p.alpha2 * a0 * a0,
            ..*p
        };
        let mut u = DVector::zeros(2 * self.h + 1);
        u[0] = a0;
        if let Some(&(ac, as_)) = SingleHarmonic::new(eff).solutions(omega).first() {
            u[1] = ac;
            u[2] = as_;
        }
        u
    }

    /// The series of the unknowns.
    pub fn series(&self, u: &DVector<f64>) -> Harmonics {
        Harmonics::from_unknowns(u.as_slice())
    }

    /// The time-domain residual `max |r(θ)|` of the balance on `4N` phases (between the
    /// collocation points too): how well the truncated series solves Eq 17.
    pub fn time_residual(&self, u: &DVector<f64>, omega: f64) -> f64 {
        let hs = self.series(u);
        let p = &self.p;
        let m = 4 * self.n;
        (0..m)
            .map(|j| {
                let th = std::f64::consts::TAU * j as f64 / m as f64;
                let (y, d1, d2) = hs.eval_derivs(th);
                (omega * omega * d2
                    + p.gamma * omega * d1
                    + y * (p.alpha1 + p.alpha2 * y * y)
                    + p.delta
                    - p.forcing * th.cos())
                .abs()
            })
            .fold(0.0, f64::max)
    }

    /// The initial state `(y(0), y'(0))` of the periodic solution, `y' = Ω dy/dθ`.
    pub fn initial_state(&self, u: &DVector<f64>, omega: f64) -> Vector2<f64> {
        let mut y = u[0];
        let mut v = 0.0;
        for k in 0..self.h {
            y += u[2 * k + 1];
            v += (k + 1) as f64 * u[2 * k + 2];
        }
        Vector2::new(y, omega * v)
    }
}

impl<St: Stepper<6> + Clone> Problem for MultiHarmonic<St> {
    fn dim(&self) -> usize {
        2 * self.h + 1
    }

    fn residual(
        &self,
        u: &DVector<f64>,
        omega: f64,
        out: &mut DVector<f64>,
    ) -> Result<(), EvalError> {
        let p = &self.p;
        let h = self.h;
        let mut guard = self.work.borrow_mut();
        let w = &mut *guard;
        self.sample(u, &mut w.y);
        for (g, &y) in w.g.iter_mut().zip(&w.y) {
            *g = y * y * y;
        }
        w.aft.coefficients(&w.g, &mut w.c[..=h], &mut w.s[..=h]);
        out[0] = p.alpha1 * u[0] + p.delta + p.alpha2 * w.c[0];
        for k in 1..=h {
            let (a, b) = (u[2 * k - 1], u[2 * k]);
            let kf = k as f64;
            let lin = p.alpha1 - kf * kf * omega * omega;
            let d = p.gamma * kf * omega;
            out[2 * k - 1] = lin * a + d * b + 2.0 * p.alpha2 * w.c[k];
            out[2 * k] = lin * b - d * a + 2.0 * p.alpha2 * w.s[k];
        }
        out[1] -= p.forcing;
        Ok(())
    }

    fn jacobian(
        &self,
        u: &DVector<f64>,
        omega: f64,
        out: &mut DMatrix<f64>,
    ) -> Result<(), EvalError> {
        let p = &self.p;
        let h = self.h;
        let mut guard = self.work.borrow_mut();
        let w = &mut *guard;
        self.sample(u, &mut w.y);
        for (g, &y) in w.g.iter_mut().zip(&w.y) {
            *g = 3.0 * p.alpha2 * y * y;
        }
        w.aft.coefficients(&w.g, &mut w.c, &mut w.s);
        let (c, s) = (&w.c, &w.s);
        let gc = |l: isize| c[l.unsigned_abs()];
        let gs = |l: isize| l.signum() as f64 * s[l.unsigned_abs()];
        out.fill(0.0);
        out[(0, 0)] = p.alpha1 + c[0];
        for m in 1..=h {
            out[(0, 2 * m - 1)] = c[m];
            out[(0, 2 * m)] = s[m];
        }
        for k in 1..=h {
            let (rc, rs) = (2 * k - 1, 2 * k);
            let ki = k as isize;
            out[(rc, 0)] = 2.0 * c[k];
            out[(rs, 0)] = 2.0 * s[k];
            for m in 1..=h {
                let mi = m as isize;
                let (ca, cb) = (2 * m - 1, 2 * m);
                out[(rc, ca)] = gc(ki - mi) + gc(ki + mi);
                out[(rc, cb)] = gs(mi + ki) + gs(mi - ki);
                out[(rs, ca)] = gs(ki + mi) + gs(ki - mi);
                out[(rs, cb)] = gc(ki - mi) - gc(ki + mi);
            }
            let kf = k as f64;
            let lin = p.alpha1 - kf * kf * omega * omega;
            let d = p.gamma * kf * omega;
            let (a, b) = (u[rc], u[rs]);
            out[(rc, rc)] += lin;
            out[(rc, rs)] += d;
            out[(rs, rc)] -= d;
            out[(rs, rs)] += lin;
            out[(rc, 2 * h + 1)] = -2.0 * kf * kf * omega * a + p.gamma * kf * b;
            out[(rs, 2 * h + 1)] = -2.0 * kf * kf * omega * b - p.gamma * kf * a;
        }
        Ok(())
    }

    fn stability(&self, u: &DVector<f64>, omega: f64) -> Option<Stability> {
        let mut st = self.floquet.clone()?;
        let x0 = self.initial_state(u, omega);
        floquet_multipliers(&self.p, omega, x0, &mut st)
            .ok()
            .map(|m| Stability::multipliers(m.to_vec()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::continuation::finite_difference_jacobian;
    use crate::hbm::single::SingleHarmonic;
    use proptest::prelude::*;

    fn params(delta: f64) -> DuffingParams {
        DuffingParams {
            gamma: 0.05,
            alpha1: 0.5,
            alpha2: 0.8,
            delta,
            forcing: 0.2,
        }
    }

    #[test]
    fn h1_without_mean_reduces_to_the_paper_balance() {
        let mh = MultiHarmonic::new(params(0.0), 1).unwrap();
        let sh = SingleHarmonic::new(params(0.0));
        let u = DVector::from_vec(vec![0.0, 0.37, -0.21]);
        let mut r = DVector::zeros(3);
        mh.residual(&u, 0.9, &mut r).unwrap();
        let (rc, rs) = sh.balance(0.37, -0.21, 0.9);
        assert!(r[0].abs() < 1e-16);
        assert!((r[1] - rc).abs() < 1e-15 && (r[2] - rs).abs() < 1e-15);
    }

    #[test]
    fn zero_harmonics_is_an_error() {
        let e = MultiHarmonic::new(params(0.0), 0).unwrap_err();
        assert!(e.to_string().contains("H = 0"), "{e}");
    }

    proptest! {
        #[test]
        fn jacobian_matches_finite_differences(
            h in 1usize..7, seed in proptest::collection::vec(-0.5f64..0.5, 13),
            w in 0.2f64..2.0, delta in -0.1f64..0.1,
        ) {
            let mh = MultiHarmonic::new(params(delta), h).unwrap();
            let n = 2 * h + 1;
            let u = DVector::from_iterator(n, seed.iter().take(n).enumerate()
                .map(|(i, v)| v / (1 + i / 2) as f64));
            let mut a = DMatrix::zeros(n, n + 1);
            let mut b = DMatrix::zeros(n, n + 1);
            mh.jacobian(&u, w, &mut a).unwrap();
            finite_difference_jacobian(&mh, &u, w, &mut b).unwrap();
            prop_assert!((&a - &b).amax() < 1e-8, "{}", (a - b).amax());
        }
    }
}
