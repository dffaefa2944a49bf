//! Table 1 → Table 2 → Eq 17: the parameter chain, every step citing its equation.

use super::Ship;
pub use crate::models::Reduced;
use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

/// Which sign of Nomoto's T3 to use (ERRATA 5).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum T3Convention {
    /// Eq 28 as printed: `T3 = (M21 b1 − M11 b2) / (K det N)` = −0.4064 for the container ship,
    /// the value of Table 2 that every downstream number of the paper uses.
    #[default]
    Paper,
    /// The zero of the transfer function r/δ: `T3 = (M11 b2 − M21 b1) / (K det N)` = +0.4064.
    Corrected,
}

/// The sign convention of the PD autopilot on the yaw rate (ERRATA 6).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PdLaw {
    /// `δ = −kp r + kd r'`: the law that Eq 10 and Eq 34 follow from.
    #[default]
    Paper,
    /// `δ = kp r + kd r'`: the law as printed in Sec 2.1.
    Printed,
    /// `δ = −kp r − kd r'`: negative feedback on both terms.
    NegativeFeedback,
}

impl PdLaw {
    /// The signs (σp, σd) in `δ = σp kp r + σd kd r'`.
    pub fn signs(self) -> (f64, f64) {
        match self {
            PdLaw::Paper => (-1.0, 1.0),
            PdLaw::Printed => (1.0, 1.0),
            PdLaw::NegativeFeedback => (-1.0, -1.0),
        }
    }

    /// The law written out.
    pub fn formula(self) -> &'static str {
        match self {
            PdLaw::Paper => "delta = -kp r + kd r'",
            PdLaw::Printed => "delta = kp r + kd r'",
            PdLaw::NegativeFeedback => "delta = -kp r - kd r'",
        }
    }
}

/// The PD heading autopilot acting on the yaw rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Autopilot {
    /// Proportional gain kp (rudder angle per unit yaw rate, prime system).
    pub kp: f64,
    /// Derivative gain kd.
    pub kd: f64,
    /// Sign convention.
    pub law: PdLaw,
}

/// The maneuvering curve `H(r) = a r + b r² + c r³ + d` (Eq 12).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ManeuveringCurve {
    /// Linear coefficient a.
    pub a: f64,
    /// Quadratic coefficient b.
    pub b: f64,
    /// Cubic coefficient c.
    pub c: f64,
    /// Constant d.
    pub d: f64,
}

impl ManeuveringCurve {
    /// The paper's printed coefficients (Eq 12): a = 1.6, b = −0.052, c = 2.7, d = −0.00057.
    pub const PAPER: ManeuveringCurve = ManeuveringCurve {
        a: 1.6,
        b: -0.052,
        c: 2.7,
        d: -0.00057,
    };

    /// `H(r)`.
    pub fn eval(&self, r: f64) -> f64 {
        self.d + r * (self.a + r * (self.b + r * self.c))
    }
}

/// Options of the chain that are not ship data.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ChainOptions {
    /// Sign of T3.
    pub t3: T3Convention,
}

/// Linear Nomoto constants and the matrices they come from (Eqs 27-33).
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Nomoto {
    /// Mass matrix M of Eq 8 (rigid body minus added mass).
    pub M: Matrix2<f64>,
    /// Damping matrix N(u0) of Eq 8.
    pub N: Matrix2<f64>,
    /// Rudder input vector b = [Y_δ, N_δ].
    pub b: Vector2<f64>,
    /// A = det M / det N (Eq 29).
    pub A: f64,
    /// B (Eq 30).
    pub B: f64,
    /// C = sqrt(B² − 4A) (Eq 31).
    pub C: f64,
    /// T1 = (B + C)/2 (Eq 32).
    pub T1: f64,
    /// T2 = B − T1 (Eq 33).
    pub T2: f64,
    /// T3 (Eq 28, sign per [`T3Convention`]).
    pub T3: f64,
    /// Rudder gain K (Eq 27).
    pub K: f64,
}

impl Reduced {
    /// The yaw rate r (prime system) from the rescaled coordinate y: `r = y / a15^(1/3) − a14/(3 a15)`.
    pub fn r_from_y(&self, y: f64) -> f64 {
        y / self.b13_per_f - self.a14 / (3.0 * self.a15)
    }
    /// The inverse of [`Reduced::r_from_y`].
    pub fn y_from_r(&self, r: f64) -> f64 {
        (r + self.a14 / (3.0 * self.a15)) * self.b13_per_f
    }
}

