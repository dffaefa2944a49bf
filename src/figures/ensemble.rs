//! The figure of a Monte Carlo ensemble: `exceedance`, the probability that a member's
//! max |V| exceeds the threshold and the probability of the large branch against the swept
//! value (Hs or Tp), each with its 95 % Wilson interval as an error bar, drawn from the rows
//! `ensemble.csv` holds.

use super::chart::{self as plot, LegendPosition, MarkerShape, PlotError, Rgb, Series, Style};
use crate::output::ensemble::ValueRow;
use std::path::Path;

/// File stem of the figure.
pub const EXCEEDANCE_FILE: &str = "exceedance";

/// What the exceedance figure shows.
#[derive(Debug, Clone)]
pub struct ExceedanceFigure<'a> {
    /// The run's title.
    pub title: String,
    /// The x axis label (e.g. "significant wave height Hs (m)").
    pub x_label: String,
    /// The abscissa of each value row.
    pub x: Vec<f64>,
    /// The rows.
    pub values: &'a [ValueRow],
    /// Legend of the exceedance series (e.g. "P(max |r| > 2 deg/s)").
    pub exceed_label: String,
    /// Legend of the large-branch series.
    pub large_label: String,
    /// Members per value.
    pub members: usize,
}

/// Vertical error bars from `lo` to `hi` at `x` with caps `cap` wide: one polyline per bar,
/// separated by NaN points.
fn error_bars(x: &[f64], lo: &[f64], hi: &[f64], cap: f64) -> (Vec<f64>, Vec<f64>) {
    let (mut bx, mut by) = (Vec::new(), Vec::new());
    for ((&x, &l), &h) in x.iter().zip(lo).zip(hi) {
        if !(x.is_finite() && l.is_finite() && h.is_finite()) {
            continue;
        }
        let c = 0.5 * cap;
        for (px, py) in [
            (x - c, l),
            (x + c, l),
            (f64::NAN, f64::NAN),
            (x, l),
            (x, h),
            (f64::NAN, f64::NAN),
            (x - c, h),
            (x + c, h),
            (f64::NAN, f64::NAN),
        ] {
            bx.push(px);
            by.push(py);
        }
    }
    (bx, by)
}

/// Writes the exceedance figure to `path` (PNG or SVG by its extension).
pub fn exceedance(path: &Path, f: &ExceedanceFigure<'_>) -> Result<(), PlotError> {
    let (lo, hi) =
        f.x.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
    let span = if hi > lo { hi - lo } else { hi.abs().max(1.0) };
    // The two series are set apart by 1 % of the span so that their bars do not overlap.
    let dodge = 0.01 * span;
    let cap = 0.025 * span;
    let nan = f64::NAN;
    let get = |large: bool| {
        let mut p = (Vec::new(), Vec::new(), Vec::new());
        for v in f.values {
            let q = if large { v.large } else { v.exceed };
            let (m, l, h) = q.map_or((nan, nan, nan), |q| (q.p, q.ci95_lo, q.ci95_hi));
            p.0.push(m);
            p.1.push(l);
            p.2.push(h);
        }
        p
    };
    let mut series = Vec::new();
    for (large, color, shape, label) in [
        (false, Rgb::BLUE, MarkerShape::Circle, &f.exceed_label),
        (true, Rgb::RED, MarkerShape::Square, &f.large_label),
    ] {
        let (p, l, h) = get(large);
        let shift = if large { dodge } else { -dodge };
        let x: Vec<f64> = f.x.iter().map(|v| v + shift).collect();
        let (bx, by) = error_bars(&x, &l, &h, cap);
        if !bx.is_empty() {
            series.push(Series::new(bx, by, Style::Line { color, width: 2 }));
        }
        let line = if large {
            Style::Dashed {
                color,
                width: 2,
                dash: 12,
                gap: 8,
            }
        } else {
            Style::Line { color, width: 2 }
        };
        if x.len() > 1 {
            series.push(Series::new(x.clone(), p.clone(), line));
        }
        series.push(
            Series::new(
                x,
                p,
                Style::Markers {
                    color,
                    shape,
                    size: 16,
                    width: 3,
                },
            )
            .with_label(label.clone()),
        );
    }
    let mut fig = plot::Figure::new(
        format!("{}: {} members per value", f.title, f.members),
        f.x_label.clone(),
        "probability (95 % Wilson intervals)",
    );
    fig.y_range = Some((-0.03, 1.03));
    fig.x_range = Some((lo - 0.08 * span, hi + 0.08 * span));
    // Above the axes: the curves rise through the upper left corner.
    fig.legend = LegendPosition::Above;
    plot::draw(path, &fig, &series)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bars_are_three_polylines_each() {
        let (x, y) = error_bars(&[1.0, 2.0], &[0.1, f64::NAN], &[0.5, 0.6], 0.2);
        assert_eq!(x.len(), 9);
        assert_eq!((x[3], y[3], x[4], y[4]), (1.0, 0.1, 1.0, 0.5));
        assert!((x[0] - 0.9).abs() < 1e-15 && (x[1] - 1.1).abs() < 1e-15);
    }
}
