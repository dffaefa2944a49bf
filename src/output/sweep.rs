//! The sweep's tables: `summary.csv` (one row per point) and `poincare.csv` (one row per
//! Poincaré point); and the reader of a `summary.csv` (the `hbm` overlay).
//!
//! The CSV files are a contract (every column is documented in `docs/outputs.md`):
//! - `summary.csv`: `param,direction,period,regime,amplitude,mean,max_abs_ydot,lambda1,lambda2,
//!   lambda1_stderr,lambda2_stderr,lambda_sum_plus_gamma,rhs_evals,status,reason`;
//! - `poincare.csv`: `param,direction,n,t,y,ydot` — the schema `simulate` writes too (there
//!   `param` is Ω and `direction` is `single`); with `[output] poincare = "distinct"`
//!   ([`PoincareRows::Distinct`]) one row per distinct point of each periodic point and a
//!   `multiplicity` column.
//!
//! `param` is the swept parameter's value (its name and unit are in `run.toml`; Eq 17's
//! parameters and `y`, `ẏ` are nondimensional); `direction` is `independent`, `forward` or
//! `backward`; `n` numbers the forcing period of the Poincaré point (`t_n = 2πn/Ω`), counted
//! from the start of the recorded window; `period` is `p` for a period-`p` point, `0` for "not
//! periodic" and empty for a failed point; `amplitude` is `(max y − min y)/2` and `mean` the time
//! average of `y` over the recorded window, `max_abs_ydot` the largest `|ẏ|` there (`NaN` for a
//! failed point); `regime` is `periodic`, `quasi-periodic`, `chaotic`, `diverged`, `failed` or
//! `undecided` ([`crate::lyapunov::Regime::classify`]); `lambda1`, `lambda2` are the Lyapunov
//! exponents per unit of Eq 17's time with their standard errors and `λ1 + λ2 + γ` (NaN unless
//! `[lyapunov] enabled`); `rhs_evals` counts
//! right-hand-side evaluations; `status` is `ok`, `diverged` or `failed`, with the reason in
//! `reason` (empty when ok). Floats are written by [`crate::output::num`] (shortest round trip).
//!
//! While a sweep runs, [`PartialWriter`] appends every finished point to
//! `summary.csv.partial` and `poincare.csv.partial` ([`RowSink`]s), so an interrupted run
//! leaves every completed point on disk (in completion order). [`PartialWriter::finish`] then
//! writes the complete, ordered files atomically and removes the partial files.
//!
//! The final tables are formatted in parallel chunks of points ([`super::par_rows`]) and joined
//! in grid order, so they are the same bytes whatever the number of threads.

use super::{OutputError, RowSink, csv_field, push_num};
use crate::analysis::period::Periodicity;
use crate::integrate::Stats;
use crate::lyapunov::Regime;
use crate::sweep::Direction;
use crate::sweep::{SweepPoint, SweepResult};
use serde::Serialize;
use std::path::Path;
use std::sync::Mutex;

/// Header of `summary.csv`.
pub const SUMMARY_HEADER: &str = "param,direction,period,regime,amplitude,mean,max_abs_ydot,\
     lambda1,lambda2,lambda1_stderr,lambda2_stderr,lambda_sum_plus_gamma,rhs_evals,status,reason";
/// Header of `poincare.csv` (of a sweep, and the first columns of `simulate`'s).
pub const POINCARE_HEADER: &str = "param,direction,n,t,y,ydot";
/// File name of the summary table.
pub const SUMMARY_FILE: &str = "summary.csv";
/// Header of `poincare.csv` with `[output] poincare = "distinct"`.
pub const POINCARE_DISTINCT_HEADER: &str = "param,direction,n,t,y,ydot,multiplicity";
/// File name of the Poincaré table.
pub const POINCARE_FILE: &str = "poincare.csv";

/// `[output] poincare`: which Poincaré points a sweep's `poincare.csv` holds.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PoincareRows {
    /// Every recorded point, `param,direction,n,t,y,ydot` ([`POINCARE_HEADER`]). The default.
    #[default]
    All,
    /// The distinct points only, with a `multiplicity` column ([`POINCARE_DISTINCT_HEADER`]):
    /// a period-`p` point has `p` rows, the last `p` recorded points (its last cycle), each
    /// with the number of recorded points in its class `n ≡ n_k (mod p)`; the multiplicities
    /// add up to the recorded periods. A point without a period keeps all its rows, each with
    /// multiplicity 1.
    Distinct,
}

