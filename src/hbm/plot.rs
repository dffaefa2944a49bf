//! `frequency_response.png` and `stability.png` (the paper's Figs 3(a), 3(b), 4), drawn with
//! plotters from the same [`Response`] values the CSV writers read.
//!
//! Stable parts are blue solid lines, unstable parts red dashed lines (the paper's colours),
//! folds black diamonds, period doublings green triangles, branch points magenta squares; a
//! sweep's amplitudes are red open circles. Each curve is labelled with its forcing F.

use super::output::{OutputError, SweepPoint, temp_name};
use super::{Response, ResponsePoint};
use crate::continuation::{SpecialKind, StabilityKind};
use plotters::prelude::*;
use std::path::Path;

const STABLE: RGBColor = RGBColor(31, 90, 200);
const UNSTABLE: RGBColor = RGBColor(215, 40, 40);
const UNKNOWN: RGBColor = RGBColor(90, 90, 90);
const FONT: &str = "sans-serif";

type ValueFn = fn(&nalgebra::Complex<f64>) -> f64;

/// Consecutive runs of equal stability, each run starting at the last point of the previous one
/// so the curve has no gaps.
fn runs<T: Copy>(
    points: &[ResponsePoint],
    f: impl Fn(&ResponsePoint) -> Option<T>,
) -> Vec<(Option<bool>, Vec<T>)> {
    let mut out: Vec<(Option<bool>, Vec<T>)> = Vec::new();
    let mut last: Option<T> = None;
    for p in points {
        let Some(v) = f(p) else {
            last = None;
            continue;
        };
        match out.last_mut() {
            Some((s, run)) if *s == p.stable && last.is_some() => run.push(v),
            _ => {
                let mut run = Vec::new();
                if let Some(l) = last {
                    run.push(l);
                }
                run.push(v);
                out.push((p.stable, run));
            }
        }
        last = Some(v);
    }
    out
}

fn style(stable: Option<bool>) -> RGBColor {
    match stable {
        Some(true) => STABLE,
        Some(false) => UNSTABLE,
        None => UNKNOWN,
    }
}

fn range_of(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = vals
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 {
        return (lo - 0.5, hi + 0.5);
    }
    (lo, hi)
}

fn plot_err(path: &Path) -> impl Fn(String) -> OutputError + '_ {
    move |message| OutputError::Plot {
        path: path.to_path_buf(),
        message,
    }
}

