//! Lyapunov exponents of the forced models by their variational equations (Benettin, Galgani,
//! Giorgilli & Strelcyn 1980; Shimada & Nagashima 1979).
//!
//! A model `x' = f(t, x)` in `N` dimensions is integrated together with `N` tangent vectors,
//! the columns of `Q`, under its linearisation `Q' = J(t, x) Q` ([`Variational`], an
//! [`OdeSystem`] of `N (N + 1)` components, so that every method of [`crate::integrate`] runs
//! it). The tangent vectors grow and turn towards the most expanding direction; to keep them
//! finite and independent they are re-orthonormalised by a QR decomposition (modified
//! Gram–Schmidt) `Q = Q' R` at fixed phases of the forcing, and `ln r_jj` is the stretching of
//! the `j`-th direction over the interval. The exponents are the time averages
//! `λ_j = (1/t) Σ ln r_jj` over the recorded window.
//!
//! # QR interval
//! Re-orthonormalisation happens `qr_per_period` times per forcing period, at the end of the first
//! step that ends at or after each of the equally spaced phases `k T / qr_per_period` (every
//! period end is a step end, since the drivers stop there for the Poincaré points; between, the
//! QR does not touch the step sequence, so the trajectory is the one the plain run takes).
//! Between two QRs a tangent vector grows by at most `exp(‖J‖ τ)` and two of them separate in
//! angle by at most `exp((λ1 − λ2) τ)`, `τ = T / qr_per_period`; for Eq 17 on the paper's
//! range (`‖J‖ ≲ 15`, `(λ1 − λ2) T ≲ 10`) one QR per period keeps both far from overflow
//! and from collapse (a loss of at most ~4 of 16 digits in the second vector), so the default
//! is 1. A QR whose `r_jj` is zero, not finite or below `1e-8` of the column's norm before
//! its projections were removed fails the run
//! ([`LyapunovError::TangentCollapse`]), as does a tangent vector that is not finite
//! ([`LyapunovError::TangentOverflow`]): raise `qr_per_period` then.
//!
//! # Diagnostics
//! For Eq 17 the divergence of the flow is `tr J = −γ`, so `Σ λ_j = −γ` exactly; the sum is
//! computed from the two `ln r_jj` independently, so `lambda_sum + gamma` measures the error
//! of the tangent integration. The standard error of each exponent comes from `blocks` equal
//! blocks of the recorded window: `s / sqrt(blocks)`, `s` the sample standard deviation of the
//! block averages.

use crate::integrate::{DriveOptions, IntegrationError, OdeSystem, State, Stats, Stepper};
use nalgebra::SMatrix;

/// A system with its Jacobian `∂f/∂x`.
pub trait Linearised<const N: usize>: OdeSystem<N> {
    /// `∂f/∂x` at `(t, x)`.
    fn jacobian(&self, t: f64, x: &State<N>) -> SMatrix<f64, N, N>;

    /// The divergence `tr J` when it is the same everywhere (`−γ` for Eq 17), so that
    /// `Σ λ_j − tr J` checks a computed spectrum; `None` otherwise.
    fn constant_divergence(&self) -> Option<f64> {
        None
    }
}

impl<const N: usize, T: Linearised<N> + ?Sized> Linearised<N> for &T {
    #[inline(always)]
    fn jacobian(&self, t: f64, x: &State<N>) -> SMatrix<f64, N, N> {
        (**self).jacobian(t, x)
    }
    fn constant_divergence(&self) -> Option<f64> {
        (**self).constant_divergence()
    }
}

/// The two exponents of a forced 2-D model at one sweep point (per unit of its time).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exponents {
    /// `λ1`, `λ2`.
    pub lambda: [f64; 2],
    /// Their standard errors.
    pub stderr: [f64; 2],
    /// `λ1 + λ2 − tr J` when the divergence is constant (`λ1 + λ2 + γ` for Eq 17), else NaN.
    pub sum_error: f64,
}

