//! The Abkowitz ship closed by the paper's PD law on the yaw rate (instantaneous rudder) and
//! driven by the wave yaw moment, as a dynamical system in its own state `[u, v, r]`, with its
//! Jacobian: the full ship's Lyapunov spectrum.
//!
//! [`YawRateLoop`] is the `[u, v, r]` part of
//! [`InstantRudder`](super::InstantRudder)`<`[`YawRatePd`]`>`, the model of
//! [`compare`](mod@super::compare): the law `δ = σp kp r + σd kd ṙ(δ)` uses neither the heading nor
//! the position, so `[u, v, r]` evolves on its own and `x, y, ψ` are integrals of it (their
//! tangent directions are neutral: their exponents are 0 and are not reported).
//!
//! # Jacobian
//! With `F(x, δ)` the forces of [`Abkowitz::forces`], `A = M⁻¹ ∂F/∂x` and `b = M⁻¹ ∂F/∂δ`, the
//! rudder solves `δ = σp kp r + σd kd ṙ(x, δ)`, so by implicit differentiation
//!
//! ```text
//! ∂δ/∂x = (σp kp e_r + σd kd A_r) / (1 − σd kd b_r),    J = A + b (∂δ/∂x)ᵀ,
//! ```
//!
//! (`A_r`, `b_r` the yaw rows); the surge row is zero when the surge is frozen. The wave does
//! not enter `J`. Units: prime time `L/U`; [`Abkowitz::time_unit_s`] turns the exponents into
//! per second.

use super::model::{Abkowitz, SurgeMode};
use super::steering::{Motion, Steering, YawRatePd};
use crate::integrate::{OdeSystem, State};
use crate::lyapunov::Linearised;
use crate::ship::Autopilot;
use nalgebra::{Matrix3, Vector3};

/// The closed loop `[u, v, r]`: the Abkowitz plant (with its wave moment) under the PD law on
/// the yaw rate with an instantaneous, unlimited rudder; see the module docs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YawRateLoop {
    /// The ship (its wave moment included).
    pub plant: Abkowitz,
    /// The PD law's gains and sign convention.
    pub autopilot: Autopilot,
}

impl YawRateLoop {
    /// The closed loop of `plant` under `autopilot`.
    pub fn new(plant: Abkowitz, autopilot: Autopilot) -> Self {
        Self { plant, autopilot }
    }

    /// The rudder angle (rad) at `(t, x)`, as [`super::InstantRudder`] computes it.
    #[inline]
    pub fn rudder(&self, t: f64, x: &State<3>) -> f64 {
        let du = x[0] - self.plant.u0();
        let (v, r) = (x[1], x[2]);
        let m = Motion {
            u: x[0],
            v,
            r,
            psi: 0.0,
        };
        YawRatePd {
            autopilot: self.autopilot,
        }
        .command(t, &m, |d| self.plant.accelerations(t, du, v, r, d)[2])
    }

    /// The wave's period in prime time, or `None` without a wave.
    pub fn forcing_period(&self) -> Option<f64> {
        let w = self.plant.wave();
        (w.amplitude != 0.0 && w.omega > 0.0).then(|| std::f64::consts::TAU / w.omega)
    }
}

impl OdeSystem<3> for YawRateLoop {
    #[inline]
    fn rhs(&self, t: f64, x: &State<3>) -> State<3> {
        let d = self.rudder(t, x);
        let a = self
            .plant
            .accelerations(t, x[0] - self.plant.u0(), x[1], x[2], d);
        State::<3>::new(a[0], a[1], a[2])
    }
}