impl PoincareRows {
    /// The `poincare.csv` header of this layout.
    pub fn header(self) -> &'static str {
        match self {
            PoincareRows::All => POINCARE_HEADER,
            PoincareRows::Distinct => POINCARE_DISTINCT_HEADER,
        }
    }

    /// The config spelling (`"all"`, `"distinct"`).
    pub fn name(self) -> &'static str {
        match self {
            PoincareRows::All => "all",
            PoincareRows::Distinct => "distinct",
        }
    }
}

/// The rows [`PoincareRows::Distinct`] keeps of `n` recorded points with period `period`: the
/// index range of the last cycle and, for index `k` in it, the number of indices `i < n` with
/// `i ≡ k (mod p)`. Without a period (or with one longer than the record) every point, each
/// once.
pub fn distinct_rows(
    n: usize,
    period: Option<usize>,
) -> impl ExactSizeIterator<Item = (usize, u64)> {
    let (first, p) = match period.filter(|p| (1..=n).contains(p)) {
        Some(p) => (n - p, p),
        None => (0, 0),
    };
    (first..n).map(move |k| {
        let m = if p == 0 { 1 } else { (n - k % p).div_ceil(p) };
        (k, m as u64)
    })
}

/// What the `n` and `t` columns of a sweep's `poincare.csv` need: the index of the first
/// recorded forcing period, and Ω when it is not the swept parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PoincareClock {
    /// `n` of the first recorded point: the transient periods (`N_tr`).
    pub first_period: u32,
    /// The fixed Ω of a sweep over another parameter; `None` when Ω is the swept parameter.
    pub omega: Option<f64>,
}

impl PoincareClock {
    /// Ω at point `p`.
    fn omega(&self, p: &SweepPoint) -> f64 {
        self.omega.unwrap_or(p.param)
    }
}

/// Appends the `summary.csv` row of `p` (with its line break).
pub fn summary_row(out: &mut String, p: &SweepPoint) {
    use std::fmt::Write as _;
    let r = &p.result;
    let nan = f64::NAN;
    let (period, regime, amp, mean, ydot, reason) = match &r.outcome {
        Ok(resp) => (
            resp.periodicity.period().unwrap_or(0).to_string(),
            resp.regime(),
            resp.amplitude,
            resp.mean,
            resp.max_abs_ydot,
            String::new(),
        ),
        Err(e) => {
            let regime = if e.status() == "diverged" {
                Regime::Diverged
            } else {
                Regime::Failed
            };
            (String::new(), regime, nan, nan, nan, e.to_string())
        }
    };
    let exps = r.outcome.as_ref().ok().and_then(|resp| resp.lyapunov);
    let lyap = exps.map_or([nan; 5], |e| {
        [
            e.lambda[0],
            e.lambda[1],
            e.stderr[0],
            e.stderr[1],
            e.sum_error,
        ]
    });
    push_num(out, p.param);
    out.push(',');
    out.push_str(p.direction.name());
    out.push(',');
    out.push_str(&period);
    out.push(',');
    out.push_str(regime.name());
    out.push(',');
    push_num(out, amp);
    out.push(',');
    push_num(out, mean);
    out.push(',');
    push_num(out, ydot);
    for v in lyap {
        out.push(',');
        push_num(out, v);
    }
    let _ = writeln!(
        out,
        ",{},{},{}",
        r.stats.rhs_evals,
        r.status(),
        csv_field(&reason)
    );
}

/// Appends one row of the shared `poincare.csv` schema: `param,direction,n,t,y,ydot` (without
/// a line break, so that callers can add columns).
pub fn poincare_row(out: &mut String, param: f64, direction: &str, n: u64, t: f64, x: [f64; 2]) {
    use std::fmt::Write as _;
    push_num(out, param);
    out.push(',');
    out.push_str(direction);
    let _ = write!(out, ",{n},");
    push_num(out, t);
    out.push(',');
    push_num(out, x[0]);
    out.push(',');
    push_num(out, x[1]);
}

/// Appends the `poincare.csv` rows of `p` (none for a failed point).
pub fn poincare_rows(out: &mut String, p: &SweepPoint, clock: &PoincareClock) {
    poincare_rows_of(out, p, clock, PoincareRows::All);
}