impl Exponents {
    /// The summary of a 2-D spectrum of a model with divergence `div` (if constant).
    pub fn of(s: &Spectrum<2>, div: Option<f64>) -> Self {
        Self {
            lambda: s.exponents,
            stderr: s.stderr,
            sum_error: div.map_or(f64::NAN, |d| s.sum() - d),
        }
    }
}

/// What a point's motion is, from its period and its largest exponent.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Regime {
    /// A period was found (and `λ1` is not significantly positive).
    Periodic,
    /// No period up to `p_max`, `λ1` zero within [`ZERO_SIGMAS`] standard errors (+
    /// [`LAMBDA_FLOOR`]) and split from `λ2` (see [`Regime::classify`]).
    QuasiPeriodic,
    /// `λ1 > ZERO_SIGMAS · stderr + LAMBDA_FLOOR`.
    Chaotic,
    /// The trajectory diverged.
    Diverged,
    /// The point failed otherwise.
    Failed,
    /// Neither: no period and `λ1 < 0` (a transient longer than the run, a period above `p_max`),
    /// a period with a significantly positive `λ1`, or no exponent computed and no period.
    Undecided,
}

/// Standard errors by which `λ1` must exceed 0 for a chaotic point (and within which it counts
/// as zero).
pub const ZERO_SIGMAS: f64 = 3.0;
/// An absolute floor added to the chaos threshold, per unit time (so that an exactly
/// reproducible run with a vanishing standard error is not called chaotic by rounding).
pub const LAMBDA_FLOOR: f64 = 1e-4;

impl Regime {
    /// The regime of a point with `period` (`None`: not periodic) and exponents (if computed).
    /// With `band = ZERO_SIGMAS · stderr(λ1) + LAMBDA_FLOOR`: a periodic point whose `λ1 ≤ band`
    /// is `periodic`; a point without a period is `chaotic` when `λ1 > band` and
    /// `quasi-periodic` when `|λ1| ≤ band` and `λ1` is clearly above the mean `(λ1 + λ2)/2`
    /// (`λ1 − (λ1 + λ2)/2 > band`: on a torus `λ1 = 0`, `λ2 = −γ`, whereas a slowly converging
    /// focus has `λ1 ≈ λ2 ≈ −γ/2` with a large finite-time scatter); everything else is
    /// `undecided`.
    pub fn classify(period: Option<usize>, exps: Option<&Exponents>) -> Self {
        let Some(e) = exps else {
            return if period.is_some() {
                Regime::Periodic
            } else {
                Regime::Undecided
            };
        };
        let (l1, se) = (e.lambda[0], e.stderr[0]);
        let band = ZERO_SIGMAS * se + LAMBDA_FLOOR;
        let split = l1 - 0.5 * (e.lambda[0] + e.lambda[1]);
        match period {
            Some(_) if l1 <= band => Regime::Periodic,
            Some(_) => Regime::Undecided,
            None if l1 > band => Regime::Chaotic,
            None if l1.abs() <= band && split > band => Regime::QuasiPeriodic,
            None => Regime::Undecided,
        }
    }

    /// The name in tables.
    pub fn name(self) -> &'static str {
        match self {
            Regime::Periodic => "periodic",
            Regime::QuasiPeriodic => "quasi-periodic",
            Regime::Chaotic => "chaotic",
            Regime::Diverged => "diverged",
            Regime::Failed => "failed",
            Regime::Undecided => "undecided",
        }
    }
}

/// A system and its variational equations: the state is `[x; q_1; ...; q_N]` (`M = N (N + 1)`
/// components), `x' = f(t, x)`, `q_j' = J(t, x) q_j`.
#[derive(Debug, Clone, Copy)]
pub struct Variational<S, const N: usize, const M: usize> {
    sys: S,
}

impl<S: Linearised<N>, const N: usize, const M: usize> Variational<S, N, M> {
    /// The variational system of `sys`. Panics unless `M = N (N + 1)` (a programming error,
    /// caught by every test that builds one).
    pub fn new(sys: S) -> Self {
        assert_eq!(M, N * (N + 1), "Variational<N, M> needs M = N (N + 1)");
        Self { sys }
    }

    /// The model.
    pub fn system(&self) -> &S {
        &self.sys
    }

