//! The figures of `yawdyn map`: one filled rectangle per cell ([`Style::Cells`]) on the two
//! parameter axes, coloured by
//! - [`periodicity`]: the period 1..p_max (one colour each), quasi-periodic, chaotic,
//!   undecided, diverged or failed, with a legend of the classes present;
//! - [`lambda1`]: λ1 on a diverging blue–white–red scale centred on 0 (symmetric about 0 up to
//!   the largest |λ1|), in [`SCALE_BINS`] bins, read from a colour bar right of the map;
//! - [`amplitude`]: the amplitude on a sequential scale from 0 to the largest amplitude;
//! - [`multistability`]: the number of distinct attractors the cell's initial states reach.
//!
//! Each cell spans half-way to its neighbours (so uneven `values` fill the plane too); a
//! log-spaced axis is drawn in log10 of the parameter. The legend of the classes sits above
//! the axes and the colour bar of a binned scale right of them, both outside the map.

use super::chart::{
    ColourBar, Figure, LegendPosition, Note, PlotError, Rgb, Series, Style, axes_px, draw, text_px,
    text_width,
};
use crate::lyapunov::Regime;
use crate::output::map::MapPixel;
use std::collections::BTreeMap;
use std::path::Path;

/// Stem of the periodicity map.
pub const PERIODICITY_FILE: &str = "periodicity";
/// Stem of the λ1 map.
pub const LAMBDA1_FILE: &str = "lambda1";
/// Stem of the amplitude map.
pub const AMPLITUDE_FILE: &str = "amplitude";
/// Stem of the multistability map.
pub const MULTISTABILITY_FILE: &str = "multistability";
/// Bins of the continuous colour scales (λ1, amplitude).
pub const SCALE_BINS: usize = 10;

/// What the map figures draw.
#[derive(Debug, Clone)]
pub struct MapFigure<'a> {
    /// Title.
    pub title: String,
    /// The x parameter's label.
    pub x_label: String,
    /// The y parameter's label.
    pub y_label: String,
    /// The x values, by index.
    pub x: &'a [f64],
    /// The y values, by index.
    pub y: &'a [f64],
    /// Draw x in log10.
    pub x_log: bool,
    /// Draw y in log10.
    pub y_log: bool,
    /// The largest period detected.
    pub p_max: usize,
    /// The cells, row by row (`i = iy · nx + ix`).
    pub cells: &'a [MapPixel],
    /// Table 3's band names of a sea-state axis, by index: `[x, y]` (`None`: a numeric axis).
    /// Each band's name is written on its column or row of cells.
    pub bands: [Option<&'a [String]>; 2],
}

/// Colours of periods 1, 2, ... (qualitative; period 1 a calm blue).
const PERIOD_COLOURS: [Rgb; 12] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
    Rgb(174, 199, 232),
    Rgb(255, 187, 120),
    Rgb(152, 223, 138),
    Rgb(197, 176, 213),
];
pub(crate) const QUASI: Rgb = Rgb(0, 90, 50);
pub(crate) const CHAOTIC: Rgb = Rgb(20, 20, 20);
pub(crate) const UNDECIDED: Rgb = Rgb(190, 190, 190);
pub(crate) const DIVERGED: Rgb = Rgb(214, 39, 40);
pub(crate) const FAILED: Rgb = Rgb(255, 200, 210);

/// The colour of period `p` (periods above the palette repeat it, darkened).
pub(crate) fn period_colour(p: usize) -> Rgb {
    let c = PERIOD_COLOURS[(p - 1) % PERIOD_COLOURS.len()];
    if p <= PERIOD_COLOURS.len() {
        c
    } else {
        Rgb(c.0 / 2, c.1 / 2, c.2 / 2)
    }
}

/// One axis in plot coordinates: each cell's centre and width.
struct Cells {
    centre: Vec<f64>,
    width: Vec<f64>,
    range: (f64, f64),
}

