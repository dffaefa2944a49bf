//! `map.csv` of `yawdyn map`: one row per cell of a two-parameter map, in cell order (row by
//! row: all x values at the first y, then the next y, ...), and the plain cell values the
//! figures read. While the map runs, [`MapSink`] appends each finished block of cells, in cell
//! order, to `map.csv.partial` and `attractors.csv.partial` ([`RowSink`]) and renames them
//! into place at the end.
//!
//! Columns (see docs/outputs.md): `x,y,regime,period,lambda1,lambda1_stderr,amplitude,mean,
//! max_abs_ydot,attractors,status,reason,sea_state`, all but `attractors` of the cell's first initial
//! state; `attractors` is the number of distinct attractors its initial states reach
//! ([`crate::analysis::attractors`]). `attractors.csv` ([`map_attractors_csv`]) has one row
//! per cell and distinct attractor: `cell,x,y` and the columns of
//! [`super::basins::ATTRACTOR_COLUMNS`]. `period` is the detected period in forcing periods (0: none up
//! to p_max; empty for a failed cell); `lambda1` and its standard error are per unit of Eq 17's
//! time (NaN when not computed or failed); amplitude, mean and max |y'| as in a sweep's
//! `summary.csv` (NaN for a failed cell).

use super::basins::{
    AttractorRow, push_attractor, push_attractor_fields, read_attractor_fields, regime_named,
};
use super::journal::{Entry, Line, Tokens};
use super::{OutputError, RowSink, csv_field, push_num};
use crate::integrate::Stats;
use crate::lyapunov::Regime;
use crate::sweep::PointResult;
use serde::Serialize;
use std::path::Path;

/// Header of `map.csv`.
pub const MAP_HEADER: &str = "x,y,regime,period,lambda1,lambda1_stderr,amplitude,mean,\
                              max_abs_ydot,attractors,status,reason,sea_state";
/// File name of the map table.
pub const MAP_FILE: &str = "map.csv";

/// One cell of a map, reduced to what `map.csv` and the figures need (the Poincaré points are
/// dropped, so a map's memory does not grow with the recorded periods).
#[derive(Debug, Clone, PartialEq)]
pub struct MapCell {
    /// The x value.
    pub x: f64,
    /// The y value.
    pub y: f64,
    /// The regime ([`Regime::Diverged`] / [`Regime::Failed`] for a failed cell).
    pub regime: Regime,
    /// The detected period (`Some(0)`: none up to p_max; `None`: the cell failed).
    pub period: Option<usize>,
    /// λ1 (NaN when not computed).
    pub lambda1: f64,
    /// Its standard error.
    pub lambda1_stderr: f64,
    /// `(max y − min y)/2` over the recorded window.
    pub amplitude: f64,
    /// Mean of y over the recorded window.
    pub mean: f64,
    /// max |y'| over the recorded window.
    pub max_abs_ydot: f64,
    /// The number of distinct attractors the cell's initial states reach (1 for one state).
    pub attractors: usize,
    /// `ok`, `diverged` or `failed`.
    pub status: &'static str,
    /// Why the cell failed (empty when it did not).
    pub reason: String,
    /// The cell's work.
    pub stats: Stats,
    /// Table 3's band of the cell on a sea-state axis (`None` without one).
    pub sea_state: Option<String>,
}

impl MapCell {
    /// The cell at `(x, y)` with the ensemble's result `r`.
    pub fn of(x: f64, y: f64, r: &PointResult) -> Self {
        let nan = f64::NAN;
        match &r.outcome {
            Ok(resp) => {
                let (l1, se) = resp
                    .lyapunov
                    .map_or((nan, nan), |e| (e.lambda[0], e.stderr[0]));
                Self {
                    x,
                    y,
                    regime: resp.regime(),
                    period: Some(resp.periodicity.period().unwrap_or(0)),
                    lambda1: l1,
                    lambda1_stderr: se,
                    amplitude: resp.amplitude,
                    mean: resp.mean,
                    max_abs_ydot: resp.max_abs_ydot,
                    attractors: 1,
                    status: r.status(),
                    reason: String::new(),
                    stats: r.stats,
                    sea_state: None,
                }
            }
            Err(e) => Self {
                x,
                y,
                regime: if e.status() == "diverged" {
                    Regime::Diverged
                } else {
                    Regime::Failed
                },
                period: None,
                lambda1: nan,
                lambda1_stderr: nan,
                amplitude: nan,
                mean: nan,
                max_abs_ydot: nan,
                attractors: 1,
                status: r.status(),
                reason: e.to_string(),
                stats: r.stats,
                sea_state: None,
            },
        }
    }
}

