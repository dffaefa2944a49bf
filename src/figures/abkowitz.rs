//! Figures of the Abkowitz results in the house figure style ([`super::chart`]): the
//! spiral curve with the H(r) fit (paper
//! Fig 2), the x–y track with ship outlines, time histories, and the reduced-vs-full overlay.
//!
//! Drawing reads only the plain result values that the CSV writers read. Each figure is written
//! to a temporary file next to its target and renamed into place ([`plot::draw`]), so a failed
//! run never leaves a half-written PNG.

use super::chart::{
    self as plot, Figure, LegendPosition, MarkerShape, PlotError, Rgb, Series, Style,
};
use crate::abkowitz::{Comparison, HFit, Spiral, TrackPoint, Units};
use std::path::Path;

const GREEN: Rgb = Rgb(20, 140, 60);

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

/// A log-axis range from the positive finite values: half a decade of room on each side.
fn log_range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = vals
        .filter(|v| v.is_finite() && *v > 0.0)
        .fold((f64::INFINITY, 0.0f64), |(a, b), v| (a.min(v), b.max(v)));
    if hi > 0.0 {
        (lo / 3.16, hi * 3.16)
    } else {
        (1e-3, 1.0)
    }
}

fn line(color: Rgb, width: u32) -> Style {
    Style::Line { color, width }
}

fn dashed(color: Rgb, width: u32) -> Style {
    Style::Dashed {
        color,
        width,
        dash: 12,
        gap: 8,
    }
}

/// The spiral curve: rudder angle (deg) against yaw rate (prime), stable branches solid blue,
/// unstable dashed red, folds marked, and the fit `δ = H(r)` overlaid when given. When the
/// curve has folds a second panel zooms into the hysteresis loop.
pub fn spiral(
    path: &Path,
    spiral: &Spiral,
    fit: Option<&HFit>,
    title: &str,
) -> Result<(), PlotError> {
    let full_x = range(spiral.points.iter().map(|p| p.r), 0.05);
    let full_y = range(spiral.points.iter().map(|p| p.delta.to_degrees()), 0.08);
    let mut panels = vec![spiral_panel(spiral, fit, full_x, full_y, title, true)];
    if !spiral.folds.is_empty() {
        let rmax = spiral.folds.iter().map(|f| f.r.abs()).fold(0.0, f64::max) * 2.5;
        let dmax = spiral
            .folds
            .iter()
            .map(|f| f.delta.to_degrees().abs())
            .fold(0.0, f64::max)
            * 3.0;
        if rmax > 0.0 && dmax > 0.0 {
            panels.push(spiral_panel(
                spiral,
                fit,
                (-rmax, rmax),
                (-dmax, dmax),
                "hysteresis loop (zoom)",
                false,
            ));
        }
    }
    let n = panels.len();
    plot::draw_panels(path, 1, n, &panels)
}

