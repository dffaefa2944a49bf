//! The reduced yaw model (Eq 15) against the full Abkowitz model under the same autopilot and
//! the same wave: the paper's "conditional equivalence", quantified.
//!
//! # Putting the same wave into both models
//! The full model receives the wave as a yaw moment `N_w cos(Ω t)` (prime system). Eliminating
//! the sway from the linear sway-yaw equations `M ẋ + N x = b δ + e_yaw N_w` — the elimination
//! that gives Nomoto's model — yields
//!
//! ```text
//! T1 T2 r̈ + (T1 + T2) ṙ + r = K (δ + T3 δ̇) + (N11 N_w + M11 Ṅ_w) / det N ,
//! ```
//!
//! so in Eq 15 (Nomoto's model divided by `T1 T2`, with `det N · T1 T2 = det M`) the same wave is
//! `f cos(Ω t + φ)` with
//!
//! ```text
//! f = N_w √(N11² + (M11 Ω)²) / det M ,    φ = atan2(M11 Ω, N11) ,
//! ```
//!
//! where `M11 = m − Y_v̇`, `N11 = −Y_v`. The comparison is parametrised by Eq 15's amplitude `f`
//! (the paper's wave amplitude); the moment `N_w` applied to the full model follows from it, and
//! the reduced model is integrated in the shifted time `t' = t + φ/Ω` so that its forcing
//! `f cos(Ω t')` is in phase. The reduced model starts from `r = 0` with the full model's `ṙ(0)`.
//! With the linear ship, `H(r) = r/K` and the corrected T3 the two yaw rates then coincide
//! exactly (a test); every difference is due to the nonlinearity (H(r) against the Abkowitz
//! terms) or to the paper's conventions (its T3 sign, ERRATA 5).
//!
//! The full model runs with an instantaneous, unlimited rudder and the paper's PD law on the
//! yaw rate ([`YawRatePd`]) — the assumptions of the reduction.
//!
//! # Lyapunov exponents of both models
//! With [`CompareOptions::lyapunov`], each amplitude also gets the Lyapunov spectrum of the full
//! ship in its own state `[u, v, r]` ([`YawRateLoop`], three exponents) and of Eq 15 (two),
//! each by RK4 of the variational equations with the comparison's step over the same window
//! (the transient aligns the frame, the rest is averaged), from the same starting states as
//! the time series; the reduced model in its shifted time. Both in per prime time unit. The
//! QR count per wave period is at least `[lyapunov] qr_per_period` and large enough for the
//! stiffest mode at the start ([`crate::lyapunov::qr_per_period_for`]): the ship's sway-yaw
//! loop has a mode some 20 times faster than the wave.

use super::closed_loop::YawRateLoop;
use super::model::{Abkowitz, WaveMoment};
use super::steering::{InstantRudder, ShipSystem, TrackPoint, YawRatePd};
use super::trials::{Recorder, TrialError, simulate};
use crate::integrate::{DriveOptions, OdeSystem, Rk4, State, Stats, Stepper, integrate};
use crate::lyapunov::{
    Linearised, LyapunovError, LyapunovOptions, Spectrum, qr_per_period_for, spectrum,
};
use crate::models::ReducedYaw;
use crate::ship::{
    Autopilot, Chain, ChainError, ChainOptions, ManeuveringCurve, Ship, T3Convention,
};
use serde::Serialize;

/// Why a comparison cannot be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompareError {
    /// The parameter chain failed (Nomoto constants or the reduction).
    #[error("parameter chain: {0}")]
    Chain(#[from] ChainError),
    /// A time integration failed.
    #[error("{0}")]
    Trial(#[from] TrialError),
    /// An option is out of range.
    #[error("{0}")]
    InvalidOption(String),
    /// The Lyapunov exponents could not be computed.
    #[error("Lyapunov exponents of the {model} model at f = {f}: {source}")]
    Lyapunov {
        /// `"full"` or `"reduced"`.
        model: &'static str,
        /// The amplitude.
        f: f64,
        /// Why.
        source: LyapunovError,
    },
}

/// The Lyapunov spectra of [`compare`] (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompareLyapunov {
    /// QR interval and blocks.
    pub options: LyapunovOptions,
    /// The RK4 step of the variational equations (prime units).
    pub step: f64,
}

/// The exponents of both models at one amplitude, largest first, per prime time unit, with
/// their standard errors.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RowExponents {
    /// The full ship's three exponents (`[u, v, r]`).
    pub full: [f64; 3],
    /// Their standard errors.
    pub full_stderr: [f64; 3],
    /// Eq 15's two exponents.
    pub reduced: [f64; 2],
    /// Their standard errors.
    pub reduced_stderr: [f64; 2],
}

