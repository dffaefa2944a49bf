//! The run config as written: serde structs that reject unknown keys, one per table, every
//! command's tables included (so that this module imports no validator and the schema as
//! written is in one file).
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
    pub hbm: Option<RawHbm>,
    /// The parameter sweep of `yawdyn sweep`.
    pub sweep: Option<RawSweep>,
    /// The two-parameter map of `yawdyn map` ([`RawMap`]).
    pub map: Option<RawMap>,
    /// The Monte Carlo ensemble of `yawdyn sweep` under an irregular sea
    /// ([`super::ensemble::RawMonteCarlo`]).
    pub monte_carlo: Option<super::ensemble::RawMonteCarlo>,
    /// The basins of attraction of `yawdyn basins` ([`RawBasins`]).
    pub basins: Option<RawBasins>,
    /// Output options.
    pub output: Option<RawOutput>,
    /// Options of `yawdyn turn` ([`RawTurn`]).
    pub turn: Option<RawTurn>,
    /// Options of `yawdyn trial` ([`RawTrial`]).
    pub trial: Option<RawTrial>,
    /// Options of `yawdyn compare` ([`RawCompare`]).
    pub compare: Option<RawCompare>,
    /// Lyapunov exponents of `simulate` and `sweep` ([`RawLyapunov`]).
    pub lyapunov: Option<RawLyapunov>,
}

/// `[lyapunov]`: the Lyapunov exponents of `simulate` (on by default) and `sweep` (off by
/// default), see [`crate::lyapunov`].
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawLyapunov {
    /// Compute them (default: true for `simulate`, false for `sweep`).
    pub enabled: Option<bool>,
    /// Re-orthonormalisations per forcing period (1..=10000, default 1).
    pub qr_per_period: Option<i64>,
    /// Blocks of the recorded window for the standard errors (2..=1000, default 10).
    pub blocks: Option<i64>,
    /// Periods before the recorded window at which the tangent frame starts (0..=the
    /// transient periods; default: at t = 0).
    pub align_periods: Option<i64>,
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
    /// Irregular seas (`yawdyn simulate`): "regular" (the one wave above through the irregular
    /// path), "pierson_moskowitz" ("pm"), "bretschneider" ("ittc") or "jonswap"; the keys
    /// below are validated in `config::wave` ([`super::wave`]).
    pub spectrum: Option<super::wave::SeaKind>,
    /// Significant wave height Hs, m (> 0); or `sea_state` (its representative height).
    pub hs_m: Option<f64>,
    /// Peak period Tp, s (> 0): Bretschneider and JONSWAP.
    pub tp_s: Option<f64>,
    /// JONSWAP peak enhancement γ in [1, 10]. Default 3.3.
    pub gamma: Option<f64>,
    /// JONSWAP width below the peak. Default 0.07.
    pub sigma_a: Option<f64>,
    /// JONSWAP width above the peak. Default 0.09.
    pub sigma_b: Option<f64>,
    /// Heading relative to the waves, degrees in [−180, 360], 180 = head seas. Default 180.
    pub heading_deg: Option<f64>,
    /// Number of wave components, 1..=100000. Default 200.
    pub components: Option<u64>,
    /// Seed of the random frequencies and phases. Default 0.
    pub seed: Option<u64>,
    /// Lower frequency cut-off, rad/s. Default 0.5 ωp.
    pub omega_min_rad_s: Option<f64>,
    /// Upper frequency cut-off, rad/s. Default 5 ωp.
    pub omega_max_rad_s: Option<f64>,
    /// `[duffing]` configs: seconds per unit of Eq 17's time (the spectrum is in seconds).
    /// Default 1.
    pub time_unit_s: Option<f64>,
    /// Statistics: the fraction of time with y above this (Eq 17's y).
    pub threshold_y: Option<f64>,
    /// Statistics (ship-derived): the fraction of time with the yaw rate r above this, deg/s.
    pub threshold_deg_s: Option<f64>,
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
    /// The Abkowitz 3-DOF ship closed by the PD autopilot on the yaw rate (prime-system time,
    /// state `[u, v, r, ψ]`; ship-derived configs with Abkowitz coefficients only).
    #[serde(rename = "abkowitz")]
    Abkowitz,
}

/// `[simulate]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSimulate {
    /// "eq17" (default), "eq15", "eq10" or "abkowitz".
    #[serde(default)]
    pub equation: Equation,
}

/// `[output]`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawOutput {
    /// Output directory, relative to the working directory. Default `out/<config file stem>`.
    pub dir: Option<String>,
    /// Whether to draw PNGs. Default true. Kept for old configs; `figures` supersedes it.
    pub png: Option<bool>,
    /// The figure formats: `["png"]` (default), `["svg"]`, `["png", "svg"]`, or `[]` for none.
    /// When given, `png` is ignored.
    pub figures: Option<Vec<crate::output::FigureFormat>>,
    /// The rows of a sweep's `poincare.csv`: `"all"` (default) or `"distinct"` (the distinct
    /// points of each periodic point, with a `multiplicity` column).
    pub poincare: Option<crate::output::sweep::PoincareRows>,
}