fn spiral_panel(
    spiral: &Spiral,
    fit: Option<&HFit>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    title: &str,
    legend: bool,
) -> (Figure, Vec<Series<'static>>) {
    let pts = &spiral.points;
    let figure = Figure {
        x_range: Some((x0, x1)),
        y_range: Some((y0, y1)),
        size: (1000, 760),
        legend: if legend {
            LegendPosition::Above
        } else {
            LegendPosition::Hidden
        },
        ..Figure::new(title, "yaw rate r\u{2032} = rL/U", "rudder angle δ (deg)")
    };
    // Runs of equal stability, each drawn from the last point of the previous run, joined per
    // class with NaN breaks.
    let mut class = [(Vec::new(), Vec::new()), (Vec::new(), Vec::new())];
    let mut i = 0;
    while i + 1 < pts.len() {
        let st = pts[i + 1].stable;
        let mut j = i + 1;
        while j + 1 < pts.len() && pts[j + 1].stable == st {
            j += 1;
        }
        let c = &mut class[usize::from(!st)];
        if !c.0.is_empty() {
            c.0.push(f64::NAN);
            c.1.push(f64::NAN);
        }
        for p in &pts[i..=j] {
            c.0.push(p.r);
            c.1.push(p.delta.to_degrees());
        }
        i = j;
    }
    let mut series = Vec::new();
    let [(sx, sy), (ux, uy)] = class;
    if sx.iter().any(|v: &f64| v.is_finite()) {
        series.push(Series::new(sx, sy, line(Rgb::BLUE, 3)).with_label("stable steady turn"));
    }
    if ux.iter().any(|v: &f64| v.is_finite()) {
        series.push(Series::new(ux, uy, dashed(Rgb::RED, 3)).with_label("unstable steady turn"));
    }
    if let Some(f) = fit {
        let n = 400;
        let (ra, rb) = (f.r_min.max(x0), f.r_max.min(x1));
        let (x, y): (Vec<f64>, Vec<f64>) = (0..=n)
            .map(|k| {
                let r = ra + (rb - ra) * k as f64 / n as f64;
                (r, f.curve().eval(r).to_degrees())
            })
            .unzip();
        if rb > ra {
            // The coefficients in the legend entry (a note inside the axes would cross the
            // curve or run out of the panel).
            series.push(Series::new(x, y, line(GREEN, 2)).with_label(format!(
                "cubic fit (rad): {}",
                coefficients([f.a, f.b, f.c, f.d])
            )));
        }
    }
    if !spiral.folds.is_empty() {
        let (x, y): (Vec<f64>, Vec<f64>) = spiral
            .folds
            .iter()
            .map(|f| (f.r, f.delta.to_degrees()))
            .unzip();
        series.push(
            Series::new(
                x,
                y,
                Style::Markers {
                    color: Rgb::BLACK,
                    shape: MarkerShape::Diamond,
                    size: 16,
                    width: 3,
                },
            )
            .with_label("fold"),
        );
    }
    (figure, series)
}

