//! The values of the swept parameter: a validated range computed by index, or an explicit list.

use std::fmt;

/// Why a grid is not usable.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// `points = 0`.
    #[error("the sweep needs at least 1 point (points = 0)")]
    NoPoints,
    /// A bound or a list value is NaN or infinite.
    #[error("{what} = {value} is not a finite number")]
    NotFinite {
        /// Which value (`"start"`, `"end"`, `"values[3]"`).
        what: String,
        /// The value.
        value: f64,
    },
    /// `start > end`.
    #[error(
        "the range [{start}, {end}] is inverted (start > end); give it as [{end}, {start}] — \
         the sweep direction is chosen by the mode (forward/backward), not by the range"
    )]
    Inverted {
        /// First bound.
        start: f64,
        /// Second bound.
        end: f64,
    },
    /// `start == end` with more than one point.
    #[error(
        "the range [{start}, {end}] is empty but {points} points were asked for; widen the \
         range or use points = 1"
    )]
    Empty {
        /// Both bounds.
        start: f64,
        /// Both bounds.
        end: f64,
        /// Points asked for.
        points: usize,
    },
    /// One point over a non-empty range is ambiguous.
    #[error(
        "points = 1 needs start = end (got [{start}, {end}]); use points >= 2 or a list of \
         values"
    )]
    SinglePointRange {
        /// First bound.
        start: f64,
        /// Second bound.
        end: f64,
    },
    /// An empty list.
    #[error("the list of values is empty")]
    EmptyList,
    /// A list that is not strictly increasing.
    #[error(
        "values must be strictly increasing (values[{index}] = {value} follows {prev}); sort \
         them and drop duplicates — forward/backward order comes from the mode"
    )]
    NotIncreasing {
        /// Index of the offending value.
        index: usize,
        /// The offending value.
        value: f64,
        /// The value before it.
        prev: f64,
    },
}

/// The parameter values of a sweep, in increasing order.
///
/// A range's values are computed by index, `v_i = start + i · (end − start)/(n − 1)`, with
/// `v_{n−1} = end` exactly, so there is no accumulated rounding and the same grid always gives
/// the same bits.
#[derive(Debug, Clone, PartialEq)]
pub enum Grid {
    /// `points` values from `start` to `end` inclusive, evenly spaced.
    Range {
        /// First value.
        start: f64,
        /// Last value.
        end: f64,
        /// Number of values (≥ 1).
        points: usize,
    },
    /// Explicit values (strictly increasing).
    List(Vec<f64>),
}

impl Grid {
    /// A validated range: finite bounds, `start ≤ end`, `points ≥ 1`; `points = 1` needs
    /// `start = end` and `points ≥ 2` needs `start < end`.
    pub fn range(start: f64, end: f64, points: usize) -> Result<Self, GridError> {
        if points == 0 {
            return Err(GridError::NoPoints);
        }
        for (what, value) in [("start", start), ("end", end)] {
            if !value.is_finite() {
                return Err(GridError::NotFinite {
                    what: what.into(),
                    value,
                });
            }
        }
        if start > end {
            return Err(GridError::Inverted { start, end });
        }
        if points == 1 && start != end {
            return Err(GridError::SinglePointRange { start, end });
        }
        if points > 1 && start == end {
            return Err(GridError::Empty { start, end, points });
        }
        Ok(Grid::Range { start, end, points })
    }

    /// A validated list: non-empty, finite, strictly increasing.
    pub fn list(values: Vec<f64>) -> Result<Self, GridError> {
        if values.is_empty() {
            return Err(GridError::EmptyList);
        }
        for (i, &v) in values.iter().enumerate() {
            if !v.is_finite() {
                return Err(GridError::NotFinite {
                    what: format!("values[{i}]"),
                    value: v,
                });
            }
            if i > 0 && !(v > values[i - 1]) {
                return Err(GridError::NotIncreasing {
                    index: i,
                    value: v,
                    prev: values[i - 1],
                });
            }
        }
        Ok(Grid::List(values))
    }