/// The nondimensional parameters of Eq 17 and the time scale.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DuffingChain {
    /// γ = a12 / (a11 sqrt(b11)).
    pub gamma: f64,
    /// α1 = 1 / a11 (ERRATA 8).
    pub alpha1: f64,
    /// α2 = a15^(1/3) / (a11 b11).
    pub alpha2: f64,
    /// Δ = b12 / (a11 b11).
    pub delta: f64,
    /// F / f = a15^(1/3) / (a11 b11) (ERRATA 9: numerically equal to α2).
    pub F_per_f: f64,
    /// ω = sqrt(b11): nondimensional time t = ω t̄.
    pub omega: f64,
}

/// The whole chain for one ship, autopilot and maneuvering curve.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Chain {
    /// Eqs 27-33.
    pub nomoto: Nomoto,
    /// Eq 34 and Eq 16.
    pub reduced: Reduced,
    /// Eq 17.
    pub duffing: DuffingChain,
}

/// Why the chain cannot be evaluated for these data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ChainError {
    /// det N = 0: the linear model has no steady turn.
    #[error(
        "the damping matrix N of Eq 8 is singular (det N = {det:.3e}); check Y_v, Y_r, N_v, N_r"
    )]
    SingularDamping {
        /// det N.
        det: f64,
    },
    /// K would be zero or T3 undefined.
    #[error("the rudder gain K = {k:.3e} is zero; check Y_d and N_d")]
    ZeroGain {
        /// K.
        k: f64,
    },
    /// The Nomoto poles are complex (B² < 4A): no real T1, T2.
    #[error(
        "the Nomoto poles are complex (B^2 - 4A = {disc:.4e} < 0, A = {a:.4e}, B = {b:.4e}): \
         no real time constants T1, T2 exist for this ship"
    )]
    ComplexPoles {
        /// B² − 4A.
        disc: f64,
        /// A.
        a: f64,
        /// B.
        b: f64,
    },
    /// A time constant is not positive: the ship is directionally unstable in the linear model.
    #[error(
        "the linear ship is unstable: T1 = {t1:.4}, T2 = {t2:.4} (both must be > 0); the \
         reduction to Eq 17 needs a directionally stable ship"
    )]
    Unstable {
        /// T1.
        t1: f64,
        /// T2.
        t2: f64,
    },
    /// A derived parameter overflowed or is undefined (inputs far outside their physical
    /// range: a gain of 1e300, a coefficient of 1e300).
    #[error(
        "the derived parameter {name} = {value:e} is not a finite number (kp = {kp:e}, kd = \
         {kd:e}); the inputs are far outside the range the chain can represent"
    )]
    NotFinite {
        /// The parameter's name.
        name: &'static str,
        /// Its value.
        value: f64,
        /// The autopilot's kp.
        kp: f64,
        /// The autopilot's kd.
        kd: f64,
    },
    /// A reduced coefficient is out of the range the rescaling needs.
    #[error("{what}")]
    Reduction {
        /// What went wrong, with the numbers.
        what: String,
    },
}