    /// `[x; q_1; ...; q_N]` from the state and the tangent frame (columns).
    pub fn pack(x: &State<N>, q: &SMatrix<f64, N, N>) -> State<M> {
        let mut z = State::<M>::zeros();
        for i in 0..N {
            z[i] = x[i];
        }
        for j in 0..N {
            for i in 0..N {
                z[N + j * N + i] = q[(i, j)];
            }
        }
        z
    }

    /// The state part of `z`.
    pub fn state(z: &State<M>) -> State<N> {
        State::<N>::from_fn(|i, _| z[i])
    }

    /// The tangent frame of `z` (columns `q_j`).
    pub fn frame(z: &State<M>) -> SMatrix<f64, N, N> {
        SMatrix::<f64, N, N>::from_fn(|i, j| z[N + j * N + i])
    }
}

impl<S: Linearised<N>, const N: usize, const M: usize> OdeSystem<M> for Variational<S, N, M> {
    #[inline]
    fn rhs(&self, t: f64, z: &State<M>) -> State<M> {
        self.rhs_with_time_term(t, self.sys.time_term(t), z)
    }
    #[inline(always)]
    fn time_term(&self, t: f64) -> f64 {
        self.sys.time_term(t)
    }
    #[inline]
    fn rhs_with_time_term(&self, t: f64, term: f64, z: &State<M>) -> State<M> {
        let x = Self::state(z);
        let f = self.sys.rhs_with_time_term(t, term, &x);
        let jac = self.sys.jacobian(t, &x);
        let mut out = State::<M>::zeros();
        for i in 0..N {
            out[i] = f[i];
        }
        for j in 0..N {
            let base = N + j * N;
            for i in 0..N {
                let mut s = 0.0;
                for k in 0..N {
                    s += jac[(i, k)] * z[base + k];
                }
                out[base + i] = s;
            }
        }
        out
    }
}

/// Options of [`spectrum`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LyapunovOptions {
    /// Re-orthonormalisations per forcing period (at least 1). Default 1.
    pub qr_per_period: u32,
    /// Blocks of the recorded window for the standard errors (at least 2). Default 10.
    pub blocks: u32,
    /// Forcing periods before the recorded window at which the tangent frame starts, as the
    /// identity, to align ([`LyapunovOptions::frame_start`]); `None` (the default): at `t = 0`,
    /// aligning over the whole transient.
    pub align_periods: Option<u64>,
}

impl LyapunovOptions {
    /// The completed forcing periods at which the tangent frame starts as the identity, for a
    /// run with `transient` transient periods: `transient − align_periods` (at least 0), or 0.
    /// Before it the trajectory runs alone (the SIMD RK4 kernel skips the tangent work), so a
    /// short alignment makes the exponents cheap: the frame's first column aligns with the most
    /// expanding direction at the rate `λ1 − λ2`, within a few periods here.
    pub fn frame_start(&self, transient: u64) -> u64 {
        self.align_periods
            .map_or(0, |a| transient.saturating_sub(a))
    }
}

impl Default for LyapunovOptions {
    fn default() -> Self {
        Self {
            qr_per_period: 1,
            blocks: 10,
            align_periods: None,
        }
    }
}

/// Smallest `r_jj / |v_j|` of a QR (`v_j` the column before its projections are removed)
/// before the frame counts as collapsed: at least 8 of the 16 digits of that direction lost.
pub const COLLAPSE: f64 = 1e-8;

/// Why Lyapunov exponents could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LyapunovError {
    /// An option is out of range (checked before any work).
    #[error("{0}")]
    InvalidOption(String),
    /// The trajectory's integration failed.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// A tangent vector became infinite or NaN (a diverging linearisation).
    #[error(
        "tangent vectors overflowed at t = {t} (the trajectory's linearisation diverges); raise \
         qr_per_period or check the model"
    )]
    TangentOverflow {
        /// Time of the step.
        t: f64,
    },
    /// Two tangent vectors became dependent (a QR diagonal below [`COLLAPSE`] relative).
    #[error(
        "tangent vectors collapsed at t = {t} (r_{j}{j} / |v_{j}| = {r:e}): raise qr_per_period \
         so that the frame is re-orthonormalised more often"
    )]
    TangentCollapse {
        /// Time of the QR.
        t: f64,
        /// Index (1-based) of the collapsed direction.
        j: usize,
        /// The diagonal entry relative to the column's norm.
        r: f64,
    },
}