impl MapCell {
    /// The cell in Table 3's band `band` (a sea-state axis; `None`: no such axis).
    pub fn in_band(self, band: Option<&str>) -> Self {
        Self {
            sea_state: band.map(str::to_string),
            ..self
        }
    }
}

/// Appends the `map.csv` row of `c` (with its line break).
pub fn map_row(out: &mut String, c: &MapCell) {
    push_num(out, c.x);
    out.push(',');
    push_num(out, c.y);
    out.push(',');
    out.push_str(c.regime.name());
    out.push(',');
    if let Some(p) = c.period {
        out.push_str(&p.to_string());
    }
    for v in [
        c.lambda1,
        c.lambda1_stderr,
        c.amplitude,
        c.mean,
        c.max_abs_ydot,
    ] {
        out.push(',');
        push_num(out, v);
    }
    out.push(',');
    out.push_str(&c.attractors.to_string());
    out.push(',');
    out.push_str(c.status);
    out.push(',');
    out.push_str(&csv_field(&c.reason));
    out.push(',');
    out.push_str(c.sea_state.as_deref().unwrap_or(""));
    out.push('\n');
}

/// The whole `map.csv` of `cells` (in cell order).
pub fn map_csv(cells: &[MapCell]) -> String {
    let mut s = String::with_capacity(160 * (cells.len() + 1));
    s.push_str(MAP_HEADER);
    s.push('\n');
    for c in cells {
        map_row(&mut s, c);
    }
    s
}

/// A journal record of `yawdyn map`: a cell with all its initial states (its `map.csv` row and
/// its distinct attractors).
#[derive(Debug, Clone, PartialEq)]
pub struct MapEntry {
    /// The cell index.
    pub index: usize,
    /// The cell.
    pub cell: MapCell,
    /// Its distinct attractors, in label order.
    pub attractors: Vec<AttractorRow>,
}

impl MapEntry {
    /// The rows of `attractors.csv` of this cell.
    pub fn rows(&self) -> impl Iterator<Item = CellAttractor> + '_ {
        self.attractors.iter().map(|a| CellAttractor {
            cell: self.index,
            x: self.cell.x,
            y: self.cell.y,
            attractor: *a,
        })
    }
}

impl Entry for MapEntry {
    const UNIT: &'static str = "cells";
    fn index(&self) -> usize {
        self.index
    }
    fn encode(&self) -> String {
        let c = &self.cell;
        let mut l = Line::new("M");
        l.u(self.index as u64).stats(&c.stats);
        l.f(c.x).f(c.y).word(c.regime.name()).opt(c.period);
        for v in [
            c.lambda1,
            c.lambda1_stderr,
            c.amplitude,
            c.mean,
            c.max_abs_ydot,
        ] {
            l.f(v);
        }
        l.u(c.attractors as u64).word(c.status).s(&c.reason);
        l.s(c.sea_state.as_deref().unwrap_or(""));
        l.u(self.attractors.len() as u64);
        for a in &self.attractors {
            push_attractor_fields(&mut l, a);
        }
        l.seal()
    }
    fn decode(line: &str) -> Option<Self> {
        let mut t = Tokens::open(line, "M")?;
        let index = t.n()?;
        let stats = t.stats()?;
        let (x, y) = (t.f()?, t.f()?);
        let regime = regime_named(t.word()?)?;
        let period = t.opt()?;
        let v = [t.f()?, t.f()?, t.f()?, t.f()?, t.f()?];
        let attractors = t.n()?;
        let w = t.word()?;
        let status = ["ok", "diverged", "failed"].into_iter().find(|s| *s == w)?;
        let reason = t.s()?;
        let band = t.s()?;
        let n = t.n()?;
        let mut rows = Vec::with_capacity(n.min(1 << 16));
        for _ in 0..n {
            rows.push(read_attractor_fields(&mut t)?);
        }
        t.end()?;
        Some(MapEntry {
            index,
            cell: MapCell {
                x,
                y,
                regime,
                period,
                lambda1: v[0],
                lambda1_stderr: v[1],
                amplitude: v[2],
                mean: v[3],
                max_abs_ydot: v[4],
                attractors,
                status,
                reason,
                stats,
                sea_state: (!band.is_empty()).then_some(band),
            },
            attractors: rows,
        })
    }
}

/// Header of a map's `attractors.csv`.
pub fn map_attractors_header() -> String {
    format!("cell,x,y,{}", super::basins::ATTRACTOR_COLUMNS)
}