impl Nomoto {
    /// Eqs 27-33 for `ship`.
    #[allow(non_snake_case)]
    pub fn from_ship(ship: &Ship, t3: T3Convention) -> Result<Self, ChainError> {
        let c = &ship.coefficients;
        let (m, xg, u0) = (ship.m, ship.xG, ship.u0);
        // Eq 8.
        let M = Matrix2::new(
            m - c.Y_vdot,
            m * xg - c.Y_rdot,
            m * xg - c.N_vdot,
            ship.Iz - c.N_rdot,
        );
        let N = Matrix2::new(-c.Y_v, m * u0 - c.Y_r, -c.N_v, m * xg * u0 - c.N_r);
        let b = Vector2::new(c.Y_d, c.N_d);
        let det_n = N.determinant();
        if !(det_n.is_finite() && det_n.abs() > 1e-300) {
            return Err(ChainError::SingularDamping { det: det_n });
        }
        // Eq 27.
        let K = -(N[(1, 0)] * b[0] - N[(0, 0)] * b[1]) / det_n;
        if K == 0.0 || !K.is_finite() {
            return Err(ChainError::ZeroGain { k: K });
        }
        // Eq 28 as printed, and its corrected sign (ERRATA 5).
        let t3_printed = (M[(1, 0)] * b[0] - M[(0, 0)] * b[1]) / (K * det_n);
        let T3 = match t3 {
            T3Convention::Paper => t3_printed,
            T3Convention::Corrected => -t3_printed,
        };
        // Eqs 29-33.
        let A = M.determinant() / det_n;
        let B = (N[(0, 0)] * M[(1, 1)] + N[(1, 1)] * M[(0, 0)]
            - N[(0, 1)] * M[(1, 0)]
            - N[(1, 0)] * M[(0, 1)])
            / det_n;
        let disc = B * B - 4.0 * A;
        if !(disc >= 0.0) {
            return Err(ChainError::ComplexPoles { disc, a: A, b: B });
        }
        let C = disc.sqrt();
        let T1 = (B + C) / 2.0;
        let T2 = B - T1;
        if !(T1 > 0.0 && T2 > 0.0) {
            return Err(ChainError::Unstable { t1: T1, t2: T2 });
        }
        Ok(Nomoto {
            M,
            N,
            b,
            A,
            B,
            C,
            T1,
            T2,
            T3,
            K,
        })
    }
}

impl Reduced {
    /// Eq 34 and Eq 16 from the Nomoto constants, the autopilot and H(r).
    pub fn new(n: &Nomoto, ap: &Autopilot, h: &ManeuveringCurve) -> Result<Self, ChainError> {
        let (sp, sd) = ap.law.signs();
        let g = n.K / (n.T1 * n.T2);
        let a11 = 1.0 - g * sd * ap.kd * n.T3;
        let a12 = (1.0 / n.T1 + 1.0 / n.T2) - g * (sd * ap.kd + sp * ap.kp * n.T3);
        let a13 = g * (h.a - sp * ap.kp);
        let a14 = h.b * g;
        let a15 = h.c * g;
        let a16 = h.d * g;
        if !(a11 > 0.0) {
            return Err(ChainError::Reduction {
                what: format!(
                    "a11 = {a11:.6} is not positive (the autopilot's kd = {} makes the yaw \
                     inertia vanish or change sign); lower kd or change the sign convention",
                    ap.kd
                ),
            });
        }
        if a15 == 0.0 {
            return Err(ChainError::Reduction {
                what: "a15 = 0 (the cubic coefficient c of H(r) is zero): Eq 16's rescaling by \
                       a15^(1/3) needs c != 0"
                    .into(),
            });
        }
        let c15 = a15.cbrt();
        let b11 = a13 - a14 * a14 / (3.0 * a15);
        let b12 = (a16 - a13 * a14 / (3.0 * a15) + 2.0 * a14.powi(3) / (27.0 * a15 * a15)) * c15;
        if !(b11 > 0.0) {
            return Err(ChainError::Reduction {
                what: format!(
                    "b11 = {b11:.6} is not positive, so the time scale omega = sqrt(b11) of Eq 17 \
                     does not exist (kp = {}, a = {}); raise kp or check H(r)",
                    ap.kp, h.a
                ),
            });
        }
        Ok(Reduced {
            a11,
            a12,
            a13,
            a14,
            a15,
            a16,
            b11,
            b12,
            b13_per_f: c15,
        })
    }
}

impl DuffingChain {
    /// Eq 17's coefficients from Eq 16 (ERRATA 8, 9).
    #[allow(non_snake_case)]
    pub fn new(r: &Reduced) -> Self {
        let w = r.b11.sqrt();
        let F_per_f = r.b13_per_f / (r.a11 * r.b11);
        DuffingChain {
            gamma: r.a12 / (r.a11 * w),
            alpha1: 1.0 / r.a11,
            alpha2: r.b13_per_f / (r.a11 * r.b11),
            delta: r.b12 / (r.a11 * r.b11),
            F_per_f,
            omega: w,
        }
    }
}