/// Appends the `poincare.csv` rows of `p` in the layout `rows` (none for a failed point).
pub fn poincare_rows_of(
    out: &mut String,
    p: &SweepPoint,
    clock: &PoincareClock,
    rows: PoincareRows,
) {
    use std::fmt::Write as _;
    let Ok(resp) = &p.result.outcome else {
        return;
    };
    let omega = clock.omega(p);
    let dir = p.direction.name();
    let row = |out: &mut String, k: usize| {
        let n = clock.first_period as u64 + k as u64;
        let t = std::f64::consts::TAU * n as f64 / omega;
        poincare_row(out, p.param, dir, n, t, resp.poincare[k]);
    };
    match rows {
        PoincareRows::All => {
            for k in 0..resp.poincare.len() {
                row(out, k);
                out.push('\n');
            }
        }
        PoincareRows::Distinct => {
            for (k, m) in distinct_rows(resp.poincare.len(), resp.periodicity.period()) {
                row(out, k);
                let _ = writeln!(out, ",{m}");
            }
        }
    }
}

/// The number of `poincare.csv` rows of `p` in the layout `rows`.
pub fn poincare_row_count(p: &SweepPoint, rows: PoincareRows) -> usize {
    p.result.outcome.as_ref().map_or(0, |r| match rows {
        PoincareRows::All => r.poincare.len(),
        PoincareRows::Distinct => distinct_rows(r.poincare.len(), r.periodicity.period()).len(),
    })
}

/// The whole `summary.csv` of a sweep.
pub fn summary_csv(result: &SweepResult) -> String {
    into_string(super::par_rows(
        SUMMARY_HEADER,
        &result.points,
        128,
        summary_row,
    ))
}

/// The whole `poincare.csv` of a sweep.
pub fn poincare_csv(result: &SweepResult, clock: &PoincareClock) -> String {
    into_string(poincare_table(result, clock, PoincareRows::All))
}

/// The whole `poincare.csv` of a sweep in the layout `rows`, formatted in parallel chunks and
/// joined in grid order.
pub fn poincare_table(result: &SweepResult, clock: &PoincareClock, rows: PoincareRows) -> Vec<u8> {
    let per_point = result
        .points
        .first()
        .map_or(1, |p| poincare_row_count(p, rows).max(1));
    super::par_rows(rows.header(), &result.points, 96 * per_point, |out, p| {
        poincare_rows_of(out, p, clock, rows)
    })
}

/// The bytes of [`super::par_rows`], which are UTF-8 (they were `String`s).
fn into_string(bytes: Vec<u8>) -> String {
    String::from_utf8(bytes).unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
}

struct PartialFiles {
    summary: RowSink,
    poincare: RowSink,
    /// The points recorded, in order (pass, grid index).
    order: Vec<(Direction, usize)>,
}

/// Appends finished points to the `.partial` files; see the module docs. Safe to call from
/// the sweep's worker threads.
pub struct PartialWriter {
    clock: PoincareClock,
    rows: PoincareRows,
    files: Mutex<PartialFiles>,
}

impl PartialWriter {
    /// Creates (truncates) `summary.csv.partial` and `poincare.csv.partial` in `dir` with their
    /// headers.
    pub fn create(dir: &Path, clock: PoincareClock) -> Result<Self, OutputError> {
        Self::create_with(dir, clock, PoincareRows::All)
    }

    /// [`PartialWriter::create`] with the `poincare.csv` layout `rows`.
    pub fn create_with(
        dir: &Path,
        clock: PoincareClock,
        rows: PoincareRows,
    ) -> Result<Self, OutputError> {
        Ok(Self {
            clock,
            rows,
            files: Mutex::new(PartialFiles {
                summary: RowSink::create(&dir.join(SUMMARY_FILE), SUMMARY_HEADER)?,
                poincare: RowSink::create(&dir.join(POINCARE_FILE), rows.header())?,
                order: Vec::new(),
            }),
        })
    }

