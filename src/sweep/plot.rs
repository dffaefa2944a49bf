//! The sweep's figures, drawn from the same [`SweepResult`] the CSV writers read:
//! - `bifurcation.png`: the Poincaré points `y(t_n)` against the parameter (the paper's Fig 6
//!   and 11 style), one translucent dot of 2×2 pixels per point (single pixels above 3·10^5
//!   points), so that 10^5–10^6 points stay readable; forward and backward passes in two
//!   colours, the forward dots one pixel larger so that coinciding passes show both;
//! - `amplitude.png`: the response amplitude against the parameter, forward ○ and backward ✱
//!   (the paper's Fig 5(a) style).
//!
//! Failed points are left out of both (they are rows of `summary.csv`). Text uses the
//! embedded DejaVu Sans ([`crate::output::font::ensure_font`]).

use super::output::temp_path;
use super::run::{Direction, SweepResult};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};

/// File name of the bifurcation diagram.
pub const BIFURCATION_FILE: &str = "bifurcation.png";
/// File name of the amplitude plot.
pub const AMPLITUDE_FILE: &str = "amplitude.png";

/// A figure that could not be drawn or written.
#[derive(Debug, thiserror::Error)]
#[error("cannot draw {}: {message}", path.display())]
pub struct PlotError {
    /// The file.
    pub path: PathBuf,
    /// What went wrong.
    pub message: String,
}

/// Size and labels of the figures.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotOptions {
    /// Width in pixels. Default 1600.
    pub width: u32,
    /// Height in pixels. Default 1000.
    pub height: u32,
    /// Axis label of the swept parameter. Default `"Ω"`.
    pub param_label: String,
    /// A caption above the plot (empty for none). Default empty.
    pub title: String,
}

impl Default for PlotOptions {
    fn default() -> Self {
        Self {
            width: 1600,
            height: 1000,
            param_label: "Ω".into(),
            title: String::new(),
        }
    }
}

const FORWARD: RGBColor = RGBColor(31, 90, 200);
const BACKWARD: RGBColor = RGBColor(210, 40, 40);
const INDEPENDENT: RGBColor = RGBColor(0, 0, 0);

fn colour(d: Direction) -> RGBColor {
    match d {
        Direction::Independent => INDEPENDENT,
        Direction::Forward => FORWARD,
        Direction::Backward => BACKWARD,
    }
}

