//! The tables of a Monte Carlo ensemble (`yawdyn sweep` on a config with `[monte_carlo]`):
//! `members.csv`, one row per member in member order (value-major: all K members of the first
//! value, then the next), and `ensemble.csv`, one row per value with the mean and 95 %
//! confidence interval of each statistic over the members and the probabilities of exceeding
//! the threshold and of the large branch with their 95 % Wilson intervals. While the ensemble
//! runs, [`MembersWriter`] appends each finished member to `members.csv.partial`
//! ([`RowSink`]); [`MembersWriter::finish`] writes the ordered file atomically.
//!
//! The statistics are those of [`crate::waves::stats`] on the response variable `V` (`y` or
//! `r_deg_s`, which suffixes the column names); see docs/outputs.md for every column.

use super::{OutputError, RowSink, csv_field, push_num, write_atomic};
use crate::integrate::Stats;
use crate::waves::stats::{EnsembleSummary, Proportion, ensemble_summary, proportion};
use serde::Serialize;
use std::path::Path;
use std::sync::Mutex;

/// File name of the member table.
pub const MEMBERS_FILE: &str = "members.csv";
/// File name of the per-value table.
pub const ENSEMBLE_FILE: &str = "ensemble.csv";

/// One member's statistics of the response variable over the recorded window.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MemberStats {
    /// Mean.
    pub mean: f64,
    /// Root mean square.
    pub rms: f64,
    /// Standard deviation about the mean.
    pub std_dev: f64,
    /// Significant amplitude a_1/3 (NaN without a full wave).
    pub significant_amplitude: f64,
    /// Largest value.
    pub max: f64,
    /// Largest |value|.
    pub max_abs: f64,
    /// Mean zero-up-crossing period, s (NaN with fewer than two crossings).
    pub zero_upcrossing_period_s: f64,
    /// Fraction of the samples with |value| > threshold.
    pub fraction_above: f64,
    /// The member's realised `4 sqrt(m0)` of the elevation, m (NaN for `regular`).
    pub realised_hs_m: f64,
    /// `max_abs > threshold`.
    pub exceeds: bool,
    /// `significant_amplitude > large_branch`.
    pub large_branch: bool,
}

/// One member.
#[derive(Debug, Clone, PartialEq)]
pub struct MemberRow {
    /// Index of its value (0 without `over`).
    pub value: usize,
    /// Its Hs, m (NaN for `regular`).
    pub hs_m: f64,
    /// Its peak period Tp, s (NaN for `regular`).
    pub tp_s: f64,
    /// Member index k within its value.
    pub member: usize,
    /// The realisation's seed (`None` for `regular`).
    pub seed: Option<u64>,
    /// `ok`, `diverged` or `failed`.
    pub status: &'static str,
    /// Why it failed (empty when it did not).
    pub reason: String,
    /// The statistics (`None` for a failed member).
    pub stats: Option<MemberStats>,
    /// Its work.
    pub work: Stats,
}

/// Reads one statistic from a member.
pub type Statistic = fn(&MemberStats) -> f64;

/// The statistics summarised over the members, in the order of `ensemble.csv`: the column
/// stem (`V` is replaced by the variable's name) and how to read it from a member.
pub const SUMMARISED: [(&str, Statistic); 6] = [
    ("mean_V", |s| s.mean),
    ("rms_V", |s| s.rms),
    ("significant_amplitude_V", |s| s.significant_amplitude),
    ("max_abs_V", |s| s.max_abs),
    ("zero_upcrossing_period_s", |s| s.zero_upcrossing_period_s),
    ("fraction_above", |s| s.fraction_above),
];

/// One value of an ensemble: its members summarised.
#[derive(Debug, Clone, PartialEq)]
pub struct ValueRow {
    /// Hs, m (NaN for `regular`).
    pub hs_m: f64,
    /// Tp, s (NaN for `regular`).
    pub tp_s: f64,
    /// Members.
    pub members: usize,
    /// Members with statistics.
    pub ok: usize,
    /// Members that failed or diverged.
    pub failed: usize,
    /// Each statistic of [`SUMMARISED`] over the members where it is defined (finite).
    pub summaries: Vec<Option<EnsembleSummary>>,
    /// P(max |V| > threshold) over the `ok` members.
    pub exceed: Option<Proportion>,
    /// P(large branch) over the `ok` members.
    pub large: Option<Proportion>,
}

