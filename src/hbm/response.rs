//! The frequency response `a(Ω)` of Eq 17 by one of three methods, traced by the
//! [`crate::continuation`] engine over `[omega_min, omega_max]`.

use super::HbmError;
use super::fourier::Harmonics;
use super::multi::MultiHarmonic;
use super::shooting::Shooting;
use super::single::SingleHarmonic;
use crate::continuation::{
    Branch, ContinuationOptions, ContinuationStats, EndReason, Problem, SpecialKind, Stability,
    StabilityKind, continuation, point_along,
};
use crate::integrate::{AdaptiveOptions, Dop853, Dopri5, Rk4, Stepper};
use crate::models::DuffingParams;
use nalgebra::DVector;
use std::f64::consts::TAU;

/// How the periodic response is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The paper's one-harmonic balance (Eqs 18-25, no Δ), slow-flow eigenvalues.
    Single,
    /// Multi-harmonic balance with a 0th harmonic (includes Δ), Floquet multipliers.
    Multi,
    /// Shooting on `x(T) − x(0)`, Floquet multipliers: the exact periodic orbits.
    Shooting,
}

impl Method {
    /// `single`, `multi` or `shooting`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Single => "single",
            Method::Multi => "multi",
            Method::Shooting => "shooting",
        }
    }
}

/// The integrator of the variational equations (Floquet multipliers, shooting), run over one
/// period in the phase θ ∈ [0, 2π].
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PeriodIntegrator {
    /// Classic RK4 with `steps_per_period` steps (smooth in the unknowns: best for Newton).
    #[default]
    Rk4,
    /// Dormand–Prince 5(4) with `adaptive` tolerances.
    Dopri5,
    /// DOP853 with `adaptive` tolerances.
    Dop853,
}

/// Options of [`frequency_response`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HbmOptions {
    /// The method. Default [`Method::Single`].
    pub method: Method,
    /// Harmonics H of the multi-harmonic balance (and the number of orbit harmonics reported by
    /// shooting). Default 7.
    pub harmonics: usize,
    /// Lower end of the Ω range, where the branch starts (nondimensional). Default 0.2.
    pub omega_min: f64,
    /// Upper end of the Ω range. Default 2.0.
    pub omega_max: f64,
    /// Integrator for Floquet multipliers and shooting. Default [`PeriodIntegrator::Rk4`].
    pub integrator: PeriodIntegrator,
    /// RK4 steps per forcing period (a multiple of `orbit_samples` keeps the steps uniform).
    /// Default 1024.
    pub steps_per_period: usize,
    /// Tolerances of the adaptive integrators (θ units: the period is 2π). Default rtol = atol =
    /// 1e-12. A shooting residual is only as smooth as the integration: keep `newton_tol`
    /// above about 100 rtol.
    pub adaptive: AdaptiveOptions,
    /// Samples per period of a shooting orbit (for its amplitude and harmonics). Default 256.
    pub orbit_samples: usize,
    /// Whether to compute stability (eigenvalues or multipliers). Default true.
    pub stability: bool,
    /// Continuation options; `lambda_min`, `lambda_max` and `direction` are set from the Ω
    /// range (the branch is traced from `omega_min` upwards). Default: the engine's defaults
    /// with `ds_max = 0.02` (smooth curves).
    pub continuation: ContinuationOptions,
}

impl Default for HbmOptions {
    fn default() -> Self {
        Self {
            method: Method::Single,
            harmonics: 7,
            omega_min: 0.2,
            omega_max: 2.0,
            integrator: PeriodIntegrator::Rk4,
            steps_per_period: 1024,
            adaptive: AdaptiveOptions {
                rtol: 1e-12,
                atol: 1e-12,
                ..AdaptiveOptions::default()
            },
            orbit_samples: 256,
            stability: true,
            continuation: ContinuationOptions {
                ds_max: 0.02,
                ..ContinuationOptions::default()
            },
        }
    }
}

/// One periodic solution on the branch.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponsePoint {
    /// Forcing frequency Ω.
    pub omega: f64,
    /// Amplitude `(max y − min y)/2` over a period (`a = sqrt(A_c² + A_s²)` for one harmonic).
    pub amplitude: f64,
    /// The Fourier series of `y` (H harmonics; a0 = the mean).
    pub series: Harmonics,
    /// Stability, when computed.
    pub stable: Option<bool>,
    /// Eigenvalues / multipliers on the unstable side.
    pub n_unstable: usize,
    /// Slow-flow eigenvalues (single) or Floquet multipliers (multi, shooting).
    pub stability: Option<Stability>,
    /// `sqrt(a_H² + b_H²)`: the size of the highest harmonic kept (balance convergence).
    pub highest_harmonic: f64,
    /// `max |r(θ)|` of Eq 17 on the series (NaN for shooting, whose orbit is integrated).
    pub time_residual: f64,
    /// Newton iterations of the corrector.
    pub newton_iters: usize,
}