fn err(path: &Path) -> impl Fn(String) -> PlotError + '_ {
    move |message| PlotError {
        path: path.to_path_buf(),
        message,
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

/// Draws into a temporary file next to `path` and renames it into place.
fn draw_png<F>(path: &Path, opts: &PlotOptions, draw: F) -> Result<(), PlotError>
where
    F: FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
{
    crate::output::font::ensure_font();
    let tmp = temp_path(path);
    let res = (|| {
        let root = BitMapBackend::new(&tmp, (opts.width, opts.height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| e.to_string())?;
        draw(&root)?;
        root.present().map_err(|e| e.to_string())?;
        drop(root);
        std::fs::rename(&tmp, path).map_err(|e| e.to_string())
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res.map_err(err(path))
}

fn directions(result: &SweepResult) -> &'static [Direction] {
    result.mode.directions()
}

/// Draws `bifurcation.png` (see the module docs) to `path`.
pub fn bifurcation_png(
    path: &Path,
    result: &SweepResult,
    opts: &PlotOptions,
) -> Result<(), PlotError> {
    let n_points: usize = result
        .points
        .iter()
        .map(|p| p.result.outcome.as_ref().map_or(0, |r| r.poincare.len()))
        .sum();
    // Up to 3·10^5 points: 2×2-pixel dots; denser diagrams single, fainter pixels, so that
    // repeated points build up instead of blotting out the structure.
    let (dot, alpha) = if n_points > 300_000 {
        (1, 0.4)
    } else {
        (2, 0.6)
    };
    let (x0, x1) = padded_range(result.points.iter().map(|p| p.param));
    let (y0, y1) = padded_range(result.points.iter().flat_map(|p| {
        p.result
            .outcome
            .as_ref()
            .map(|r| r.poincare.iter().map(|q| q[0]).collect::<Vec<_>>())
            .unwrap_or_default()
    }));
    draw_png(path, opts, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(&opts.title, ("sans-serif", 28))
            .margin(24)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(opts.param_label.as_str())
            .y_desc("y(t_n), t_n = 2πn/Ω")
            .label_style(("sans-serif", 20))
            .axis_desc_style(("sans-serif", 24))
            .draw()
            .map_err(|e| e.to_string())?;
        let dirs = directions(result);
        for &d in dirs {
            let c = colour(d);
            let pts = result
                .pass(d)
                .filter_map(|p| p.result.outcome.as_ref().ok().map(|r| (p.param, r)))
                .flat_map(|(x, r)| r.poincare.iter().map(move |q| (x, q[0])));
            // With two passes the forward dots are one pixel larger, so that where both passes
            // agree the backward dot sits visibly inside the forward one.
            let dot = if d == Direction::Forward && dirs.len() > 1 {
                dot + 1
            } else {
                dot
            };
            let style = c.mix(alpha).filled();
            let series = if dot == 1 {
                chart.draw_series(pts.map(|(x, y)| Pixel::new((x, y), c.mix(alpha))))
            } else {
                chart.draw_series(pts.map(|(x, y)| {
                    EmptyElement::at((x, y)) + Rectangle::new([(0, 0), (dot - 1, dot - 1)], style)
                }))
            }
            .map_err(|e| e.to_string())?;
            if dirs.len() > 1 {
                series.label(d.name()).legend(move |(x, y)| {
                    Rectangle::new([(x - 6, y - 6), (x + 6, y + 6)], c.filled())
                });
            }
        }
        if dirs.len() > 1 {
            chart
                .configure_series_labels()
                .label_font(("sans-serif", 22))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(|e| e.to_string())?;
        }
        Ok(())
    })
}

/// Draws `amplitude.png` (see the module docs) to `path`.
pub fn amplitude_png(
    path: &Path,
    result: &SweepResult,
    opts: &PlotOptions,
) -> Result<(), PlotError> {
    let amp = |d: Direction| {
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
            .collect::<Vec<_>>()
    };
    let (x0, x1) = padded_range(result.points.iter().map(|p| p.param));
    let all: Vec<f64> = directions(result)
        .iter()
        .flat_map(|&d| amp(d))
        .map(|(_, a)| a)
        .collect();
    let (_, y1) = padded_range(all.iter().copied().chain([0.0]));
    draw_png(path, opts, |root| {
        let mut chart = ChartBuilder::on(root)
            .caption(&opts.title, ("sans-serif", 28))
            .margin(24)
            .x_label_area_size(60)
            .y_label_area_size(90)
            .build_cartesian_2d(x0..x1, 0.0..y1)
            .map_err(|e| e.to_string())?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(opts.param_label.as_str())
            .y_desc("amplitude (max y − min y)/2")
            .label_style(("sans-serif", 20))
            .axis_desc_style(("sans-serif", 24))
            .draw()
            .map_err(|e| e.to_string())?;
        for &d in directions(result) {
            let style = ShapeStyle::from(&colour(d)).stroke_width(2);
            // Backward ✱ (a six-armed asterisk of radius 6 px), otherwise ○ (radius 5 px).
            if d == Direction::Backward {
                chart
                    .draw_series(amp(d).into_iter().map(|p| {
                        EmptyElement::at(p) + PathElement::new(asterisk_path((0, 0), 6), style)
                    }))
                    .map_err(|e| e.to_string())?
                    .label(d.name())
                    .legend(move |p| PathElement::new(asterisk_path(p, 6), style));
            } else {
                chart
                    .draw_series(
                        amp(d)
                            .into_iter()
                            .map(|p| EmptyElement::at(p) + Circle::new((0, 0), 5, style)),
                    )
                    .map_err(|e| e.to_string())?
                    .label(d.name())
                    .legend(move |p| Circle::new(p, 5, style));
            }
        }
        chart
            .configure_series_labels()
            .label_font(("sans-serif", 22))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(|e| e.to_string())?;
        Ok(())
    })
}

/// The three strokes of a six-armed asterisk of radius `r` around `(x, y)` (pixels) as one
/// polyline.
fn asterisk_path((x, y): (i32, i32), r: i32) -> Vec<(i32, i32)> {
    let dx = (r as f64 * 0.866).round() as i32;
    let dy = (r as f64 * 0.5).round() as i32;
    vec![
        (x, y - r),
        (x, y + r),
        (x, y),
        (x - dx, y - dy),
        (x + dx, y + dy),
        (x, y),
        (x - dx, y + dy),
        (x + dx, y - dy),
    ]
}