impl ValueRow {
    /// The row of the members `rows` (all of one value) at `hs_m`, `tp_s`.
    pub fn of(hs_m: f64, tp_s: f64, rows: &[MemberRow]) -> Self {
        let stats: Vec<&MemberStats> = rows.iter().filter_map(|r| r.stats.as_ref()).collect();
        let summaries = SUMMARISED
            .iter()
            .map(|(_, get)| {
                let v: Vec<f64> = stats
                    .iter()
                    .map(|s| get(s))
                    .filter(|v| v.is_finite())
                    .collect();
                ensemble_summary(&v)
            })
            .collect();
        let count = |f: fn(&MemberStats) -> bool| stats.iter().filter(|s| f(s)).count();
        Self {
            hs_m,
            tp_s,
            members: rows.len(),
            ok: stats.len(),
            failed: rows.len() - stats.len(),
            summaries,
            exceed: proportion(count(|s| s.exceeds), stats.len()),
            large: proportion(count(|s| s.large_branch), stats.len()),
        }
    }
}

fn column(stem: &str, variable: &str) -> String {
    stem.replace('V', variable)
}

/// The header of `members.csv` for the response variable `variable`.
pub fn members_header(variable: &str) -> String {
    let v = variable;
    format!(
        "hs_m,tp_s,member,seed,mean_{v},rms_{v},std_dev_{v},significant_amplitude_{v},max_{v},\
         max_abs_{v},zero_upcrossing_period_s,fraction_above,realised_hs_m,exceeds,large_branch,\
         status,reason"
    )
}

/// Appends the `members.csv` row of `r` (with its line break).
pub fn member_row(out: &mut String, r: &MemberRow) {
    push_num(out, r.hs_m);
    out.push(',');
    push_num(out, r.tp_s);
    out.push(',');
    out.push_str(&r.member.to_string());
    out.push(',');
    if let Some(s) = r.seed {
        out.push_str(&s.to_string());
    }
    let yes_no = |b: bool| if b { "true" } else { "false" };
    match &r.stats {
        Some(s) => {
            for v in [
                s.mean,
                s.rms,
                s.std_dev,
                s.significant_amplitude,
                s.max,
                s.max_abs,
                s.zero_upcrossing_period_s,
                s.fraction_above,
                s.realised_hs_m,
            ] {
                out.push(',');
                push_num(out, v);
            }
            out.push(',');
            out.push_str(yes_no(s.exceeds));
            out.push(',');
            out.push_str(yes_no(s.large_branch));
        }
        None => {
            for _ in 0..9 {
                out.push(',');
                push_num(out, f64::NAN);
            }
            out.push_str(",,");
        }
    }
    out.push(',');
    out.push_str(r.status);
    out.push(',');
    out.push_str(&csv_field(&r.reason));
    out.push('\n');
}

/// The whole `members.csv` of `rows` (in member order).
pub fn members_csv(variable: &str, rows: &[MemberRow]) -> String {
    let mut s = String::with_capacity(200 * (rows.len() + 1));
    s.push_str(&members_header(variable));
    s.push('\n');
    for r in rows {
        member_row(&mut s, r);
    }
    s
}

/// The header of `ensemble.csv` for the response variable `variable`.
pub fn ensemble_header(variable: &str) -> String {
    let mut h = String::from("hs_m,tp_s,members,ok,failed");
    for (stem, _) in SUMMARISED {
        let c = column(stem, variable);
        for suffix in ["mean", "ci95_lo", "ci95_hi"] {
            h.push_str(&format!(",{c}_{suffix}"));
        }
    }
    for p in ["p_exceed", "p_large_branch"] {
        h.push_str(&format!(",{p},{p}_ci95_lo,{p}_ci95_hi"));
    }
    h
}