impl RawOutput {
    /// The figure formats: `figures` when given, else PNG unless `png = false`.
    pub fn figure_formats(&self) -> Vec<crate::output::FigureFormat> {
        let mut f = match (&self.figures, self.png) {
            (Some(f), _) => f.clone(),
            (None, Some(false)) => Vec::new(),
            (None, _) => vec![crate::output::FigureFormat::Png],
        };
        let mut seen = Vec::new();
        f.retain(|x| {
            let new = !seen.contains(x);
            seen.push(*x);
            new
        });
        f
    }
}

/// `[sweep]` as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawSweep {
    /// The swept parameter's name. Default "omega".
    pub parameter: Option<String>,
    /// `[start, end]` (with `points`).
    pub range: Option<Vec<f64>>,
    /// Number of values in `range`.
    pub points: Option<i64>,
    /// Explicit values (instead of `range` and `points`).
    pub values: Option<Vec<f64>>,
    /// "independent" (default), "forward", "backward" or "both".
    pub mode: Option<crate::sweep::Mode>,
    /// Forcing periods discarded at each point. Default 500.
    pub transient_periods: Option<i64>,
    /// Forcing periods recorded at each point. Default 200.
    pub record_periods: Option<i64>,
    /// Largest period detected. Default 16.
    pub p_max: Option<i64>,
    /// Relative tolerance of the period detection. Default 1e-6.
    pub tolerance: Option<f64>,
    /// "auto" (default), "scalar", "avx512", "avx2", "sse2" or "portable".
    pub kernel: Option<String>,
}

/// `[map]` as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawMap {
    /// The horizontal axis.
    pub x: Option<RawAxis>,
    /// The vertical axis.
    pub y: Option<RawAxis>,
    /// Forcing periods discarded at each cell. Default 500.
    pub transient_periods: Option<i64>,
    /// Forcing periods recorded at each cell. Default 200.
    pub record_periods: Option<i64>,
    /// Largest period detected. Default 16.
    pub p_max: Option<i64>,
    /// Relative tolerance of the period detection. Default 1e-6.
    pub tolerance: Option<f64>,
    /// "auto" (default), "reference", "avx512", "avx2", "sse2" or "portable".
    pub kernel: Option<String>,
    /// The initial states of every cell (default: `[initial]`'s one state).
    pub initial_states: Option<RawInitialStates>,
}

/// `[map] initial_states`: `{ kind = "list", states = [[y, ydot], ...] }`,
/// `{ kind = "grid", y = [a, b], ydot = [c, d], points = [ny, nydot] }` or
/// `{ kind = "random", y = [a, b], ydot = [c, d], count = K, seed = S }`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawInitialStates {
    /// "list", "grid" or "random".
    pub kind: Option<String>,
    /// The states of a list.
    pub states: Option<Vec<Vec<f64>>>,
    /// The `y` range of a grid or random box.
    pub y: Option<Vec<f64>>,
    /// The `ydot` range of a grid or random box.
    pub ydot: Option<Vec<f64>>,
    /// A grid's points on `y` and on `ydot`.
    pub points: Option<Vec<i64>>,
    /// The number of random states.
    pub count: Option<i64>,
    /// The random states' seed (default 0).
    pub seed: Option<i64>,
}

/// `[basins]` as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawBasins {
    /// The `y(0)` axis of the grid of initial states.
    pub y0: Option<RawStateAxis>,
    /// The `y'(0)` axis.
    pub ydot0: Option<RawStateAxis>,
    /// Forcing periods discarded from each state. Default 500.
    pub transient_periods: Option<i64>,
    /// Forcing periods recorded. Default 200.
    pub record_periods: Option<i64>,
    /// Largest period detected. Default 16.
    pub p_max: Option<i64>,
    /// Relative tolerance of the period detection. Default 1e-6.
    pub tolerance: Option<f64>,
    /// "auto" (default), "reference", "avx512", "avx2", "sse2" or "portable".
    pub kernel: Option<String>,
}

/// One axis of `[basins]`: `{ range = [a, b], points = n }`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawStateAxis {
    /// `[start, end]`.
    pub range: Option<Vec<f64>>,
    /// Number of values (>= 2).
    pub points: Option<i64>,
}

/// One axis of `[map]`: `{ parameter = "omega", range = [a, b], points = n }` or
/// `{ parameter = "F", values = [...] }`.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawAxis {
    /// The parameter's name (as in `[sweep] parameter`).
    pub parameter: Option<String>,
    /// `[start, end]` (with `points`).
    pub range: Option<Vec<f64>>,
    /// Number of values in `range` (>= 2).
    pub points: Option<i64>,
    /// Explicit, strictly increasing values (instead of `range` and `points`).
    pub values: Option<Vec<f64>>,
    /// "linear" (default) or "log" (geometric spacing of `range`).
    pub spacing: Option<String>,
    /// With `parameter = "sea_state"`: Table 3's bands by name, or `"table3"` for all of them
    /// that have a representative height.
    pub bands: Option<RawBands>,
}