impl Linearised<3> for YawRateLoop {
    fn jacobian(&self, t: f64, x: &State<3>) -> Matrix3<f64> {
        let d = self.rudder(t, x);
        let (jf, jd) = self
            .plant
            .forces_jacobian(x[0] - self.plant.u0(), x[1], x[2], d);
        let mi = self.plant.mass_inverse();
        let a = mi * jf;
        let b: Vector3<f64> = mi * jd;
        let (sp, sd) = self.autopilot.law.signs();
        let (kp, kd) = (sp * self.autopilot.kp, sd * self.autopilot.kd);
        let den = 1.0 - kd * b[2];
        let grad = Vector3::new(kd * a[(2, 0)], kd * a[(2, 1)], kp + kd * a[(2, 2)]) / den;
        let mut j = a + b * grad.transpose();
        if self.plant.surge_mode() == SurgeMode::Frozen {
            j.row_mut(0).fill(0.0);
        }
        j
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::abkowitz::model::{WaveMoment, linear_part};
    use crate::abkowitz::presets::container_paper;
    use crate::abkowitz::steering::{InstantRudder, ShipSystem, TrackPoint};
    use crate::integrate::{DriveOptions, Rk4};
    use crate::lyapunov::{LyapunovOptions, spectrum};
    use crate::ship::PdLaw;

    fn autopilot() -> Autopilot {
        Autopilot {
            kp: 1.9,
            kd: 0.1986,
            law: PdLaw::Paper,
        }
    }

    fn plant(linear: bool, surge: SurgeMode, amplitude: f64) -> Abkowitz {
        let mut ship = container_paper();
        if linear {
            ship.coefficients = linear_part(&ship.coefficients);
        }
        Abkowitz::new(&ship, surge).unwrap().with_wave(WaveMoment {
            amplitude,
            omega: 2.0,
        })
    }

    #[test]
    fn the_loop_is_the_instant_rudder_models_surge_sway_yaw() {
        let p = plant(false, SurgeMode::Dynamic, 1e-4);
        let l = YawRateLoop::new(p, autopilot());
        let full = InstantRudder::new(
            p,
            YawRatePd {
                autopilot: autopilot(),
            },
        );
        for (k, &(dv, r)) in [(0.0, 0.0), (0.01, -0.2), (-0.03, 0.4)].iter().enumerate() {
            let t = 0.37 * k as f64;
            let pt = TrackPoint {
                v: dv,
                r,
                ..TrackPoint::straight(p.u0() * 0.97, 1.3)
            };
            let x6 = full.state(&pt);
            let x3 = State::<3>::new(x6[0], x6[1], x6[2]);
            let (a, b) = (l.rhs(t, &x3), full.rhs(t, &x6));
            assert_eq!([a[0], a[1], a[2]], [b[0], b[1], b[2]]);
            assert_eq!(l.rudder(t, &x3), full.rudder(t, &x6));
        }
    }

    /// The analytic Jacobian against central differences of the right-hand side, for the
    /// nonlinear ship with dynamic and frozen surge.
    #[test]
    fn the_jacobian_is_the_derivative_of_the_right_hand_side() {
        for surge in [SurgeMode::Dynamic, SurgeMode::Frozen] {
            let l = YawRateLoop::new(plant(false, surge, 2e-4), autopilot());
            let x = State::<3>::new(l.plant.u0() * 0.95, 0.02, -0.3);
            let t = 0.8;
            let j = l.jacobian(t, &x);
            for c in 0..3 {
                let h = 1e-6;
                let mut xp = x;
                let mut xm = x;
                xp[c] += h;
                xm[c] -= h;
                let fd = (l.rhs(t, &xp) - l.rhs(t, &xm)) / (2.0 * h);
                for r in 0..3 {
                    let scale = 1.0 + j[(r, c)].abs();
                    assert!(
                        (fd[r] - j[(r, c)]).abs() <= 1e-7 * scale,
                        "{surge:?} J[{r},{c}] = {} vs {}",
                        j[(r, c)],
                        fd[r]
                    );
                }
            }
            if surge == SurgeMode::Frozen {
                assert_eq!(j.row(0).iter().copied().collect::<Vec<_>>(), [0.0; 3]);
            }
        }
    }

    /// The linear ship with frozen surge: `J = [[0, 0], [c(t), B]]` with a constant sway-yaw
    /// block `B` (the rigid-body terms `m u r` are linear when `u` is fixed; only the column of
    /// the frozen `u` varies, with `r`), so the exponents are 0 and the real parts of `B`'s
    /// eigenvalues (an exact solution), whatever the wave.
    #[test]
    fn the_linear_ships_exponents_are_the_real_parts_of_its_eigenvalues() {
        let l = YawRateLoop::new(plant(true, SurgeMode::Frozen, 1e-3), autopilot());
        let x0 = State::<3>::new(l.plant.u0(), 0.0, 0.0);
        let j = l.jacobian(0.0, &x0);
        let mut exact: Vec<f64> = j.complex_eigenvalues().iter().map(|z| z.re).collect();
        exact.sort_by(|a, b| b.total_cmp(a));
        let period = l.forcing_period().unwrap();
        let mut st = Rk4::<12>::new(period / 400.0).unwrap();
        // The sway-yaw loop's fast mode (about −22 per unit against T = π) collapses a frame
        // re-orthonormalised once per period: the rule of `qr_per_period_for` needs at least
        // 22 π / ln 100 ≈ 15.
        let qr = crate::lyapunov::qr_per_period_for(&j, period, 1);
        assert!((15..=200).contains(&qr), "{qr}");
        let opts = LyapunovOptions {
            qr_per_period: qr,
            ..LyapunovOptions::default()
        };
        let s = spectrum(
            &l,
            &mut st,
            &x0,
            period,
            20,
            400,
            &opts,
            &DriveOptions::default(),
        )
        .unwrap();
        // Once per period, the third direction collapses (a clear error, not a wrong number).
        let mut st = Rk4::<12>::new(period / 400.0).unwrap();
        let once = LyapunovOptions::default();
        let e = spectrum(
            &l,
            &mut st,
            &x0,
            period,
            2,
            20,
            &once,
            &DriveOptions::default(),
        );
        assert!(
            matches!(
                e,
                Err(crate::lyapunov::LyapunovError::TangentCollapse { j: 3, .. })
            ),
            "{e:?}"
        );
        // The frame aligns with the eigenvectors; the residual is ln(cond)/t of the basis.
        let tol = 5e-3 * exact.iter().map(|e| e.abs()).fold(0.0, f64::max);
        for (k, (&got, &want)) in s.exponents.iter().zip(&exact).enumerate() {
            assert!(
                (got - want).abs() <= tol,
                "lambda{} = {got} vs Re(eig) = {want} (tol {tol:e})",
                k + 1
            );
        }
        // tr J is constant: the sum is ∫ tr J / t (Liouville) up to RK4's truncation error of
        // the fast mode (h |λ3| ≈ 0.17, a relative error of order (h λ3)^5 / 120 per step).
        let tr = j.trace();
        assert!(
            (s.sum() - tr).abs() <= 1e-4 * tr.abs(),
            "{} vs {tr}",
            s.sum()
        );
    }
}
