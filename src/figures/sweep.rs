//! The sweep's figures, drawn with the house figure style ([`super::chart`]) from the
//! same [`SweepResult`] the CSV writers read:
//! - `bifurcation.png`: the Poincaré points `y(t_n)` against the parameter (the paper's Fig 6
//!   and 11 style) as small opaque squares ([`Style::Dots`]), 5, 3, 2 or 1 pixels wide as the
//!   points cover more distinct pixels (a few periodic branches get bold dots, a chaotic cloud
//!   of 10^5–10^6 points fine ones); the forward pass blue, the backward pass red, drawn on top
//!   of larger forward dots so that where both passes agree the blue shows as a rim; a legend
//!   when there are two passes; one colour (blue) for a single pass;
//!   with Lyapunov exponents (`[lyapunov] enabled`), a second panel under it on the same
//!   parameter axis: `λ1` of every point (dots in the pass colours, joined by a thin line along
//!   each pass) and a grey zero line, so that chaotic windows (`λ1 > 0`) line up with the
//!   Poincaré clouds above them;
//! - `amplitude.png`: the response amplitude against the parameter, forward ○ blue and
//!   backward ✱ red (the paper's Fig 5(a) style).
//!
//! Failed points are left out of both (they are rows of `summary.csv`).

use super::chart::{
    self as plot, Figure, LegendPosition, MarkerShape, PlotError, Rgb, Series, Style,
};
use crate::sweep::{Direction, SweepResult};
use std::path::Path;

/// File stem of the bifurcation diagram (`.png`, `.svg`).
pub const BIFURCATION_FILE: &str = "bifurcation";
/// File stem of the amplitude plot (`.png`, `.svg`).
pub const AMPLITUDE_FILE: &str = "amplitude";

/// The dot side in pixels for `distinct` occupied pixels: big dots for a few periodic
/// branches, small ones for dense (chaotic) clouds so that their structure stays visible.
fn dot_size(distinct: usize) -> u32 {
    match distinct {
        0..=6_000 => 5,
        6_001..=40_000 => 3,
        40_001..=400_000 => 2,
        _ => 1,
    }
}

/// The number of distinct pixels of a `size` image the points fall on (with `x`, `y` ranges
/// mapped onto the whole image).
fn distinct_cells(
    points: impl Iterator<Item = (f64, f64)>,
    x: (f64, f64),
    y: (f64, f64),
    size: (u32, u32),
) -> usize {
    let (w, h) = (size.0.max(1) as f64, size.1.max(1) as f64);
    let mut cells: Vec<u64> = points
        .map(|(a, b)| {
            let i = ((a - x.0) / (x.1 - x.0) * w).clamp(0.0, w) as u64;
            let j = ((b - y.0) / (y.1 - y.0) * h).clamp(0.0, h) as u64;
            (i << 32) | j
        })
        .collect();
    cells.sort_unstable();
    cells.dedup();
    cells.len()
}

/// One pass and its `(parameter, value)` columns.
type Pass = (Direction, (Vec<f64>, Vec<f64>));

/// Size and labels of the figures.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Width in pixels. Default 1600.
    pub width: u32,
    /// Height in pixels. Default 1000.
    pub height: u32,
    /// Axis label of the swept parameter. Default [`super::omega_label`] (`"Ω [-]"`).
    pub param_label: String,
    /// A caption above the plot (empty for none). Default empty.
    pub title: String,
}

impl Default for PlotOptions {
    fn default() -> Self {
        Self {
            width: 1600,
            height: 1000,
            param_label: super::omega_label().into(),
            title: String::new(),
        }
    }
}

/// The colour of a pass: blue for forward (and a single pass), red for backward.
fn colour(d: Direction) -> Rgb {
    match d {
        Direction::Independent | Direction::Forward => Rgb::BLUE,
        Direction::Backward => Rgb::RED,
    }
}

