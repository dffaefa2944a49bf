//! Figures as PNG or SVG: a small figure API on plotters' bitmap and SVG backends, and the three
//! figures of a time integration in the style of the paper's Figs 8-10 (time history, phase
//! plane with Poincaré points, power spectrum).
//!
//! A figure is plain data: a [`Figure`] (title, axis labels, optional ranges, log y, size,
//! legend corner) and a slice of [`Series`] (x, y, [`Style`], optional label). [`draw`] renders
//! one figure, [`draw_panels`] a grid of them into one file; the file's extension picks the
//! format (`.svg`: SVG, anything else: PNG). The `*_figure` functions build the
//! standard figures so that callers can adjust them (title, ranges) or combine them into panels;
//! the `draw_*` functions render them directly.
//!
//! Rendering rules:
//! - Text is set with ab_glyph straight from the embedded DejaVu Sans ([`super::font::sans`]),
//!   so the output does not depend on system fonts and is byte-identical across runs and
//!   machines.
//!   In an SVG the same layout is kept, and each string is a real `<text>` element placed at the
//!   baseline origin the PNG uses (font `DejaVu Sans`, sized to the same em).
//! - An SVG has the PNG's layout: the same pixel coordinates, lines as polylines of the PNG's
//!   width, dots as squares, one element per distinct pixel centre.
//!   plotters draws only pixels, lines and circles here; the axes, ticks and labels are laid out
//!   by this module (plotters 0.3.7's own text drops each glyph's left bearing).
//! - Points with a non-finite x or y are skipped; a line is broken there. A series without any
//!   finite point, mismatched x/y lengths, an invalid range or size are [`PlotError`]s.
//! - On a log y axis, values below the floor (the lower end of `y_range`, else
//!   [`LOG_FLOOR_REL`] times the largest positive value), including zeros and negative
//!   values, are drawn at the floor.
//! - Lines are clipped to the axes rectangle (not pinned to its border) when ranges are given.
//! - Each file is written by [`crate::output::write_atomic`] (temporary sibling, fsync,
//!   rename), so an error never leaves a half-written figure under the final name.

use crate::analysis::spectrum::Spectrum;
use ab_glyph::{Font, FontRef, GlyphId, PxScale, ScaleFont, point};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::borrow::Cow;
use std::cell::RefCell;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// On a log y axis without an explicit range, the floor is this times the largest value.
pub const LOG_FLOOR_REL: f64 = 1e-12;

/// The smallest and largest side of a figure (or panel) in pixels.
pub const SIZE_LIMITS: (u32, u32) = (64, 16384);

/// The smallest text (tick labels, legends, notes) of every figure, in points at print size
/// (titles and axis labels are larger): see [`min_text_px`] for the print size.
pub const MIN_TEXT_PT: f64 = 8.0;

/// The printed width of a figure one panel wide: a journal's column, 3.5 in.
pub const COLUMN_WIDTH_PT: f64 = 252.0;

/// The printed width of a figure with two or more panels side by side: a journal's full text
/// width (two columns), 7 in.
pub const TEXT_WIDTH_PT: f64 = 504.0;

/// The smallest text size in pixels of an image `width` pixels wide with `cols` panels side by
/// side: [`MIN_TEXT_PT`] when the image is printed [`COLUMN_WIDTH_PT`] wide (one panel column)
/// or [`TEXT_WIDTH_PT`] wide (more), that is `8 · width / 252` or `8 · width / 504` pixels
/// (38 px for a 1200 px wide figure, 57 px for three 1200 px panels in a row).
pub fn min_text_px(width: u32, cols: usize) -> f64 {
    let printed = if cols > 1 {
        TEXT_WIDTH_PT
    } else {
        COLUMN_WIDTH_PT
    };
    MIN_TEXT_PT * f64::from(width) / printed
}

/// The size in pixels of the smallest text ([`MIN_TEXT_PT`]: tick labels, legends, notes) in a
/// panel of `size` pixels that is one of `cols` panels side by side in an image `image_width`
/// pixels wide (a single figure: its own width and `cols = 1`).
pub fn text_px(size: (u32, u32), image_width: u32, cols: usize) -> f64 {
    f64::from(Metrics::new(text_scale(size, image_width, cols)).tick)
}

/// The advance width in pixels of `text` set in the embedded font at `px` pixels (the size
/// [`text_px`] gives), for callers that place labels in free space.
pub fn text_width(text: &str, px: f64) -> f64 {
    match typeface() {
        Some(face) => Typesetter::new(face, px as f32, &Mode::Raster).width(text),
        None => 0.6 * px * text.chars().count() as f64,
    }
}

/// How far a [`Note`]'s text stands right of and above its anchor, in ems of its text.
const NOTE_OFFSET_EM: f64 = 0.3;

/// The box the glyphs of a [`Note`] `text` set at `px` pixels (the size [`text_px`] gives)
/// cover, in pixels from the note's anchor, x right and y up: `(left, bottom, right, top)`,
/// from the text's start to its advance width and from its baseline to the digits' height (the
/// capitals'). Descenders, which the curve labels ("F = 0.2") do not have, reach below it.
pub fn note_glyph_box(text: &str, px: f64) -> (f64, f64, f64, f64) {
    let off = NOTE_OFFSET_EM * px;
    let height = match typeface() {
        Some(face) => Typesetter::new(face, px as f32, &Mode::Raster).digit_height(),
        None => 0.7 * px,
    };
    (off, off, off + text_width(text, px), off + height)
}

/// The number of rows of a [`LegendPosition::Above`] legend with entries `labels` in a single
/// figure of `size` pixels, for callers that estimate the axes' height.
pub fn legend_above_rows(size: (u32, u32), labels: &[&str]) -> usize {
    let scale = text_scale(size, size.0, 1);
    let m = Metrics::new(scale);
    let em = m.legend as f64;
    let sample_and_pads = (2.4 * em).round() + 2.0 * (0.6 * em).round();
    let widths: Vec<f64> = labels
        .iter()
        .map(|l| sample_and_pads + text_width(l, em) + 1.2 * em)
        .collect();
    legend_rows(&widths, f64::from(size.0) - 2.0 * m.margin).len()
}

/// The size (pixels) of the smallest text at scale 1.
const SMALLEST_TEXT_PX: f64 = 28.0;

/// The scale of every text size, tick length and margin of a panel (see [`text_px`]): the
/// panel's own size relative to 1200 × 800, raised until the smallest text meets
/// [`min_text_px`] (rounded up to a whole pixel, so that the rounded pixel size still meets it).
fn text_scale(size: (u32, u32), image_width: u32, cols: usize) -> f64 {
    let need = min_text_px(image_width, cols).ceil() / SMALLEST_TEXT_PX;
    font_scale(size).max(need)
}

/// A colour (8-bit sRGB).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Rgb(pub u8, pub u8, pub u8);

impl Rgb {
    /// Dark blue: the main curve (luminance ≈ 0.28, prints dark grey).
    pub const BLUE: Rgb = Rgb(0, 70, 190);
    /// Light blue: a thin background curve under markers (luminance ≈ 0.55).
    pub const LIGHT_BLUE: Rgb = Rgb(80, 140, 230);
    /// Red: markers on top of a blue curve (luminance ≈ 0.24; tell apart from blue by shape).
    pub const RED: Rgb = Rgb(205, 20, 20);
    /// Black.
    pub const BLACK: Rgb = Rgb(0, 0, 0);
    /// Mid grey.
    pub const GREY: Rgb = Rgb(120, 120, 120);

    fn to_plotters(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// The shape of an open marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MarkerShape {
    /// An open circle ○.
    Circle,
    /// A diagonal cross ×.
    Cross,
    /// A six-spoke asterisk ✱ (the paper's "red asterisk").
    Star,
    /// An open diamond ◇.
    Diamond,
    /// An open square □.
    Square,
    /// An open upward triangle △.
    Triangle,
}

/// How a series is drawn. Sizes are in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// A solid polyline through the points.
    Line {
        /// Colour.
        color: Rgb,
        /// Width in pixels (1 is a thin anti-aliased line).
        width: u32,
    },
    /// A dashed polyline; the dash pattern runs on along the curve.
    Dashed {
        /// Colour.
        color: Rgb,
        /// Width in pixels.
        width: u32,
        /// Dash length in pixels.
        dash: u32,
        /// Gap length in pixels.
        gap: u32,
    },
    /// Filled dots.
    Points {
        /// Colour.
        color: Rgb,
        /// Radius in pixels.
        radius: u32,
    },
    /// Opaque filled squares of `size × size` pixels on the pixel grid, for dense point clouds
    /// (10^5–10^6 points, e.g. bifurcation diagrams): points falling on the same pixel are drawn
    /// once, so the cost is bounded by the image size. In the legend a larger square shows the
    /// colour.
    Dots {
        /// Colour.
        color: Rgb,
        /// Side in pixels (1 = single pixels).
        size: u32,
    },
    /// Filled rectangles of `width × height` data units centred on the points, clipped to the
    /// axes (the cells of a two-parameter map; linear axes only). In the legend a square shows
    /// the colour.
    Cells {
        /// Colour.
        color: Rgb,
        /// Width in x units.
        width: f64,
        /// Height in y units.
        height: f64,
    },
    /// Open markers.
    Markers {
        /// Colour.
        color: Rgb,
        /// Shape.
        shape: MarkerShape,
        /// Overall size (diameter) in pixels.
        size: u32,
        /// Stroke width in pixels.
        width: u32,
    },
}

impl Style {
    fn is_line(&self) -> bool {
        matches!(self, Style::Line { .. } | Style::Dashed { .. })
    }
}

/// One data series: `x[i], y[i]` pairs (borrowed or owned), a style and an optional legend label.
#[derive(Debug, Clone, PartialEq)]
pub struct Series<'a> {
    /// Abscissae.
    pub x: Cow<'a, [f64]>,
    /// Ordinates (same length as `x`).
    pub y: Cow<'a, [f64]>,
    /// How to draw it.
    pub style: Style,
    /// Legend entry; `None` keeps the series out of the legend.
    pub label: Option<String>,
}

impl<'a> Series<'a> {
    /// A series from borrowed slices or owned vectors.
    pub fn new(x: impl Into<Cow<'a, [f64]>>, y: impl Into<Cow<'a, [f64]>>, style: Style) -> Self {
        Self {
            x: x.into(),
            y: y.into(),
            style,
            label: None,
        }
    }

    /// Sets the legend label.
    pub fn with_label(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }

    fn name(&self) -> String {
        self.label.clone().unwrap_or_else(|| "unlabelled".into())
    }
}

/// Where the legend goes (inside the axes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPosition {
    /// Top right corner (the default).
    #[default]
    UpperRight,
    /// Top left corner.
    UpperLeft,
    /// Bottom right corner.
    LowerRight,
    /// Bottom left corner.
    LowerLeft,
    /// Above the axes, under the title: the entries side by side in rows, outside the data.
    Above,
    /// No legend.
    Hidden,
}

/// A figure's frame: everything but the data.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Title above the axes (empty: none).
    pub title: String,
    /// Label under the x axis.
    pub x_label: String,
    /// Label left of the y axis.
    pub y_label: String,
    /// `(lo, hi)` of the x axis; `None`: the data range plus 3% on each side.
    pub x_range: Option<(f64, f64)>,
    /// `(lo, hi)` of the y axis (data units, also on a log axis); `None`: from the data.
    pub y_range: Option<(f64, f64)>,
    /// Logarithmic y axis (decades labelled `10ⁿ`).
    pub log_y: bool,
    /// Logarithmic x axis (decades labelled `10ⁿ`); points with x ≤ 0 are left out.
    pub log_x: bool,
    /// Width and height in pixels (default 1200 × 800). Font sizes scale with
    /// `min(width/1200, height/800)`.
    pub size: (u32, u32),
    /// Legend corner (shown only if some series has a label).
    pub legend: LegendPosition,
    /// Text notes at data coordinates (e.g. curve labels), drawn above and right of the point.
    pub notes: Vec<Note>,
    /// Equal scales on both axes (one data unit is as many pixels in x as in y): the shorter
    /// range is widened about its centre to fill the axes rectangle. Needs a linear y axis.
    pub equal_aspect: bool,
    /// Vertical bands under the data (e.g. unstable windows).
    pub bands: Vec<Band>,
    /// A binned colour scale right of the axes (maps); `None`: none.
    pub colour_bar: Option<ColourBar>,
}

/// A binned colour scale drawn as a vertical bar right of the axes and as tall as they are:
/// `[lo, hi]` in `colours.len()` equal bins, bin `k` (the lowest values at the bottom) filled
/// with `colours[k]`, with round-number ticks labelled beside it (as an axis's).
#[derive(Debug, Clone, PartialEq)]
pub struct ColourBar {
    /// The bins' colours, lowest values first.
    pub colours: Vec<Rgb>,
    /// The value at the bar's bottom.
    pub lo: f64,
    /// The value at its top.
    pub hi: f64,
}

impl ColourBar {
    /// The ticks of a bar `height` px tall with legend text of `em` px: round numbers at least
    /// 1.5 em apart.
    fn ticks(&self, height: f64, em: f64) -> Ticks {
        let n = ((height / (1.5 * em)).floor() as usize).clamp(2, 10);
        if self.hi > self.lo && self.lo.is_finite() && self.hi.is_finite() {
            linear_ticks(self.lo, self.hi, n)
        } else {
            Ticks {
                values: Vec::new(),
                labels: Vec::new(),
                minor: Vec::new(),
            }
        }
    }
}

/// A vertical band over the full height of the axes between two abscissae (e.g. an unstable
/// Ω window), drawn under the data and at least `min_px` pixels wide (widened about its
/// centre), so that a window narrower than a pixel stays visible.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Left end (data units).
    pub x0: f64,
    /// Right end (data units; equal to `x0` for a single point).
    pub x1: f64,
    /// Fill colour.
    pub color: Rgb,
    /// Smallest drawn width in pixels.
    pub min_px: u32,
    /// Legend entry (a filled square); bands with the same label share one entry.
    pub label: Option<String>,
}

/// A text note on a figure, anchored at a data point (its lower left corner a few pixels above
/// and right of the point). Notes outside the axes are left out.
#[derive(Debug, Clone, PartialEq)]
pub struct Note {
    /// Anchor abscissa (data units).
    pub x: f64,
    /// Anchor ordinate (data units).
    pub y: f64,
    /// The text.
    pub text: String,
}

impl Note {
    /// A note at `(x, y)`.
    pub fn new(x: f64, y: f64, text: impl Into<String>) -> Self {
        Self {
            x,
            y,
            text: text.into(),
        }
    }
}

impl Default for Figure {
    fn default() -> Self {
        Self {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x_range: None,
            y_range: None,
            log_y: false,
            log_x: false,
            size: (1200, 800),
            legend: LegendPosition::UpperRight,
            notes: Vec::new(),
            equal_aspect: false,
            bands: Vec::new(),
            colour_bar: None,
        }
    }
}

impl Figure {
    /// A default-sized figure with a title and axis labels.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            ..Self::default()
        }
    }
}

/// Why a figure could not be written. Every variant names the file.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Width or height outside [`SIZE_LIMITS`].
    #[error(
        "{}: figure size {width} x {height} px is outside {} ..= {} px per side",
        path.display(), SIZE_LIMITS.0, SIZE_LIMITS.1
    )]
    InvalidSize {
        /// The file.
        path: PathBuf,
        /// Width asked for.
        width: u32,
        /// Height asked for.
        height: u32,
    },
    /// A figure without any series.
    #[error("{}: {}nothing to plot (no series)", path.display(), panel_prefix(*panel))]
    NoSeries {
        /// The file.
        path: PathBuf,
        /// The panel (row-major index) in a multi-panel figure.
        panel: Option<usize>,
    },
    /// x and y of a series differ in length.
    #[error(
        "{}: {}series {index} ({label}) has {x_len} x values but {y_len} y values",
        path.display(), panel_prefix(*panel)
    )]
    LengthMismatch {
        /// The file.
        path: PathBuf,
        /// The panel (row-major index) in a multi-panel figure.
        panel: Option<usize>,
        /// Index of the series.
        index: usize,
        /// Its label.
        label: String,
        /// Length of x.
        x_len: usize,
        /// Length of y.
        y_len: usize,
    },
    /// A series is empty or all its points have a NaN or infinite coordinate.
    #[error(
        "{}: {}series {index} ({label}) has no finite point ({len} points); did the run diverge?",
        path.display(), panel_prefix(*panel)
    )]
    NoFinitePoint {
        /// The file.
        path: PathBuf,
        /// The panel (row-major index) in a multi-panel figure.
        panel: Option<usize>,
        /// Index of the series.
        index: usize,
        /// Its label.
        label: String,
        /// Its number of points.
        len: usize,
    },
    /// A log axis without a range and without any positive value to scale it.
    #[error(
        "{}: {}log-scale {axis} axis but no positive finite value; give {axis}_range or use a \
         linear axis",
        path.display(), panel_prefix(*panel)
    )]
    NoPositiveValue {
        /// The file.
        path: PathBuf,
        /// The panel (row-major index) in a multi-panel figure.
        panel: Option<usize>,
        /// `'x'` or `'y'`.
        axis: char,
    },
    /// An axis range that is not finite, not increasing, or not positive on a log axis.
    #[error(
        "{}: {}{axis} range ({lo}, {hi}) must be finite with lo < hi, a span above 1e-12 of \
         its magnitude, and lo > 0 on a log axis",
        path.display(), panel_prefix(*panel)
    )]
    InvalidRange {
        /// The file.
        path: PathBuf,
        /// The panel (row-major index) in a multi-panel figure.
        panel: Option<usize>,
        /// `'x'` or `'y'`.
        axis: char,
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
    /// A panel grid that is empty or too small for the panels.
    #[error("{}: a {rows} x {cols} grid cannot hold {panels} panels", path.display())]
    InvalidLayout {
        /// The file.
        path: PathBuf,
        /// Rows.
        rows: usize,
        /// Columns.
        cols: usize,
        /// Panels given.
        panels: usize,
    },
    /// Nothing to draw (no point of any series).
    #[error("{}: {message}", path.display())]
    NoData {
        /// The file.
        path: PathBuf,
        /// What is missing.
        message: String,
    },
    /// The file could not be created or renamed into place.
    #[error("{}: cannot write the figure", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// plotters failed while drawing or encoding.
    #[error("{}: drawing failed: {message}", path.display())]
    Render {
        /// The file.
        path: PathBuf,
        /// plotters' message.
        message: String,
    },
}

