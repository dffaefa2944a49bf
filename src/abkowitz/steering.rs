//! Steering laws, the rudder, and the closed-loop systems that the integrators step.
//!
//! Two closed loops, both [`OdeSystem`]s over the state `[u, v, r, x, y, ψ]` (prime system):
//! - [`InstantRudder`] (`N = 6`): the rudder angle is the (saturated) command at every instant.
//!   This is what the paper's reduction assumes.
//! - [`ServoRudder`] (`N = 7`, state `[u, v, r, x, y, ψ, δ]`): a first-order steering machine
//!   `δ̇ = clamp((sat(δ_c) − δ) / T_δ, ±δ̇_max)` with an angle limit and a rate limit (the form
//!   of Fossen's MSS `container.m`).
//!
//! The steering laws ([`Steering`]): a fixed rudder angle ([`FixedRudder`]), a PD heading
//! autopilot ([`HeadingPd`]) and the paper's PD law on the yaw rate ([`YawRatePd`]).
//!
//! # What the paper's reduction assumes about the autopilot
//! Eq 10 and Eq 34 follow from Nomoto's model `T1 T2 r̈ + (T1 + T2) ṙ + r = K (δ + T3 δ̇)` with
//! `δ = −kp r + kd ṙ` (ERRATA 6; in general `δ = σp kp r + σd kd ṙ`, [`PdLaw::signs`](crate::ship::PdLaw::signs)) substituted,
//! `δ̇` obtained by differentiating the law (so `r̈` appears on the right). That presumes
//! - a *yaw-rate regulator* driving `r` to 0, not a heading autopilot: `ψ` does not appear, so the
//!   heading drifts freely;
//! - a rudder that follows the command instantly, without angle or rate limits;
//! - a law that needs `ṙ`, so with an instantaneous rudder `δ` and `ṙ` determine each other
//!   (an algebraic loop, solved exactly by [`YawRatePd`]);
//! - the linear rudder force of Nomoto's model (`K (δ + T3 δ̇)`) even at large rudder angles,
//!   with all nonlinearity lumped into `H(r)`.
//!
//! [`HeadingPd`] is the conventional alternative with the same gains and sign convention one
//! derivative lower: `δ = σp kp (ψ − ψ_ref) + σd kd r`. For a conventional (stabilising) heading
//! autopilot on a ship with `K > 0` use [`PdLaw::NegativeFeedback`](crate::ship::PdLaw::NegativeFeedback); the paper's signs (−, +) feed
//! the yaw rate back positively.

use super::model::Abkowitz;
use crate::integrate::{OdeSystem, State};
use crate::ship::Autopilot;

/// The motion a steering law sees (prime system).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Motion {
    /// Surge speed u.
    pub u: f64,
    /// Sway speed v.
    pub v: f64,
    /// Yaw rate r.
    pub r: f64,
    /// Heading ψ (rad, not wrapped).
    pub psi: f64,
}

/// A rudder command law.
pub trait Steering {
    /// The commanded rudder angle (rad) at prime time `t`. `rdot_at(δ)` is the yaw acceleration
    /// the ship would have at this instant with rudder angle `δ` (for laws that use `ṙ`).
    fn command<F: Fn(f64) -> f64>(&self, t: f64, m: &Motion, rdot_at: F) -> f64;
}

/// A constant rudder command (turning circle, spiral test, zig-zag segments).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FixedRudder {
    /// Rudder angle in radians.
    pub delta: f64,
}

impl Steering for FixedRudder {
    #[inline(always)]
    fn command<F: Fn(f64) -> f64>(&self, _t: f64, _m: &Motion, _rdot_at: F) -> f64 {
        self.delta
    }
}

/// PD heading autopilot `δ = σp kp (ψ − ψ_ref) + σd kd r` (signs from the autopilot's [`PdLaw`](crate::ship::PdLaw)).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HeadingPd {
    /// Gains and sign convention.
    pub autopilot: Autopilot,
    /// Heading reference ψ_ref (rad).
    pub psi_ref: f64,
}

impl Steering for HeadingPd {
    #[inline(always)]
    fn command<F: Fn(f64) -> f64>(&self, _t: f64, m: &Motion, _rdot_at: F) -> f64 {
        let (sp, sd) = self.autopilot.law.signs();
        sp * self.autopilot.kp * (m.psi - self.psi_ref) + sd * self.autopilot.kd * m.r
    }
}

