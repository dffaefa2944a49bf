//! IMO maneuvering trials (Resolution MSC.137(76) and its explanatory notes MSC/Circ.1053):
//! the turning circle and the zig-zag, run on any closed loop [`ShipSystem`] with any
//! [`Stepper`], and their measures computed from the recorded track by separate, tested
//! functions ([`turning_measures`], [`zigzag_measures`]).
//!
//! Between samples, heading and position are interpolated by cubic Hermite polynomials with the
//! exact derivatives that each track point carries (`ψ̇ = r`, `ẋ = u cos ψ − v sin ψ`,
//! `ẏ = u sin ψ + v cos ψ`), so measures are accurate to `O(Δt⁴)` of the sample spacing.

use super::steering::{FixedRudder, ShipSystem, TrackPoint};
use crate::integrate::{
    DriveOptions, Finish, IntegrationError, Observer, State, Stats, Stepper, integrate,
};
use serde::Serialize;
use std::ops::ControlFlow;

/// Why a trial could not be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrialError {
    /// The time integration failed.
    #[error("time integration failed: {0}")]
    Integration(#[from] IntegrationError),
    /// An option is out of range.
    #[error("{0}")]
    InvalidOption(String),
    /// The track has too few points for a measure.
    #[error("the track has {n} points; at least 2 are needed")]
    ShortTrack {
        /// Points in the track.
        n: usize,
    },
}

/// A level crossing of one state component to watch for (stops the integration there).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Watch {
    index: usize,
    level: f64,
    /// +1: crossing upwards; −1: downwards.
    dir: f64,
}

/// Records states at `t_first + k dt` (by index) and optionally stops at a level crossing,
/// located by bisection on the stepper's dense output.
pub(crate) struct Recorder<const N: usize> {
    t_first: f64,
    dt: f64,
    next: u64,
    pub(crate) samples: Vec<(f64, State<N>)>,
    watch: Option<Watch>,
    hit: Option<(f64, State<N>)>,
}

impl<const N: usize> Recorder<N> {
    /// Samples every `dt` from `t_first`, with room for `capacity` of them, no watch.
    pub(crate) fn new(t_first: f64, dt: f64, capacity: usize) -> Self {
        Self {
            t_first,
            dt,
            next: 0,
            samples: Vec::with_capacity(capacity),
            watch: None,
            hit: None,
        }
    }

    fn time(&self, k: u64) -> f64 {
        self.t_first + k as f64 * self.dt
    }

    fn take_until<St: Stepper<N>>(&mut self, st: &St, t_end: f64) {
        let snap = 1e-9 * (st.t() - st.t_prev()).abs().max(f64::MIN_POSITIVE);
        loop {
            let tk = self.time(self.next);
            if tk > t_end + snap {
                break;
            }
            let x = if (st.t() - tk).abs() <= snap {
                *st.x()
            } else {
                st.dense(tk)
            };
            self.samples.push((tk, x));
            self.next += 1;
        }
    }
}

impl<const N: usize> Observer<N> for Recorder<N> {
    fn next_stop(&self) -> f64 {
        self.time(self.next)
    }

    fn start(&mut self, t0: f64, x0: &State<N>) {
        while self.time(self.next) < t0 {
            self.next += 1;
        }
        if self.time(self.next) == t0 {
            self.samples.push((t0, *x0));
            self.next += 1;
        }
    }

    fn on_step<St: Stepper<N>>(&mut self, st: &St) -> ControlFlow<()> {
        if let Some(w) = self.watch {
            let g = |x: &State<N>| w.dir * (x[w.index] - w.level);
            let (ga, gb) = (g(st.x_prev()), g(st.x()));
            if ga < 0.0 && gb >= 0.0 {
                let (mut a, mut b) = (st.t_prev(), st.t());
                let mut fa = ga;
                for _ in 0..200 {
                    let m = 0.5 * (a + b);
                    if m <= a || m >= b {
                        break;
                    }
                    let fm = g(&st.dense(m));
                    if (fm < 0.0) == (fa < 0.0) {
                        a = m;
                        fa = fm;
                    } else {
                        b = m;
                    }
                }
                let xb = if b == st.t() { *st.x() } else { st.dense(b) };
                self.take_until(st, b);
                if self.samples.last().is_none_or(|s| s.0 < b) {
                    self.samples.push((b, xb));
                }
                self.hit = Some((b, xb));
                return ControlFlow::Break(());
            }
        }
        self.take_until(st, st.t());
        ControlFlow::Continue(())
    }
}

