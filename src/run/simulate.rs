//! One time integration of a run config: the recorded window as samples, the stroboscopic
//! (Poincaré) points, and the work counters.
//!
//! The model and method are matched once here; the integration itself is generic
//! (`run_generic`), so the inner loop is monomorphized for each (model, method) pair.

pub use crate::abkowitz::sea::ShipSample;
use crate::analysis::spectrum::{SpectrumError, SpectrumOptions, power_spectrum_uniform};
use crate::config::raw::Equation;
use crate::config::{ModelSpec, RunSpec, SeaRun};
use crate::integrate::Method;
use crate::integrate::{
    Dop853, Dopri5, DriveOptions, IntegrationError, OdeSystem, Rk4, Sampler, State, Stats, Stepper,
    integrate,
};
use crate::lyapunov::{Exponents, Linearised, LyapunovError, Spectrum, spectrum};
use crate::models::{Duffing, Forced, IrregularDuffing, IrregularReducedYaw, NomotoPd, ReducedYaw};
pub use crate::waves::response::{SeaDescription, SeaResponse, SeaSpectra, VariableStats};
use crate::waves::{StatsError, WaveError, WaveForcing, response_stats};
use std::f64::consts::TAU;

/// What a simulation produced, in the coordinates of Eq 17 (`t` nondimensional, `y`, `y'`).
#[derive(Debug, Clone, PartialEq)]
pub struct Simulation {
    /// Forcing frequency Ω (nondimensional).
    pub omega: f64,
    /// Forcing period T = 2π/Ω.
    pub period: f64,
    /// Start of the recorded window (`transient_periods · T`).
    pub t_record: f64,
    /// Uniform samples over the recorded window: `(t, [y, y'])`.
    pub samples: Vec<(f64, [f64; 2])>,
    /// Stroboscopic points at `t_n = 2πn/Ω` over the recorded window: `(t_n, [y, y'])`.
    pub poincare: Vec<(f64, [f64; 2])>,
    /// Work counters.
    pub stats: Stats,
    /// The method's name.
    pub method: &'static str,
    /// The equation integrated.
    pub equation: Equation,
    /// The Lyapunov exponents (`[lyapunov]`, on by default), from the same initial state,
    /// transient and recorded window, with the same method.
    pub lyapunov: Option<SimulatedExponents>,
}

/// The Lyapunov spectrum of a simulation, in the integrated model's time and in Eq 17's.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedExponents {
    /// The spectrum in the model's own time (prime-system time for Eq 15 and Eq 10).
    pub model: Spectrum<2>,
    /// Model time per unit of Eq 17's time (`1/ω` for Eq 15 and Eq 10, 1 for Eq 17).
    pub time_scale: f64,
    /// `Σλ − tr J` in the model's time (the divergence of all three models is constant).
    sum_error: f64,
}

impl SimulatedExponents {
    /// The exponents per unit of Eq 17's time, with their standard errors and `λ1 + λ2 + γ`.
    pub fn eq17(&self) -> Exponents {
        let k = self.time_scale;
        Exponents {
            lambda: self.model.exponents.map(|l| l * k),
            stderr: self.model.stderr.map(|l| l * k),
            sum_error: self.sum_error * k,
        }
    }

    /// The running estimates `(t, [λ1, λ2])` in Eq 17's time and per unit of it.
    pub fn running_eq17(&self) -> Vec<(f64, [f64; 2])> {
        let k = self.time_scale;
        self.model
            .running
            .iter()
            .map(|(t, l)| (t / k, l.map(|l| l * k)))
            .collect()
    }
}