/// The paper's PD law on the yaw rate, `δ = σp kp r + σd kd ṙ` (Sec 2.1, ERRATA 6).
///
/// With an instantaneous rudder `ṙ` depends on `δ`: the command solves `δ = σp kp r + σd kd
/// ṙ(δ)` by secant iteration (exact after one step when the rudder force is affine in `δ`, as for
/// both presets). With a servo, `ṙ` is the current yaw acceleration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct YawRatePd {
    /// Gains and sign convention.
    pub autopilot: Autopilot,
}

impl Steering for YawRatePd {
    #[inline]
    fn command<F: Fn(f64) -> f64>(&self, _t: f64, m: &Motion, rdot_at: F) -> f64 {
        let (sp, sd) = self.autopilot.law.signs();
        let p = sp * self.autopilot.kp * m.r;
        let dk = sd * self.autopilot.kd;
        let g = |d: f64| p + dk * rdot_at(d);
        // Secant iteration on φ(δ) = δ − g(δ).
        let mut da = 0.0;
        let mut fa = -g(0.0);
        let mut db = -fa;
        let mut fb = db - g(db);
        for _ in 0..12 {
            if fb == 0.0 || fb.abs() <= 1e-15 * (1.0 + db.abs()) {
                break;
            }
            let den = fb - fa;
            if den == 0.0 || !den.is_finite() {
                break;
            }
            let dn = db - fb * (db - da) / den;
            da = db;
            fa = fb;
            db = dn;
            fb = db - g(db);
        }
        db
    }
}

/// The steering machine: angle limit, rate limit, servo time constant (prime units).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rudder {
    /// Largest |δ| in radians (`f64::INFINITY` for none).
    pub max_angle: f64,
    /// Largest |δ̇| in radians per prime time unit (`f64::INFINITY` for none). Servo only.
    pub max_rate: f64,
    /// Servo time constant `T_δ` in prime time units (> 0). Servo only.
    pub time_constant: f64,
}

impl Default for Rudder {
    /// No limits; a servo time constant of 0.01 prime units (used only by [`ServoRudder`]).
    fn default() -> Self {
        Self {
            max_angle: f64::INFINITY,
            max_rate: f64::INFINITY,
            time_constant: 0.01,
        }
    }
}

/// Why a rudder specification is rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RudderError {
    /// The angle limit is not in (0, 90°].
    #[error("rudder angle limit {deg} deg must be in (0, 90]")]
    AngleLimit {
        /// The value in degrees.
        deg: f64,
    },
    /// The rate limit is not positive.
    #[error("rudder rate limit {deg_s} deg/s must be > 0")]
    RateLimit {
        /// The value in deg/s.
        deg_s: f64,
    },
    /// The servo time constant is not positive.
    #[error("rudder servo time constant {s} s must be finite and > 0")]
    TimeConstant {
        /// The value in seconds.
        s: f64,
    },
}

impl Rudder {
    /// A rudder from dimensional data: limits in degrees and deg/s (`None` for none), the servo
    /// time constant in seconds, converted with the prime time unit `L/U` (seconds).
    pub fn from_dimensional(
        max_angle_deg: Option<f64>,
        max_rate_deg_s: Option<f64>,
        time_constant_s: f64,
        time_unit_s: f64,
    ) -> Result<Self, RudderError> {
        let max_angle = match max_angle_deg {
            None => f64::INFINITY,
            Some(d) if d > 0.0 && d <= 90.0 => d.to_radians(),
            Some(d) => return Err(RudderError::AngleLimit { deg: d }),
        };
        let max_rate = match max_rate_deg_s {
            None => f64::INFINITY,
            Some(r) if r > 0.0 && r.is_finite() => r.to_radians() * time_unit_s,
            Some(r) => return Err(RudderError::RateLimit { deg_s: r }),
        };
        if !(time_constant_s.is_finite() && time_constant_s > 0.0) {
            return Err(RudderError::TimeConstant { s: time_constant_s });
        }
        Ok(Self {
            max_angle,
            max_rate,
            time_constant: time_constant_s / time_unit_s,
        })
    }

    /// `δ` clamped to the angle limit.
    #[inline(always)]
    pub fn saturate(&self, d: f64) -> f64 {
        d.clamp(-self.max_angle, self.max_angle)
    }
}