/// What a run collects across its segments.
struct Collect<const N: usize> {
    rec: Recorder<N>,
    track: Vec<TrackPoint>,
    stats: Stats,
}

impl<const N: usize> Collect<N> {
    fn new(dt: f64, capacity: usize) -> Self {
        Self {
            rec: Recorder::new(0.0, dt, capacity),
            track: Vec::with_capacity(capacity),
            stats: Stats::default(),
        }
    }
}

/// One integration segment from `(t0, x0)` to `t_end`; returns the watched crossing, if any.
fn segment<const N: usize, Sys: ShipSystem<N>, St: Stepper<N>>(
    sys: &Sys,
    stepper: &mut St,
    t0: f64,
    x0: &State<N>,
    t_end: f64,
    c: &mut Collect<N>,
) -> Result<Option<(f64, State<N>)>, TrialError> {
    let before = c.rec.samples.len();
    c.rec.hit = None;
    let (fin, st) = integrate(
        sys,
        stepper,
        t0,
        x0,
        t_end,
        &mut c.rec,
        &DriveOptions::default(),
    )?;
    c.stats.add(&st);
    for (t, x) in &c.rec.samples[before..] {
        c.track.push(sys.point(*t, x));
    }
    Ok(match fin {
        Finish::ObserverStopped => c.rec.hit,
        Finish::EndReached => None,
    })
}

fn check_dt(dt: f64, t_end: f64) -> Result<(), TrialError> {
    if !(dt.is_finite() && dt > 0.0 && t_end.is_finite() && t_end > 0.0) {
        return Err(TrialError::InvalidOption(format!(
            "output interval dt = {dt} and duration {t_end} must be finite and > 0"
        )));
    }
    Ok(())
}

/// Runs `sys` from `start` for `duration` (prime time), recording a track point every `dt`.
pub fn simulate<const N: usize, Sys: ShipSystem<N>, St: Stepper<N>>(
    sys: &Sys,
    stepper: &mut St,
    start: &TrackPoint,
    duration: f64,
    dt: f64,
) -> Result<(Vec<TrackPoint>, Stats), TrialError> {
    check_dt(dt, duration)?;
    let n = (duration / dt).ceil() as usize + 2;
    let mut c = Collect::new(dt, n);
    c.rec.t_first = start.t;
    let x0 = sys.state(start);
    segment(sys, stepper, start.t, &x0, start.t + duration, &mut c)?;
    Ok((c.track, c.stats))
}

#[inline]
fn hermite(t0: f64, y0: f64, d0: f64, t1: f64, y1: f64, d1: f64, t: f64) -> f64 {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let (s2, s3) = (s * s, s * s * s);
    y0 * (2.0 * s3 - 3.0 * s2 + 1.0)
        + d0 * h * (s3 - 2.0 * s2 + s)
        + y1 * (3.0 * s2 - 2.0 * s3)
        + d1 * h * (s3 - s2)
}

#[inline]
fn hermite_slope(t0: f64, y0: f64, d0: f64, t1: f64, y1: f64, d1: f64, t: f64) -> f64 {
    let h = t1 - t0;
    let s = (t - t0) / h;
    let s2 = s * s;
    (y0 * (6.0 * s2 - 6.0 * s) + y1 * (6.0 * s - 6.0 * s2)) / h
        + d0 * (3.0 * s2 - 4.0 * s + 1.0)
        + d1 * (3.0 * s2 - 2.0 * s)
}

fn velocity(p: &TrackPoint) -> (f64, f64) {
    let (s, c) = p.psi.sin_cos();
    (p.u * c - p.v * s, p.u * s + p.v * c)
}

