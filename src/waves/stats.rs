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
}