/// Why a simulation failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SimulateError {
    /// A dimensional equation (eq15, eq10) of a model given by Eq 17's parameters.
    #[error("{0} is a dimensional ship model: it needs a ship-derived config ([ship])")]
    NotShipDerived(&'static str),
    /// The Lyapunov exponents could not be computed.
    #[error("Lyapunov exponents: {source} [equation {equation}, method {method}, Omega = {omega}]")]
    Lyapunov {
        /// The cause.
        source: LyapunovError,
        /// Equation name.
        equation: &'static str,
        /// Method name.
        method: &'static str,
        /// Ω.
        omega: f64,
    },
    /// The integrator stopped (divergence, step-size underflow, step limit).
    #[error("integration failed: {source} [equation {equation}, method {method}, Omega = {omega}]")]
    Integration {
        /// The cause, with t and h.
        source: IntegrationError,
        /// Equation name.
        equation: &'static str,
        /// Method name.
        method: &'static str,
        /// Ω.
        omega: f64,
    },
    /// The sea's forcing could not be built (validation makes this unreachable from a config).
    #[error("the wave forcing: {0}")]
    Wave(#[from] WaveError),
    /// The statistics of the response could not be computed.
    #[error("response statistics: {0}")]
    Stats(#[from] StatsError),
    /// The spectra of the response could not be computed.
    #[error("response spectrum: {0}")]
    Spectrum(#[from] SpectrumError),
    /// An equation that does not run under `[wave] spectrum` (eq10).
    #[error("{0} does not run under an irregular sea ([wave] spectrum); use eq17 or eq15")]
    NotUnderSea(&'static str),
    /// `equation = "abkowitz"` given to [`run`], which integrates the one-degree-of-freedom
    /// models: the ship runs through [`run_ship`].
    #[error("the Abkowitz ship (equation = \"abkowitz\") runs through run_ship, not run")]
    ThreeDof,
    /// The Abkowitz plant could not be built (validation makes this unreachable from a config).
    #[error("the Abkowitz ship: {0}")]
    Plant(#[from] crate::abkowitz::AbkowitzError),
    /// The Nomoto constants for the linear prediction could not be computed.
    #[error("the Nomoto constants: {0}")]
    Chain(#[from] crate::ship::ChainError),
}

/// How to map between Eq 17's coordinates and the integrated model's.
#[derive(Debug, Clone, Copy)]
struct Coordinates {
    /// Model time per unit of Eq 17's time (1/ω for Eq 15/10, 1 for Eq 17).
    time_scale: f64,
    /// y = (r + shift) · gain.
    shift: f64,
    gain: f64,
}

impl Coordinates {
    const IDENTITY: Coordinates = Coordinates {
        time_scale: 1.0,
        shift: 0.0,
        gain: 1.0,
    };

    fn to_model(self, x: [f64; 2]) -> State<2> {
        // r = y/gain − shift; dr/dt_model = (dy/dt) / gain / time_scale.
        State::<2>::new(
            x[0] / self.gain - self.shift,
            x[1] / (self.gain * self.time_scale),
        )
    }

    fn to_eq17(self, x: &State<2>) -> [f64; 2] {
        [
            (x[0] + self.shift) * self.gain,
            x[1] * self.gain * self.time_scale,
        ]
    }
}

/// Runs `yawdyn simulate`'s integration of the run config `spec` at forcing frequency `omega`.
///
/// With `[wave] spectrum` ([`RunSpec::sea`]) the forcing is the realised sea's
/// ([`IrregularDuffing`], [`IrregularReducedYaw`]) and `omega` only the reference frequency
/// of the time span.
pub fn run(spec: &RunSpec, omega: f64) -> Result<Simulation, SimulateError> {
    if spec.equation == Equation::Abkowitz {
        return Err(SimulateError::ThreeDof);
    }
    if let Some(sea) = &spec.sea {
        return run_sea(spec, sea, omega);
    }
    let p = spec.model.duffing();
    match spec.equation {
        Equation::Eq17 => {
            let m = Duffing::new(p, omega);
            dispatch(spec, &m, m.forcing_period(), omega, Coordinates::IDENTITY)
        }
        Equation::Eq15 | Equation::Eq10 => {
            // Validation guarantees a ship for eq15 / eq10.
            let ModelSpec::Ship(s) = &spec.model else {
                return Err(SimulateError::NotShipDerived(equation_name(spec.equation)));
            };
            let r = &s.chain.reduced;
            let w = s.chain.duffing.omega;
            let coords = ship_coordinates(s);
            if spec.equation == Equation::Eq15 {
                let m = ReducedYaw::new(r, s.f, omega * w);
                dispatch(spec, &m, m.forcing_period(), omega, coords)
            } else {
                // Eq 10: the linear limit of Eq 15 about r = 0 (H(r) = r/K).
                let n = &s.chain.nomoto;
                let (sp, _) = s.autopilot.law.signs();
                let m = NomotoPd {
                    a11: r.a11,
                    a12: r.a12,
                    a13: n.K / (n.T1 * n.T2) * (1.0 / n.K - sp * s.autopilot.kp),
                    f: s.f,
                    omega_bar: omega * w,
                };
                // The linear model is centred at r = 0: no shift of the origin.
                let lin = Coordinates {
                    shift: 0.0,
                    ..coords
                };
                dispatch(spec, &m, m.forcing_period(), omega, lin)
            }
        }
        Equation::Abkowitz => Err(SimulateError::ThreeDof),
    }
}

/// Eq 15's coordinates against Eq 17's: `t' = t/ω`, `y = (r + a14/(3 a15)) b13/f`.
fn ship_coordinates(s: &crate::config::ShipModel) -> Coordinates {
    let r = &s.chain.reduced;
    Coordinates {
        time_scale: 1.0 / s.chain.duffing.omega,
        shift: r.a14 / (3.0 * r.a15),
        gain: r.b13_per_f,
    }
}

/// [`run`] under the sea `sea`: Eq 17 or Eq 15 with the realised forcing.
fn run_sea(spec: &RunSpec, sea: &SeaRun, omega: f64) -> Result<Simulation, SimulateError> {
    let period = TAU / omega;
    match (spec.equation, &spec.model) {
        (Equation::Eq17, _) => {
            let m = IrregularDuffing::new(spec.model.duffing(), sea.eq17_forcing()?);
            dispatch(spec, &m, period, omega, Coordinates::IDENTITY)
        }
        (Equation::Eq15, ModelSpec::Ship(s)) => {
            let w = s.chain.duffing.omega;
            let wave = match sea.eq15_forcing() {
                Some(f) => f?,
                None => return Err(SimulateError::NotShipDerived("eq15")),
            };
            let m =
                IrregularReducedYaw::new(&ReducedYaw::new(&s.chain.reduced, s.f, omega * w), wave);
            // The period in prime time as `ReducedYaw::forcing_period` computes it.
            dispatch(spec, &m, TAU / (omega * w), omega, ship_coordinates(s))
        }
        (Equation::Eq15, ModelSpec::Duffing(_)) => Err(SimulateError::NotShipDerived("eq15")),
        (Equation::Eq10, _) => Err(SimulateError::NotUnderSea("eq10")),
        (Equation::Abkowitz, _) => Err(SimulateError::ThreeDof),
    }
}

fn dispatch<M: Linearised<2>>(
    spec: &RunSpec,
    model: &M,
    period_model: f64,
    omega: f64,
    coords: Coordinates,
) -> Result<Simulation, SimulateError> {
    let ig = &spec.integrator;
    let fail = |e: IntegrationError, method: &'static str| SimulateError::Integration {
        source: e,
        equation: equation_name(spec.equation),
        method,
        omega,
    };
    let drive = ig.drive;
    let h = period_model / ig.steps_per_period as f64;
    let tol = ig.adaptive_for_period(period_model);
    let mut sim = match ig.method {
        Method::Rk4 => {
            let mut st = Rk4::new(h).map_err(|e| fail(e, "rk4"))?;
            run_generic(spec, model, &mut st, period_model, omega, coords, &drive)
                .map_err(|e| fail(e, "rk4"))
        }
        Method::Dopri5 => {
            let mut st = Dopri5::new(tol).map_err(|e| fail(e, "dopri5"))?;
            run_generic(spec, model, &mut st, period_model, omega, coords, &drive)
                .map_err(|e| fail(e, "dopri5"))
        }
        Method::Dop853 => {
            let mut st = Dop853::new(tol).map_err(|e| fail(e, "dop853"))?;
            run_generic(spec, model, &mut st, period_model, omega, coords, &drive)
                .map_err(|e| fail(e, "dop853"))
        }
    }?;
    if spec.lyapunov.is_some() {
        let lyap = |e: LyapunovError| SimulateError::Lyapunov {
            source: e,
            equation: equation_name(spec.equation),
            method: sim.method,
            omega,
        };
        let ex = match ig.method {
            Method::Rk4 => exponents(
                spec,
                model,
                period_model,
                &mut Rk4::<6>::new(h).map_err(|e| lyap(e.into()))?,
                coords,
            ),
            Method::Dopri5 => exponents(
                spec,
                model,
                period_model,
                &mut Dopri5::<6>::new(tol)
                    .map_err(|e| lyap(e.into()))?
                    .controlling(2),
                coords,
            ),
            Method::Dop853 => exponents(
                spec,
                model,
                period_model,
                &mut Dop853::<6>::new(tol)
                    .map_err(|e| lyap(e.into()))?
                    .controlling(2),
                coords,
            ),
        };
        sim.lyapunov = Some(ex.map_err(lyap)?);
    }
    Ok(sim)
}

/// The Lyapunov spectrum of the simulation's run (same start, span and method).
fn exponents<M: Linearised<2>, St: Stepper<6>>(
    spec: &RunSpec,
    model: &M,
    period_model: f64,
    stepper: &mut St,
    coords: Coordinates,
) -> Result<SimulatedExponents, LyapunovError> {
    let Some(opts) = spec.lyapunov else {
        return Err(LyapunovError::InvalidOption(
            "[lyapunov] is disabled".into(),
        ));
    };
    let t = &spec.time;
    let s = spectrum(
        model,
        stepper,
        &coords.to_model(spec.initial),
        period_model,
        t.transient_periods,
        t.record_periods,
        &opts,
        &spec.integrator.drive,
    )?;
    let div = model.constant_divergence();
    Ok(SimulatedExponents {
        sum_error: div.map_or(f64::NAN, |d| s.sum() - d),
        model: s,
        time_scale: coords.time_scale,
    })
}

/// The generic integration: transient, then the recorded window with uniform samples and
/// stroboscopic points (exact times).
fn run_generic<M, St>(
    spec: &RunSpec,
    model: &M,
    stepper: &mut St,
    tm: f64,
    omega: f64,
    coords: Coordinates,
    drive: &DriveOptions,
) -> Result<Simulation, IntegrationError>
where
    M: OdeSystem<2>,
    St: Stepper<2>,
{
    let t = &spec.time;
    let period = TAU / omega;
    let t_rec = t.transient_periods as f64 * tm;
    let t_end = (t.transient_periods + t.record_periods) as f64 * tm;
    let n_samples = (t.record_periods * t.samples_per_period + 1) as usize;
    let samples = Sampler::interpolating(t_rec, tm / t.samples_per_period as f64, n_samples);
    let strobe = Sampler::new(t_rec, tm, (t.record_periods + 1) as usize);
    let mut obs = (samples, strobe);
    let x0 = coords.to_model(spec.initial);
    let (_, stats) = integrate(model, stepper, 0.0, &x0, t_end, &mut obs, drive)?;
    let to17 = |(tt, x): &(f64, State<2>)| (tt / coords.time_scale, coords.to_eq17(x));
    Ok(Simulation {
        omega,
        period,
        t_record: t_rec / coords.time_scale,
        samples: obs.0.samples.iter().map(to17).collect(),
        poincare: obs.1.samples.iter().map(to17).collect(),
        stats,
        method: stepper.name(),
        equation: spec.equation,
        lyapunov: None,
    })
}

/// The config name of an equation.
pub fn equation_name(e: Equation) -> &'static str {
    match e {
        Equation::Eq17 => "eq17",
        Equation::Eq15 => "eq15",
        Equation::Eq10 => "eq10",
        Equation::Abkowitz => "abkowitz",
    }
}

/// `|H(ω)|²` of Eq 17 linearised about `y = 0`: `1 / ((α1 − ω²)² + (γ ω)²)`.
pub fn linear_gain_squared(gamma: f64, alpha1: f64, omega: f64) -> f64 {
    let re = alpha1 - omega * omega;
    let im = gamma * omega;
    1.0 / (re * re + im * im)
}

/// The elevation, moment, statistics and spectra of `sim`, a run of `spec` under its sea.
/// `None` without `[wave] spectrum`.
pub fn sea_response(
    spec: &RunSpec,
    sim: &Simulation,
) -> Result<Option<SeaResponse>, SimulateError> {
    let Some(sea) = &spec.sea else {
        return Ok(None);
    };
    let forcing = sea.eq17_forcing()?;
    let eta_m: Vec<f64> = sim.samples.iter().map(|s| sea.elevation(s.0)).collect();
    let moment: Vec<f64> = sim.samples.iter().map(|s| forcing.value(s.0)).collect();
    let n = sim.samples.len().saturating_sub(1);
    let dt = sim.period / spec.time.samples_per_period as f64;
    let dt_s = dt * sea.seconds_per_t;
    let y: Vec<f64> = sim.samples[..n].iter().map(|s| s.1[0]).collect();
    let mut stats = vec![VariableStats {
        variable: "y",
        stats: response_stats(&y, dt_s, sea.threshold_y)?,
    }];
    if let Some(s) = spec.model.ship() {
        let unit = s.ship.time_unit_s();
        let r: Vec<f64> = y
            .iter()
            .map(|&v| (s.chain.reduced.r_from_y(v) / unit).to_degrees())
            .collect();
        stats.push(VariableStats {
            variable: "r_deg_s",
            stats: response_stats(&r, dt_s, sea.threshold_deg_s)?,
        });
    }
    stats.push(VariableStats {
        variable: "eta_m",
        stats: response_stats(&eta_m[..n], dt_s, None)?,
    });
    stats.push(VariableStats {
        variable: "wave_moment_F",
        stats: response_stats(&moment[..n], dt_s, None)?,
    });

    let opts = SpectrumOptions::default();
    let sy = power_spectrum_uniform(&y, dt, sim.omega, &opts)?;
    let sf = power_spectrum_uniform(&moment[..n], dt, sim.omega, &opts)?;
    let bins = block_bins(sea, sy.d_omega);
    let density = |p: &[f64]| block_mean(p, bins, 1.0 / sy.d_omega);
    let target = sea.forcing_density().map(|d| {
        let t: Vec<f64> = sy.omega.iter().map(|&w| d(w)).collect();
        t
    });
    let p = spec.model.duffing();
    let linear: Vec<f64> = sy
        .omega
        .iter()
        .zip(&sf.power)
        .map(|(&w, s)| linear_gain_squared(p.gamma, p.alpha1, w) * s)
        .collect();
    let linear = block_mean(&linear, bins, 1.0 / sy.d_omega);
    let omega = block_mean(&sy.omega, bins, 1.0);
    let spectra = SeaSpectra {
        block_bins: bins,
        omega_rad_s: omega.iter().map(|w| w / sea.seconds_per_t).collect(),
        forcing_target: target.map(|t| block_mean(&t, bins, 1.0)),
        forcing: density(&sf.power),
        response: density(&sy.power),
        response_linear: linear,
        omega,
    };
    Ok(Some(SeaResponse {
        eta_m,
        moment,
        stats,
        spectra,
        description: describe(sea),
    }))
}

/// The sea of a run as realised.
fn describe(sea: &SeaRun) -> SeaDescription {
    let given = sea.sea.as_ref();
    SeaDescription {
        spectrum: sea.kind.name(),
        hs_m: given.map(|s| s.hs_m),
        tp_s: sea.spectrum.map(|s| s.peak_period()),
        gamma: sea
            .spectrum
            .filter(|s| s.kind() == crate::waves::SpectrumKind::Jonswap)
            .map(|s| s.gamma()),
        heading_deg: given.map(|s| s.heading_deg),
        speed_mps: sea.speed_mps,
        components: sea.realisation.len(),
        seed: given.map(|s| s.realisation.seed),
        omega_range_rad_s: sea.wave_range().map(|(a, b)| [a, b]),
        realised_hs_m: sea.realisation.significant_height(),
        force_per_m: sea.force_per_m,
        seconds_per_t: sea.seconds_per_t,
        reference_omega: sea.reference_omega,
    }
}

/// Bins per block of [`SeaSpectra`]: blocks about two realisation bands wide (the bands'
/// mean width in Eq 17 frequency, `(ω_e,max − ω_e,min) T / N`), at least one bin; one bin
/// for `regular`.
fn block_bins(sea: &SeaRun, d_omega: f64) -> usize {
    block_bins_at(sea, d_omega, sea.eq17_scale)
}

/// [`block_bins`] for spectra in the model time whose frequency is `scale` times the
/// realisation's (`eq17_scale` for Eq 17, `eq15_scale` for the prime system).
fn block_bins_at(sea: &SeaRun, d_omega: f64, scale: f64) -> usize {
    if !sea.is_irregular() {
        return 1;
    }
    let r = &sea.realisation;
    let (lo, hi) = r.omega_range;
    let band = (hi - lo) * scale / r.len() as f64;
    ((2.0 * band / d_omega).round() as usize).max(1)
}

/// The means of consecutive blocks of `bins` values (the last block may be shorter), times
/// `scale`.
fn block_mean(v: &[f64], bins: usize, scale: f64) -> Vec<f64> {
    v.chunks(bins.max(1))
        .map(|c| scale * c.iter().sum::<f64>() / c.len() as f64)
        .collect()
}

/// A run of the Abkowitz ship closed by the PD autopilot (`equation = "abkowitz"`) under the
/// regular wave or the config's sea ([`crate::abkowitz::sea`]), in prime-system units.
#[derive(Debug, Clone, PartialEq)]
pub struct ShipSimulation {
    /// The reference frequency Ω (Eq 17 units): `[forcing] omega`, or the sea's peak
    /// encounter frequency.
    pub omega: f64,
    /// The same in prime time, `Ω̄ = Ω ω`.
    pub omega_bar: f64,
    /// The reference period `2π/Ω̄` (prime time).
    pub period: f64,
    /// Start of the recorded window (prime time).
    pub t_record: f64,
    /// Seconds per prime time unit `L/U`.
    pub time_unit_s: f64,
    /// Uniform samples over the recorded window.
    pub samples: Vec<ShipSample>,
    /// Eq 15's forcing `f(t)` (prime time) the moment was made from.
    pub eq15_forcing: WaveForcing,
    /// The ship's yaw moment `N_w(t)`.
    pub moment: WaveForcing,
    /// Work counters.
    pub stats: Stats,
    /// The method's name.
    pub method: &'static str,
}

/// Runs `yawdyn simulate` with `equation = "abkowitz"`: the Abkowitz ship (surge frozen, as
/// in `compare`) from a straight course at `u0` under the PD law on the yaw rate and the yaw
/// moment equivalent to Eq 15's forcing ([`crate::abkowitz::sea::moment_from_eq15`]): the
/// regular `f cos(Ω̄ t)` without `[wave] spectrum`, the sea's elevation `η(t)` with it. The
/// time span counts periods of `2π/Ω̄` as for Eq 15.
pub fn run_ship(spec: &RunSpec, omega: f64) -> Result<ShipSimulation, SimulateError> {
    use crate::abkowitz::sea::{SeaLoop, moment_from_eq15};
    use crate::abkowitz::{Abkowitz, SurgeMode};
    let ModelSpec::Ship(s) = &spec.model else {
        return Err(SimulateError::NotShipDerived("abkowitz"));
    };
    let w = s.chain.duffing.omega;
    let omega_bar = omega * w;
    let eq15_forcing = match &spec.sea {
        Some(sea) => match sea.eq15_forcing() {
            Some(f) => f?,
            None => return Err(SimulateError::NotShipDerived("abkowitz")),
        },
        None => WaveForcing::new(vec![s.f], vec![omega_bar], vec![0.0])?,
    };
    let n = &s.chain.nomoto;
    let moment = moment_from_eq15(&eq15_forcing, &n.M, &n.N)?;
    let sys = SeaLoop {
        plant: Abkowitz::new(&s.ship, SurgeMode::Frozen)?,
        autopilot: s.autopilot,
        moment,
    };
    let period = TAU / omega_bar;
    let ig = &spec.integrator;
    let fail = |e: IntegrationError, method: &'static str| SimulateError::Integration {
        source: e,
        equation: "abkowitz",
        method,
        omega,
    };
    let h = period / ig.steps_per_period as f64;
    let tol = ig.adaptive_for_period(period);
    let (samples, stats, method) = match ig.method {
        Method::Rk4 => {
            let mut st = Rk4::new(h).map_err(|e| fail(e, "rk4"))?;
            ship_generic(spec, &sys, &mut st, period).map_err(|e| fail(e, "rk4"))?
        }
        Method::Dopri5 => {
            let mut st = Dopri5::new(tol).map_err(|e| fail(e, "dopri5"))?;
            ship_generic(spec, &sys, &mut st, period).map_err(|e| fail(e, "dopri5"))?
        }
        Method::Dop853 => {
            let mut st = Dop853::new(tol).map_err(|e| fail(e, "dop853"))?;
            ship_generic(spec, &sys, &mut st, period).map_err(|e| fail(e, "dop853"))?
        }
    };
    Ok(ShipSimulation {
        omega,
        omega_bar,
        period,
        t_record: spec.time.transient_periods as f64 * period,
        time_unit_s: s.ship.time_unit_s(),
        samples,
        eq15_forcing,
        moment: sys.moment,
        stats,
        method,
    })
}

/// The ship's integration: transient, then uniform samples over the recorded window with the
/// rudder angle and the moment at each.
fn ship_generic<St: Stepper<4>>(
    spec: &RunSpec,
    sys: &crate::abkowitz::sea::SeaLoop,
    stepper: &mut St,
    period: f64,
) -> Result<(Vec<ShipSample>, Stats, &'static str), IntegrationError> {
    let t = &spec.time;
    let t_rec = t.transient_periods as f64 * period;
    let t_end = (t.transient_periods + t.record_periods) as f64 * period;
    let n_samples = (t.record_periods * t.samples_per_period + 1) as usize;
    let mut obs =
        Sampler::<4>::interpolating(t_rec, period / t.samples_per_period as f64, n_samples);
    let x0 = State::<4>::new(sys.plant.u0(), 0.0, 0.0, 0.0);
    let drive = spec.integrator.drive;
    let (_, stats) = integrate(sys, stepper, 0.0, &x0, t_end, &mut obs, &drive)?;
    let samples = obs
        .samples
        .iter()
        .map(|(tt, x)| ShipSample {
            t: *tt,
            x: [x[0], x[1], x[2], x[3]],
            delta: sys.rudder(*tt, x),
            moment: sys.moment.value(*tt),
        })
        .collect();
    Ok((samples, stats, stepper.name()))
}

/// `|H(ω)|²` of the Abkowitz ship's linear limit from Eq 15's forcing to the yaw rate (prime
/// units): Nomoto's second-order model with the corrected T3 (the ship's physical zero;
/// ERRATA 5) closed by the PD law `δ = σp kp r + σd kd ṙ`,
/// `H = 1/(b13 − b11 ω² + i b12 ω)` with `b11 = 1 − κ σd kd T3`,
/// `b12 = 1/T1 + 1/T2 − κ (σd kd + σp kp T3)`, `b13 = κ (1/K − σp kp)`, `κ = K/(T1 T2)`
/// (Eq 15's a11, a12, a13 with `H(r) = r/K`).
pub fn nomoto_gain_squared(n: &crate::ship::Nomoto, a: &crate::ship::Autopilot, w: f64) -> f64 {
    let (sp, sd) = a.law.signs();
    let (kp, kd) = (sp * a.kp, sd * a.kd);
    let kappa = n.K / (n.T1 * n.T2);
    let b11 = 1.0 - kappa * kd * n.T3;
    let b12 = 1.0 / n.T1 + 1.0 / n.T2 - kappa * (kd + kp * n.T3);
    let b13 = kappa * (1.0 / n.K - kp);
    let re = b13 - b11 * w * w;
    let im = b12 * w;
    1.0 / (re * re + im * im)
}

/// The elevation, statistics and spectra of the ship's run `sim` under the config's sea
/// (`None` without `[wave] spectrum`): statistics of `r_deg_s`, `psi_deg`, `delta_deg`,
/// `eta_m` and `wave_moment`; the spectra in prime-time frequency, the forcing being Eq 15's
/// `f(t) = η(t)` and the response the yaw rate r (rad per `L/U`), its linear prediction
/// [`nomoto_gain_squared`] times the sampled forcing.
pub fn ship_sea_response(
    spec: &RunSpec,
    sim: &ShipSimulation,
) -> Result<Option<SeaResponse>, SimulateError> {
    let (Some(sea), ModelSpec::Ship(s)) = (&spec.sea, &spec.model) else {
        return Ok(None);
    };
    let Some(scale) = sea.eq15_scale else {
        return Err(SimulateError::NotShipDerived("abkowitz"));
    };
    let unit = sim.time_unit_s;
    let eta_m: Vec<f64> = sim
        .samples
        .iter()
        .map(|p| sea.realisation.elevation(p.t * scale))
        .collect();
    let moment: Vec<f64> = sim.samples.iter().map(|p| p.moment).collect();
    let n = sim.samples.len().saturating_sub(1);
    let dt = sim.period / spec.time.samples_per_period as f64;
    let dt_s = dt * unit;
    let rec = &sim.samples[..n];
    let col = |f: &dyn Fn(&ShipSample) -> f64| rec.iter().map(f).collect::<Vec<f64>>();
    let r = col(&|p| p.x[2]);
    let stats = vec![
        VariableStats {
            variable: "r_deg_s",
            stats: response_stats(
                &col(&|p| (p.x[2] / unit).to_degrees()),
                dt_s,
                sea.threshold_deg_s,
            )?,
        },
        VariableStats {
            variable: "psi_deg",
            stats: response_stats(&col(&|p| p.x[3].to_degrees()), dt_s, None)?,
        },
        VariableStats {
            variable: "delta_deg",
            stats: response_stats(&col(&|p| p.delta.to_degrees()), dt_s, None)?,
        },
        VariableStats {
            variable: "eta_m",
            stats: response_stats(&eta_m[..n], dt_s, None)?,
        },
        VariableStats {
            variable: "wave_moment",
            stats: response_stats(&moment[..n], dt_s, None)?,
        },
    ];
    let opts = SpectrumOptions::default();
    let sr = power_spectrum_uniform(&r, dt, sim.omega_bar, &opts)?;
    let sf = power_spectrum_uniform(&eta_m[..n], dt, sim.omega_bar, &opts)?;
    let bins = block_bins_at(sea, sr.d_omega, scale);
    let density = |p: &[f64]| block_mean(p, bins, 1.0 / sr.d_omega);
    let nomoto = crate::ship::Nomoto::from_ship(&s.ship, crate::ship::T3Convention::Corrected)?;
    let linear: Vec<f64> = sr
        .omega
        .iter()
        .zip(&sf.power)
        .map(|(&w, p)| nomoto_gain_squared(&nomoto, &s.autopilot, w) * p)
        .collect();
    let target = sea.density_in(1.0, scale).map(|d| {
        let t: Vec<f64> = sr.omega.iter().map(|&w| d(w)).collect();
        block_mean(&t, bins, 1.0)
    });
    let omega = block_mean(&sr.omega, bins, 1.0);
    let spectra = SeaSpectra {
        block_bins: bins,
        omega_rad_s: omega.iter().map(|w| w / unit).collect(),
        forcing_target: target,
        forcing: density(&sf.power),
        response: density(&sr.power),
        response_linear: block_mean(&linear, bins, 1.0 / sr.d_omega),
        omega,
    };
    Ok(Some(SeaResponse {
        eta_m,
        moment,
        stats,
        spectra,
        description: describe(sea),
    }))
}
