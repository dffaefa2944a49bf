//! `frequency_response.png` and `stability.png` (the paper's Figs 3(a), 3(b), 4), drawn in the
//! house figure style ([`super::chart`]) from the same [`Response`] values the CSV
//! writers read.
//!
//! Stable parts are blue solid lines, unstable parts red dashed lines (the paper's colours),
//! parts without a stability verdict grey; folds are black open diamonds, period doublings
//! green triangles, branch points magenta squares; a sweep's amplitudes are black open circles
//! (red means unstable only).
//! Each curve is labelled with its forcing F at its peak.

use super::chart::{
    self as plot, Band, Figure, LegendPosition, MarkerShape, Note, PlotError, Rgb, Series, Style,
};
use crate::continuation::{SpecialKind, StabilityKind};
use crate::hbm::{Response, ResponsePoint};
use crate::output::sweep::SummaryRow as SweepPoint;
use std::path::Path;

const UNKNOWN: Rgb = Rgb(110, 110, 110);
const GREEN: Rgb = Rgb(20, 140, 60);
const MAGENTA: Rgb = Rgb(180, 30, 180);
/// The shading of Ω windows with an unstable solution (a light tint of the unstable red).
const UNSTABLE_TINT: Rgb = Rgb(250, 208, 208);
/// The smallest drawn width of an unstable window, in pixels: a window of one continuation
/// point stays visible.
pub const MIN_WINDOW_PX: u32 = 7;

/// The Ω intervals `(first, last)` of consecutive unstable points of one branch, in the order
/// of the points (a single unstable point is `(Ω, Ω)`).
pub fn unstable_windows(points: &[ResponsePoint]) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = Vec::new();
    let mut open = false;
    for (i, p) in points.iter().enumerate() {
        let same_branch = i > 0 && points[i - 1].branch == p.branch;
        if p.stable == Some(false) && p.omega.is_finite() {
            match out.last_mut() {
                Some(w) if open && same_branch => {
                    w.0 = w.0.min(p.omega);
                    w.1 = w.1.max(p.omega);
                }
                _ => out.push((p.omega, p.omega)),
            }
            open = true;
        } else {
            open = false;
        }
    }
    out
}

type ValueFn = fn(&nalgebra::Complex<f64>) -> f64;

/// A run of equal stability: the class and its `(Ω, value)` points.
type Run = (Option<bool>, Vec<(f64, f64)>);

/// The three stability classes: stable, unstable, not computed.
const CLASSES: [Option<bool>; 3] = [Some(true), Some(false), None];

fn class_style(stable: Option<bool>) -> (Style, &'static str) {
    match stable {
        Some(true) => (
            Style::Line {
                color: Rgb::BLUE,
                width: 3,
            },
            "stable",
        ),
        Some(false) => (
            Style::Dashed {
                color: Rgb::RED,
                width: 3,
                dash: 12,
                gap: 8,
            },
            "unstable",
        ),
        None => (
            Style::Line {
                color: UNKNOWN,
                width: 2,
            },
            "stability not computed",
        ),
    }
}

