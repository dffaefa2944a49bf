//! Period detection from a sequence of stroboscopic (Poincaré) points.
//!
//! A forced oscillation of period `p` (in forcing periods, "period-p", Pp) meets the Poincaré
//! section `t_n = 2πn/Ω` in `p` distinct points that repeat in a fixed order. The detector
//! clusters the points with a relative tolerance: the sequence `P_0, P_1, …, P_{n−1}` has period
//! `p` when every point lies in the same cluster as the point `p` places later,
//!
//! ```text
//! max(|y_{i+p} − y_i|, |y'_{i+p} − y'_i|) ≤ rtol · S   for all 0 ≤ i < n − p,
//! S = max_i max(|y_i|, |y'_i|)   (the size of the section's points),
//! ```
//!
//! and the smallest such `p` in `1..=p_max` is reported. With `p ≤ n/2` at least one whole cycle
//! repeats, so the test is meaningful; larger `p` are not tried. A sequence with no such `p` is
//! [`Periodicity::NotPeriodic`]: quasi-periodic, chaotic, of a period above `p_max`, or still in
//! its transient.

use std::fmt;

/// Options of [`detect_period`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PeriodOptions {
    /// Largest period tried, in forcing periods. Default 16.
    pub p_max: usize,
    /// Relative tolerance `rtol` of the clustering (see the module docs). Default 1e-6.
    pub rtol: f64,
}

impl Default for PeriodOptions {
    fn default() -> Self {
        Self {
            p_max: 16,
            rtol: 1e-6,
        }
    }
}

/// Why the options of [`detect_period`] are unusable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PeriodError {
    /// `p_max` is zero.
    #[error("p_max = 0: the largest period to detect must be at least 1")]
    ZeroPmax,
    /// The tolerance is not a finite number in `[0, 1)`.
    #[error("period tolerance {rtol} must be finite, >= 0 and < 1")]
    BadTolerance {
        /// The tolerance given.
        rtol: f64,
    },
}

impl PeriodOptions {
    /// Checks the options.
    pub fn validate(&self) -> Result<(), PeriodError> {
        if self.p_max == 0 {
            return Err(PeriodError::ZeroPmax);
        }
        if !(self.rtol.is_finite() && self.rtol >= 0.0 && self.rtol < 1.0) {
            return Err(PeriodError::BadTolerance { rtol: self.rtol });
        }
        Ok(())
    }
}

/// The result of [`detect_period`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Periodicity {
    /// Period-`p`: the points repeat every `p` forcing periods (`p ≥ 1`).
    Periodic(usize),
    /// No period up to `p_max` (or too few points to tell).
    NotPeriodic,
}

impl Periodicity {
    /// `p` for a periodic sequence, `None` otherwise.
    pub fn period(self) -> Option<usize> {
        match self {
            Periodicity::Periodic(p) => Some(p),
            Periodicity::NotPeriodic => None,
        }
    }
}

impl fmt::Display for Periodicity {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Periodicity::Periodic(p) => write!(f, "P{p}"),
            Periodicity::NotPeriodic => f.write_str("not periodic"),
        }
    }
}

/// The size `S = max_i max(|y_i|, |y'_i|)` of a set of section points (0 for none; NaN if any
/// coordinate is NaN).
pub fn section_scale(points: &[[f64; 2]]) -> f64 {
    let mut s = 0.0f64;
    for p in points {
        for &c in p {
            let a = c.abs();
            if a.is_nan() {
                return f64::NAN;
            }
            s = s.max(a);
        }
    }
    s
}

/// The smallest period `p` in `1..=min(p_max, n/2)` of the Poincaré points `points`
/// (`[y, y']` each) under the relative tolerance `opts.rtol`; see the module docs.
///
/// Non-finite points make the sequence [`Periodicity::NotPeriodic`].
pub fn detect_period(points: &[[f64; 2]], opts: &PeriodOptions) -> Periodicity {
    let n = points.len();
    let scale = section_scale(points);
    if !scale.is_finite() {
        return Periodicity::NotPeriodic;
    }
    let tol = opts.rtol * scale;
    let p_top = opts.p_max.min(n / 2);
    'p: for p in 1..=p_top {
        for i in 0..n - p {
            let (a, b) = (points[i], points[i + p]);
            if (a[0] - b[0]).abs() > tol || (a[1] - b[1]).abs() > tol {
                continue 'p;
            }
        }
        return Periodicity::Periodic(p);
    }
    Periodicity::NotPeriodic
}

#[cfg(test)]
mod tests {
    use super::*;

    fn opts(p_max: usize, rtol: f64) -> PeriodOptions {
        PeriodOptions { p_max, rtol }
    }

