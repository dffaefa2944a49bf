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
//! - [`closed_loop`]: the ship under the PD law on the yaw rate as a system in `[u, v, r]` with
//!   its Jacobian (the full ship's Lyapunov spectrum).
//! - [`sea`]: the closed loop in `[u, v, r, ψ]` under an external, irregular yaw moment (a
//!   sea's), and the map from Eq 15's forcing to the ship's moment.
//! - [`compare`](mod@compare): the reduced yaw model (Eq 15) against the full model, same autopilot and wave.
//!
//! Inputs are in the prime system (lengths in L, speeds in U, time in L/U, angles in rad);
//! [`Units`] turns results into metres, seconds and degrees.

pub mod closed_loop;
pub mod compare;
pub mod fit;
pub mod model;
pub mod presets;
pub mod sea;
pub mod steady;
pub mod steering;
pub mod trials;

pub use closed_loop::YawRateLoop;
pub use compare::{
    CompareError, CompareLyapunov, CompareOptions, CompareRow, CompareSeries, Comparison,
    RowExponents, compare,
};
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

/// How the steady turns for the H(r) fit are sampled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FitSampling {
    /// A uniform grid of rudder angles, as in a spiral test (each warm-started from the previous;
    /// on an S-shaped curve this follows the branch a forward spiral test follows). Default; it
    /// gives ERRATA 7's a ≈ 0.44, c ≈ 3.97 for the paper preset.
    #[default]
    Rudder,
    /// A uniform grid of yaw rates along the traced curve (δ = H(r) is single-valued in r even
    /// for an S-shaped curve, so every branch enters the fit).
    YawRate,
}

/// Options of [`maneuvering_fit`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitOptions {
    /// The fit covers the steady turns with |δ| ≤ this (rad). Default 35°.
    pub max_rudder: f64,
    /// Number of steady turns fitted. Default 71.
    pub points: usize,
    /// How they are sampled. Default [`FitSampling::Rudder`].
    pub sampling: FitSampling,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            max_rudder: 35f64.to_radians(),
            points: 71,
            sampling: FitSampling::Rudder,
        }
    }
}

/// Why H(r) could not be fitted for a ship.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ManeuveringFitError {
    /// The ship data do not make a model.
    #[error(transparent)]
    Model(#[from] AbkowitzError),
    /// No steady-turn curve over the range.
    #[error(transparent)]
    Steady(#[from] SteadyError),
    /// The least-squares problem failed.
    #[error(transparent)]
    Fit(#[from] FitError),
}

/// The H(r) fit of a ship's steady turns, and the fitted points `(r, δ)`.
///
/// The curve is first traced by continuation over `[−max_rudder, max_rudder]` (which gives the
/// end points robustly, also for an S-shaped curve), then sampled as `opts.sampling` says.
pub fn maneuvering_fit(
    plant: &Abkowitz,
    opts: &FitOptions,
) -> Result<(HFit, Vec<(f64, f64)>), ManeuveringFitError> {
    let st = SteadyTurns::new(*plant);
    let m = opts.max_rudder;
    let curve = st.continuation(-m, m, &crate::continuation::ContinuationOptions::default())?;
    let (Some(first), Some(last)) = (curve.points.first(), curve.points.last()) else {
        return Err(SteadyError::NoneInRange {
            from_deg: -m.to_degrees(),
            to_deg: m.to_degrees(),
            reason: "the continuation returned no points".into(),
        }
        .into());
    };
    let pts: Vec<(f64, f64)> = match opts.sampling {
        FitSampling::Rudder => {
            // Start at the end of the curve nearest to δ = −max.
            let start = if (first.delta + m).abs() <= (last.delta + m).abs() {
                first
            } else {
                last
            };
            let g = nalgebra::Vector3::new(start.du, start.v, start.r);
            st.sweep_delta_from(-m, m, opts.points, &g, &NewtonOptions::default())?
                .into_iter()
                .filter_map(Result::ok)
                .map(|p| (p.r, p.delta))
                .collect()
        }
        FitSampling::YawRate => st
            .trace_by_yaw_rate(first.r, last.r, opts.points, &NewtonOptions::default())?
            .points
            .iter()
            .map(|p| (p.r, p.delta))
            .collect(),
    };
    let fit = fit_h(&pts)?;
    Ok((fit, pts))
}
