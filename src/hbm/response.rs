//! The frequency response `a(Ω)` of Eq 17 by one of three methods, traced by the
//! [`crate::continuation`] engine over `[omega_min, omega_max]`.

use super::HbmError;
use super::fourier::{Harmonics, interpolate};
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
    /// Harmonics H of the multi-harmonic balance (the first H tried when `harmonics_tol` is
    /// set), and the number of orbit harmonics reported by shooting. Default 7.
    pub harmonics: usize,
    /// `multi`: raise H per branch (7, 11, 15, 21, 29, 41, ... up to
    /// [`MAX_ADAPTIVE_HARMONICS`]) until the highest harmonic's share of the amplitude,
    /// `sqrt(a_H² + b_H²) / a`, is at most this on every point of the branch; `None` pins H to
    /// `harmonics`. Default `Some(1e-6)` (a config's explicit `harmonics = N` pins it).
    pub harmonics_tol: Option<f64>,
    /// A branch that leaves `[omega_min, omega_max]` is followed outside, within
    /// `[max(omega_min − e·w, omega_min/2), omega_max + e·w]` (w the range width, e this
    /// factor), until it returns (then traced on inside as a new branch, connected to this one)
    /// or ends. Default 0.5.
    pub extend: f64,
    /// Whether to start branches from stable period-1 orbits found by time integration (at
    /// `orbit_omegas` Ω values, from 3 initial states each). Default true.
    pub orbit_search: bool,
    /// The number of Ω values of the orbit search. Default 5.
    pub orbit_omegas: usize,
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
            harmonics_tol: Some(1e-6),
            extend: 0.5,
            orbit_search: true,
            orbit_omegas: 5,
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
    /// The branch it belongs to ([`Response::branches`]).
    pub branch: usize,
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
    /// Whether the locator converged (for period doublings and +1 crossings: `omega_error`
    /// at most 1e-8).
    pub converged: bool,
    /// Stability at the point.
    pub stability: Option<Stability>,
    /// The achieved accuracy in Ω: the half-width bound of the locator's final bracket
    /// (NaN when the point was never bracketed).
    pub omega_error: f64,
    /// The branch it lies on.
    pub branch: usize,
}