fn panel_prefix(panel: Option<usize>) -> String {
    match panel {
        Some(p) => format!("panel {p}: "),
        None => String::new(),
    }
}

/// Renders one figure into the file `path`, PNG or SVG by its extension (written atomically, see
/// the module docs).
pub fn draw(
    path: impl AsRef<Path>,
    figure: &Figure,
    series: &[Series<'_>],
) -> Result<(), PlotError> {
    let path = path.as_ref();
    check_size(path, figure.size)?;
    let scale = text_scale(figure.size, figure.size.0, 1);
    let prepared = prepare(path, None, figure, series, figure.size, scale)?;
    write_figure(path, figure.size, None, &[(figure, &prepared)])
}

/// The width and height in pixels of the axes rectangle that [`draw`] gives `figure` with
/// `series`: the image less the title's lines as wrapped (up to three), the legend's rows above
/// the axes, the axis labels and the tick labels. Callers that place text in data coordinates
/// (curve labels in free space) measure distances in these pixels.
pub fn axes_px(figure: &Figure, series: &[Series<'_>]) -> Result<(f64, f64), PlotError> {
    let path = Path::new("axes.png");
    check_size(path, figure.size)?;
    let scale = text_scale(figure.size, figure.size.0, 1);
    let prepared = prepare(path, None, figure, series, figure.size, scale)?;
    let face = typeface().ok_or_else(|| PlotError::Render {
        path: path.to_path_buf(),
        message: "the embedded DejaVu Sans does not parse".into(),
    })?;
    let (w, h) = (f64::from(figure.size.0), f64::from(figure.size.1));
    let m = Metrics::new(scale);
    let e = layout(face, &Mode::Raster, &m, figure, &prepared, (w, h), None).edges;
    // As [`render`] rounds them.
    Ok((
        e.right.round() - e.left.round(),
        e.bottom.round() - e.top.round(),
    ))
}

/// Renders a `rows × cols` grid of figures (row-major; fewer panels than cells leave the last
/// cells blank) into the file `path` (PNG or SVG by its extension). Every cell is as large as the largest
/// [`Figure::size`] among the panels, so the image is `cols · w × rows · h` pixels.
pub fn draw_panels(
    path: impl AsRef<Path>,
    rows: usize,
    cols: usize,
    panels: &[(Figure, Vec<Series<'_>>)],
) -> Result<(), PlotError> {
    let path = path.as_ref();
    let (total, prepared) = prepare_panels(path, rows, cols, panels)?;
    let cells: Vec<(&Figure, &Prepared)> = panels.iter().map(|(f, _)| f).zip(&prepared).collect();
    write_figure(path, total, Some((rows, cols)), &cells)
}

/// The checks and preparation of [`draw_panels`]: the image size and each panel prepared, with
/// the axes' edges shared along rows and columns ([`aligned_edges`]).
fn prepare_panels(
    path: &Path,
    rows: usize,
    cols: usize,
    panels: &[(Figure, Vec<Series<'_>>)],
) -> Result<((u32, u32), Vec<Prepared>), PlotError> {
    if rows == 0 || cols == 0 || panels.is_empty() || panels.len() > rows.saturating_mul(cols) {
        return Err(PlotError::InvalidLayout {
            path: path.to_path_buf(),
            rows,
            cols,
            panels: panels.len(),
        });
    }
    for (f, _) in panels {
        check_size(path, f.size)?;
    }
    let cell = panels.iter().fold((0u32, 0u32), |(w, h), (f, _)| {
        (w.max(f.size.0), h.max(f.size.1))
    });
    let total = (cell.0 as u64 * cols as u64, cell.1 as u64 * rows as u64);
    if total.0 > SIZE_LIMITS.1 as u64 || total.1 > SIZE_LIMITS.1 as u64 {
        return Err(PlotError::InvalidSize {
            path: path.to_path_buf(),
            width: total.0.min(u32::MAX as u64) as u32,
            height: total.1.min(u32::MAX as u64) as u32,
        });
    }
    let total = (total.0 as u32, total.1 as u32);
    let scale = text_scale(cell, total.0, cols);
    let mut prepared = panels
        .iter()
        .enumerate()
        .map(|(i, (f, s))| prepare(path, Some(i), f, s, cell, scale))
        .collect::<Result<Vec<_>, _>>()?;
    let cells: Vec<(&Figure, &Prepared)> = panels.iter().map(|(f, _)| f).zip(&prepared).collect();
    if let Some(edges) = aligned_edges(&cells, cols, cell) {
        for (p, e) in prepared.iter_mut().zip(edges) {
            p.align = Some(e);
        }
    }
    Ok((total, prepared))
}

// ---------------------------------------------------------------------------------------------
// The standard figures of a time integration.

/// Fig 8 style: the time history `y(t)` as a blue line over the sampled time span.
pub fn time_history_figure<'a>(
    t: &'a [f64],
    y: &'a [f64],
    title: impl Into<String>,
) -> (Figure, Vec<Series<'a>>) {
    let x_range = finite_range(t.iter().copied());
    let figure = Figure {
        title: title.into(),
        x_label: "t".into(),
        y_label: "y".into(),
        x_range,
        legend: LegendPosition::Hidden,
        ..Figure::default()
    };
    let series = Series::new(
        t,
        y,
        Style::Line {
            color: Rgb::BLUE,
            width: 2,
        },
    );
    (figure, vec![series])
}

/// Fig 9 style: the phase plane `y'` against `y`, the trajectory as a thin light-blue line and
/// the Poincaré points `(py, pv)` as bold red dots on top; the legend above the axes.
pub fn phase_plane_figure<'a>(
    y: &'a [f64],
    v: &'a [f64],
    poincare_y: &'a [f64],
    poincare_v: &'a [f64],
    title: impl Into<String>,
) -> (Figure, Vec<Series<'a>>) {
    let y_range = finite_range(v.iter().chain(poincare_v).copied())
        .map(|(lo, hi)| (lo - 0.05 * (hi - lo), hi + 0.05 * (hi - lo)));
    let figure = Figure {
        title: title.into(),
        x_label: "y".into(),
        y_label: "dy/dt".into(),
        y_range,
        // A legend only to name the Poincaré points (a lone "trajectory" says nothing).
        legend: if poincare_y.is_empty() && poincare_v.is_empty() {
            LegendPosition::Hidden
        } else {
            LegendPosition::Above
        },
        ..Figure::default()
    };
    // Few distinct points (periodic motion) get big dots; a cloud (chaos) smaller ones.
    let rx = finite_range(y.iter().chain(poincare_y).copied()).unwrap_or((0.0, 1.0));
    let ry = finite_range(v.iter().chain(poincare_v).copied()).unwrap_or((0.0, 1.0));
    let radius = if distinct_points(poincare_y, poincare_v, rx, ry, 16) <= 16 {
        6
    } else {
        3
    };
    let mut series = vec![
        Series::new(
            y,
            v,
            Style::Line {
                color: Rgb::LIGHT_BLUE,
                width: 1,
            },
        )
        .with_label("trajectory"),
    ];
    if !poincare_y.is_empty() || !poincare_v.is_empty() {
        series.push(
            Series::new(
                poincare_y,
                poincare_v,
                Style::Points {
                    color: Rgb::RED,
                    radius,
                },
            )
            .with_label("Poincaré points"),
        );
    }
    (figure, series)
}

/// Fig 10 style: the power spectrum on a log scale against `ω/Ω`, from 0 to `max_ratio`
/// (or the Nyquist frequency if lower).
pub fn spectrum_figure<'a>(
    spectrum: &'a Spectrum,
    max_ratio: f64,
    title: impl Into<String>,
) -> (Figure, Vec<Series<'a>>) {
    let nyquist = spectrum.ratio.last().copied().unwrap_or(0.0);
    let hi = if max_ratio > 0.0 && max_ratio < nyquist {
        max_ratio
    } else {
        nyquist
    };
    let figure = Figure {
        title: title.into(),
        x_label: "ω/Ω".into(),
        y_label: "power".into(),
        x_range: (hi > 0.0).then_some((0.0, hi)),
        log_y: true,
        legend: LegendPosition::Hidden,
        ..Figure::default()
    };
    let series = Series::new(
        &spectrum.ratio[..],
        &spectrum.power[..],
        Style::Line {
            color: Rgb::BLUE,
            width: 2,
        },
    );
    (figure, vec![series])
}

/// Writes [`time_history_figure`] to `path`.
pub fn draw_time_history(
    path: impl AsRef<Path>,
    t: &[f64],
    y: &[f64],
    title: &str,
) -> Result<(), PlotError> {
    let (f, s) = time_history_figure(t, y, title);
    draw(path, &f, &s)
}

/// Writes [`phase_plane_figure`] to `path`.
pub fn draw_phase_plane(
    path: impl AsRef<Path>,
    y: &[f64],
    v: &[f64],
    poincare_y: &[f64],
    poincare_v: &[f64],
    title: &str,
) -> Result<(), PlotError> {
    let (f, s) = phase_plane_figure(y, v, poincare_y, poincare_v, title);
    draw(path, &f, &s)
}

/// Writes [`spectrum_figure`] to `path`.
pub fn draw_spectrum(
    path: impl AsRef<Path>,
    spectrum: &Spectrum,
    max_ratio: f64,
    title: &str,
) -> Result<(), PlotError> {
    let (f, s) = spectrum_figure(spectrum, max_ratio, title);
    draw(path, &f, &s)
}

/// The number of distinct finite points, two points being the same when they agree to 1/500
/// of the extents `rx`, `ry` (those of the whole phase portrait); counting stops above `limit`.
fn distinct_points(x: &[f64], y: &[f64], rx: (f64, f64), ry: (f64, f64), limit: usize) -> usize {
    let cell = |v: f64, (lo, hi): (f64, f64)| ((v - lo) / (hi - lo) * 500.0).round() as i64;
    let mut seen: Vec<(i64, i64)> = Vec::new();
    for (&a, &b) in x.iter().zip(y) {
        if !(a.is_finite() && b.is_finite()) {
            continue;
        }
        let c = (cell(a, rx), cell(b, ry));
        if !seen.contains(&c) {
            seen.push(c);
            if seen.len() > limit {
                break;
            }
        }
    }
    seen.len()
}

fn finite_range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    (lo < hi).then_some((lo, hi))
}

// ---------------------------------------------------------------------------------------------
// Preparation: validation, ranges, ticks, clipped geometry (all before any file is touched).

/// Axis ticks: positions in plot coordinates and their labels.
#[derive(Debug, Clone, PartialEq)]
struct Ticks {
    values: Vec<f64>,
    labels: Vec<String>,
    /// Unlabelled minor ticks (log axes), plot coordinates.
    minor: Vec<f64>,
}

#[derive(Debug, Clone, PartialEq)]
enum Geometry {
    /// Polylines in plot coordinates, already clipped to the axes.
    Lines(Vec<Vec<(f64, f64)>>),
    /// Points inside the axes.
    Points(Vec<(f64, f64)>),
}

#[derive(Debug, Clone, PartialEq)]
struct Prepared {
    x: (f64, f64),
    /// In plot coordinates (log10 of the data on a log axis).
    y: (f64, f64),
    x_ticks: Ticks,
    y_ticks: Ticks,
    geometry: Vec<(Geometry, Style, Option<String>)>,
    /// Notes inside the axes, in plot coordinates.
    notes: Vec<((f64, f64), String)>,
    scale: f64,
    size: (u32, u32),
    /// The axes' edges shared with the other panels of a grid (see [`aligned_edges`]); `None`:
    /// the panel's own.
    align: Option<Edges>,
}

fn check_size(path: &Path, (w, h): (u32, u32)) -> Result<(), PlotError> {
    let ok = |v: u32| (SIZE_LIMITS.0..=SIZE_LIMITS.1).contains(&v);
    if ok(w) && ok(h) {
        Ok(())
    } else {
        Err(PlotError::InvalidSize {
            path: path.to_path_buf(),
            width: w,
            height: h,
        })
    }
}

fn prepare(
    path: &Path,
    panel: Option<usize>,
    figure: &Figure,
    series: &[Series<'_>],
    size: (u32, u32),
    scale: f64,
) -> Result<Prepared, PlotError> {
    let path_buf = || path.to_path_buf();
    if series.is_empty() {
        return Err(PlotError::NoSeries {
            path: path_buf(),
            panel,
        });
    }
    let finite = |x: f64, y: f64| x.is_finite() && y.is_finite();
    for (index, s) in series.iter().enumerate() {
        if s.x.len() != s.y.len() {
            return Err(PlotError::LengthMismatch {
                path: path_buf(),
                panel,
                index,
                label: s.name(),
                x_len: s.x.len(),
                y_len: s.y.len(),
            });
        }
        if !s.x.iter().zip(s.y.iter()).any(|(&x, &y)| finite(x, y)) {
            return Err(PlotError::NoFinitePoint {
                path: path_buf(),
                panel,
                index,
                label: s.name(),
                len: s.x.len(),
            });
        }
    }
    let check_range = |axis: char, (lo, hi): (f64, f64), log: bool| {
        if lo.is_finite() && hi.is_finite() && lo < hi && (!log || lo > 0.0) {
            Ok((lo, hi))
        } else {
            Err(PlotError::InvalidRange {
                path: path_buf(),
                panel,
                axis,
                lo,
                hi,
            })
        }
    };
    let points = || {
        series
            .iter()
            .flat_map(|s| s.x.iter().copied().zip(s.y.iter().copied()))
            .filter(|&(x, y)| finite(x, y))
    };

    // The y transform: identity, or log10 above a floor.
    let user_y = figure
        .y_range
        .map(|r| check_range('y', r, figure.log_y))
        .transpose()?;
    let floor = if figure.log_y {
        match user_y {
            Some((lo, _)) => lo,
            None => {
                let max = points()
                    .map(|(_, y)| y)
                    .filter(|y| *y > 0.0)
                    .fold(f64::NEG_INFINITY, f64::max);
                if !(max > 0.0) {
                    return Err(PlotError::NoPositiveValue {
                        path: path_buf(),
                        panel,
                        axis: 'y',
                    });
                }
                // Keep the floor a normal number even for denormal maxima.
                (max * LOG_FLOOR_REL).max(f64::MIN_POSITIVE)
            }
        }
    } else {
        f64::NEG_INFINITY
    };
    let ty = |y: f64| {
        if figure.log_y {
            y.max(floor).log10()
        } else {
            y
        }
    };

    // The x transform: identity, or log10 of the positive values (the others are left out).
    let tx = |x: f64| {
        if !figure.log_x {
            x
        } else if x > 0.0 {
            x.log10()
        } else {
            f64::NAN
        }
    };
    let x = match figure.x_range {
        Some(r) => {
            let (lo, hi) = check_range('x', r, figure.log_x)?;
            (tx(lo), tx(hi))
        }
        None => {
            if !points().any(|(x, _)| tx(x).is_finite()) {
                return Err(PlotError::NoPositiveValue {
                    path: path_buf(),
                    panel,
                    axis: 'x',
                });
            }
            auto_range(points().map(|(x, _)| tx(x)).filter(|x| x.is_finite()), 0.03)
        }
    };
    let y = match user_y {
        Some((lo, hi)) => (ty(lo), ty(hi)),
        None => {
            let r = auto_range(points().map(|(_, y)| ty(y)), 0.03);
            if figure.log_y {
                // The floor is the bottom of the axis; some headroom above the highest peak.
                let top = r.1 + 0.05 * (r.1 - r.0);
                (floor.log10(), top.max(floor.log10() + 1.0))
            } else {
                r
            }
        }
    };

    // Both axes need a span that is finite and resolvable in f64 (also after log10).
    let resolvable = |(lo, hi): (f64, f64)| {
        let span = hi - lo;
        span.is_finite() && span > 1e-12 * lo.abs().max(hi.abs()) && span > 1e-250
    };
    for (axis, r) in [('x', x), ('y', y)] {
        if !resolvable(r) {
            let (lo, hi) = match (axis, figure.log_x, figure.log_y) {
                ('x', true, _) | ('y', _, true) => (10f64.powf(r.0), 10f64.powf(r.1)),
                _ => r,
            };
            return Err(PlotError::InvalidRange {
                path: path_buf(),
                panel,
                axis,
                lo,
                hi,
            });
        }
    }

    let (x_ticks, y_ticks) = axis_ticks(x, y, (figure.log_x, figure.log_y), size, scale);

    let rect = Rect {
        x0: x.0,
        x1: x.1,
        y0: y.0,
        y1: y.1,
    };
    let geometry = series
        .iter()
        .map(|s| {
            let pts = s.x.iter().zip(s.y.iter()).map(|(&x, &y)| {
                let q = (tx(x), ty(y));
                if finite(x, y) && finite(q.0, q.1) {
                    Some(q)
                } else {
                    None
                }
            });
            let g = if s.style.is_line() {
                Geometry::Lines(clip_polyline(pts, &rect))
            } else {
                Geometry::Points(pts.flatten().filter(|p| rect.contains(*p)).collect())
            };
            (g, s.style, s.label.clone())
        })
        .collect();
    let notes = figure
        .notes
        .iter()
        .filter(|n| finite(n.x, n.y))
        .map(|n| ((tx(n.x), ty(n.y)), n.text.clone()))
        .filter(|(q, _)| rect.contains(*q))
        .collect();
    Ok(Prepared {
        x,
        y,
        x_ticks,
        y_ticks,
        geometry,
        notes,
        scale,
        size,
        align: None,
    })
}

/// The ticks of both axes of a figure of `size` pixels; `(log_x, log_y)` as in [`Figure`].
fn axis_ticks(
    x: (f64, f64),
    y: (f64, f64),
    (log_x, log_y): (bool, bool),
    size: (u32, u32),
    scale: f64,
) -> (Ticks, Ticks) {
    let x_max_ticks = ((size.0 as f64 / (150.0 * scale)) as usize).clamp(3, 10);
    let y_max_ticks = ((size.1 as f64 / (95.0 * scale)) as usize).clamp(3, 10);
    let tick_px = f64::from(Metrics::new(scale).tick);
    let x_ticks = if log_x {
        // The axis is about 80 % of the panel's width; labels (up to `5×10⁻¹⁰` wide, about
        // five tick-label sizes) that far apart.
        log_ticks(x.0, x.1, 0.8 * size.0 as f64, 5.0 * tick_px)
    } else {
        linear_ticks(x.0, x.1, x_max_ticks)
    };
    let y_ticks = if log_y {
        // The axis is about 70 % of the panel's height; labels two tick-label sizes apart.
        log_ticks(y.0, y.1, 0.7 * size.1 as f64, 2.0 * tick_px)
    } else {
        linear_ticks(y.0, y.1, y_max_ticks)
    };
    (x_ticks, y_ticks)
}

/// Font scale of a figure of `size` pixels relative to 1200 × 800.
fn font_scale((w, h): (u32, u32)) -> f64 {
    (w as f64 / 1200.0).min(h as f64 / 800.0).max(0.25)
}

/// The range of `values` widened by `pad` of its span on each side; a single value gets a
/// symmetric range around it.
fn auto_range(values: impl Iterator<Item = f64>, pad: f64) -> (f64, f64) {
    let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let span = hi - lo;
    if span > 1e-12 * lo.abs().max(hi.abs()) && span.is_finite() {
        (lo - pad * span, hi + pad * span)
    } else {
        let half = if lo.abs() > 0.0 { 0.1 * lo.abs() } else { 1.0 };
        (lo - half, hi + half)
    }
}

#[derive(Debug, Clone, Copy)]
struct Rect {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
}

impl Rect {
    fn contains(&self, (x, y): (f64, f64)) -> bool {
        x >= self.x0 && x <= self.x1 && y >= self.y0 && y <= self.y1
    }

    /// Liang–Barsky: the parameter interval of segment `a → b` inside the rectangle.
    fn clip(&self, a: (f64, f64), b: (f64, f64)) -> Option<(f64, f64)> {
        let (dx, dy) = (b.0 - a.0, b.1 - a.1);
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, q) in [
            (-dx, a.0 - self.x0),
            (dx, self.x1 - a.0),
            (-dy, a.1 - self.y0),
            (dy, self.y1 - a.1),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let t = q / p;
                if p < 0.0 {
                    if t > t1 {
                        return None;
                    }
                    t0 = t0.max(t);
                } else {
                    if t < t0 {
                        return None;
                    }
                    t1 = t1.min(t);
                }
            }
        }
        Some((t0, t1))
    }
}

/// Splits a sequence of points (`None` = not finite) into polylines clipped to `rect`.
fn clip_polyline(
    points: impl Iterator<Item = Option<(f64, f64)>>,
    rect: &Rect,
) -> Vec<Vec<(f64, f64)>> {
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut prev: Option<(f64, f64)> = None;
    // Whether the last polyline in `out` ends at `prev` (so the next segment continues it).
    let mut open = false;
    for p in points {
        match (prev, p) {
            (Some(a), Some(b)) => {
                if let Some((t0, t1)) = rect.clip(a, b) {
                    let at = |t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
                    let start = if t0 == 0.0 { a } else { at(t0) };
                    let end = if t1 == 1.0 { b } else { at(t1) };
                    match out.last_mut() {
                        Some(line) if open && t0 == 0.0 => line.push(end),
                        _ => out.push(vec![start, end]),
                    }
                    open = t1 == 1.0;
                } else {
                    open = false;
                }
            }
            _ => open = false,
        }
        prev = p;
    }
    out
}

/// At most `max_n` ticks at multiples of a 1-2-2.5-5 step inside `[lo, hi]`, labelled with as
/// many decimals as the step needs (scientific notation for very large or small values).
fn linear_ticks(lo: f64, hi: f64, max_n: usize) -> Ticks {
    let span = hi - lo;
    let mag_exp = (span / max_n as f64).log10().floor() as i32;
    let count = |step: f64| {
        let k0 = (lo / step - 1e-9).ceil();
        let k1 = (hi / step + 1e-9).floor();
        (k1 - k0 + 1.0).max(0.0) as usize
    };
    let (mut mant, mut exp) = (1.0, mag_exp + 1);
    for m in [1.0, 2.0, 2.5, 5.0, 10.0] {
        if count(m * 10f64.powi(mag_exp)) <= max_n {
            (mant, exp) = if m == 10.0 {
                (1.0, mag_exp + 1)
            } else {
                (m, mag_exp)
            };
            break;
        }
    }
    let step = mant * 10f64.powi(exp);
    let (k0, k1) = ((lo / step - 1e-9).ceil(), (hi / step + 1e-9).floor());
    if !(step > 0.0 && k1 - k0 <= 4.0 * max_n as f64 && k0.abs() < 1e15 && k1.abs() < 1e15) {
        // Unreachable for the ranges `prepare` accepts; no ticks rather than a runaway loop.
        return Ticks {
            values: Vec::new(),
            labels: Vec::new(),
            minor: Vec::new(),
        };
    }
    let values: Vec<f64> = (k0 as i64..=k1 as i64).map(|k| k as f64 * step).collect();
    let extra = usize::from(mant == 2.5 && exp <= 0);
    let max_abs = lo.abs().max(hi.abs());
    let mut labels: Vec<String> = if !(1e-3..1e5).contains(&max_abs) {
        values
            .iter()
            .map(|&v| {
                if v == 0.0 {
                    "0".to_string()
                } else {
                    // Each value with its own exponent and the digits the step needs.
                    let e = v.abs().log10().floor() as i32;
                    let decimals = (e - exp).max(0) as usize + usize::from(mant == 2.5);
                    format!("{v:.decimals$e}")
                }
            })
            .collect()
    } else {
        let decimals = (-exp).max(0) as usize + extra;
        values.iter().map(|&v| format!("{v:.decimals$}")).collect()
    };
    // A typographic minus sign.
    for l in &mut labels {
        if l.starts_with('-') {
            l.replace_range(..1, "\u{2212}");
        }
    }
    Ticks {
        values,
        labels,
        minor: Vec::new(),
    }
}

/// Ticks for a log10 axis `[a, b]` (plot coordinates are exponents) drawn `len_px` pixels
/// long, with labels at least `spacing_px` apart (centre to centre).
///
/// - Two or more decades in range: every `s`-th decade labelled (`s` in 1, 2, 3, 5, 10, ...,
///   the smallest that keeps the labels apart), the decades between them as unlabelled minor
///   ticks; with `s = 1` and room for them, 2·10ᵏ … 9·10ᵏ as unlabelled minor ticks too.
/// - Less than that: labels at m·10ᵏ for the richest of m ∈ {1..9}, {1, 2, 5}, {1, 3}, {1}
///   whose labels stay apart (the other m·10ᵏ as minor ticks), or linear ticks of the value
///   when that gives fewer than two labels.
///
/// Labels are plain decimals when every label lies in [0.01, 1000], else `10^k` / `m×10^k`.
fn log_ticks(a: f64, b: f64, len_px: f64, spacing_px: f64) -> Ticks {
    let none = Ticks {
        values: Vec::new(),
        labels: Vec::new(),
        minor: Vec::new(),
    };
    let span = b - a;
    if !(span > 0.0 && span.is_finite() && len_px > 0.0 && a.abs() < 1e4 && b.abs() < 1e4) {
        return none;
    }
    let per_decade = len_px / span;
    let k0 = (a - 1e-9).ceil() as i64;
    let k1 = (b + 1e-9).floor() as i64;
    let inside = |v: f64| v >= a - 1e-9 && v <= b + 1e-9;
    if k1 - k0 >= 1 {
        // The smallest step that keeps labels apart and gives two multiples of itself in
        // range; else that step counted from the lowest decade.
        let steps = [
            1i64, 2, 3, 4, 5, 6, 8, 10, 12, 15, 20, 25, 30, 40, 50, 60, 80, 100, 200, 500, 1000,
        ];
        let fits = |s: &i64| *s as f64 * per_decade >= spacing_px;
        let multiples = |s: i64| (k0..=k1).filter(|k| k.rem_euclid(s) == 0).count();
        let (step, origin) = match steps
            .iter()
            .copied()
            .find(|&s| fits(&s) && multiples(s) >= 2)
        {
            Some(s) => (s, 0),
            None => (steps.iter().copied().find(fits).unwrap_or(10_000), k0),
        };
        let on_step = |k: &i64| (k - origin).rem_euclid(step) == 0;
        let major: Vec<i64> = (k0..=k1).filter(on_step).collect();
        let mut minor: Vec<f64> = (k0..=k1)
            .filter(|k| !on_step(k))
            .map(|k| k as f64)
            .collect();
        // 2..9 × 10^k ticks when the closest pair (9 and 10) is at least 4 px apart.
        if step == 1 && per_decade * (10f64 / 9.0).log10() >= 4.0 {
            for k in (k0 - 1)..=k1 {
                for m in 2..=9 {
                    let v = k as f64 + (m as f64).log10();
                    if inside(v) {
                        minor.push(v);
                    }
                }
            }
            minor.sort_by(f64::total_cmp);
        }
        let values: Vec<f64> = major.iter().map(|&k| k as f64).collect();
        let labels = log_labels(&major.iter().map(|&k| (1, k)).collect::<Vec<_>>());
        return Ticks {
            values,
            labels,
            minor,
        };
    }
    // Within about a decade: mantissas m·10^k.
    let candidates: Vec<(u8, i64)> = (k0 - 1..=k1)
        .flat_map(|k| (1..=9u8).map(move |m| (m, k)))
        .filter(|&(m, k)| inside(k as f64 + f64::from(m).log10()))
        .collect();
    let pos = |&(m, k): &(u8, i64)| k as f64 + f64::from(m).log10();
    for set in [
        &[1u8, 2, 3, 4, 5, 6, 7, 8, 9][..],
        &[1, 2, 5],
        &[1, 3],
        &[1],
    ] {
        let chosen: Vec<(u8, i64)> = candidates
            .iter()
            .copied()
            .filter(|(m, _)| set.contains(m))
            .collect();
        let apart = chosen
            .windows(2)
            .all(|w| (pos(&w[1]) - pos(&w[0])) * per_decade >= spacing_px);
        if chosen.len() >= 2 && apart {
            let minor = candidates
                .iter()
                .filter(|c| !chosen.contains(c))
                .map(pos)
                .collect();
            return Ticks {
                values: chosen.iter().map(pos).collect(),
                labels: log_labels(&chosen),
                minor,
            };
        }
    }
    // Too narrow for two mantissas: linear ticks of the value itself.
    let (lo, hi) = (10f64.powf(a), 10f64.powf(b));
    let n = ((len_px / spacing_px).floor() as usize + 1).clamp(2, 10);
    let mut t = linear_ticks(lo, hi, n);
    // Keep only the ticks whose positions are apart (the scale is compressed at the top).
    let mut keep: Vec<usize> = Vec::new();
    for (i, v) in t.values.iter().enumerate() {
        let at = v.log10();
        if !(v.is_finite() && *v > 0.0) {
            continue;
        }
        if keep
            .last()
            .is_none_or(|&j| (at - t.values[j].log10()) * per_decade >= spacing_px)
        {
            keep.push(i);
        }
    }
    t.labels = keep.iter().map(|&i| t.labels[i].clone()).collect();
    t.values = keep.iter().map(|&i| t.values[i].log10()).collect();
    t
}

/// The labels of `m·10^k` values: plain decimals when all lie in [0.01, 1000], else `10^k`
/// (m = 1) and `m×10^k`.
fn log_labels(values: &[(u8, i64)]) -> Vec<String> {
    let plain = values.iter().all(|&(_, k)| (-2..=2).contains(&k));
    values
        .iter()
        .map(|&(m, k)| {
            if plain {
                let decimals = (-k).max(0) as usize;
                format!("{:.decimals$}", f64::from(m) * 10f64.powi(k as i32))
            } else if m == 1 {
                power_of_ten(k)
            } else {
                format!("{m}×{}", power_of_ten(k))
            }
        })
        .collect()
}

/// `10ⁿ`, written `10^n` (with a typographic minus); the renderer sets `n` as a superscript.
fn power_of_ten(k: i64) -> String {
    if k < 0 {
        format!("10^\u{2212}{}", k.unsigned_abs())
    } else {
        format!("10^{k}")
    }
}

// ---------------------------------------------------------------------------------------------
// Rendering.

/// How the primitives are drawn: pixels (PNG), or vector elements with the text collected as
/// `<text>` elements (SVG).
enum Mode {
    Raster,
    Vector(RefCell<Vec<String>>),
}

impl Mode {
    fn is_vector(&self) -> bool {
        matches!(self, Mode::Vector(_))
    }
}

/// Whether `path` names an SVG file.
fn is_svg(path: &Path) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
}