/// The track interpolated at time `t` within segment `[a, b]` (heading and position by Hermite,
/// speeds and rudder linearly).
fn interpolate(a: &TrackPoint, b: &TrackPoint, t: f64) -> TrackPoint {
    let (xa, ya) = velocity(a);
    let (xb, yb) = velocity(b);
    let w = (t - a.t) / (b.t - a.t);
    let lin = |p: f64, q: f64| p + (q - p) * w;
    TrackPoint {
        t,
        u: lin(a.u, b.u),
        v: lin(a.v, b.v),
        r: hermite_slope(a.t, a.psi, a.r, b.t, b.psi, b.r, t),
        x: hermite(a.t, a.x, xa, b.t, b.x, xb, t),
        y: hermite(a.t, a.y, ya, b.t, b.y, yb, t),
        psi: hermite(a.t, a.psi, a.r, b.t, b.psi, b.r, t),
        delta: lin(a.delta, b.delta),
    }
}

/// Bisection on `f(t)` over `[a.t, b.t]` for a sign change of `f` (which holds at the ends).
fn bisect(a: f64, b: f64, f: impl Fn(f64) -> f64) -> f64 {
    let (mut lo, mut hi) = (a, b);
    let flo = f(lo);
    for _ in 0..200 {
        let m = 0.5 * (lo + hi);
        if m <= lo || m >= hi {
            break;
        }
        if (f(m) < 0.0) == (flo < 0.0) {
            lo = m;
        } else {
            hi = m;
        }
    }
    0.5 * (lo + hi)
}

/// The first time after index `from` at which `s·(ψ − ψ0) ≥ level`, interpolated.
fn heading_crossing(
    track: &[TrackPoint],
    from: usize,
    psi0: f64,
    s: f64,
    level: f64,
) -> Option<(usize, f64)> {
    for i in from..track.len().saturating_sub(1) {
        let (a, b) = (&track[i], &track[i + 1]);
        let ga = s * (a.psi - psi0) - level;
        let gb = s * (b.psi - psi0) - level;
        if ga >= 0.0 && i == from {
            return Some((i, a.t));
        }
        if ga < 0.0 && gb >= 0.0 {
            let t = bisect(a.t, b.t, |t| {
                s * (hermite(a.t, a.psi, a.r, b.t, b.psi, b.r, t) - psi0) - level
            });
            return Some((i, t));
        }
    }
    None
}

/// Turning-circle measures, dimensionless (prime system: lengths in L, speeds in U, rates in
/// U/L); `None` where the track does not get that far.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TurningCircle {
    /// Turn direction: +1 heading increasing (starboard), −1 decreasing.
    pub direction: f64,
    /// Advance: distance along the original course at 90° heading change.
    pub advance: Option<f64>,
    /// Transfer: distance towards the turn, perpendicular to the original course, at 90°.
    pub transfer: Option<f64>,
    /// Tactical diameter: the perpendicular distance at 180°.
    pub tactical_diameter: Option<f64>,
    /// Steady turning diameter: least-squares circle through the track after
    /// `steady_from` of heading change.
    pub steady_diameter: Option<f64>,
    /// Mean speed `√(u² + v²)` in the steady turn.
    pub steady_speed: Option<f64>,
    /// Mean yaw rate in the steady turn.
    pub steady_yaw_rate: Option<f64>,
    /// Mean drift angle `atan2(−v, u)` in the steady turn (rad).
    pub steady_drift: Option<f64>,
    /// Largest heading change reached (rad, absolute).
    pub max_heading_change: f64,
}