fn finish(tmp: &Path, path: &Path) -> Result<(), OutputError> {
    std::fs::rename(tmp, path).map_err(|source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// Draws the amplitude–frequency curves of all `responses` (one per forcing level) in one
/// figure, with an optional sweep overlay (points with status `ok`).
pub fn frequency_response_png(
    path: &Path,
    responses: &[Response],
    sweep: Option<&[SweepPoint]>,
    title: &str,
) -> Result<(), OutputError> {
    crate::output::font::ensure_font();
    let err = plot_err(path);
    let tmp = temp_name(path);
    {
        let root = BitMapBackend::new(&tmp, (1100, 760)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let sweep_ok: Vec<&SweepPoint> = sweep
            .unwrap_or(&[])
            .iter()
            .filter(|s| s.status == "ok" && s.param.is_finite() && s.amplitude.is_finite())
            .collect();
        let (x0, x1) = range_of(
            responses
                .iter()
                .flat_map(|r| r.points.iter().map(|p| p.omega))
                .chain(sweep_ok.iter().map(|s| s.param)),
        );
        let (_, y1) = range_of(
            responses
                .iter()
                .flat_map(|r| r.points.iter().map(|p| p.amplitude))
                .chain(sweep_ok.iter().map(|s| s.amplitude)),
        );
        let mut chart = ChartBuilder::on(&root)
            .caption(title, (FONT, 24))
            .margin(16)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(x0..x1, 0.0..y1 * 1.08)
            .map_err(|e| err(e.to_string()))?;
        chart
            .configure_mesh()
            .x_desc("Ω (forcing frequency)")
            .y_desc("amplitude (max y − min y)/2")
            .label_style((FONT, 16))
            .axis_desc_style((FONT, 18))
            .light_line_style(WHITE.mix(0.0))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        let mut labelled = [false; 3];
        for r in responses {
            for (st, run) in runs(&r.points, |p| Some((p.omega, p.amplitude))) {
                let c = style(st);
                let idx = match st {
                    Some(true) => 0,
                    Some(false) => 1,
                    None => 2,
                };
                let name = ["stable", "unstable", "stability not computed"][idx];
                let ann = if st == Some(false) {
                    chart.draw_series(DashedLineSeries::new(run, 7, 5, c.stroke_width(2)))
                } else {
                    chart.draw_series(LineSeries::new(run, c.stroke_width(2)))
                }
                .map_err(|e| err(e.to_string()))?;
                if !labelled[idx] {
                    labelled[idx] = true;
                    ann.label(name).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 24, y)], c.stroke_width(2))
                    });
                }
            }
            if let Some(pk) = r.peak {
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("F = {}", r.params.forcing),
                        (pk.omega + 0.012 * (x1 - x0), pk.amplitude + 0.01 * y1),
                        (FONT, 16).into_font().color(&BLACK),
                    )))
                    .map_err(|e| err(e.to_string()))?;
            }
        }
        let marks: [(SpecialKind, &str, RGBColor); 3] = [
            (SpecialKind::Fold, "fold", BLACK),
            (
                SpecialKind::PeriodDoubling,
                "period doubling",
                RGBColor(20, 150, 60),
            ),
            (
                SpecialKind::BranchPoint,
                "branch point",
                RGBColor(190, 30, 190),
            ),
        ];
        for (kind, name, c) in marks {
            let pts: Vec<(f64, f64)> = responses
                .iter()
                .flat_map(|r| r.special.iter())
                .filter(|s| s.kind == kind)
                .map(|s| (s.omega, s.amplitude))
                .collect();
            if pts.is_empty() {
                continue;
            }
            let ann = chart
                .draw_series(pts.iter().map(|&(x, y)| -> DynElement<_, _> {
                    match kind {
                        SpecialKind::Fold => {
                            Polygon::new(diamond(&(x, y), x1 - x0, y1), c.filled()).into_dyn()
                        }
                        SpecialKind::PeriodDoubling => {
                            TriangleMarker::new((x, y), 7, c.filled()).into_dyn()
                        }
                        _ => Rectangle::new(square(&(x, y), x1 - x0, y1), c.filled()).into_dyn(),
                    }
                }))
                .map_err(|e| err(e.to_string()))?;
            ann.label(name).legend(move |(x, y)| -> DynElement<_, _> {
                let (x, y) = (x + 12, y);
                match kind {
                    SpecialKind::Fold => Polygon::new(
                        vec![(x - 6, y), (x, y - 6), (x + 6, y), (x, y + 6)],
                        c.filled(),
                    )
                    .into_dyn(),
                    SpecialKind::PeriodDoubling => {
                        TriangleMarker::new((x, y), 7, c.filled()).into_dyn()
                    }
                    _ => Rectangle::new([(x - 5, y - 5), (x + 5, y + 5)], c.filled()).into_dyn(),
                }
            });
        }
        if !sweep_ok.is_empty() {
            chart
                .draw_series(
                    sweep_ok
                        .iter()
                        .map(|s| Circle::new((s.param, s.amplitude), 4, UNSTABLE.stroke_width(1))),
                )
                .map_err(|e| err(e.to_string()))?
                .label("time integration (sweep)")
                .legend(|(x, y)| Circle::new((x + 12, y), 4, UNSTABLE.stroke_width(1)));
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.9))
            .border_style(BLACK.mix(0.4))
            .label_font((FONT, 15))
            .draw()
            .map_err(|e| err(e.to_string()))?;
        root.present().map_err(|e| err(e.to_string()))?;
    }
    finish(&tmp, path)
}