/// Fills `root` white and renders the panels (one panel on the whole area, or a grid).
fn paint<DB: DrawingBackend>(
    path: &Path,
    root: &DrawingArea<DB, Shift>,
    mode: &Mode,
    grid: Option<(usize, usize)>,
    panels: &[(&Figure, &Prepared)],
) -> Result<(), PlotError> {
    let render_err = |e: &dyn std::fmt::Display| PlotError::Render {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    root.fill(&WHITE).map_err(|e| render_err(&e))?;
    match grid {
        None => {
            for (figure, prep) in panels {
                render(path, root, mode, figure, prep)?;
            }
        }
        Some(g) => {
            let areas = root.split_evenly(g);
            for (area, (figure, prep)) in areas.iter().zip(panels) {
                render(path, area, mode, figure, prep)?;
            }
        }
    }
    root.present().map_err(|e| render_err(&e))
}

/// Renders into `path` (PNG, or SVG for a `.svg` path) through [`crate::output::write_atomic`].
fn write_figure(
    path: &Path,
    size: (u32, u32),
    grid: Option<(usize, usize)>,
    panels: &[(&Figure, &Prepared)],
) -> Result<(), PlotError> {
    let io_err = |source| PlotError::Io {
        path: path.to_path_buf(),
        source,
    };
    if path.file_name().is_none() {
        return Err(io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path has no file name",
        )));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    if !dir.is_dir() {
        return Err(io_err(std::io::Error::new(
            std::io::ErrorKind::NotFound,
            format!("directory {} does not exist", dir.display()),
        )));
    }
    let mut failure = None;
    let written = if is_svg(path) {
        let mut svg = String::new();
        let mode = Mode::Vector(RefCell::new(Vec::new()));
        {
            let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
            failure = paint(path, &root, &mode, grid, panels).err();
        }
        if failure.is_some() {
            return Err(failure.unwrap_or_else(|| unreachable!()));
        }
        if let Mode::Vector(texts) = mode {
            let texts = texts.into_inner().concat();
            let end = svg.rfind("</svg>").unwrap_or(svg.len());
            svg.insert_str(end, &texts);
        }
        crate::output::write_atomic(path, svg.as_bytes())
    } else {
        crate::output::write_atomic_with(path, |tmp| {
            // The temporary name ends in ".png", which tells the encoder the format.
            let root = BitMapBackend::new(tmp, size).into_drawing_area();
            failure = paint(path, &root, &Mode::Raster, grid, panels).err();
            // On an error, the drop may still save a partial image to `tmp`: it is removed.
            drop(root);
            match failure {
                Some(_) => Err(std::io::Error::other("drawing failed")),
                None => Ok(()),
            }
        })
    };
    match (failure, written) {
        (Some(e), _) => Err(e),
        (None, Err(crate::output::OutputError::Io { source, .. })) => Err(io_err(source)),
        (None, Err(other)) => Err(io_err(std::io::Error::other(other.to_string()))),
        (None, Ok(())) => Ok(()),
    }
}

/// Font sizes and line measures of a panel, in pixels.
struct Metrics {
    title: f32,
    desc: f32,
    tick: f32,
    legend: f32,
    tick_len: i32,
    frame: i32,
    margin: f64,
}

impl Metrics {
    fn new(scale: f64) -> Self {
        let px = |v: f64, min: f64| (v * scale).round().max(min) as f32;
        Self {
            title: px(33.0, 8.0),
            desc: px(32.0, 8.0),
            tick: px(SMALLEST_TEXT_PX, 7.0),
            legend: px(SMALLEST_TEXT_PX, 7.0),
            tick_len: (8.0 * scale).round().max(3.0) as i32,
            frame: if scale >= 0.7 { 2 } else { 1 },
            margin: (14.0 * scale).round().max(4.0),
        }
    }
}