/// `bands` of a sea-state axis: a list of names, or one word (`"table3"`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RawBands {
    /// `"table3"`.
    Word(String),
    /// `["calm", "smooth", ...]`.
    Names(Vec<String>),
}

/// `[hbm]` as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawHbm {
    /// "single" (default), "multi" or "shooting".
    pub method: Option<crate::hbm::Method>,
    /// Harmonics H. Default 7.
    pub harmonics: Option<u64>,
    /// Lower end of the Ω range. Default 0.2.
    pub omega_min: Option<f64>,
    /// Upper end of the Ω range. Default 2.0.
    pub omega_max: Option<f64>,
    /// Forcing amplitudes F, one branch each. Default: the model's F.
    pub forcing_levels: Option<Vec<f64>>,
    /// Whether to compute stability. Default true.
    pub stability: Option<bool>,
    /// Shooting: samples per period of each orbit. Default 256.
    pub orbit_samples: Option<u64>,
    /// A sweep `summary.csv` to overlay, relative to this config file.
    pub overlay: Option<String>,
    /// First arclength step. Default 0.01.
    pub ds0: Option<f64>,
    /// Smallest step (below it the branch ends as stalled). Default 1e-8.
    pub ds_min: Option<f64>,
    /// Largest step. Default 0.02.
    pub ds_max: Option<f64>,
    /// Largest number of points per branch. Default 2000.
    pub max_points: Option<u64>,
    /// Newton tolerance on `|F|_∞`. Default 1e-11.
    pub newton_tol: Option<f64>,
    /// Newton iterations per step before the step is shortened. Default 12.
    pub max_newton_iters: Option<u64>,
}

/// `[turn]` as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTurn {
    /// Lower end of the rudder range, degrees. Default −35.
    pub rudder_min_deg: Option<f64>,
    /// Upper end of the rudder range, degrees. Default 35.
    pub rudder_max_deg: Option<f64>,
    /// "frozen" (default) or "dynamic".
    pub surge: Option<crate::abkowitz::SurgeMode>,
    /// The H(r) fit covers |δ| ≤ this, degrees. Default min(35, range).
    pub fit_max_rudder_deg: Option<f64>,
    /// Steady turns in the fit. Default 71.
    pub fit_points: Option<u64>,
    /// "rudder" (default) or "yaw-rate".
    pub fit_sampling: Option<crate::abkowitz::FitSampling>,
    /// Largest continuation step. Default 0.01.
    pub ds_max: Option<f64>,
}

/// How the rudder is modelled in the trials.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RudderModel {
    /// A steering machine with angle and rate limits (default).
    #[default]
    Servo,
    /// The rudder angle follows the command instantly (angle limit only).
    Instant,
}

/// `[trial]` as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawTrial {
    /// "servo" (default) or "instant".
    pub rudder: Option<RudderModel>,
    /// Rudder angle limit, degrees (0, 90]. Default 35.
    pub max_rudder_deg: Option<f64>,
    /// Rudder rate limit, deg/s (servo only). Default 2.5.
    pub max_rudder_rate_deg_s: Option<f64>,
    /// Servo time constant, seconds (servo only). Default 1.
    pub servo_time_constant_s: Option<f64>,
    /// Turning-circle rudder angle, degrees (sign = side). Default 35.
    pub turning_rudder_deg: Option<f64>,
    /// Turning circle: stop after this heading change, degrees. Default 540.
    pub heading_change_deg: Option<f64>,
    /// Turning circle: steady after this heading change, degrees. Default 360.
    pub steady_from_deg: Option<f64>,
    /// Zig-zags as [rudder, checking heading] pairs in degrees. Default [[10, 10], [20, 20]].
    pub zigzag: Option<Vec<[f64; 2]>>,
    /// Rudder reversals per zig-zag. Default 4.
    pub zigzag_reversals: Option<u64>,
    /// Time limit of each trial, seconds. Default 3600.
    pub max_time_s: Option<f64>,
    /// Output interval, seconds. Default 1.
    pub dt_s: Option<f64>,
    /// RK4 step, seconds. Default 0.1.
    pub step_s: Option<f64>,
    /// Interval of the ship outlines on the track figure, seconds. Default 30.
    pub outline_every_s: Option<f64>,
}

/// `[compare]` as written.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RawCompare {
    /// Eq 15 wave amplitudes f. Default: the representative f = H/2 of Table 3's sea states.
    pub amplitudes: Option<Vec<f64>>,
    /// Wave periods simulated. Default 60.
    pub periods: Option<u64>,
    /// Wave periods left out of the statistics. Default 30.
    pub transient_periods: Option<u64>,
    /// Output samples per wave period. Default 64.
    pub samples_per_period: Option<u64>,
    /// RK4 steps per wave period (a multiple of samples_per_period). Default 512.
    pub steps_per_period: Option<u64>,
}
