//! Figures of the Abkowitz results (plotters, PNG): the spiral curve with the H(r) fit (paper
//! Fig 2), the x–y track with ship outlines, time histories, and the reduced-vs-full overlay.
//!
//! Drawing reads only the plain result values that the CSV writers read. Each figure is written
//! to a temporary file next to its target and renamed into place, so a failed run never leaves
//! a half-written PNG.

use super::Units;
use super::compare::Comparison;
use super::fit::HFit;
use super::steady::Spiral;
use super::steering::TrackPoint;
use crate::output::font::ensure_font;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A figure could not be drawn or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("figure {path}: {what}")]
pub struct PlotError {
    /// The target file.
    pub path: String,
    /// What failed.
    pub what: String,
}

const FONT: &str = "sans-serif";
const BLUE_: RGBColor = RGBColor(31, 119, 180);
const RED_: RGBColor = RGBColor(214, 39, 40);
const GREEN_: RGBColor = RGBColor(44, 160, 44);
const GREY_: RGBColor = RGBColor(120, 120, 120);

fn err<E: std::fmt::Display>(path: &Path) -> impl Fn(E) -> PlotError + '_ {
    move |e| PlotError {
        path: path.display().to_string(),
        what: e.to_string(),
    }
}

/// Draws into a temporary PNG next to `path` with `draw`, then renames it to `path`.
fn render(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<BitMapBackend<'_>, Shift>) -> Result<(), String>,
) -> Result<(), PlotError> {
    ensure_font();
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "figure.png".into());
    let tmp = path.with_file_name(format!(".{name}.tmp.png"));
    {
        let root = BitMapBackend::new(&tmp, size).into_drawing_area();
        root.fill(&WHITE).map_err(err(path))?;
        draw(&root).map_err(err(path))?;
        root.present().map_err(err(path))?;
    }
    std::fs::rename(&tmp, path).map_err(err(path))?;
    Ok(())
}

fn s<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}

fn range(vals: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !(lo.is_finite() && hi.is_finite()) {
        return (-1.0, 1.0);
    }
    if hi - lo < 1e-12 {
        let c = 0.5 * (lo + hi);
        let w = c.abs().max(1e-3);
        return (c - w, c + w);
    }
    let p = pad * (hi - lo);
    (lo - p, hi + p)
}

/// The spiral curve: rudder angle (deg) against yaw rate (prime), stable branches solid, unstable
/// dashed, folds marked, and the fit `δ = H(r)` overlaid when given. When the curve has folds a
/// second panel zooms into the hysteresis loop.
pub fn spiral_png(
    path: &Path,
    spiral: &Spiral,
    fit: Option<&HFit>,
    title: &str,
) -> Result<(), PlotError> {
    let pts = &spiral.points;
    let full_x = range(pts.iter().map(|p| p.r), 0.05);
    let full_y = range(pts.iter().map(|p| p.delta.to_degrees()), 0.08);
    let zoom = if spiral.folds.is_empty() {
        None
    } else {
        let rmax = spiral.folds.iter().map(|f| f.r.abs()).fold(0.0, f64::max) * 2.5;
        let dmax = spiral
            .folds
            .iter()
            .map(|f| f.delta.to_degrees().abs())
            .fold(0.0, f64::max)
            * 3.0;
        Some(((-rmax, rmax), (-dmax, dmax)))
    };
    let size = if zoom.is_some() {
        (1400, 650)
    } else {
        (900, 650)
    };
    render(path, size, |root| {
        let area = root.titled(title, (FONT, 22)).map_err(s)?;
        let panels: Vec<_> = if let Some((zx, zy)) = zoom {
            let (a, b) = area.split_horizontally(800);
            vec![(a, full_x, full_y, true), (b, zx, zy, false)]
        } else {
            vec![(area, full_x, full_y, true)]
        };
        for (pa, (x0, x1), (y0, y1), legend) in panels {
            spiral_panel(&pa, spiral, fit, (x0, x1), (y0, y1), legend)?;
        }
        Ok(())
    })
}