/// The whole `ensemble.csv` of `values`.
pub fn ensemble_csv(variable: &str, values: &[ValueRow]) -> String {
    let mut s = ensemble_header(variable);
    s.push('\n');
    let nan = f64::NAN;
    for v in values {
        push_num(&mut s, v.hs_m);
        s.push(',');
        push_num(&mut s, v.tp_s);
        s.push_str(&format!(",{},{},{}", v.members, v.ok, v.failed));
        for e in &v.summaries {
            let (m, lo, hi) = e.map_or((nan, nan, nan), |e| (e.mean, e.ci95_lo, e.ci95_hi));
            for x in [m, lo, hi] {
                s.push(',');
                push_num(&mut s, x);
            }
        }
        for p in [v.exceed, v.large] {
            let (m, lo, hi) = p.map_or((nan, nan, nan), |p| (p.p, p.ci95_lo, p.ci95_hi));
            for x in [m, lo, hi] {
                s.push(',');
                push_num(&mut s, x);
            }
        }
        s.push('\n');
    }
    s
}

struct Partial {
    sink: RowSink,
    buf: String,
}

/// Appends finished members to `members.csv.partial`; safe to call from the worker threads.
pub struct MembersWriter {
    partial: Mutex<Partial>,
    variable: String,
    dir: std::path::PathBuf,
}

impl MembersWriter {
    /// Creates (truncates) `dir/members.csv.partial` with its header.
    pub fn create(dir: &Path, variable: &str) -> Result<Self, OutputError> {
        Ok(Self {
            partial: Mutex::new(Partial {
                sink: RowSink::create(&dir.join(MEMBERS_FILE), &members_header(variable))?,
                buf: String::new(),
            }),
            variable: variable.to_string(),
            dir: dir.to_path_buf(),
        })
    }

    /// Appends the row of `r` and flushes (the first error is kept for
    /// [`MembersWriter::finish`]).
    pub fn record(&self, r: &MemberRow) {
        let mut guard = self.partial.lock().unwrap_or_else(|e| e.into_inner());
        let p = &mut *guard;
        p.buf.clear();
        member_row(&mut p.buf, r);
        p.sink.append(&p.buf);
    }

    /// Writes the final `members.csv` of `rows` and `ensemble.csv` of `values` atomically and
    /// removes the partial file.
    pub fn finish(self, rows: &[MemberRow], values: &[ValueRow]) -> Result<(), OutputError> {
        let p = self.partial.into_inner().unwrap_or_else(|e| e.into_inner());
        p.sink
            .finish(members_csv(&self.variable, rows).as_bytes())?;
        write_atomic(
            &self.dir.join(ENSEMBLE_FILE),
            ensemble_csv(&self.variable, values).as_bytes(),
        )
    }
}

/// `[totals]` of an ensemble's `run.toml`.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct EnsembleTotals {
    /// Members (rows of `members.csv`).
    pub members: usize,
    /// Members with statistics.
    pub ok: usize,
    /// Members whose trajectory diverged.
    pub diverged: usize,
    /// Members that failed otherwise.
    pub failed: usize,
    /// Members on the large branch.
    pub large_branch: usize,
    /// Members above the threshold.
    pub exceeded: usize,
    /// Work of all members.
    #[serde(flatten)]
    pub work: Stats,
}

impl EnsembleTotals {
    /// The totals of `rows`.
    pub fn of(rows: &[MemberRow]) -> Self {
        let mut t = Self {
            members: rows.len(),
            ..Self::default()
        };
        for r in rows {
            t.work.add(&r.work);
            match (&r.stats, r.status) {
                (Some(s), _) => {
                    t.ok += 1;
                    t.large_branch += s.large_branch as usize;
                    t.exceeded += s.exceeds as usize;
                }
                (None, "diverged") => t.diverged += 1,
                (None, _) => t.failed += 1,
            }
        }
        t
    }

    /// Whether every member failed (or diverged).
    pub fn all_failed(&self) -> bool {
        self.members > 0 && self.ok == 0
    }
}