/// Consecutive runs of equal stability, each run starting at the last point of the previous one
/// so the curve has no gaps.
fn runs<T: Copy>(
    points: &[ResponsePoint],
    f: impl Fn(&ResponsePoint) -> Option<T>,
) -> Vec<(Option<bool>, Vec<T>)> {
    let mut out: Vec<(Option<bool>, Vec<T>)> = Vec::new();
    let mut last: Option<T> = None;
    for (i, p) in points.iter().enumerate() {
        if i > 0 && points[i - 1].branch != p.branch {
            last = None; // a new branch: no line from the previous one
        }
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

/// The stability runs of one curve (an eigenvalue's real part or a multiplier's modulus against
/// Ω, from `runs`) with each joining segment coloured where the value crosses `threshold`:
/// the segment from the last point of one run to the first point of the next (the next run
/// starts with a copy of that last point) is split at its crossing of `threshold`
/// (interpolated linearly, or in the logarithm when `log`, as it is drawn), the part at
/// each end taking that end's class. A joining segment that does not cross the threshold is
/// drawn in the unstable style if either end is unstable, so that no stable-coloured line
/// reaches the unstable side.
fn split_at_threshold(mut runs: Vec<Run>, threshold: f64, log: bool) -> Vec<Run> {
    let g = |v: f64| {
        if log {
            v.ln() - threshold.ln()
        } else {
            v - threshold
        }
    };
    for k in 1..runs.len() {
        let (before, after) = runs.split_at_mut(k);
        let (prev_class, prev) = &mut before[k - 1];
        let (class, run) = &mut after[0];
        let (Some(&a), Some(&b)) = (prev.last(), run.get(1)) else {
            continue;
        };
        if run[0] != a {
            continue; // a fresh start (a new branch or after a gap), not a join
        }
        let (ga, gb) = (g(a.1), g(b.1));
        if ga.is_finite() && gb.is_finite() && ga != gb && (ga <= 0.0) != (gb <= 0.0) {
            let t = ga / (ga - gb);
            let c = (a.0 + t * (b.0 - a.0), threshold);
            prev.push(c);
            run[0] = c;
        } else if *prev_class == Some(false) && *class != Some(false) {
            // The whole joining segment goes to the unstable run before it.
            prev.push(b);
            run.remove(0);
        }
    }
    runs
}

/// Appends the runs of class `class` to `(x, y)`, separated by NaN (a break in the line).
fn append_class(xy: &mut (Vec<f64>, Vec<f64>), runs: &[Run], class: Option<bool>) {
    for (_, run) in runs.iter().filter(|(s, _)| *s == class) {
        if !xy.0.is_empty() {
            xy.0.push(f64::NAN);
            xy.1.push(f64::NAN);
        }
        for &(x, y) in run {
            xy.0.push(x);
            xy.1.push(y);
        }
    }
}

/// One series per stability class present in `runs`, labelled on first use.
fn class_series(runs: &[Run], series: &mut Vec<Series<'static>>, labelled: &mut [bool; 3]) {
    for (k, class) in CLASSES.into_iter().enumerate() {
        let mut xy = (Vec::new(), Vec::new());
        append_class(&mut xy, runs, class);
        if !xy.0.iter().any(|v| v.is_finite()) {
            continue;
        }
        let (style, name) = class_style(class);
        let s = Series::new(xy.0, xy.1, style);
        series.push(if labelled[k] {
            s
        } else {
            labelled[k] = true;
            s.with_label(name)
        });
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

/// The middles of the unstable runs whose extent is below `min_px` pixels at `px` pixels per
/// data unit (x, y).
fn short_runs(runs: &[Run], px: (f64, f64), min_px: f64) -> Vec<(f64, f64)> {
    runs.iter()
        .filter(|(class, pts)| *class == Some(false) && !pts.is_empty())
        .filter_map(|(_, pts)| {
            let (x0, x1) = range_of(pts.iter().map(|p| p.0));
            let (y0, y1) = range_of(pts.iter().map(|p| p.1));
            let single = pts.len() == 1 || (x1 - x0 < 1e-12 && y1 - y0 < 1e-12);
            let extent = if single {
                0.0
            } else {
                ((x1 - x0) * px.0).hypot((y1 - y0) * px.1)
            };
            (extent < min_px).then(|| pts[pts.len() / 2])
        })
        .collect()
}

/// Draws the amplitude–frequency curves of all `responses` (one per forcing level) in one
/// figure, with an optional sweep overlay (points with status `ok`).
pub fn frequency_response(
    path: &Path,
    responses: &[Response],
    sweep: Option<&[SweepPoint]>,
    title: &str,
) -> Result<(), PlotError> {
    let (figure, series) = response_figure(path, responses, sweep, title)?;
    plot::draw(path, &figure, &series)
}

/// The figure [`frequency_response`] draws, with its curves' labels placed.
fn response_figure(
    path: &Path,
    responses: &[Response],
    sweep: Option<&[SweepPoint]>,
    title: &str,
) -> Result<(Figure, Vec<Series<'static>>), PlotError> {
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
            .chain(sweep_ok.iter().map(|s| s.amplitude))
            .chain([0.0]),
    );
    let pad = 0.02 * (x1 - x0);
    let mut figure = Figure {
        x_range: Some((x0 - pad, x1 + pad)),
        y_range: Some((0.0, 1.1 * y1)),
        size: (1200, 800),
        // Above the axes: with every branch found the corners are not free.
        legend: LegendPosition::Above,
        ..Figure::new(title, super::omega_label(), "amplitude (max y − min y)/2")
    };
    let mut series: Vec<Series<'static>> = Vec::new();
    let mut labelled = [false; 3];
    // Unstable stretches too short to show their dashes (under MIN_WINDOW_PX on the page) are
    // circled.
    let k = plot::text_px(figure.size, figure.size.0, 1) / 28.0;
    let px = (
        (f64::from(figure.size.0) - 167.0 * k) / (x1 - x0 + 2.0 * pad),
        (f64::from(figure.size.1) - 179.0 * k) / (1.1 * y1),
    );
    let mut short: (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    // Each response's polylines (its connected runs), for placing its label.
    let mut curves: Vec<Vec<Vec<(f64, f64)>>> = Vec::new();
    for r in responses {
        let rs = runs(&r.points, |p| Some((p.omega, p.amplitude)));
        class_series(&rs, &mut series, &mut labelled);
        curves.push(rs.iter().map(|(_, run)| run.clone()).collect());
        for (q, c) in short_runs(&rs, px, f64::from(MIN_WINDOW_PX)) {
            short.0.push(q);
            short.1.push(c);
        }
    }
    if !short.0.is_empty() {
        series.push(
            Series::new(
                short.0,
                short.1,
                Style::Markers {
                    color: Rgb::RED,
                    shape: MarkerShape::Circle,
                    size: 26,
                    width: 3,
                },
            )
            .with_label("short unstable stretch"),
        );
    }
    let marks: [(SpecialKind, &str, Rgb, MarkerShape); 3] = [
        (SpecialKind::Fold, "fold", Rgb::BLACK, MarkerShape::Diamond),
        (
            SpecialKind::PeriodDoubling,
            "period doubling",
            GREEN,
            MarkerShape::Triangle,
        ),
        (
            SpecialKind::BranchPoint,
            "branch point",
            MAGENTA,
            MarkerShape::Square,
        ),
    ];
    for (kind, name, color, shape) in marks {
        let (x, y): (Vec<f64>, Vec<f64>) = responses
            .iter()
            .flat_map(|r| r.special.iter())
            .filter(|s| s.kind == kind)
            .map(|s| (s.omega, s.amplitude))
            .unzip();
        if x.iter()
            .zip(&y)
            .any(|(a, b)| a.is_finite() && b.is_finite())
        {
            series.push(
                Series::new(
                    x,
                    y,
                    Style::Markers {
                        color,
                        shape,
                        size: 18,
                        width: 3,
                    },
                )
                .with_label(name),
            );
        }
    }
    if !sweep_ok.is_empty() {
        let (x, y): (Vec<f64>, Vec<f64>) = sweep_ok.iter().map(|s| (s.param, s.amplitude)).unzip();
        series.push(
            Series::new(
                x,
                y,
                Style::Markers {
                    color: Rgb::BLACK,
                    shape: MarkerShape::Circle,
                    size: 11,
                    width: 2,
                },
            )
            .with_label("time integration (sweep)"),
        );
    }
    if series.is_empty() {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
            message: "nothing to plot: no response point and no sweep point".into(),
        });
    }
    // Each curve's "F = ..." label in free space next to its own curve (no other curve
    // nearer), else called out with a leader ending in a dot on its curve.
    let labels: Vec<(usize, (f64, f64), String)> = responses
        .iter()
        .enumerate()
        .filter_map(|(i, r)| {
            r.peak.map(|pk| {
                (
                    i,
                    (pk.omega, pk.amplitude),
                    format!("F = {}", r.params.forcing),
                )
            })
        })
        .collect();
    let mut layout = LabelLayout::new(&figure, &series)?;
    let mut dots: (Vec<f64>, Vec<f64>) = (Vec::new(), Vec::new());
    for (i, peak, text) in labels {
        let others: Vec<Vec<(f64, f64)>> = curves
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != i)
            .flat_map(|(_, c)| c.iter().cloned())
            .collect();
        let placed = layout.place_by_curve(peak, &text, &curves[i], &others);
        if let Some((from, to)) = placed.leader {
            series.push(Series::new(
                vec![from.0, to.0],
                vec![from.1, to.1],
                Style::Line {
                    color: LEADER,
                    width: 2,
                },
            ));
            dots.0.push(to.0);
            dots.1.push(to.1);
        }
        figure
            .notes
            .push(Note::new(placed.anchor.0, placed.anchor.1, text));
    }
    if !dots.0.is_empty() {
        series.push(Series::new(
            dots.0,
            dots.1,
            Style::Points {
                color: LEADER,
                radius: 5,
            },
        ));
    }
    Ok((figure, series))
}

/// The colour of a label's leader line and of the dot that ends it on the labelled curve.
const LEADER: Rgb = Rgb(40, 40, 40);

/// Where a curve's label went: the anchor of its text (data units, the lower left corner) and,
/// when it stands away from its curve, the leader from the text's box to the curve.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Placement {
    pub anchor: (f64, f64),
    /// `(from the box, to the curve)`, data units.
    pub leader: Option<((f64, f64), (f64, f64))>,
}