/// The Lyapunov spectrum of one run, per unit of the model's time.
#[derive(Debug, Clone, PartialEq)]
pub struct Spectrum<const N: usize> {
    /// `λ_1 ≥ ... ≥ λ_N` as they come out of the QR (the order of the Gram–Schmidt columns,
    /// which is descending once the frame has aligned; not re-sorted).
    pub exponents: [f64; N],
    /// Standard errors from block averages.
    pub stderr: [f64; N],
    /// The running estimates at every recorded period end: `(t, [λ_j])`, `t` in model time.
    pub running: Vec<(f64, [f64; N])>,
    /// Length of the averaging window (model time).
    pub window: f64,
    /// The trajectory's state at the end.
    pub final_state: State<N>,
    /// Work of the variational integration.
    pub stats: Stats,
}

impl<const N: usize> Spectrum<N> {
    /// `Σ λ_j`.
    pub fn sum(&self) -> f64 {
        self.exponents.iter().sum()
    }
}

/// Checks the options against the recorded window; `record` periods are averaged over.
pub fn validate(opts: &LyapunovOptions, record: u64) -> Result<(), LyapunovError> {
    if opts.qr_per_period == 0 {
        return Err(LyapunovError::InvalidOption(
            "qr_per_period = 0: at least one re-orthonormalisation per forcing period is needed"
                .into(),
        ));
    }
    if opts.blocks < 2 {
        return Err(LyapunovError::InvalidOption(format!(
            "blocks = {}: at least 2 blocks are needed for a standard error",
            opts.blocks
        )));
    }
    if record < opts.blocks as u64 {
        return Err(LyapunovError::InvalidOption(format!(
            "record_periods = {record} is too short to estimate Lyapunov exponents: at least \
             {} recorded periods (one per block) are needed",
            opts.blocks
        )));
    }
    Ok(())
}

/// Modified Gram–Schmidt of the columns of `q` in place; returns `ln r_jj`, or the index and
/// relative size `r_jj / |v_j|` of the first collapsed one.
pub fn orthonormalise<const N: usize>(
    q: &mut SMatrix<f64, N, N>,
) -> Result<[f64; N], (usize, f64)> {
    let mut logs = [0.0; N];
    for j in 0..N {
        let mut before = 0.0;
        for k in 0..N {
            before += q[(k, j)] * q[(k, j)];
        }
        for i in 0..j {
            let mut r = 0.0;
            for k in 0..N {
                r += q[(k, i)] * q[(k, j)];
            }
            for k in 0..N {
                q[(k, j)] -= r * q[(k, i)];
            }
        }
        let mut n2 = 0.0;
        for k in 0..N {
            n2 += q[(k, j)] * q[(k, j)];
        }
        let r = n2.sqrt();
        if !(r.is_finite() && r > 0.0 && r > COLLAPSE * before.sqrt()) {
            return Err((j + 1, r / before.sqrt()));
        }
        for k in 0..N {
            q[(k, j)] /= r;
        }
        logs[j] = r.ln();
    }
    Ok(logs)
}

