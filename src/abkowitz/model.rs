//! The plant: Abkowitz's surge-sway-yaw equations (Eqs 2, 3, 5 with ERRATA 3), prime system.
//!
//! With `ū = u − u0` the surge perturbation, the rigid-body equations of Eq 3 with the
//! acceleration derivatives of Eq 5 moved to the mass side read
//!
//! ```text
//! (m − X_u̇) u̇                                 = X(ū, v, r, δ) + m v r + m x_G r²
//! (m − Y_v̇) v̇ + (m x_G − Y_ṙ) ṙ               = Y(ū, v, r, δ) − m u r
//! (m x_G − N_v̇) v̇ + (I_z − N_ṙ) ṙ             = N(ū, v, r, δ) − m x_G u r + f cos(Ω t)
//! ```
//!
//! where X, Y, N are the Taylor polynomials of Eq 5 without their acceleration terms and
//! `u = u0 + ū` is the total surge speed. The 3×3 mass matrix on the left is constant; it is
//! inverted once, in [`Abkowitz::new`].
//!
//! Readings of the paper, all documented deviations:
//! - Eq 3 writes `m x_G u0 r` in the yaw equation but `m r u` in the sway equation, and drops the
//!   centripetal term `m x_G r²` from the surge equation. The rigid-body equations have `u` in both
//!   and keep `m x_G r²`; that is what is implemented. With `x_G = 0` (both presets) or with the
//!   surge frozen at `u0` the two readings coincide.
//! - `X_0` is taken as balanced by a constant propeller thrust `X_T = −X_0` (the paper's
//!   "thrust balances the losses", Sec 2.1), so it cancels from the surge equation. `Y_0` and
//!   `N_0` are kept (they make the steady-turn curve asymmetric).
//! - Eq 5's `X_{rδr}δ`, `X_vvv v²u`, `X_rrr r²u` are `X_rδ rδ`, `X_vvu v²ū`, `X_rru r²ū`
//!   (ERRATA 3).
//! - The wave yaw moment `f cos(Ω t)` of Eq 13 is added to the yaw equation as a moment (prime
//!   system: moment / (½ρL³U²)).

use crate::ship::{Coefficients, Ship};
use nalgebra::{Matrix3, Vector3};

/// How the surge speed is treated.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SurgeMode {
    /// `u ≡ u0` (the paper's Eqs 7-8: the thrust keeps the speed constant). The surge equation is
    /// not integrated; the steady turn has unknowns `(v, r)`.
    #[default]
    Frozen,
    /// The surge equation is integrated with the X polynomial of Eq 5; the steady turn has
    /// unknowns `(ū, v, r)`. The data must contain surge damping (e.g. `X_u < 0`) for a steady
    /// speed to exist: with the paper's `X_u = 0`, `X_uu < 0` the speed only ever falls in a turn.
    /// A resistance `X_uu u²` written on the *total* speed (the MSS reading) is entered as
    /// `X_u = 2 X_uu u0` plus the same `X_uu`.
    Dynamic,
}

/// The wave yaw moment `f cos(Ω t)` of Eq 13.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct WaveMoment {
    /// Amplitude `f` of the yaw moment (prime system).
    pub amplitude: f64,
    /// Frequency Ω in radians per prime time unit `L/U`.
    pub omega: f64,
}

impl WaveMoment {
    /// No wave.
    pub const NONE: WaveMoment = WaveMoment {
        amplitude: 0.0,
        omega: 0.0,
    };

    /// The moment at prime time `t`.
    #[inline(always)]
    pub fn at(&self, t: f64) -> f64 {
        if self.amplitude == 0.0 {
            0.0
        } else {
            self.amplitude * (self.omega * t).cos()
        }
    }
}

/// Why a ship cannot be modelled.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AbkowitzError {
    /// A rigid-body datum is missing, non-finite or out of range.
    #[error("ship data: {what}")]
    InvalidShip {
        /// Which datum and its value.
        what: String,
    },
    /// The mass matrix (rigid body minus added mass) is singular or not positive definite.
    #[error(
        "the mass matrix (rigid body minus added mass) is not positive definite: det of the \
         sway-yaw block = {det_sway_yaw:.4e}, surge mass m - X_udot = {surge:.4e}; check m, Iz, \
         xG and the acceleration derivatives X_udot, Y_vdot, Y_rdot, N_vdot, N_rdot"
    )]
    MassMatrix {
        /// Determinant of the 2×2 sway-yaw block.
        det_sway_yaw: f64,
        /// `m − X_u̇`.
        surge: f64,
    },
    /// A coefficient is not finite.
    #[error("coefficient {name} = {value} is not finite")]
    NonFiniteCoefficient {
        /// Its name.
        name: &'static str,
        /// Its value.
        value: f64,
    },
    /// An option is out of range.
    #[error("{what}")]
    InvalidOption {
        /// What and the value.
        what: String,
    },
}

