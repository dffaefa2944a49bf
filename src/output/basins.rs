//! The tables of `yawdyn basins` (`basins.csv`, `attractors.csv`), the attractor columns that
//! `yawdyn map`'s `attractors.csv` shares, and the reduction of one initial state's result to
//! the [`Outcome`] the attractor clustering reads.
//!
//! Columns (see docs/outputs.md):
//! - `basins.csv`: `y0,ydot0,label,period,regime,lambda1`, one row per initial state in state
//!   order (`i = iv · ny + iy`: all `y0` values at the first `ydot0`, then the next ...);
//! - `attractors.csv`: `label,period,regime,poincare_y,poincare_ydot,fraction,fraction_stderr,
//!   lambda1,amplitude,count`, one row per distinct attractor in label order.
//!
//! `period` is the detected period in forcing periods (0: none up to p_max; empty for the
//! diverged and failed labels); `lambda1` per unit of Eq 17's time (NaN when not computed);
//! `poincare_y`, `poincare_ydot` the attractor's representative Poincaré point
//! ([`Attractor::representative`]); `fraction` the share of the initial states that reach it
//! and `fraction_stderr` its binomial sampling error; `count` the number of those states.

use super::journal::{Entry, Line, Tokens};
use super::push_num;
use crate::analysis::attractors::{Attractor, Outcome};
use crate::integrate::Stats;
use crate::lyapunov::Regime;
use crate::sweep::PointResult;
use serde::Serialize;

/// Header of `basins.csv`.
pub const BASINS_HEADER: &str = "y0,ydot0,label,period,regime,lambda1";
/// File name of the per-state table.
pub const BASINS_FILE: &str = "basins.csv";
/// File name of the attractor table (of `basins` and of `map`).
pub const ATTRACTORS_FILE: &str = "attractors.csv";
/// The attractor columns (the whole header of `basins`' `attractors.csv`; `map`'s adds the
/// cell in front).
pub const ATTRACTOR_COLUMNS: &str = "label,period,regime,poincare_y,poincare_ydot,fraction,\
                                     fraction_stderr,lambda1,amplitude,count";

/// One initial state's result reduced to its [`Outcome`] (the last `p` Poincaré points of a
/// periodic state, the bounding box of the others').
pub fn outcome_of(r: &PointResult) -> Outcome {
    match &r.outcome {
        Ok(resp) => Outcome::of_response(
            resp.regime(),
            resp.periodicity.period(),
            &resp.poincare,
            resp.lyapunov.map_or(f64::NAN, |e| e.lambda[0]),
            resp.amplitude,
        ),
        Err(e) => Outcome::failed(if e.status() == "diverged" {
            Regime::Diverged
        } else {
            Regime::Failed
        }),
    }
}

/// Appends a `period` field: `p`, `0` for a response without a period, empty without one.
fn push_period(out: &mut String, regime: Regime, period: Option<usize>) {
    match (regime, period) {
        (Regime::Diverged | Regime::Failed, _) => {}
        (_, p) => out.push_str(&p.unwrap_or(0).to_string()),
    }
}

/// One distinct attractor as a table row: what `attractors.csv` shows of an [`Attractor`]
/// (kept per cell by `yawdyn map` instead of the attractor and its points).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttractorRow {
    /// Its label.
    pub label: usize,
    /// Its period (`None`: not periodic or no response).
    pub period: Option<usize>,
    /// Its regime.
    pub regime: Regime,
    /// The representative Poincaré point.
    pub point: [f64; 2],
    /// The basin fraction.
    pub fraction: f64,
    /// Its binomial sampling error.
    pub fraction_stderr: f64,
    /// The mean λ1 of its states.
    pub lambda1: f64,
    /// The amplitude of its first state.
    pub amplitude: f64,
    /// The number of states reaching it.
    pub count: usize,
}

impl AttractorRow {
    /// The row of `a` among `total` initial states.
    pub fn of(a: &Attractor, total: usize) -> Self {
        let (fraction, fraction_stderr) = a.fraction(total);
        Self {
            label: a.label,
            period: a.period,
            regime: a.regime,
            point: a.representative(),
            fraction,
            fraction_stderr,
            lambda1: a.lambda1,
            amplitude: a.amplitude,
            count: a.count,
        }
    }
}

impl AttractorRow {
    /// A one-line description (legends, the summary line): `A0: period 3, 12.3 ± 0.3 %`.
    pub fn describe(&self) -> String {
        let what = match (self.regime, self.period) {
            (Regime::Diverged | Regime::Failed, _) => self.regime.name().to_string(),
            (_, Some(p)) if p >= 1 => format!("period {p}"),
            (r, _) => r.name().to_string(),
        };
        format!(
            "A{}: {what}, {:.1} ± {:.1} %",
            self.label,
            100.0 * self.fraction,
            100.0 * self.fraction_stderr
        )
    }
}