/// The range `[lo, hi]` of the finite values, widened by 4 % (and to a unit width when flat).
fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo <= hi) {
        return (-1.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(hi.abs()).max(1e-300) {
        let w = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return (lo - w, hi + w);
    }
    (lo - 0.04 * span, hi + 0.04 * span)
}

fn frame(opts: &PlotOptions, y_label: &str) -> Figure {
    Figure {
        size: (opts.width, opts.height),
        ..Figure::new(opts.title.as_str(), opts.param_label.as_str(), y_label)
    }
}

/// Draws the figure; without any series (every point failed) an empty frame with a note.
fn draw_or_empty(
    path: &Path,
    mut figure: Figure,
    mut series: Vec<Series<'_>>,
) -> Result<(), PlotError> {
    if series.is_empty() {
        let (x, y) = (
            figure.x_range.unwrap_or((0.0, 1.0)),
            figure.y_range.unwrap_or((0.0, 1.0)),
        );
        let (cx, cy) = (0.5 * (x.0 + x.1), 0.5 * (y.0 + y.1));
        figure.notes.push(plot::Note::new(
            x.0 + 0.35 * (x.1 - x.0),
            cy,
            "no successful point",
        ));
        series.push(Series::new(
            vec![cx],
            vec![cy],
            Style::Dots {
                color: Rgb(255, 255, 255),
                size: 1,
            },
        ));
    }
    plot::draw(path, &figure, &series)
}

/// The `(parameter, y)` Poincaré points of pass `d` (successful points only).
fn poincare(result: &SweepResult, d: Direction) -> (Vec<f64>, Vec<f64>) {
    result
        .pass(d)
        .filter_map(|p| p.result.outcome.as_ref().ok().map(|r| (p.param, r)))
        .flat_map(|(x, r)| r.poincare.iter().map(move |q| (x, q[0])))
        .filter(|(_, y)| y.is_finite())
        .unzip()
}

/// Draws both figures, `bifurcation.EXT` and `amplitude.EXT` (`ext` is `png` or `svg`), into
/// `dir`, the two at the same time (rayon).
pub fn draw_all(
    dir: &Path,
    ext: &str,
    result: &SweepResult,
    opts: &PlotOptions,
) -> Result<(), PlotError> {
    let file = |stem: &str| dir.join(format!("{stem}.{ext}"));
    let (b, a) = rayon::join(
        || bifurcation(&file(BIFURCATION_FILE), result, opts),
        || amplitude(&file(AMPLITUDE_FILE), result, opts),
    );
    b.and(a)
}

/// Draws `bifurcation.png` (see the module docs) to `path`.
pub fn bifurcation(path: &Path, result: &SweepResult, opts: &PlotOptions) -> Result<(), PlotError> {
    let dirs = result.mode.directions();
    let passes: Vec<Pass> = dirs.iter().map(|&d| (d, poincare(result, d))).collect();
    let x_range = padded_range(result.points.iter().map(|p| p.param));
    let y_range = padded_range(passes.iter().flat_map(|(_, (_, y))| y.iter().copied()));
    let distinct = distinct_cells(
        passes
            .iter()
            .flat_map(|(_, (x, y))| x.iter().copied().zip(y.iter().copied())),
        x_range,
        y_range,
        (opts.width, opts.height),
    );
    let dot = dot_size(distinct);
    // The legend (forward / backward) above the axes, off the data.
    let figure = Figure {
        x_range: Some(x_range),
        y_range: Some(y_range),
        legend: LegendPosition::Above,
        ..frame(opts, "Poincaré section y(2πn/Ω)")
    };
    let lambda: Vec<Pass> = dirs.iter().map(|&d| (d, lambda1(result, d))).collect();
    let two = passes.iter().filter(|(_, (x, _))| !x.is_empty()).count() > 1;
    let series: Vec<Series<'_>> = passes
        .into_iter()
        .filter(|(_, (x, _))| !x.is_empty())
        .map(|(d, (x, y))| {
            // With two passes the forward dots are one pixel larger, so that where both
            // passes agree the backward dot sits visibly inside the forward one.
            let size = if two && d == Direction::Forward {
                dot + if dot >= 3 { 2 } else { 1 }
            } else {
                dot
            };
            let s = Series::new(
                x,
                y,
                Style::Dots {
                    color: colour(d),
                    size,
                },
            );
            if two { s.with_label(d.name()) } else { s }
        })
        .collect();
    if lambda.iter().all(|(_, (x, _))| x.is_empty()) {
        return draw_or_empty(path, figure, series);
    }
    // Two panels sharing the parameter axis: the Poincaré points, then λ1.
    let cell = (opts.width, (opts.height * 7 / 10).max(300));
    // The panels share the parameter axis: its label under the lower one only.
    let top = Figure {
        size: cell,
        x_label: String::new(),
        ..figure
    };
    let l_range = padded_range(
        lambda
            .iter()
            .flat_map(|(_, (_, y))| y.iter().copied())
            .chain([0.0]),
    );
    let bottom = Figure {
        x_range: Some(x_range),
        y_range: Some(l_range),
        size: cell,
        legend: LegendPosition::Hidden,
        ..Figure::new(
            "",
            opts.param_label.as_str(),
            "largest Lyapunov exponent λ1",
        )
    };
    let mut lower = vec![Series::new(
        vec![x_range.0, x_range.1],
        vec![0.0, 0.0],
        Style::Line {
            color: Rgb::GREY,
            width: 1,
        },
    )];
    for (d, (x, y)) in lambda.into_iter().filter(|(_, (x, _))| !x.is_empty()) {
        lower.push(Series::new(
            x.clone(),
            y.clone(),
            Style::Line {
                color: colour(d),
                width: 1,
            },
        ));
        let s = Series::new(
            x,
            y,
            Style::Points {
                color: colour(d),
                radius: 3,
            },
        );
        // The upper panel's legend names the passes (same colours).
        lower.push(s);
    }
    plot::draw_panels(path, 2, 1, &[(top, series), (bottom, lower)])
}

/// The `(parameter, λ1)` of pass `d` (points with exponents only).
fn lambda1(result: &SweepResult, d: Direction) -> (Vec<f64>, Vec<f64>) {
    result
        .pass(d)
        .filter_map(|p| p.result.outcome.as_ref().ok().map(|r| (p.param, r)))
        .filter_map(|(x, r)| r.lyapunov.map(|e| (x, e.lambda[0])))
        .filter(|(_, l)| l.is_finite())
        .unzip()
}

/// Draws `amplitude.png` (see the module docs) to `path`.
pub fn amplitude(path: &Path, result: &SweepResult, opts: &PlotOptions) -> Result<(), PlotError> {
    let amp = |d: Direction| -> (Vec<f64>, Vec<f64>) {
        result
            .pass(d)
            .filter_map(|p| {
                p.result
                    .outcome
                    .as_ref()
                    .ok()
                    .map(|r| (p.param, r.amplitude))
            })
            .filter(|(_, a)| a.is_finite())
            .unzip()
    };
    let dirs = result.mode.directions();
    let passes: Vec<Pass> = dirs
        .iter()
        .map(|&d| (d, amp(d)))
        .filter(|(_, (x, _))| !x.is_empty())
        .collect();
    let (_, y1) = padded_range(
        passes
            .iter()
            .flat_map(|(_, (_, y))| y.iter().copied())
            .chain([0.0]),
    );
    // A legend only for two passes (one entry, "independent", says nothing), above the axes.
    let two = passes.len() > 1;
    let figure = Figure {
        x_range: Some(padded_range(result.points.iter().map(|p| p.param))),
        y_range: Some((0.0, y1)),
        legend: LegendPosition::Above,
        ..frame(opts, "amplitude (max y − min y)/2")
    };
    let scale = (opts.width as f64 / 1600.0)
        .min(opts.height as f64 / 1000.0)
        .max(0.4);
    let px = |v: f64| (v * scale).round().max(4.0) as u32;
    let series: Vec<Series<'_>> = passes
        .into_iter()
        .map(|(d, (x, y))| {
            let (shape, size) = if d == Direction::Backward {
                (MarkerShape::Star, px(15.0))
            } else {
                (MarkerShape::Circle, px(12.0))
            };
            let s = Series::new(
                x,
                y,
                Style::Markers {
                    color: colour(d),
                    shape,
                    size,
                    width: 2,
                },
            );
            if two { s.with_label(d.name()) } else { s }
        })
        .collect();
    draw_or_empty(path, figure, series)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_are_padded_and_never_empty() {
        assert_eq!(padded_range([0.0, 1.0].into_iter()), (-0.04, 1.04));
        assert_eq!(padded_range([f64::NAN].into_iter()), (-1.0, 1.0));
        assert_eq!(padded_range([2.0, 2.0].into_iter()), (1.9, 2.1));
        assert_eq!(padded_range([0.0].into_iter()), (-1.0, 1.0));
    }

    #[test]
    fn dots_shrink_as_the_cloud_grows() {
        let r = (0.0, 1.0);
        // 200 copies of 3 points: 3 cells, bold dots.
        let few = (0..600).map(|i| ([0.1, 0.5, 0.9][i % 3], 0.5));
        let d = distinct_cells(few, r, r, (100, 100));
        assert_eq!(d, 3);
        assert_eq!(dot_size(d), 5);
        // A 300 x 300 lattice on a 1000 x 1000 image: 90 000 cells.
        let cloud = (0..90_000).map(|k| ((k % 300) as f64 / 300.0, (k / 300) as f64 / 300.0));
        let d = distinct_cells(cloud, r, r, (1000, 1000));
        assert_eq!(d, 90_000);
        assert_eq!(dot_size(d), 2);
        assert_eq!(dot_size(1_000_000), 1);
    }
}