/// The sway-force or yaw-moment polynomial of Eq 5 (without the acceleration terms).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct LateralPoly {
    c0: f64,
    u: f64,
    v: f64,
    r: f64,
    d: f64,
    uu: f64,
    vu: f64,
    ru: f64,
    du: f64,
    vvv: f64,
    rrr: f64,
    ddd: f64,
    rrd: f64,
    ddr: f64,
    rrv: f64,
    vvr: f64,
    ddv: f64,
    vvd: f64,
    dvr: f64,
    vuu: f64,
    ruu: f64,
    duu: f64,
}

impl LateralPoly {
    fn sway(c: &Coefficients) -> Self {
        Self {
            c0: c.Y_0,
            u: c.Y_u,
            v: c.Y_v,
            r: c.Y_r,
            d: c.Y_d,
            uu: c.Y_uu,
            vu: c.Y_vu,
            ru: c.Y_ru,
            du: c.Y_du,
            vvv: c.Y_vvv,
            rrr: c.Y_rrr,
            ddd: c.Y_ddd,
            rrd: c.Y_rrd,
            ddr: c.Y_ddr,
            rrv: c.Y_rrv,
            vvr: c.Y_vvr,
            ddv: c.Y_ddv,
            vvd: c.Y_vvd,
            dvr: c.Y_dvr,
            vuu: c.Y_vuu,
            ruu: c.Y_ruu,
            duu: c.Y_duu,
        }
    }

    fn yaw(c: &Coefficients) -> Self {
        Self {
            c0: c.N_0,
            u: c.N_u,
            v: c.N_v,
            r: c.N_r,
            d: c.N_d,
            uu: c.N_uu,
            vu: c.N_vu,
            ru: c.N_ru,
            du: c.N_du,
            vvv: c.N_vvv,
            rrr: c.N_rrr,
            ddd: c.N_ddd,
            rrd: c.N_rrd,
            ddr: c.N_ddr,
            rrv: c.N_rrv,
            vvr: c.N_vvr,
            ddv: c.N_ddv,
            vvd: c.N_vvd,
            dvr: c.N_dvr,
            vuu: c.N_vuu,
            ruu: c.N_ruu,
            duu: c.N_duu,
        }
    }

    /// The value at `(ū, v, r, δ)`.
    #[inline(always)]
    fn eval(&self, u: f64, v: f64, r: f64, d: f64) -> f64 {
        let uu = u * u;
        self.c0
            + self.u * u
            + self.v * v
            + self.r * r
            + self.d * d
            + self.uu * uu
            + self.vu * v * u
            + self.ru * r * u
            + self.du * d * u
            + self.vvv * v * v * v
            + self.rrr * r * r * r
            + self.ddd * d * d * d
            + self.rrd * r * r * d
            + self.ddr * d * d * r
            + self.rrv * r * r * v
            + self.vvr * v * v * r
            + self.ddv * d * d * v
            + self.vvd * v * v * d
            + self.dvr * d * v * r
            + (self.vuu * v + self.ruu * r + self.duu * d) * uu
    }

    /// The gradient with respect to `(ū, v, r, δ)`.
    #[inline]
    fn grad(&self, u: f64, v: f64, r: f64, d: f64) -> [f64; 4] {
        let uu = u * u;
        let du = self.u
            + 2.0 * self.uu * u
            + self.vu * v
            + self.ru * r
            + self.du * d
            + 2.0 * u * (self.vuu * v + self.ruu * r + self.duu * d);
        let dv = self.v
            + self.vu * u
            + 3.0 * self.vvv * v * v
            + self.rrv * r * r
            + 2.0 * self.vvr * v * r
            + self.ddv * d * d
            + 2.0 * self.vvd * v * d
            + self.dvr * d * r
            + self.vuu * uu;
        let dr = self.r
            + self.ru * u
            + 3.0 * self.rrr * r * r
            + 2.0 * self.rrd * r * d
            + self.ddr * d * d
            + 2.0 * self.rrv * r * v
            + self.vvr * v * v
            + self.dvr * d * v
            + self.ruu * uu;
        let dd = self.d
            + self.du * u
            + 3.0 * self.ddd * d * d
            + self.rrd * r * r
            + 2.0 * self.ddr * d * r
            + 2.0 * self.ddv * d * v
            + self.vvd * v * v
            + self.dvr * v * r
            + self.duu * uu;
        [du, dv, dr, dd]
    }
}