/// Least-squares (Kåsa) circle fit: returns (centre x, centre y, radius).
pub fn fit_circle(points: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    if points.len() < 3 {
        return None;
    }
    // Centre the data for conditioning.
    let n = points.len() as f64;
    let (mx, my) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let mut a = nalgebra::Matrix3::<f64>::zeros();
    let mut rhs = nalgebra::Vector3::<f64>::zeros();
    for &(x, y) in points {
        let (x, y) = (x - mx, y - my);
        let row = nalgebra::Vector3::new(x, y, 1.0);
        let z = x * x + y * y;
        a += row * row.transpose();
        rhs += row * z;
    }
    let sol = a.lu().solve(&rhs)?;
    let (cx, cy) = (sol[0] / 2.0, sol[1] / 2.0);
    let r2 = sol[2] + cx * cx + cy * cy;
    if !(r2 > 0.0) {
        return None;
    }
    Some((cx + mx, cy + my, r2.sqrt()))
}

/// Turning-circle measures from a track that starts at the rudder execute (its first point).
/// `steady_from` is the heading change (rad) after which the turn counts as steady (IMO: the
/// steady phase; 360° is a safe choice).
pub fn turning_measures(
    track: &[TrackPoint],
    steady_from: f64,
) -> Result<TurningCircle, TrialError> {
    if track.len() < 2 {
        return Err(TrialError::ShortTrack { n: track.len() });
    }
    let p0 = track[0];
    let last = track[track.len() - 1];
    let s = if last.psi >= p0.psi { 1.0 } else { -1.0 };
    let (sn, cs) = p0.psi.sin_cos();
    // Along-course and across-course (towards the turn) coordinates.
    let along = |p: &TrackPoint| (p.x - p0.x) * cs + (p.y - p0.y) * sn;
    let across = |p: &TrackPoint| s * (-(p.x - p0.x) * sn + (p.y - p0.y) * cs);
    let at = |level: f64| {
        heading_crossing(track, 0, p0.psi, s, level)
            .map(|(i, t)| interpolate(&track[i], &track[(i + 1).min(track.len() - 1)], t))
    };
    let p90 = at(std::f64::consts::FRAC_PI_2);
    let p180 = at(std::f64::consts::PI);
    let max_change = track
        .iter()
        .map(|p| (p.psi - p0.psi).abs())
        .fold(0.0, f64::max);
    let steady: Vec<&TrackPoint> = track
        .iter()
        .filter(|p| s * (p.psi - p0.psi) >= steady_from)
        .collect();
    // Require at least a quarter turn of steady track for the circle fit.
    let steady_ok = steady.len() >= 3
        && s * (steady[steady.len() - 1].psi - steady[0].psi) >= std::f64::consts::FRAC_PI_2;
    let (diam, speed, rate, drift) = if steady_ok {
        let pts: Vec<(f64, f64)> = steady.iter().map(|p| (p.x, p.y)).collect();
        let n = steady.len() as f64;
        let mean = |f: &dyn Fn(&TrackPoint) -> f64| steady.iter().map(|p| f(p)).sum::<f64>() / n;
        (
            fit_circle(&pts).map(|c| 2.0 * c.2),
            Some(mean(&|p| p.u.hypot(p.v))),
            Some(mean(&|p| p.r)),
            Some(mean(&|p| (-p.v).atan2(p.u))),
        )
    } else {
        (None, None, None, None)
    };
    Ok(TurningCircle {
        direction: s,
        advance: p90.as_ref().map(along),
        transfer: p90.as_ref().map(across),
        tactical_diameter: p180.as_ref().map(across),
        steady_diameter: diam,
        steady_speed: speed,
        steady_yaw_rate: rate,
        steady_drift: drift,
        max_heading_change: max_change,
    })
}

/// Options of the turning-circle trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurningOptions {
    /// Rudder angle (rad); the sign sets the turn direction.
    pub delta: f64,
    /// Stop once the heading has changed by this much (rad). Default 540° (IMO).
    pub heading_change: f64,
    /// Heading change after which the turn counts as steady (rad). Default 360°.
    pub steady_from: f64,
    /// Time limit (prime units). Default 300.
    pub max_time: f64,
    /// Output interval (prime units). Default 0.05.
    pub dt: f64,
}

impl Default for TurningOptions {
    fn default() -> Self {
        Self {
            delta: 35f64.to_radians(),
            heading_change: 3.0 * std::f64::consts::PI,
            steady_from: 2.0 * std::f64::consts::PI,
            max_time: 300.0,
            dt: 0.05,
        }
    }
}