/// The embedded DejaVu Sans, parsed once.
fn typeface() -> Option<&'static FontRef<'static>> {
    static FACE: OnceLock<Option<FontRef<'static>>> = OnceLock::new();
    FACE.get_or_init(|| FontRef::try_from_slice(super::font::sans()).ok())
        .as_ref()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum HAlign {
    Left,
    Center,
    Right,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum VAlign {
    /// The top of capitals and digits at the anchor.
    CapTop,
    /// The middle of the digits at the anchor (tick labels: `10⁻⁶` centres on its `10`).
    DigitMiddle,
}

/// One font size of the embedded typeface. Glyphs are placed at their advance plus kerning
/// with their own bearings, and anti-aliased by ab_glyph. (plotters 0.3.7's ab_glyph text drops
/// each glyph's left bearing, which spaces letters unevenly: "tra jectory".)
struct Typesetter<'m> {
    face: &'static FontRef<'static>,
    px: f32,
    mode: &'m Mode,
}

impl<'m> Typesetter<'m> {
    fn new(face: &'static FontRef<'static>, px: f32, mode: &'m Mode) -> Self {
        Self { face, px, mode }
    }

    /// `(glyph, x)` of each character, and the advance width of the whole string.
    fn layout(&self, text: &str) -> (Vec<(GlyphId, f32)>, f32) {
        let font = self.face.as_scaled(PxScale::from(self.px));
        let mut caret = 0.0f32;
        let mut prev: Option<GlyphId> = None;
        let mut out = Vec::with_capacity(text.len());
        for c in text.chars() {
            let id = font.glyph_id(c);
            if let Some(p) = prev {
                caret += font.kern(p, id);
            }
            out.push((id, caret));
            caret += font.h_advance(id);
            prev = Some(id);
        }
        (out, caret)
    }

    fn width(&self, text: &str) -> f64 {
        self.layout(text).1 as f64
    }

    /// The em size (CSS `font-size`) in pixels of this size: ab_glyph scales the line height
    /// (ascent − descent) to `px`.
    fn em_px(&self) -> f64 {
        let upem = self.face.units_per_em().unwrap_or(2048.0) as f64;
        self.px as f64 * upem / self.face.height_unscaled() as f64
    }

    /// Height of the digits (their ink above the baseline).
    fn digit_height(&self) -> f64 {
        let glyph = self
            .face
            .glyph_id('0')
            .with_scale_and_position(PxScale::from(self.px), point(0.0, 0.0));
        self.face
            .outline_glyph(glyph)
            .map_or(0.7 * self.px as f64, |g| -g.px_bounds().min.y as f64)
    }

    /// Height of a line (ascent − descent).
    fn line_height(&self) -> f64 {
        let f = self.face.as_scaled(PxScale::from(self.px));
        (f.ascent() - f.descent()) as f64
    }

    /// Draws `text` in black anchored at `at`; `upright` text reads bottom to top (turned 90°
    /// counter-clockwise), with the anchor rules applied in the text's own frame.
    fn draw<E: std::error::Error + Send + Sync>(
        &self,
        area: &DrawingArea<impl DrawingBackend<ErrorType = E>, Shift>,
        text: &str,
        at: (f64, f64),
        h: HAlign,
        v: VAlign,
        upright: bool,
    ) -> Result<(), DrawingAreaErrorKind<E>> {
        let (glyphs, width) = self.layout(text);
        let dx = match h {
            HAlign::Left => 0.0,
            HAlign::Center => -width as f64 / 2.0,
            HAlign::Right => -width as f64,
        };
        let digit = self.digit_height();
        let dy = match v {
            VAlign::CapTop => digit,
            VAlign::DigitMiddle => digit / 2.0,
        };
        // Origin of the baseline in the text's frame, rounded so glyphs sit on whole pixels.
        let (ox, oy) = (dx.round() as i32, dy.round() as i32);
        let (ax, ay) = (at.0.round() as i32, at.1.round() as i32);
        if let Mode::Vector(texts) = self.mode {
            let (bx, by) = area.get_base_pixel();
            texts.borrow_mut().push(svg_text(
                text,
                self.em_px(),
                (bx + ax, by + ay),
                (ox, oy),
                upright,
            ));
            return Ok(());
        }
        let c = RGBColor(0, 0, 0);
        let mut result = Ok(());
        for (id, x) in glyphs {
            let glyph = id.with_scale_and_position(PxScale::from(self.px), point(x, 0.0));
            let Some(outline) = self.face.outline_glyph(glyph) else {
                continue;
            };
            let b = outline.px_bounds();
            let (bx, by) = (b.min.x as i32 + ox, b.min.y as i32 + oy);
            outline.draw(|gx, gy, cov| {
                if result.is_err() || cov <= 0.0 {
                    return;
                }
                let (lx, ly) = (bx + gx as i32, by + gy as i32);
                let p = if upright {
                    (ax + ly, ay - lx)
                } else {
                    (ax + lx, ay + ly)
                };
                result = area.draw_pixel(p, &c.mix(cov.min(1.0) as f64));
            });
            if result.is_err() {
                break;
            }
        }
        result
    }
}

/// One SVG `<text>` element: the baseline origin at `anchor + origin` (in the text's frame,
/// turned 90° counter-clockwise about `anchor` when `upright`), like the PNG's glyphs.
fn svg_text(text: &str, em: f64, anchor: (i32, i32), origin: (i32, i32), upright: bool) -> String {
    let escaped = text
        .replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;");
    let (x, y) = (anchor.0 + origin.0, anchor.1 + origin.1);
    let turn = if upright {
        format!(r#" transform="rotate(-90 {} {})""#, anchor.0, anchor.1)
    } else {
        String::new()
    };
    format!(
        r##"<text x="{x}" y="{y}" font-family="DejaVu Sans, Verdana, sans-serif" font-size="{em:.2}" fill="#000000"{turn}>{escaped}</text>
"##
    )
}

/// A tick label: plain text, or `10^n` set as `10` with a raised, smaller exponent.
struct TickLabel<'t> {
    base: &'t Typesetter<'t>,
    sup: &'t Typesetter<'t>,
}

impl TickLabel<'_> {
    fn parts(label: &str) -> (&str, Option<&str>) {
        match label.find("10^") {
            Some(i) => (&label[..i + 2], Some(&label[i + 3..])),
            None => (label, None),
        }
    }

    fn gap(&self) -> f64 {
        0.02 * self.base.px as f64
    }

    /// The height of a label's ink: the digits, and a raised exponent above them.
    fn height(&self) -> f64 {
        0.5 * self.base.digit_height() + 0.5 * self.sup.digit_height() + self.sup.digit_height()
    }

    fn width(&self, label: &str) -> f64 {
        match Self::parts(label) {
            (b, Some(e)) => self.base.width(b) + self.gap() + self.sup.width(e),
            (b, None) => self.base.width(b),
        }
    }

    fn draw<E: std::error::Error + Send + Sync>(
        &self,
        area: &DrawingArea<impl DrawingBackend<ErrorType = E>, Shift>,
        label: &str,
        at: (f64, f64),
        h: HAlign,
        v: VAlign,
    ) -> Result<(), DrawingAreaErrorKind<E>> {
        let (base, exp) = Self::parts(label);
        let Some(exp) = exp else {
            return self.base.draw(area, base, at, h, v, false);
        };
        let w = self.width(label);
        let x0 = match h {
            HAlign::Left => at.0,
            HAlign::Center => at.0 - w / 2.0,
            HAlign::Right => at.0 - w,
        };
        let dh = self.base.digit_height();
        let mid = match v {
            VAlign::CapTop => at.1 + dh / 2.0,
            VAlign::DigitMiddle => at.1,
        };
        self.base.draw(
            area,
            base,
            (x0, mid),
            HAlign::Left,
            VAlign::DigitMiddle,
            false,
        )?;
        // The exponent's baseline half a digit above the base's.
        let sup_mid = mid - self.sup.digit_height() / 2.0;
        self.sup.draw(
            area,
            exp,
            (x0 + self.base.width(base) + self.gap(), sup_mid),
            HAlign::Left,
            VAlign::DigitMiddle,
            false,
        )
    }
}

/// `text` broken at spaces into the fewest lines (at most `max_lines`, the last one taking the
/// rest) no wider than `room` by `width`, filled greedily; one line when even a single word
/// does not fit. When every line fits, the breaks are then moved so that the widest line is as
/// narrow as possible, preferring breaks after a comma, colon or dash when that costs at most
/// a quarter of the width ("…, alpha2 0.5, / Delta 0.01, F 0.5" rather than "…, F / 0.5").
/// No line starts with a dash: a lone dash stays with the word before it ("name — / details").
/// No line for an empty text.
fn wrap_lines(text: &str, max_lines: usize, room: f64, width: impl Fn(&str) -> f64) -> Vec<String> {
    let greedy = wrap_greedy(text, max_lines, |l| width(l) <= room);
    let n = greedy.len();
    if !(2..=3).contains(&n) || greedy.iter().any(|l| width(l) > room) {
        return greedy;
    }
    let words = wrap_words(text);
    let k = words.len();
    // Every split into `n` lines that fit: (widest line, breaks after punctuation, lines).
    let mut all: Vec<(f64, bool, Vec<String>)> = Vec::new();
    let mut consider = |breaks: &[usize]| {
        let mut lines = Vec::with_capacity(breaks.len() + 1);
        let mut from = 0;
        for &b in breaks.iter().chain(std::iter::once(&k)) {
            lines.push(words[from..b].join(" "));
            from = b;
        }
        let widest = lines.iter().map(|l| width(l)).fold(0.0, f64::max);
        let punct = breaks
            .iter()
            .all(|&b| words[b - 1].ends_with([',', ':', ';', '—', '–']));
        if widest <= room {
            all.push((widest, punct, lines));
        }
    };
    if n == 2 {
        for i in 1..k {
            consider(&[i]);
        }
    } else {
        for i in 1..k {
            for j in i + 1..k {
                consider(&[i, j]);
            }
        }
    }
    // The most balanced split, or a split after punctuation ("…, / F 0.5" rather than
    // "alpha1 / 0.1") whose widest line is at most a quarter wider.
    let narrowest = all.iter().map(|c| c.0).fold(f64::INFINITY, f64::min);
    let pick = |punct_only: bool| {
        all.iter()
            .filter(|c| !punct_only || (c.1 && c.0 <= 1.25 * narrowest))
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .map(|c| c.2.clone())
    };
    pick(true).or_else(|| pick(false)).unwrap_or(greedy)
}

/// The free space a title keeps from either side of the image: the margin and one em, so that
/// no title line runs to the edge.
fn title_pad(m: &Metrics) -> f64 {
    m.margin + m.title as f64
}

/// The words of `text` between which [`wrap_lines`] may break: split at spaces, with a lone
/// dash ("—", "–", "-") kept on the word before it, so that no line starts with a dash, and
/// "name = value" kept together.
fn wrap_words(text: &str) -> Vec<String> {
    let mut words: Vec<String> = Vec::new();
    for w in text.split(' ') {
        match words.last_mut() {
            Some(last) if matches!(w, "—" | "–" | "-" | "=") || last.ends_with(" =") => {
                last.push(' ');
                last.push_str(w);
            }
            _ => words.push(w.to_string()),
        }
    }
    words
}

/// The greedy part of [`wrap_lines`]: lines filled word by word while `fits`.
fn wrap_greedy(text: &str, max_lines: usize, fits: impl Fn(&str) -> bool) -> Vec<String> {
    if text.is_empty() {
        return Vec::new();
    }
    if fits(text) {
        return vec![text.to_string()];
    }
    let words = wrap_words(text);
    let mut lines: Vec<String> = Vec::new();
    let mut current = String::new();
    for (i, word) in words.iter().enumerate() {
        if lines.len() + 1 == max_lines {
            // The last line takes everything left.
            let rest = words[i..].join(" ");
            lines.push(if current.is_empty() {
                rest
            } else {
                format!("{current} {rest}")
            });
            current.clear();
            break;
        }
        let candidate = if current.is_empty() {
            word.to_string()
        } else {
            format!("{current} {word}")
        };
        if fits(&candidate) || current.is_empty() {
            current = candidate;
        } else {
            lines.push(std::mem::replace(&mut current, word.to_string()));
        }
    }
    if !current.is_empty() {
        lines.push(current);
    }
    lines
}

/// Which labels to draw, given each label's centre and half extent along its axis (in
/// increasing order of the centre): a label is left out when it would come closer than `gap`
/// to the last one kept.
fn apart(labels: impl Iterator<Item = (f64, f64)>, gap: f64) -> Vec<bool> {
    let mut last: Option<f64> = None; // the far edge of the last label kept
    labels
        .map(|(c, half)| {
            let keep = last.is_none_or(|edge| c - half >= edge + gap);
            if keep {
                last = Some(c + half);
            }
            keep
        })
        .collect()
}

/// A 1-pixel straight line from `a` to `b` (inclusive), for frames, ticks and grids.
fn line1<E: std::error::Error + Send + Sync>(
    area: &DrawingArea<impl DrawingBackend<ErrorType = E>, Shift>,
    a: (i32, i32),
    b: (i32, i32),
    color: RGBColor,
) -> Result<(), DrawingAreaErrorKind<E>> {
    let (a, b) = if a.1 == b.1 && a.0 > b.0 {
        (b, a)
    } else {
        (a, b)
    };
    area.draw(&PathElement::new(vec![a, b], color.stroke_width(1)))
}

/// Splits a pixel polyline so that no horizontal segment runs right to left: plotters-bitmap
/// 0.3.7 fills such a segment without its two end pixels.
fn rightward_runs(px: &[(i32, i32)]) -> Vec<Vec<(i32, i32)>> {
    let mut out = Vec::new();
    let mut run = vec![px[0]];
    for w in px.windows(2) {
        let (a, b) = (w[0], w[1]);
        if a.1 == b.1 && a.0 > b.0 {
            if run.len() > 1 {
                out.push(std::mem::take(&mut run));
            }
            out.push(vec![b, a]);
            run = vec![b];
        } else {
            run.push(b);
        }
    }
    if run.len() > 1 {
        out.push(run);
    }
    out
}

/// The edges of a panel's axes rectangle in pixels from the panel's top left corner (before
/// rounding to whole pixels).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Edges {
    left: f64,
    right: f64,
    top: f64,
    bottom: f64,
}

/// A panel's frame outside the axes: the title's lines (and the size they are set at), the
/// legend entries above the axes in rows, the y-axis label's lines, and the axes' edges.
struct Layout<'a> {
    title: Typesetter<'a>,
    title_lines: Vec<String>,
    above: Vec<(Style, &'a String)>,
    above_w: Vec<f64>,
    above_rows: Vec<Vec<usize>>,
    y_label_lines: Vec<String>,
    edges: Edges,
}

/// `(pad, row height, sample length)` of legend entries set `em` pixels high.
fn legend_measures(em: f64) -> (i32, i32, i32) {
    (
        (0.6 * em).round() as i32,
        (1.45 * em).round() as i32,
        (2.4 * em).round() as i32,
    )
}

/// Lays out a panel of `w × h` pixels, outside in: margin, axis label, tick labels, tick marks,
/// then the axes. `rows_tb` replaces the axes' top and bottom (panels of one row of a grid
/// share them); the y-axis label is broken into two lines when it would not fit between the
/// panel's top and bottom margins.
fn layout<'a>(
    face: &'static FontRef<'static>,
    mode: &'a Mode,
    m: &Metrics,
    figure: &'a Figure,
    p: &'a Prepared,
    (w, h): (f64, f64),
    rows_tb: Option<(f64, f64)>,
) -> Layout<'a> {
    let tick_base = Typesetter::new(face, m.tick, mode);
    let tick_sup = Typesetter::new(face, (0.75 * m.tick).round(), mode);
    let tick_label = TickLabel {
        base: &tick_base,
        sup: &tick_sup,
    };
    let desc = Typesetter::new(face, m.desc, mode);
    // A title wider than the panel is broken into up to three lines at spaces; a line that
    // is still too wide is set smaller (down to the tick-label size), then clipped.
    let (title, title_lines) = {
        let full = Typesetter::new(face, m.title, mode);
        let room = w - 2.0 * title_pad(m);
        let lines = wrap_lines(&figure.title, 3, room, |line| full.width(line));
        let wide = lines.iter().map(|l| full.width(l)).fold(0.0, f64::max);
        let ts = if wide > room {
            Typesetter::new(
                face,
                (m.title as f64 * room / wide).max(m.tick as f64) as f32,
                mode,
            )
        } else {
            full
        };
        (ts, lines)
    };
    let gap = 0.45 * m.tick as f64;
    let tick_len = m.tick_len as f64;
    let title_bottom = m.margin
        + if figure.title.is_empty() {
            0.5 * m.tick as f64
        } else {
            title_lines.len() as f64 * title.line_height() + 0.35 * m.title as f64
        };
    // A legend above the axes: rows of entries between the title and the axes.
    let legend_text = Typesetter::new(face, m.legend, mode);
    let em = m.legend as f64;
    let (l_pad, l_row, l_sample) = legend_measures(em);
    let above: Vec<(Style, &String)> = if figure.legend == LegendPosition::Above {
        legend_entries(figure, p)
    } else {
        Vec::new()
    };
    let above_w: Vec<f64> = above
        .iter()
        .map(|(_, label)| f64::from(l_sample + 2 * l_pad) + legend_text.width(label) + 1.2 * em)
        .collect();
    let above_rows = legend_rows(&above_w, w - 2.0 * m.margin);
    let own_top = title_bottom + f64::from(l_row) * above_rows.len() as f64;
    let own_bottom = h
        - m.margin
        - if figure.x_label.is_empty() {
            0.0
        } else {
            desc.line_height() + 0.55 * m.desc as f64
        }
        - tick_base.digit_height()
        - gap
        - tick_len;
    let (top, bottom) = rows_tb.unwrap_or((own_top, own_bottom));
    // The y-axis label, centred on the axes: two balanced lines when one would run into the
    // panel's top or bottom margin (a neighbour panel's label or the title).
    let centre = 0.5 * (top + bottom);
    let room = 2.0 * (centre - m.margin).min(h - m.margin - centre);
    let y_label_lines = if figure.y_label.is_empty() {
        Vec::new()
    } else if desc.width(&figure.y_label) <= room {
        vec![figure.y_label.clone()]
    } else {
        let lines = wrap_lines(&figure.y_label, 2, room, |l| desc.width(l));
        if lines.len() == 2 && lines.iter().all(|l| desc.width(l) <= room) {
            lines
        } else {
            vec![figure.y_label.clone()]
        }
    };
    let y_label_w = p
        .y_ticks
        .labels
        .iter()
        .map(|l| tick_label.width(l))
        .fold(0.0, f64::max);
    let left = m.margin
        + if y_label_lines.is_empty() {
            0.0
        } else {
            y_label_lines.len() as f64 * desc.line_height() + 0.4 * m.desc as f64
        }
        + y_label_w
        + gap
        + tick_len;
    let last_x_w = p.x_ticks.labels.last().map_or(0.0, |l| tick_label.width(l));
    let right = match &figure.colour_bar {
        Some(bar) => {
            let label_w = bar
                .ticks(bottom - top, em)
                .labels
                .iter()
                .map(|l| legend_text.width(l))
                .fold(0.0, f64::max)
                .ceil();
            let (gap, bar_w, pad) = colour_bar_measures(em);
            let room = (gap + bar_w + pad + label_w).max(0.5 * last_x_w);
            w - m.margin - room
        }
        None => w - (1.5 * m.margin).max(0.5 * last_x_w + 0.5 * m.margin),
    };
    Layout {
        title,
        title_lines,
        above,
        above_w,
        above_rows,
        y_label_lines,
        edges: Edges {
            left,
            right,
            top,
            bottom,
        },
    }
}