/// The surge-force polynomial of Eq 5 (without `X_0`, balanced by thrust, and `X_u̇`).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[allow(non_snake_case)]
pub(crate) struct SurgePoly {
    u: f64,
    uu: f64,
    vv: f64,
    rr: f64,
    dd: f64,
    rv: f64,
    rd: f64,
    vd: f64,
    uuu: f64,
    vvu: f64,
    rru: f64,
    ddu: f64,
    rvu: f64,
    rdu: f64,
    vdu: f64,
}

impl SurgePoly {
    fn new(c: &Coefficients) -> Self {
        Self {
            u: c.X_u,
            uu: c.X_uu,
            vv: c.X_vv,
            rr: c.X_rr,
            dd: c.X_dd,
            rv: c.X_rv,
            rd: c.X_rd,
            vd: c.X_vd,
            uuu: c.X_uuu,
            vvu: c.X_vvu,
            rru: c.X_rru,
            ddu: c.X_ddu,
            rvu: c.X_rvu,
            rdu: c.X_rdu,
            vdu: c.X_vdu,
        }
    }

    #[inline(always)]
    fn eval(&self, u: f64, v: f64, r: f64, d: f64) -> f64 {
        u * (self.u + u * (self.uu + self.uuu * u))
            + self.vv * v * v
            + self.rr * r * r
            + self.dd * d * d
            + self.rv * r * v
            + self.rd * r * d
            + self.vd * v * d
            + u * (self.vvu * v * v
                + self.rru * r * r
                + self.ddu * d * d
                + self.rvu * r * v
                + self.rdu * r * d
                + self.vdu * v * d)
    }

    #[inline]
    fn grad(&self, u: f64, v: f64, r: f64, d: f64) -> [f64; 4] {
        let du = self.u
            + 2.0 * self.uu * u
            + 3.0 * self.uuu * u * u
            + self.vvu * v * v
            + self.rru * r * r
            + self.ddu * d * d
            + self.rvu * r * v
            + self.rdu * r * d
            + self.vdu * v * d;
        let dv = 2.0 * self.vv * v
            + self.rv * r
            + self.vd * d
            + u * (2.0 * self.vvu * v + self.rvu * r + self.vdu * d);
        let dr = 2.0 * self.rr * r
            + self.rv * v
            + self.rd * d
            + u * (2.0 * self.rru * r + self.rvu * v + self.rdu * d);
        let dd = 2.0 * self.dd * d
            + self.rd * r
            + self.vd * v
            + u * (2.0 * self.ddu * d + self.rdu * r + self.vdu * v);
        [du, dv, dr, dd]
    }
}

/// The Abkowitz plant of one ship: hydrodynamic polynomials, the inverted mass matrix, the
/// surge mode and the wave moment. Cheap to copy; evaluating it never allocates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Abkowitz {
    x: SurgePoly,
    y: LateralPoly,
    n: LateralPoly,
    m: f64,
    xg: f64,
    u0: f64,
    mass: Matrix3<f64>,
    mass_inv: Matrix3<f64>,
    surge: SurgeMode,
    wave: WaveMoment,
    length_m: f64,
    speed_mps: f64,
}

/// Forces and moment on the right-hand side of the equations of motion.
pub type Forces = Vector3<f64>;

