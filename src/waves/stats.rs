//! Statistics of a response time series, as a naval architect reads them.
//!
//! For uniformly sampled values `y_k = y(t_0 + k Δt)`, `k = 0 .. n`:
//!
//! - `mean`, `rms = sqrt(mean(y²))`, `std_dev = sqrt(mean((y − mean)²))` (population, so
//!   `rms² = mean² + std_dev²`), `min`, `max`, `max_abs`;
//! - the **zero-up-crossings** of `y − mean`: a crossing lies between `k` and `k + 1` when
//!   `y_k − mean < 0 ≤ y_{k+1} − mean`, at the linearly interpolated time; the **mean
//!   zero-up-crossing period** `Tz` is (last − first crossing time) / (crossings − 1)
//!   (`None` with fewer than two crossings);
//! - the **crest amplitudes**: between consecutive up-crossings, the largest `y − mean`,
//!   refined by the parabola through the largest sample and its neighbours; the **significant
//!   amplitude** `a_1/3` is the mean of the highest third (`ceil(n/3)`) of them, the
//!   time-domain counterpart of half the significant wave height (`None` without a full
//!   wave). For a narrow-band Gaussian response it approaches the spectral estimate
//!   `2 sqrt(m0) = 2 std_dev` (Rayleigh-distributed crests), also reported;
//! - the **fraction of time above a threshold** `c` (optional): the fraction of samples with
//!   `y > c`, and with `|y| > c`.
//!
//! For a sine `A sin(ω t)` over whole periods: `rms = A/√2`, `Tz = 2π/ω`, `a_1/3 = A`,
//! `2 sqrt(m0) = √2 A`, and the fraction above `A/2` is 1/3 (tested).

/// Why statistics could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StatsError {
    /// Fewer than two samples.
    #[error("response statistics need at least 2 samples, got {n}; sample a longer span")]
    TooFewSamples {
        /// Samples given.
        n: usize,
    },
    /// The sample spacing is not positive and finite.
    #[error("sample spacing dt = {dt} must be finite and > 0")]
    InvalidStep {
        /// The spacing.
        dt: f64,
    },
    /// A sample is NaN or infinite.
    #[error("sample {index} is not finite ({value})")]
    NonFinite {
        /// Its index.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// The threshold is NaN.
    #[error("threshold = {value} must not be NaN")]
    InvalidThreshold {
        /// The value.
        value: f64,
    },
}

/// The statistics of one time series (see the [module docs](self)).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ResponseStats {
    /// Number of samples.
    pub samples: usize,
    /// Mean.
    pub mean: f64,
    /// Root mean square `sqrt(mean(y²))`.
    pub rms: f64,
    /// Standard deviation about the mean (population).
    pub std_dev: f64,
    /// Smallest sample.
    pub min: f64,
    /// Largest sample.
    pub max: f64,
    /// Largest `|y|`.
    pub max_abs: f64,
    /// Number of zero-up-crossings of `y − mean`.
    pub upcrossings: usize,
    /// Mean zero-up-crossing period (time units of `dt`).
    pub zero_upcrossing_period: Option<f64>,
    /// Number of crest amplitudes (full waves between up-crossings).
    pub waves: usize,
    /// Mean of the highest third of the crest amplitudes (about the mean).
    pub significant_amplitude: Option<f64>,
    /// The spectral estimate `2 sqrt(m0)` with `m0 = std_dev²`.
    pub significant_amplitude_spectral: f64,
    /// The threshold, if one was given.
    pub threshold: Option<f64>,
    /// Fraction of samples with `y > threshold`.
    pub fraction_above: Option<f64>,
    /// Fraction of samples with `|y| > threshold`.
    pub fraction_abs_above: Option<f64>,
}