/// The exponents and their standard errors from the stretchings `ln r_jj` of each recorded
/// period (`logs[k]` for period `k`, each of length `period`): `λ_j = Σ_k logs[k][j] / (n T)`,
/// and the standard error from `blocks` contiguous blocks of periods (block `b` holds the
/// periods `k` with `⌊k · blocks / n⌋ = b`): `s / sqrt(blocks)`, `s` the sample standard
/// deviation of the block averages. The one estimator of every path (scalar and SIMD), so
/// that they agree to rounding. Needs `logs.len() ≥ blocks ≥ 2`.
pub fn estimate<const N: usize>(
    logs: &[[f64; N]],
    period: f64,
    blocks: u32,
) -> ([f64; N], [f64; N]) {
    let n = logs.len();
    let nb = blocks as usize;
    let mut sums = [0.0; N];
    let mut block = vec![([0.0; N], 0usize); nb];
    for (k, l) in logs.iter().enumerate() {
        let (bs, bn) = &mut block[k * nb / n.max(1)];
        for j in 0..N {
            sums[j] += l[j];
            bs[j] += l[j];
        }
        *bn += 1;
    }
    let lambda = sums.map(|s| s / (n as f64 * period));
    let mut stderr = [0.0; N];
    for (j, o) in stderr.iter_mut().enumerate() {
        let vals = block.iter().map(|(s, c)| s[j] / (*c as f64 * period));
        let mean = vals.clone().sum::<f64>() / nb as f64;
        let var = vals.map(|v| (v - mean) * (v - mean)).sum::<f64>() / (nb as f64 - 1.0);
        *o = (var / nb as f64).sqrt();
    }
    (lambda, stderr)
}

/// A QR count per forcing period for a system whose Jacobian is `j` (at a typical state): at
/// least `min`, and enough that the fastest linear rate changes a tangent vector by at most a
/// factor 100 between two QRs, `‖J‖∞ T / qr_per_period ≤ ln 100` (the row-sum norm bounds
/// every eigenvalue's modulus), so
/// that the frame neither collapses nor overflows when the exponents spread over many decades
/// per period (the ship's fast sway-yaw mode against the wave period).
pub fn qr_per_period_for<const N: usize>(j: &SMatrix<f64, N, N>, period: f64, min: u32) -> u32 {
    let rho = j
        .row_iter()
        .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
        .fold(0.0, f64::max);
    let need = (rho * period / 100f64.ln()).ceil();
    if need.is_finite() && need >= 1.0 {
        (need.min(10_000.0) as u32).max(min)
    } else {
        min.max(1)
    }
}

/// The re-orthonormalisation of a 2-D frame `(a, b)` (columns) by modified Gram–Schmidt in
/// place, as [`orthonormalise`] does it, in the scalar form the SIMD kernels use per lane:
/// returns `[ln r11, ln r22]`, or the index and relative size of a collapsed column.
#[inline]
pub fn orthonormalise2(a: &mut [f64; 2], b: &mut [f64; 2]) -> Result<[f64; 2], (usize, f64)> {
    let mut q = SMatrix::<f64, 2, 2>::new(a[0], b[0], a[1], b[1]);
    let logs = orthonormalise(&mut q)?;
    *a = [q[(0, 0)], q[(1, 0)]];
    *b = [q[(0, 1)], q[(1, 1)]];
    Ok(logs)
}

/// [`orthonormalise2`] at time `t` as the SIMD kernels' lanes need it: a frame that is not
/// finite is [`LyapunovError::TangentOverflow`], a collapse [`LyapunovError::TangentCollapse`].
pub fn reorthonormalise2(
    a: &mut [f64; 2],
    b: &mut [f64; 2],
    t: f64,
) -> Result<[f64; 2], LyapunovError> {
    if a.iter().chain(b.iter()).all(|x| x.is_finite()) {
        orthonormalise2(a, b).map_err(|(j, r)| LyapunovError::TangentCollapse { t, j, r })
    } else {
        Err(LyapunovError::TangentOverflow { t })
    }
}

