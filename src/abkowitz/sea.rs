//! The Abkowitz ship closed by the paper's PD law on the yaw rate (instantaneous rudder, as in
//! [`YawRateLoop`](super::YawRateLoop)) and driven by an external yaw moment `N_w(t) = Σ N_i
//! cos(ω_i t + φ_i)`, a sea's: `yawdyn simulate` with `equation = "abkowitz"`.
//!
//! # The same wave as Eq 15
//! Eq 15 is forced by `f(t)` (the wave elevation for a sea, `f cos(Ω̄ t)` for the regular
//! wave). Eliminating the sway from the linear sway-yaw equations turns a yaw moment `N_w`
//! into Eq 15's forcing `(N11 N_w + M11 Ṅ_w) / det M` ([`compare`](mod@super::compare), with
//! `M11 = m − Y_v̇`, `N11 = −Y_v`). So a component `f_i cos(ω_i t + φ_i)` of Eq 15's forcing is
//! the moment ([`moment_from_eq15`])
//!
//! ```text
//! N_i cos(ω_i t + φ_i − θ_i),   N_i = f_i det M / √(N11² + (M11 ω_i)²),   θ_i = atan2(M11 ω_i, N11),
//! ```
//!
//! the first-order factor `N_w / f` of `compare` applied component by component (with its
//! phase, so the ship's equivalent forcing is in phase with Eq 15's on the same clock). For the
//! linear ship the closed loop's yaw rate is then exactly Eq 15's linear limit (Eq 10) under
//! `f(t)`; every difference is the nonlinearity.
//!
//! The state is `[u, v, r, ψ]` (prime system; `ψ̇ = r`). The plant's own [`WaveMoment`]
//! (`with_wave`) is not used.
//!
//! [`WaveMoment`]: super::WaveMoment

use super::model::Abkowitz;
use super::steering::{Motion, Steering, YawRatePd};
use crate::integrate::{OdeSystem, State};
use crate::ship::Autopilot;
use crate::waves::{WaveError, WaveForcing};
use nalgebra::Matrix2;

/// The yaw moment equivalent to Eq 15's forcing `f` (prime time): see the module docs. `m`,
/// `n` are Nomoto's mass and damping matrices of Eq 8 (sway, yaw).
pub fn moment_from_eq15(
    f: &WaveForcing,
    m: &Matrix2<f64>,
    n: &Matrix2<f64>,
) -> Result<WaveForcing, WaveError> {
    let det = m.determinant();
    let (m11, n11) = (m[(0, 0)], n[(0, 0)]);
    let mut amplitude = Vec::with_capacity(f.len());
    let mut phase = Vec::with_capacity(f.len());
    for ((&a, &w), &p) in f.amplitude.iter().zip(&f.omega).zip(&f.phase) {
        let gain = (n11 * n11 + (m11 * w).powi(2)).sqrt() / det;
        amplitude.push(a * (1.0 / gain));
        phase.push(p - (m11 * w).atan2(n11));
    }
    WaveForcing::new(amplitude, f.omega.clone(), phase)
}

/// One sample of the Abkowitz ship's run (prime system: `t` in `L/U`, speeds in `U`, angles
/// in rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShipSample {
    /// Time.
    pub t: f64,
    /// `[u, v, r, ψ]`.
    pub x: [f64; 4],
    /// The rudder angle δ.
    pub delta: f64,
    /// The wave yaw moment `N_w(t)` (moment / (½ρL³U²)).
    pub moment: f64,
}

/// The closed loop `[u, v, r, ψ]` under the yaw moment `moment` (prime system).
#[derive(Debug, Clone, PartialEq)]
pub struct SeaLoop {
    /// The ship (its own wave moment unused).
    pub plant: Abkowitz,
    /// The PD law's gains and sign convention.
    pub autopilot: Autopilot,
    /// The external yaw moment `N_w(t)`.
    pub moment: WaveForcing,
}