impl Chain {
    /// The whole chain.
    pub fn new(
        ship: &Ship,
        ap: &Autopilot,
        h: &ManeuveringCurve,
        opts: &ChainOptions,
    ) -> Result<Self, ChainError> {
        let nomoto = Nomoto::from_ship(ship, opts.t3)?;
        let reduced = Reduced::new(&nomoto, ap, h)?;
        let duffing = DuffingChain::new(&reduced);
        let (n, r, d) = (&nomoto, &reduced, &duffing);
        for (name, value) in [
            ("T1", n.T1),
            ("T2", n.T2),
            ("T3", n.T3),
            ("K", n.K),
            ("a11", r.a11),
            ("a12", r.a12),
            ("a13", r.a13),
            ("a14", r.a14),
            ("a15", r.a15),
            ("a16", r.a16),
            ("b11", r.b11),
            ("b12", r.b12),
            ("b13/f", r.b13_per_f),
            ("gamma", d.gamma),
            ("alpha1", d.alpha1),
            ("alpha2", d.alpha2),
            ("delta", d.delta),
            ("F/f", d.F_per_f),
            ("omega", d.omega),
        ] {
            if !value.is_finite() {
                return Err(ChainError::NotFinite {
                    name,
                    value,
                    kp: ap.kp,
                    kd: ap.kd,
                });
            }
        }
        Ok(Chain {
            nomoto,
            reduced,
            duffing,
        })
    }