/// One recorded instant of a maneuver, prime system (angles in radians).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct TrackPoint {
    /// Time (units of L/U).
    pub t: f64,
    /// Surge speed (units of U).
    pub u: f64,
    /// Sway speed (units of U).
    pub v: f64,
    /// Yaw rate (units of U/L).
    pub r: f64,
    /// Earth-fixed x (north; units of L).
    pub x: f64,
    /// Earth-fixed y (east; units of L).
    pub y: f64,
    /// Heading (rad, continuous).
    pub psi: f64,
    /// Actual rudder angle (rad).
    pub delta: f64,
}

impl TrackPoint {
    /// Straight running at speed `u0` from the origin on heading `psi`, rudder amidships.
    pub fn straight(u0: f64, psi: f64) -> Self {
        Self {
            u: u0,
            psi,
            ..Self::default()
        }
    }
}

/// A closed-loop ship that the trial and comparison drivers can run, generic over `N`.
pub trait ShipSystem<const N: usize>: OdeSystem<N> {
    /// The steering law.
    type Steer: Steering;
    /// The plant.
    fn plant(&self) -> &Abkowitz;
    /// The steering law.
    fn steering(&self) -> &Self::Steer;
    /// The steering law, mutable (e.g. to reverse a zig-zag's rudder).
    fn steering_mut(&mut self) -> &mut Self::Steer;
    /// The state vector for a point (its `t` is ignored; its `delta` is used by servo models).
    fn state(&self, p: &TrackPoint) -> State<N>;
    /// The point for a state at time `t`, with the actual rudder angle.
    fn point(&self, t: f64, x: &State<N>) -> TrackPoint;
}

#[inline(always)]
fn kinematics(u: f64, v: f64, psi: f64) -> (f64, f64) {
    let (s, c) = psi.sin_cos();
    (u * c - v * s, u * s + v * c)
}

/// The closed loop with an instantaneous rudder, state `[u, v, r, x, y, ψ]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct InstantRudder<S> {
    /// The ship.
    pub plant: Abkowitz,
    /// The steering law.
    pub steering: S,
    /// Angle limit (rad; `f64::INFINITY` for none). The rate limit does not apply.
    pub max_angle: f64,
}

impl<S: Steering> InstantRudder<S> {
    /// The closed loop without an angle limit.
    pub fn new(plant: Abkowitz, steering: S) -> Self {
        Self {
            plant,
            steering,
            max_angle: f64::INFINITY,
        }
    }

    /// The rudder angle at `(t, x)`.
    #[inline(always)]
    pub fn rudder(&self, t: f64, x: &State<6>) -> f64 {
        let du = x[0] - self.plant.u0();
        let (v, r) = (x[1], x[2]);
        let m = Motion {
            u: x[0],
            v,
            r,
            psi: x[5],
        };
        let d = self
            .steering
            .command(t, &m, |d| self.plant.accelerations(t, du, v, r, d)[2]);
        d.clamp(-self.max_angle, self.max_angle)
    }
}

impl<S: Steering> OdeSystem<6> for InstantRudder<S> {
    #[inline]
    fn rhs(&self, t: f64, x: &State<6>) -> State<6> {
        let d = self.rudder(t, x);
        let a = self
            .plant
            .accelerations(t, x[0] - self.plant.u0(), x[1], x[2], d);
        let (xd, yd) = kinematics(x[0], x[1], x[5]);
        State::<6>::new(a[0], a[1], a[2], xd, yd, x[2])
    }
}

impl<S: Steering> ShipSystem<6> for InstantRudder<S> {
    type Steer = S;
    fn plant(&self) -> &Abkowitz {
        &self.plant
    }
    fn steering(&self) -> &S {
        &self.steering
    }
    fn steering_mut(&mut self) -> &mut S {
        &mut self.steering
    }
    fn state(&self, p: &TrackPoint) -> State<6> {
        State::<6>::new(p.u, p.v, p.r, p.x, p.y, p.psi)
    }
    fn point(&self, t: f64, x: &State<6>) -> TrackPoint {
        TrackPoint {
            t,
            u: x[0],
            v: x[1],
            r: x[2],
            x: x[3],
            y: x[4],
            psi: x[5],
            delta: self.rudder(t, x),
        }
    }
}

/// The closed loop with a steering machine, state `[u, v, r, x, y, ψ, δ]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoRudder<S> {
    /// The ship.
    pub plant: Abkowitz,
    /// The steering law.
    pub steering: S,
    /// The steering machine.
    pub rudder: Rudder,
}

impl<S: Steering> ServoRudder<S> {
    /// The closed loop.
    pub fn new(plant: Abkowitz, steering: S, rudder: Rudder) -> Self {
        Self {
            plant,
            steering,
            rudder,
        }
    }
}