/// A special point of the response.
#[derive(Debug, Clone, PartialEq)]
pub struct ResponseSpecial {
    /// Fold, period doubling, ...
    pub kind: SpecialKind,
    /// Ω at the point.
    pub omega: f64,
    /// Amplitude at the point.
    pub amplitude: f64,
    /// Mean of y at the point.
    pub mean: f64,
    /// Whether the locator converged.
    pub converged: bool,
    /// Stability at the point.
    pub stability: Option<Stability>,
}

/// The maximum amplitude on the branch.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Peak {
    /// Ω at the peak.
    pub omega: f64,
    /// The peak amplitude.
    pub amplitude: f64,
    /// Whether it was refined between branch points (false at an end of the range).
    pub refined: bool,
}

/// A traced frequency response: plain data for the CSV and PNG writers.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// The method used.
    pub method: Method,
    /// H (1 for the single-harmonic balance).
    pub harmonics: usize,
    /// The parameters of Eq 17 (for `single`, Δ is not used).
    pub params: DuffingParams,
    /// The branch in arclength order.
    pub points: Vec<ResponsePoint>,
    /// Its special points.
    pub special: Vec<ResponseSpecial>,
    /// The largest amplitude.
    pub peak: Option<Peak>,
    /// Why the branch ended ([`EndReason::is_complete`] tells a full curve from a stall).
    pub end: EndReason,
    /// Continuation work.
    pub stats: ContinuationStats,
}

impl Response {
    /// What the stability values are (eigenvalues for `single`, multipliers otherwise).
    pub fn stability_kind(&self) -> Option<StabilityKind> {
        self.points
            .iter()
            .find_map(|p| p.stability.as_ref().map(|s| s.kind))
    }

    /// The folds (turning points in Ω).
    pub fn folds(&self) -> impl Iterator<Item = &ResponseSpecial> {
        self.special.iter().filter(|s| s.kind == SpecialKind::Fold)
    }

    /// The largest highest-harmonic size over the branch, relative to the amplitude.
    pub fn max_relative_highest_harmonic(&self) -> f64 {
        self.points
            .iter()
            .map(|p| p.highest_harmonic / p.amplitude.max(1e-300))
            .fold(0.0, f64::max)
    }

    /// The largest time-domain residual over the branch (NaN for shooting).
    pub fn max_time_residual(&self) -> f64 {
        self.points
            .iter()
            .map(|p| p.time_residual)
            .fold(f64::NAN, f64::max)
    }
}

/// Checks the parameters and options; messages name the offending value.
pub fn validate(p: &DuffingParams, o: &HbmOptions) -> Result<(), HbmError> {
    let bad = |s: String| Err(HbmError::InvalidParameter(s));
    for (name, v) in [
        ("gamma", p.gamma),
        ("alpha1", p.alpha1),
        ("alpha2", p.alpha2),
        ("delta", p.delta),
        ("forcing", p.forcing),
    ] {
        if !v.is_finite() {
            return bad(format!("{name} = {v} must be finite"));
        }
    }
    if !(p.gamma > 0.0) {
        return bad(format!(
            "damping gamma = {} must be > 0: with negative damping no periodic response is \
             stable and the balance has no physical meaning, and with gamma = 0 the resonance \
             branch is unbounded",
            p.gamma
        ));
    }
    let opt = |s: String| Err(HbmError::InvalidOption(s));
    if !(o.omega_min > 0.0 && o.omega_min.is_finite()) {
        return opt(format!(
            "omega_min = {} must be finite and > 0",
            o.omega_min
        ));
    }
    if !(o.omega_max > o.omega_min && o.omega_max.is_finite()) {
        return opt(format!(
            "omega_max = {} must be finite and > omega_min = {}",
            o.omega_max, o.omega_min
        ));
    }
    if o.harmonics == 0 {
        return opt(
            "harmonics H = 0: the balance needs at least one harmonic (set harmonics >= 1)".into(),
        );
    }
    if o.steps_per_period < 8 {
        return opt(format!(
            "steps_per_period = {} must be >= 8",
            o.steps_per_period
        ));
    }
    if o.orbit_samples < 8 || o.orbit_samples > 1 << 16 {
        return opt(format!(
            "orbit_samples = {} must be in [8, 65536]",
            o.orbit_samples
        ));
    }
    Ok(())
}