impl Abkowitz {
    /// The plant for `ship` with the given surge mode and no wave.
    ///
    /// Fails when `m`, `I_z`, the length or the speed are missing (zero), non-finite or
    /// negative, when a coefficient is not finite, or when the mass matrix is not positive
    /// definite.
    pub fn new(ship: &Ship, surge: SurgeMode) -> Result<Self, AbkowitzError> {
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(AbkowitzError::InvalidShip {
                    what: format!("{name} = {v} must be finite and > 0 (is it missing?)"),
                })
            }
        };
        positive("mass m", ship.m)?;
        positive("yaw inertia Iz", ship.Iz)?;
        positive("u0", ship.u0)?;
        positive("length_m", ship.length_m)?;
        positive("speed_mps", ship.speed_mps)?;
        if !ship.xG.is_finite() {
            return Err(AbkowitzError::InvalidShip {
                what: format!("xG = {} must be finite", ship.xG),
            });
        }
        for (name, value) in ship.coefficients.entries() {
            if !value.is_finite() {
                return Err(AbkowitzError::NonFiniteCoefficient { name, value });
            }
        }
        let c = &ship.coefficients;
        let m = ship.m;
        let xg = ship.xG;
        #[rustfmt::skip]
        let mass = Matrix3::new(
            m - c.X_udot, 0.0,            0.0,
            0.0,          m - c.Y_vdot,   m * xg - c.Y_rdot,
            0.0,          m * xg - c.N_vdot, ship.Iz - c.N_rdot,
        );
        let surge_mass = mass[(0, 0)];
        let det_sy = mass[(1, 1)] * mass[(2, 2)] - mass[(1, 2)] * mass[(2, 1)];
        // Positive definite (for the possibly non-symmetric block: positive diagonal and det).
        if !(surge_mass > 0.0 && mass[(1, 1)] > 0.0 && mass[(2, 2)] > 0.0 && det_sy > 0.0) {
            return Err(AbkowitzError::MassMatrix {
                det_sway_yaw: det_sy,
                surge: surge_mass,
            });
        }
        let mass_inv = mass.try_inverse().ok_or(AbkowitzError::MassMatrix {
            det_sway_yaw: det_sy,
            surge: surge_mass,
        })?;
        Ok(Self {
            x: SurgePoly::new(c),
            y: LateralPoly::sway(c),
            n: LateralPoly::yaw(c),
            m,
            xg,
            u0: ship.u0,
            mass,
            mass_inv,
            surge,
            wave: WaveMoment::NONE,
            length_m: ship.length_m,
            speed_mps: ship.speed_mps,
        })
    }

    /// The same plant with a wave yaw moment.
    pub fn with_wave(mut self, wave: WaveMoment) -> Self {
        self.wave = wave;
        self
    }

    /// The wave yaw moment.
    pub fn wave(&self) -> WaveMoment {
        self.wave
    }

    /// The surge mode.
    pub fn surge_mode(&self) -> SurgeMode {
        self.surge
    }

    /// The steady forward speed u0 (prime).
    pub fn u0(&self) -> f64 {
        self.u0
    }

    /// The mass m (prime).
    pub fn mass_m(&self) -> f64 {
        self.m
    }

    /// The constant mass matrix (rigid body minus added mass), rows surge, sway, yaw.
    pub fn mass_matrix(&self) -> &Matrix3<f64> {
        &self.mass
    }

    /// Its inverse, computed once.
    pub fn mass_inverse(&self) -> &Matrix3<f64> {
        &self.mass_inv
    }

    /// Ship length in metres.
    pub fn length_m(&self) -> f64 {
        self.length_m
    }

    /// Ship speed U in m/s.
    pub fn speed_mps(&self) -> f64 {
        self.speed_mps
    }

    /// The prime time unit `L/U` in seconds.
    pub fn time_unit_s(&self) -> f64 {
        self.length_m / self.speed_mps
    }

    /// The right-hand side forces `[X + m v r + m x_G r², Y − m u r, N − m x_G u r]` at surge
    /// perturbation `du = u − u0`, without the wave.
    #[inline(always)]
    pub fn forces(&self, du: f64, v: f64, r: f64, d: f64) -> Forces {
        let u = self.u0 + du;
        let mr = self.m * r;
        Vector3::new(
            self.x.eval(du, v, r, d) + mr * (v + self.xg * r),
            self.y.eval(du, v, r, d) - mr * u,
            self.n.eval(du, v, r, d) - self.xg * mr * u,
        )
    }

    /// The forces and their Jacobian with respect to `(ū, v, r)` and `δ`.
    #[inline]
    pub fn forces_jacobian(&self, du: f64, v: f64, r: f64, d: f64) -> (Matrix3<f64>, Vector3<f64>) {
        let u = self.u0 + du;
        let (m, xg) = (self.m, self.xg);
        let gx = self.x.grad(du, v, r, d);
        let gy = self.y.grad(du, v, r, d);
        let gn = self.n.grad(du, v, r, d);
        #[rustfmt::skip]
        let j = Matrix3::new(
            gx[0],              gx[1] + m * r, gx[2] + m * v + 2.0 * m * xg * r,
            gy[0] - m * r,      gy[1],         gy[2] - m * u,
            gn[0] - m * xg * r, gn[1],         gn[2] - m * xg * u,
        );
        (j, Vector3::new(gx[3], gy[3], gn[3]))
    }

    /// The accelerations `[u̇, v̇, ṙ]` at prime time `t` (the wave enters here); `u̇ = 0` when the
    /// surge is frozen.
    #[inline(always)]
    pub fn accelerations(&self, t: f64, du: f64, v: f64, r: f64, d: f64) -> Vector3<f64> {
        let mut f = self.forces(du, v, r, d);
        f[2] += self.wave.at(t);
        let mut a = self.mass_inv * f;
        if self.surge == SurgeMode::Frozen {
            a[0] = 0.0;
        }
        a
    }

    /// The accelerations `[u̇, v̇, ṙ]` under an external yaw moment `moment` (prime system)
    /// instead of the plant's own wave: the forcing hook of [`super::sea::SeaLoop`]. With
    /// `moment = self.wave().at(t)` this is [`Self::accelerations`], operation for operation.
    #[inline(always)]
    pub fn accelerations_with_moment(
        &self,
        moment: f64,
        du: f64,
        v: f64,
        r: f64,
        d: f64,
    ) -> Vector3<f64> {
        let mut f = self.forces(du, v, r, d);
        f[2] += moment;
        let mut a = self.mass_inv * f;
        if self.surge == SurgeMode::Frozen {
            a[0] = 0.0;
        }
        a
    }

    /// The linear static yaw-rate gain `r/δ` of the sway-yaw equations at `u0` (Nomoto's K,
    /// Eq 27), or `None` when the linear damping matrix is singular.
    pub fn linear_gain(&self) -> Option<f64> {
        let (j, b) = self.forces_jacobian(0.0, 0.0, 0.0, 0.0);
        // Steady state of J x + b δ = 0 on the sway-yaw block: r = -[J^-1 b]_r.
        let det = j[(1, 1)] * j[(2, 2)] - j[(1, 2)] * j[(2, 1)];
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        // r = -( -J21 b1 + J11 b2 ) / det  (2x2 block indices 1,2)
        Some(-(-j[(2, 1)] * b[1] + j[(1, 1)] * b[2]) / det)
    }
}