/// Appends the attractor columns of `a` ([`ATTRACTOR_COLUMNS`], no line break).
pub fn push_attractor(out: &mut String, a: &AttractorRow) {
    out.push_str(&a.label.to_string());
    out.push(',');
    push_period(out, a.regime, a.period);
    out.push(',');
    out.push_str(a.regime.name());
    for v in [
        a.point[0],
        a.point[1],
        a.fraction,
        a.fraction_stderr,
        a.lambda1,
        a.amplitude,
    ] {
        out.push(',');
        push_num(out, v);
    }
    out.push(',');
    out.push_str(&a.count.to_string());
}

/// One initial state of a basins run.
#[derive(Debug, Clone, PartialEq)]
pub struct BasinCell {
    /// `y(0)`.
    pub y0: f64,
    /// `y'(0)`.
    pub ydot0: f64,
    /// The label of the attractor it reaches.
    pub label: usize,
    /// Its outcome's period (`None`: none or no response).
    pub period: Option<usize>,
    /// Its regime.
    pub regime: Regime,
    /// Its λ1 (NaN when not computed).
    pub lambda1: f64,
}

/// The whole `basins.csv` of `cells` (in state order).
pub fn basins_csv(cells: &[BasinCell]) -> String {
    let mut s = String::with_capacity(64 * (cells.len() + 1));
    s.push_str(BASINS_HEADER);
    s.push('\n');
    for c in cells {
        push_num(&mut s, c.y0);
        s.push(',');
        push_num(&mut s, c.ydot0);
        s.push(',');
        s.push_str(&c.label.to_string());
        s.push(',');
        push_period(&mut s, c.regime, c.period);
        s.push(',');
        s.push_str(c.regime.name());
        s.push(',');
        push_num(&mut s, c.lambda1);
        s.push('\n');
    }
    s
}

/// The `attractors.csv` of a basins run.
pub fn attractors_csv(attractors: &[AttractorRow]) -> String {
    let mut s = String::with_capacity(128 * (attractors.len() + 1));
    s.push_str(ATTRACTOR_COLUMNS);
    s.push('\n');
    for a in attractors {
        push_attractor(&mut s, a);
        s.push('\n');
    }
    s
}

/// The regime of a table name ([`Regime::name`]).
pub fn regime_named(name: &str) -> Option<Regime> {
    [
        Regime::Periodic,
        Regime::QuasiPeriodic,
        Regime::Chaotic,
        Regime::Diverged,
        Regime::Failed,
        Regime::Undecided,
    ]
    .into_iter()
    .find(|r| r.name() == name)
}

/// Appends the fields of `a` to a journal line.
pub fn push_attractor_fields(l: &mut Line, a: &AttractorRow) {
    l.u(a.label as u64).opt(a.period).word(a.regime.name());
    for v in [
        a.point[0],
        a.point[1],
        a.fraction,
        a.fraction_stderr,
        a.lambda1,
        a.amplitude,
    ] {
        l.f(v);
    }
    l.u(a.count as u64);
}

/// The attractor row [`push_attractor_fields`] wrote.
pub fn read_attractor_fields(t: &mut Tokens<'_>) -> Option<AttractorRow> {
    Some(AttractorRow {
        label: t.n()?,
        period: t.opt()?,
        regime: regime_named(t.word()?)?,
        point: [t.f()?, t.f()?],
        fraction: t.f()?,
        fraction_stderr: t.f()?,
        lambda1: t.f()?,
        amplitude: t.f()?,
        count: t.n()?,
    })
}

/// A journal record of `yawdyn basins`: one initial state, reduced to its outcome, with its
/// work.
#[derive(Debug, Clone, PartialEq)]
pub struct BasinEntry {
    /// The state's index.
    pub index: usize,
    /// Its outcome.
    pub outcome: Outcome,
    /// Its work.
    pub stats: Stats,
}

impl Entry for BasinEntry {
    const UNIT: &'static str = "initial states";
    fn index(&self) -> usize {
        self.index
    }
    fn encode(&self) -> String {
        let o = &self.outcome;
        let mut l = Line::new("B");
        l.u(self.index as u64).stats(&self.stats);
        l.word(o.regime.name()).opt(o.period);
        for v in o.bbox.into_iter().chain([o.lambda1, o.amplitude]) {
            l.f(v);
        }
        l.u(o.points.len() as u64);
        for q in &o.points {
            l.f(q[0]).f(q[1]);
        }
        l.seal()
    }
    fn decode(line: &str) -> Option<Self> {
        let mut t = Tokens::open(line, "B")?;
        let index = t.n()?;
        let stats = t.stats()?;
        let regime = regime_named(t.word()?)?;
        let period = t.opt()?;
        let bbox = [t.f()?, t.f()?, t.f()?, t.f()?];
        let (lambda1, amplitude) = (t.f()?, t.f()?);
        let n = t.n()?;
        let mut points = Vec::with_capacity(n.min(1 << 16));
        for _ in 0..n {
            points.push([t.f()?, t.f()?]);
        }
        t.end()?;
        Some(BasinEntry {
            index,
            outcome: Outcome {
                regime,
                period,
                points,
                bbox,
                lambda1,
                amplitude,
            },
            stats,
        })
    }
}