fn diamond(c: &(f64, f64), xspan: f64, yspan: f64) -> Vec<(f64, f64)> {
    let (dx, dy) = (xspan * 0.006, yspan * 0.012);
    vec![
        (c.0 - dx, c.1),
        (c.0, c.1 + dy),
        (c.0 + dx, c.1),
        (c.0, c.1 - dy),
    ]
}

fn square(c: &(f64, f64), xspan: f64, yspan: f64) -> [(f64, f64); 2] {
    let (dx, dy) = (xspan * 0.004, yspan * 0.008);
    [(c.0 - dx, c.1 + dy), (c.0 + dx, c.1 - dy)]
}

/// Draws the stability of each response against Ω (one panel per forcing level): the real
/// parts of the slow-flow eigenvalues (line Re λ = 0) or the multipliers' moduli (line
/// |μ| = 1), blue where the solution is stable and red where it is not.
pub fn stability_png(path: &Path, responses: &[Response], title: &str) -> Result<(), OutputError> {
    crate::output::font::ensure_font();
    let err = plot_err(path);
    let tmp = temp_name(path);
    let n = responses.len().max(1);
    {
        let root = BitMapBackend::new(&tmp, (1100, (330 * n + 60) as u32)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(e.to_string()))?;
        let (top, body) = root.split_vertically(50);
        top.draw(&Text::new(
            title.to_string(),
            (20, 14),
            (FONT, 22).into_font().color(&BLACK),
        ))
        .map_err(|e| err(e.to_string()))?;
        let panels = body.split_evenly((n, 1));
        for (r, area) in responses.iter().zip(panels.iter()) {
            let kind = r.stability_kind();
            let (value, threshold, ylabel): (ValueFn, f64, &str) = match kind {
                Some(StabilityKind::Multipliers) => (|v| v.norm(), 1.0, "|μ| (Floquet)"),
                _ => (|v| v.re, 0.0, "Re λ (slow flow)"),
            };
            let vals = |i: usize| {
                move |p: &ResponsePoint| {
                    p.stability
                        .as_ref()
                        .and_then(|s| s.values.get(i))
                        .map(|v| (p.omega, value(v)))
                }
            };
            let (x0, x1) = range_of(r.points.iter().map(|p| p.omega));
            let (ylo, yhi) = range_of(
                r.points
                    .iter()
                    .flat_map(|p| p.stability.iter().flat_map(|s| s.values.iter().map(value)))
                    .chain(std::iter::once(threshold)),
            );
            let pad = 0.06 * (yhi - ylo);
            let mut chart = ChartBuilder::on(area)
                .caption(
                    format!("F = {}  ({})", r.params.forcing, r.method.name()),
                    (FONT, 18),
                )
                .margin(12)
                .x_label_area_size(42)
                .y_label_area_size(80)
                .build_cartesian_2d(x0..x1, (ylo - pad)..(yhi + pad))
                .map_err(|e| err(e.to_string()))?;
            chart
                .configure_mesh()
                .x_desc("Ω")
                .y_desc(ylabel)
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 16))
                .light_line_style(WHITE.mix(0.0))
                .draw()
                .map_err(|e| err(e.to_string()))?;
            chart
                .draw_series(LineSeries::new(
                    vec![(x0, threshold), (x1, threshold)],
                    BLACK.mix(0.6).stroke_width(1),
                ))
                .map_err(|e| err(e.to_string()))?;
            if kind.is_none() {
                continue;
            }
            for i in 0..2 {
                for (st, run) in runs(&r.points, vals(i)) {
                    let c = style(st);
                    if st == Some(false) {
                        chart.draw_series(DashedLineSeries::new(run, 7, 5, c.stroke_width(2)))
                    } else {
                        chart.draw_series(LineSeries::new(run, c.stroke_width(2)))
                    }
                    .map_err(|e| err(e.to_string()))?;
                }
            }
        }
        root.present().map_err(|e| err(e.to_string()))?;
    }
    finish(&tmp, path)
}
