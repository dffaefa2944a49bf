//! The run config as written: serde structs that reject unknown keys.
//!
//! Every table is a strict struct (`deny_unknown_fields`), no `flatten`, no internally tagged
//! enums, so a misspelled key is always reported with its position. Validation (ranges, which
//! tables go together) happens in `config::spec` (private; its result is [`super::Spec`]).

use serde::{Deserialize, Serialize};

/// The whole run config (one TOML file).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawConfig {
    /// Free-text title, used in figure titles.
    pub title: Option<String>,
    /// Eq 17's parameters given directly (instead of `[ship]`).
    pub duffing: Option<RawDuffing>,
    /// The ship (a file or inline data); with `[autopilot]`, `[maneuvering]`, `[wave]`.
    pub ship: Option<RawShip>,
    /// PD autopilot gains and sign convention.
    pub autopilot: Option<RawAutopilot>,
    /// Options of the linear Nomoto step.
    pub nomoto: Option<RawNomoto>,
    /// The maneuvering curve H(r).
    pub maneuvering: Option<RawManeuvering>,
    /// The wave moment.
    pub wave: Option<RawWave>,
    /// Forcing frequency.
    pub forcing: Option<RawForcing>,
    /// Integrator choice and options.
    pub integrator: Option<RawIntegrator>,
    /// Initial state.
    pub initial: Option<RawInitial>,
    /// Time span.
    pub time: Option<RawTime>,
    /// Options of `yawdyn simulate`.
    pub simulate: Option<RawSimulate>,
    /// Options of `yawdyn hbm`.
    pub hbm: Option<super::hbm::RawHbm>,
    /// The parameter sweep of `yawdyn sweep`.
    pub sweep: Option<super::sweep::RawSweep>,
    /// Output options.
    pub output: Option<RawOutput>,
    /// Options of `yawdyn turn` ([`super::abkowitz::RawTurn`]).
    pub turn: Option<super::abkowitz::RawTurn>,
    /// Options of `yawdyn trial` ([`super::abkowitz::RawTrial`]).
    pub trial: Option<super::abkowitz::RawTrial>,
    /// Options of `yawdyn compare` ([`super::abkowitz::RawCompare`]).
    pub compare: Option<super::abkowitz::RawCompare>,
}

/// `[duffing]`: y'' + γ y' + α1 y + α2 y³ + Δ = F cos(Ω t) (Eq 17).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawDuffing {
    /// Damping γ (≥ 0).
    pub gamma: f64,
    /// Linear stiffness α1.
    pub alpha1: f64,
    /// Cubic stiffness α2.
    pub alpha2: f64,
    /// Offset Δ. Default 0.
    #[serde(default)]
    pub delta: f64,
    /// Forcing amplitude F (≥ 0).
    #[serde(rename = "F")]
    pub forcing: f64,
}

/// `[ship]`: either `file = "path/to/ship.toml"` (relative to the run config) or the ship data
/// inline (the keys of a ship file).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
#[allow(non_snake_case)]
pub struct RawShip {
    /// A ship file, relative to the directory of the run config.
    pub file: Option<String>,
    /// Inline: free-text name.
    pub name: Option<String>,
    /// Inline: mass m'.
    pub m: Option<f64>,
    /// Inline: yaw inertia I_z'.
    pub Iz: Option<f64>,
    /// Inline: x_G'.
    pub xG: Option<f64>,
    /// Inline: u0'.
    pub u0: Option<f64>,
    /// Inline: length in metres.
    pub length_m: Option<f64>,
    /// Inline: speed in m/s.
    pub speed_mps: Option<f64>,
    /// Inline: the Abkowitz coefficients.
    pub coefficients: Option<crate::ship::Coefficients>,
}

/// `[autopilot]`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAutopilot {
    /// Proportional gain kp.
    pub kp: f64,
    /// Derivative gain kd.
    pub kd: f64,
    /// Sign convention: "paper" (δ = −kp r + kd r', default), "printed" (δ = kp r + kd r'),
    /// "negative-feedback" (δ = −kp r − kd r').
    #[serde(default)]
    pub law: crate::ship::PdLaw,
}

/// `[nomoto]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawNomoto {
    /// "paper" (Eq 28 as printed, T3 = −0.4064 for the container ship; default) or "corrected"
    /// (the true zero of r/δ, +0.4064; ERRATA 5).
    #[serde(default)]
    pub t3: crate::ship::T3Convention,
}