/// Sets the fixed rudder of `sys` and runs the turning-circle trial from straight running at
/// `u0` on heading 0 (rudder executed at t = 0), until the heading change reaches
/// `opts.heading_change` or the time limit.
pub fn turning_circle<const N: usize, Sys, St>(
    sys: &mut Sys,
    stepper: &mut St,
    opts: &TurningOptions,
) -> Result<(Vec<TrackPoint>, TurningCircle, Stats), TrialError>
where
    Sys: ShipSystem<N, Steer = FixedRudder>,
    St: Stepper<N>,
{
    check_dt(opts.dt, opts.max_time)?;
    if !(opts.delta.is_finite()
        && opts.delta != 0.0
        && opts.delta.abs() <= std::f64::consts::FRAC_PI_2)
    {
        return Err(TrialError::InvalidOption(format!(
            "turning-circle rudder angle {} deg must be nonzero and within [-90, 90] deg",
            opts.delta.to_degrees()
        )));
    }
    sys.steering_mut().delta = opts.delta;
    let dir = turn_direction(sys.plant(), opts.delta);
    let start = TrackPoint::straight(sys.plant().u0(), 0.0);
    let n = (opts.max_time / opts.dt).ceil() as usize + 2;
    let mut c = Collect::new(opts.dt, n);
    c.rec.watch = Some(Watch {
        index: 5,
        level: dir * opts.heading_change,
        dir,
    });
    let x0 = sys.state(&start);
    segment(&*sys, stepper, 0.0, &x0, opts.max_time, &mut c)?;
    let m = turning_measures(&c.track, opts.steady_from)?;
    Ok((c.track, m, c.stats))
}

/// The sign of the initial yaw acceleration for rudder `delta` from straight running: the
/// direction a zig-zag or turn starts in.
fn turn_direction(plant: &super::model::Abkowitz, delta: f64) -> f64 {
    let a = plant.accelerations(0.0, 0.0, 0.0, 0.0, delta)[2]
        - plant.accelerations(0.0, 0.0, 0.0, 0.0, 0.0)[2];
    if a < 0.0 { -1.0 } else { 1.0 }
}

/// Zig-zag measures. Angles in rad, times in prime units.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ZigZag {
    /// Checking heading (rad, absolute).
    pub check: f64,
    /// +1 when the first heading change is positive.
    pub direction: f64,
    /// Times at which the heading reached the alternating checking headings (rudder reversals).
    pub reversal_times: Vec<f64>,
    /// Overshoot angles (rad, ≥ 0 for a real overshoot) after each reversal whose heading
    /// extremum is on the track: first, second, ...
    pub overshoots: Vec<f64>,
    /// Times of the heading extrema after each reversal.
    pub extremum_times: Vec<f64>,
    /// Initial turning time: from execute to the first checking heading.
    pub time_to_check: Option<f64>,
    /// Period: time between the first and the third reversal (one full cycle).
    pub period: Option<f64>,
    /// Largest heading change on the track (rad, absolute).
    pub max_heading_change: f64,
}

/// How a zig-zag ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub enum ZigZagOutcome {
    /// At least one checking heading was reached; measures as far as the track goes.
    Completed(ZigZag),
    /// The heading never reached the first checking heading within the time limit.
    NeverReachedCheck {
        /// Largest heading change reached (rad).
        max_heading_change: f64,
        /// Time simulated (prime units).
        time: f64,
    },
}