/// The linear part of a set of coefficients: every term of order two or higher set to zero.
/// (The acceleration derivatives, which are linear, are kept.)
pub fn linear_part(c: &Coefficients) -> Coefficients {
    Coefficients {
        X_0: c.X_0,
        X_udot: c.X_udot,
        X_u: c.X_u,
        Y_0: c.Y_0,
        Y_u: c.Y_u,
        Y_v: c.Y_v,
        Y_r: c.Y_r,
        Y_d: c.Y_d,
        Y_vdot: c.Y_vdot,
        Y_rdot: c.Y_rdot,
        N_0: c.N_0,
        N_u: c.N_u,
        N_v: c.N_v,
        N_r: c.N_r,
        N_d: c.N_d,
        N_vdot: c.N_vdot,
        N_rdot: c.N_rdot,
        ..Coefficients::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::abkowitz::presets::{container_mss, container_paper};

    /// Every coefficient set to a distinct value, so that each term is exercised.
    fn all_terms() -> Ship {
        let mut s = container_mss();
        let names = Coefficients::NAMES;
        // Fill through serde to reach every field by name.
        let mut table = toml::Table::new();
        for (i, name) in names.iter().enumerate() {
            let v = 1e-3 * (((i * 37) % 23) as f64 - 11.0) / 7.0;
            table.insert((*name).into(), toml::Value::Float(v));
        }
        table.insert("X_udot".into(), toml::Value::Float(-0.0002));
        table.insert("Y_vdot".into(), toml::Value::Float(-0.007));
        table.insert("Y_rdot".into(), toml::Value::Float(-0.0003));
        table.insert("N_vdot".into(), toml::Value::Float(-0.0002));
        table.insert("N_rdot".into(), toml::Value::Float(-0.0004));
        s.coefficients = toml::Value::Table(table).try_into().unwrap();
        s.xG = 0.03;
        s
    }

    #[test]
    fn jacobian_matches_central_differences() {
        let ship = all_terms();
        assert_ne!(ship.coefficients.N_dvr, 0.0);
        let p = Abkowitz::new(&ship, SurgeMode::Dynamic).unwrap();
        let pts = [
            [0.0, 0.0, 0.0, 0.0],
            [-0.05, 0.03, -0.2, 0.3],
            [0.02, -0.1, 0.4, -0.5],
        ];
        for q in pts {
            let (j, jd) = p.forces_jacobian(q[0], q[1], q[2], q[3]);
            for k in 0..4 {
                let h = 1e-6;
                let mut a = q;
                let mut b = q;
                a[k] += h;
                b[k] -= h;
                let fa = p.forces(a[0], a[1], a[2], a[3]);
                let fb = p.forces(b[0], b[1], b[2], b[3]);
                let fd = (fa - fb) / (2.0 * h);
                for i in 0..3 {
                    let an = if k < 3 { j[(i, k)] } else { jd[i] };
                    assert!(
                        (an - fd[i]).abs() < 1e-9 * (1.0 + an.abs()),
                        "d F{i} / d q{k} at {q:?}: analytic {an}, numeric {}",
                        fd[i]
                    );
                }
            }
        }
    }

    #[test]
    fn forces_reproduce_the_polynomial_term_by_term() {
        // One term at a time: Y_rrv r^2 v and N_vvr v^2 r and X_rv r v, with the Coriolis terms.
        let mut s = container_paper();
        s.coefficients = Coefficients {
            Y_rrv: 2.0,
            N_vvr: 3.0,
            X_rv: 5.0,
            X_vvu: 7.0,
            ..Coefficients::default()
        };
        s.xG = 0.1;
        let p = Abkowitz::new(&s, SurgeMode::Dynamic).unwrap();
        let (du, v, r, d) = (0.1, 0.2, 0.3, 0.4);
        let f = p.forces(du, v, r, d);
        let m = s.m;
        let u = 1.0 + du;
        assert!(
            (f[0] - (5.0 * r * v + 7.0 * v * v * du + m * v * r + m * 0.1 * r * r)).abs() < 1e-15
        );
        assert!((f[1] - (2.0 * r * r * v - m * u * r)).abs() < 1e-15);
        assert!((f[2] - (3.0 * v * v * r - m * 0.1 * u * r)).abs() < 1e-15);
    }

    #[test]
    fn mass_inverse_is_the_inverse() {
        let p = Abkowitz::new(&all_terms(), SurgeMode::Dynamic).unwrap();
        let e = p.mass_matrix() * p.mass_inverse() - Matrix3::identity();
        assert!(e.abs().max() < 1e-12);
    }

    #[test]
    fn bad_ships_are_errors() {
        let mut s = container_paper();
        s.m = 0.0;
        assert!(matches!(
            Abkowitz::new(&s, SurgeMode::Frozen),
            Err(AbkowitzError::InvalidShip { .. })
        ));
        let mut s = container_paper();
        s.Iz = f64::NAN;
        let e = Abkowitz::new(&s, SurgeMode::Frozen).unwrap_err();
        assert!(e.to_string().contains("Iz"), "{e}");
        let mut s = container_paper();
        s.coefficients.N_rdot = 1.0; // I_z - N_rdot < 0
        assert!(matches!(
            Abkowitz::new(&s, SurgeMode::Frozen),
            Err(AbkowitzError::MassMatrix { .. })
        ));
        let mut s = container_paper();
        s.coefficients.Y_vvv = f64::INFINITY;
        assert!(matches!(
            Abkowitz::new(&s, SurgeMode::Frozen),
            Err(AbkowitzError::NonFiniteCoefficient { name: "Y_vvv", .. })
        ));
    }

    #[test]
    fn linear_gain_is_nomoto_k() {
        let s = container_paper();
        let p = Abkowitz::new(&s, SurgeMode::Frozen).unwrap();
        let n = crate::ship::Nomoto::from_ship(&s, crate::ship::T3Convention::Corrected).unwrap();
        assert!((p.linear_gain().unwrap() - n.K).abs() < 1e-12 * n.K);
    }
}