fn spiral_panel(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    spiral: &Spiral,
    fit: Option<&HFit>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    legend: bool,
) -> Result<(), String> {
    let pts = &spiral.points;
    let mut chart = ChartBuilder::on(area)
        .caption(
            if legend { "" } else { "hysteresis loop (zoom)" },
            (FONT, 16),
        )
        .margin(15)
        .x_label_area_size(50)
        .y_label_area_size(65)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(s)?;
    chart
        .configure_mesh()
        .x_desc("yaw rate r' = r L/U")
        .y_desc("rudder angle δ (deg)")
        .label_style((FONT, 15))
        .axis_desc_style((FONT, 17))
        .draw()
        .map_err(s)?;
    // Runs of equal stability, each drawn from the last point of the previous run.
    let mut i = 0;
    let (mut stable_lab, mut unstable_lab) = (false, false);
    while i + 1 < pts.len() {
        let st = pts[i + 1].stable;
        let mut j = i + 1;
        while j + 1 < pts.len() && pts[j + 1].stable == st {
            j += 1;
        }
        let line: Vec<(f64, f64)> = pts[i..=j]
            .iter()
            .map(|p| (p.r, p.delta.to_degrees()))
            .collect();
        if st {
            let a = chart
                .draw_series(LineSeries::new(line, BLUE_.stroke_width(3)))
                .map_err(s)?;
            if !stable_lab {
                a.label("stable steady turn").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], BLUE_.stroke_width(3))
                });
                stable_lab = true;
            }
        } else {
            let a = chart
                .draw_series(DashedLineSeries::new(line, 8, 6, RED_.stroke_width(3)))
                .map_err(s)?;
            if !unstable_lab {
                a.label("unstable steady turn").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], RED_.stroke_width(3))
                });
                unstable_lab = true;
            }
        }
        i = j;
    }
    if let Some(f) = fit {
        let n = 400;
        let (ra, rb) = (f.r_min.max(x0), f.r_max.min(x1));
        let line: Vec<(f64, f64)> = (0..=n)
            .map(|k| {
                let r = ra + (rb - ra) * k as f64 / n as f64;
                (r, f.curve().eval(r).to_degrees())
            })
            .filter(|p| p.1 >= y0 && p.1 <= y1)
            .collect();
        chart
            .draw_series(LineSeries::new(line, GREEN_.stroke_width(2)))
            .map_err(s)?
            .label(format!(
                "fit δ = a r + b r² + c r³ + d (rad): a = {:.4}, b = {:.1e}, c = {:.4}, d = {:.1e}",
                f.a, f.b, f.c, f.d
            ))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], GREEN_.stroke_width(2)));
    }
    if !spiral.folds.is_empty() {
        chart
            .draw_series(
                spiral
                    .folds
                    .iter()
                    .map(|f| Circle::new((f.r, f.delta.to_degrees()), 6, BLACK.stroke_width(2))),
            )
            .map_err(s)?
            .label("fold")
            .legend(|(x, y)| Circle::new((x + 12, y), 5, BLACK.stroke_width(2)));
    }
    if legend {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FONT, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(s)?;
    }
    Ok(())
}

/// The hull outline of a ship of length `l` (m) at `(north, east)` with heading `psi`, as
/// (east, north) points: a pointed bow and a square stern, beam l/7.
fn outline(north: f64, east: f64, psi: f64, l: f64) -> Vec<(f64, f64)> {
    let b = l / 7.0;
    let body = [
        (0.5 * l, 0.0),
        (0.3 * l, 0.5 * b),
        (-0.5 * l, 0.5 * b),
        (-0.5 * l, -0.5 * b),
        (0.3 * l, -0.5 * b),
        (0.5 * l, 0.0),
    ];
    let (sn, cs) = psi.sin_cos();
    body.iter()
        .map(|&(bx, by)| {
            let n = north + bx * cs - by * sn;
            let e = east + bx * sn + by * cs;
            (e, n)
        })
        .collect()
}