    /// Appends the rows of `p` and flushes both files. The rows are formatted before the lock
    /// is taken. The first error is kept (and reported by [`PartialWriter::finish`]); later
    /// points are then not written.
    pub fn record(&self, p: &SweepPoint) {
        let mut poincare = String::with_capacity(96 * poincare_row_count(p, self.rows));
        poincare_rows_of(&mut poincare, p, &self.clock, self.rows);
        let mut summary = String::with_capacity(160);
        summary_row(&mut summary, p);
        let mut guard = self.files.lock().unwrap_or_else(|e| e.into_inner());
        let f = &mut *guard;
        if f.poincare.failed() || f.summary.failed() {
            return;
        }
        f.poincare.append(&poincare);
        f.summary.append(&summary);
        f.order.push((p.direction, p.index));
    }

    /// Writes the final `summary.csv` and `poincare.csv` of `result` atomically and removes the
    /// partial files. Fails with the first error of [`PartialWriter::record`], if any.
    ///
    /// The sweep hands its points over in the final order (grid order within a pass), so the
    /// partial files usually hold the final tables already: when the points recorded are those
    /// of `result`, in its order, each partial file is synced and renamed into place (nothing
    /// is formatted or written again); otherwise (a resumed run whose journal had gaps) the
    /// tables are formatted from `result`.
    pub fn finish(self, result: &SweepResult) -> Result<(), OutputError> {
        let files = self.files.into_inner().unwrap_or_else(|e| e.into_inner());
        let in_order = files.order.len() == result.points.len()
            && files
                .order
                .iter()
                .zip(&result.points)
                .all(|(&(d, i), p)| d == p.direction && i == p.index);
        if in_order {
            let (a, b) = rayon::join(
                || files.poincare.finish_in_place(),
                || files.summary.finish_in_place(),
            );
            return a.and(b);
        }
        let (poincare, summary) = rayon::join(
            || poincare_table(result, &self.clock, self.rows),
            || summary_csv(result),
        );
        files.poincare.finish(&poincare)?;
        files.summary.finish(summary.as_bytes())
    }
}

/// Writes `summary.csv` and `poincare.csv` of `result` into `dir`, each atomically.
pub fn write_final(
    dir: &Path,
    result: &SweepResult,
    clock: &PoincareClock,
) -> Result<(), OutputError> {
    write_final_with(dir, result, clock, PoincareRows::All)
}

/// [`write_final`] with the `poincare.csv` layout `rows`.
pub fn write_final_with(
    dir: &Path,
    result: &SweepResult,
    clock: &PoincareClock,
    rows: PoincareRows,
) -> Result<(), OutputError> {
    let (poincare, summary) = rayon::join(
        || poincare_table(result, clock, rows),
        || summary_csv(result),
    );
    super::write_atomic(&dir.join(POINCARE_FILE), &poincare)?;
    super::write_atomic(&dir.join(SUMMARY_FILE), summary.as_bytes())
}

/// `[totals]` of a sweep's `run.toml`: counts over all points.
#[derive(Debug, Clone, Serialize)]
pub struct Totals {
    /// Points (rows of `summary.csv`).
    pub points: usize,
    /// Points with a detected period.
    pub periodic: usize,
    /// Points without one (`period = 0`).
    pub not_periodic: usize,
    /// Points whose trajectory diverged.
    pub diverged: usize,
    /// Points that failed otherwise.
    pub failed: usize,
    /// Poincaré points computed: the rows of `poincare.csv` with `[output] poincare = "all"`,
    /// the sum of its `multiplicity` column with `"distinct"`.
    pub poincare_points: usize,
    /// Points by `regime` (`periodic`, `quasi-periodic`, `chaotic`, `undecided`; the failed ones
    /// are counted above).
    pub regimes: Regimes,
    /// Work of all points.
    #[serde(flatten)]
    pub work: Stats,
}

impl Totals {
    /// The totals of `r`.
    pub fn of(r: &SweepResult) -> Self {
        let mut t = Totals {
            points: r.points.len(),
            periodic: 0,
            not_periodic: 0,
            diverged: 0,
            failed: 0,
            poincare_points: 0,
            regimes: Regimes::default(),
            work: r.totals(),
        };
        for p in &r.points {
            match &p.result.outcome {
                Ok(resp) => {
                    t.poincare_points += resp.poincare.len();
                    let g = &mut t.regimes;
                    match resp.regime() {
                        Regime::Periodic => g.periodic += 1,
                        Regime::QuasiPeriodic => g.quasi_periodic += 1,
                        Regime::Chaotic => g.chaotic += 1,
                        _ => g.undecided += 1,
                    }
                    match resp.periodicity {
                        Periodicity::Periodic(_) => t.periodic += 1,
                        Periodicity::NotPeriodic => t.not_periodic += 1,
                    }
                }
                Err(e) if e.status() == "diverged" => t.diverged += 1,
                Err(_) => t.failed += 1,
            }
        }
        t
    }