/// One row of a map's `attractors.csv`: an attractor of cell `cell`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellAttractor {
    /// The cell index (the row of `map.csv`, from 0).
    pub cell: usize,
    /// The cell's x value.
    pub x: f64,
    /// The cell's y value.
    pub y: f64,
    /// The attractor.
    pub attractor: AttractorRow,
}

/// The whole `attractors.csv` of a map (rows in cell order, then label order).
pub fn map_attractors_csv(rows: &[CellAttractor]) -> String {
    let mut s = String::with_capacity(160 * (rows.len() + 1));
    s.push_str(&map_attractors_header());
    s.push('\n');
    for r in rows {
        push_attractor_row(&mut s, r);
    }
    s
}

/// Appends the `attractors.csv` line of `r` (with its line break).
fn push_attractor_row(s: &mut String, r: &CellAttractor) {
    s.push_str(&r.cell.to_string());
    s.push(',');
    push_num(s, r.x);
    s.push(',');
    push_num(s, r.y);
    s.push(',');
    push_attractor(s, &r.attractor);
    s.push('\n');
}

/// What a map's figures read of a cell: 40 bytes a cell, so that a map keeps no more of its
/// cells than its figures draw ([`MapSink`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MapPixel {
    /// The regime.
    pub regime: Regime,
    /// The detected period (as [`MapCell::period`]).
    pub period: Option<usize>,
    /// λ1 (NaN when not computed).
    pub lambda1: f64,
    /// The amplitude.
    pub amplitude: f64,
    /// The number of distinct attractors.
    pub attractors: usize,
}

impl MapPixel {
    /// The figures' values of `c`.
    pub fn of(c: &MapCell) -> Self {
        Self {
            regime: c.regime,
            period: c.period,
            lambda1: c.lambda1,
            amplitude: c.amplitude,
            attractors: c.attractors,
        }
    }
}

/// A map's `map.csv` and `attractors.csv`, written in cell order while it runs: each block of
/// finished cells (in cell order) is appended to `NAME.partial` ([`RowSink`]) together with
/// the cells of an interrupted run that come before it (`done`, from the journal), and
/// [`MapSink::finish`] renames the partial files into place. Only each cell's [`MapPixel`] and
/// the totals stay in memory, so a map's memory does not grow with its rows.
pub struct MapSink {
    map: RowSink,
    attractors: RowSink,
    done: std::iter::Peekable<std::vec::IntoIter<MapEntry>>,
    pixels: Vec<MapPixel>,
    totals: MapTotals,
    rows: String,
    attractor_rows: String,
}

impl MapSink {
    /// Creates (truncates) `dir/map.csv.partial` and `dir/attractors.csv.partial`; `done` are
    /// the cells already computed (any order), merged into the blocks by index.
    pub fn create(dir: &Path, mut done: Vec<MapEntry>) -> Result<Self, OutputError> {
        done.sort_by_key(|e| e.index);
        Ok(Self {
            map: RowSink::create(&dir.join(MAP_FILE), MAP_HEADER)?,
            attractors: RowSink::create(
                &dir.join(super::basins::ATTRACTORS_FILE),
                &map_attractors_header(),
            )?,
            done: done.into_iter().peekable(),
            pixels: Vec::new(),
            totals: MapTotals::default(),
            rows: String::new(),
            attractor_rows: String::new(),
        })
    }

    /// Appends `block` (cells in increasing index order, none of them in `done`), preceded by
    /// the cells of `done` with smaller indices.
    pub fn push(&mut self, block: &[MapEntry]) {
        for e in block {
            while let Some(d) = self.done.next_if(|d| d.index < e.index) {
                self.add(&d);
            }
            self.add(e);
        }
        self.flush();
    }

    fn add(&mut self, e: &MapEntry) {
        map_row(&mut self.rows, &e.cell);
        for r in e.rows() {
            push_attractor_row(&mut self.attractor_rows, &r);
        }
        self.pixels.push(MapPixel::of(&e.cell));
        self.totals.add(&e.cell);
    }

    fn flush(&mut self) {
        self.map.append(&self.rows);
        self.attractors.append(&self.attractor_rows);
        self.rows.clear();
        self.attractor_rows.clear();
    }

    /// Appends the remaining cells of `done`, makes both files final (synced and renamed) and
    /// returns every cell's figure values (in cell order) and the totals.
    pub fn finish(mut self) -> Result<(Vec<MapPixel>, MapTotals), OutputError> {
        while let Some(d) = self.done.next() {
            self.add(&d);
        }
        self.flush();
        self.map.finish_in_place()?;
        self.attractors.finish_in_place()?;
        Ok((self.pixels, self.totals))
    }
}