/// Zig-zag measures from a track starting at the first rudder execute, for checking heading
/// `check` (rad, > 0) and first heading direction `direction` (±1), relative to the initial
/// heading.
pub fn zigzag_measures(
    track: &[TrackPoint],
    check: f64,
    direction: f64,
) -> Result<ZigZagOutcome, TrialError> {
    if track.len() < 2 {
        return Err(TrialError::ShortTrack { n: track.len() });
    }
    let psi0 = track[0].psi;
    let max_change = track
        .iter()
        .map(|p| (p.psi - psi0).abs())
        .fold(0.0, f64::max);
    let mut reversals = Vec::new();
    let mut overshoots = Vec::new();
    let mut extrema = Vec::new();
    let mut from = 0;
    let mut s = direction;
    // Crossing k: s (ψ − ψ0) reaches `check`; then the heading extremum while s r > 0 ends.
    while let Some((i, t)) = heading_crossing(track, from, psi0, s, check) {
        reversals.push(t);
        // The extremum: the first sign change of s·r after t.
        let mut j = i;
        let mut found = None;
        while j + 1 < track.len() {
            let (a, b) = (&track[j], &track[j + 1]);
            if b.t > t && s * a.r > 0.0 && s * b.r <= 0.0 {
                let te = bisect(a.t, b.t, |tt| {
                    s * hermite_slope(a.t, a.psi, a.r, b.t, b.psi, b.r, tt)
                });
                let pe = hermite(a.t, a.psi, a.r, b.t, b.psi, b.r, te);
                found = Some((j, te, s * (pe - psi0) - check));
                break;
            }
            j += 1;
        }
        match found {
            Some((j, te, os)) => {
                extrema.push(te);
                overshoots.push(os);
                from = j;
            }
            None => break,
        }
        s = -s;
    }
    if reversals.is_empty() {
        return Ok(ZigZagOutcome::NeverReachedCheck {
            max_heading_change: max_change,
            time: track[track.len() - 1].t - track[0].t,
        });
    }
    Ok(ZigZagOutcome::Completed(ZigZag {
        check,
        direction,
        time_to_check: Some(reversals[0] - track[0].t),
        period: (reversals.len() >= 3).then(|| reversals[2] - reversals[0]),
        reversal_times: reversals,
        overshoots,
        extremum_times: extrema,
        max_heading_change: max_change,
    }))
}

/// Options of the zig-zag trial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZigZagOptions {
    /// Rudder angle (rad, > 0); the first rudder is +delta. Default 10°.
    pub delta: f64,
    /// Checking heading (rad, > 0). Default 10°.
    pub check: f64,
    /// Number of rudder reversals to execute. Default 4.
    pub reversals: usize,
    /// Time limit (prime units). Default 200.
    pub max_time: f64,
    /// Output interval (prime units). Default 0.05.
    pub dt: f64,
}

impl Default for ZigZagOptions {
    fn default() -> Self {
        Self {
            delta: 10f64.to_radians(),
            check: 10f64.to_radians(),
            reversals: 4,
            max_time: 200.0,
            dt: 0.05,
        }
    }
}