/// `[resolved]` of an ensemble's `run.toml`: the inputs after validation and defaults.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EnsembleResolved {
    /// Figure title.
    pub title: String,
    /// `duffing` or `ship`.
    pub model: &'static str,
    /// `eq17` or `eq15`.
    pub equation: &'static str,
    /// The integration method.
    pub method: &'static str,
    /// `regular`, `pierson_moskowitz`, `bretschneider` or `jonswap`.
    pub spectrum: &'static str,
    /// Components of each realisation.
    pub components: usize,
    /// The base sea's Hs, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hs_m: Option<f64>,
    /// The base sea's Tp, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tp_s: Option<f64>,
    /// Heading, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_deg: Option<f64>,
    /// F/f: Eq 17's forcing per metre of elevation.
    pub force_per_m: f64,
    /// Members per value.
    pub members: usize,
    /// Base seed.
    pub seed: u64,
    /// How the members' seeds are made.
    pub seed_rule: &'static str,
    /// The swept parameter.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub over: Option<&'static str>,
    /// Its values.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub values: Vec<f64>,
    /// The response variable.
    pub variable: &'static str,
    /// Exceedance limit (unit of the variable).
    pub threshold: f64,
    /// Large-branch limit on a_1/3 (unit of the variable).
    pub large_branch: f64,
    /// Transient peak periods.
    pub transient_periods: u64,
    /// Recorded peak periods.
    pub record_periods: u64,
    /// Samples per peak period.
    pub samples_per_period: u64,
    /// The initial state of every member.
    pub initial: [f64; 2],
}

/// The result tables of an ensemble's `run.toml`.
#[derive(Debug, Clone, Serialize)]
pub struct EnsembleResults {
    /// `[totals]`.
    pub totals: EnsembleTotals,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(k: usize, max_abs: f64, a13: f64) -> MemberRow {
        MemberRow {
            value: 0,
            hs_m: 2.0,
            tp_s: 8.0,
            member: k,
            seed: Some(k as u64),
            status: "ok",
            reason: String::new(),
            stats: Some(MemberStats {
                mean: 0.0,
                rms: 1.0,
                std_dev: 1.0,
                significant_amplitude: a13,
                max: max_abs,
                max_abs,
                zero_upcrossing_period_s: f64::NAN,
                fraction_above: 0.1,
                realised_hs_m: 2.0,
                exceeds: max_abs > 1.5,
                large_branch: a13 > 1.0,
            }),
            work: Stats::default(),
        }
    }

    #[test]
    fn rows_and_summaries() {
        let mut failed = row(2, 0.0, 0.0);
        failed.stats = None;
        failed.status = "diverged";
        failed.reason = "diverged at t = 3, |x| > 1e6".into();
        let rows = vec![row(0, 1.0, 0.5), row(1, 2.0, 2.0), failed];
        let v = ValueRow::of(2.0, 8.0, &rows);
        assert_eq!((v.members, v.ok, v.failed), (3, 2, 1));
        assert_eq!(v.exceed.unwrap().hits, 1);
        assert_eq!(v.large.unwrap().n, 2);
        // Tz is undefined for both: no summary; max_abs over the two ok members.
        assert!(v.summaries[4].is_none());
        assert_eq!(v.summaries[3].unwrap().mean, 1.5);
        let csv = members_csv("y", &rows);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 4);
        assert_eq!(
            lines[3],
            "2.0,8.0,2,2,NaN,NaN,NaN,NaN,NaN,NaN,NaN,NaN,NaN,,,diverged,\"diverged at t = 3, \
             |x| > 1e6\""
        );
        for l in &lines {
            assert_eq!(
                l.split(',').count(),
                17 + l.matches("\"").count() / 2,
                "{l}"
            );
        }
        let e = ensemble_csv("r_deg_s", &[v]);
        let h: Vec<&str> = e.lines().next().unwrap().split(',').collect();
        assert_eq!(h.len(), 5 + 18 + 6);
        assert!(h.contains(&"rms_r_deg_s_ci95_lo") && h.contains(&"p_large_branch_ci95_hi"));
        assert_eq!(e.lines().nth(1).unwrap().split(',').count(), h.len());
        let t = EnsembleTotals::of(&rows);
        assert_eq!((t.ok, t.diverged, t.exceeded, t.large_branch), (2, 1, 1, 1));
    }
}