/// The Lyapunov spectrum of `sys` from `x0` at `t = 0`: `transient` forcing periods of length
/// `period` (the tangent frame aligns; nothing is averaged), then `record` periods averaged.
/// `stepper` integrates the variational system (`M = N (N + 1)`); the driver stops it at every
/// period end.
#[allow(clippy::too_many_arguments)]
pub fn spectrum<S, St, const N: usize, const M: usize>(
    sys: &S,
    stepper: &mut St,
    x0: &State<N>,
    period: f64,
    transient: u64,
    record: u64,
    opts: &LyapunovOptions,
    drive: &DriveOptions,
) -> Result<Spectrum<N>, LyapunovError>
where
    S: Linearised<N>,
    St: Stepper<M>,
{
    validate(opts, record)?;
    if !(period.is_finite() && period > 0.0) {
        return Err(LyapunovError::InvalidOption(format!(
            "forcing period {period} must be finite and > 0"
        )));
    }
    let var = Variational::<&S, N, M>::new(sys);
    let z0 = Variational::<&S, N, M>::pack(x0, &SMatrix::identity());
    check_state::<N, M>(0.0, &z0, drive.divergence_bound)?;
    stepper.init(&var, 0.0, &z0);
    let m = opts.qr_per_period as u64;
    let total = transient + record;
    let t_rec = transient as f64 * period;
    let mut sums = [0.0; N];
    let mut period_logs = [0.0; N];
    let mut logs = Vec::with_capacity(record as usize);
    let mut running = Vec::with_capacity(record as usize);
    let start = opts.frame_start(transient);
    let mut resets = 0;
    for n in 0..total {
        if n == start && n > 0 {
            // The frame starts again as the identity (the periods before only kept it finite).
            let z = *stepper.x();
            let z_new = Variational::<&S, N, M>::pack(
                &Variational::<&S, N, M>::state(&z),
                &SMatrix::identity(),
            );
            stepper.set_state(&z_new, &var.rhs(stepper.t(), &z_new));
            resets = 1;
        }
        let t_n = (n + 1) as f64 * period;
        for q in 1..=m {
            let t_q = n as f64 * period + q as f64 * period / m as f64;
            let t_q = if q == m { t_n } else { t_q };
            while stepper.t() < t_q {
                let done = stepper.stats().accepted + stepper.stats().rejected;
                if done >= drive.max_steps {
                    return Err(IntegrationError::MaxStepsExceeded {
                        t: stepper.t(),
                        h: stepper.h(),
                        max_steps: drive.max_steps,
                    }
                    .into());
                }
                stepper.step(&var, t_n)?;
                check_state::<N, M>(stepper.t(), stepper.x(), drive.divergence_bound)?;
            }
            let t = stepper.t();
            let z = *stepper.x();
            let mut frame = Variational::<&S, N, M>::frame(&z);
            let logs = orthonormalise(&mut frame)
                .map_err(|(j, r)| LyapunovError::TangentCollapse { t, j, r })?;
            let z_new = Variational::<&S, N, M>::pack(&Variational::<&S, N, M>::state(&z), &frame);
            stepper.set_state(&z_new, &var.rhs(t, &z_new));
            if n >= transient {
                for j in 0..N {
                    period_logs[j] += logs[j];
                }
            }
        }
        if n >= transient {
            for j in 0..N {
                sums[j] += period_logs[j];
            }
            logs.push(period_logs);
            period_logs = [0.0; N];
            let span = stepper.t() - t_rec;
            running.push((stepper.t(), sums.map(|s| s / span)));
        }
    }
    let window = stepper.t() - t_rec;
    let mut stats = stepper.stats();
    // One right-hand side per QR (the derivative of the re-orthonormalised state).
    stats.rhs_evals += total * m + resets;
    let (exponents, stderr) = estimate(&logs, period, opts.blocks);
    Ok(Spectrum {
        exponents,
        stderr,
        running,
        window,
        final_state: Variational::<&S, N, M>::state(stepper.x()),
        stats,
    })
}

/// Divergence of the trajectory (as [`crate::integrate::integrate`] reports it) and overflow of
/// the tangent frame.
fn check_state<const N: usize, const M: usize>(
    t: f64,
    z: &State<M>,
    bound: f64,
) -> Result<(), LyapunovError> {
    let mut norm = 0.0f64;
    for i in 0..N {
        let a = z[i].abs();
        if a.is_nan() {
            norm = a;
            break;
        }
        norm = norm.max(a);
    }
    if !(norm.is_finite() && norm <= bound) {
        return Err(IntegrationError::Diverged { t, norm, bound }.into());
    }
    if z.iter().skip(N).any(|v| !v.is_finite()) {
        return Err(LyapunovError::TangentOverflow { t });
    }
    Ok(())
}

#[cfg(test)]
mod tests;