/// Runs a zig-zag `delta`/`check` from straight running on heading 0: rudder `+delta` at t = 0;
/// each time the heading reaches the checking heading on the side it is turning to, the rudder
/// command is reversed. After the last reversal the run continues until the heading extremum
/// that follows it (or the time limit).
pub fn zigzag<const N: usize, Sys, St>(
    sys: &mut Sys,
    stepper: &mut St,
    opts: &ZigZagOptions,
) -> Result<(Vec<TrackPoint>, ZigZagOutcome, Stats), TrialError>
where
    Sys: ShipSystem<N, Steer = FixedRudder>,
    St: Stepper<N>,
{
    check_dt(opts.dt, opts.max_time)?;
    if !(opts.delta > 0.0 && opts.delta <= std::f64::consts::FRAC_PI_2) {
        return Err(TrialError::InvalidOption(format!(
            "zig-zag rudder angle {} deg must be in (0, 90] deg",
            opts.delta.to_degrees()
        )));
    }
    if opts.reversals == 0 {
        return Err(TrialError::InvalidOption(
            "a zig-zag needs at least one rudder reversal".into(),
        ));
    }
    if !(opts.check > 0.0 && opts.check < std::f64::consts::PI) {
        return Err(TrialError::InvalidOption(format!(
            "zig-zag checking heading {} deg must be in (0, 180) deg",
            opts.check.to_degrees()
        )));
    }
    let dir = turn_direction(sys.plant(), opts.delta);
    let n = (opts.max_time / opts.dt).ceil() as usize + 2 + opts.reversals;
    let mut c = Collect::new(opts.dt, n);
    sys.steering_mut().delta = opts.delta;
    let mut t = 0.0;
    let mut x = sys.state(&TrackPoint::straight(sys.plant().u0(), 0.0));
    let mut s = dir;
    for k in 0..=opts.reversals {
        // Segment k: until the heading reaches s·check (k < reversals), or, after the last
        // reversal, until the yaw rate changes sign (the heading extremum).
        c.rec.watch = Some(if k < opts.reversals {
            Watch {
                index: 5,
                level: s * opts.check,
                dir: s,
            }
        } else {
            // s has been flipped at the last reversal: s·r < 0 until the extremum.
            Watch {
                index: 2,
                level: 0.0,
                dir: s,
            }
        });
        match segment(&*sys, stepper, t, &x, opts.max_time, &mut c)? {
            Some((th, xh)) if k < opts.reversals => {
                t = th;
                x = xh;
                let d = sys.steering().delta;
                sys.steering_mut().delta = -d;
                // The point at the reversal shows the new rudder command for instant rudders.
                if let Some(last) = c.track.last_mut() {
                    *last = sys.point(th, &xh);
                }
                s = -s;
            }
            _ => break,
        }
    }
    let outcome = zigzag_measures(&c.track, opts.check, dir)?;
    Ok((c.track, outcome, c.stats))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, PI, TAU};

    /// An exact circle of radius R entered at t = 0 heading 0 (north), turning to starboard at
    /// rate w, sampled every dt.
    fn circle(radius: f64, w: f64, dt: f64, turns: f64) -> Vec<TrackPoint> {
        let n = (turns * TAU / w / dt).ceil() as usize;
        (0..=n)
            .map(|k| {
                let t = k as f64 * dt;
                let th = w * t;
                TrackPoint {
                    t,
                    u: radius * w,
                    v: 0.0,
                    r: w,
                    x: radius * th.sin(),
                    y: radius * (1.0 - th.cos()),
                    psi: th,
                    delta: 0.3,
                }
            })
            .collect()
    }

    #[test]
    fn exact_circle_measures() {
        let (r, w) = (2.5, 0.4);
        // Coarse samples (8.5 deg of heading apart): Hermite interpolation is 4th order.
        let tr = circle(r, w, 0.37, 1.6);
        let m = turning_measures(&tr, PI).unwrap();
        assert_eq!(m.direction, 1.0);
        let err = (m.advance.unwrap() - r).abs();
        assert!(err < 1e-5, "{m:?}");
        assert!((m.transfer.unwrap() - r).abs() < 1e-5);
        assert!((m.tactical_diameter.unwrap() - 2.0 * r).abs() < 1e-5);
        let fine = turning_measures(&circle(r, w, 0.185, 1.6), PI).unwrap();
        let err_fine = (fine.advance.unwrap() - r).abs();
        assert!(err_fine < err / 10.0, "order check: {err} -> {err_fine}");
        assert!((m.steady_diameter.unwrap() - 2.0 * r).abs() < 1e-12);
        assert!((m.steady_speed.unwrap() - r * w).abs() < 1e-12);
        assert!((m.steady_yaw_rate.unwrap() - w).abs() < 1e-12);
        assert!(m.steady_drift.unwrap().abs() < 1e-15);
        // Mirror image: a port turn gives the same positive measures.
        let port: Vec<TrackPoint> = tr
            .iter()
            .map(|p| TrackPoint {
                y: -p.y,
                psi: -p.psi,
                r: -p.r,
                ..*p
            })
            .collect();
        let mp = turning_measures(&port, PI).unwrap();
        assert_eq!(mp.direction, -1.0);
        assert!((mp.transfer.unwrap() - r).abs() < 1e-5);
        assert!((mp.tactical_diameter.unwrap() - 2.0 * r).abs() < 1e-5);
    }

    #[test]
    fn rotated_and_shifted_circle() {
        // Start on heading 30 deg from (5, -3): measures are relative to the initial course.
        let (r, w) = (1.5, 0.7);
        let p0 = 30f64.to_radians();
        let (sn, cs) = p0.sin_cos();
        let tr: Vec<TrackPoint> = circle(r, w, 0.05, 1.2)
            .into_iter()
            .map(|p| TrackPoint {
                x: 5.0 + p.x * cs - p.y * sn,
                y: -3.0 + p.x * sn + p.y * cs,
                psi: p.psi + p0,
                ..p
            })
            .collect();
        let m = turning_measures(&tr, 2.0 * PI).unwrap();
        assert!((m.advance.unwrap() - r).abs() < 1e-8);
        assert!((m.tactical_diameter.unwrap() - 2.0 * r).abs() < 1e-8);
        // 432 deg in all: less than a quarter turn of steady track after 360 deg, so no steady
        // measures.
        assert!(m.steady_diameter.is_none());
    }

    #[test]
    fn short_turn_reports_missing_measures() {
        let tr = circle(1.0, 0.5, 0.1, 0.2); // 72 deg only
        let m = turning_measures(&tr, TAU).unwrap();
        assert!(m.advance.is_none() && m.tactical_diameter.is_none());
        assert!((m.max_heading_change - 0.2 * TAU).abs() < 0.06);
    }

    #[test]
    fn circle_fit_exact() {
        let pts: Vec<(f64, f64)> = (0..7)
            .map(|k| {
                let a = 0.4 * k as f64;
                (3.0 + 2.0 * a.cos(), -1.0 + 2.0 * a.sin())
            })
            .collect();
        let (cx, cy, r) = fit_circle(&pts).unwrap();
        assert!((cx - 3.0).abs() < 1e-12 && (cy + 1.0).abs() < 1e-12 && (r - 2.0).abs() < 1e-12);
    }

    /// A synthetic zig-zag heading ψ(t) = A sin(ω t) with a check at c < A: crossings at
    /// asin(c/A)/ω + kπ/ω (alternating), extrema A at π/(2ω) + kπ/ω.
    fn sine(a: f64, w: f64, dt: f64, tmax: f64) -> Vec<TrackPoint> {
        let n = (tmax / dt) as usize;
        (0..=n)
            .map(|k| {
                let t = k as f64 * dt;
                TrackPoint {
                    t,
                    u: 1.0,
                    psi: a * (w * t).sin(),
                    r: a * w * (w * t).cos(),
                    ..TrackPoint::default()
                }
            })
            .collect()
    }

    #[test]
    fn zigzag_measures_of_a_sine() {
        let (a, w, c) = (0.3, 0.5, 0.1);
        let tr = sine(a, w, 0.1, 30.0);
        let ZigZagOutcome::Completed(z) = zigzag_measures(&tr, c, 1.0).unwrap() else {
            panic!("not completed");
        };
        let t1 = (c / a).asin() / w;
        assert!((z.time_to_check.unwrap() - t1).abs() < 1e-6, "{z:?}");
        assert!((z.reversal_times[1] - (t1 + PI / w)).abs() < 1e-6);
        assert!((z.period.unwrap() - TAU / w).abs() < 1e-6);
        for (k, os) in z.overshoots.iter().enumerate() {
            assert!((os - (a - c)).abs() < 1e-6, "overshoot {k}: {os}");
            assert!((z.extremum_times[k] - (FRAC_PI_2 + k as f64 * PI) / w).abs() < 1e-5);
        }
        // Extrema at 3.1, 9.4, 15.7, 22.0, 28.3 within the 30 time units.
        assert_eq!(z.overshoots.len(), 5);
    }

    #[test]
    fn zigzag_that_never_checks_is_an_outcome() {
        let tr = sine(0.05, 0.5, 0.1, 30.0);
        match zigzag_measures(&tr, 0.1, 1.0).unwrap() {
            ZigZagOutcome::NeverReachedCheck {
                max_heading_change,
                time,
            } => {
                assert!((max_heading_change - 0.05).abs() < 1e-3);
                assert!((time - 30.0).abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
    }
}