/// Options of [`compare`].
#[derive(Debug, Clone, PartialEq)]
pub struct CompareOptions {
    /// The PD autopilot (gains and sign convention), shared by both models.
    pub autopilot: Autopilot,
    /// H(r) of the reduced model.
    pub curve: ManeuveringCurve,
    /// Sign of T3 in the reduced model. Default [`T3Convention::Corrected`], the physical zero
    /// that the full model has.
    pub t3: T3Convention,
    /// Wave frequency Ω̄ in radians per prime time unit.
    pub omega: f64,
    /// Eq 15 wave amplitudes f to compare at.
    pub amplitudes: Vec<f64>,
    /// Simulated time (prime units).
    pub duration: f64,
    /// Initial time left out of the statistics (prime units).
    pub transient: f64,
    /// Sample interval (prime units).
    pub dt: f64,
    /// The Lyapunov spectra of both models, when wanted.
    pub lyapunov: Option<CompareLyapunov>,
}

/// The yaw-rate difference at one wave amplitude (prime units; deg/s via [`super::Units`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct CompareRow {
    /// Eq 15 amplitude f.
    pub f: f64,
    /// The yaw-moment amplitude N_w applied to the full model.
    pub wave_moment: f64,
    /// RMS of `r_full − r_reduced` after the transient.
    pub rms_diff: f64,
    /// Largest |r_full − r_reduced| after the transient.
    pub peak_diff: f64,
    /// RMS of r_full after the transient.
    pub rms_full: f64,
    /// RMS of r_reduced after the transient.
    pub rms_reduced: f64,
    /// Largest |r_full| after the transient.
    pub peak_full: f64,
    /// Largest |r_reduced| after the transient.
    pub peak_reduced: f64,
    /// Largest |δ| of the full model's rudder after the transient (rad).
    pub peak_rudder: f64,
    /// Both models' Lyapunov exponents ([`CompareOptions::lyapunov`]).
    pub lyapunov: Option<RowExponents>,
}

/// Time series of both models at one amplitude, on the common time grid.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CompareSeries {
    /// Eq 15 amplitude f.
    pub f: f64,
    /// Times (prime units, full model's clock).
    pub t: Vec<f64>,
    /// Full model's yaw rate.
    pub r_full: Vec<f64>,
    /// Reduced model's yaw rate.
    pub r_reduced: Vec<f64>,
    /// Full model's rudder angle (rad).
    pub delta_full: Vec<f64>,
}

/// The whole comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// One row per amplitude, in the order given.
    pub rows: Vec<CompareRow>,
    /// One series per amplitude, in the same order.
    pub series: Vec<CompareSeries>,
    /// The wave frequency Ω̄ (rad per prime time unit).
    pub omega: f64,
    /// `N_w / f`.
    pub moment_per_f: f64,
    /// Phase lead φ of the wave in Eq 15 (rad).
    pub phase: f64,
    /// The parameter chain used by the reduced model.
    pub chain: Chain,
    /// Work of all integrations.
    pub stats: Stats,
}