/// A box in pixels: (x0, y0, x1, y1).
type PxBox = (f64, f64, f64, f64);

/// Distance from `q` to the box `b`; 0 inside.
fn box_distance(q: (f64, f64), b: PxBox) -> f64 {
    let dx = (b.0 - q.0).max(q.0 - b.2).max(0.0);
    let dy = (b.1 - q.1).max(q.1 - b.3).max(0.0);
    dx.hypot(dy)
}

/// Whether the segments `a`–`b` and `c`–`d` cross.
fn segments_cross(a: (f64, f64), b: (f64, f64), c: (f64, f64), d: (f64, f64)) -> bool {
    let orient = |p: (f64, f64), q: (f64, f64), r: (f64, f64)| {
        (q.0 - p.0) * (r.1 - p.1) - (q.1 - p.1) * (r.0 - p.0)
    };
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// The clear space around a label's glyphs, in ems of its text: no curve, marker, leader or
/// other label comes nearer (the centre line of a curve stands its half width farther). At
/// 0.45 em (17 px in a 1200 px wide figure, 1.3 mm in print) a label reads as set apart from
/// the curve it names, not as touching it.
pub(crate) const LABEL_CLEAR_EM: f64 = 0.45;

/// The clear space between a label's glyphs and the axes' frame, in ems (the frame is no
/// curve a label could be read as naming). At least the glyphs' offset from the note's anchor
/// ([`plot::note_glyph_box`], 0.3 em), so that the anchor lies inside the axes (a note whose
/// anchor does not is not drawn; the search grid starts 1 px inside this).
const FRAME_CLEAR_EM: f64 = 0.3;

/// How far a label may stand from its own curve, beyond [`LABEL_CLEAR_EM`], and still be
/// beside it (no leader), in ems.
const BESIDE_EM: f64 = 0.7;

/// A label beside its curve stands at least this many times as far from every other curve
/// (plus [`LABEL_CLEAR_EM`]), so that it reads as its own curve's.
const BESIDE_RATIO: f64 = 2.0;

/// The gap between a label's glyphs and the start of its leader, in ems.
const LEADER_GAP_EM: f64 = 0.25;

/// Places text labels of a [`Figure`] in free space, in pixel estimates of its axes (the house
/// style's margins and note font): a label's glyph box ([`plot::note_glyph_box`]) keeps
/// [`LABEL_CLEAR_EM`] from every data point (and every segment between two, and every marker's
/// drawn extent), from the axes' edge and from the other labels.
struct LabelLayout {
    x0: f64,
    y0: f64,
    /// Pixels per data unit.
    sx: f64,
    sy: f64,
    width: f64,
    height: f64,
    /// Occupied points, in pixels from the axes' lower left corner, with the half width of
    /// what is drawn there (a line's, a marker's).
    points: Vec<(f64, f64, f64)>,
    /// Taken glyph boxes (x0, y0, x1, y1), pixels.
    boxes: Vec<PxBox>,
    /// The labels' text size, pixels.
    em: f64,
}

/// The half width in pixels of what `style` draws at a point.
fn drawn_radius(style: &Style) -> f64 {
    let r = match *style {
        Style::Line { width, .. } | Style::Dashed { width, .. } => f64::from(width) / 2.0,
        Style::Points { radius, .. } => f64::from(radius),
        Style::Markers { size, width, .. } => f64::from(size + width) / 2.0,
        Style::Dots { size, .. } => f64::from(size) / 2.0,
        _ => 1.0,
    };
    r.max(1.0)
}

impl LabelLayout {
    /// The axes of `figure` drawn with `series`, as the chart lays them out
    /// ([`plot::axes_px`]: less the title's lines, the legend's rows, the axis and tick
    /// labels).
    fn new(figure: &Figure, series: &[Series<'_>]) -> Result<Self, PlotError> {
        let em = plot::text_px(figure.size, figure.size.0, 1);
        let (width, height) = plot::axes_px(figure, series)?;
        let (x0, x1) = figure.x_range.unwrap_or((0.0, 1.0));
        let (y0, y1) = figure.y_range.unwrap_or((0.0, 1.0));
        let (sx, sy) = (width / (x1 - x0), height / (y1 - y0));
        let mut points = Vec::new();
        for s in series {
            let r = drawn_radius(&s.style);
            let px: Vec<(f64, f64)> =
                s.x.iter()
                    .zip(s.y.iter())
                    .map(|(x, y)| ((x - x0) * sx, (y - y0) * sy))
                    .collect();
            for (k, &p) in px.iter().enumerate() {
                if !(p.0.is_finite() && p.1.is_finite()) {
                    continue;
                }
                points.push((p.0, p.1, r));
                let joined = matches!(s.style, Style::Line { .. } | Style::Dashed { .. });
                if let Some(&q) = px.get(k + 1)
                    && joined
                    && q.0.is_finite()
                    && q.1.is_finite()
                {
                    // Fill long segments so that a label cannot sit on a line between points.
                    let n = (((q.0 - p.0).hypot(q.1 - p.1)) / 4.0).ceil() as usize;
                    for j in 1..n.min(2000) {
                        let t = j as f64 / n as f64;
                        points.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1), r));
                    }
                }
            }
        }
        Ok(Self {
            x0,
            y0,
            sx,
            sy,
            width,
            height,
            points,
            boxes: Vec::new(),
            em,
        })
    }

    /// The glyph box (pixels) of `text` anchored at `anchor` (pixels).
    fn glyph_box(&self, anchor: (f64, f64), text: &str) -> PxBox {
        let g = plot::note_glyph_box(text, self.em);
        (
            anchor.0 + g.0,
            anchor.1 + g.1,
            anchor.0 + g.2,
            anchor.1 + g.3,
        )
    }

    /// The anchor (pixels) whose glyph box is `bx`.
    fn anchor_of(&self, bx: PxBox, text: &str) -> (f64, f64) {
        let g = plot::note_glyph_box(text, self.em);
        (bx.0 - g.0, bx.1 - g.1)
    }

    /// The clear space around glyphs, pixels.
    fn clear(&self) -> f64 {
        LABEL_CLEAR_EM * self.em
    }

    /// The anchor of `text` nearest to `near` (data units) whose box is free; `near` itself
    /// when none is. The box is taken.
    fn place(&mut self, near: (f64, f64), text: &str) -> (f64, f64) {
        let p = self.to_px(near);
        let step = 0.4 * self.em;
        let mut candidates: Vec<(f64, f64)> = Vec::new();
        for i in -20..=20 {
            for j in -16..=6 {
                candidates.push((p.0 + step * f64::from(i), p.1 + step * f64::from(j)));
            }
        }
        candidates.sort_by(|a, b| {
            let d = |q: &(f64, f64)| (q.0 - p.0).hypot(1.5 * (q.1 - p.1));
            d(a).total_cmp(&d(b))
        });
        let a = candidates
            .into_iter()
            .find(|&a| self.is_free(self.glyph_box(a, text)))
            .unwrap_or(p);
        self.boxes.push(self.glyph_box(a, text));
        self.to_data(a)
    }

    /// Whether the glyph box `bx` (pixels) stands inside the axes, [`FRAME_CLEAR_EM`] from
    /// their frame, and clear of every data point and every other label by
    /// [`LABEL_CLEAR_EM`].
    fn is_free(&self, bx: PxBox) -> bool {
        let m = self.clear();
        let edge = FRAME_CLEAR_EM * self.em;
        bx.0 >= edge
            && bx.1 >= edge
            && bx.2 <= self.width - edge
            && bx.3 <= self.height - edge
            && !self
                .points
                .iter()
                .any(|q| box_distance((q.0, q.1), bx) < m + q.2)
            && !self
                .boxes
                .iter()
                .any(|o| bx.0 < o.2 + m && o.0 < bx.2 + m && bx.1 < o.3 + m && o.1 < bx.3 + m)
    }

    /// Polylines (data units) in pixels, each segment filled every 4 px.
    fn dense_px(&self, lines: &[Vec<(f64, f64)>]) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        for line in lines {
            let px: Vec<(f64, f64)> = line.iter().map(|&q| self.to_px(q)).collect();
            for (k, &p) in px.iter().enumerate() {
                if !(p.0.is_finite() && p.1.is_finite()) {
                    continue;
                }
                out.push(p);
                if let Some(&q) = px.get(k + 1).filter(|q| q.0.is_finite() && q.1.is_finite()) {
                    let n = ((q.0 - p.0).hypot(q.1 - p.1) / 4.0).ceil() as usize;
                    for j in 1..n.min(2000) {
                        let t = j as f64 / n as f64;
                        out.push((p.0 + t * (q.0 - p.0), p.1 + t * (q.1 - p.1)));
                    }
                }
            }
        }
        out
    }

    fn to_px(&self, q: (f64, f64)) -> (f64, f64) {
        ((q.0 - self.x0) * self.sx, (q.1 - self.y0) * self.sy)
    }

    fn to_data(&self, p: (f64, f64)) -> (f64, f64) {
        (p.0 / self.sx + self.x0, p.1 / self.sy + self.y0)
    }

    /// Places the label `text` of the curve `own` (polylines, data units) among the curves
    /// `others`, its glyph box always [`Self::is_free`]: in a box beside `own` (at most
    /// [`BESIDE_EM`] beyond the clear space) with no other curve nearly as near (the box's
    /// distance to any other curve at least [`BESIDE_RATIO`] times its distance to `own`, plus
    /// the clear space),
    /// the nearest such box to `peak`, moved within three grid steps to the free box nearest
    /// `own`; failing that, in a free box 0.85 em clear of the other curves with a leader to
    /// the nearest point of `own`, the leader crossing as few other curves as possible and
    /// then as short as possible; failing that (no free box at all), at [`Self::place`]'s
    /// spot near `peak` with a leader to it. The box (and the leader) are taken.
    fn place_by_curve(
        &mut self,
        peak: (f64, f64),
        text: &str,
        own: &[Vec<(f64, f64)>],
        others: &[Vec<(f64, f64)>],
    ) -> Placement {
        let em = self.em;
        let g = plot::note_glyph_box(text, em);
        let (bw, bh) = (g.2 - g.0, g.3 - g.1);
        let own_px = self.dense_px(own);
        let other_px = self.dense_px(others);
        let other_lines: Vec<Vec<(f64, f64)>> = others
            .iter()
            .map(|l| l.iter().map(|&q| self.to_px(q)).collect())
            .collect();
        let peak_px = self.to_px(peak);
        // A leader should end where its curve stands clear of the others: a penalty, in
        // pixels of leader length, for ends nearer than 0.7 em to another curve.
        let clear_end = 0.7 * em;
        let end_penalty: Vec<f64> = own_px
            .iter()
            .map(|q| {
                let c = other_px
                    .iter()
                    .map(|o| (o.0 - q.0).hypot(o.1 - q.1))
                    .fold(f64::INFINITY, f64::min);
                4.0 * (clear_end - c).max(0.0)
            })
            .collect();
        let nearest = |pts: &[(f64, f64)], bx| {
            pts.iter()
                .map(|&q| (box_distance(q, bx), q))
                .min_by(|a, b| a.0.total_cmp(&b.0))
        };
        let step = 0.25 * em;
        let (nx, ny) = (
            (self.width / step).floor() as i32,
            (self.height / step).floor() as i32,
        );
        let beside_max = self.clear() + BESIDE_EM * em + 2.0;
        let apart = 0.85 * em;
        // (score, box) of the best box beside the curve; (score, box, leader end) of the best
        // called-out one.
        let mut beside: Option<(f64, PxBox)> = None;
        // Every box beside the curve: (distance to the curve, its centre, the box).
        let mut besides: Vec<(f64, (f64, f64), PxBox)> = Vec::new();
        let mut called: Option<(f64, PxBox, (f64, f64))> = None;
        let start = FRAME_CLEAR_EM * em + 1.0;
        for i in 0..=nx {
            for j in 0..=ny {
                let (x, y) = (start + step * f64::from(i), start + step * f64::from(j));
                let bx = (x, y, x + bw, y + bh);
                if !self.is_free(bx) {
                    continue;
                }
                let Some((d_own, q)) = nearest(&own_px, bx) else {
                    continue;
                };
                let d_other = nearest(&other_px, bx).map_or(f64::INFINITY, |d| d.0);
                let centre = (x + bw / 2.0, y + bh / 2.0);
                let to_peak = (centre.0 - peak_px.0).hypot(centre.1 - peak_px.1);
                if d_own <= beside_max && d_other >= BESIDE_RATIO * d_own + self.clear() {
                    besides.push((d_own, centre, bx));
                    if beside.is_none_or(|b| to_peak < b.0) {
                        beside = Some((to_peak, bx));
                    }
                } else if beside.is_none() && d_other >= apart {
                    let (d_end, q) = own_px
                        .iter()
                        .zip(&end_penalty)
                        .map(|(&q, &pen)| (box_distance(q, bx) + pen, q))
                        .min_by(|a, b| a.0.total_cmp(&b.0))
                        .unwrap_or((d_own, q));
                    let from = self.leader_start(bx, q);
                    let crossings = other_lines
                        .iter()
                        .flat_map(|l| l.windows(2))
                        .filter(|w| segments_cross(from, q, w[0], w[1]))
                        .count();
                    let score = 2000.0 * crossings as f64 + d_end + 0.2 * to_peak;
                    if called.is_none_or(|c| score < c.0) {
                        called = Some((score, bx, q));
                    }
                }
            }
        }
        // The box nearest the peak, then moved as close to its curve as the free boxes around
        // it allow (within three grid steps), so that the label does not stand off its curve.
        if let Some((_, best)) = beside {
            let c = (best.0 + bw / 2.0, best.1 + bh / 2.0);
            let reach = 3.0 * step + 1e-9;
            beside = besides
                .iter()
                .filter(|b| (b.1.0 - c.0).abs() <= reach && (b.1.1 - c.1).abs() <= reach)
                .min_by(|a, b| a.0.total_cmp(&b.0))
                .map(|b| (b.0, b.2));
        }
        let (bx, end) = match (beside, called) {
            (Some((_, bx)), _) => (bx, None),
            (None, Some((_, bx, q))) => (bx, Some(q)),
            (None, None) => {
                let a = self.place(peak, text);
                let bx = self.glyph_box(self.to_px(a), text);
                self.boxes.pop();
                (bx, Some(peak_px))
            }
        };
        self.boxes.push(bx);
        let leader = end.map(|q| {
            let from = self.leader_start(bx, q);
            let n = ((q.0 - from.0).hypot(q.1 - from.1) / 4.0).ceil() as usize;
            for j in 0..=n {
                let t = j as f64 / n.max(1) as f64;
                self.points.push((
                    from.0 + t * (q.0 - from.0),
                    from.1 + t * (q.1 - from.1),
                    1.0,
                ));
            }
            (self.to_data(from), self.to_data(q))
        });
        Placement {
            anchor: self.to_data(self.anchor_of(bx, text)),
            leader,
        }
    }

    /// Where a leader from the glyph box `bx` to `q` starts: the point of the box grown by
    /// [`LEADER_GAP_EM`] nearest to `q`.
    fn leader_start(&self, bx: PxBox, q: (f64, f64)) -> (f64, f64) {
        let gap = LEADER_GAP_EM * self.em;
        (
            q.0.clamp(bx.0 - gap, bx.2 + gap),
            q.1.clamp(bx.1 - gap, bx.3 + gap),
        )
    }
}