/// `a = …, b = …, c = …, d = …` of a cubic H(r): four decimals, a coefficient below 1e-9 of the
/// largest one (rounding noise of an odd-symmetric fit) written `0`.
fn coefficients(v: [f64; 4]) -> String {
    let top = v.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let one = |x: f64| {
        if x.abs() <= 1e-9 * top {
            "0".to_string()
        } else if x.abs() >= 1e-3 {
            format!("{x:.4}")
        } else {
            format!("{x:.2e}")
        }
    };
    ["a", "b", "c", "d"]
        .iter()
        .zip(v)
        .map(|(n, x)| format!("{n} = {}", one(x)))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The file stem of [`h_printed_vs_fit`].
pub const H_COMPARISON_FILE: &str = "h_printed_vs_fit";

/// Fig 2 beside the paper's Eq 12: the steady turns (rudder angle against yaw rate, as points),
/// the least-squares fit `fit` and the paper's printed `printed` H(r), both in rad and drawn in
/// degrees over the turns' range of r. The printed curve is clipped to the plot (it leaves the
/// rudder range: its slope at r = 0 is 1.6, the turns' about 1/K).
pub fn h_printed_vs_fit(
    path: &Path,
    turns: &[(f64, f64)],
    fit: &crate::ship::ManeuveringCurve,
    printed: &crate::ship::ManeuveringCurve,
    title: &str,
) -> Result<(), PlotError> {
    let x = range(turns.iter().map(|p| p.0), 0.05);
    let y = range(turns.iter().map(|p| p.1), 0.15);
    // The legend above the axes: its entries carry the coefficients, too long for a corner.
    let figure = Figure {
        x_range: Some(x),
        y_range: Some(y),
        size: (1000, 860),
        legend: LegendPosition::Above,
        ..Figure::new(title, "yaw rate r\u{2032} = rL/U", "rudder angle δ (deg)")
    };
    let n = 400;
    let curve = |h: &crate::ship::ManeuveringCurve| -> (Vec<f64>, Vec<f64>) {
        (0..=n)
            .map(|k| {
                let r = x.0 + (x.1 - x.0) * k as f64 / n as f64;
                let d = h.eval(r).to_degrees();
                (r, if d >= y.0 && d <= y.1 { d } else { f64::NAN })
            })
            .unzip()
    };
    let (tx, ty): (Vec<f64>, Vec<f64>) = turns.iter().copied().unzip();
    let (fx, fy) = curve(fit);
    let (px, py) = curve(printed);
    let series = vec![
        Series::new(
            tx,
            ty,
            Style::Markers {
                color: Rgb::BLUE,
                shape: MarkerShape::Circle,
                size: 7,
                width: 2,
            },
        )
        .with_label("Abkowitz steady turns (Table 1)"),
        Series::new(fx, fy, line(GREEN, 3)).with_label(format!(
            "least-squares fit: {}",
            coefficients([fit.a, fit.b, fit.c, fit.d])
        )),
        Series::new(px, py, dashed(Rgb::BLACK, 3)).with_label(format!(
            "paper Eq 12: a = {}, b = {}, c = {}, d = {}",
            printed.a, printed.b, printed.c, printed.d
        )),
    ];
    plot::draw(path, &figure, &series)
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
/// outline every `outline_every` seconds; an outline that would overlap one already drawn
/// (less than 3/4 of a ship length between their centres, as on the second lap of a turning circle)
/// is left out.
pub fn track(
    path: &Path,
    track: &[TrackPoint],
    units: &Units,
    outline_every: f64,
    title: &str,
) -> Result<(), PlotError> {
    let l = units.length_m;
    let (e, n): (Vec<f64>, Vec<f64>) = track
        .iter()
        .map(|p| (units.metres(p.y), units.metres(p.x)))
        .unzip();
    // Pad by a ship length so outlines fit.
    let (e0, e1) = range(e.iter().copied(), 0.0);
    let (n0, n1) = range(n.iter().copied(), 0.0);
    let figure = Figure {
        x_range: Some((e0 - l, e1 + l)),
        y_range: Some((n0 - l, n1 + l)),
        size: (1000, 1000),
        equal_aspect: true,
        legend: LegendPosition::Above,
        ..Figure::new(title, "y, east (m)", "x, north (m)")
    };
    let mut series = vec![Series::new(e, n, line(Rgb::BLUE, 2)).with_label("track")];
    let every = outline_every.max(units.time_s() * 1e-3);
    let mut next = track.first().map(|p| units.seconds(p.t)).unwrap_or(0.0);
    let mut drawn: Vec<(f64, f64)> = Vec::new();
    for p in track {
        let t = units.seconds(p.t);
        if t + 1e-9 < next {
            continue;
        }
        next += every;
        let (cn, ce) = (units.metres(p.x), units.metres(p.y));
        if !(cn.is_finite() && ce.is_finite() && p.psi.is_finite()) {
            continue;
        }
        if drawn
            .iter()
            .any(|&(a, b)| (a - cn).hypot(b - ce) < 0.75 * l)
        {
            continue;
        }
        drawn.push((cn, ce));
        let (x, y): (Vec<f64>, Vec<f64>) = outline(cn, ce, p.psi, l).into_iter().unzip();
        let s = Series::new(x, y, line(Rgb::BLACK, 2));
        series.push(if drawn.len() == 1 {
            s.with_label(format!("ship outline every {} s", fmt_g(every)))
        } else {
            s
        });
    }
    series.extend(imo_marks(track, units));
    plot::draw(path, &figure, &series)
}

/// The IMO turning-circle measures drawn on a track that turns through 180° (none otherwise):
/// the advance along the original course from the rudder execute to the 90° point, the
/// transfer across it to that point, and the tactical diameter across it to the 180° point,
/// each a dimension line labelled with its value (the measures of
/// [`crate::abkowitz::trials::turning_measures`], in metres).
fn imo_marks(track: &[TrackPoint], units: &Units) -> Vec<Series<'static>> {
    let Ok(m) = crate::abkowitz::trials::turning_measures(track, 2.0 * std::f64::consts::PI) else {
        return Vec::new();
    };
    let (Some(adv), Some(tr), Some(td), Some(p0)) =
        (m.advance, m.transfer, m.tactical_diameter, track.first())
    else {
        return Vec::new();
    };
    let (sn, cs) = p0.psi.sin_cos();
    // A point `a` along the original course and `c` across it (towards the turn), as
    // (east, north) metres.
    let at = |a: f64, c: f64| {
        let x = p0.x + a * cs - m.direction * c * sn;
        let y = p0.y + a * sn + m.direction * c * cs;
        (units.metres(y), units.metres(x))
    };
    let seg = |from: (f64, f64), to: (f64, f64), color: Rgb, label: String| {
        Series::new(
            vec![from.0, to.0],
            vec![from.1, to.1],
            Style::Dashed {
                color,
                width: 3,
                dash: 14,
                gap: 7,
            },
        )
        .with_label(label)
    };
    let orange = Rgb(230, 120, 0);
    let purple = Rgb(120, 50, 160);
    let p90 = at(adv, tr);
    // The dimension line of the tactical diameter stands at the 180° point (interpolated
    // between the samples around the crossing).
    let along = |p: &TrackPoint| (p.x - p0.x) * cs + (p.y - p0.y) * sn;
    let turned = |p: &TrackPoint| m.direction * (p.psi - p0.psi);
    let Some(k) = track
        .windows(2)
        .position(|w| turned(&w[1]) >= std::f64::consts::PI)
    else {
        return Vec::new();
    };
    let (a, b) = (&track[k], &track[k + 1]);
    let t = ((std::f64::consts::PI - turned(a)) / (turned(b) - turned(a))).clamp(0.0, 1.0);
    let a180 = along(a) + t * (along(b) - along(a));
    vec![
        seg(
            at(0.0, 0.0),
            at(adv, 0.0),
            GREEN,
            format!("advance {:.0} m", units.metres(adv)),
        ),
        seg(
            at(adv, 0.0),
            p90,
            orange,
            format!("transfer {:.0} m", units.metres(tr)),
        ),
        seg(
            at(a180, 0.0),
            at(a180, td),
            purple,
            format!("tactical diameter {:.0} m", units.metres(td)),
        ),
    ]
}

/// A short decimal: integers without a fraction, otherwise 3 significant digits.
fn fmt_g(v: f64) -> String {
    if (v - v.round()).abs() < 1e-9 * v.abs().max(1.0) {
        format!("{}", v.round())
    } else {
        format!("{v:.3}")
    }
}

/// Time histories of heading, rudder angle and yaw rate (degrees, deg/s, seconds); `levels`
/// draws horizontal reference lines (deg) in the heading panel (e.g. the zig-zag checks).
pub fn time_history(
    path: &Path,
    track: &[TrackPoint],
    units: &Units,
    levels: &[f64],
    title: &str,
) -> Result<(), PlotError> {
    let t: Vec<f64> = track.iter().map(|p| units.seconds(p.t)).collect();
    let (t0, t1) = range(t.iter().copied(), 0.0);
    type Getter = fn(&TrackPoint, &Units) -> f64;
    let rows: [(&str, Getter, Rgb); 3] = [
        ("heading ψ (deg)", |p, _| p.psi.to_degrees(), Rgb::BLUE),
        ("rudder δ (deg)", |p, _| p.delta.to_degrees(), Rgb::RED),
        ("yaw rate r (deg/s)", |p, u| u.deg_per_s(p.r), GREEN),
    ];
    let mut panels = Vec::new();
    for (k, (name, get, color)) in rows.into_iter().enumerate() {
        let vals: Vec<f64> = track.iter().map(|p| get(p, units)).collect();
        let extra: &[f64] = if k == 0 { levels } else { &[] };
        let (y0, y1) = range(vals.iter().chain(extra).copied(), 0.08);
        let figure = Figure {
            x_range: Some((t0, t1)),
            y_range: Some((y0, y1)),
            size: (1200, 460),
            legend: LegendPosition::Hidden,
            ..Figure::new(
                if k == 0 { title } else { "" },
                if k == 2 { "time (s)" } else { "" },
                name,
            )
        };
        let mut series: Vec<Series<'_>> = extra
            .iter()
            .map(|&lv| Series::new(vec![t0, t1], vec![lv, lv], dashed(Rgb::GREY, 1)))
            .collect();
        series.push(Series::new(t.clone(), vals, line(color, 2)));
        panels.push((figure, series));
    }
    plot::draw_panels(path, 3, 1, &panels)
}

/// The title of `compare_<t3>`: the run's title (preceded by "Reduced Eq 15 vs Abkowitz"
/// unless it names both models already, so that the comparison is said once) and the T3
/// variant with its value.
pub fn compare_title(run_title: &str, t3: &str, t3_value: f64) -> String {
    let lower = run_title.to_lowercase();
    let names_both = lower.contains("eq 15") && lower.contains("abkowitz");
    let head = if run_title.is_empty() {
        "Reduced Eq 15 vs Abkowitz".to_string()
    } else if names_both {
        run_title.to_string()
    } else {
        format!("Reduced Eq 15 vs Abkowitz — {run_title}")
    };
    format!("{head}, T3 {t3} ({t3_value:+.4})")
}

/// The reduced-vs-full overlay: yaw rates (deg/s) of both models at amplitude index `which` over
/// the last `periods` wave periods (top), and the relative RMS and peak differences against the
/// wave amplitude (bottom, both axes logarithmic).
pub fn compare(
    path: &Path,
    cmp: &Comparison,
    which: usize,
    periods: f64,
    units: &Units,
    title: &str,
) -> Result<(), PlotError> {
    let sr = cmp.series.get(which).ok_or_else(|| PlotError::NoData {
        path: path.to_path_buf(),
        message: format!("no series {which} (have {})", cmp.series.len()),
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
    let top = Figure {
        x_range: Some((t0, t1)),
        y_range: Some((y0, y1)),
        size: (1200, 700),
        legend: LegendPosition::Above,
        ..Figure::new(
            format!("{title}, wave amplitude {} m", sr.f),
            "time (s)",
            "yaw rate r (deg/s)",
        )
    };
    let mut panels = vec![(
        top,
        vec![
            Series::new(t.clone(), rf, line(Rgb::BLUE, 2)).with_label("Abkowitz 3-DOF"),
            Series::new(t, rr, dashed(Rgb::RED, 2)).with_label("reduced Eq 15"),
        ],
    )];
    let rel: Vec<(f64, f64, f64)> = cmp
        .rows
        .iter()
        .filter(|r| r.f > 0.0 && r.rms_full > 0.0 && r.peak_full > 0.0)
        .map(|r| (r.f, r.rms_diff / r.rms_full, r.peak_diff / r.peak_full))
        .filter(|r| r.0.is_finite() && (r.1 > 0.0 || r.2 > 0.0))
        .collect();
    if !rel.is_empty() {
        // Both axes logarithmic: the amplitudes are spaced by factors, and the differences
        // span decades. A tenth of a decade of room left and right of the amplitudes.
        let (f_lo, f_hi) = rel
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), r| {
                (lo.min(r.0), hi.max(r.0))
            });
        let bottom = Figure {
            x_range: Some((f_lo / 10f64.powf(0.1), f_hi * 10f64.powf(0.1))),
            log_x: true,
            // Half a decade below the smallest and above the largest difference.
            y_range: Some(log_range(rel.iter().flat_map(|r| [r.1, r.2]))),
            log_y: true,
            size: (1200, 700),
            legend: LegendPosition::Above,
            ..Figure::new("", "wave amplitude f (m)", "relative difference")
        };
        let pick = |k: usize| -> (Vec<f64>, Vec<f64>) {
            rel.iter()
                .map(|r| (r.0, if k == 1 { r.1 } else { r.2 }))
                .filter(|p| p.1 > 0.0 && p.1.is_finite())
                .unzip()
        };
        let mut series = Vec::new();
        for (k, color, shape, label) in [
            // Black and grey: blue and red name the two models in the panel above.
            (
                1,
                Rgb::BLACK,
                MarkerShape::Circle,
                "RMS(r_full − r_red) / RMS(r_full)",
            ),
            (
                2,
                Rgb::GREY,
                MarkerShape::Star,
                "max|r_full − r_red| / max|r_full|",
            ),
        ] {
            let (x, y) = pick(k);
            if x.is_empty() {
                continue;
            }
            series.push(Series::new(x.clone(), y.clone(), line(color, 2)));
            series.push(
                Series::new(
                    x,
                    y,
                    Style::Markers {
                        color,
                        shape,
                        size: 14,
                        width: 2,
                    },
                )
                .with_label(label),
            );
        }
        if !series.is_empty() {
            panels.push((bottom, series));
        }
    }
    let n = panels.len();
    plot::draw_panels(path, n, 1, &panels)
}

#[cfg(test)]
mod tests {
    use super::compare_title;

    #[test]
    fn the_compare_title_names_the_models_once() {
        let t = compare_title("Container ship: Eq 15 vs Abkowitz", "paper", -0.4064);
        assert_eq!(t, "Container ship: Eq 15 vs Abkowitz, T3 paper (-0.4064)");
        let t = compare_title("Container ship", "corrected", 0.4064);
        assert_eq!(
            t,
            "Reduced Eq 15 vs Abkowitz — Container ship, T3 corrected (+0.4064)"
        );
        assert_eq!(
            compare_title("", "paper", 0.0),
            "Reduced Eq 15 vs Abkowitz, T3 paper (+0.0000)"
        );
    }
}