/// The shared axes edges of the panels of a `rows × cols` grid (row-major) of `cell`-sized
/// panels: one top and bottom per row (the lowest top, the highest bottom), then one left and
/// right per column (the rightmost left, the leftmost right), so that stacked panels have
/// their plotting areas' left and right edges at the same pixel and side-by-side panels their
/// tops and bottoms.
fn aligned_edges(
    panels: &[(&Figure, &Prepared)],
    cols: usize,
    cell: (u32, u32),
) -> Option<Vec<Edges>> {
    let face = typeface()?;
    let mode = Mode::Raster;
    let size = (f64::from(cell.0), f64::from(cell.1));
    let own = |(f, p): &(&Figure, &Prepared), tb| {
        layout(face, &mode, &Metrics::new(p.scale), f, p, size, tb).edges
    };
    let first: Vec<Edges> = panels.iter().map(|q| own(q, None)).collect();
    let row_of = |i: usize| i / cols;
    let col_of = |i: usize| i % cols;
    let tb: Vec<(f64, f64)> = (0..panels.len())
        .map(|i| {
            let same = (0..panels.len()).filter(|&j| row_of(j) == row_of(i));
            same.fold((f64::NEG_INFINITY, f64::INFINITY), |(t, b), j| {
                (t.max(first[j].top), b.min(first[j].bottom))
            })
        })
        .collect();
    let second: Vec<Edges> = panels
        .iter()
        .zip(&tb)
        .map(|(q, &tb)| own(q, Some(tb)))
        .collect();
    Some(
        (0..panels.len())
            .map(|i| {
                let same = (0..panels.len()).filter(|&j| col_of(j) == col_of(i));
                let (left, right) = same.fold((f64::NEG_INFINITY, f64::INFINITY), |(l, r), j| {
                    (l.max(second[j].left), r.min(second[j].right))
                });
                Edges {
                    left,
                    right,
                    top: tb[i].0,
                    bottom: tb[i].1,
                }
            })
            .collect(),
    )
}

fn render<DB: DrawingBackend>(
    path: &Path,
    area: &DrawingArea<DB, Shift>,
    mode: &Mode,
    figure: &Figure,
    p: &Prepared,
) -> Result<(), PlotError> {
    let err = |e: &dyn std::fmt::Display| PlotError::Render {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    let face = typeface().ok_or_else(|| err(&"the embedded DejaVu Sans does not parse"))?;
    let m = Metrics::new(p.scale);
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as f64, h as f64);
    let tick_base = Typesetter::new(face, m.tick, mode);
    let tick_sup = Typesetter::new(face, (0.75 * m.tick).round(), mode);
    let tick_label = TickLabel {
        base: &tick_base,
        sup: &tick_sup,
    };
    let tick = &tick_base;
    let desc = Typesetter::new(face, m.desc, mode);
    let lay = layout(
        face,
        mode,
        &m,
        figure,
        p,
        (w, h),
        p.align.map(|e| (e.top, e.bottom)),
    );
    let edges = p.align.unwrap_or(lay.edges);
    let Layout {
        title,
        title_lines,
        above,
        above_w,
        above_rows,
        y_label_lines,
        ..
    } = lay;
    let gap = 0.45 * m.tick as f64;
    let tick_len = m.tick_len as f64;
    let legend_text = Typesetter::new(face, m.legend, mode);
    let em = m.legend as f64;
    let (l_pad, l_row, l_sample) = legend_measures(em);
    // The legend rows sit right above the axes (also when the axes are lowered to line up
    // with a neighbour's).
    let title_bottom = edges.top - f64::from(l_row) * above_rows.len() as f64;
    let x_desc_top_from_bottom = tick_len + gap + tick.digit_height() + 0.75 * m.desc as f64;
    let (l, r, t, b) = (
        edges.left.round() as i32,
        edges.right.round() as i32,
        edges.top.round() as i32,
        edges.bottom.round() as i32,
    );
    if r - l < 16 || b - t < 16 {
        return Err(err(&format_args!(
            "a panel of {w} x {h} px is too small for its labels and title"
        )));
    }
    // Equal scales: widen the shorter range about its centre, and tick it anew.
    let equal;
    let (px_range, py_range, x_ticks, y_ticks) =
        if figure.equal_aspect && !figure.log_y && !figure.log_x {
            let ux = (p.x.1 - p.x.0) / (r - l) as f64;
            let uy = (p.y.1 - p.y.0) / (b - t) as f64;
            let u = ux.max(uy);
            let widen = |(lo, hi): (f64, f64), n: i32| {
                let c = 0.5 * (lo + hi);
                let half = 0.5 * u * n as f64;
                (c - half, c + half)
            };
            let (xr, yr) = (widen(p.x, r - l), widen(p.y, b - t));
            equal = axis_ticks(xr, yr, (false, false), p.size, p.scale);
            (xr, yr, &equal.0, &equal.1)
        } else {
            (p.x, p.y, &p.x_ticks, &p.y_ticks)
        };
    let sx = (r - l) as f64 / (px_range.1 - px_range.0);
    let sy = (b - t) as f64 / (py_range.1 - py_range.0);
    let px_x = |x: f64| l as f64 + (x - px_range.0) * sx;
    let px_y = |y: f64| b as f64 - (y - py_range.0) * sy;
    let to_px = |q: (f64, f64)| (px_x(q.0).round() as i32, px_y(q.1).round() as i32);
    let inside_x = |x: i32| x > l + m.frame && x < r - m.frame;
    let inside_y = |y: i32| y > t + m.frame && y < b - m.frame;

    // Grid.
    let grid = RGBColor(224, 224, 224);
    for &v in &x_ticks.values {
        let x = px_x(v).round() as i32;
        if inside_x(x) {
            line1(area, (x, t), (x, b), grid).map_err(|e| err(&e))?;
        }
    }
    for &v in &y_ticks.values {
        let y = px_y(v).round() as i32;
        if inside_y(y) {
            line1(area, (l, y), (r, y), grid).map_err(|e| err(&e))?;
        }
    }

    // Bands, under the data.
    for band in &figure.bands {
        let (x0, x1) = if figure.log_x {
            (band.x0.log10(), band.x1.log10())
        } else {
            (band.x0, band.x1)
        };
        if !(x0.is_finite() && x1.is_finite()) {
            continue;
        }
        let (a, b2) = (px_x(x0.min(x1)), px_x(x0.max(x1)));
        if b2 < l as f64 || a > r as f64 {
            continue;
        }
        let min = f64::from(band.min_px.max(1));
        let (a, b2) = if b2 - a < min {
            let c = 0.5 * (a + b2);
            (c - 0.5 * min, c + 0.5 * min)
        } else {
            (a, b2)
        };
        let x0 = (a.round() as i32).max(l + m.frame);
        let x1 = (b2.round() as i32).min(r - m.frame);
        if x1 >= x0 {
            area.draw(&Rectangle::new(
                [(x0, t + m.frame), (x1, b - m.frame)],
                band.color.to_plotters().filled(),
            ))
            .map_err(|e| err(&e))?;
        }
    }

    // Data.
    for (geometry, style, _) in &p.geometry {
        match geometry {
            Geometry::Lines(lines) => {
                for line in lines {
                    let px = dedup_pixels(line.iter().map(|&q| to_px(q)));
                    if px.len() < 2 {
                        continue;
                    }
                    match *style {
                        Style::Line { color, width } => {
                            stroke(area, mode, &px, color, width).map_err(|e| err(&e))?;
                        }
                        Style::Dashed {
                            color,
                            width,
                            dash,
                            gap,
                        } => {
                            for piece in dashes(&px, dash.max(1) as f64, gap as f64) {
                                stroke(area, mode, &piece, color, width).map_err(|e| err(&e))?;
                            }
                        }
                        _ => {}
                    }
                }
            }
            Geometry::Points(points) => {
                if let Style::Dots { color, size } = *style {
                    dots(area, mode, points.iter().map(|&q| to_px(q)), color, size)
                        .map_err(|e| err(&e))?;
                } else if let Style::Cells {
                    color,
                    width,
                    height,
                } = *style
                {
                    let fill = color.to_plotters().filled();
                    for &q in points {
                        let x0 = (px_x(q.0 - 0.5 * width).floor() as i32).max(l);
                        let x1 = (px_x(q.0 + 0.5 * width).ceil() as i32).min(r);
                        let y0 = (px_y(q.1 + 0.5 * height).floor() as i32).max(t);
                        let y1 = (px_y(q.1 - 0.5 * height).ceil() as i32).min(b);
                        area.draw(&Rectangle::new([(x0, y0), (x1, y1)], fill))
                            .map_err(|e| err(&e))?;
                    }
                } else {
                    for &q in points {
                        marker(area, mode, to_px(q), style).map_err(|e| err(&e))?;
                    }
                }
            }
        }
    }

    // Frame (growing outwards from the axes rectangle) and outward tick marks.
    let black = RGBColor(0, 0, 0);
    for i in 0..m.frame {
        let (l, r, t, b) = (l - i, r + i, t - i, b + i);
        for (a, c) in [
            ((l, t), (r, t)),
            ((r, t), (r, b)),
            ((r, b), (l, b)),
            ((l, b), (l, t)),
        ] {
            line1(area, a, c, black).map_err(|e| err(&e))?;
        }
    }
    let fw = m.frame;
    let minor_len = (m.tick_len + 1) / 2;
    let x_marks = x_ticks
        .values
        .iter()
        .map(|&v| (v, m.tick_len))
        .chain(x_ticks.minor.iter().map(|&v| (v, minor_len)));
    for (v, len) in x_marks {
        let x = px_x(v).round() as i32;
        if x >= l && x <= r {
            for k in 0..fw {
                let xx = x - (fw - 1) / 2 + k;
                line1(area, (xx, b + fw), (xx, b + fw - 1 + len), black).map_err(|e| err(&e))?;
            }
        }
    }
    let y_marks = y_ticks
        .values
        .iter()
        .map(|&v| (v, m.tick_len))
        .chain(y_ticks.minor.iter().map(|&v| (v, minor_len)));
    for (v, len) in y_marks {
        let y = px_y(v).round() as i32;
        if y >= t && y <= b {
            for k in 0..fw {
                let yy = y - (fw - 1) / 2 + k;
                line1(area, (l - fw, yy), (l - fw + 1 - len, yy), black).map_err(|e| err(&e))?;
            }
        }
    }

    // Tick labels.
    // A label that would touch the previous one is left out (its tick stays).
    let x_label_top = b as f64 + fw as f64 + tick_len + gap;
    let x_shown = apart(
        x_ticks
            .values
            .iter()
            .zip(&x_ticks.labels)
            .map(|(v, label)| (px_x(*v), tick_label.width(label) / 2.0)),
        gap,
    );
    for ((v, label), shown) in x_ticks.values.iter().zip(&x_ticks.labels).zip(x_shown) {
        let x = px_x(*v);
        if shown && x >= l as f64 - 0.5 && x <= r as f64 + 0.5 {
            tick_label
                .draw(
                    area,
                    label,
                    (x, x_label_top),
                    HAlign::Center,
                    VAlign::CapTop,
                )
                .map_err(|e| err(&e))?;
        }
    }
    let y_label_right = l as f64 - fw as f64 - tick_len - gap;
    let half_h = 0.5 * tick_label.height();
    let y_shown = apart(
        y_ticks.values.iter().map(|v| (-px_y(*v), half_h)),
        0.35 * m.tick as f64,
    );
    for ((v, label), shown) in y_ticks.values.iter().zip(&y_ticks.labels).zip(y_shown) {
        let y = px_y(*v);
        if shown && y >= t as f64 - 0.5 && y <= b as f64 + 0.5 {
            tick_label
                .draw(
                    area,
                    label,
                    (y_label_right, y),
                    HAlign::Right,
                    VAlign::DigitMiddle,
                )
                .map_err(|e| err(&e))?;
        }
    }

    // Axis labels and title.
    if !figure.x_label.is_empty() {
        desc.draw(
            area,
            &figure.x_label,
            ((l + r) as f64 / 2.0, b as f64 + x_desc_top_from_bottom),
            HAlign::Center,
            VAlign::CapTop,
            false,
        )
        .map_err(|e| err(&e))?;
    }
    for (i, line) in y_label_lines.iter().enumerate() {
        // Turned text: its top (the ascender side) faces the left margin; a second line to
        // the right of the first.
        desc.draw(
            area,
            line,
            (
                m.margin + 0.1 * m.desc as f64 + i as f64 * desc.line_height(),
                (t + b) as f64 / 2.0,
            ),
            HAlign::Center,
            VAlign::CapTop,
            true,
        )
        .map_err(|e| err(&e))?;
    }
    for (i, line) in title_lines.iter().enumerate() {
        // Centred over the axes, shifted only as far as needed to stay inside the panel.
        let half = title.width(line) / 2.0;
        let title_x = ((l + r) as f64 / 2.0)
            .min(w - title_pad(&m) - half)
            .max(title_pad(&m) + half);
        title
            .draw(
                area,
                line,
                (
                    title_x,
                    m.margin + 0.25 * m.title as f64 + i as f64 * title.line_height(),
                ),
                HAlign::Center,
                VAlign::CapTop,
                false,
            )
            .map_err(|e| err(&e))?;
    }

    for (i, row) in above_rows.iter().enumerate() {
        let row_w: f64 = row.iter().map(|&k| above_w[k]).sum::<f64>() - 1.2 * em;
        let mut x = ((l + r) as f64 / 2.0 - row_w / 2.0)
            .min(w - m.margin - row_w)
            .max(m.margin);
        let cy = title_bottom + f64::from(l_row) * (i as f64 + 0.5) - 0.15 * em;
        for &k in row {
            let (style, label) = &above[k];
            legend_entry(
                area,
                mode,
                style,
                label,
                &legend_text,
                (x.round() as i32, cy.round() as i32),
                (l_sample, l_pad),
            )
            .map_err(|e| err(&e))?;
            x += above_w[k];
        }
    }

    // Notes, over the data, under the legend.
    let note = Typesetter::new(face, m.legend, mode);
    let off = NOTE_OFFSET_EM * m.legend as f64;
    for (q, text) in &p.notes {
        let (x, y) = (px_x(q.0) + off, px_y(q.1) - off - note.digit_height());
        note.draw(area, text, (x, y), HAlign::Left, VAlign::CapTop, false)
            .map_err(|e| err(&e))?;
    }

    draw_legend(area, mode, figure, p, &m, face, (l, r, t, b)).map_err(|e| err(&e))?;
    if let Some(bar) = &figure.colour_bar {
        draw_colour_bar(area, mode, bar, &m, face, (r, t, b)).map_err(|e| err(&e))?;
    }
    Ok(())
}

/// Draws opaque `size × size` squares at the pixel centres `centres`, each covered pixel once
/// (a coverage mask of the drawing area), in a fixed order so the output is deterministic.
fn dots<E: std::error::Error + Send + Sync>(
    area: &DrawingArea<impl DrawingBackend<ErrorType = E>, Shift>,
    mode: &Mode,
    centres: impl Iterator<Item = (i32, i32)>,
    color: Rgb,
    size: u32,
) -> Result<(), DrawingAreaErrorKind<E>> {
    let (w, h) = area.dim_in_pixel();
    let (w, h) = (w as i32, h as i32);
    let s = size.clamp(1, 64) as i32;
    let lo = -(s - 1) / 2;
    if mode.is_vector() {
        // One square per distinct centre, in a fixed order.
        let mut c: Vec<(i32, i32)> = centres
            .filter(|&(x, y)| x + lo + s > 0 && x + lo < w && y + lo + s > 0 && y + lo < h)
            .collect();
        c.sort_unstable();
        c.dedup();
        let fill = color.to_plotters().filled();
        for (x, y) in c {
            area.draw(&Rectangle::new(
                [(x + lo, y + lo), (x + lo + s, y + lo + s)],
                fill,
            ))?;
        }
        return Ok(());
    }
    let mut mask = vec![false; (w.max(0) as usize) * (h.max(0) as usize)];
    for (cx, cy) in centres {
        for dy in lo..lo + s {
            let y = cy + dy;
            if y < 0 || y >= h {
                continue;
            }
            for dx in lo..lo + s {
                let x = cx + dx;
                if x >= 0 && x < w {
                    mask[(y * w + x) as usize] = true;
                }
            }
        }
    }
    let c = color.to_plotters();
    for (i, _) in mask.iter().enumerate().filter(|(_, m)| **m) {
        let i = i as i32;
        area.draw_pixel((i % w, i / w), &c)?;
    }
    Ok(())
}

fn dedup_pixels(points: impl Iterator<Item = (i32, i32)>) -> Vec<(i32, i32)> {
    let mut out: Vec<(i32, i32)> = Vec::new();
    for q in points {
        if out.last() != Some(&q) {
            out.push(q);
        }
    }
    out
}

/// Pixel offsets of a `width`-pixel brush built from 1-pixel anti-aliased lines.
fn brush(width: u32) -> Vec<(i32, i32)> {
    let w = width.max(1) as i32;
    let c = (w - 1) as f64 / 2.0;
    let r2 = (w as f64 / 2.0).powi(2) + 0.01;
    let mut out = Vec::new();
    for dx in 0..w {
        for dy in 0..w {
            if (dx as f64 - c).powi(2) + (dy as f64 - c).powi(2) <= r2 {
                out.push((dx - (w - 1) / 2, dy - (w - 1) / 2));
            }
        }
    }
    out
}

/// Strokes a pixel polyline `width` pixels wide. (plotters' own wide lines fill the outline
/// polygon, which leaves holes where a curve crosses itself, as phase-plane curves do.)
fn stroke<E: std::error::Error + Send + Sync>(
    area: &DrawingArea<impl DrawingBackend<ErrorType = E>, Shift>,
    mode: &Mode,
    px: &[(i32, i32)],
    color: Rgb,
    width: u32,
) -> Result<(), DrawingAreaErrorKind<E>> {
    if px.len() < 2 {
        return Ok(());
    }
    if mode.is_vector() {
        let style = color.to_plotters().stroke_width(width.max(1));
        return area.draw(&PathElement::new(px.to_vec(), style));
    }
    let style = color.to_plotters().stroke_width(1);
    let runs = rightward_runs(px);
    for (dx, dy) in brush(width) {
        for run in &runs {
            let shifted: Vec<(i32, i32)> = run.iter().map(|&(x, y)| (x + dx, y + dy)).collect();
            area.draw(&PathElement::new(shifted, style))?;
        }
    }
    Ok(())
}