    /// Whether every point failed (the sweep then exits with code 1).
    pub fn all_failed(&self) -> bool {
        self.points > 0 && self.diverged + self.failed == self.points
    }
}

/// `[totals.regimes]`: the points that ran, by regime.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize)]
pub struct Regimes {
    /// `periodic`.
    pub periodic: usize,
    /// `quasi-periodic`.
    #[serde(rename = "quasi-periodic")]
    pub quasi_periodic: usize,
    /// `chaotic`.
    pub chaotic: usize,
    /// `undecided`.
    pub undecided: usize,
}

/// The results part of a sweep's `run.toml`: `[totals]`.
#[derive(Debug, Clone, Serialize)]
pub struct Results {
    /// Counts over all points.
    pub totals: Totals,
}

/// `[resolved]` of a sweep's `run.toml`.
#[derive(Debug, Clone, Serialize)]
pub struct Resolved {
    /// Config title.
    pub title: String,
    /// Always `eq17`.
    pub equation: &'static str,
    /// `duffing` or `ship`.
    pub model: &'static str,
    /// The swept parameter's name (the `param` column).
    pub parameter: &'static str,
    /// Its label with unit.
    pub parameter_label: &'static str,
    /// `independent`, `forward`, `backward` or `both`.
    pub mode: &'static str,
    /// Grid ends.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub range: Option<[f64; 2]>,
    /// Grid points.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub points: Option<usize>,
    /// Listed values.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<f64>>,
    /// γ.
    pub gamma: f64,
    /// α1.
    pub alpha1: f64,
    /// α2.
    pub alpha2: f64,
    /// Δ.
    pub delta: f64,
    /// F.
    #[serde(rename = "F")]
    pub forcing: f64,
    /// The fixed Ω of a sweep over another parameter.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// Integration method.
    pub method: &'static str,
    /// The kernel that ran: a SIMD kernel's name (e.g. "avx512x8") or "scalar".
    pub kernel: &'static str,
    /// RK4 steps per forcing period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps_per_period: Option<u64>,
    /// Relative tolerance of an adaptive method.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// Absolute tolerance of an adaptive method.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// `[y(0), y'(0)]`.
    pub initial: [f64; 2],
    /// Forcing periods discarded per point.
    pub transient_periods: u32,
    /// Forcing periods recorded per point.
    pub record_periods: u32,
    /// Largest period detected.
    pub p_max: usize,
    /// Relative clustering tolerance of the period detection.
    pub tolerance: f64,
    /// |x| bound beyond which a point has diverged.
    pub divergence_bound: f64,
    /// Step limit per point.
    pub max_steps: u64,
    /// `[lyapunov]` when the exponents were computed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov: Option<LyapunovRecord>,
}

/// `[resolved.lyapunov]`: how the exponents were computed.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct LyapunovRecord {
    /// Re-orthonormalisations per forcing period.
    pub qr_per_period: u32,
    /// Blocks of the recorded window for the standard errors.
    pub blocks: u32,
    /// Periods before the recorded window at which the tangent frame started (absent: at 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub align_periods: Option<u64>,
    /// Standard errors by which λ1 must exceed 0 for `chaotic` (and within which it is 0).
    pub zero_sigmas: f64,
    /// The absolute floor added to that threshold.
    pub lambda_floor: f64,
}

impl LyapunovRecord {
    /// The record of `opts` with the classification thresholds of [`Regime::classify`].
    pub fn of(opts: &crate::lyapunov::LyapunovOptions) -> Self {
        Self {
            qr_per_period: opts.qr_per_period,
            blocks: opts.blocks,
            align_periods: opts.align_periods,
            zero_sigmas: crate::lyapunov::ZERO_SIGMAS,
            lambda_floor: crate::lyapunov::LAMBDA_FLOOR,
        }
    }
}