    /// The Eq 17 parameters for wave-moment amplitude `f`.
    pub fn duffing_params(&self, f: f64) -> crate::models::DuffingParams {
        crate::models::DuffingParams {
            gamma: self.duffing.gamma,
            alpha1: self.duffing.alpha1,
            alpha2: self.duffing.alpha2,
            delta: self.duffing.delta,
            forcing: self.duffing.F_per_f * f,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ship::Coefficients;

    #[test]
    fn overflowing_inputs_are_errors_not_nan() {
        let ship = crate::abkowitz::presets::container_paper();
        let h = ManeuveringCurve::PAPER;
        for kp in [f64::INFINITY, 1e308, f64::NAN] {
            let ap = Autopilot {
                kp,
                kd: 0.1986,
                law: PdLaw::Paper,
            };
            match Chain::new(&ship, &ap, &h, &ChainOptions::default()) {
                Err(ChainError::NotFinite { .. } | ChainError::Reduction { .. }) => {}
                other => panic!("kp = {kp}: {other:?}"),
            }
        }
    }

    /// Table 1 as the paper used it (ERRATA 1).
    pub(crate) fn container_paper() -> Ship {
        Ship {
            name: "container".into(),
            m: 0.00792,
            Iz: 45.6e-5,
            xG: 0.0,
            u0: 1.0,
            length_m: 175.0,
            speed_mps: 15.0,
            coefficients: Coefficients {
                Y_v: -0.0116,
                Y_r: 0.00242,
                Y_d: -0.002578,
                N_v: -0.0038545,
                N_r: -0.00242,
                N_d: 0.00126,
                ..Coefficients::default()
            },
        }
    }

    fn round4(x: f64) -> f64 {
        (x * 1e4).round() / 1e4
    }

    #[test]
    fn table2_from_table1() {
        let n = Nomoto::from_ship(&container_paper(), T3Convention::Paper).unwrap();
        assert_eq!(round4(n.T1), 3.4043);
        assert_eq!(round4(n.T2), 0.1544);
        assert_eq!(round4(n.T3), -0.4064);
        assert_eq!(round4(n.K), 3.5728);
        let c = Nomoto::from_ship(&container_paper(), T3Convention::Corrected).unwrap();
        assert_eq!(round4(c.T3), 0.4064);
    }

    #[test]
    fn corrected_t3_is_the_zero_of_r_over_delta() {
        // r/δ(s) = [adj(M s + N) b]_2 / det(M s + N); its zero is at s = -1/T3.
        let n = Nomoto::from_ship(&container_paper(), T3Convention::Corrected).unwrap();
        let s = -1.0 / n.T3;
        let msn = n.M * s + n.N;
        // second row of adj(A) b: -A21 b1 + A11 b2
        let num = -msn[(1, 0)] * n.b[0] + msn[(0, 0)] * n.b[1];
        assert!(num.abs() < 1e-15, "numerator at the zero: {num}");
        // And the static gain is K: r/δ(0) = K.
        let n0 = -n.N[(1, 0)] * n.b[0] + n.N[(0, 0)] * n.b[1];
        assert!((n0 / n.N.determinant() - n.K).abs() < 1e-12);
    }

    #[test]
    fn eq17_parameters_of_the_paper() {
        let ap = Autopilot {
            kp: 1.9,
            kd: 0.1986,
            law: PdLaw::Paper,
        };
        let ch = Chain::new(
            &container_paper(),
            &ap,
            &ManeuveringCurve::PAPER,
            &ChainOptions::default(),
        )
        .unwrap();
        let d = ch.duffing;
        assert_eq!(round4(d.alpha1), 0.6457);
        assert_eq!(round4(d.alpha2), 0.0716);
        assert_eq!(round4(d.delta), 0.0107);
        assert!(
            (d.gamma / 0.0228 - 1.0).abs() < 0.005,
            "gamma = {}",
            d.gamma
        );
        // ERRATA 9: F/f equals alpha2; b13/f = a15^(1/3) is about 2.64.
        assert!((d.F_per_f - d.alpha2).abs() < 1e-15);
        assert!((ch.reduced.b13_per_f - 2.64).abs() < 0.01);
    }

    #[test]
    fn eq34_matches_eq10_in_the_linear_limit() {
        // With H(r) = r/K (a = 1/K, b = c = d = 0) the stiffness a13 is (1 + kp K)/(T1 T2).
        let n = Nomoto::from_ship(&container_paper(), T3Convention::Paper).unwrap();
        let ap = Autopilot {
            kp: 1.9,
            kd: 0.1986,
            law: PdLaw::Paper,
        };
        let h = ManeuveringCurve {
            a: 1.0 / n.K,
            b: 0.0,
            c: 1.0,
            d: 0.0,
        };
        let r = Reduced::new(&n, &ap, &h).unwrap();
        let eq10 = (1.0 + ap.kp * n.K) / (n.T1 * n.T2);
        assert!((r.a13 - eq10).abs() < 1e-12 * eq10);
    }

    #[test]
    fn rescaling_removes_the_quadratic_term() {
        // Substituting r = y/a15^(1/3) - a14/(3 a15) into Eq 15's polynomial gives Eq 16's.
        let ap = Autopilot {
            kp: 1.9,
            kd: 0.1986,
            law: PdLaw::Paper,
        };
        let ch = Chain::new(
            &container_paper(),
            &ap,
            &ManeuveringCurve::PAPER,
            &ChainOptions::default(),
        )
        .unwrap();
        let r = ch.reduced;
        for &y in &[-1.3, -0.2, 0.0, 0.4, 2.0] {
            let rr = r.r_from_y(y);
            let eq15 = r.a13 * rr + r.a14 * rr * rr + r.a15 * rr.powi(3) + r.a16;
            let eq16 = r.b11 * y + r.b13_per_f * y.powi(3) + r.b12;
            // Eq 15's polynomial equals Eq 16's divided by a15^(1/3).
            assert!((eq15 - eq16 / r.b13_per_f).abs() < 1e-12, "y = {y}");
            assert!((r.y_from_r(rr) - y).abs() < 1e-12);
        }
    }

    #[test]
    fn complex_poles_are_reported() {
        let mut s = container_paper();
        // B^2 - 4A has the sign of (N11 M22 - N22 M11)^2 + 4 M11 M22 N12 N21: a sway-yaw
        // coupling N21 = -N_v of the opposite sign to N12 makes it negative.
        s.coefficients.N_v = 0.01;
        match Nomoto::from_ship(&s, T3Convention::Paper) {
            Err(ChainError::ComplexPoles { disc, .. }) => assert!(disc < 0.0),
            other => panic!("expected complex poles, got {other:?}"),
        }
    }

    #[test]
    fn unstable_ship_is_reported() {
        let mut s = container_paper();
        s.coefficients.N_r = 0.002; // yaw damping reversed
        let e = Nomoto::from_ship(&s, T3Convention::Paper).unwrap_err();
        assert!(
            matches!(
                e,
                ChainError::Unstable { .. }
                    | ChainError::ComplexPoles { .. }
                    | ChainError::SingularDamping { .. }
            ),
            "{e:?}"
        );
    }
}