/// What a solution looks like, per method.
struct Described {
    series: Harmonics,
    amplitude: f64,
    time_residual: f64,
}

/// `max |r(θ)|` of Eq 17 for a series, on `m` phases.
pub fn series_time_residual(p: &DuffingParams, s: &Harmonics, omega: f64, m: usize) -> f64 {
    (0..m)
        .map(|j| {
            let th = TAU * j as f64 / m as f64;
            let (y, d1, d2) = s.eval_derivs(th);
            (omega * omega * d2
                + p.gamma * omega * d1
                + y * (p.alpha1 + p.alpha2 * y * y)
                + p.delta
                - p.forcing * th.cos())
            .abs()
        })
        .fold(0.0, f64::max)
}

/// Traces the frequency response of Eq 17 with `p` by the method of `o`.
///
/// Errors are bad input (non-positive damping, H = 0, a bad range) or a failure to find the first
/// solution at `omega_min`. A branch that stalls is returned with
/// [`EndReason::StepTooSmall`] as its end.
pub fn frequency_response(p: &DuffingParams, o: &HbmOptions) -> Result<Response, HbmError> {
    validate(p, o)?;
    let bad =
        |e: crate::integrate::IntegrationError| HbmError::InvalidOption(format!("integrator: {e}"));
    match o.integrator {
        PeriodIntegrator::Rk4 => {
            let h = TAU / o.steps_per_period as f64;
            trace(
                p,
                o,
                Rk4::<6>::new(h).map_err(bad)?,
                Rk4::<8>::new(h).map_err(bad)?,
            )
        }
        PeriodIntegrator::Dopri5 => trace(
            p,
            o,
            Dopri5::<6>::new(o.adaptive).map_err(bad)?,
            Dopri5::<8>::new(o.adaptive).map_err(bad)?,
        ),
        PeriodIntegrator::Dop853 => trace(
            p,
            o,
            Dop853::<6>::new(o.adaptive).map_err(bad)?,
            Dop853::<8>::new(o.adaptive).map_err(bad)?,
        ),
    }
}

fn trace<S6, S8>(
    p: &DuffingParams,
    o: &HbmOptions,
    floquet: S6,
    shooting: S8,
) -> Result<Response, HbmError>
where
    S6: Stepper<6> + Clone,
    S8: Stepper<8> + Clone,
{
    let co = ContinuationOptions {
        lambda_min: o.omega_min,
        lambda_max: o.omega_max,
        direction: 1.0,
        ..o.continuation
    };
    let w0 = o.omega_min;
    match o.method {
        Method::Single => {
            let pr = SingleHarmonic::new(*p);
            let (ac, as_) = pr.solutions(w0).first().copied().unwrap_or((0.0, 0.0));
            let u0 = DVector::from_vec(vec![ac, as_]);
            run(Method::Single, 1, p, &pr, &u0, &co, o.stability, |u, w| {
                let series = Harmonics {
                    a0: 0.0,
                    cos: vec![u[0]],
                    sin: vec![u[1]],
                };
                Described {
                    amplitude: u[0].hypot(u[1]),
                    time_residual: series_time_residual(p, &series, w, 64),
                    series,
                }
            })
        }
        Method::Multi => {
            let pr = MultiHarmonic::build(*p, o.harmonics, o.stability.then_some(floquet))?;
            let u0 = pr.initial_guess(w0);
            run(
                Method::Multi,
                o.harmonics,
                p,
                &pr,
                &u0,
                &co,
                o.stability,
                |u, w| {
                    let series = pr.series(u);
                    Described {
                        amplitude: series.amplitude(),
                        time_residual: pr.time_residual(u, w),
                        series,
                    }
                },
            )
        }
        Method::Shooting => {
            let mut pr = Shooting::new(*p, shooting);
            pr.set_stability(o.stability);
            // Start from the one-harmonic balance with mean (a good guess far from resonance).
            let hb = MultiHarmonic::new(*p, 1)?;
            let ug = hb.initial_guess(w0);
            let guess = crate::continuation::newton(&hb, &ug, w0, 1e-12, 1e-12, 50)
                .map(|s| s.u)
                .unwrap_or(ug);
            let x0 = hb.initial_state(&guess, w0);
            let u0 = DVector::from_vec(vec![x0[0], x0[1]]);
            let h_out = o.harmonics;
            let samples = o.orbit_samples;
            run(
                Method::Shooting,
                h_out,
                p,
                &pr,
                &u0,
                &co,
                o.stability,
                |u, w| {
                    let full = pr.orbit(u, w, samples).unwrap_or(Harmonics {
                        a0: f64::NAN,
                        cos: vec![f64::NAN; h_out],
                        sin: vec![f64::NAN; h_out],
                    });
                    let amplitude = full.amplitude();
                    let mut series = full;
                    series.cos.resize(h_out, 0.0);
                    series.sin.resize(h_out, 0.0);
                    Described {
                        series,
                        amplitude,
                        time_residual: f64::NAN,
                    }
                },
            )
        }
    }
}