/// One row of a sweep's `summary.csv`, as read back for an overlay.
#[derive(Debug, Clone, PartialEq)]
pub struct SummaryRow {
    /// The swept parameter (Ω for a frequency sweep).
    pub param: f64,
    /// `forward`, `backward`, `independent`, ...
    pub direction: String,
    /// The detected period (may be empty in the file: NaN).
    pub period: f64,
    /// `(max y − min y)/2`.
    pub amplitude: f64,
    /// Mean of y.
    pub mean: f64,
    /// `ok`, `diverged`, `failed`, ...
    pub status: String,
}

/// Reads a sweep `summary.csv` (columns `param, direction, period, amplitude, mean, status`, in
/// any order; other columns are ignored).
pub fn read_summary(path: &Path) -> Result<Vec<SummaryRow>, OutputError> {
    let fmt = |message: String| OutputError::Format {
        path: path.to_path_buf(),
        message,
    };
    let mut rd = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| match e.into_kind() {
            csv::ErrorKind::Io(source) => OutputError::io(path, source),
            other => fmt(format!("{other:?}")),
        })?;
    let headers = rd.headers().map_err(|e| fmt(e.to_string()))?.clone();
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| fmt(format!("missing column `{name}` (found: {headers:?})")))
    };
    let (ip, id, ipe, ia, im, is) = (
        col("param")?,
        col("direction")?,
        col("period")?,
        col("amplitude")?,
        col("mean")?,
        col("status")?,
    );
    let mut out = Vec::new();
    for (line, rec) in rd.records().enumerate() {
        let rec = rec.map_err(|e| fmt(e.to_string()))?;
        let f = |i: usize| -> Result<f64, OutputError> {
            let s = rec.get(i).unwrap_or("");
            if s.is_empty() || s.eq_ignore_ascii_case("nan") {
                return Ok(f64::NAN);
            }
            s.parse::<f64>()
                .map_err(|_| fmt(format!("row {}: `{s}` is not a number", line + 2)))
        };
        out.push(SummaryRow {
            param: f(ip)?,
            direction: rec.get(id).unwrap_or("").to_string(),
            period: f(ipe)?,
            amplitude: f(ia)?,
            mean: f(im)?,
            status: rec.get(is).unwrap_or("").to_string(),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::Direction;
    use crate::sweep::point::{PointResult, Response};

    fn point(param: f64, poincare: Vec<[f64; 2]>) -> SweepPoint {
        SweepPoint {
            index: 0,
            param,
            direction: Direction::Independent,
            x0: Default::default(),
            result: PointResult {
                outcome: Ok(Response {
                    poincare,
                    amplitude: 1.0,
                    mean: 0.0,
                    max_abs_ydot: 0.5,
                    periodicity: Periodicity::Periodic(1),
                    final_state: Default::default(),
                    lyapunov: None,
                }),
                stats: Stats::default(),
            },
        }
    }

    #[test]
    fn poincare_rows_carry_the_period_index_and_time() {
        let p = point(0.5, vec![[1.0, -0.25], [2.0, 0.5]]);
        let mut s = String::new();
        let clock = PoincareClock {
            first_period: 3,
            omega: None,
        };
        poincare_rows(&mut s, &p, &clock);
        let t3 = std::f64::consts::TAU * 3.0 / 0.5;
        let t4 = std::f64::consts::TAU * 4.0 / 0.5;
        assert_eq!(
            s,
            format!(
                "0.5,independent,3,{},1.0,-0.25\n0.5,independent,4,{},2.0,0.5\n",
                num(t3),
                num(t4)
            )
        );
        let mut s = String::new();
        summary_row(&mut s, &p);
        assert_eq!(
            s,
            "0.5,independent,1,periodic,1.0,0.0,0.5,NaN,NaN,NaN,NaN,NaN,0,ok,\n"
        );
    }

    #[test]
    fn distinct_rows_keep_the_last_cycle_and_count_each_class() {
        let rows: Vec<_> = distinct_rows(200, Some(3)).collect();
        assert_eq!(rows, vec![(197, 66), (198, 67), (199, 67)]);
        assert_eq!(
            distinct_rows(200, Some(1)).collect::<Vec<_>>(),
            [(199, 200)]
        );
        assert_eq!(
            distinct_rows(7, Some(2)).collect::<Vec<_>>(),
            [(5, 3), (6, 4)]
        );
        for (n, p) in [(200, 7), (200, 16), (33, 5), (4, 4)] {
            let sum: u64 = distinct_rows(n, Some(p)).map(|(_, m)| m).sum();
            assert_eq!(sum, n as u64, "n {n}, p {p}");
        }
        // Without a period (or with one the record cannot hold) every point, once.
        let all: Vec<_> = distinct_rows(5, None).collect();
        assert_eq!(all, [(0, 1), (1, 1), (2, 1), (3, 1), (4, 1)]);
        assert_eq!(distinct_rows(3, Some(4)).count(), 3);
        assert_eq!(distinct_rows(0, None).count(), 0);
    }

    #[test]
    fn distinct_layout_adds_the_multiplicity_and_keeps_the_row_bytes() {
        let mut p = point(
            0.5,
            vec![
                [1.0, -0.25],
                [2.0, 0.5],
                [1.0, -0.25],
                [2.0, 0.5],
                [1.0, -0.25],
            ],
        );
        if let Ok(r) = &mut p.result.outcome {
            r.periodicity = Periodicity::Periodic(2);
        }
        let clock = PoincareClock {
            first_period: 3,
            omega: None,
        };
        let mut all = String::new();
        poincare_rows(&mut all, &p, &clock);
        let mut d = String::new();
        poincare_rows_of(&mut d, &p, &clock, PoincareRows::Distinct);
        let last: Vec<&str> = all.lines().skip(3).collect();
        assert_eq!(d, format!("{},2\n{},3\n", last[0], last[1]));
        assert_eq!(poincare_row_count(&p, PoincareRows::Distinct), 2);
        assert_eq!(poincare_row_count(&p, PoincareRows::All), 5);
    }

    #[test]
    fn parallel_tables_are_the_serial_bytes() {
        let points: Vec<SweepPoint> = (0..300)
            .map(|i| {
                point(
                    0.1 * i as f64,
                    vec![[i as f64 / 7.0, -1.0 / (i as f64 + 1.0)]; 3],
                )
            })
            .collect();
        let r = SweepResult {
            mode: crate::sweep::Mode::Independent,
            points,
        };
        let clock = PoincareClock {
            first_period: 10,
            omega: Some(0.7),
        };
        let mut serial = format!("{POINCARE_HEADER}\n");
        for p in &r.points {
            poincare_rows(&mut serial, p, &clock);
        }
        assert_eq!(poincare_csv(&r, &clock), serial);
        let mut serial = format!("{SUMMARY_HEADER}\n");
        for p in &r.points {
            summary_row(&mut serial, p);
        }
        assert_eq!(summary_csv(&r), serial);
    }

    #[test]
    fn final_tables_are_the_same_whether_points_arrived_in_order_or_not() {
        let points: Vec<SweepPoint> = (0..5)
            .map(|i| {
                let mut p = point(0.5 + i as f64, vec![[i as f64, 0.25], [1.0, -(i as f64)]]);
                p.index = i;
                p
            })
            .collect();
        let r = SweepResult {
            mode: crate::sweep::Mode::Independent,
            points,
        };
        let clock = PoincareClock {
            first_period: 2,
            omega: None,
        };
        for rows in [PoincareRows::All, PoincareRows::Distinct] {
            let want = String::from_utf8(poincare_table(&r, &clock, rows)).unwrap();
            for order in [vec![0, 1, 2, 3, 4], vec![3, 0, 4, 1, 2], vec![0, 1, 2]] {
                let dir = tempfile::tempdir().unwrap();
                let w = PartialWriter::create_with(dir.path(), clock, rows).unwrap();
                for &k in &order {
                    w.record(&r.points[k]);
                }
                w.finish(&r).unwrap();
                let got = std::fs::read_to_string(dir.path().join(POINCARE_FILE)).unwrap();
                assert_eq!(got, want, "{rows:?}, order {order:?}");
                let summary = std::fs::read_to_string(dir.path().join(SUMMARY_FILE)).unwrap();
                assert_eq!(summary, summary_csv(&r));
                let names: Vec<_> = std::fs::read_dir(dir.path())
                    .unwrap()
                    .map(|e| e.unwrap().file_name().into_string().unwrap())
                    .collect();
                assert_eq!(
                    names.len(),
                    2,
                    "no partial or temporary file left: {names:?}"
                );
            }
        }
    }

    use crate::output::num;
}