/// The x–y track in metres (east to the right, north up) with equal axis scales and the ship's
/// outline every `outline_every` seconds.
pub fn track_png(
    path: &Path,
    track: &[TrackPoint],
    units: &Units,
    outline_every: f64,
    title: &str,
) -> Result<(), PlotError> {
    let l = units.length_m;
    let (e0, e1) = range(track.iter().map(|p| units.metres(p.y)), 0.0);
    let (n0, n1) = range(track.iter().map(|p| units.metres(p.x)), 0.0);
    // Pad by a ship length so outlines fit.
    let (mut e0, mut e1, mut n0, mut n1) = (e0 - l, e1 + l, n0 - l, n1 + l);
    let (w, h) = (900u32, 900u32);
    // Plotting area in pixels: size minus title (40), margins (15 each), label areas.
    let (pw, ph) = ((w - 30 - 75) as f64, (h - 40 - 30 - 50) as f64);
    let scale = ((e1 - e0) / pw).max((n1 - n0) / ph);
    let (ce, cn) = (0.5 * (e0 + e1), 0.5 * (n0 + n1));
    e0 = ce - 0.5 * scale * pw;
    e1 = ce + 0.5 * scale * pw;
    n0 = cn - 0.5 * scale * ph;
    n1 = cn + 0.5 * scale * ph;
    render(path, (w, h), |root| {
        let area = root.titled(title, (FONT, 22)).map_err(s)?;
        let mut chart = ChartBuilder::on(&area)
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(75)
            .build_cartesian_2d(e0..e1, n0..n1)
            .map_err(s)?;
        chart
            .configure_mesh()
            .x_desc("y, east (m)")
            .y_desc("x, north (m)")
            .label_style((FONT, 15))
            .axis_desc_style((FONT, 17))
            .draw()
            .map_err(s)?;
        chart
            .draw_series(LineSeries::new(
                track.iter().map(|p| (units.metres(p.y), units.metres(p.x))),
                BLUE_.stroke_width(2),
            ))
            .map_err(s)?;
        let every = outline_every.max(units.time_s() * 1e-3);
        let mut next = track.first().map(|p| units.seconds(p.t)).unwrap_or(0.0);
        for p in track {
            let t = units.seconds(p.t);
            if t + 1e-9 >= next {
                let o = outline(units.metres(p.x), units.metres(p.y), p.psi, l);
                chart
                    .draw_series(std::iter::once(PathElement::new(o, BLACK.stroke_width(2))))
                    .map_err(s)?;
                next += every;
            }
        }
        Ok(())
    })
}

/// Time histories of heading, rudder angle and yaw rate (degrees, deg/s, seconds); `levels`
/// draws horizontal reference lines (deg) in the heading panel (e.g. the zig-zag checks).
pub fn time_history_png(
    path: &Path,
    track: &[TrackPoint],
    units: &Units,
    levels: &[f64],
    title: &str,
) -> Result<(), PlotError> {
    let t: Vec<f64> = track.iter().map(|p| units.seconds(p.t)).collect();
    let (t0, t1) = range(t.iter().copied(), 0.0);
    type Getter = fn(&TrackPoint, &Units) -> f64;
    let panels: [(&str, Getter, RGBColor); 3] = [
        ("heading ψ (deg)", |p, _| p.psi.to_degrees(), BLUE_),
        ("rudder δ (deg)", |p, _| p.delta.to_degrees(), RED_),
        ("yaw rate r (deg/s)", |p, u| u.deg_per_s(p.r), GREEN_),
    ];
    render(path, (1000, 900), |root| {
        let area = root.titled(title, (FONT, 22)).map_err(s)?;
        let rows = area.split_evenly((3, 1));
        for (k, (name, get, col)) in panels.iter().enumerate() {
            let vals: Vec<f64> = track.iter().map(|p| get(p, units)).collect();
            let extra = if k == 0 { levels.to_vec() } else { vec![] };
            let (y0, y1) = range(vals.iter().chain(extra.iter()).copied(), 0.08);
            let mut chart = ChartBuilder::on(&rows[k])
                .margin(10)
                .x_label_area_size(if k == 2 { 45 } else { 25 })
                .y_label_area_size(70)
                .build_cartesian_2d(t0..t1, y0..y1)
                .map_err(s)?;
            let mut mesh = chart.configure_mesh();
            mesh.y_desc(*name)
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 15));
            if k == 2 {
                mesh.x_desc("time (s)");
            }
            mesh.draw().map_err(s)?;
            for &lv in &extra {
                chart
                    .draw_series(DashedLineSeries::new(
                        vec![(t0, lv), (t1, lv)],
                        6,
                        5,
                        GREY_.stroke_width(1),
                    ))
                    .map_err(s)?;
            }
            chart
                .draw_series(LineSeries::new(
                    t.iter().copied().zip(vals.iter().copied()),
                    col.stroke_width(2),
                ))
                .map_err(s)?;
        }
        Ok(())
    })
}