#[allow(clippy::too_many_arguments)]
fn run<P: Problem>(
    method: Method,
    harmonics: usize,
    p: &DuffingParams,
    pr: &P,
    u0: &DVector<f64>,
    co: &ContinuationOptions,
    stability: bool,
    describe: impl Fn(&DVector<f64>, f64) -> Described,
) -> Result<Response, HbmError> {
    let branch = continuation(pr, u0, co.lambda_min, co)?;
    let points = branch
        .points
        .iter()
        .map(|bp| {
            let d = describe(&bp.u, bp.lambda);
            let hh = d.series.magnitude(d.series.order());
            ResponsePoint {
                omega: bp.lambda,
                amplitude: d.amplitude,
                highest_harmonic: hh,
                time_residual: d.time_residual,
                series: d.series,
                stable: if stability { bp.stable } else { None },
                n_unstable: bp.n_unstable,
                stability: if stability {
                    bp.stability.clone()
                } else {
                    None
                },
                newton_iters: bp.newton_iters,
            }
        })
        .collect::<Vec<_>>();
    let special = branch
        .special
        .iter()
        .map(|sp| {
            let d = describe(&sp.u, sp.lambda);
            ResponseSpecial {
                kind: sp.kind,
                omega: sp.lambda,
                amplitude: d.amplitude,
                mean: d.series.a0,
                converged: sp.converged,
                stability: sp.stability.clone(),
            }
        })
        .collect();
    let peak = refine_peak(pr, &branch, &points, co, &describe);
    Ok(Response {
        method,
        harmonics,
        params: *p,
        points,
        special,
        peak,
        end: branch.end,
        stats: branch.stats,
    })
}

/// The largest amplitude, refined by golden-section search along the branch between the
/// neighbours of the largest branch point.
fn refine_peak<P: Problem>(
    pr: &P,
    branch: &Branch,
    points: &[ResponsePoint],
    co: &ContinuationOptions,
    describe: &impl Fn(&DVector<f64>, f64) -> Described,
) -> Option<Peak> {
    let (i, best) = points
        .iter()
        .enumerate()
        .filter(|(_, p)| p.amplitude.is_finite())
        .max_by(|a, b| a.1.amplitude.total_cmp(&b.1.amplitude))?;
    let unrefined = Some(Peak {
        omega: best.omega,
        amplitude: best.amplitude,
        refined: false,
    });
    if i == 0 || i + 1 >= points.len() {
        return unrefined;
    }
    let base = &branch.points[i - 1];
    let next = &branch.points[i + 1];
    let n = base.u.len();
    let mut dx = DVector::zeros(n + 1);
    dx.rows_mut(0, n).copy_from(&(&next.u - &base.u));
    dx[n] = next.lambda - base.lambda;
    let s_end = base.tangent.dot(&dx);
    if !(s_end > 0.0) {
        return unrefined;
    }
    let amp = |s: f64| -> Option<(f64, f64)> {
        let (u, w) = point_along(pr, base, s, co)?;
        Some((describe(&u, w).amplitude, w))
    };
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut a, mut b) = (0.0, s_end);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    let (mut fc, mut fd) = (amp(c)?, amp(d)?);
    let tol = 1e-9 * s_end.max(1e-3);
    while b - a > tol {
        if fc.0 > fd.0 {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = amp(c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = amp(d)?;
        }
    }
    let top = if fc.0 > fd.0 { fc } else { fd };
    if top.0 < best.amplitude {
        return unrefined;
    }
    Some(Peak {
        omega: top.1,
        amplitude: top.0,
        refined: true,
    })
}