/// Runs both models at every amplitude. `full` and `reduced` are the steppers (e.g. RK4 with
/// the same step).
pub fn compare<S6: Stepper<6>, S2: Stepper<2>>(
    ship: &Ship,
    plant: &Abkowitz,
    opts: &CompareOptions,
    full: &mut S6,
    reduced: &mut S2,
) -> Result<Comparison, CompareError> {
    if !(opts.omega.is_finite() && opts.omega > 0.0) {
        return Err(CompareError::InvalidOption(format!(
            "wave frequency omega = {} must be finite and > 0",
            opts.omega
        )));
    }
    if !(opts.transient >= 0.0 && opts.transient < opts.duration) {
        return Err(CompareError::InvalidOption(format!(
            "transient = {} must be in [0, duration = {})",
            opts.transient, opts.duration
        )));
    }
    if opts.amplitudes.is_empty() || opts.amplitudes.iter().any(|f| !f.is_finite()) {
        return Err(CompareError::InvalidOption(
            "wave amplitudes must be a non-empty list of finite numbers".into(),
        ));
    }
    let chain = Chain::new(
        ship,
        &opts.autopilot,
        &opts.curve,
        &ChainOptions { t3: opts.t3 },
    )?;
    let (m, n) = (chain.nomoto.M, chain.nomoto.N);
    let w = opts.omega;
    let gain = (n[(0, 0)].powi(2) + (m[(0, 0)] * w).powi(2)).sqrt() / m.determinant();
    let moment_per_f = 1.0 / gain;
    let phase = (m[(0, 0)] * w).atan2(n[(0, 0)]);
    let shift = phase / w;
    let mut rows = Vec::with_capacity(opts.amplitudes.len());
    let mut series = Vec::with_capacity(opts.amplitudes.len());
    let mut stats = Stats::default();
    for &f in &opts.amplitudes {
        let nw = f * moment_per_f;
        let p = plant.with_wave(WaveMoment {
            amplitude: nw,
            omega: w,
        });
        let sys = InstantRudder::new(
            p,
            YawRatePd {
                autopilot: opts.autopilot,
            },
        );
        let start = TrackPoint::straight(p.u0(), 0.0);
        let (track, st) = simulate(&sys, full, &start, opts.duration, opts.dt)?;
        stats.add(&st);
        let x0 = sys.state(&start);
        let rdot0 = sys.rhs(0.0, &x0)[2];
        let red = ReducedYaw::new(&chain.reduced, f, w);
        let mut rec = Recorder::<2>::new(shift, opts.dt, track.len() + 1);
        let (_, st) = integrate(
            &red,
            reduced,
            shift,
            &State::<2>::new(0.0, rdot0),
            shift + opts.duration,
            &mut rec,
            &DriveOptions::default(),
        )
        .map_err(TrialError::from)?;
        stats.add(&st);
        let k = track.len().min(rec.samples.len());
        let mut s = CompareSeries {
            f,
            t: Vec::with_capacity(k),
            r_full: Vec::with_capacity(k),
            r_reduced: Vec::with_capacity(k),
            delta_full: Vec::with_capacity(k),
        };
        let (mut sd, mut sf, mut sr) = (0.0, 0.0, 0.0);
        let (mut pd, mut pf, mut pr, mut pdelta) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        let mut count = 0usize;
        for (tp, (_, xr)) in track.iter().zip(rec.samples.iter()) {
            let rr = xr[0];
            s.t.push(tp.t);
            s.r_full.push(tp.r);
            s.r_reduced.push(rr);
            s.delta_full.push(tp.delta);
            if tp.t >= opts.transient {
                let e = tp.r - rr;
                sd += e * e;
                sf += tp.r * tp.r;
                sr += rr * rr;
                pd = pd.max(e.abs());
                pf = pf.max(tp.r.abs());
                pr = pr.max(rr.abs());
                pdelta = pdelta.max(tp.delta.abs());
                count += 1;
            }
        }
        let c = count.max(1) as f64;
        let lyapunov = match &opts.lyapunov {
            None => None,
            Some(l) => {
                let full = YawRateLoop::new(p, opts.autopilot);
                let x3 = State::<3>::new(x0[0], x0[1], x0[2]);
                let sf = exponents_of::<_, 3, 12>(&full, &x3, opts, l, w).map_err(|source| {
                    CompareError::Lyapunov {
                        model: "full",
                        f,
                        source,
                    }
                })?;
                let shifted = Shifted {
                    sys: red,
                    t0: shift,
                };
                let sr =
                    exponents_of::<_, 2, 6>(&shifted, &State::<2>::new(0.0, rdot0), opts, l, w)
                        .map_err(|source| CompareError::Lyapunov {
                            model: "reduced",
                            f,
                            source,
                        })?;
                stats.add(&sf.stats);
                stats.add(&sr.stats);
                Some(RowExponents {
                    full: sf.exponents,
                    full_stderr: sf.stderr,
                    reduced: sr.exponents,
                    reduced_stderr: sr.stderr,
                })
            }
        };
        rows.push(CompareRow {
            f,
            wave_moment: nw,
            rms_diff: (sd / c).sqrt(),
            peak_diff: pd,
            rms_full: (sf / c).sqrt(),
            rms_reduced: (sr / c).sqrt(),
            peak_full: pf,
            peak_reduced: pr,
            peak_rudder: pdelta,
            lyapunov,
        });
        series.push(s);
    }
    Ok(Comparison {
        rows,
        series,
        omega: w,
        moment_per_f,
        phase,
        chain,
        stats,
    })
}

/// A system seen from the time origin `t0`: `x'(t) = f(t + t0, x)`.
struct Shifted<S> {
    sys: S,
    t0: f64,
}

impl<S: OdeSystem<N>, const N: usize> OdeSystem<N> for Shifted<S> {
    fn rhs(&self, t: f64, x: &State<N>) -> State<N> {
        self.sys.rhs(t + self.t0, x)
    }
}

impl<S: Linearised<N>, const N: usize> Linearised<N> for Shifted<S> {
    fn jacobian(&self, t: f64, x: &State<N>) -> nalgebra::SMatrix<f64, N, N> {
        self.sys.jacobian(t + self.t0, x)
    }
    fn constant_divergence(&self) -> Option<f64> {
        self.sys.constant_divergence()
    }
}