fn cells_of(values: &[f64], log: bool) -> Cells {
    let c: Vec<f64> = values
        .iter()
        .map(|&v| if log { v.log10() } else { v })
        .collect();
    let n = c.len();
    let mut edges = Vec::with_capacity(n + 1);
    if n == 1 {
        edges.extend([c[0] - 0.5, c[0] + 0.5]);
    } else {
        edges.push(c[0] - 0.5 * (c[1] - c[0]));
        edges.extend(c.windows(2).map(|w| 0.5 * (w[0] + w[1])));
        edges.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    }
    Cells {
        centre: edges.windows(2).map(|e| 0.5 * (e[0] + e[1])).collect(),
        width: edges.windows(2).map(|e| e[1] - e[0]).collect(),
        range: (edges[0], edges[n]),
    }
}

/// The frame of a grid of cells: title, axes and their values.
pub(crate) struct CellGrid<'a> {
    /// Title (the figure's name is appended).
    pub title: &'a str,
    /// The x label.
    pub x_label: &'a str,
    /// The y label.
    pub y_label: &'a str,
    /// The x values, by index.
    pub x: &'a [f64],
    /// The y values, by index.
    pub y: &'a [f64],
    /// Draw x in log10.
    pub x_log: bool,
    /// Draw y in log10.
    pub y_log: bool,
    /// Band names of a sea-state axis, by index: `[x, y]` (see [`MapFigure::bands`]).
    pub bands: [Option<&'a [String]>; 2],
}

/// Draws the cells of `g` (cell `i` at `(x[i % nx], y[i / nx])`, `n` cells), each in the class
/// `class(i)`: `(key, colour, legend label)`, the key ordering the legend; `extra` series are
/// drawn on top in plot coordinates. Classes with a label are in the legend above the axes,
/// outside the cells (the map fills its x range); a binned scale's classes (empty labels) are
/// read from `colour_bar` right of the axes.
pub(crate) fn draw_cells(
    path: &Path,
    g: &CellGrid<'_>,
    what: &str,
    n: usize,
    class: impl Fn(usize) -> (usize, Rgb, String),
    extra: Vec<Series<'_>>,
    colour_bar: Option<ColourBar>,
) -> Result<(), PlotError> {
    let (xs, ys) = (cells_of(g.x, g.x_log), cells_of(g.y, g.y_log));
    let nx = g.x.len();
    // Series by (class, cell width, cell height): one Style each.
    type Key = (usize, u64, u64);
    let mut groups: BTreeMap<Key, (Rgb, String, Vec<f64>, Vec<f64>)> = BTreeMap::new();
    for i in 0..n {
        let (ix, iy) = (i % nx, i / nx);
        if iy >= ys.centre.len() {
            break;
        }
        let (k, colour, label) = class(i);
        let key = (k, xs.width[ix].to_bits(), ys.width[iy].to_bits());
        let e = groups
            .entry(key)
            .or_insert_with(|| (colour, label, Vec::new(), Vec::new()));
        e.2.push(xs.centre[ix]);
        e.3.push(ys.centre[iy]);
    }
    let mut labelled = std::collections::BTreeSet::new();
    let mut series: Vec<Series<'_>> = groups
        .into_iter()
        .map(|((k, w, h), (color, label, x, y))| {
            let s = Series::new(
                x,
                y,
                Style::Cells {
                    color,
                    width: f64::from_bits(w),
                    height: f64::from_bits(h),
                },
            );
            if !label.is_empty() && labelled.insert(k) {
                s.with_label(label)
            } else {
                s
            }
        })
        .collect();
    series.extend(extra);
    let log = |l: &str, on: bool| {
        if on {
            format!("log10 {l}")
        } else {
            l.to_string()
        }
    };
    let (x0, x1) = xs.range;
    let mut figure = Figure {
        title: if g.title.is_empty() {
            what.to_string()
        } else {
            format!("{}: {what}", g.title)
        },
        x_label: band_label(log(g.x_label, g.x_log), g.bands[0].is_some()),
        y_label: band_label(log(g.y_label, g.y_log), g.bands[1].is_some()),
        x_range: Some((x0, x1)),
        y_range: Some(ys.range),
        legend: LegendPosition::Above,
        colour_bar,
        ..Figure::default()
    };
    if g.bands.iter().any(Option::is_some) {
        let axes = axes_px(&figure, &series)?;
        figure.notes = band_notes(g, &xs, &ys, axes, text_px(figure.size, figure.size.0, 1));
    }
    draw(path, &figure, &series)
}

/// The label of an axis, naming Table 3 on a sea-state axis.
fn band_label(label: String, bands: bool) -> String {
    if bands {
        format!("sea state, Table 3 ({label})")
    } else {
        label
    }
}