impl<S: Steering> OdeSystem<7> for ServoRudder<S> {
    #[inline]
    fn rhs(&self, t: f64, x: &State<7>) -> State<7> {
        let d = x[6];
        let a = self
            .plant
            .accelerations(t, x[0] - self.plant.u0(), x[1], x[2], d);
        let m = Motion {
            u: x[0],
            v: x[1],
            r: x[2],
            psi: x[5],
        };
        let dc = self.rudder.saturate(self.steering.command(t, &m, |_| a[2]));
        let rate = ((dc - d) / self.rudder.time_constant)
            .clamp(-self.rudder.max_rate, self.rudder.max_rate);
        let (xd, yd) = kinematics(x[0], x[1], x[5]);
        let mut out = State::<7>::zeros();
        out[0] = a[0];
        out[1] = a[1];
        out[2] = a[2];
        out[3] = xd;
        out[4] = yd;
        out[5] = x[2];
        out[6] = rate;
        out
    }
}

impl<S: Steering> ShipSystem<7> for ServoRudder<S> {
    type Steer = S;
    fn plant(&self) -> &Abkowitz {
        &self.plant
    }
    fn steering(&self) -> &S {
        &self.steering
    }
    fn steering_mut(&mut self) -> &mut S {
        &mut self.steering
    }
    fn state(&self, p: &TrackPoint) -> State<7> {
        State::<7>::from([p.u, p.v, p.r, p.x, p.y, p.psi, p.delta])
    }
    fn point(&self, t: f64, x: &State<7>) -> TrackPoint {
        TrackPoint {
            t,
            u: x[0],
            v: x[1],
            r: x[2],
            x: x[3],
            y: x[4],
            psi: x[5],
            delta: x[6],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::abkowitz::model::SurgeMode;
    use crate::abkowitz::presets::container_paper;
    use crate::ship::PdLaw;

    #[test]
    fn yaw_rate_law_solves_its_algebraic_loop() {
        let plant = Abkowitz::new(&container_paper(), SurgeMode::Frozen).unwrap();
        let ap = Autopilot {
            kp: 1.9,
            kd: 0.1986,
            law: PdLaw::Paper,
        };
        let sys = InstantRudder::new(plant, YawRatePd { autopilot: ap });
        let x = State::<6>::new(1.0, -0.01, 0.05, 0.0, 0.0, 0.3);
        let d = sys.rudder(0.0, &x);
        let rdot = plant.accelerations(0.0, 0.0, x[1], x[2], d)[2];
        let law = -ap.kp * x[2] + ap.kd * rdot;
        assert!((d - law).abs() < 1e-14, "delta {d} vs law {law}");
        assert!(d != 0.0);
    }

    #[test]
    fn heading_law_signs() {
        let ap = Autopilot {
            kp: 2.0,
            kd: 3.0,
            law: PdLaw::NegativeFeedback,
        };
        let h = HeadingPd {
            autopilot: ap,
            psi_ref: 0.1,
        };
        let m = Motion {
            u: 1.0,
            v: 0.0,
            r: 0.5,
            psi: 0.3,
        };
        let d = h.command(0.0, &m, |_| 0.0);
        assert!((d - (-2.0 * 0.2 - 3.0 * 0.5)).abs() < 1e-15);
    }

    #[test]
    fn servo_respects_rate_and_angle_limits() {
        let plant = Abkowitz::new(&container_paper(), SurgeMode::Frozen).unwrap();
        let rudder = Rudder::from_dimensional(Some(35.0), Some(2.5), 1.0, 175.0 / 15.0).unwrap();
        let sys = ServoRudder::new(plant, FixedRudder { delta: 1.0 }, rudder);
        let x = sys.state(&TrackPoint::straight(1.0, 0.0));
        let f = sys.rhs(0.0, &x);
        // Rate-limited: 2.5 deg/s in prime units.
        assert!((f[6] - 2.5f64.to_radians() * 175.0 / 15.0).abs() < 1e-12);
        // At the angle limit the command is saturated, so the rudder stops there.
        let mut p = TrackPoint::straight(1.0, 0.0);
        p.delta = 35f64.to_radians();
        let f = sys.rhs(0.0, &sys.state(&p));
        assert!(f[6].abs() < 1e-12);
        assert!(matches!(
            Rudder::from_dimensional(Some(95.0), None, 1.0, 1.0),
            Err(RudderError::AngleLimit { .. })
        ));
    }
}