/// Draws the stability of each response against Ω (one panel per forcing level): the real
/// parts of the slow-flow eigenvalues (line Re λ = 0) or the multipliers' moduli (line
/// |μ| = 1), blue solid where the solution is stable and red dashed where it is not.
pub fn stability(path: &Path, responses: &[Response], title: &str) -> Result<(), PlotError> {
    let mut panels: Vec<(Figure, Vec<Series<'static>>)> = Vec::new();
    for r in responses {
        let kind = r.stability_kind();
        let (value, threshold, ylabel): (ValueFn, f64, &str) = match kind {
            Some(StabilityKind::Multipliers) => (|v| v.norm(), 1.0, "Floquet |μ|"),
            _ => (|v| v.re, 0.0, "slow-flow Re λ"),
        };
        let (x0, x1) = range_of(r.points.iter().map(|p| p.omega));
        let values = || {
            r.points
                .iter()
                .flat_map(|p| p.stability.iter().flat_map(|s| s.values.iter().map(value)))
        };
        let multipliers = threshold == 1.0;
        let (ylo, yhi) = if multipliers {
            // |μ| on a log axis, so that both sides of |μ| = 1 get room however large the
            // unstable multipliers grow: the decades of the moduli, and at least one on each
            // side of 1.
            let positive = values().filter(|v| *v > 0.0 && v.is_finite());
            let (lo, hi) = positive.fold((1.0f64, 1.0f64), |(a, b), v| (a.min(v), b.max(v)));
            (lo.min(0.1) / 1.5, hi.max(10.0) * 1.5)
        } else {
            range_of(values().chain(std::iter::once(threshold)))
        };
        let pad = if multipliers { 0.0 } else { 0.06 * (yhi - ylo) };
        // The caller's title (it names the method) over the first panel only.
        let panel_title = if title.is_empty() {
            format!("F = {} ({})", r.params.forcing, r.method.name())
        } else if panels.is_empty() {
            format!("{title}: F = {}", r.params.forcing)
        } else {
            format!("F = {}", r.params.forcing)
        };
        let mut figure = Figure {
            x_range: Some((x0, x1)),
            y_range: Some((ylo - pad, yhi + pad)),
            log_y: multipliers,
            size: (1200, 800),
            legend: LegendPosition::Above,
            ..Figure::new(panel_title, super::omega_label(), ylabel)
        };
        // Ω windows with an unstable solution shaded, at least MIN_WINDOW_PX wide.
        figure.bands = unstable_windows(&r.points)
            .into_iter()
            .map(|(a, b)| Band {
                x0: a,
                x1: b,
                color: UNSTABLE_TINT,
                min_px: MIN_WINDOW_PX,
                label: Some("Ω with an unstable solution".into()),
            })
            .collect();
        let mut series = vec![
            Series::new(
                vec![x0, x1],
                vec![threshold, threshold],
                Style::Line {
                    color: Rgb::GREY,
                    width: 1,
                },
            )
            .with_label(if threshold == 0.0 {
                "Re λ = 0"
            } else {
                "|μ| = 1"
            }),
        ];
        if kind.is_none() {
            figure.notes.push(Note::new(
                x0 + 0.35 * (x1 - x0),
                threshold,
                "stability not computed",
            ));
        } else {
            let mut labelled = [false; 3];
            let n = r
                .points
                .iter()
                .filter_map(|p| p.stability.as_ref().map(|s| s.values.len()))
                .max()
                .unwrap_or(0);
            for i in 0..n {
                let rs = runs(&r.points, |p: &ResponsePoint| {
                    p.stability
                        .as_ref()
                        .and_then(|s| s.values.get(i))
                        .map(|v| (p.omega, value(v)))
                });
                let rs = split_at_threshold(rs, threshold, multipliers);
                class_series(&rs, &mut series, &mut labelled);
            }
        }
        panels.push((figure, series));
    }
    if panels.is_empty() {
        return Err(PlotError::NoData {
            path: path.to_path_buf(),
            message: "no response to plot".into(),
        });
    }
    let n = panels.len();
    plot::draw_panels(path, n, 1, &panels)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hbm::Harmonics;

    fn point(omega: f64, stable: bool, branch: usize) -> ResponsePoint {
        ResponsePoint {
            omega,
            amplitude: 1.0 + omega,
            series: Harmonics {
                a0: 0.0,
                cos: vec![1.0],
                sin: vec![0.0],
            },
            stable: Some(stable),
            n_unstable: usize::from(!stable),
            stability: None,
            highest_harmonic: 0.0,
            time_residual: 0.0,
            newton_iters: 1,
            branch,
        }
    }

    /// A window of a single unstable continuation point is found, drawn as a band at least
    /// MIN_WINDOW_PX wide, and circled on the frequency response.
    #[test]
    fn a_one_point_unstable_window_is_marked() {
        let pts: Vec<ResponsePoint> = (0..200)
            .map(|i| point(0.5 + 0.005 * i as f64, i != 120, 0))
            .chain([point(1.0, false, 1), point(1.1, false, 1)])
            .collect();
        let w = unstable_windows(&pts);
        assert_eq!(w.len(), 2, "{w:?}");
        assert!((w[0].0 - 1.1).abs() < 1e-12 && w[0].0 == w[0].1);
        assert_eq!(w[1], (1.0, 1.1));
        // One step of 0.005 at ~950 px over 1.0 of Ω: under 7 px, so circled; the long
        // window on branch 1 is not.
        let rs = runs(&pts, |p| Some((p.omega, p.amplitude)));
        let short = short_runs(&rs, (950.0, 200.0), f64::from(MIN_WINDOW_PX));
        assert_eq!(short.len(), 1, "{short:?}");
        assert!((short[0].0 - 1.1).abs() < 0.01);
        assert!(short_runs(&rs, (950.0, 200.0), 1.0).is_empty());
    }

    /// Fig 3's geometry: a small resonance curve nested under a big one. The big curve's
    /// label stands beside it (no leader) with no other curve near; the small one's, which
    /// has no free space of its own, stands clear of the big curve with a leader ending on
    /// the small curve, where that stands clear of the big one.
    #[test]
    fn each_label_belongs_to_its_own_curve() {
        let bell = |height: f64, width: f64| -> Vec<(f64, f64)> {
            (0..=400)
                .map(|i| {
                    let x = 0.4 + 1.0 * f64::from(i) / 400.0;
                    (x, height / (1.0 + ((x - 0.82) / width).powi(2)))
                })
                .collect()
        };
        let (big, small) = (bell(1.75, 0.06), bell(0.75, 0.04));
        let figure = Figure {
            x_range: Some((0.38, 1.42)),
            y_range: Some((0.0, 1.93)),
            size: (1200, 800),
            legend: LegendPosition::Above,
            ..Figure::new("t", "Ω", "a")
        };
        let series: Vec<Series<'static>> = [&big, &small]
            .iter()
            .map(|c| {
                let (x, y): (Vec<f64>, Vec<f64>) = c.iter().copied().unzip();
                Series::new(x, y, class_style(Some(true)).0)
            })
            .collect();
        let mut layout = LabelLayout::new(&figure, &series).unwrap();
        let dist = |layout: &LabelLayout, anchor: (f64, f64), text: &str, curve: &[(f64, f64)]| {
            let bx = layout.glyph_box(layout.to_px(anchor), text);
            layout
                .dense_px(&[curve.to_vec()])
                .into_iter()
                .map(|q| box_distance(q, bx))
                .fold(f64::INFINITY, f64::min)
        };
        let p = layout.place_by_curve(
            (0.82, 1.75),
            "F = 0.0358",
            std::slice::from_ref(&big),
            std::slice::from_ref(&small),
        );
        assert_eq!(p.leader, None, "{p:?}");
        let (own, other) = (
            dist(&layout, p.anchor, "F = 0.0358", &big),
            dist(&layout, p.anchor, "F = 0.0358", &small),
        );
        // Beside its curve with the clear space kept (0.5 em to the line's edge), and the
        // other curve much farther.
        let em = layout.em;
        assert!(
            own >= LABEL_CLEAR_EM * em + 1.5 && own <= (LABEL_CLEAR_EM + BESIDE_EM) * em + 2.0,
            "{own} (em {em})"
        );
        assert!(
            other >= BESIDE_RATIO * own + LABEL_CLEAR_EM * em,
            "{own} {other}"
        );
        let p = layout.place_by_curve(
            (0.82, 0.75),
            "F = 0.0143",
            std::slice::from_ref(&small),
            std::slice::from_ref(&big),
        );
        let (_, end) = p.leader.expect("a leader to the nested curve");
        let on_small = small
            .iter()
            .map(|q| ((q.0 - end.0) * layout.sx).hypot((q.1 - end.1) * layout.sy))
            .fold(f64::INFINITY, f64::min);
        let off_big = big
            .iter()
            .map(|q| ((q.0 - end.0) * layout.sx).hypot((q.1 - end.1) * layout.sy))
            .fold(f64::INFINITY, f64::min);
        assert!(on_small < 3.0, "the leader ends on its curve: {on_small}");
        assert!(off_big > 10.0, "where the other curve is not: {off_big}");
        let other = dist(&layout, p.anchor, "F = 0.0143", &big);
        assert!(
            other >= 0.85 * em,
            "the label stands clear of the other curve: {other}"
        );
        // Nor does it come near its own curve but through the leader.
        let own = dist(&layout, p.anchor, "F = 0.0143", &small);
        assert!(own >= LABEL_CLEAR_EM * em, "{own}");
    }

    /// Issue 14 (reviewer): Fig 4(a)'s "F = 0.08" stood about 10 px from a curve. On the
    /// rendered pixels of the real Fig 4(a) (the paper's one-harmonic balance, both forcing
    /// levels), every pixel of the labels' text (the pixels that change when the labels are
    /// drawn) stands at least 0.4 em from every pixel of a curve and 0.25 em from everything
    /// else drawn (fold markers, the frame; not the light grid), and each label stands beside
    /// its own curve, without a leader, much nearer to it than to the other curve.
    #[test]
    fn fig4a_labels_keep_clear_of_every_curve_on_the_pixels() {
        use crate::hbm::HbmOptions;
        use crate::models::DuffingParams;
        let o = HbmOptions {
            omega_min: 0.1,
            omega_max: 2.5,
            ..HbmOptions::default()
        };
        let responses: Vec<Response> = [0.08, 0.2]
            .iter()
            .map(|&forcing| {
                let p = DuffingParams {
                    gamma: 0.05,
                    alpha1: 0.1,
                    alpha2: 0.5,
                    delta: 0.0,
                    forcing,
                };
                crate::hbm::frequency_response(&p, &o).unwrap()
            })
            .collect();
        let title = "Fig 4(a): gamma = 0.05, alpha1 = 0.1, alpha2 = 0.5 — one-harmonic balance";
        let (figure, series) =
            response_figure(Path::new("fig4a.png"), &responses, None, title).unwrap();
        assert_eq!(figure.notes.len(), 2);
        assert!(
            !series
                .iter()
                .any(|s| matches!(s.style, Style::Line { color, .. } if color == LEADER)),
            "a label needed a leader"
        );
        // Beside its own curve: measured on the layout's pixels.
        let layout = LabelLayout::new(&figure, &series).unwrap();
        let em = layout.em;
        let curve = |r: &Response| -> Vec<Vec<(f64, f64)>> {
            runs(&r.points, |p| Some((p.omega, p.amplitude)))
                .into_iter()
                .map(|(_, run)| run)
                .collect()
        };
        let (xr, yr) = (figure.x_range.unwrap(), figure.y_range.unwrap());
        for (i, note) in figure.notes.iter().enumerate() {
            assert_eq!(note.text, format!("F = {}", responses[i].params.forcing));
            // Its anchor inside the axes, or it would not be drawn.
            assert!(
                note.x > xr.0 && note.x < xr.1 && note.y > yr.0 && note.y < yr.1,
                "{note:?} outside {xr:?} x {yr:?}"
            );
            let bx = layout.glyph_box(layout.to_px((note.x, note.y)), &note.text);
            let d = |r: &Response| {
                layout
                    .dense_px(&curve(r))
                    .into_iter()
                    .map(|q| box_distance(q, bx))
                    .fold(f64::INFINITY, f64::min)
            };
            let (own, other) = (d(&responses[i]), d(&responses[1 - i]));
            assert!(
                own <= (LABEL_CLEAR_EM + BESIDE_EM) * em + 2.0 && other >= BESIDE_RATIO * own,
                "{}: own curve {own} px, other {other} px",
                note.text
            );
        }
        // On the pixels.
        let with = plot::render_rgb(&figure, &series).unwrap();
        let mut bare = figure.clone();
        bare.notes.clear();
        let without = plot::render_rgb(&bare, &series).unwrap();
        let (w, h) = figure.size;
        // Drawn pixels: (x, y, whether coloured: a curve, not the black frame or markers).
        let (mut text, mut drawn) = (Vec::new(), Vec::new());
        for y in 0..h {
            for x in 0..w {
                let i = ((y * w + x) * 3) as usize;
                let c = &without[i..i + 3];
                if with[i..i + 3] != *c {
                    text.push((f64::from(x), f64::from(y)));
                } else if c.iter().any(|&v| v < 200) {
                    let (lo, hi) = (c.iter().min().unwrap(), c.iter().max().unwrap());
                    drawn.push((f64::from(x), f64::from(y), hi - lo > 40));
                }
            }
        }
        // Both labels drawn: their pixels lie on both sides of the middle of the image.
        let mid = f64::from(w) / 2.0;
        assert!(
            text.iter().filter(|t| t.0 < mid).count() > 150
                && text.iter().filter(|t| t.0 > mid).count() > 150,
            "the labels are drawn: {} px",
            text.len()
        );
        let nearest = |coloured_only: bool| {
            text.iter()
                .map(|t| {
                    drawn
                        .iter()
                        .filter(|d| d.2 || !coloured_only)
                        .filter(|d| (d.0 - t.0).abs() < 3.0 * em && (d.1 - t.1).abs() < 3.0 * em)
                        .map(|d| (d.0 - t.0).hypot(d.1 - t.1))
                        .fold(f64::INFINITY, f64::min)
                })
                .fold(f64::INFINITY, f64::min)
        };
        let (curves, anything) = (nearest(true), nearest(false));
        assert!(
            curves >= 0.4 * em,
            "a label's text is {curves} px from a curve (em {em} px)"
        );
        assert!(
            anything >= 0.25 * em,
            "a label's text is {anything} px from the frame or a marker (em {em} px)"
        );
    }

    /// Issue 14 (reviewer): at a fold the segment from the last stable point to the first
    /// unstable one was drawn in the stable colour up to Re λ > 0. Split at the crossing of 0,
    /// each part in its end's class; a join that does not cross is drawn unstable.
    #[test]
    fn stability_colour_changes_at_the_threshold_crossing() {
        let pts = [
            point(0.80, true, 0),
            point(0.82, true, 0),
            point(0.84, false, 0),
            point(0.86, false, 0),
            point(0.88, true, 0),
        ];
        // One eigenvalue crossing 0 between 0.82 and 0.84 (from -0.01 to 0.03), and back
        // between 0.86 and 0.88 (from 0.02 to -0.02).
        let re = [-0.02, -0.01, 0.03, 0.02, -0.02];
        let rs = runs(&pts, |p| {
            let i = pts.iter().position(|q| q.omega == p.omega)?;
            Some((p.omega, re[i]))
        });
        let rs = split_at_threshold(rs, 0.0, false);
        let close = |a: (f64, f64), b: (f64, f64)| (a.0 - b.0).abs() < 1e-12 && a.1.abs() < 1e-12;
        assert_eq!(rs.len(), 3);
        // The stable run ends at the crossing (Ω = 0.8225), the unstable one starts there.
        let c1 = (0.82 + 0.02 * 0.25, 0.0);
        let c2 = (0.86 + 0.02 * 0.5, 0.0);
        assert_eq!(rs[0].0, Some(true));
        assert!(close(*rs[0].1.last().unwrap(), c1), "{:?}", rs[0].1);
        assert_eq!(rs[1].0, Some(false));
        assert!(
            close(rs[1].1[0], c1) && close(*rs[1].1.last().unwrap(), c2),
            "{:?}",
            rs[1].1
        );
        assert_eq!(rs[2].0, Some(true));
        assert!(close(rs[2].1[0], c2), "{:?}", rs[2].1);
        // No stable point above 0, no unstable point below the stable side's ends.
        for (class, run) in &rs {
            if *class == Some(true) {
                assert!(run.iter().all(|p| p.1 <= 1e-12), "{run:?}");
            }
        }
        // An eigenvalue that stays negative: the joins go to the unstable run.
        let rs = runs(&pts, |p| Some((p.omega, -0.05)));
        let rs = split_at_threshold(rs, 0.0, false);
        assert_eq!(rs[0].1.last().unwrap().0, 0.82);
        assert_eq!(rs[1].1.first().unwrap().0, 0.82);
        assert_eq!(rs[1].1.last().unwrap().0, 0.88);
        assert_eq!(rs[2].1, vec![(0.88, -0.05)]);
        // Multipliers on a log axis: the crossing of |μ| = 1 is interpolated in ln |μ|.
        let mu = [0.5, 0.5, 4.0, 4.0, 0.5];
        let rs = runs(&pts, |p| {
            let i = pts.iter().position(|q| q.omega == p.omega)?;
            Some((p.omega, mu[i]))
        });
        let rs = split_at_threshold(rs, 1.0, true);
        let c = *rs[0].1.last().unwrap();
        assert!(
            (c.0 - (0.82 + 0.02 / 3.0)).abs() < 1e-12 && c.1 == 1.0,
            "{c:?}"
        );
    }

    #[test]
    fn classes_are_joined_with_breaks() {
        let runs = vec![
            (Some(true), vec![(0.0, 1.0), (1.0, 2.0)]),
            (Some(false), vec![(1.0, 2.0), (2.0, 3.0)]),
            (Some(true), vec![(2.0, 3.0), (3.0, 1.0)]),
        ];
        let mut xy = (Vec::new(), Vec::new());
        append_class(&mut xy, &runs, Some(true));
        assert_eq!(xy.0.len(), 5);
        assert!(xy.0[2].is_nan());
        let mut series = Vec::new();
        let mut labelled = [false; 3];
        class_series(&runs, &mut series, &mut labelled);
        class_series(&runs, &mut series, &mut labelled);
        assert_eq!(series.len(), 4);
        let labels: Vec<_> = series.iter().map(|s| s.label.clone()).collect();
        assert_eq!(
            labels,
            vec![Some("stable".into()), Some("unstable".into()), None, None]
        );
    }
}