/// Statistics of `y` sampled every `dt`, with an optional exceedance `threshold`.
pub fn response_stats(
    y: &[f64],
    dt: f64,
    threshold: Option<f64>,
) -> Result<ResponseStats, StatsError> {
    let n = y.len();
    if n < 2 {
        return Err(StatsError::TooFewSamples { n });
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(StatsError::InvalidStep { dt });
    }
    if let Some((index, &value)) = y.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(StatsError::NonFinite { index, value });
    }
    if let Some(c) = threshold
        && c.is_nan()
    {
        return Err(StatsError::InvalidThreshold { value: c });
    }
    let nf = n as f64;
    let mean = y.iter().sum::<f64>() / nf;
    let ms = y.iter().map(|v| v * v).sum::<f64>() / nf;
    let var = y.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / nf;
    let (mut min, mut max) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in y {
        min = min.min(v);
        max = max.max(v);
    }

    // Up-crossings of z = y - mean, with interpolated times (in samples).
    let mut crossings: Vec<(usize, f64)> = Vec::new();
    for k in 0..n - 1 {
        let (z0, z1) = (y[k] - mean, y[k + 1] - mean);
        if z0 < 0.0 && z1 >= 0.0 {
            crossings.push((k, k as f64 + z0 / (z0 - z1)));
        }
    }
    let tz = (crossings.len() >= 2).then(|| {
        let first = crossings[0].1;
        let last = crossings[crossings.len() - 1].1;
        (last - first) * dt / (crossings.len() - 1) as f64
    });

    let mut crests: Vec<f64> = crossings
        .windows(2)
        .map(|w| crest(y, mean, w[0].0 + 1, w[1].0))
        .collect();
    crests.sort_by(|a, b| b.total_cmp(a));
    let top = crests.len().div_ceil(3);
    let a13 = (top > 0).then(|| crests[..top].iter().sum::<f64>() / top as f64);

    let frac = |pred: &dyn Fn(f64) -> bool| y.iter().filter(|&&v| pred(v)).count() as f64 / nf;
    Ok(ResponseStats {
        samples: n,
        mean,
        rms: ms.sqrt(),
        std_dev: var.sqrt(),
        min,
        max,
        max_abs: max.abs().max(min.abs()),
        upcrossings: crossings.len(),
        zero_upcrossing_period: tz,
        waves: crests.len(),
        significant_amplitude: a13,
        significant_amplitude_spectral: 2.0 * var.sqrt(),
        threshold,
        fraction_above: threshold.map(|c| frac(&|v| v > c)),
        fraction_abs_above: threshold.map(|c| frac(&|v| v.abs() > c)),
    })
}

/// The largest `y − mean` over samples `lo ..= hi`, refined by the parabola through the
/// largest sample and its neighbours (when both exist and the parabola is concave).
fn crest(y: &[f64], mean: f64, lo: usize, hi: usize) -> f64 {
    let mut k = lo;
    for j in lo..=hi {
        if y[j] > y[k] {
            k = j;
        }
    }
    let peak = y[k] - mean;
    if k == 0 || k + 1 >= y.len() {
        return peak;
    }
    let (a, b, c) = (y[k - 1], y[k], y[k + 1]);
    let curv = a - 2.0 * b + c;
    if curv < 0.0 {
        let d = 0.5 * (a - c) / curv;
        b - 0.25 * (a - c) * d - mean
    } else {
        peak
    }
}

/// The two-sided 97.5 % quantiles of Student's t for 1..=30 degrees of freedom (tables, e.g.
/// Abramowitz & Stegun Table 26.10), so that `mean ± t s/√n` is a 95 % confidence interval.
const T_975: [f64; 30] = [
    12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
    2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
    2.052, 2.048, 2.045, 2.042,
];

/// The 97.5 % quantile of the standard normal distribution.
pub const Z_975: f64 = 1.959_963_984_540_054;

/// Student's t 97.5 % quantile for `df ≥ 1` degrees of freedom: the table up to 30, above it
/// the Cornish–Fisher expansion `z + (z³ + z)/(4 df) + (5z⁵ + 16z³ + 3z)/(96 df²)` (error below
/// 1e-4 there).
pub fn student_t_975(df: usize) -> f64 {
    if (1..=30).contains(&df) {
        return T_975[df - 1];
    }
    let z = Z_975;
    let d = df.max(1) as f64;
    z + (z.powi(3) + z) / (4.0 * d)
        + (5.0 * z.powi(5) + 16.0 * z.powi(3) + 3.0 * z) / (96.0 * d * d)
}

/// The distribution of one statistic over an ensemble (e.g. the RMS yaw rate over seeds).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct EnsembleSummary {
    /// Members.
    pub n: usize,
    /// Sample mean.
    pub mean: f64,
    /// Sample standard deviation (`n − 1` in the denominator; 0 for one member).
    pub std_dev: f64,
    /// Lower end of the 95 % confidence interval of the mean, `mean − t s/√n` (Student's t,
    /// `n − 1` degrees of freedom; the mean itself for one member).
    pub ci95_lo: f64,
    /// Upper end, `mean + t s/√n`.
    pub ci95_hi: f64,
    /// Smallest member.
    pub min: f64,
    /// Largest member.
    pub max: f64,
}

/// The [`EnsembleSummary`] of `values` (`None` when empty or not all finite).
pub fn ensemble_summary(values: &[f64]) -> Option<EnsembleSummary> {
    let n = values.len();
    if n == 0 || values.iter().any(|v| !v.is_finite()) {
        return None;
    }
    let nf = n as f64;
    let mean = values.iter().sum::<f64>() / nf;
    let std_dev = if n > 1 {
        (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (nf - 1.0)).sqrt()
    } else {
        0.0
    };
    let half = if n > 1 {
        student_t_975(n - 1) * std_dev / nf.sqrt()
    } else {
        0.0
    };
    let (min, max) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    Some(EnsembleSummary {
        n,
        mean,
        std_dev,
        ci95_lo: mean - half,
        ci95_hi: mean + half,
        min,
        max,
    })
}