/// The names of a sea-state axis's bands, each at the start of its row (y) or column (x), on
/// axes of `axes` pixels (width, height) with notes `text` px high. A name that would touch the
/// one before it (Table 3's calm, smooth and slight bands are thin on a metre axis) is left
/// out; the axis still gives every band's height.
fn band_notes(g: &CellGrid<'_>, xs: &Cells, ys: &Cells, axes: (f64, f64), text: f64) -> Vec<Note> {
    let mut notes = Vec::new();
    if let Some(b) = g.bands[1] {
        let px = axes.1 / (ys.range.1 - ys.range.0);
        let mut last = f64::NEG_INFINITY;
        for (name, (c, h)) in b.iter().zip(ys.centre.iter().zip(&ys.width)) {
            let y = c - 0.25 * h;
            if (y - last) * px >= 1.2 * text {
                notes.push(Note::new(xs.range.0, y, name.clone()));
                last = y;
            }
        }
    }
    if let Some(b) = g.bands[0] {
        let px = axes.0 / (xs.range.1 - xs.range.0);
        let mut end = f64::NEG_INFINITY;
        for (name, (c, w)) in b.iter().zip(xs.centre.iter().zip(&xs.width)) {
            let x = c - 0.45 * w;
            if x * px >= end + 0.5 * text {
                notes.push(Note::new(x, ys.range.0, name.clone()));
                end = x * px + text_width(name, text);
            }
        }
    }
    notes
}

/// Draws `m` with each cell in the class `class(cell)` (see [`draw_cells`]).
fn draw_classes(
    path: &Path,
    m: &MapFigure<'_>,
    what: &str,
    colour_bar: Option<ColourBar>,
    class: impl Fn(&MapPixel) -> (usize, Rgb, String),
) -> Result<(), PlotError> {
    let g = CellGrid {
        title: &m.title,
        x_label: &m.x_label,
        y_label: &m.y_label,
        x: m.x,
        y: m.y,
        x_log: m.x_log,
        y_log: m.y_log,
        bands: m.bands,
    };
    draw_cells(
        path,
        &g,
        what,
        m.cells.len(),
        |i| class(&m.cells[i]),
        Vec::new(),
        colour_bar,
    )
}

/// The multistability map: the number of distinct attractors of each cell's initial states.
pub fn multistability(path: &Path, m: &MapFigure<'_>) -> Result<(), PlotError> {
    const COUNT: [Rgb; 5] = [
        Rgb(198, 219, 239),
        Rgb(253, 174, 97),
        Rgb(215, 48, 39),
        Rgb(117, 107, 177),
        Rgb(40, 20, 80),
    ];
    draw_classes(path, m, "distinct attractors", None, |c| {
        let n = c.attractors.max(1);
        let k = n.min(COUNT.len());
        let label = match n {
            1 => "1 attractor".to_string(),
            n if n >= COUNT.len() => format!("{} or more attractors", COUNT.len()),
            n => format!("{n} attractors"),
        };
        (k, COUNT[k - 1], label)
    })
}

/// The periodicity map (see the module docs).
pub fn periodicity(path: &Path, m: &MapFigure<'_>) -> Result<(), PlotError> {
    let extra = m.p_max + 1;
    draw_classes(path, m, "periodicity", None, |c| {
        match (c.regime, c.period) {
            (Regime::Periodic, Some(p)) if p >= 1 => (p, period_colour(p), format!("period {p}")),
            (Regime::QuasiPeriodic, _) => (extra, QUASI, "quasi-periodic".into()),
            (Regime::Chaotic, _) => (extra + 1, CHAOTIC, "chaotic".into()),
            (Regime::Diverged, _) => (extra + 3, DIVERGED, "diverged".into()),
            (Regime::Failed, _) => (extra + 4, FAILED, "failed".into()),
            _ => (extra + 2, UNDECIDED, "undecided".into()),
        }
    })
}

/// The bin of `v` in `SCALE_BINS` equal bins of `[lo, hi]`.
fn bin(v: f64, lo: f64, hi: f64) -> usize {
    let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
    ((t * SCALE_BINS as f64).floor().max(0.0) as usize).min(SCALE_BINS - 1)
}