    /// A cycle of `base` points repeated to length `n`, each coordinate perturbed by a
    /// deterministic pseudo-random amount of size `noise` (relative to 1).
    fn cycle(base: &[[f64; 2]], n: usize, noise: f64) -> Vec<[f64; 2]> {
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut r = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        };
        (0..n)
            .map(|i| {
                let b = base[i % base.len()];
                [b[0] + noise * r(), b[1] + noise * r()]
            })
            .collect()
    }

    #[test]
    fn p1_p2_p3_are_found_within_tolerance() {
        let o = opts(8, 1e-6);
        let p1 = cycle(&[[0.7, -0.2]], 50, 1e-9);
        assert_eq!(detect_period(&p1, &o), Periodicity::Periodic(1));
        let p2 = cycle(&[[0.7, -0.2], [-0.4, 0.1]], 50, 1e-9);
        assert_eq!(detect_period(&p2, &o), Periodicity::Periodic(2));
        let p3 = cycle(&[[0.7, -0.2], [-0.4, 0.1], [0.69, -0.2]], 60, 1e-9);
        assert_eq!(detect_period(&p3, &o), Periodicity::Periodic(3));
    }

    #[test]
    fn noise_above_the_tolerance_is_not_periodic() {
        // Noise 1e-4 on points of size 0.7: the spread exceeds 1e-6 · 0.7.
        let p2 = cycle(&[[0.7, -0.2], [-0.4, 0.1]], 50, 1e-4);
        assert_eq!(detect_period(&p2, &opts(8, 1e-6)), Periodicity::NotPeriodic);
        // ...but a looser tolerance accepts it.
        assert_eq!(detect_period(&p2, &opts(8, 1e-3)), Periodicity::Periodic(2));
    }

    #[test]
    fn period_above_p_max_or_beyond_half_the_record_is_not_detected() {
        let base: Vec<[f64; 2]> = (0..5).map(|k| [k as f64, -(k as f64)]).collect();
        let p5 = cycle(&base, 40, 0.0);
        assert_eq!(detect_period(&p5, &opts(4, 1e-6)), Periodicity::NotPeriodic);
        assert_eq!(detect_period(&p5, &opts(5, 1e-6)), Periodicity::Periodic(5));
        // 9 points cannot show a full repeat of a 5-cycle.
        assert_eq!(
            detect_period(&p5[..9], &opts(8, 1e-6)),
            Periodicity::NotPeriodic
        );
        assert_eq!(
            detect_period(&p5[..10], &opts(8, 1e-6)),
            Periodicity::Periodic(5)
        );
    }

    #[test]
    fn chaotic_logistic_sequence_is_not_periodic() {
        // The logistic map at r = 4 is chaotic; its orbit from 0.123 never repeats.
        let mut u = 0.123f64;
        let pts: Vec<[f64; 2]> = (0..400)
            .map(|_| {
                let prev = u;
                u = 4.0 * u * (1.0 - u);
                [prev, u]
            })
            .collect();
        assert_eq!(
            detect_period(&pts, &opts(32, 1e-6)),
            Periodicity::NotPeriodic
        );
        // The logistic map at r = 3.2 settles on a 2-cycle, at r = 3.5 on a 4-cycle.
        for (r, want) in [(3.2, 2), (3.5, 4), (2.8, 1)] {
            let mut u = 0.3f64;
            for _ in 0..5000 {
                u = r * u * (1.0 - u);
            }
            let pts: Vec<[f64; 2]> = (0..64)
                .map(|_| {
                    let prev = u;
                    u = r * u * (1.0 - u);
                    [prev, u]
                })
                .collect();
            assert_eq!(
                detect_period(&pts, &opts(8, 1e-9)),
                Periodicity::Periodic(want),
                "r = {r}"
            );
        }
    }

    #[test]
    fn degenerate_inputs() {
        let o = PeriodOptions::default();
        assert_eq!(detect_period(&[], &o), Periodicity::NotPeriodic);
        assert_eq!(detect_period(&[[1.0, 2.0]], &o), Periodicity::NotPeriodic);
        // The rest state is a P1 point of size 0.
        assert_eq!(
            detect_period(&[[0.0, 0.0]; 10], &o),
            Periodicity::Periodic(1)
        );
        let mut nan = vec![[0.5, 0.5]; 10];
        nan[3][1] = f64::NAN;
        assert_eq!(detect_period(&nan, &o), Periodicity::NotPeriodic);
        assert!(o.validate().is_ok());
        assert_eq!(opts(0, 1e-6).validate(), Err(PeriodError::ZeroPmax));
        assert!(opts(3, f64::NAN).validate().is_err());
        assert!(opts(3, -1e-3).validate().is_err());
    }
}