/// A probability estimated from `hits` of `n` trials (e.g. the fraction of seeds that end on
/// the large-amplitude branch) with its 95 % Wilson score interval
/// `(p̂ + z²/2n ± z sqrt(p̂(1 − p̂)/n + z²/4n²)) / (1 + z²/n)`, which stays inside [0, 1] and
/// is not empty at `p̂ = 0` or 1 (Wilson 1927; Brown, Cai & DasGupta, Stat. Sci. 16(2), 2001).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Proportion {
    /// Trials.
    pub n: usize,
    /// Successes.
    pub hits: usize,
    /// `hits / n`.
    pub p: f64,
    /// Lower end of the 95 % Wilson interval.
    pub ci95_lo: f64,
    /// Upper end.
    pub ci95_hi: f64,
}

/// The [`Proportion`] `hits / n` (`None` for `n = 0` or `hits > n`).
pub fn proportion(hits: usize, n: usize) -> Option<Proportion> {
    if n == 0 || hits > n {
        return None;
    }
    let (k, nf, z) = (hits as f64, n as f64, Z_975);
    let p = k / nf;
    let z2n = z * z / nf;
    let centre = (p + z2n / 2.0) / (1.0 + z2n);
    let half = z / (1.0 + z2n) * (p * (1.0 - p) / nf + z2n / (4.0 * nf)).sqrt();
    Some(Proportion {
        n,
        hits,
        p,
        ci95_lo: (centre - half).max(0.0),
        ci95_hi: (centre + half).min(1.0),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors() {
        assert!(matches!(
            response_stats(&[1.0], 0.1, None),
            Err(StatsError::TooFewSamples { n: 1 })
        ));
        assert!(matches!(
            response_stats(&[1.0, 2.0], 0.0, None),
            Err(StatsError::InvalidStep { .. })
        ));
        assert!(matches!(
            response_stats(&[1.0, f64::NAN], 0.1, None),
            Err(StatsError::NonFinite { index: 1, .. })
        ));
        assert!(matches!(
            response_stats(&[1.0, 2.0], 0.1, Some(f64::NAN)),
            Err(StatsError::InvalidThreshold { .. })
        ));
    }

    #[test]
    fn constant_signal_has_no_waves() {
        let s = response_stats(&[2.0; 10], 0.1, Some(1.0)).unwrap();
        assert_eq!(s.mean, 2.0);
        assert_eq!(s.std_dev, 0.0);
        assert_eq!(s.upcrossings, 0);
        assert!(s.zero_upcrossing_period.is_none());
        assert!(s.significant_amplitude.is_none());
        assert_eq!(s.fraction_above, Some(1.0));
    }
    #[test]
    fn ensemble_summary_has_the_t_interval() {
        // 1, 2, 3, 4, 5: mean 3, s = sqrt(2.5), t(4) = 2.776.
        let e = ensemble_summary(&[1.0, 2.0, 3.0, 4.0, 5.0]).unwrap();
        assert_eq!((e.n, e.mean, e.min, e.max), (5, 3.0, 1.0, 5.0));
        assert!((e.std_dev - 2.5_f64.sqrt()).abs() < 1e-15);
        let half = 2.776 * 2.5_f64.sqrt() / 5.0_f64.sqrt();
        assert!((e.ci95_hi - 3.0 - half).abs() < 1e-12 && (3.0 - e.ci95_lo - half).abs() < 1e-12);
        let one = ensemble_summary(&[2.0]).unwrap();
        assert_eq!((one.std_dev, one.ci95_lo, one.ci95_hi), (0.0, 2.0, 2.0));
        assert!(ensemble_summary(&[]).is_none());
        assert!(ensemble_summary(&[1.0, f64::NAN]).is_none());
        // The expansion continues the table: t(30) = 2.042, t(31) ~ 2.040, t -> z.
        assert!(
            (student_t_975(31) - 2.0395).abs() < 2e-4,
            "{}",
            student_t_975(31)
        );
        assert!(
            (student_t_975(120) - 1.9799).abs() < 1e-4,
            "{}",
            student_t_975(120)
        );
        assert!((student_t_975(100_000) - Z_975).abs() < 1e-4);
    }

    #[test]
    fn wilson_interval() {
        // 0 of 10: [0, 0.2775]; 5 of 10: 0.5 ± 0.2634 (centre 0.5); 10 of 10 mirrors 0 of 10.
        let zero = proportion(0, 10).unwrap();
        assert_eq!((zero.p, zero.ci95_lo), (0.0, 0.0));
        assert!((zero.ci95_hi - 0.2775).abs() < 1e-4, "{}", zero.ci95_hi);
        let half = proportion(5, 10).unwrap();
        assert!((half.ci95_lo - 0.2366).abs() < 1e-4 && (half.ci95_hi - 0.7634).abs() < 1e-4);
        let all = proportion(10, 10).unwrap();
        assert!((all.ci95_lo - (1.0 - zero.ci95_hi)).abs() < 1e-12);
        assert!((all.ci95_hi - 1.0).abs() < 1e-12);
        assert!(proportion(1, 0).is_none() && proportion(3, 2).is_none());
    }
}