/// Cuts a pixel polyline into dashes of `dash` pixels separated by `gap` pixels.
fn dashes(px: &[(i32, i32)], dash: f64, gap: f64) -> Vec<Vec<(i32, i32)>> {
    if gap <= 0.0 {
        return vec![px.to_vec()];
    }
    let mut out = Vec::new();
    let mut current: Vec<(i32, i32)> = vec![px[0]];
    let mut on = true;
    let mut left = dash; // length left in the current dash or gap
    let round = |p: (f64, f64)| (p.0.round() as i32, p.1.round() as i32);
    for seg in px.windows(2) {
        let a = (seg[0].0 as f64, seg[0].1 as f64);
        let b = (seg[1].0 as f64, seg[1].1 as f64);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let mut pos = 0.0;
        while len - pos > left {
            pos += left;
            let q = round((a.0 + (b.0 - a.0) * pos / len, a.1 + (b.1 - a.1) * pos / len));
            if on {
                current.push(q);
                out.push(std::mem::take(&mut current));
            } else {
                current = vec![q];
            }
            on = !on;
            left = if on { dash } else { gap };
        }
        left -= len - pos;
        if on {
            current.push(seg[1]);
        }
    }
    if on && current.len() > 1 {
        out.push(current);
    }
    out
}

/// Draws one marker (or dot) of `style` centred on pixel `c`.
fn marker<E: std::error::Error + Send + Sync>(
    area: &DrawingArea<impl DrawingBackend<ErrorType = E>, Shift>,
    mode: &Mode,
    c: (i32, i32),
    style: &Style,
) -> Result<(), DrawingAreaErrorKind<E>> {
    match *style {
        Style::Points { color, radius } => {
            area.draw(&Circle::new(c, radius.max(1), color.to_plotters().filled()))?;
        }
        Style::Cells { color, .. } => {
            area.draw(&Rectangle::new(
                [(c.0 - 6, c.1 - 6), (c.0 + 6, c.1 + 6)],
                color.to_plotters().filled(),
            ))?;
        }
        Style::Dots { color, size } => {
            // The legend sample: a square large enough to show the colour.
            let half = (size.max(5) as i32 * 2).min(9) / 2 + 1;
            area.draw(&Rectangle::new(
                [(c.0 - half, c.1 - half), (c.0 + half, c.1 + half)],
                color.to_plotters().filled(),
            ))?;
        }
        Style::Markers {
            color,
            shape,
            size,
            width,
        } => {
            let r = (size.max(2) as f64) / 2.0;
            let spokes: &[f64] = match shape {
                MarkerShape::Circle => {
                    area.draw(&Circle::new(
                        c,
                        r.round() as u32,
                        color.to_plotters().stroke_width(width.max(1)),
                    ))?;
                    &[]
                }
                MarkerShape::Cross => &[45.0, 135.0],
                MarkerShape::Star => &[90.0, 30.0, 150.0],
                MarkerShape::Diamond | MarkerShape::Square | MarkerShape::Triangle => {
                    let corners: &[(f64, f64)] = match shape {
                        MarkerShape::Diamond => &[(0.0, -1.0), (1.0, 0.0), (0.0, 1.0), (-1.0, 0.0)],
                        MarkerShape::Square => {
                            &[(-0.8, -0.8), (0.8, -0.8), (0.8, 0.8), (-0.8, 0.8)]
                        }
                        _ => &[(0.0, -1.0), (0.9, 0.6), (-0.9, 0.6)],
                    };
                    let mut px: Vec<(i32, i32)> = corners
                        .iter()
                        .map(|&(dx, dy)| {
                            (c.0 + (r * dx).round() as i32, c.1 + (r * dy).round() as i32)
                        })
                        .collect();
                    px.push(px[0]);
                    stroke(area, mode, &px, color, width)?;
                    &[]
                }
            };
            for deg in spokes {
                let (s, co) = deg.to_radians().sin_cos();
                let (dx, dy) = ((r * co).round() as i32, (r * s).round() as i32);
                stroke(
                    area,
                    mode,
                    &[(c.0 - dx, c.1 - dy), (c.0 + dx, c.1 + dy)],
                    color,
                    width,
                )?;
            }
        }
        Style::Line { .. } | Style::Dashed { .. } => {}
    }
    Ok(())
}

fn draw_legend<E: std::error::Error + Send + Sync>(
    area: &DrawingArea<impl DrawingBackend<ErrorType = E>, Shift>,
    mode: &Mode,
    figure: &Figure,
    p: &Prepared,
    m: &Metrics,
    face: &'static FontRef<'static>,
    (l, r, t, b): (i32, i32, i32, i32),
) -> Result<(), DrawingAreaErrorKind<E>> {
    let position = figure.legend;
    let entries = legend_entries(figure, p);
    if entries.is_empty() || matches!(position, LegendPosition::Hidden | LegendPosition::Above) {
        return Ok(());
    }
    let text = Typesetter::new(face, m.legend, mode);
    let text_w = entries
        .iter()
        .map(|(_, l)| text.width(l))
        .fold(0.0, f64::max)
        .ceil() as i32;
    let em = m.legend as f64;
    let pad = (0.6 * em).round() as i32;
    let row = (1.45 * em).round() as i32;
    let sample = (2.4 * em).round() as i32;
    let box_w = pad + sample + pad + text_w + pad;
    let box_h = row * entries.len() as i32 + pad;
    let inset = (0.5 * em).round() as i32 + m.frame;
    let left = match position {
        LegendPosition::UpperLeft | LegendPosition::LowerLeft => l + inset,
        _ => r - inset - box_w,
    };
    let top = match position {
        LegendPosition::LowerLeft | LegendPosition::LowerRight => b - inset - box_h,
        _ => t + inset,
    };
    area.draw(&Rectangle::new(
        [(left, top), (left + box_w, top + box_h)],
        WHITE.mix(0.92).filled(),
    ))?;
    box_border(area, (left, top), (left + box_w, top + box_h))?;
    for (i, (style, label)) in entries.iter().enumerate() {
        let cy = top + pad / 2 + row * i as i32 + row / 2;
        legend_entry(
            area,
            mode,
            style,
            label,
            &text,
            (left + pad, cy),
            (sample, pad),
        )?;
    }
    Ok(())
}

/// The grey of the legend's and the colour bar's borders.
const LEGEND_BORDER: RGBColor = RGBColor(110, 110, 110);

/// The one-pixel grey border of the box from `(x0, y0)` to `(x1, y1)`.
fn box_border<E: std::error::Error + Send + Sync>(
    area: &DrawingArea<impl DrawingBackend<ErrorType = E>, Shift>,
    (x0, y0): (i32, i32),
    (x1, y1): (i32, i32),
) -> Result<(), DrawingAreaErrorKind<E>> {
    for (a, c) in [
        ((x0, y0), (x1, y0)),
        ((x1, y0), (x1, y1)),
        ((x1, y1), (x0, y1)),
        ((x0, y1), (x0, y0)),
    ] {
        line1(area, a, c, LEGEND_BORDER)?;
    }
    Ok(())
}

/// The gap between the axes and a [`ColourBar`], the bar's width and the gap between the bar
/// and its labels, for legend text of `em` px.
fn colour_bar_measures(em: f64) -> (f64, f64, f64) {
    (1.0 * em, 1.1 * em, 0.4 * em)
}

/// Draws `bar` right of the axes whose right edge is `r` and whose top and bottom are `t`, `b`.
fn draw_colour_bar<E: std::error::Error + Send + Sync>(
    area: &DrawingArea<impl DrawingBackend<ErrorType = E>, Shift>,
    mode: &Mode,
    bar: &ColourBar,
    m: &Metrics,
    face: &'static FontRef<'static>,
    (r, t, b): (i32, i32, i32),
) -> Result<(), DrawingAreaErrorKind<E>> {
    let n = bar.colours.len();
    if n == 0 {
        return Ok(());
    }
    let em = m.legend as f64;
    let (gap, bar_w, pad) = colour_bar_measures(em);
    let x0 = r + gap.round() as i32;
    let x1 = x0 + bar_w.round() as i32;
    let edge_y = |k: usize| b as f64 - (b - t) as f64 * k as f64 / n as f64;
    for (k, c) in bar.colours.iter().enumerate() {
        let (y0, y1) = (edge_y(k + 1).round() as i32, edge_y(k).round() as i32);
        area.draw(&Rectangle::new(
            [(x0, y0), (x1, y1)],
            c.to_plotters().filled(),
        ))?;
    }
    box_border(area, (x0, t), (x1, b))?;
    let text = Typesetter::new(face, m.legend, mode);
    let tick = (0.3 * em).round() as i32;
    let ticks = bar.ticks((b - t) as f64, em);
    for (v, label) in ticks.values.iter().zip(&ticks.labels) {
        let y = b as f64 - (b - t) as f64 * (v - bar.lo) / (bar.hi - bar.lo);
        let yi = y.round() as i32;
        line1(area, (x1, yi), (x1 + tick, yi), LEGEND_BORDER)?;
        text.draw(
            area,
            label,
            (f64::from(x1) + pad, y),
            HAlign::Left,
            VAlign::DigitMiddle,
            false,
        )?;
    }
    Ok(())
}

/// The legend's entries: the labelled series, then the labelled bands (one per label).
fn legend_entries<'f>(figure: &'f Figure, p: &'f Prepared) -> Vec<(Style, &'f String)> {
    let mut entries: Vec<(Style, &String)> = p
        .geometry
        .iter()
        .filter_map(|(_, s, l)| l.as_ref().map(|l| (*s, l)))
        .collect();
    for band in &figure.bands {
        if let Some(label) = &band.label
            && !entries.iter().any(|(_, l)| *l == label)
        {
            let style = Style::Cells {
                color: band.color,
                width: 0.0,
                height: 0.0,
            };
            entries.push((style, label));
        }
    }
    entries
}

/// One legend entry: the sample `sample` px long from `(x0, cy)`, then the label `pad` px
/// after it.
fn legend_entry<E: std::error::Error + Send + Sync>(
    area: &DrawingArea<impl DrawingBackend<ErrorType = E>, Shift>,
    mode: &Mode,
    style: &Style,
    label: &str,
    text: &Typesetter<'_>,
    (x0, cy): (i32, i32),
    (sample, pad): (i32, i32),
) -> Result<(), DrawingAreaErrorKind<E>> {
    let x1 = x0 + sample;
    match *style {
        Style::Line { color, width } => {
            stroke(area, mode, &[(x0, cy), (x1, cy)], color, width.max(2))?
        }
        Style::Dashed {
            color,
            width,
            dash,
            gap,
        } => {
            for piece in dashes(&[(x0, cy), (x1, cy)], dash.max(1) as f64, gap as f64) {
                stroke(area, mode, &piece, color, width)?;
            }
        }
        Style::Points { .. } | Style::Markers { .. } | Style::Dots { .. } | Style::Cells { .. } => {
            marker(area, mode, ((x0 + x1) / 2, cy), style)?
        }
    }
    text.draw(
        area,
        label,
        ((x1 + pad) as f64, cy as f64),
        HAlign::Left,
        VAlign::DigitMiddle,
        false,
    )
}

/// The rows of a legend above the axes: entry indices filling `room` pixels greedily, given
/// each entry's width.
fn legend_rows(widths: &[f64], room: f64) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = 0.0;
    for (i, &w) in widths.iter().enumerate() {
        match rows.last_mut() {
            Some(row) if used + w <= room => {
                row.push(i);
                used += w;
            }
            _ => {
                rows.push(vec![i]);
                used = w;
            }
        }
    }
    rows
}