    /// Number of values.
    pub fn len(&self) -> usize {
        match self {
            Grid::Range { points, .. } => *points,
            Grid::List(v) => v.len(),
        }
    }

    /// Always false for a validated grid.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Value `i` (`i < len`).
    pub fn value(&self, i: usize) -> f64 {
        match self {
            Grid::Range { start, end, points } => {
                if i + 1 >= *points {
                    *end
                } else if i == 0 {
                    *start
                } else {
                    start + (end - start) * (i as f64 / (points - 1) as f64)
                }
            }
            Grid::List(v) => v[i],
        }
    }

    /// All values, in increasing order.
    pub fn values(&self) -> Vec<f64> {
        (0..self.len()).map(|i| self.value(i)).collect()
    }

    /// The smallest and largest value.
    pub fn bounds(&self) -> (f64, f64) {
        (self.value(0), self.value(self.len() - 1))
    }
}

impl fmt::Display for Grid {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Grid::Range { start, end, points } => {
                write!(f, "{points} points in [{start}, {end}]")
            }
            Grid::List(v) => write!(f, "{} listed values", v.len()),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn range_values_by_index_hit_both_ends() {
        let g = Grid::range(0.2, 2.0, 1000).unwrap();
        assert_eq!(g.len(), 1000);
        assert_eq!(g.value(0), 0.2);
        assert_eq!(g.value(999), 2.0);
        let v = g.values();
        // Evenly spaced to rounding: no accumulated drift.
        let dv = 1.8 / 999.0;
        for (i, x) in v.iter().enumerate() {
            assert!((x - (0.2 + i as f64 * dv)).abs() < 1e-15, "{i}");
        }
        assert!(v.windows(2).all(|w| w[1] > w[0]));
        // Summing the step 999 times drifts; the grid does not.
        let mut acc = 0.2;
        for _ in 0..999 {
            acc += dv;
        }
        assert_ne!(acc, 2.0);
        assert_eq!(Grid::range(1.5, 1.5, 1).unwrap().values(), vec![1.5]);
        assert_eq!(
            Grid::range(0.0, 1.0, 5).unwrap().values(),
            vec![0.0, 0.25, 0.5, 0.75, 1.0]
        );
    }

    #[test]
    fn bad_ranges_are_rejected() {
        assert_eq!(Grid::range(0.2, 2.0, 0), Err(GridError::NoPoints));
        assert!(matches!(
            Grid::range(2.0, 0.2, 10),
            Err(GridError::Inverted { .. })
        ));
        assert!(matches!(
            Grid::range(1.0, 1.0, 10),
            Err(GridError::Empty { .. })
        ));
        assert!(matches!(
            Grid::range(0.0, 1.0, 1),
            Err(GridError::SinglePointRange { .. })
        ));
        assert!(matches!(
            Grid::range(f64::NAN, 1.0, 3),
            Err(GridError::NotFinite { .. })
        ));
        assert!(matches!(
            Grid::range(0.0, f64::INFINITY, 3),
            Err(GridError::NotFinite { .. })
        ));
        let msg = Grid::range(2.0, 0.2, 10).unwrap_err().to_string();
        assert!(msg.contains("inverted"), "{msg}");
    }

    #[test]
    fn lists() {
        let g = Grid::list(vec![0.3, 0.5, 0.9]).unwrap();
        assert_eq!(g.len(), 3);
        assert_eq!(g.value(1), 0.5);
        assert_eq!(g.bounds(), (0.3, 0.9));
        assert_eq!(Grid::list(vec![]), Err(GridError::EmptyList));
        assert!(matches!(
            Grid::list(vec![0.3, 0.3]),
            Err(GridError::NotIncreasing { index: 1, .. })
        ));
        assert!(matches!(
            Grid::list(vec![0.3, f64::NAN]),
            Err(GridError::NotFinite { .. })
        ));
    }
}