/// The reduced-vs-full overlay: yaw rates (deg/s) of both models at amplitude index `which` over
/// the last `periods` wave periods (top), and the relative RMS and peak differences against the
/// wave amplitude (bottom).
pub fn compare_png(
    path: &Path,
    cmp: &Comparison,
    which: usize,
    periods: f64,
    units: &Units,
    title: &str,
) -> Result<(), PlotError> {
    let sr = cmp.series.get(which).ok_or_else(|| PlotError {
        path: path.display().to_string(),
        what: format!("no series {which} (have {})", cmp.series.len()),
    })?;
    let t_last = sr.t.last().copied().unwrap_or(0.0);
    let from = t_last - periods * std::f64::consts::TAU / cmp.omega;
    let keep: Vec<usize> = (0..sr.t.len()).filter(|&i| sr.t[i] >= from).collect();
    let t: Vec<f64> = keep.iter().map(|&i| units.seconds(sr.t[i])).collect();
    let rf: Vec<f64> = keep
        .iter()
        .map(|&i| units.deg_per_s(sr.r_full[i]))
        .collect();
    let rr: Vec<f64> = keep
        .iter()
        .map(|&i| units.deg_per_s(sr.r_reduced[i]))
        .collect();
    let (t0, t1) = range(t.iter().copied(), 0.0);
    let (y0, y1) = range(rf.iter().chain(rr.iter()).copied(), 0.1);
    let rel: Vec<(f64, f64, f64)> = cmp
        .rows
        .iter()
        .filter(|r| r.f > 0.0 && r.rms_full > 0.0)
        .map(|r| (r.f, r.rms_diff / r.rms_full, r.peak_diff / r.peak_full))
        .collect();
    render(path, (1000, 850), |root| {
        let area = root.titled(title, (FONT, 22)).map_err(s)?;
        let (top, bottom) = area.split_vertically(470);
        let mut chart = ChartBuilder::on(&top)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .caption(format!("wave amplitude f = {}", sr.f), (FONT, 17))
            .build_cartesian_2d(t0..t1, y0..y1)
            .map_err(s)?;
        chart
            .configure_mesh()
            .x_desc("time (s)")
            .y_desc("yaw rate r (deg/s)")
            .label_style((FONT, 14))
            .axis_desc_style((FONT, 15))
            .draw()
            .map_err(s)?;
        chart
            .draw_series(LineSeries::new(
                t.iter().copied().zip(rf.iter().copied()),
                BLUE_.stroke_width(2),
            ))
            .map_err(s)?
            .label("Abkowitz 3-DOF")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], BLUE_.stroke_width(2)));
        chart
            .draw_series(DashedLineSeries::new(
                t.iter().copied().zip(rr.iter().copied()),
                7,
                4,
                RED_.stroke_width(2),
            ))
            .map_err(s)?
            .label("reduced Eq 15")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], RED_.stroke_width(2)));
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .label_font((FONT, 14))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .draw()
            .map_err(s)?;
        if !rel.is_empty() {
            let (f0, f1) = range(rel.iter().map(|r| r.0.log10()), 0.05);
            let (e0, e1) = range(
                rel.iter()
                    .flat_map(|r| [r.1, r.2])
                    .filter(|v| *v > 0.0)
                    .map(f64::log10),
                0.1,
            );
            let mut c2 = ChartBuilder::on(&bottom)
                .margin(12)
                .x_label_area_size(45)
                .y_label_area_size(70)
                .build_cartesian_2d(f0..f1, e0..e1)
                .map_err(s)?;
            c2.configure_mesh()
                .x_desc("log10 wave amplitude f")
                .y_desc("log10 relative difference")
                .label_style((FONT, 14))
                .axis_desc_style((FONT, 15))
                .draw()
                .map_err(s)?;
            let rms: Vec<(f64, f64)> = rel
                .iter()
                .filter(|r| r.1 > 0.0)
                .map(|r| (r.0.log10(), r.1.log10()))
                .collect();
            let peak: Vec<(f64, f64)> = rel
                .iter()
                .filter(|r| r.2 > 0.0)
                .map(|r| (r.0.log10(), r.2.log10()))
                .collect();
            c2.draw_series(LineSeries::new(rms.clone(), BLUE_.stroke_width(2)))
                .map_err(s)?
                .label("RMS(r_full - r_red) / RMS(r_full)")
                .legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 24, y)], BLUE_.stroke_width(2))
                });
            c2.draw_series(rms.iter().map(|&p| Circle::new(p, 4, BLUE_.filled())))
                .map_err(s)?;
            c2.draw_series(LineSeries::new(peak.clone(), RED_.stroke_width(2)))
                .map_err(s)?
                .label("max|r_full - r_red| / max|r_full|")
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], RED_.stroke_width(2)));
            c2.draw_series(peak.iter().map(|&p| Circle::new(p, 4, RED_.filled())))
                .map_err(s)?;
            c2.configure_series_labels()
                .position(SeriesLabelPosition::UpperLeft)
                .label_font((FONT, 14))
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()
                .map_err(s)?;
        }
        Ok(())
    })
}