/// Renders into an RGB buffer (row-major, 3 bytes a pixel) through the same path as [`draw`],
/// for tests that look at the pixels.
#[cfg(test)]
pub(crate) fn render_rgb(figure: &Figure, series: &[Series<'_>]) -> Result<Vec<u8>, PlotError> {
    let path = Path::new("buffer.png");
    check_size(path, figure.size)?;
    let scale = text_scale(figure.size, figure.size.0, 1);
    let prepared = prepare(path, None, figure, series, figure.size, scale)?;
    let (w, h) = figure.size;
    let mut buf = vec![0u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, figure.size).into_drawing_area();
        root.fill(&WHITE).unwrap();
        render(path, &root, &Mode::Raster, figure, &prepared)?;
        root.present().unwrap();
    }
    Ok(buf)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::spectrum::{SpectrumOptions, power_spectrum};
    use crate::integrate::{DriveOptions, Rk4, Sampler, State, integrate};
    use crate::models::{Duffing, DuffingParams};
    use std::f64::consts::TAU;

    /// Eq 17 with the Fig 10(d) parameters at Ω = 1.8 (a period-1 orbit): 20 transient
    /// periods, then `periods` periods sampled 64 times each, and the stroboscopic points.
    struct Run {
        t: Vec<f64>,
        y: Vec<f64>,
        v: Vec<f64>,
        py: Vec<f64>,
        pv: Vec<f64>,
    }

    fn duffing_run(periods: usize) -> Run {
        let p = DuffingParams {
            gamma: 0.05,
            alpha1: 0.1,
            alpha2: 0.5,
            delta: 0.01,
            forcing: 0.5,
        };
        let omega = 1.8;
        let period = TAU / omega;
        let t0 = 20.0 * period;
        let mut rk = Rk4::new(period / 128.0).unwrap();
        let mut obs = (
            Sampler::new(t0, period / 64.0, periods * 64 + 1),
            Sampler::new(t0, period, periods + 1),
        );
        let t_end = t0 + periods as f64 * period;
        let x0 = State::<2>::new(0.0, 0.0);
        integrate(
            &Duffing::new(p, omega),
            &mut rk,
            0.0,
            &x0,
            t_end,
            &mut obs,
            &DriveOptions::default(),
        )
        .unwrap();
        let (a, b) = obs;
        Run {
            t: a.samples.iter().map(|s| s.0).collect(),
            y: a.samples.iter().map(|s| s.1[0]).collect(),
            v: a.samples.iter().map(|s| s.1[1]).collect(),
            py: b.samples.iter().map(|s| s.1[0]).collect(),
            pv: b.samples.iter().map(|s| s.1[1]).collect(),
        }
    }

    /// Checks the PNG signature and the IHDR size; returns the file's bytes.
    fn read_png(path: &Path, size: (u32, u32)) -> Vec<u8> {
        let bytes = std::fs::read(path).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", path.display());
        assert_eq!(&bytes[12..16], b"IHDR");
        let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
        let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
        assert_eq!((w, h), size);
        assert_eq!(&bytes[bytes.len() - 8..bytes.len() - 4], b"IEND");
        // A blank 1200 x 800 white PNG is ~12 kB; axes, text and a curve add much more.
        assert!(
            bytes.len() > 20_000,
            "{}: {} bytes",
            path.display(),
            bytes.len()
        );
        bytes
    }

    /// The directory holds exactly `names` (no temporary files left behind).
    fn assert_dir_holds(dir: &Path, names: &[&str]) {
        let mut found: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        found.sort();
        let mut want: Vec<String> = names.iter().map(|s| s.to_string()).collect();
        want.sort();
        assert_eq!(found, want);
    }

    fn dark_pixels(buf: &[u8], w: u32, rows: std::ops::Range<u32>) -> usize {
        rows.flat_map(|r| (0..w).map(move |c| ((r * w + c) * 3) as usize))
            .filter(|&i| buf[i] < 128 && buf[i + 1] < 128 && buf[i + 2] < 128)
            .count()
    }

    #[test]
    fn figure_functions_write_valid_deterministic_pngs() {
        let dir = tempfile::tempdir().unwrap();
        let r = duffing_run(24);
        let spec = power_spectrum(&r.t, &r.y, 1.8, &SpectrumOptions::default()).unwrap();
        let size = (1200, 800);
        for round in 0..2 {
            let d = dir.path();
            draw_time_history(d.join(format!("th{round}.png")), &r.t, &r.y, "(d) Ω = 1.8").unwrap();
            draw_phase_plane(
                d.join(format!("pp{round}.png")),
                &r.y,
                &r.v,
                &r.py,
                &r.pv,
                "(d) Ω = 1.8",
            )
            .unwrap();
            draw_spectrum(d.join(format!("ps{round}.png")), &spec, 4.0, "(d) Ω = 1.8").unwrap();
        }
        for name in ["th", "pp", "ps"] {
            let a = read_png(&dir.path().join(format!("{name}0.png")), size);
            let b = read_png(&dir.path().join(format!("{name}1.png")), size);
            assert!(a == b, "{name}: two renderings differ");
        }
        assert_dir_holds(
            dir.path(),
            &[
                "th0.png", "th1.png", "pp0.png", "pp1.png", "ps0.png", "ps1.png",
            ],
        );
    }

    #[test]
    fn panels_make_one_image_of_cells() {
        let dir = tempfile::tempdir().unwrap();
        let r = duffing_run(8);
        let spec = power_spectrum(&r.t, &r.y, 1.8, &SpectrumOptions::default()).unwrap();
        let mut panels = vec![
            time_history_figure(&r.t, &r.y, "(a)"),
            phase_plane_figure(&r.y, &r.v, &r.py, &r.pv, "(b)"),
            spectrum_figure(&spec, 4.0, "(c)"),
        ];
        for (f, _) in &mut panels {
            f.size = (600, 450);
        }
        let path = dir.path().join("panels.png");
        draw_panels(&path, 2, 2, &panels).unwrap();
        read_png(&path, (1200, 900));
        for (rows, cols) in [(1, 2), (0, 3), (3, 0)] {
            assert!(matches!(
                draw_panels(&path, rows, cols, &panels),
                Err(PlotError::InvalidLayout { panels: 3, .. })
            ));
        }
        // An invalid series in panel 2 is reported with its panel.
        let mut bad = panels.clone();
        bad[2].1[0].y = Cow::Owned(vec![f64::NAN; spec.len()]);
        let e = draw_panels(&path, 2, 2, &bad).unwrap_err();
        assert!(
            matches!(
                e,
                PlotError::NoFinitePoint {
                    panel: Some(2),
                    index: 0,
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("panel 2"), "{e}");
    }

    #[test]
    fn text_renders_with_the_embedded_font() {
        let x = [0.0, 1.0, 2.0];
        let y = [0.0, 1.0, 0.5];
        let series = [Series::new(
            &x[..],
            &y[..],
            Style::Line {
                color: Rgb::BLUE,
                width: 2,
            },
        )];
        let mut fig = Figure::new("A title with ω, Ω, é and 10⁻³", "", "");
        fig.size = (800, 600);
        let with_title = render_rgb(&fig, &series).unwrap();
        fig.title.clear();
        let without = render_rgb(&fig, &series).unwrap();
        // The title adds its ink (the layout shift moves but does not lengthen the frame).
        let all = 0..600;
        let (a, b) = (
            dark_pixels(&with_title, 800, all.clone()),
            dark_pixels(&without, 800, all),
        );
        assert!(a > b + 500, "{a} vs {b}");
        // Text alone, straight onto a blank buffer, from the embedded typeface.
        let mut buf = vec![255u8; 400 * 100 * 3];
        {
            let root = BitMapBackend::with_buffer(&mut buf, (400, 100)).into_drawing_area();
            let face = typeface().expect("the embedded font parses");
            Typesetter::new(face, 30.0, &Mode::Raster)
                .draw(
                    &root,
                    "Poincaré ω/Ω",
                    (10.0, 50.0),
                    HAlign::Left,
                    VAlign::DigitMiddle,
                    false,
                )
                .unwrap();
            root.present().unwrap();
        }
        assert!(dark_pixels(&buf, 400, 0..100) > 500);
        // Tick labels are drawn too: dark pixels left of the axes, in the label column.
        assert!(dark_pixels(&without, 800, 100..500) > 500);
    }

    #[test]
    fn dots_cover_their_squares_once_and_fast() {
        // 2·10^5 points on a 1600 x 1000 figure, two colours.
        let n = 200_000;
        let x: Vec<f64> = (0..n).map(|i| (i % 1000) as f64 / 1000.0).collect();
        let y: Vec<f64> = (0..n)
            .map(|i| ((i as f64) * 0.618_034).fract() * 2.0 - 1.0)
            .collect();
        let fig = Figure {
            size: (1600, 1000),
            x_range: Some((0.0, 1.0)),
            y_range: Some((-1.0, 1.0)),
            ..Figure::new("dots", "x", "y")
        };
        let s = [
            Series::new(
                &x[..],
                &y[..],
                Style::Dots {
                    color: Rgb::BLUE,
                    size: 2,
                },
            )
            .with_label("forward"),
            Series::new(
                &x[..10],
                &y[..10],
                Style::Dots {
                    color: Rgb::RED,
                    size: 3,
                },
            )
            .with_label("backward"),
        ];
        let start = std::time::Instant::now();
        let a = render_rgb(&fig, &s).unwrap();
        let elapsed = start.elapsed();
        let b = render_rgb(&fig, &s).unwrap();
        assert!(a == b, "two renderings differ");
        let blue = a.chunks(3).filter(|p| p == &[0, 70, 190]).count();
        assert!(blue > 100_000, "{blue} blue pixels");
        // Generous even for the dev profile (release takes a few tens of ms).
        assert!(elapsed.as_secs_f64() < 5.0, "{elapsed:?}");
        // A single dot of size 3 covers exactly 9 pixels.
        let one = [Series::new(
            &[0.5][..],
            &[0.0][..],
            Style::Dots {
                color: Rgb::RED,
                size: 3,
            },
        )];
        let c = render_rgb(&fig, &one).unwrap();
        assert_eq!(c.chunks(3).filter(|p| p == &[205, 20, 20]).count(), 9);
    }

    #[test]
    fn bad_series_are_errors_not_panics() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("bad.png");
        let fig = Figure::new("t", "x", "y");
        let line = Style::Line {
            color: Rgb::BLUE,
            width: 1,
        };
        let nan = [f64::NAN; 5];
        let ok = [1.0, 2.0, 3.0, 4.0, 5.0];
        let empty: [f64; 0] = [];

        let e = draw(&path, &fig, &[]).unwrap_err();
        assert!(matches!(e, PlotError::NoSeries { panel: None, .. }), "{e}");
        let e = draw(&path, &fig, &[Series::new(&empty[..], &empty[..], line)]).unwrap_err();
        assert!(matches!(e, PlotError::NoFinitePoint { len: 0, .. }), "{e}");
        let e = draw(
            &path,
            &fig,
            &[Series::new(&ok[..], &nan[..], line).with_label("yaw")],
        )
        .unwrap_err();
        assert!(matches!(e, PlotError::NoFinitePoint { len: 5, .. }), "{e}");
        assert!(
            e.to_string().contains("yaw") && e.to_string().contains("bad.png"),
            "{e}"
        );
        let e = draw(&path, &fig, &[Series::new(&ok[..], &ok[..3], line)]).unwrap_err();
        assert!(
            matches!(
                e,
                PlotError::LengthMismatch {
                    x_len: 5,
                    y_len: 3,
                    ..
                }
            ),
            "{e}"
        );
        let s = [Series::new(&ok[..], &ok[..], line)];
        for r in [
            (1.0, 1.0),
            (2.0, 1.0),
            (f64::NAN, 1.0),
            (0.0, f64::INFINITY),
        ] {
            let f = Figure {
                x_range: Some(r),
                ..fig.clone()
            };
            assert!(matches!(
                draw(&path, &f, &s),
                Err(PlotError::InvalidRange { axis: 'x', .. })
            ));
        }
        let f = Figure {
            log_y: true,
            y_range: Some((0.0, 1.0)),
            ..fig.clone()
        };
        assert!(matches!(
            draw(&path, &f, &s),
            Err(PlotError::InvalidRange { axis: 'y', .. })
        ));
        let zeros = [0.0, -1.0, 0.0, 0.0, -3.0];
        let f = Figure {
            log_y: true,
            ..fig.clone()
        };
        let e = draw(&path, &f, &[Series::new(&ok[..], &zeros[..], line)]).unwrap_err();
        assert!(matches!(e, PlotError::NoPositiveValue { .. }), "{e}");
        for size in [(0, 800), (1200, 10), (20_000, 800)] {
            let f = Figure {
                size,
                ..fig.clone()
            };
            assert!(matches!(
                draw(&path, &f, &s),
                Err(PlotError::InvalidSize { .. })
            ));
        }
        let e = draw(dir.path().join("missing/dir.png"), &fig, &s).unwrap_err();
        assert!(matches!(e, PlotError::Io { .. }), "{e}");
        // Nothing was written by any of these.
        assert_dir_holds(dir.path(), &[]);
    }

    #[test]
    fn extreme_sizes_and_ranges_never_panic() {
        let x = [0.0, 1.0, 2.0];
        let y = [1e-3, 2.0, -1.0];
        let s = [Series::new(
            &x[..],
            &y[..],
            Style::Line {
                color: Rgb::BLUE,
                width: 3,
            },
        )
        .with_label("a long legend label that does not fit")];
        for size in [
            (64, 64),
            (64, 400),
            (400, 64),
            (100, 80),
            (3000, 200),
            (200, 3000),
        ] {
            for log_y in [false, true] {
                let f = Figure {
                    size,
                    log_y,
                    ..Figure::new("A title", "x label", "y label")
                };
                match render_rgb(&f, &s) {
                    Ok(_) | Err(PlotError::Render { .. }) => {}
                    Err(e) => panic!("{size:?}: {e}"),
                }
            }
        }
        let huge = [-1e308, 1e308];
        let s2 = [Series::new(
            &huge[..],
            &huge[..],
            Style::Line {
                color: Rgb::BLUE,
                width: 1,
            },
        )];
        let e = render_rgb(&Figure::default(), &s2).unwrap_err();
        assert!(
            matches!(e, PlotError::InvalidRange { axis: 'x', .. }),
            "{e}"
        );
        let f = Figure {
            y_range: Some((1.0, 1.0 + 1e-15)),
            ..Figure::default()
        };
        let e = render_rgb(&f, &s).unwrap_err();
        assert!(
            matches!(e, PlotError::InvalidRange { axis: 'y', .. }),
            "{e}"
        );
        // A constant series gets a range around its value.
        let c = [2.0, 2.0, 2.0];
        let s3 = [Series::new(
            &c[..],
            &c[..],
            Style::Points {
                color: Rgb::RED,
                radius: 4,
            },
        )];
        render_rgb(
            &Figure {
                size: (400, 300),
                ..Figure::default()
            },
            &s3,
        )
        .unwrap();
        assert!(linear_ticks(0.0, 1e-320, 5).values.len() <= 20);
    }

    #[test]
    fn a_failed_draw_leaves_the_previous_file_alone() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("fig.png");
        let x = [0.0, 1.0, 2.0, 3.0];
        let good = [Series::new(
            &x[..],
            &x[..],
            Style::Line {
                color: Rgb::RED,
                width: 2,
            },
        )];
        let fig = Figure::new("good", "x", "y");
        draw(&path, &fig, &good).unwrap();
        let before = std::fs::read(&path).unwrap();
        let nan = [f64::NAN; 4];
        let bad = [Series::new(
            &x[..],
            &nan[..],
            Style::Line {
                color: Rgb::RED,
                width: 2,
            },
        )];
        assert!(draw(&path, &fig, &bad).is_err());
        assert_eq!(std::fs::read(&path).unwrap(), before);
        // A render error after the temporary file exists: the file name is a directory, so the
        // final rename fails; the temporary file is removed.
        let dir_path = dir.path().join("taken.png");
        std::fs::create_dir(&dir_path).unwrap();
        std::fs::write(dir_path.join("x"), b"x").unwrap();
        let e = draw(&dir_path, &fig, &good).unwrap_err();
        assert!(matches!(e, PlotError::Io { .. }), "{e}");
        assert_dir_holds(dir.path(), &["fig.png", "taken.png"]);
    }

    #[test]
    fn partial_nans_and_log_axis_zeros_are_handled() {
        let x: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let mut y: Vec<f64> = x.iter().map(|v| (v / 10.0).sin()).collect();
        y[50] = f64::NAN;
        y[51] = f64::INFINITY;
        let fig = Figure {
            size: (400, 300),
            ..Figure::new("", "x", "y")
        };
        let s = [Series::new(
            &x[..],
            &y[..],
            Style::Line {
                color: Rgb::BLUE,
                width: 1,
            },
        )];
        let p = prepare(Path::new("p.png"), None, &fig, &s, fig.size, 1.0).unwrap();
        match &p.geometry[0].0 {
            Geometry::Lines(l) => {
                assert_eq!(l.len(), 2);
                assert_eq!(l[0].len(), 50);
                assert_eq!(l[1].len(), 48);
            }
            g => panic!("{g:?}"),
        }
        render_rgb(&fig, &s).unwrap();
        // Zeros and negative values on a log axis sit at the floor max·1e-12.
        let power = [0.0, -1.0, 1e-3, 1.0, 0.0];
        let f = Figure {
            log_y: true,
            size: (400, 300),
            ..Figure::new("", "", "")
        };
        let s = [Series::new(
            &x[..5],
            &power[..],
            Style::Line {
                color: Rgb::BLUE,
                width: 1,
            },
        )];
        let p = prepare(Path::new("p.png"), None, &f, &s, f.size, 1.0).unwrap();
        assert_eq!(p.y.0, -12.0);
        match &p.geometry[0].0 {
            Geometry::Lines(l) => {
                let ys: Vec<f64> = l[0].iter().map(|q| q.1).collect();
                assert_eq!(ys, vec![-12.0, -12.0, -3.0, 0.0, -12.0]);
            }
            g => panic!("{g:?}"),
        }
        render_rgb(&f, &s).unwrap();
    }

    #[test]
    fn lines_are_clipped_at_the_axes_not_pinned_to_them() {
        let r = Rect {
            x0: 0.0,
            x1: 1.0,
            y0: 0.0,
            y1: 1.0,
        };
        let pts = [
            Some((-1.0, 0.5)),
            Some((0.5, 0.5)),
            Some((0.5, 2.0)),
            Some((0.6, 3.0)),
            Some((0.7, 0.5)),
            None,
            Some((0.8, 0.5)),
            Some((0.9, 0.6)),
        ];
        let lines = clip_polyline(pts.into_iter(), &r);
        // (0.6, 3) -> (0.7, 0.5) enters at t = 0.8, x = 0.68.
        let expected = [
            vec![(0.0, 0.5), (0.5, 0.5), (0.5, 1.0)],
            vec![(0.68, 1.0), (0.7, 0.5)],
            vec![(0.8, 0.5), (0.9, 0.6)],
        ];
        assert_eq!(lines.len(), expected.len());
        for (got, want) in lines.iter().zip(&expected) {
            assert_eq!(got.len(), want.len());
            for (g, w) in got.iter().zip(want) {
                assert!(
                    (g.0 - w.0).abs() < 1e-12 && (g.1 - w.1).abs() < 1e-12,
                    "{lines:?}"
                );
            }
        }
        assert!(r.clip((2.0, 2.0), (3.0, 3.0)).is_none());
        // Points outside a user range are dropped, not drawn on the border.
        let fig = Figure {
            x_range: Some((0.0, 1.0)),
            size: (400, 300),
            ..Figure::default()
        };
        let xs = [-5.0, 0.5, 5.0];
        let s = [Series::new(
            &xs[..],
            &xs[..],
            Style::Points {
                color: Rgb::RED,
                radius: 3,
            },
        )];
        let p = prepare(Path::new("p.png"), None, &fig, &s, fig.size, 1.0).unwrap();
        assert_eq!(p.geometry[0].0, Geometry::Points(vec![(0.5, 0.5)]));
    }

    #[test]
    fn tick_labels_are_round_numbers() {
        let t = linear_ticks(0.0, 4.0, 8);
        assert_eq!(t.values, vec![0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(t.labels, vec!["0", "1", "2", "3", "4"]);
        let t = linear_ticks(-1.62, 1.62, 7);
        assert_eq!(
            t.labels,
            vec![
                "\u{2212}1.5",
                "\u{2212}1.0",
                "\u{2212}0.5",
                "0.0",
                "0.5",
                "1.0",
                "1.5"
            ]
        );
        let t = linear_ticks(0.0, 1.0, 5);
        assert_eq!(t.labels, vec!["0.00", "0.25", "0.50", "0.75", "1.00"]);
        let t = linear_ticks(11_890.0, 12_670.0, 8);
        assert_eq!(t.values.first(), Some(&11_900.0));
        assert!(t.labels.iter().all(|l| !l.contains('.')));
        let t = linear_ticks(0.0, 3e-5, 4);
        assert_eq!(t.labels, vec!["0", "1e-5", "2e-5", "3e-5"]);
        let t = linear_ticks(0.0, 2e6, 5);
        assert_eq!(t.labels[1], "5e5");
        for (lo, hi, n) in [(0.3, 0.31, 6), (-7.0, 1234.5, 9), (1e-9, 2e-9, 3)] {
            let t = linear_ticks(lo, hi, n);
            assert!(
                t.values.len() >= 2 && t.values.len() <= n,
                "{lo} {hi}: {:?}",
                t.values
            );
            assert!(
                t.values
                    .iter()
                    .all(|v| *v >= lo - 1e-9 * (hi - lo) && *v <= hi + 1e-9 * (hi - lo))
            );
        }
        assert_eq!(power_of_ten(-12), "10^\u{2212}12");
        assert_eq!(power_of_ten(3), "10^3");
        assert_eq!(
            TickLabel::parts("10^\u{2212}12"),
            ("10", Some("\u{2212}12"))
        );
        assert_eq!(TickLabel::parts("\u{2212}1.5"), ("\u{2212}1.5", None));
        // 12.4 decades in 560 px, labels 76 px apart: every second decade, the others minor.
        let t = log_ticks(-12.0, 0.4, 560.0, 76.0);
        assert_eq!(t.values, vec![-12.0, -10.0, -8.0, -6.0, -4.0, -2.0, 0.0]);
        assert_eq!(t.labels[0], "10^\u{2212}12");
        assert_eq!(t.minor, vec![-11.0, -9.0, -7.0, -5.0, -3.0, -1.0]);
        assert_eq!(
            TickLabel::parts("2×10^\u{2212}5"),
            ("2×10", Some("\u{2212}5"))
        );
        // Within a decade: 1-2-5 mantissas, plain decimals in [0.01, 1000].
        let t = log_ticks(-0.9, -0.1, 400.0, 60.0);
        assert_eq!(t.labels, vec!["0.2", "0.5"]);
        assert_eq!(t.minor.len(), 4, "{:?}", t.minor);
        // Three decades with room: every decade labelled, 2..9 as minor ticks.
        let t = log_ticks(-1.0, 2.0, 600.0, 60.0);
        assert_eq!(t.labels, vec!["0.1", "1", "10", "100"]);
        assert_eq!(t.minor.len(), 3 * 8);
        let t = log_ticks(-7.2, -4.5, 300.0, 60.0);
        assert_eq!(t.labels[0], "10^\u{2212}7");
        // Less than a mantissa step: linear ticks of the value.
        let t = log_ticks(0.01, 0.05, 300.0, 60.0);
        assert!(t.values.len() >= 2, "{:?}", t);
    }

    /// The log tick generator never puts two labels closer than the spacing asked for, and
    /// labels at least two ticks whenever the axis has room for two labels.
    #[test]
    fn log_tick_labels_never_collide() {
        let mut seed = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..4000 {
            let a = -300.0 + 320.0 * next();
            let span = 10f64.powf(-1.5 + 4.0 * next());
            let len = 80.0 + 2000.0 * next();
            let spacing = 20.0 + 120.0 * next();
            let t = log_ticks(a, a + span, len, spacing);
            let per = len / span;
            assert_eq!(t.values.len(), t.labels.len());
            for w in t.values.windows(2) {
                assert!(
                    (w[1] - w[0]) * per >= spacing - 1e-6,
                    "[{a}, {}] {len} px, {spacing} px: {:?}",
                    a + span,
                    t
                );
            }
            assert!(
                t.values
                    .iter()
                    .chain(&t.minor)
                    .all(|v| *v >= a - 1e-6 && *v <= a + span + 1e-6)
            );
            if len >= 2.5 * spacing && span >= 0.5 {
                assert!(
                    t.values.len() >= 2,
                    "[{a}, {}] {len} {spacing}: {t:?}",
                    a + span
                );
            }
        }
    }

    /// A band one point wide (x0 = x1) is drawn `min_px` pixels wide, under the data.
    #[test]
    fn a_point_wide_band_is_drawn_min_px_wide() {
        let tint = Rgb(250, 208, 208);
        let mut fig = Figure {
            x_range: Some((0.0, 10.0)),
            y_range: Some((0.0, 1.0)),
            legend: LegendPosition::Hidden,
            ..Figure::new("", "x", "y")
        };
        fig.bands.push(Band {
            x0: 3.0,
            x1: 3.0,
            color: tint,
            min_px: 7,
            label: None,
        });
        let s = [Series::new(
            vec![0.0, 10.0],
            vec![0.9, 0.9],
            Style::Line {
                color: Rgb::BLUE,
                width: 1,
            },
        )];
        let buf = render_rgb(&fig, &s).unwrap();
        let (w, h) = fig.size;
        let tinted = |x: u32, y: u32| {
            let i = ((y * w + x) * 3) as usize;
            (buf[i], buf[i + 1], buf[i + 2]) == (tint.0, tint.1, tint.2)
        };
        let columns = (0..w).filter(|&x| tinted(x, h / 2)).count();
        assert!((7..=8).contains(&columns), "{columns} tinted columns");
        // Over most of the axes' height.
        let x = (0..w).find(|&x| tinted(x, h / 2)).unwrap();
        let rows = (0..h).filter(|&y| tinted(x, y)).count();
        assert!(rows as f64 > 0.5 * h as f64, "{rows} tinted rows");
    }

    #[test]
    fn a_colour_bar_stands_right_of_the_axes_lowest_bin_at_the_bottom() {
        let (c0, c1) = (Rgb(10, 200, 30), Rgb(200, 20, 150));
        let series = [Series::new(
            vec![0.0, 1.0],
            vec![0.0, 1.0],
            Style::Line {
                color: Rgb::BLUE,
                width: 1,
            },
        )];
        let plain = Figure {
            x_range: Some((0.0, 1.0)),
            y_range: Some((0.0, 1.0)),
            ..Figure::new("", "x", "y")
        };
        let fig = Figure {
            colour_bar: Some(ColourBar {
                colours: vec![c0, c1],
                lo: -1.0,
                hi: 1.0,
            }),
            ..plain.clone()
        };
        let buf = render_rgb(&fig, &series).unwrap();
        let (w, h) = fig.size;
        let is = |x: u32, y: u32, c: Rgb| {
            let i = ((y * w + x) * 3) as usize;
            (buf[i], buf[i + 1], buf[i + 2]) == (c.0, c.1, c.2)
        };
        // The axes make room for the bar: they are narrower.
        let (width_plain, _) = axes_px(&plain, &series).unwrap();
        let (width, _) = axes_px(&fig, &series).unwrap();
        assert!(width < width_plain - 50.0, "{width} vs {width_plain}");
        // Columns right of the data (the diagonal ends at the axes' right edge) holding the
        // first colour near the bottom and the second near the top of the bar.
        let col = |c: Rgb, y: u32| (0..w).filter(|&x| is(x, y, c)).collect::<Vec<_>>();
        let (low, high) = (col(c0, (0.75 * h as f64) as u32), col(c1, h / 3));
        assert!(!low.is_empty() && !high.is_empty());
        assert_eq!(low, high, "one bar, the same columns");
        let data_right = (0..w)
            .filter(|&x| (0..h).any(|y| is(x, y, Rgb::BLUE)))
            .max()
            .unwrap();
        assert!(low[0] > data_right, "{} left of {data_right}", low[0]);
        assert!(col(c0, h / 3).is_empty() && col(c1, (0.75 * h as f64) as u32).is_empty());
        // Its labels fit in the image: the longest ends before the right border.
        assert!(*low.last().unwrap() < w - 60);
    }

    #[test]
    fn titles_wrap_at_spaces() {
        let width = |l: &str| l.chars().count() as f64;
        assert_eq!(wrap_lines("short", 3, 10.0, width), vec!["short"]);
        assert_eq!(
            wrap_lines("aaaa bbbb cccc dddd", 3, 10.0, width),
            vec!["aaaa bbbb", "cccc dddd"]
        );
        assert_eq!(
            wrap_lines("aaaa bbbb cccc dddd eeee ffff gggg", 3, 10.0, width),
            vec!["aaaa bbbb", "cccc dddd", "eeee ffff gggg"]
        );
        assert!(wrap_lines("", 3, 10.0, width).is_empty());
    }

    /// Renders a grid of panels into an RGB buffer through the same path as [`draw_panels`].
    fn render_panels_rgb(
        rows: usize,
        cols: usize,
        panels: &[(Figure, Vec<Series<'_>>)],
    ) -> ((u32, u32), Vec<u8>) {
        let path = Path::new("buffer.png");
        let (size, prepared) = prepare_panels(path, rows, cols, panels).unwrap();
        let cells: Vec<(&Figure, &Prepared)> =
            panels.iter().map(|(f, _)| f).zip(&prepared).collect();
        let mut buf = vec![0u8; (size.0 * size.1 * 3) as usize];
        {
            let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
            paint(path, &root, &Mode::Raster, Some((rows, cols)), &cells).unwrap();
        }
        (size, buf)
    }

    /// The leftmost and rightmost columns of `x0..x1` that are black in every row of `y0..y1`
    /// (the axes frame's vertical sides; text and curves are broken or not black).
    fn frame_sides(buf: &[u8], w: u32, (x0, x1): (u32, u32), (y0, y1): (u32, u32)) -> (u32, u32) {
        let black = |x: u32, y: u32| {
            let i = ((y * w + x) * 3) as usize;
            buf[i] < 40 && buf[i + 1] < 40 && buf[i + 2] < 40
        };
        let tall: Vec<u32> = (x0..x1)
            .filter(|&x| (y0..y1).all(|y| black(x, y)))
            .collect();
        (*tall.first().unwrap(), *tall.last().unwrap())
    }

    #[test]
    fn stacked_panels_share_their_plotting_areas_left_and_right_edges() {
        // Tick labels "0.5" against "−20000": different widths, one left edge.
        let x = vec![0.0, 1.0, 2.0];
        let panel = |y: Vec<f64>, label: &str| {
            let f = Figure {
                size: (1200, 460),
                legend: LegendPosition::Hidden,
                ..Figure::new("", "time (s)", label)
            };
            (
                f,
                vec![Series::new(
                    x.clone(),
                    y,
                    Style::Line {
                        color: Rgb::BLUE,
                        width: 2,
                    },
                )],
            )
        };
        let panels = vec![
            panel(vec![0.0, 0.5, 1.0], "rudder δ (deg)"),
            panel(vec![-20000.0, 0.0, 20000.0], "heading ψ (deg)"),
            panel(
                vec![-1.0, 0.0, 1.0],
                "a much longer label that needs two lines here",
            ),
        ];
        let ((w, h), buf) = render_panels_rgb(3, 1, &panels);
        assert_eq!((w, h), (1200, 1380));
        let sides: Vec<(u32, u32)> = (0..3)
            .map(|k| frame_sides(&buf, w, (0, w), (k * 460 + 150, k * 460 + 300)))
            .collect();
        assert!(sides.iter().all(|s| *s == sides[0]), "{sides:?}");
        // Unaligned, the first panel's axes would start further left (narrower labels).
        let alone = {
            let f = &panels[0];
            let path = Path::new("buffer.png");
            let scale = text_scale(f.0.size, f.0.size.0, 1);
            let p = prepare(path, None, &f.0, &f.1, f.0.size, scale).unwrap();
            let m = Metrics::new(scale);
            layout(
                typeface().unwrap(),
                &Mode::Raster,
                &m,
                &f.0,
                &p,
                (1200.0, 460.0),
                None,
            )
            .edges
        };
        assert!(
            alone.left.round() < f64::from(sides[0].0) - 10.0,
            "{alone:?} {sides:?}"
        );
    }

    /// The axes size that labels are placed in is the drawn frame's, also under a title
    /// wrapped onto two lines and a legend above the axes (issue 14: Fig 4(a)'s label stood
    /// off its curve when the layout assumed one title line).
    #[test]
    fn axes_px_is_the_drawn_frame_under_wrapped_titles() {
        let x = vec![0.0, 1.0, 2.0];
        let series = vec![
            Series::new(
                x.clone(),
                vec![0.0, 0.5, 1.0],
                Style::Line {
                    color: Rgb::BLUE,
                    width: 2,
                },
            )
            .with_label("stable"),
        ];
        let figure = |title: &str| Figure {
            legend: LegendPosition::Above,
            ..Figure::new(title, "Ω", "amplitude")
        };
        let long = "Fig 4(a): gamma = 0.05, alpha1 = 0.1, alpha2 = 0.5 — one-harmonic balance \
                    (Eqs 18-25)";
        let mut heights = Vec::new();
        for title in ["Fig 4(a)", long] {
            let f = figure(title);
            let (w, h) = f.size;
            let (aw, ah) = axes_px(&f, &series).unwrap();
            let buf = render_rgb(&f, &series).unwrap();
            let (l, r) = frame_sides(&buf, w, (0, w), (h / 2 - 40, h / 2 + 40));
            // The frame's top and bottom: the rows black over the middle columns.
            let black = |x: u32, y: u32| {
                let i = ((y * w + x) * 3) as usize;
                buf[i] < 40 && buf[i + 1] < 40 && buf[i + 2] < 40
            };
            let wide: Vec<u32> = (0..h)
                .filter(|&y| (w / 2 - 40..w / 2 + 40).all(|x| black(x, y)))
                .collect();
            let (t, b) = (wide[0], *wide.last().unwrap());
            assert!(
                (f64::from(r - l) - aw).abs() <= 3.0,
                "{title}: {aw} vs {l}..{r}"
            );
            assert!(
                (f64::from(b - t) - ah).abs() <= 3.0,
                "{title}: {ah} vs {t}..{b}"
            );
            heights.push(ah);
        }
        // The second title line takes about a line of text off the axes.
        assert!(heights[0] - heights[1] > 30.0, "{heights:?}");
    }

    #[test]
    fn side_by_side_panels_share_their_tops_and_bottoms() {
        let x = vec![0.0, 1.0, 2.0];
        let panel = |title: &str| {
            let f = Figure {
                legend: LegendPosition::Hidden,
                ..Figure::new(title, "t", "y")
            };
            (
                f,
                vec![Series::new(
                    x.clone(),
                    x.clone(),
                    Style::Line {
                        color: Rgb::BLUE,
                        width: 2,
                    },
                )],
            )
        };
        let panels = vec![
            panel("short"),
            panel("a title long enough to be broken into two lines over this panel of 1200 px"),
        ];
        let (_, prepared) = prepare_panels(Path::new("b.png"), 1, 2, &panels).unwrap();
        let (a, b) = (prepared[0].align.unwrap(), prepared[1].align.unwrap());
        assert_eq!((a.top, a.bottom), (b.top, b.bottom));
    }

    #[test]
    fn log_x_axes_tick_decades_and_skip_nonpositive_values() {
        let f = Figure {
            log_x: true,
            ..Figure::new("", "wave amplitude f (m)", "y")
        };
        let s = vec![Series::new(
            vec![-1.0, 0.0, 0.01, 0.1, 1.0, 10.0, 100.0],
            vec![1.0, 1.0, 1.0, 2.0, 3.0, 4.0, 5.0],
            Style::Line {
                color: Rgb::BLUE,
                width: 2,
            },
        )];
        let path = Path::new("b.png");
        let p = prepare(path, None, &f, &s, f.size, 1.0).unwrap();
        // Plot coordinates are exponents: 10^-2 .. 10^2 plus 3 % of 4 decades.
        assert!(
            (p.x.0 + 2.12).abs() < 1e-9 && (p.x.1 - 2.12).abs() < 1e-9,
            "{:?}",
            p.x
        );
        assert_eq!(p.x_ticks.values, vec![-2.0, -1.0, 0.0, 1.0, 2.0]);
        assert_eq!(p.x_ticks.labels, vec!["0.01", "0.1", "1", "10", "100"]);
        assert!(!p.x_ticks.minor.is_empty());
        let Geometry::Lines(lines) = &p.geometry[0].0 else {
            panic!("a line")
        };
        // x = -1 and 0 are left out: one polyline from 0.01 on.
        assert_eq!(lines.len(), 1);
        assert_eq!(lines[0].first().unwrap().0, -2.0);
        // Without a positive x there is no log axis.
        let none = vec![Series::new(
            vec![-1.0, 0.0],
            vec![1.0, 2.0],
            Style::Line {
                color: Rgb::BLUE,
                width: 2,
            },
        )];
        assert!(matches!(
            prepare(path, None, &f, &none, f.size, 1.0),
            Err(PlotError::NoPositiveValue { axis: 'x', .. })
        ));
        // A log x range must be positive.
        let bad = Figure {
            x_range: Some((0.0, 1.0)),
            ..f.clone()
        };
        assert!(matches!(
            prepare(path, None, &bad, &s, f.size, 1.0),
            Err(PlotError::InvalidRange { axis: 'x', .. })
        ));
    }

    #[test]
    fn wrapped_lines_are_balanced_and_break_after_punctuation() {
        let width = |l: &str| l.chars().count() as f64;
        // Greedy would leave "0.5" alone on the second line.
        assert_eq!(
            wrap_lines("Fig 6(b): gamma 0.05, alpha2 0.5, F 0.5", 2, 36.0, width),
            vec!["Fig 6(b): gamma 0.05,", "alpha2 0.5, F 0.5"]
        );
        assert_eq!(
            wrap_lines("aaaaa bbbbb ccccc d", 2, 17.0, width),
            vec!["aaaaa bbbbb", "ccccc d"]
        );
    }

    /// Issue 14 (reviewer): "JONSWAP rough sea / — Container ship…" started a line with the
    /// dash. A lone dash stays with the word before it, and a break after it is preferred.
    #[test]
    fn no_wrapped_line_starts_with_a_dash() {
        let width = |l: &str| l.chars().count() as f64;
        let title = "JONSWAP rough sea — Container ship, Hs 4 m, Tp 9 s, U 7.7 m/s";
        for room in [20.0, 25.0, 30.0, 36.0, 45.0, 55.0] {
            for max_lines in [2, 3] {
                let lines = wrap_lines(title, max_lines, room, width);
                assert_eq!(lines.join(" "), title);
                assert!(
                    lines.iter().all(|l| !l.starts_with(['—', '–', '-'])),
                    "{room}: {lines:?}"
                );
            }
        }
        assert_eq!(
            wrap_lines(
                "Fig 3: container ship seas — one-harmonic balance",
                2,
                30.0,
                width
            ),
            vec!["Fig 3: container ship seas —", "one-harmonic balance"]
        );
        // "alpha2 = 0.5" is not broken at its "=".
        let lines = wrap_lines("Fig 4(a): gamma = 0.05, alpha2 = 0.5 — HBM", 3, 16.0, width);
        assert!(lines.iter().all(|l| !l.ends_with('=')), "{lines:?}");
        assert!(
            lines.iter().all(|l| !l.starts_with(['=', '—'])),
            "{lines:?}"
        );
        // Greedy filling (more lines than the balancing handles) keeps the dash too.
        let lines = wrap_lines("aaaa — bbbb — cccc — dddd — eeee", 5, 6.0, width);
        assert!(lines.iter().all(|l| !l.starts_with('—')), "{lines:?}");
    }

    #[test]
    fn text_sizes_follow_the_print_width() {
        // One panel: 8 pt at 3.5 in; panels side by side: 8 pt at 7 in.
        for (size, image_w, cols) in [
            ((1200, 800), 1200, 1),
            ((600, 400), 600, 1),
            ((1200, 460), 1200, 1),
            ((1200, 800), 3600, 3),
            ((1000, 760), 2000, 2),
            ((2400, 1600), 2400, 1),
        ] {
            let px = text_px(size, image_w, cols);
            let printed = if cols > 1 { 504.0 } else { 252.0 };
            let pt = px * printed / f64::from(image_w);
            assert!(pt >= MIN_TEXT_PT - 1e-9, "{size:?} in {image_w}: {pt} pt");
            assert!(pt < MIN_TEXT_PT + 1.0, "{size:?} in {image_w}: {pt} pt");
            let m = Metrics::new(text_scale(size, image_w, cols));
            assert!(m.legend >= m.tick && m.desc > m.tick && m.title > m.tick);
        }
        // Twice as wide, twice the pixels.
        let (a, b) = (
            text_px((1200, 800), 1200, 1),
            text_px((2400, 1600), 2400, 1),
        );
        assert!((b / a - 2.0).abs() < 0.05, "{a} {b}");
    }

    #[test]
    fn dashes_alternate_with_the_given_lengths() {
        let line = [(0, 0), (100, 0)];
        let d = dashes(&line, 10.0, 5.0);
        // 0-10, 15-25, ..., 90-100: 7 dashes.
        assert_eq!(d.len(), 7);
        assert_eq!(d[0], vec![(0, 0), (10, 0)]);
        assert_eq!(d[1], vec![(15, 0), (25, 0)]);
        assert_eq!(d[6], vec![(90, 0), (100, 0)]);
        // The pattern runs on across vertices.
        let bent = [(0, 0), (6, 0), (6, 20)];
        let d = dashes(&bent, 10.0, 5.0);
        assert_eq!(d[0], vec![(0, 0), (6, 0), (6, 4)]);
        assert_eq!(d[1][0], (6, 9));
        assert_eq!(
            rightward_runs(&[(0, 0), (5, 0), (2, 0), (2, 4), (3, 5)]),
            vec![
                vec![(0, 0), (5, 0)],
                vec![(2, 0), (5, 0)],
                vec![(2, 0), (2, 4), (3, 5)]
            ]
        );
        assert_eq!(brush(1), vec![(0, 0)]);
        assert_eq!(brush(2).len(), 4);
        assert_eq!(brush(3).len(), 9);
    }

    #[test]
    fn poincare_dots_are_big_for_periodic_and_small_for_clouds() {
        let y: Vec<f64> = (0..200).map(|i| (i as f64 * 0.1).cos()).collect();
        let v: Vec<f64> = (0..200).map(|i| (i as f64 * 0.1).sin()).collect();
        let p3y: Vec<f64> = (0..300)
            .map(|i| [0.1, 0.5, -0.7][i % 3] + 1e-9 * i as f64)
            .collect();
        let p3v: Vec<f64> = (0..300).map(|i| [0.2, -0.4, 0.6][i % 3]).collect();
        let radius = |s: &[Series<'_>]| match s[1].style {
            Style::Points { radius, .. } => radius,
            _ => panic!(),
        };
        assert_eq!(radius(&phase_plane_figure(&y, &v, &p3y, &p3v, "").1), 6);
        assert_eq!(radius(&phase_plane_figure(&y, &v, &y, &v, "").1), 3);
        // No Poincaré points: no second series.
        assert_eq!(phase_plane_figure(&y, &v, &[], &[], "").1.len(), 1);
    }
}