/// `[totals]` of a map's `run.toml`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct MapTotals {
    /// Cells (rows of `map.csv`).
    pub cells: usize,
    /// Cells by regime.
    pub periodic: usize,
    /// Quasi-periodic cells.
    pub quasi_periodic: usize,
    /// Chaotic cells.
    pub chaotic: usize,
    /// Undecided cells.
    pub undecided: usize,
    /// Cells whose trajectory diverged.
    pub diverged: usize,
    /// Cells that failed otherwise.
    pub failed: usize,
    /// Initial states per cell.
    pub initial_states: usize,
    /// Cells whose initial states reach more than one attractor.
    pub multistable: usize,
    /// The most attractors of any cell.
    pub max_attractors: usize,
    /// Work of all cells.
    #[serde(flatten)]
    pub work: Stats,
}

impl MapTotals {
    /// The totals of `cells`.
    pub fn of(cells: &[MapCell]) -> Self {
        let mut t = Self::default();
        for c in cells {
            t.add(c);
        }
        t
    }

    /// Counts one more cell.
    pub fn add(&mut self, c: &MapCell) {
        self.cells += 1;
        self.work.add(&c.stats);
        self.multistable += usize::from(c.attractors > 1);
        self.max_attractors = self.max_attractors.max(c.attractors);
        match c.regime {
            Regime::Periodic => self.periodic += 1,
            Regime::QuasiPeriodic => self.quasi_periodic += 1,
            Regime::Chaotic => self.chaotic += 1,
            Regime::Undecided => self.undecided += 1,
            Regime::Diverged => self.diverged += 1,
            Regime::Failed => self.failed += 1,
        }
    }

    /// Whether every cell failed (or diverged).
    pub fn all_failed(&self) -> bool {
        self.cells > 0 && self.diverged + self.failed == self.cells
    }
}

/// One axis in `[resolved]` of a map's `run.toml`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisRecord {
    /// The parameter's name.
    pub parameter: &'static str,
    /// `linear` or `log`.
    pub spacing: &'static str,
    /// The number of values.
    pub points: usize,
    /// The smallest value.
    pub min: f64,
    /// The largest value.
    pub max: f64,
}

/// `[resolved]` of a map's `run.toml`: the inputs after validation and defaults.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapResolved {
    /// Figure title.
    pub title: String,
    /// `duffing` or `ship`.
    pub model: &'static str,
    /// Eq 17's coefficients at the base values (the axes replace two of them).
    pub gamma: f64,
    /// α1.
    pub alpha1: f64,
    /// α2.
    pub alpha2: f64,
    /// Δ.
    pub delta: f64,
    /// F.
    pub forcing: f64,
    /// The fixed Ω when neither axis is Ω.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// The integration method.
    pub method: &'static str,
    /// The kernel that ran.
    pub kernel: &'static str,
    /// RK4 steps per forcing period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps_per_period: Option<u64>,
    /// Adaptive rtol.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// Adaptive atol.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// The first initial state of every cell (the one `map.csv` shows).
    pub initial: [f64; 2],
    /// `single`, `list`, `grid` or `random`.
    pub initial_states: &'static str,
    /// Initial states per cell.
    pub states_per_cell: usize,
    /// Transient forcing periods.
    pub transient_periods: u32,
    /// Recorded forcing periods.
    pub record_periods: u32,
    /// Largest period detected.
    pub p_max: usize,
    /// Period detection tolerance.
    pub tolerance: f64,
    /// Whether λ1 was computed.
    pub lyapunov: bool,
    /// The horizontal axis.
    pub x: AxisRecord,
    /// The vertical axis.
    pub y: AxisRecord,
}

/// The result tables of a map's `run.toml`.
#[derive(Debug, Clone, Serialize)]
pub struct MapResults {
    /// `[totals]`.
    pub totals: MapTotals,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::ModelError;

    #[test]
    fn failed_cells_are_rows_with_their_reason() {
        let r = PointResult::failed(ModelError::Message("chain, fails".into()).into());
        let c = MapCell::of(0.5, 1.0, &r);
        assert_eq!(
            (c.regime, c.period, c.status),
            (Regime::Failed, None, "failed")
        );
        let s = map_csv(&[c.clone(), c]);
        let lines: Vec<&str> = s.lines().collect();
        assert_eq!(lines[0], MAP_HEADER);
        assert_eq!(
            lines[1],
            "0.5,1.0,failed,,NaN,NaN,NaN,NaN,NaN,1,failed,\"invalid model at this point: chain, fails\","
        );
        assert_eq!(lines.len(), 3);
        let t = MapTotals::of(&[MapCell::of(0.5, 1.0, &r)]);
        assert!(t.all_failed());
        assert_eq!(t.failed, 1);
    }
}