fn lerp(a: Rgb, b: Rgb, t: f64) -> Rgb {
    let f = |x: u8, y: u8| (x as f64 + (y as f64 - x as f64) * t).round() as u8;
    Rgb(f(a.0, b.0), f(a.1, b.1), f(a.2, b.2))
}

/// A binned continuous scale: [`SCALE_BINS`] equal bins of `[lo, hi]`, bin `k` coloured
/// `colour(t)` at its centre `t = (k + 1/2) / SCALE_BINS`.
struct Scale {
    lo: f64,
    hi: f64,
    colours: Vec<Rgb>,
}

impl Scale {
    fn new(lo: f64, hi: f64, colour: impl Fn(f64) -> Rgb) -> Self {
        let colours = (0..SCALE_BINS)
            .map(|k| colour((k as f64 + 0.5) / SCALE_BINS as f64))
            .collect();
        Self { lo, hi, colours }
    }

    /// The class of a value (no legend label: the colour bar shows the bins).
    fn class(&self, v: f64) -> (usize, Rgb, String) {
        let k = bin(v, self.lo, self.hi);
        (k, self.colours[k], String::new())
    }

    /// The colour bar of the bins.
    fn bar(&self) -> ColourBar {
        ColourBar {
            colours: self.colours.clone(),
            lo: self.lo,
            hi: self.hi,
        }
    }
}

/// The λ1 map (see the module docs); cells without λ1 are grey.
pub fn lambda1(path: &Path, m: &MapFigure<'_>) -> Result<(), PlotError> {
    let top = m
        .cells
        .iter()
        .map(|c| c.lambda1.abs())
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-6);
    let (blue, white, red) = (Rgb(33, 102, 172), Rgb(247, 247, 247), Rgb(178, 24, 43));
    let scale = Scale::new(-top, top, |t| {
        // The bin centre in [-1, 1]: blue below 0, red above.
        let u = 2.0 * t - 1.0;
        if u < 0.0 {
            lerp(white, blue, -u)
        } else {
            lerp(white, red, u)
        }
    });
    let bar = Some(scale.bar());
    draw_classes(path, m, "largest Lyapunov exponent", bar, |c| {
        if c.lambda1.is_finite() {
            scale.class(c.lambda1)
        } else {
            (SCALE_BINS, UNDECIDED, "no λ1".into())
        }
    })
}

/// The amplitude map (see the module docs); failed cells are pink.
pub fn amplitude(path: &Path, m: &MapFigure<'_>) -> Result<(), PlotError> {
    let top = m
        .cells
        .iter()
        .map(|c| c.amplitude)
        .filter(|v| v.is_finite())
        .fold(0.0, f64::max)
        .max(1e-12);
    let (low, mid, high) = (Rgb(255, 255, 204), Rgb(65, 182, 196), Rgb(37, 52, 148));
    let scale = Scale::new(0.0, top, |t| {
        if t < 0.5 {
            lerp(low, mid, 2.0 * t)
        } else {
            lerp(mid, high, 2.0 * t - 1.0)
        }
    });
    let bar = Some(scale.bar());
    draw_classes(path, m, "amplitude", bar, |c| {
        if c.amplitude.is_finite() {
            scale.class(c.amplitude)
        } else {
            (SCALE_BINS, FAILED, "failed".into())
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_fill_the_axis_also_for_uneven_values() {
        let c = cells_of(&[0.0, 1.0, 3.0], false);
        assert_eq!(c.range, (-0.5, 4.0));
        assert_eq!(c.width, vec![1.0, 1.5, 2.0]);
        assert_eq!(c.centre, vec![0.0, 1.25, 3.0]);
        let l = cells_of(&[1.0, 10.0, 100.0], true);
        assert_eq!(l.centre, vec![0.0, 1.0, 2.0]);
    }

    #[test]
    fn scale_bins_cover_the_range() {
        assert_eq!(bin(-1.0, -1.0, 1.0), 0);
        assert_eq!(bin(1.0, -1.0, 1.0), SCALE_BINS - 1);
        assert_eq!(bin(0.0, -1.0, 1.0), SCALE_BINS / 2);
        assert_eq!(period_colour(1), PERIOD_COLOURS[0]);
        assert_ne!(period_colour(13), period_colour(1));
    }
}