/// One branch of a response: how it was found and how it ended.
#[derive(Debug, Clone, PartialEq)]
pub struct BranchInfo {
    /// Its index in [`Response::branches`] (the `branch` of its points).
    pub id: usize,
    /// How it was found: `omega_min = ...`, `omega_max = ...`, a stable orbit from time
    /// integration, a retry near `omega_min`, or re-entry after an excursion out of the range.
    pub origin: String,
    /// H used on this branch (1 for `single`; the reported orbit harmonics for shooting).
    pub harmonics: usize,
    /// The largest `sqrt(a_H² + b_H²) / a` over the branch.
    pub highest_share: f64,
    /// Why each of its continuation runs ended (one run, or the downward then upward run).
    pub ends: Vec<EndReason>,
    /// The branch it continues through an excursion out of the range.
    pub connected_to: Option<usize>,
    /// Not connected, within the extended range, to branch 0 (the branch through
    /// `omega_min`), neither through excursions nor through a shared branch point or fold: an
    /// isolated branch.
    pub isolated: bool,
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
    /// The points of every branch, branch by branch, each in arclength order.
    pub points: Vec<ResponsePoint>,
    /// The special points of every branch, each listed once.
    pub special: Vec<ResponseSpecial>,
    /// The largest amplitude.
    pub peak: Option<Peak>,
    /// Why branch 0 (from `omega_min` upwards) ended ([`EndReason::is_complete`] tells a full
    /// curve from a stall); the other branches' ends are in `branches`.
    pub end: EndReason,
    /// Continuation work (all branches and excursions).
    pub stats: ContinuationStats,
    /// The branches found.
    pub branches: Vec<BranchInfo>,
    /// What the search did that a reader should know (a retried start, a stalled secondary
    /// branch, ...).
    pub notes: Vec<String>,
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
    /// The initial state `(y(0), y'(0))` (recognises the same orbit across methods and H).
    x0: [f64; 2],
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

/// The largest number of harmonics the adaptive choice goes to.
pub const MAX_ADAPTIVE_HARMONICS: usize = 128;

/// The next H of the adaptive choice: about ×1.4, odd.
fn next_harmonics(h: usize) -> usize {
    ((h * 7).div_ceil(5) | 1).max(h + 2)
}

/// The method-specific pieces of the branch search: the problem, its starting guesses, how a
/// periodic orbit found by time integration becomes unknowns, and what a solution looks like.
trait Family {
    type P: Problem;
    /// The problem with `h` harmonics (`single` and `shooting` ignore `h`).
    fn problem(&self, h: usize) -> Result<Self::P, HbmError>;
    /// The harmonics of a problem (reported per branch).
    fn harmonics(&self, pr: &Self::P) -> usize;
    /// Starting guesses at Ω = `w`; the first is the historic start at `omega_min`.
    fn guesses(&self, pr: &Self::P, w: f64) -> Vec<DVector<f64>>;
    /// The unknowns of an orbit sampled as `y` (equispaced over one period from θ = 0) with
    /// initial state `x0`.
    fn orbit_unknowns(&self, pr: &Self::P, y: &[f64], x0: [f64; 2]) -> DVector<f64>;
    /// `u` re-expressed for `h` harmonics (zero-padded or truncated).
    fn pad(&self, u: &DVector<f64>, _h: usize) -> DVector<f64> {
        u.clone()
    }
    fn describe(&self, pr: &Self::P, u: &DVector<f64>, w: f64) -> Described;
}

struct SingleFamily {
    p: DuffingParams,
}

impl Family for SingleFamily {
    type P = SingleHarmonic;
    fn problem(&self, _h: usize) -> Result<SingleHarmonic, HbmError> {
        Ok(SingleHarmonic::new(self.p))
    }
    fn harmonics(&self, _pr: &SingleHarmonic) -> usize {
        1
    }
    fn guesses(&self, pr: &SingleHarmonic, w: f64) -> Vec<DVector<f64>> {
        let sols = pr.solutions(w);
        if sols.is_empty() {
            return vec![DVector::zeros(2)];
        }
        sols.into_iter()
            .map(|(ac, as_)| DVector::from_vec(vec![ac, as_]))
            .collect()
    }
    fn orbit_unknowns(&self, _pr: &SingleHarmonic, y: &[f64], _x0: [f64; 2]) -> DVector<f64> {
        let h = interpolate(y, 1);
        DVector::from_vec(vec![h.cos[0], h.sin[0]])
    }
    fn describe(&self, _pr: &SingleHarmonic, u: &DVector<f64>, w: f64) -> Described {
        let series = Harmonics {
            a0: 0.0,
            cos: vec![u[0]],
            sin: vec![u[1]],
        };
        Described {
            amplitude: u[0].hypot(u[1]),
            time_residual: series_time_residual(&self.p, &series, w, 64),
            series,
            x0: [u[0], w * u[1]],
        }
    }
}

struct MultiFamily<S6> {
    p: DuffingParams,
    floquet: Option<S6>,
}

impl<S6: Stepper<6> + Clone> Family for MultiFamily<S6> {
    type P = MultiHarmonic<S6>;
    fn problem(&self, h: usize) -> Result<MultiHarmonic<S6>, HbmError> {
        MultiHarmonic::build(self.p, h, self.floquet.clone())
    }
    fn harmonics(&self, pr: &MultiHarmonic<S6>) -> usize {
        pr.harmonics()
    }
    fn guesses(&self, pr: &MultiHarmonic<S6>, w: f64) -> Vec<DVector<f64>> {
        let first = pr.initial_guess(w);
        let mut out = vec![first.clone()];
        let a0 = first[0];
        let eff = DuffingParams {
            alpha1: self.p.alpha1 + 3.0 * self.p.alpha2 * a0 * a0,
            ..self.p
        };
        for (ac, as_) in SingleHarmonic::new(eff).solutions(w).into_iter().skip(1) {
            let mut u = first.clone();
            u[1] = ac;
            u[2] = as_;
            out.push(u);
        }
        out
    }
    fn orbit_unknowns(&self, pr: &MultiHarmonic<S6>, y: &[f64], _x0: [f64; 2]) -> DVector<f64> {
        let s = interpolate(y, pr.harmonics());
        let mut u = DVector::zeros(2 * pr.harmonics() + 1);
        u[0] = s.a0;
        for k in 0..s.order() {
            u[2 * k + 1] = s.cos[k];
            u[2 * k + 2] = s.sin[k];
        }
        u
    }
    fn pad(&self, u: &DVector<f64>, h: usize) -> DVector<f64> {
        let mut v = DVector::zeros(2 * h + 1);
        let m = u.len().min(v.len());
        v.rows_mut(0, m).copy_from(&u.rows(0, m));
        v
    }
    fn describe(&self, pr: &MultiHarmonic<S6>, u: &DVector<f64>, w: f64) -> Described {
        let series = pr.series(u);
        let x0 = pr.initial_state(u, w);
        Described {
            amplitude: series.amplitude(),
            time_residual: pr.time_residual(u, w),
            series,
            x0: [x0[0], x0[1]],
        }
    }
}

struct ShootingFamily<S8> {
    p: DuffingParams,
    stepper: S8,
    stability: bool,
    harmonics: usize,
    samples: usize,
}

impl<S8: Stepper<8> + Clone> Family for ShootingFamily<S8> {
    type P = Shooting<S8>;
    fn problem(&self, _h: usize) -> Result<Shooting<S8>, HbmError> {
        let mut pr = Shooting::new(self.p, self.stepper.clone());
        pr.set_stability(self.stability);
        Ok(pr)
    }
    fn harmonics(&self, _pr: &Shooting<S8>) -> usize {
        self.harmonics
    }
    fn guesses(&self, _pr: &Shooting<S8>, w: f64) -> Vec<DVector<f64>> {
        // The one-harmonic balance with mean (a good guess far from resonance).
        let Ok(hb) = MultiHarmonic::new(self.p, 1) else {
            return vec![DVector::zeros(2)];
        };
        let ug = hb.initial_guess(w);
        let guess = crate::continuation::newton(&hb, &ug, w, 1e-12, 1e-12, 50)
            .map(|s| s.u)
            .unwrap_or(ug);
        let x0 = hb.initial_state(&guess, w);
        vec![DVector::from_vec(vec![x0[0], x0[1]])]
    }
    fn orbit_unknowns(&self, _pr: &Shooting<S8>, _y: &[f64], x0: [f64; 2]) -> DVector<f64> {
        DVector::from_vec(x0.to_vec())
    }
    fn describe(&self, pr: &Shooting<S8>, u: &DVector<f64>, w: f64) -> Described {
        let h_out = self.harmonics;
        let full = pr.orbit(u, w, self.samples).unwrap_or(Harmonics {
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
            x0: [u[0], u[1]],
        }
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
    match o.method {
        Method::Single => search(Method::Single, p, o, &SingleFamily { p: *p }, 1, None),
        Method::Multi => search(
            Method::Multi,
            p,
            o,
            &MultiFamily {
                p: *p,
                floquet: o.stability.then_some(floquet),
            },
            o.harmonics,
            o.harmonics_tol,
        ),
        Method::Shooting => search(
            Method::Shooting,
            p,
            o,
            &ShootingFamily {
                p: *p,
                stepper: shooting,
                stability: o.stability,
                harmonics: o.harmonics,
                samples: o.orbit_samples,
            },
            o.harmonics,
            None,
        ),
    }
}

/// One continuation run, converted (in range only).
struct Segment {
    points: Vec<ResponsePoint>,
    special: Vec<ResponseSpecial>,
    end: EndReason,
    stats: ContinuationStats,
    peak: Option<Peak>,
    /// `(Ω, y(0), y'(0))` of every point, for recognising the same curve.
    track: Vec<[f64; 3]>,
    /// The last point `(u, Ω)` when the run left the range.
    tail: Option<(DVector<f64>, f64)>,
}

/// Which way(s) a branch is traced from its start.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Dirs {
    Up,
    Down,
    Both,
}

/// A start of a branch.
struct Candidate {
    omega: f64,
    u: DVector<f64>,
    /// Pass `u` uncorrected to the engine (the historic start at `omega_min`: bit-identical).
    raw: bool,
    harmonics: usize,
    dirs: Dirs,
    origin: String,
    connected_to: Option<usize>,
}

/// The bounds of the search: the requested range and the extended range in which a branch that
/// leaves it is followed.
#[derive(Debug, Clone, Copy)]
struct Bounds {
    lo: f64,
    hi: f64,
    ext_lo: f64,
    ext_hi: f64,
}

#[allow(clippy::too_many_lines)]
fn search<F: Family>(
    method: Method,
    p: &DuffingParams,
    o: &HbmOptions,
    fam: &F,
    h0: usize,
    tol: Option<f64>,
) -> Result<Response, HbmError> {
    let width = o.omega_max - o.omega_min;
    let b = Bounds {
        lo: o.omega_min,
        hi: o.omega_max,
        ext_lo: (o.omega_min - o.extend * width).max(0.5 * o.omega_min),
        ext_hi: o.omega_max + o.extend * width,
    };
    let co = |lo: f64, hi: f64, direction: f64| ContinuationOptions {
        lambda_min: lo,
        lambda_max: hi,
        direction,
        ..o.continuation
    };
    let pr0 = fam.problem(h0)?;
    let mut notes = Vec::new();
    let mut queue: std::collections::VecDeque<Candidate> = Default::default();
    // 1. The historic start at omega_min (retried at nearby Ω when it fails).
    let g0 = fam.guesses(&pr0, b.lo).swap_remove(0);
    queue.push_back(Candidate {
        omega: b.lo,
        u: g0,
        raw: true,
        harmonics: h0,
        dirs: Dirs::Up,
        origin: format!("omega_min = {}", b.lo),
        connected_to: None,
    });
    let mut first_error: Option<HbmError> = None;
    let mut branches: Vec<(BranchInfo, Vec<Segment>)> = Vec::new();
    let mut stats = ContinuationStats::default();
    let mut primary_end: Option<EndReason> = None;
    let mut stage = 0;
    while stage < 3 || !queue.is_empty() {
        let Some(c) = queue.pop_front() else {
            stage += 1;
            match stage {
                1 => {
                    if branches.is_empty() {
                        // The start at omega_min failed: retry from nearby Ω.
                        for k in 1..=10 {
                            let w = b.lo + 0.01 * k as f64 * width;
                            let g = fam.guesses(&pr0, w).swap_remove(0);
                            if let Ok(sol) = newton_start(&pr0, &g, w, o) {
                                notes.push(format!(
                                    "no periodic solution found at omega_min = {} ({}); \
                                     started at Omega = {w} instead, traced both ways",
                                    b.lo,
                                    first_error
                                        .as_ref()
                                        .map_or(String::new(), |e| e.to_string())
                                ));
                                queue.push_back(Candidate {
                                    omega: w,
                                    u: sol,
                                    raw: false,
                                    harmonics: h0,
                                    dirs: Dirs::Both,
                                    origin: format!("retry at Omega = {w} near omega_min"),
                                    connected_to: None,
                                });
                                break;
                            }
                        }
                    }
                    // 2. The other end of the range.
                    for g in fam.guesses(&pr0, b.hi) {
                        queue.push_back(Candidate {
                            omega: b.hi,
                            u: g,
                            raw: false,
                            harmonics: h0,
                            dirs: Dirs::Down,
                            origin: format!("omega_max = {}", b.hi),
                            connected_to: None,
                        });
                    }
                }
                2 if o.orbit_search => {
                    // 3. Stable period-1 orbits found by time integration.
                    for (w, x0) in stable_orbits(p, b, o.orbit_omegas) {
                        let (y, x) = match sample_orbit(p, w, x0, 256.max(4 * h0)) {
                            Some(v) => v,
                            None => continue,
                        };
                        queue.push_back(Candidate {
                            omega: w,
                            u: fam.orbit_unknowns(&pr0, &y, x),
                            raw: false,
                            harmonics: h0,
                            dirs: Dirs::Both,
                            origin: format!(
                                "stable orbit at Omega = {w} (time integration from y = {}, \
                                 y' = {})",
                                x0[0], x0[1]
                            ),
                            connected_to: None,
                        });
                    }
                }
                _ => {}
            }
            continue;
        };
        if branches.len() >= MAX_BRANCHES {
            notes.push(format!(
                "stopped at {MAX_BRANCHES} branches; candidate {} not traced",
                c.origin
            ));
            break;
        }
        // Correct the start and recognise a curve already traced.
        let pr = fam.problem(c.harmonics)?;
        let u_start = if c.raw {
            c.u.clone()
        } else {
            match newton_start(&pr, &c.u, c.omega, o) {
                Ok(u) => u,
                Err(_) => continue,
            }
        };
        if !c.raw {
            let d = fam.describe(&pr, &u_start, c.omega);
            let x = [c.omega, d.x0[0], d.x0[1]];
            if branches.iter().any(|(_, segs)| on_track(segs, &x)) {
                continue;
            }
        }
        let id = branches.len();
        let built = build_branch(fam, &c, u_start.clone(), tol, b, &co);
        let (segs, h, share) = match built {
            Ok(v) => v,
            Err(e) => {
                if c.raw {
                    first_error = Some(e);
                } else {
                    notes.push(format!("start {} failed: {e}", c.origin));
                }
                continue;
            }
        };
        if id == 0 {
            primary_end = Some(segs[0].end);
        }
        for s in &segs {
            stats = add_stats(stats, s.stats);
            if !s.end.is_complete() {
                notes.push(format!("branch {id} ({}): {}", c.origin, s.end));
            }
        }
        // Excursions: a branch end on a range bound is followed outside until it returns.
        let prh = fam.problem(h)?;
        let mut ends: Vec<(DVector<f64>, f64)> =
            segs.iter().filter_map(|s| s.tail.clone()).collect();
        if c.dirs != Dirs::Both && (c.omega == b.lo || c.omega == b.hi) {
            let u = fam.pad(&u_start, h);
            ends.push((u, c.omega));
        }
        for (u, w) in ends {
            let (lo, hi, dir) = if w == b.hi {
                (b.hi, b.ext_hi, 1.0)
            } else {
                (b.ext_lo, b.lo, -1.0)
            };
            let Ok(ex) = continuation(&prh, &u, w, &co(lo, hi, dir)) else {
                continue;
            };
            stats = add_stats(stats, ex.stats);
            let returned = matches!(ex.end, EndReason::LeftRange { lambda } if lambda == w);
            if let (true, Some(last)) = (returned, ex.points.last())
                && ex.points.len() > 2
            {
                let far = ex
                    .points
                    .iter()
                    .map(|q| q.lambda)
                    .fold(w, |a, l| if dir > 0.0 { a.max(l) } else { a.min(l) });
                queue.push_front(Candidate {
                    omega: w,
                    u: last.u.clone(),
                    raw: false,
                    harmonics: h,
                    dirs: if dir > 0.0 { Dirs::Down } else { Dirs::Up },
                    origin: format!(
                        "branch {id} re-entering at Omega = {w} after an excursion to Omega = {far}"
                    ),
                    connected_to: Some(id),
                });
            }
        }
        let info = BranchInfo {
            id,
            origin: c.origin.clone(),
            harmonics: h,
            highest_share: share,
            ends: segs.iter().map(|s| s.end).collect(),
            connected_to: c.connected_to,
            isolated: false,
        };
        branches.push((info, segs));
    }
    if branches.is_empty() {
        return Err(first_error.unwrap_or_else(|| {
            HbmError::InvalidOption("no periodic solution found in the range".into())
        }));
    }
    // Isolation: not connected to branch 0, through excursions or a shared branch point or
    // fold (where a branch of asymmetric orbits meets the symmetric one, say).
    let meets: Vec<Vec<ResponseSpecial>> = branches
        .iter()
        .enumerate()
        .map(|(i, (_, segs))| {
            segs.iter()
                .flat_map(|sg| sg.special.iter().cloned())
                .map(|mut sp| {
                    sp.branch = i;
                    sp
                })
                .collect()
        })
        .collect();
    let mut connected = vec![false; branches.len()];
    connected[0] = true;
    loop {
        let mut changed = false;
        for i in 0..branches.len() {
            if connected[i] {
                continue;
            }
            let via_excursion = branches[i].0.connected_to.is_some_and(|k| connected[k]);
            let via_point = (0..branches.len())
                .any(|j| connected[j] && meets[i].iter().any(|sp| listed(&meets[j], sp)));
            if via_excursion || via_point {
                connected[i] = true;
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    for (i, (info, _)) in branches.iter_mut().enumerate() {
        info.isolated = !connected[i];
    }
    let mut points = Vec::new();
    let mut special = Vec::new();
    let mut peak: Option<Peak> = None;
    let mut infos = Vec::new();
    let harmonics = branches
        .iter()
        .map(|(i, _)| i.harmonics)
        .max()
        .unwrap_or(h0);
    for (info, segs) in branches {
        let id = info.id;
        let mut add = |pts: Vec<ResponsePoint>, skip_first: bool| {
            for mut q in pts.into_iter().skip(usize::from(skip_first)) {
                q.branch = id;
                points.push(q);
            }
        };
        let mut it = segs.into_iter();
        let first = it.next().expect("a branch has a segment");
        let second = it.next();
        let mut sp: Vec<ResponseSpecial> = first.special;
        let mut pk = first.peak;
        if let Some(up) = second {
            // `first` was traced downwards: reverse it, then the upward run.
            let mut down = first.points;
            down.reverse();
            add(down, false);
            add(up.points, true);
            sp.extend(up.special);
            pk = better_peak(pk, up.peak);
        } else {
            add(first.points, false);
        }
        for mut s in sp {
            s.branch = id;
            if !listed(&special, &s) {
                special.push(s);
            }
        }
        if id > 0 || tol.is_some() {
            let ends: Vec<String> = info.ends.iter().map(|e| e.to_string()).collect();
            notes.push(format!(
                "branch {id}: from {}; H = {}, highest harmonic share {:.1e}; {}{}",
                info.origin,
                info.harmonics,
                info.highest_share,
                ends.join(" / "),
                if info.isolated {
                    "; ISOLATED (not connected to branch 0 within the extended range)"
                } else {
                    ""
                }
            ));
        }
        peak = better_peak(peak, pk);
        infos.push(info);
    }
    Ok(Response {
        method,
        harmonics,
        params: *p,
        points,
        special,
        peak,
        end: primary_end.unwrap_or(EndReason::MaxPoints),
        stats,
        branches: infos,
        notes,
    })
}

/// At most this many branches per response.
const MAX_BRANCHES: usize = 16;

fn better_peak(a: Option<Peak>, b: Option<Peak>) -> Option<Peak> {
    match (a, b) {
        (Some(x), Some(y)) => Some(if y.amplitude > x.amplitude { y } else { x }),
        (x, None) => x,
        (None, y) => y,
    }
}

fn add_stats(a: ContinuationStats, b: ContinuationStats) -> ContinuationStats {
    ContinuationStats {
        newton_iters: a.newton_iters + b.newton_iters,
        residual_evals: a.residual_evals + b.residual_evals,
        jacobian_evals: a.jacobian_evals + b.jacobian_evals,
        rejected_steps: a.rejected_steps + b.rejected_steps,
    }
}

fn newton_start<P: Problem>(
    pr: &P,
    u: &DVector<f64>,
    w: f64,
    o: &HbmOptions,
) -> Result<DVector<f64>, HbmError> {
    let c = &o.continuation;
    crate::continuation::newton(
        pr,
        u,
        w,
        c.newton_tol,
        c.newton_step_tol,
        c.max_newton_iters.max(30),
    )
    .map(|s| s.u)
    .map_err(|f| {
        HbmError::Continuation(crate::continuation::ContinuationError::NoStartingSolution {
            lambda: w,
            iters: f.iters,
            residual: f.residual,
            reason: f.reason,
        })
    })
}

/// Whether `x = (Ω, y(0), y'(0))` lies on one of the segments' tracks.
fn on_track(segs: &[Segment], x: &[f64; 3]) -> bool {
    let scale = 1.0 + x[1].abs() + x[2].abs();
    let tol = 5e-3 * scale;
    segs.iter().any(|s| {
        s.track.windows(2).any(|w| {
            let (a, b) = (&w[0], &w[1]);
            let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let ap = [x[0] - a[0], x[1] - a[1], x[2] - a[2]];
            let l2: f64 = ab.iter().map(|v| v * v).sum();
            let t = if l2 > 0.0 {
                (ab.iter().zip(&ap).map(|(u, v)| u * v).sum::<f64>() / l2).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let d2: f64 = (0..3).map(|i| (ap[i] - t * ab[i]).powi(2)).sum();
            d2.sqrt() <= tol
        }) || s.track.len() == 1 && {
            let a = &s.track[0];
            (0..3).map(|i| (x[i] - a[i]).powi(2)).sum::<f64>().sqrt() <= tol
        }
    })
}

/// Traces the branch through the candidate, raising H (when `tol` is set) until the highest
/// harmonic's share of the amplitude is at most `tol` on every point. Returns the segments
/// (one, or the downward then the upward run), H and the share reached.
fn build_branch<F: Family>(
    fam: &F,
    c: &Candidate,
    u_start: DVector<f64>,
    tol: Option<f64>,
    b: Bounds,
    co: &impl Fn(f64, f64, f64) -> ContinuationOptions,
) -> Result<(Vec<Segment>, usize, f64), HbmError> {
    let mut h = c.harmonics;
    let mut u = u_start;
    loop {
        let pr = fam.problem(h)?;
        let uh = fam.pad(&u, h);
        let dirs: &[f64] = match c.dirs {
            Dirs::Up => &[1.0],
            Dirs::Down => &[-1.0],
            Dirs::Both => &[-1.0, 1.0],
        };
        let mut segs: Vec<Segment> = Vec::new();
        for &d in dirs {
            if segs.last().is_some_and(|s| s.end == EndReason::ClosedLoop) {
                break; // a closed curve: one direction traced all of it
            }
            segs.push(segment(fam, &pr, &uh, c.omega, &co(b.lo, b.hi, d))?);
        }
        let share = segs
            .iter()
            .flat_map(|s| s.points.iter())
            .map(|q| q.highest_harmonic / q.amplitude.max(1e-300))
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max);
        match tol {
            Some(t) if share > t && h < MAX_ADAPTIVE_HARMONICS => {
                h = next_harmonics(h).min(MAX_ADAPTIVE_HARMONICS);
                u = crate::continuation::newton(
                    &fam.problem(h)?,
                    &fam.pad(&uh, h),
                    c.omega,
                    co(b.lo, b.hi, 1.0).newton_tol,
                    co(b.lo, b.hi, 1.0).newton_step_tol,
                    50,
                )
                .map(|s| s.u)
                .unwrap_or_else(|_| fam.pad(&uh, h));
            }
            _ => return Ok((segs, fam.harmonics(&pr), share)),
        }
    }
}

/// One continuation run from `(u0, w0)` with `co`, converted.
fn segment<F: Family>(
    fam: &F,
    pr: &F::P,
    u0: &DVector<f64>,
    w0: f64,
    co: &ContinuationOptions,
) -> Result<Segment, HbmError> {
    let branch = continuation(pr, u0, w0, co)?;
    let describe = |u: &DVector<f64>, w: f64| fam.describe(pr, u, w);
    let mut track = Vec::with_capacity(branch.points.len());
    let points = branch
        .points
        .iter()
        .map(|bp| {
            let d = describe(&bp.u, bp.lambda);
            track.push([bp.lambda, d.x0[0], d.x0[1]]);
            let hh = d.series.magnitude(d.series.order());
            ResponsePoint {
                omega: bp.lambda,
                amplitude: d.amplitude,
                highest_harmonic: hh,
                time_residual: d.time_residual,
                series: d.series,
                stable: bp.stable,
                n_unstable: bp.n_unstable,
                stability: bp.stability.clone(),
                newton_iters: bp.newton_iters,
                branch: 0,
            }
        })
        .collect::<Vec<_>>();
    let special = special_points(pr, &branch, co)
        .into_iter()
        .map(|sp| {
            let d = describe(&sp.u, sp.lambda);
            ResponseSpecial {
                kind: sp.kind,
                omega: sp.lambda,
                amplitude: d.amplitude,
                mean: d.series.a0,
                converged: sp.converged,
                stability: sp.stability.clone(),
                omega_error: sp.lambda_error,
                branch: 0,
            }
        })
        .collect();
    let peak = refine_peak(pr, &branch, &points, co, &describe);
    let tail = match branch.end {
        EndReason::LeftRange { lambda } => branch
            .points
            .last()
            .filter(|q| q.lambda == lambda)
            .map(|q| (q.u.clone(), q.lambda)),
        _ => None,
    };
    Ok(Segment {
        points,
        special,
        end: branch.end,
        stats: branch.stats,
        peak,
        track,
        tail,
    })
}

/// Accuracy every located period doubling and +1 crossing is refined to (in Ω).
pub const LOCATE_OMEGA_TOL: f64 = 1e-10;

/// The engine's special points, with period doublings and +1 crossings the arclength locator
/// did not pin to 1e-9 refined in Ω ([`refine_in_omega`]), and each point listed once: a +1
/// crossing (saddle-node test) at a fold or a branch point is that fold or branch point.
fn special_points<P: Problem>(
    pr: &P,
    branch: &Branch,
    co: &ContinuationOptions,
) -> Vec<crate::continuation::SpecialPoint> {
    let mut sps = branch.special.clone();
    for sp in &mut sps {
        let needs = matches!(
            sp.kind,
            SpecialKind::PeriodDoubling | SpecialKind::SaddleNode
        ) && !(sp.converged && sp.lambda_error <= 1e-9);
        if needs && let Some((u, w, err, st)) = refine_in_omega(pr, branch, sp, co) {
            sp.u = u;
            sp.lambda = w;
            sp.lambda_error = err;
            sp.converged = err <= 1e-8;
            sp.stability = Some(st);
        }
    }
    // Merge a saddle-node with the nearest fold or branch point (in arclength).
    let mut keep = vec![true; sps.len()];
    let mut taken = vec![false; sps.len()];
    for i in 0..sps.len() {
        if sps[i].kind != SpecialKind::SaddleNode {
            continue;
        }
        let partner = (0..sps.len())
            .filter(|&j| {
                !taken[j] && matches!(sps[j].kind, SpecialKind::Fold | SpecialKind::BranchPoint)
            })
            .map(|j| (j, (sps[j].s - sps[i].s).abs()))
            .filter(|&(_, d)| d <= MERGE_ARCLENGTH)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((j, _)) = partner {
            if sps[j].kind == SpecialKind::BranchPoint {
                // The +1 crossing is the accurately located one; keep its values.
                let kind = sps[j].kind;
                sps[j] = crate::continuation::SpecialPoint {
                    kind,
                    ..sps[i].clone()
                };
            }
            keep[i] = false;
            taken[j] = true;
        }
    }
    // A fold at a branch point (the other branch of a pitchfork turning there) is that
    // branch point.
    for i in 0..sps.len() {
        if keep[i]
            && sps[i].kind == SpecialKind::Fold
            && (0..sps.len()).any(|j| {
                keep[j]
                    && sps[j].kind == SpecialKind::BranchPoint
                    && (sps[j].s - sps[i].s).abs() <= MERGE_ARCLENGTH
            })
        {
            keep[i] = false;
        }
    }
    sps.into_iter()
        .zip(keep)
        .filter_map(|(s, k)| k.then_some(s))
        .collect()
}

/// Whether `s` is a fold or branch point already listed (where two branches meet).
fn listed(special: &[ResponseSpecial], s: &ResponseSpecial) -> bool {
    let meeting = |k: SpecialKind| matches!(k, SpecialKind::Fold | SpecialKind::BranchPoint);
    meeting(s.kind)
        && special.iter().any(|t| {
            t.branch != s.branch && meeting(t.kind) && {
                // Tight when both were located, loose when either locator stalled (the
                // corrector stops about sqrt(newton_tol) from a branch point).
                let f = if t.converged && s.converged {
                    1.0
                } else {
                    100.0
                };
                (t.omega - s.omega).abs() <= f * 1e-6 * s.omega.abs().max(1.0)
                    && (t.amplitude - s.amplitude).abs() <= f * 1e-4 * (1.0 + s.amplitude)
            }
        })
}

/// A saddle-node test change within this arclength of a fold or branch point is that point
/// (each fold or branch point takes the nearest one; for a truncated balance the two differ by
/// the truncation error).
const MERGE_ARCLENGTH: f64 = 0.02;

/// Locates the zero of the period-doubling or saddle-node test of `sp` between its two
/// neighbouring branch points in Ω (Illinois regula falsi, every trial point corrected by Newton
/// at fixed Ω from the interpolated neighbours), to [`LOCATE_OMEGA_TOL`]. For a point where the
/// arclength corrector struggles (a pitchfork of shooting). `None` at a fold (Ω not monotone)
/// or when Newton fails. Returns `(u, Ω, error bound in Ω, stability)`.
fn refine_in_omega<P: Problem>(
    pr: &P,
    branch: &Branch,
    sp: &crate::continuation::SpecialPoint,
    co: &ContinuationOptions,
) -> Option<(DVector<f64>, f64, f64, Stability)> {
    let a = branch.points.get(sp.index)?;
    let b = branch.points.get(sp.index + 1)?;
    let n = a.u.len();
    if !(a.tangent[n] * b.tangent[n] > 0.0) || a.lambda == b.lambda {
        return None;
    }
    let test = |st: &Stability| match sp.kind {
        SpecialKind::PeriodDoubling => st.period_doubling_test(),
        _ => Some(st.saddle_node_test()),
    };
    let (mut wa, mut wb) = (a.lambda, b.lambda);
    let (mut ua, mut ub) = (a.u.clone(), b.u.clone());
    let mut fa = test(a.stability.as_ref()?)?;
    let mut fb = test(b.stability.as_ref()?)?;
    if (fa < 0.0) == (fb < 0.0) {
        return None;
    }
    let mut best = None;
    let mut side = 0i8;
    for it in 0..100 {
        let mut wc = if it % 4 == 3 || fa == fb {
            0.5 * (wa + wb)
        } else {
            (fa * wb - fb * wa) / (fa - fb)
        };
        if !(wc > wa.min(wb) && wc < wa.max(wb)) {
            wc = 0.5 * (wa + wb);
        }
        let guess = &ua + (&ub - &ua) * ((wc - wa) / (wb - wa));
        // The Jacobian is nearly singular at a +1 crossing: allow a slower final convergence.
        let sol = crate::continuation::newton(
            pr,
            &guess,
            wc,
            co.newton_tol,
            co.newton_step_tol.max(1e-7),
            60,
        )
        .ok()?;
        let st = pr.stability(&sol.u, wc)?;
        let fc = test(&st)?;
        let err = (wc - wa).abs().max((wc - wb).abs());
        best = Some((sol.u.clone(), wc, err, st));
        if fc == 0.0 {
            return best.map(|(u, w, _, s)| (u, w, 0.0, s));
        }
        if (fc < 0.0) == (fb < 0.0) {
            wb = wc;
            ub = sol.u;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            wa = wc;
            ua = sol.u;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
        if (wb - wa).abs() <= LOCATE_OMEGA_TOL * wc.abs().max(1.0) {
            let err = (wc - wa).abs().max((wc - wb).abs());
            return best.map(|(u, w, _, s)| (u, w, err, s));
        }
    }
    best
}

/// Ω values and initial states of stable period-1 orbits found by time integration: at
/// `count` Ω values spread over the range, from rest and from ±(twice the largest one-harmonic
/// amplitude), after enough periods for transients to decay by e^-25 (at most 3000 periods);
/// period 1 when the last Poincaré points agree to 1e-8.
fn stable_orbits(p: &DuffingParams, b: Bounds, count: usize) -> Vec<(f64, [f64; 2])> {
    let mut out = Vec::new();
    for j in 0..count {
        let w = b.lo + (j as f64 + 0.5) / count as f64 * (b.hi - b.lo);
        let big = SingleHarmonic::new(*p)
            .solutions(w)
            .iter()
            .map(|(c, s)| c.hypot(*s))
            .fold(0.0, f64::max)
            .max(0.1);
        for x0 in [[0.0, 0.0], [2.0 * big, 0.0], [-2.0 * big, 0.0]] {
            if let Some(x) = settle(p, w, x0) {
                out.push((w, x));
            }
        }
    }
    out
}

/// The Poincaré point of the period-1 orbit reached from `x0` at Ω = `w`, if it settles.
fn settle(p: &DuffingParams, w: f64, x0: [f64; 2]) -> Option<[f64; 2]> {
    let periods = ((25.0 * w / (p.gamma * std::f64::consts::PI)).ceil() as usize).clamp(50, 3000);
    let sys = crate::models::Duffing::new(*p, w);
    let opts = AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-10,
        ..AdaptiveOptions::default()
    };
    let mut st = Dopri5::<2>::new(opts).ok()?;
    let t = TAU / w;
    let mut x = crate::integrate::State::<2>::from(x0);
    let mut prev = x;
    let mut settled = 0;
    for n in 0..periods + 8 {
        crate::integrate::integrate(
            &sys,
            &mut st,
            n as f64 * t,
            &x,
            (n + 1) as f64 * t,
            &mut crate::integrate::NoObserver,
            &crate::integrate::DriveOptions::default(),
        )
        .ok()?;
        prev = x;
        x = *st.x();
        if n >= periods {
            let d = (x - prev).amax();
            settled = if d <= 1e-8 * (1.0 + x.amax()) {
                settled + 1
            } else {
                0
            };
        }
    }
    let _ = prev;
    (settled >= 4).then_some([x[0], x[1]])
}

/// `samples` values of y over one period of the orbit through `x0` at t = 0 (phase θ = 0),
/// and the initial state.
fn sample_orbit(
    p: &DuffingParams,
    w: f64,
    x0: [f64; 2],
    samples: usize,
) -> Option<(Vec<f64>, [f64; 2])> {
    let samples = samples.next_power_of_two();
    let sys = crate::models::Duffing::new(*p, w);
    let opts = AdaptiveOptions {
        rtol: 1e-11,
        atol: 1e-11,
        ..AdaptiveOptions::default()
    };
    let mut st = Dopri5::<2>::new(opts).ok()?;
    let t = TAU / w;
    let mut obs = crate::integrate::Sampler::<2>::new(0.0, t / samples as f64, samples);
    crate::integrate::integrate(
        &sys,
        &mut st,
        0.0,
        &crate::integrate::State::<2>::from(x0),
        t,
        &mut obs,
        &crate::integrate::DriveOptions::default(),
    )
    .ok()?;
    (obs.samples.len() == samples).then(|| (obs.samples.iter().map(|(_, x)| x[0]).collect(), x0))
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