impl SeaLoop {
    /// The rudder angle (rad) at `(t, x)` under the moment `n_w`, as
    /// [`YawRateLoop::rudder`](super::YawRateLoop::rudder) computes it.
    #[inline]
    pub fn rudder_with(&self, t: f64, x: &State<4>, n_w: f64) -> f64 {
        let du = x[0] - self.plant.u0();
        let (v, r) = (x[1], x[2]);
        let m = Motion {
            u: x[0],
            v,
            r,
            psi: x[3],
        };
        YawRatePd {
            autopilot: self.autopilot,
        }
        .command(t, &m, |d| {
            self.plant.accelerations_with_moment(n_w, du, v, r, d)[2]
        })
    }

    /// The rudder angle (rad) at `(t, x)`.
    pub fn rudder(&self, t: f64, x: &State<4>) -> f64 {
        self.rudder_with(t, x, self.moment.value(t))
    }
}

impl OdeSystem<4> for SeaLoop {
    #[inline]
    fn rhs(&self, t: f64, x: &State<4>) -> State<4> {
        let n_w = self.moment.value(t);
        let d = self.rudder_with(t, x, n_w);
        let a = self
            .plant
            .accelerations_with_moment(n_w, x[0] - self.plant.u0(), x[1], x[2], d);
        State::<4>::new(a[0], a[1], a[2], x[2])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::abkowitz::YawRateLoop;
    use crate::abkowitz::model::{SurgeMode, WaveMoment};
    use crate::abkowitz::presets::container_paper;
    use crate::ship::{Nomoto, PdLaw, T3Convention};

    fn autopilot() -> Autopilot {
        Autopilot {
            kp: 1.9,
            kd: 0.1986,
            law: PdLaw::Paper,
        }
    }

    /// One component of phase 0 is the plant's own regular wave, bit for bit.
    #[test]
    fn one_component_is_the_regular_wave_moment() {
        for surge in [SurgeMode::Frozen, SurgeMode::Dynamic] {
            let p = Abkowitz::new(&container_paper(), surge).unwrap();
            let (a, w) = (3e-4, 1.7);
            let reg = YawRateLoop::new(
                p.with_wave(WaveMoment {
                    amplitude: a,
                    omega: w,
                }),
                autopilot(),
            );
            let sea = SeaLoop {
                plant: p,
                autopilot: autopilot(),
                moment: WaveForcing::new(vec![a], vec![w], vec![0.0]).unwrap(),
            };
            for k in 0..7 {
                let t = 0.731 * k as f64;
                let x = State::<4>::new(p.u0() * 0.98, 0.01 * k as f64, -0.05, 0.3);
                let x3 = State::<3>::new(x[0], x[1], x[2]);
                let (s, r) = (sea.rhs(t, &x), reg.rhs(t, &x3));
                assert_eq!([s[0], s[1], s[2]], [r[0], r[1], r[2]], "{surge:?} t = {t}");
                assert_eq!(s[3], x[2]);
                assert_eq!(sea.rudder(t, &x), reg.rudder(t, &x3));
            }
        }
    }

    /// The moment's equivalent Eq 15 forcing `(N11 N_w + M11 Ṅ_w)/det M` is the forcing it was
    /// made from, at every instant.
    #[test]
    fn the_moment_is_equivalent_to_the_eq15_forcing() {
        let n = Nomoto::from_ship(&container_paper(), T3Convention::Corrected).unwrap();
        let f = WaveForcing::new(
            vec![0.3, 1.1, 0.02],
            vec![0.4, 2.5, 9.0],
            vec![0.0, -1.2, 2.9],
        )
        .unwrap();
        let nw = moment_from_eq15(&f, &n.M, &n.N).unwrap();
        let (m11, n11, det) = (n.M[(0, 0)], n.N[(0, 0)], n.M.determinant());
        for k in 0..20 {
            let t = 0.37 * k as f64;
            let dn: f64 = (0..3)
                .map(|i| -nw.amplitude[i] * nw.omega[i] * (nw.omega[i] * t + nw.phase[i]).sin())
                .sum();
            let eq = (n11 * nw.value(t) + m11 * dn) / det;
            assert!(
                (eq - f.value(t)).abs() <= 1e-12 * 1.5,
                "t = {t}: {eq} vs {}",
                f.value(t)
            );
        }
    }
}
