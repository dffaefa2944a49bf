//! One time integration of a run config: the recorded window as samples, the stroboscopic
//! (Poincaré) points, and the work counters.
//!
//! The model and method are matched once here; the integration itself is generic
//! (`run_generic`), so the inner loop is monomorphized for each (model, method) pair.

use crate::config::raw::Equation;
use crate::config::{ModelSpec, RunSpec};
use crate::integrate::Method;
use crate::integrate::{
    Dop853, Dopri5, DriveOptions, IntegrationError, OdeSystem, Rk4, Sampler, State, Stats, Stepper,
    integrate,
};
use crate::lyapunov::{Exponents, Linearised, LyapunovError, Spectrum, spectrum};
use crate::models::{Duffing, Forced, NomotoPd, ReducedYaw};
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
pub fn run(spec: &RunSpec, omega: f64) -> Result<Simulation, SimulateError> {
    let p = spec.model.duffing();
    match spec.equation {
        Equation::Eq17 => {
            let m = Duffing::new(p, omega);
            dispatch(spec, &m, omega, Coordinates::IDENTITY)
        }
        Equation::Eq15 | Equation::Eq10 => {
            // Validation guarantees a ship for eq15 / eq10.
            let ModelSpec::Ship(s) = &spec.model else {
                return Err(SimulateError::NotShipDerived(equation_name(spec.equation)));
            };
            let r = &s.chain.reduced;
            let w = s.chain.duffing.omega;
            let coords = Coordinates {
                time_scale: 1.0 / w,
                shift: r.a14 / (3.0 * r.a15),
                gain: r.b13_per_f,
            };
            if spec.equation == Equation::Eq15 {
                let m = ReducedYaw::new(r, s.f, omega * w);
                dispatch(spec, &m, omega, coords)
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
                dispatch(spec, &m, omega, lin)
            }
        }
    }
}

fn dispatch<M: Linearised<2> + Forced>(
    spec: &RunSpec,
    model: &M,
    omega: f64,
    coords: Coordinates,
) -> Result<Simulation, SimulateError> {
    let ig = &spec.integrator;
    let period_model = model.forcing_period();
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
            run_generic(spec, model, &mut st, omega, coords, &drive).map_err(|e| fail(e, "rk4"))
        }
        Method::Dopri5 => {
            let mut st = Dopri5::new(tol).map_err(|e| fail(e, "dopri5"))?;
            run_generic(spec, model, &mut st, omega, coords, &drive).map_err(|e| fail(e, "dopri5"))
        }
        Method::Dop853 => {
            let mut st = Dop853::new(tol).map_err(|e| fail(e, "dop853"))?;
            run_generic(spec, model, &mut st, omega, coords, &drive).map_err(|e| fail(e, "dop853"))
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
                &mut Rk4::<6>::new(h).map_err(|e| lyap(e.into()))?,
                coords,
            ),
            Method::Dopri5 => exponents(
                spec,
                model,
                &mut Dopri5::<6>::new(tol).map_err(|e| lyap(e.into()))?,
                coords,
            ),
            Method::Dop853 => exponents(
                spec,
                model,
                &mut Dop853::<6>::new(tol).map_err(|e| lyap(e.into()))?,
                coords,
            ),
        };
        sim.lyapunov = Some(ex.map_err(lyap)?);
    }
    Ok(sim)
}

/// The Lyapunov spectrum of the simulation's run (same start, span and method).
fn exponents<M: Linearised<2> + Forced, St: Stepper<6>>(
    spec: &RunSpec,
    model: &M,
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
        model.forcing_period(),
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
    omega: f64,
    coords: Coordinates,
    drive: &DriveOptions,
) -> Result<Simulation, IntegrationError>
where
    M: OdeSystem<2> + Forced,
    St: Stepper<2>,
{
    let t = &spec.time;
    let period = TAU / omega;
    let tm = model.forcing_period();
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
    }
}