/// The spectrum of `sys` from `x0` over the comparison's window: whole wave periods, the
/// transient's to align the frame, the rest averaged.
fn exponents_of<S, const N: usize, const M: usize>(
    sys: &S,
    x0: &State<N>,
    opts: &CompareOptions,
    l: &CompareLyapunov,
    w: f64,
) -> Result<Spectrum<N>, LyapunovError>
where
    S: Linearised<N>,
{
    let period = std::f64::consts::TAU / w;
    let transient = (opts.transient / period).round() as u64;
    let total = (opts.duration / period).round() as u64;
    let mut st = Rk4::<M>::new(l.step)?;
    // The ship's fast modes need more QRs per wave period than Eq 17 ([`qr_per_period_for`]).
    let options = LyapunovOptions {
        qr_per_period: qr_per_period_for(&sys.jacobian(0.0, x0), period, l.options.qr_per_period),
        ..l.options
    };
    spectrum::<S, Rk4<M>, N, M>(
        sys,
        &mut st,
        x0,
        period,
        transient,
        total.saturating_sub(transient).max(1),
        &options,
        &DriveOptions::default(),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::abkowitz::model::{SurgeMode, linear_part};
    use crate::abkowitz::presets::container_paper;
    use crate::integrate::Rk4;
    use crate::ship::{Nomoto, PdLaw};

    #[test]
    fn linear_ship_with_linear_h_is_equivalent() {
        let mut ship = container_paper();
        ship.coefficients = linear_part(&ship.coefficients);
        let plant = Abkowitz::new(&ship, SurgeMode::Frozen).unwrap();
        let k = Nomoto::from_ship(&ship, T3Convention::Corrected).unwrap().K;
        let opts = CompareOptions {
            autopilot: Autopilot {
                kp: 1.9,
                kd: 0.1986,
                law: PdLaw::Paper,
            },
            // H(r) = r/K; Eq 16's rescaling needs c != 0, a negligible cubic is used.
            curve: ManeuveringCurve {
                a: 1.0 / k,
                b: 0.0,
                c: 1e-12,
                d: 0.0,
            },
            t3: T3Convention::Corrected,
            omega: 2.0,
            amplitudes: vec![0.1, 1.0],
            duration: 20.0,
            transient: 0.0,
            dt: 0.1,
            lyapunov: None,
        };
        let mut f6 = Rk4::<6>::new(0.005).unwrap();
        let mut f2 = Rk4::<2>::new(0.005).unwrap();
        let c = compare(&ship, &plant, &opts, &mut f6, &mut f2).unwrap();
        for row in &c.rows {
            assert!(row.rms_full > 1e-3 * row.f, "{row:?}");
            assert!(row.peak_diff < 1e-7 * row.peak_full, "{row:?}");
        }
        assert!(c.rows.iter().all(|r| r.lyapunov.is_none()));
        // Linear and equivalent: the full ship's exponents are the frozen surge's 0 and Eq 15's
        // two (the real parts of the same closed-loop poles), to the finite-time estimate's
        // ln(cond)/t over 40 periods.
        let lo = CompareOptions {
            amplitudes: vec![0.5],
            duration: 50.0 * std::f64::consts::PI,
            transient: 10.0 * std::f64::consts::PI,
            lyapunov: Some(CompareLyapunov {
                options: LyapunovOptions {
                    qr_per_period: 1,
                    blocks: 4,
                    align_periods: None,
                },
                step: 0.005,
            }),
            ..opts.clone()
        };
        let cl = compare(&ship, &plant, &lo, &mut f6, &mut f2).unwrap();
        let e = cl.rows[0].lyapunov.unwrap();
        assert!(e.full[0].abs() <= 1e-9, "{e:?}");
        for j in 0..2 {
            let tol = 0.02 * e.reduced[j].abs() + 1e-3;
            assert!((e.full[j + 1] - e.reduced[j]).abs() <= tol, "{e:?}");
        }
        assert!(
            e.reduced[0] < 0.0 && e.reduced[1] < 5.0 * e.reduced[0],
            "{e:?}"
        );
        // Linear: the response scales with f.
        let ratio = c.rows[1].rms_full / c.rows[0].rms_full;
        assert!((ratio - 10.0).abs() < 1e-9, "{ratio}");
        // The paper's T3 sign breaks the equivalence even for the linear ship.
        let mut o = opts.clone();
        o.t3 = T3Convention::Paper;
        let c = compare(&ship, &plant, &o, &mut f6, &mut f2).unwrap();
        assert!(
            c.rows[0].rms_diff > 0.1 * c.rows[0].rms_full,
            "{:?}",
            c.rows[0]
        );
    }
}
