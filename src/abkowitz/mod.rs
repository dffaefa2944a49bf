//! The Abkowitz three-degree-of-freedom ship (Eqs 2, 3, 5): time-domain maneuvers, steady
//! turns (the spiral curve of Fig 2), the H(r) fit (Eq 12), IMO maneuvering trials, and the
//! comparison of the reduced yaw model (Eq 15) with the full model.
//!
//! - [`model`]: the plant — forces of Eq 5, the constant mass matrix (inverted once), surge
//!   frozen or dynamic, the wave yaw moment `f cos(Ω t)`.
//! - [`steering`]: steering laws (fixed rudder, PD heading autopilot, the paper's PD law on the
//!   yaw rate), the rudder (angle and rate limits), and the closed loops
//!   [`InstantRudder`] (`N = 6`) and [`ServoRudder`] (`N = 7`) as `OdeSystem`s.
//! - [`steady`]: steady turns by Newton, their stability, the folds of an S-shaped curve.
//! - [`fit`]: least squares of `δ = a r + b r² + c r³ + d`.
//! - [`trials`]: turning circle and zig-zag runs and their measures from the track.
//! - [`compare`]: the reduced yaw model (Eq 15) against the full model, same autopilot and wave.
//!
//! Inputs are in the prime system (lengths in L, speeds in U, time in L/U, angles in rad);
//! [`Units`] turns results into metres, seconds and degrees.

pub mod compare;
pub mod fit;
pub mod model;
pub mod plot;
pub mod presets;
pub mod steady;
pub mod steering;
pub mod trials;

pub use compare::{CompareError, CompareOptions, CompareRow, CompareSeries, Comparison, compare};
pub use fit::{FitError, HFit, LinearLimit, fit_h};
pub use model::{Abkowitz, AbkowitzError, SurgeMode, WaveMoment, linear_part};
pub use steady::{Fold, NewtonOptions, Spiral, SteadyError, SteadyTurn, SteadyTurns};
pub use steering::{
    FixedRudder, HeadingPd, InstantRudder, Motion, Rudder, RudderError, ServoRudder, ShipSystem,
    Steering, TrackPoint, YawRatePd,
};
pub use trials::{
    TrialError, TurningCircle, TurningOptions, ZigZag, ZigZagOptions, ZigZagOutcome, fit_circle,
    simulate, turning_circle, turning_measures, zigzag, zigzag_measures,
};

/// Prime-system to dimensional conversion for one ship.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Units {
    /// Ship length L in metres.
    pub length_m: f64,
    /// Speed U in m/s.
    pub speed_mps: f64,
}

impl Units {
    /// From a plant.
    pub fn of(plant: &Abkowitz) -> Self {
        Self {
            length_m: plant.length_m(),
            speed_mps: plant.speed_mps(),
        }
    }
    /// Seconds per prime time unit (L/U).
    pub fn time_s(&self) -> f64 {
        self.length_m / self.speed_mps
    }
    /// A prime time in seconds.
    pub fn seconds(&self, t: f64) -> f64 {
        t * self.time_s()
    }
    /// A prime length in metres.
    pub fn metres(&self, x: f64) -> f64 {
        x * self.length_m
    }
    /// A prime speed in m/s.
    pub fn mps(&self, u: f64) -> f64 {
        u * self.speed_mps
    }
    /// A prime yaw rate in deg/s.
    pub fn deg_per_s(&self, r: f64) -> f64 {
        (r / self.time_s()).to_degrees()
    }
    /// A dimensional yaw rate (deg/s) in prime units.
    pub fn prime_rate(&self, deg_s: f64) -> f64 {
        deg_s.to_radians() * self.time_s()
    }
}