/// One attractor in `[[attractors]]` of a basins run's `run.toml`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AttractorRecord {
    /// Its label.
    pub label: usize,
    /// Its regime's name.
    pub regime: &'static str,
    /// Its period (0: none).
    pub period: usize,
    /// The basin fraction.
    pub fraction: f64,
    /// Its sampling error.
    pub fraction_stderr: f64,
    /// The number of states.
    pub count: usize,
}

impl AttractorRecord {
    /// The record of `a`.
    pub fn of(a: &AttractorRow) -> Self {
        Self {
            label: a.label,
            regime: a.regime.name(),
            period: a.period.unwrap_or(0),
            fraction: a.fraction,
            fraction_stderr: a.fraction_stderr,
            count: a.count,
        }
    }
}

/// `[totals]` of a basins run's `run.toml`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct BasinsTotals {
    /// Initial states (rows of `basins.csv`).
    pub states: usize,
    /// Distinct attractors (rows of `attractors.csv`, the diverged and failed labels
    /// included).
    pub attractors: usize,
    /// States that diverged.
    pub diverged: usize,
    /// States that failed otherwise.
    pub failed: usize,
    /// Work of all states.
    #[serde(flatten)]
    pub work: crate::integrate::Stats,
}

/// `[resolved]` of a basins run's `run.toml`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BasinsResolved {
    /// Figure title.
    pub title: String,
    /// `duffing` or `ship`.
    pub model: &'static str,
    /// Eq 17's coefficients.
    pub gamma: f64,
    /// α1.
    pub alpha1: f64,
    /// α2.
    pub alpha2: f64,
    /// Δ.
    pub delta: f64,
    /// F.
    pub forcing: f64,
    /// Ω.
    pub omega: f64,
    /// The integration method.
    pub method: &'static str,
    /// The kernel that ran.
    pub kernel: &'static str,
    /// RK4 steps per forcing period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps_per_period: Option<u64>,
    /// `[min, max]` of y(0) and its points.
    pub y0: [f64; 2],
    /// Points on y(0).
    pub y0_points: usize,
    /// `[min, max]` of y'(0).
    pub ydot0: [f64; 2],
    /// Points on y'(0).
    pub ydot0_points: usize,
    /// Transient forcing periods.
    pub transient_periods: u32,
    /// Recorded forcing periods.
    pub record_periods: u32,
    /// Largest period detected.
    pub p_max: usize,
    /// Period detection tolerance.
    pub tolerance: f64,
    /// The attractor-matching factor ([`crate::analysis::attractors::MATCH_FACTOR`]).
    pub match_factor: f64,
    /// Whether λ1 was computed.
    pub lyapunov: bool,
}

/// The result tables of a basins run's `run.toml`.
#[derive(Debug, Clone, Serialize)]
pub struct BasinsResults {
    /// `[totals]`.
    pub totals: BasinsTotals,
    /// `[[attractors]]`.
    pub attractors: Vec<AttractorRecord>,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::attractors::cluster;
    use crate::sweep::ModelError;

    #[test]
    fn rows_of_a_periodic_and_a_failed_state() {
        let p = Outcome::of_response(Regime::Periodic, Some(1), &[[0.5, -0.25]; 4], -0.1, 0.5);
        let f = outcome_of(&PointResult::failed(
            ModelError::Message("no".into()).into(),
        ));
        assert_eq!(f.regime, Regime::Failed);
        let (att, labels) = cluster(&[p.clone(), f, p], 1e-6);
        assert_eq!(labels, vec![0, 1, 0]);
        let rows: Vec<AttractorRow> = att.iter().map(|a| AttractorRow::of(a, 3)).collect();
        let csv = attractors_csv(&rows);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines[0], ATTRACTOR_COLUMNS);
        let se = (2.0f64 / 3.0 * (1.0 / 3.0) / 3.0).sqrt();
        assert_eq!(
            lines[1],
            format!(
                "0,1,periodic,0.5,-0.25,{},{},-0.1,0.5,2",
                super::super::num(2.0 / 3.0),
                super::super::num(se)
            )
        );
        assert!(lines[2].starts_with("1,,failed,NaN,NaN,"), "{}", lines[2]);
        let cells = [BasinCell {
            y0: 1.0,
            ydot0: -2.0,
            label: 0,
            period: None,
            regime: Regime::Chaotic,
            lambda1: 0.05,
        }];
        assert_eq!(
            basins_csv(&cells),
            format!("{BASINS_HEADER}\n1.0,-2.0,0,0,chaotic,0.05\n")
        );
    }
}