/// Where H(r) comes from.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum CurveSource {
    /// The coefficients a, b, c, d given in the table.
    #[default]
    Given,
    /// A least-squares fit of the Abkowitz model's steady turns (see `yawdyn turn`).
    Fit,
}

/// `[maneuvering]`: H(r) = a r + b r² + c r³ + d (Eq 12).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawManeuvering {
    /// "given" (default) or "fit".
    #[serde(default)]
    pub source: CurveSource,
    /// Linear coefficient a.
    pub a: Option<f64>,
    /// Quadratic coefficient b. Default 0.
    pub b: Option<f64>,
    /// Cubic coefficient c.
    pub c: Option<f64>,
    /// Constant d. Default 0.
    pub d: Option<f64>,
    /// For `source = "fit"`: the largest rudder angle of the steady turns fitted, degrees.
    pub fit_max_rudder_deg: Option<f64>,
}

/// `[wave]`: exactly one of `F`, `f`, `sea_state`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawWave {
    /// The nondimensional forcing amplitude F of Eq 17 directly.
    #[serde(rename = "F")]
    pub forcing: Option<f64>,
    /// The wave-moment amplitude f of Eq 15 (the wave amplitude in metres, ERRATA 10).
    pub f: Option<f64>,
    /// A named sea state of Table 3 (`configs/sea_states.toml`).
    pub sea_state: Option<String>,
    /// With `sea_state`: the wave height in metres (within the band); default the band's
    /// representative height.
    pub wave_height_m: Option<f64>,
}

/// `[forcing]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawForcing {
    /// Nondimensional forcing frequency Ω of Eq 17 (> 0).
    pub omega: Option<f64>,
}

/// The integration method (defined in [`crate::integrate`]; re-exported here for the config
/// layer).
pub use crate::integrate::Method;

/// `[integrator]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawIntegrator {
    /// "rk4", "dopri5" (default) or "dop853".
    #[serde(default)]
    pub method: Method,
    /// RK4: steps per forcing period. Default 200.
    pub steps_per_period: Option<u64>,
    /// Adaptive: relative tolerance. Default 1e-9.
    pub rtol: Option<f64>,
    /// Adaptive: absolute tolerance. Default 1e-9.
    pub atol: Option<f64>,
    /// Adaptive: largest step (time units of Eq 17). Default: a tenth of the forcing period.
    pub h_max: Option<f64>,
    /// Adaptive: smallest step. Default 1e-12.
    pub h_min: Option<f64>,
    /// Step limit (accepted + rejected). Default 10^8.
    pub max_steps: Option<u64>,
    /// Divergence bound on max(|y|, |y'|). Default 1e6.
    pub divergence_bound: Option<f64>,
}

/// `[initial]`: the state of Eq 17 at t = 0.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawInitial {
    /// y(0). Default 0.
    pub y: Option<f64>,
    /// y'(0). Default 0.
    pub ydot: Option<f64>,
}

/// `[time]`: how long to integrate, in forcing periods T = 2π/Ω.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTime {
    /// Periods integrated and discarded before recording. Default 200.
    pub transient_periods: Option<u64>,
    /// Periods recorded (Poincaré points, spectrum, time history). Default 100.
    pub record_periods: Option<u64>,
    /// Samples per period in `timeseries.csv` and the spectrum. Default 64.
    pub samples_per_period: Option<u64>,
}

/// Which equation `yawdyn simulate` integrates.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Equation {
    /// Eq 17 (nondimensional; default).
    #[default]
    #[serde(rename = "eq17")]
    Eq17,
    /// Eq 15 (reduced yaw-rate model, prime-system time; ship-derived configs only).
    #[serde(rename = "eq15")]
    Eq15,
    /// Eq 10 (linear Nomoto model with the PD autopilot; ship-derived configs only).
    #[serde(rename = "eq10")]
    Eq10,
}

/// `[simulate]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSimulate {
    /// "eq17" (default), "eq15" or "eq10".
    #[serde(default)]
    pub equation: Equation,
}

/// `[output]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutput {
    /// Output directory, relative to the working directory. Default `out/<config file stem>`.
    pub dir: Option<String>,
    /// Whether to draw PNGs. Default true.
    pub png: Option<bool>,
}
