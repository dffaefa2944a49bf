//! `yawdyn reproduce`: the paper's printed numbers and claims, as data, beside the values the
//! shipped configs compute, with a verdict computed by comparing them.
//!
//! The manifest (`configs/reproduce.toml`, read by [`crate::run::reproduce`]) lists one
//! [`Section`] per table or figure of the paper. A section names the runs it needs
//! ([`Item`]: a command and a config), the [`Check`]s (a printed value or claim against a
//! [`Source`], a value read back from the run's output files) and the [`Claim`]s (a period
//! named at one Ω, checked on the run's Poincaré points) and the [`Agreement`]s (a sweep's
//! amplitudes against an `hbm` run's stable branches at the same Ω, [`compare_amplitudes`]).
//! This module knows nothing of configs:
//! it reads the output folders the commands wrote ([`evaluate`]) and renders the report
//! ([`report`]).
//!
//! Verdicts ([`Verdict`]):
//! - a printed number is *reproduced* when the computed value rounds to it at the printed
//!   number of decimals (`|computed − printed| ≤ ½·10^−d`, plus 1e-12 relative for the binary
//!   representation); a relation (`<`, `>`, `=`) when it holds;
//! - *reproduced after erratum N* when the check depends on an erratum: either the computed
//!   value matches the printed one only under the erratum's reading (the check has `erratum`
//!   and no `expected`), or it matches the erratum's corrected value (`expected`);
//! - an agreement is *reproduced* when every sweep point is period 1 and lies within the
//!   row's relative `tolerance` of a stable branch at its Ω;
//! - *not reproduced* otherwise, with the computed value and the difference as evidence.

pub mod report;

use crate::analysis::period::{PeriodOptions, Periodicity, detect_period};
use serde::Deserialize;
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};

/// The manifest: every section of the report.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The report's title.
    pub title: String,
    /// The errata the checks cite, by number: the text quoted in the report.
    #[serde(default)]
    pub errata: BTreeMap<String, String>,
    /// The sections, in report order.
    pub section: Vec<Section>,
}

/// One table or figure of the paper.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// Short name, also accepted by `--only` (`table2`, `fig6`).
    pub name: String,
    /// Heading.
    pub title: String,
    /// What the paper prints or claims, in words.
    pub paper: String,
    /// Figures shown in the section: `item/file` relative to the report folder.
    #[serde(default)]
    pub figures: Vec<String>,
    /// A remark shown under the tables.
    #[serde(default)]
    pub note: Option<String>,
    /// The runs the section needs.
    pub item: Vec<Item>,
    /// Printed values and claims read from the runs' output files.
    #[serde(default)]
    pub check: Vec<Check>,
    /// Periods named at one Ω.
    #[serde(default)]
    pub claim: Vec<Claim>,
    /// Time integration against harmonic balance at the same Ω.
    #[serde(default)]
    pub agreement: Vec<Agreement>,
}

/// One run: a command on a config, written into `DIR/<name>/`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Item {
    /// Folder name, unique over the manifest; also accepted by `--only`.
    pub name: String,
    /// The command.
    pub command: ItemCommand,
    /// The config, relative to the manifest.
    pub config: PathBuf,
    /// `--set` overrides of this run (e.g. Fig 6's caption value of α2).
    #[serde(default)]
    pub set: Vec<String>,
    /// Further overrides under `--quick` (fewer points, shorter transients).
    #[serde(default)]
    pub quick: Vec<String>,
    /// An `hbm` item: the `sweep` items whose amplitudes are drawn over its curves (their
    /// `summary.csv` rows, joined into `overlay_summary.csv`); they run first.
    #[serde(default)]
    pub overlay: Vec<String>,
}

/// What an [`Item`] runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ItemCommand {
    /// `yawdyn params --json`, written as `params.json`.
    Params,
    /// `yawdyn params --sea-states`, written as `sea_states.csv`.
    SeaStates,
    /// `yawdyn turn`.
    Turn,
    /// `yawdyn hbm`.
    Hbm,
    /// `yawdyn sweep`.
    Sweep,
    /// `yawdyn simulate`.
    Simulate,
}

impl ItemCommand {
    /// The command's name.
    pub fn name(self) -> &'static str {
        match self {
            ItemCommand::Params => "params",
            ItemCommand::SeaStates => "params --sea-states",
            ItemCommand::Turn => "turn",
            ItemCommand::Hbm => "hbm",
            ItemCommand::Sweep => "sweep",
            ItemCommand::Simulate => "simulate",
        }
    }
}

/// A printed value or claim against a value read from a run's outputs.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Check {
    /// The run whose outputs [`Check::value`] reads.
    pub item: String,
    /// Row label.
    pub what: String,
    /// As printed in the paper (a number with its digits, or the claim in words for a
    /// relation).
    pub printed: String,
    /// The value after the erratum, when the erratum corrects the printed number.
    #[serde(default)]
    pub expected: Option<String>,
    /// The erratum the check depends on.
    #[serde(default)]
    pub erratum: Option<u32>,
    /// The computed value.
    pub value: Source,
    /// A relation instead of a printed number: `<`, `>` (against `than` or `bound`), `=`
    /// (against `equals`).
    #[serde(default)]
    pub op: Option<Op>,
    /// The right-hand side of `<` / `>`, read from outputs.
    #[serde(default)]
    pub than: Option<Source>,
    /// The right-hand side of `<` / `>`, a number.
    #[serde(default)]
    pub bound: Option<f64>,
    /// The right-hand side of `=`, as text.
    #[serde(default)]
    pub equals: Option<String>,
    /// A remark shown in the row.
    #[serde(default)]
    pub note: Option<String>,
}

/// A relation of a [`Check`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
pub enum Op {
    /// Less than.
    #[serde(rename = "<")]
    Less,
    /// Greater than.
    #[serde(rename = ">")]
    Greater,
    /// Equal as text.
    #[serde(rename = "=")]
    Equal,
}

impl fmt::Display for Op {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Op::Less => "<",
            Op::Greater => ">",
            Op::Equal => "=",
        })
    }
}

/// Where a computed value is read: a file of a run's output folder, by dotted `key` (JSON or
/// TOML) or by `column` of the CSV rows that match `where`, reduced to one value.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Source {
    /// The run (default: the check's).
    #[serde(default)]
    pub item: Option<String>,
    /// File name in the run's folder (`params.json`, `run.toml`, `summary.csv`).
    pub file: String,
    /// JSON / TOML: dotted path (`nomoto.T1`, `fit.a`).
    #[serde(default)]
    pub key: Option<String>,
    /// CSV: rows whose columns equal these values (numerically when both parse as numbers).
    #[serde(default, rename = "where")]
    pub filter: BTreeMap<String, String>,
    /// CSV: the column read.
    #[serde(default)]
    pub column: Option<String>,
    /// CSV: how the matching rows become one value (default `first`).
    #[serde(default)]
    pub reduce: Reduce,
}

/// How CSV rows become one value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Reduce {
    /// The first matching row's value.
    #[default]
    First,
    /// The largest value.
    Max,
    /// The smallest value.
    Min,
    /// The number of matching rows.
    Count,
    /// The distinct values, sorted (numerically when all are numbers), joined by ", ".
    Distinct,
}

/// A period named at one Ω (Figs 5-11): checked on the Poincaré points of the run's
/// `poincare.csv` at the grid value nearest to `omega`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Claim {
    /// The run (a `simulate` or `sweep` item).
    pub item: String,
    /// Ω the paper names.
    pub omega: f64,
    /// The claim as the paper words it.
    pub printed: String,
    /// The period claimed, in forcing periods; 0 for chaotic (no period up to 16).
    pub period: usize,
    /// The erratum the claim depends on.
    #[serde(default)]
    pub erratum: Option<u32>,
    /// A remark shown in the row.
    #[serde(default)]
    pub note: Option<String>,
}

/// A sweep's amplitudes against the stable branches of an `hbm` run at the same Ω (Fig 3(a):
/// "numerical solutions of Eq 17 agree with the HBM"), evaluated by [`compare_amplitudes`].
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Agreement {
    /// The sweep run (its `summary.csv`).
    pub item: String,
    /// The hbm run (its `branch.csv`).
    pub hbm: String,
    /// The forcing F of the branches compared (the `forcing` column of `branch.csv`).
    pub forcing: f64,
    /// Row label.
    pub what: String,
    /// The claim as the paper words it.
    pub printed: String,
    /// The largest relative amplitude difference accepted, `|A_sweep − A_hbm| / A_hbm`.
    pub tolerance: f64,
    /// The erratum the row depends on.
    #[serde(default)]
    pub erratum: Option<u32>,
    /// A remark shown in the row.
    #[serde(default)]
    pub note: Option<String>,
}

/// A manifest that is not consistent.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ManifestError(pub String);

impl Manifest {
    /// Checks names, references and the shape of every check; `Err` names the section and row.
    pub fn validate(&self) -> Result<(), ManifestError> {
        let err = |s: String| Err(ManifestError(s));
        let mut names = BTreeSet::new();
        let mut items = BTreeMap::new();
        for s in &self.section {
            if !names.insert(s.name.clone()) {
                return err(format!("section name `{}` is used twice", s.name));
            }
            if s.item.is_empty() {
                return err(format!("section `{}` has no [[section.item]]", s.name));
            }
            for i in &s.item {
                if i.name.is_empty()
                    || !i
                        .name
                        .chars()
                        .all(|c| c.is_ascii_alphanumeric() || "-_.".contains(c))
                    || i.name.starts_with('.')
                {
                    return err(format!(
                        "item name `{}` (section `{}`): use letters, digits, `-`, `_`, `.`",
                        i.name, s.name
                    ));
                }
                if items.insert(i.name.clone(), i.command).is_some() {
                    return err(format!("item name `{}` is used twice", i.name));
                }
            }
        }
        for (s, i) in self.items() {
            for o in &i.overlay {
                if i.command != ItemCommand::Hbm || items.get(o) != Some(&ItemCommand::Sweep) {
                    return err(format!(
                        "section `{}`, item `{}`: `overlay` belongs to an hbm item and names \
                         sweep items; `{o}` is not a sweep item",
                        s.name, i.name
                    ));
                }
            }
        }
        for s in &self.section {
            if names.contains(&s.name) && items.contains_key(&s.name) {
                let own = s.item.iter().any(|i| i.name == s.name);
                if !own {
                    return err(format!(
                        "`{}` names a section and an item of another section",
                        s.name
                    ));
                }
            }
            let known = |item: &str, what: &str| -> Result<(), ManifestError> {
                if s.item.iter().any(|i| i.name == item) || items.contains_key(item) {
                    Ok(())
                } else {
                    Err(ManifestError(format!(
                        "section `{}`, {what}: no item `{item}`",
                        s.name
                    )))
                }
            };
            let erratum = |n: Option<u32>, what: &str| -> Result<(), ManifestError> {
                match n {
                    Some(n) if !self.errata.contains_key(&n.to_string()) => {
                        Err(ManifestError(format!(
                            "section `{}`, {what}: erratum {n} is not in [errata]",
                            s.name
                        )))
                    }
                    _ => Ok(()),
                }
            };
            for c in &s.check {
                let what = format!("check `{}`", c.what);
                known(&c.item, &what)?;
                erratum(c.erratum, &what)?;
                c.value.validate(&s.name, &what)?;
                if let Some(t) = &c.than {
                    t.validate(&s.name, &what)?;
                    if let Some(i) = &t.item {
                        known(i, &what)?;
                    }
                }
                if let Some(i) = &c.value.item {
                    known(i, &what)?;
                }
                let shape_ok = match c.op {
                    None => {
                        c.printed.trim().parse::<f64>().is_ok()
                            && c.expected
                                .as_deref()
                                .is_none_or(|e| e.trim().parse::<f64>().is_ok())
                            && c.than.is_none()
                            && c.bound.is_none()
                            && c.equals.is_none()
                    }
                    Some(Op::Less | Op::Greater) => {
                        (c.than.is_some() != c.bound.is_some()) && c.equals.is_none()
                    }
                    Some(Op::Equal) => c.equals.is_some() && c.than.is_none() && c.bound.is_none(),
                };
                if !shape_ok {
                    return err(format!(
                        "section `{}`, {what}: without `op`, `printed` (and `expected`) must be \
                         numbers; `op = \"<\"`/`\">\"` needs one of `than`, `bound`; `op = \
                         \"=\"` needs `equals`",
                        s.name
                    ));
                }
            }
            for c in &s.claim {
                let what = format!("claim at Omega = {}", c.omega);
                known(&c.item, &what)?;
                erratum(c.erratum, &what)?;
                match items.get(&c.item) {
                    Some(ItemCommand::Simulate | ItemCommand::Sweep) => {}
                    _ => {
                        return err(format!(
                            "section `{}`, {what}: item `{}` is not a simulate or sweep run",
                            s.name, c.item
                        ));
                    }
                }
                if !(c.omega.is_finite() && c.omega > 0.0) || c.period > 16 {
                    return err(format!(
                        "section `{}`, {what}: Omega must be > 0 and period in 0..=16",
                        s.name
                    ));
                }
            }
            for a in &s.agreement {
                let what = format!("agreement `{}`", a.what);
                known(&a.item, &what)?;
                known(&a.hbm, &what)?;
                erratum(a.erratum, &what)?;
                if items.get(&a.item) != Some(&ItemCommand::Sweep)
                    || items.get(&a.hbm) != Some(&ItemCommand::Hbm)
                {
                    return err(format!(
                        "section `{}`, {what}: `item` must name a sweep run and `hbm` an hbm \
                         run (`{}`, `{}`)",
                        s.name, a.item, a.hbm
                    ));
                }
                if !(a.forcing.is_finite() && a.tolerance.is_finite() && a.tolerance > 0.0) {
                    return err(format!(
                        "section `{}`, {what}: `forcing` must be a finite number and \
                         `tolerance` a finite number > 0",
                        s.name
                    ));
                }
            }
        }
        Ok(())
    }

    /// Every item, with the section it belongs to.
    pub fn items(&self) -> impl Iterator<Item = (&Section, &Item)> {
        self.section
            .iter()
            .flat_map(|s| s.item.iter().map(move |i| (s, i)))
    }

    /// The names `--only` accepts: sections and items.
    pub fn names(&self) -> Vec<String> {
        let mut v: Vec<String> = self.section.iter().map(|s| s.name.clone()).collect();
        for (_, i) in self.items() {
            if !v.contains(&i.name) {
                v.push(i.name.clone());
            }
        }
        v
    }

    /// The items `only` selects (all for `None`): a section name selects its items, an item
    /// name the item; the items the selected checks compare against are added. `Err` names an
    /// unknown name.
    pub fn select(&self, only: Option<&[String]>) -> Result<BTreeSet<String>, ManifestError> {
        let mut sel = BTreeSet::new();
        match only {
            None => sel.extend(self.items().map(|(_, i)| i.name.clone())),
            Some(names) => {
                for n in names {
                    if let Some(s) = self.section.iter().find(|s| &s.name == n) {
                        sel.extend(s.item.iter().map(|i| i.name.clone()));
                    } else if self.items().any(|(_, i)| &i.name == n) {
                        sel.insert(n.clone());
                    } else {
                        return Err(ManifestError(format!(
                            "--only: unknown name `{n}`; known: {}",
                            self.names().join(", ")
                        )));
                    }
                }
            }
        }
        // An agreement's hbm run, before the overlays (that run may draw some).
        for a in self.section.iter().flat_map(|s| &s.agreement) {
            if sel.contains(&a.item) {
                sel.insert(a.hbm.clone());
            }
        }
        for (_, i) in self.items() {
            if sel.contains(&i.name) {
                sel.extend(i.overlay.iter().cloned());
            }
        }
        for s in &self.section {
            for c in &s.check {
                if sel.contains(&c.item) {
                    for src in [Some(&c.value), c.than.as_ref()].into_iter().flatten() {
                        if let Some(i) = &src.item {
                            sel.insert(i.clone());
                        }
                    }
                }
            }
        }
        Ok(sel)
    }
}

impl Source {
    fn validate(&self, section: &str, what: &str) -> Result<(), ManifestError> {
        let csv = self.file.ends_with(".csv");
        let ok = if csv {
            self.key.is_none() && (self.column.is_some() || self.reduce == Reduce::Count)
        } else {
            self.key.is_some()
                && self.column.is_none()
                && self.filter.is_empty()
                && self.reduce == Reduce::First
                && (self.file.ends_with(".json") || self.file.ends_with(".toml"))
        };
        if ok && !self.file.contains(['/', '\\']) && !self.file.starts_with('.') {
            Ok(())
        } else {
            Err(ManifestError(format!(
                "section `{section}`, {what}: a source is a file name in the run's folder: a \
                 .json/.toml file with `key`, or a .csv file with `column` (and `where`, \
                 `reduce`)"
            )))
        }
    }
}

/// A computed value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// A number.
    Num(f64),
    /// Text (e.g. the distinct periods "1, 2, 3").
    Text(String),
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Num(x) => f.write_str(&fmt_num(*x)),
            Value::Text(s) => f.write_str(s),
        }
    }
}

/// A number for the report: integers without a decimal point, others to 6 significant digits
/// (trailing zeros dropped).
pub fn fmt_num(x: f64) -> String {
    if x.is_finite() && x.fract() == 0.0 && x.abs() < 1e15 {
        return format!("{x:.0}");
    }
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&e) {
        return format!("{x:.5e}");
    }
    let decimals = (5 - e).max(0) as usize;
    let s = format!("{x:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// Why a value could not be read.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct ReadError(pub String);

/// The verdict of one row.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// The printed value or claim, to the printed digits.
    Reproduced,
    /// Reproduced under the reading (or with the correction) of erratum N.
    AfterErratum(u32),
    /// Not reproduced (the evidence is in the row).
    NotReproduced,
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Verdict::Reproduced => f.write_str("reproduced"),
            Verdict::AfterErratum(n) => write!(f, "reproduced after erratum {n}"),
            Verdict::NotReproduced => f.write_str("not reproduced"),
        }
    }
}

/// Whether `computed` rounds to `printed` at the printed number of decimals.
pub fn matches_printed(computed: f64, printed: &str) -> bool {
    let p = printed.trim();
    let Ok(v) = p.parse::<f64>() else {
        return false;
    };
    let mantissa = p.split(['e', 'E']).next().unwrap_or(p);
    let exp: i32 = p
        .split(['e', 'E'])
        .nth(1)
        .and_then(|e| e.parse().ok())
        .unwrap_or(0);
    let decimals = mantissa.split('.').nth(1).map_or(0, str::len) as i32;
    let half = 0.5 * 10f64.powi(exp - decimals);
    (computed - v).abs() <= half * (1.0 + 1e-9) + 1e-12 * v.abs()
}

/// One evaluated check.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckRow {
    /// The run.
    pub item: String,
    /// Label.
    pub what: String,
    /// As printed (for a relation: the claim and the relation tested).
    pub printed: String,
    /// The computed value (or the reason it could not be read).
    pub computed: String,
    /// computed − printed (or the two sides of the relation).
    pub difference: String,
    /// The verdict.
    pub verdict: Verdict,
    /// The erratum cited.
    pub erratum: Option<u32>,
    /// A remark.
    pub note: Option<String>,
}

/// One evaluated period claim. The report's columns come from [`ClaimRow::columns`], the one
/// place to add a column (e.g. λ1 ± its standard error once `simulate` reports it).
#[derive(Debug, Clone, PartialEq)]
pub struct ClaimRow {
    /// The run.
    pub item: String,
    /// Ω the paper names.
    pub omega: f64,
    /// The Ω of the run's points used (the nearest grid value of a sweep).
    pub omega_used: f64,
    /// The claim.
    pub printed: String,
    /// The detected periodicity (`None` when the points could not be read).
    pub computed: Option<Periodicity>,
    /// The Poincaré points: one period's points, or a summary of a non-periodic set.
    pub points: String,
    /// The largest Lyapunov exponent with its standard error, when the run computed it
    /// (`simulate` by default, a sweep with `[lyapunov] enabled`).
    pub lambda1: Option<(f64, f64)>,
    /// The verdict.
    pub verdict: Verdict,
    /// The erratum cited.
    pub erratum: Option<u32>,
    /// A remark (or why the points could not be read).
    pub note: Option<String>,
}

impl ClaimRow {
    /// The column headers of [`ClaimRow::columns`].
    pub const HEADERS: [&'static str; 8] = [
        "run",
        "Ω (paper)",
        "Ω (run)",
        "paper",
        "computed",
        "λ1 ± stderr",
        "Poincaré points (y, ẏ)",
        "verdict",
    ];

    /// The row's cells, in the order of [`ClaimRow::HEADERS`].
    pub fn columns(&self) -> Vec<String> {
        vec![
            self.item.clone(),
            fmt_num(self.omega),
            fmt_num(self.omega_used),
            self.printed.clone(),
            match self.computed {
                Some(Periodicity::Periodic(p)) => format!("period {p}"),
                Some(Periodicity::NotPeriodic) => "not periodic up to 16".into(),
                None => "-".into(),
            },
            match self.lambda1 {
                Some((l, se)) => format!("{l:.4} ± {se:.1e}"),
                None => "-".into(),
            },
            self.points.clone(),
            self.verdict.to_string(),
        ]
    }
}

/// One evaluated section.
#[derive(Debug, Clone, PartialEq)]
pub struct SectionReport {
    /// Short name.
    pub name: String,
    /// Heading.
    pub title: String,
    /// What the paper prints or claims.
    pub paper: String,
    /// The runs: (name, command, config as given).
    pub items: Vec<(String, &'static str, String, Vec<String>)>,
    /// The checks.
    pub checks: Vec<CheckRow>,
    /// The claims.
    pub claims: Vec<ClaimRow>,
    /// The errata cited, with their text.
    pub errata: Vec<(u32, String)>,
    /// The figures that exist, relative to the report folder.
    pub figures: Vec<String>,
    /// A remark.
    pub note: Option<String>,
}

impl SectionReport {
    /// The verdicts of every row.
    pub fn verdicts(&self) -> impl Iterator<Item = Verdict> + '_ {
        self.checks
            .iter()
            .map(|c| c.verdict)
            .chain(self.claims.iter().map(|c| c.verdict))
    }
}

/// The report: every selected section, evaluated.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Title.
    pub title: String,
    /// Sections, in manifest order.
    pub sections: Vec<SectionReport>,
}

/// Evaluates the sections whose items are in `selected`, reading the output folders under
/// `dir` (`dir/<item>/`). Checks and claims on unselected items are left out. A value that
/// cannot be read is a `not reproduced` row that says why.
pub fn evaluate(manifest: &Manifest, selected: &BTreeSet<String>, dir: &Path) -> Report {
    let mut sections = Vec::new();
    for s in &manifest.section {
        if !s.item.iter().any(|i| selected.contains(&i.name)) {
            continue;
        }
        let checks: Vec<CheckRow> = s
            .check
            .iter()
            .filter(|c| selected.contains(&c.item))
            .map(|c| check_row(c, dir))
            .chain(
                s.agreement
                    .iter()
                    .filter(|a| selected.contains(&a.item) && selected.contains(&a.hbm))
                    .map(|a| agreement_row(a, dir)),
            )
            .collect();
        let claims: Vec<ClaimRow> = s
            .claim
            .iter()
            .filter(|c| selected.contains(&c.item))
            .map(|c| claim_row(c, dir))
            .collect();
        let mut cited: BTreeSet<u32> = BTreeSet::new();
        cited.extend(checks.iter().filter_map(|c| c.erratum));
        cited.extend(claims.iter().filter_map(|c| c.erratum));
        let errata = cited
            .into_iter()
            .map(|n| {
                let text = manifest.errata.get(&n.to_string()).cloned();
                (n, text.unwrap_or_default())
            })
            .collect();
        let figures = s
            .figures
            .iter()
            .filter(|f| {
                let item = f.split('/').next().unwrap_or("");
                selected.contains(item) && dir.join(f).is_file()
            })
            .cloned()
            .collect();
        let items = s
            .item
            .iter()
            .filter(|i| selected.contains(&i.name))
            .map(|i| {
                (
                    i.name.clone(),
                    i.command.name(),
                    i.config.display().to_string(),
                    i.set.clone(),
                )
            })
            .collect();
        sections.push(SectionReport {
            name: s.name.clone(),
            title: s.title.clone(),
            paper: s.paper.clone(),
            items,
            checks,
            claims,
            errata,
            figures,
            note: s.note.clone(),
        });
    }
    Report {
        title: manifest.title.clone(),
        sections,
    }
}

fn check_row(c: &Check, dir: &Path) -> CheckRow {
    let mut row = CheckRow {
        item: c.item.clone(),
        what: c.what.clone(),
        printed: c.printed.clone(),
        computed: String::new(),
        difference: String::new(),
        verdict: Verdict::NotReproduced,
        erratum: c.erratum,
        note: c.note.clone(),
    };
    let value = match read(&c.value, &c.item, dir) {
        Ok(v) => v,
        Err(e) => {
            row.computed = "-".into();
            row.difference = format!("cannot read: {e}");
            return row;
        }
    };
    row.computed = value.to_string();
    let holds = match (c.op, &value) {
        (None, Value::Num(x)) => {
            let printed: f64 = c.printed.trim().parse().unwrap_or(f64::NAN);
            row.difference = fmt_diff(x - printed);
            if matches_printed(*x, &c.printed) {
                row.verdict = match c.erratum {
                    Some(n) if c.expected.is_none() => Verdict::AfterErratum(n),
                    _ => Verdict::Reproduced,
                };
                return row;
            }
            if let (Some(e), Some(n)) = (&c.expected, c.erratum)
                && matches_printed(*x, e)
            {
                row.difference = format!("{} (erratum {n} gives {e})", row.difference);
                row.verdict = Verdict::AfterErratum(n);
                return row;
            }
            false
        }
        (None, Value::Text(_)) => {
            row.difference = "not a number".into();
            false
        }
        (Some(op @ (Op::Less | Op::Greater)), Value::Num(x)) => {
            let rhs = match (&c.than, c.bound) {
                (Some(t), _) => read(t, &c.item, dir),
                (None, Some(b)) => Ok(Value::Num(b)),
                (None, None) => Err(ReadError("no right-hand side".into())),
            };
            match rhs {
                Ok(Value::Num(y)) => {
                    row.difference = format!("{} {op} {}", fmt_num(*x), fmt_num(y));
                    if op == Op::Less { *x < y } else { *x > y }
                }
                Ok(v) => {
                    row.difference = format!("right-hand side `{v}` is not a number");
                    false
                }
                Err(e) => {
                    row.difference = format!("cannot read the right-hand side: {e}");
                    false
                }
            }
        }
        (Some(Op::Less | Op::Greater), Value::Text(_)) => {
            row.difference = "not a number".into();
            false
        }
        (Some(Op::Equal), v) => {
            let want = c.equals.clone().unwrap_or_default();
            row.difference = format!("`{v}` = `{want}`");
            v.to_string() == want
        }
    };
    if holds {
        row.verdict = c.erratum.map_or(Verdict::Reproduced, Verdict::AfterErratum);
    } else if c.op.is_some() {
        row.difference = format!("{} does not hold", row.difference);
    }
    row
}

fn fmt_diff(d: f64) -> String {
    if d == 0.0 {
        "0".into()
    } else {
        format!("{d:+.2e}")
    }
}

/// Reads a source from `dir/<item>/<file>` (`item` from the source, else `default_item`).
pub fn read(src: &Source, default_item: &str, dir: &Path) -> Result<Value, ReadError> {
    let item = src.item.as_deref().unwrap_or(default_item);
    let path = dir.join(item).join(&src.file);
    let text = std::fs::read_to_string(&path)
        .map_err(|e| ReadError(format!("{item}/{}: {e}", src.file)))?;
    if src.file.ends_with(".csv") {
        return read_csv(&text, src).map_err(|e| ReadError(format!("{item}/{}: {e}", src.file)));
    }
    let json: serde_json::Value = if src.file.ends_with(".json") {
        serde_json::from_str(&text).map_err(|e| ReadError(format!("{item}/{}: {e}", src.file)))?
    } else {
        let t: toml::Value =
            toml::from_str(&text).map_err(|e| ReadError(format!("{item}/{}: {e}", src.file)))?;
        serde_json::to_value(t).map_err(|e| ReadError(e.to_string()))?
    };
    let key = src.key.as_deref().unwrap_or("");
    let mut v = &json;
    for part in key.split('.') {
        v = v
            .get(part)
            .ok_or_else(|| ReadError(format!("{item}/{}: no key `{key}`", src.file)))?;
    }
    Ok(match v {
        serde_json::Value::Number(n) => Value::Num(n.as_f64().unwrap_or(f64::NAN)),
        serde_json::Value::String(s) => Value::Text(s.clone()),
        other => Value::Text(other.to_string()),
    })
}

fn cell_eq(a: &str, b: &str) -> bool {
    match (a.trim().parse::<f64>(), b.trim().parse::<f64>()) {
        (Ok(x), Ok(y)) => x == y,
        _ => a.trim() == b.trim(),
    }
}

fn read_csv(text: &str, src: &Source) -> Result<Value, String> {
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let header = r.headers().map_err(|e| e.to_string())?.clone();
    let index = |name: &str| {
        header
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| format!("no column `{name}`"))
    };
    let filters: Vec<(usize, &String)> = src
        .filter
        .iter()
        .map(|(k, v)| index(k).map(|i| (i, v)))
        .collect::<Result<_, _>>()?;
    let col = src.column.as_deref().map(index).transpose()?;
    let mut cells = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        if filters
            .iter()
            .all(|(i, v)| rec.get(*i).is_some_and(|c| cell_eq(c, v)))
        {
            cells.push(col.and_then(|i| rec.get(i)).unwrap_or("").to_string());
        }
    }
    if src.reduce == Reduce::Count {
        return Ok(Value::Num(cells.len() as f64));
    }
    if cells.is_empty() {
        return Err(format!("no row matches {:?}", src.filter));
    }
    let nums: Option<Vec<f64>> = cells.iter().map(|c| c.trim().parse().ok()).collect();
    let parse = |c: &str| {
        c.trim()
            .parse::<f64>()
            .map_or_else(|_| Value::Text(c.to_string()), Value::Num)
    };
    Ok(match src.reduce {
        Reduce::First => parse(&cells[0]),
        Reduce::Max | Reduce::Min => {
            let nums = nums.ok_or("a value is not a number")?;
            let it = nums.into_iter().filter(|x| !x.is_nan());
            Value::Num(if src.reduce == Reduce::Max {
                it.fold(f64::NEG_INFINITY, f64::max)
            } else {
                it.fold(f64::INFINITY, f64::min)
            })
        }
        Reduce::Distinct => {
            let mut d: Vec<String> = match nums {
                Some(mut n) => {
                    n.sort_by(f64::total_cmp);
                    n.dedup();
                    n.into_iter().map(fmt_num).collect()
                }
                None => {
                    let mut c = cells.clone();
                    c.sort();
                    c.dedup();
                    c
                }
            };
            d.dedup();
            Value::Text(d.join(", "))
        }
        Reduce::Count => unreachable!("handled above"),
    })
}

/// One point of a sweep's `summary.csv`, as [`compare_amplitudes`] reads it.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepAmplitude {
    /// Ω (`param`).
    pub omega: f64,
    /// `independent`, `forward` or `backward`.
    pub direction: String,
    /// `(max y − min y)/2`.
    pub amplitude: f64,
    /// The detected period (`None` for a failed point).
    pub period: Option<usize>,
    /// Whether the point's `status` is `ok`.
    pub ok: bool,
}

/// One point of an hbm run's `branch.csv` (one forcing level).
#[derive(Debug, Clone, PartialEq)]
pub struct BranchAmplitude {
    /// The branch the point belongs to (`branch`; one branch when the column is absent).
    pub branch: String,
    /// Ω.
    pub omega: f64,
    /// `(max y − min y)/2`.
    pub amplitude: f64,
    /// The stability verdict (`None`: not computed).
    pub stable: Option<bool>,
}

/// The sweep point farthest from the harmonic balance.
#[derive(Debug, Clone, PartialEq)]
pub struct Mismatch {
    /// Ω of the point.
    pub omega: f64,
    /// Its sweep direction.
    pub direction: String,
    /// The sweep's amplitude.
    pub sweep: f64,
    /// The stable branch's amplitude at the same Ω (the nearest one, where two coexist).
    pub hbm: f64,
    /// `|sweep − hbm| / hbm`.
    pub relative: f64,
}

/// The result of [`compare_amplitudes`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AmplitudeComparison {
    /// The sweep points compared with a stable branch.
    pub compared: usize,
    /// The largest relative difference among them.
    pub worst: Option<Mismatch>,
    /// The points that could not be compared: (Ω, direction, why).
    pub unmatched: Vec<(f64, String, &'static str)>,
}

impl AmplitudeComparison {
    /// Whether every sweep point lies on a stable branch within `tolerance` (and there is at
    /// least one point).
    pub fn agrees(&self, tolerance: f64) -> bool {
        self.unmatched.is_empty()
            && self.compared > 0
            && self.worst.as_ref().is_some_and(|m| m.relative <= tolerance)
    }
}

/// Compares each sweep point with the stable parts of the branches at its Ω: on every segment
/// between consecutive points of one branch whose Ω interval holds the point, the branch
/// amplitude is interpolated linearly in Ω when both ends are stable, and is the stable end's
/// amplitude when the other end is unstable (the last step before a fold); the nearest of
/// these amplitudes is the one the point lies on (two stable solutions coexist between
/// folds). A failed point, a point that is not period 1 and a
/// point at an Ω with no stable branch are `unmatched`: they disagree.
pub fn compare_amplitudes(
    sweep: &[SweepAmplitude],
    branch: &[BranchAmplitude],
) -> AmplitudeComparison {
    // (Ω interval, the amplitude at Ω): linear between two stable points; the stable end's
    // amplitude on a segment whose other end is unstable (the last step before a fold).
    type Segment = ((f64, f64), [(f64, f64); 2], Option<usize>);
    let segments: Vec<Segment> = branch
        .windows(2)
        .filter(|w| w[0].branch == w[1].branch)
        .filter(|w| {
            w.iter()
                .all(|q| q.omega.is_finite() && q.amplitude.is_finite())
        })
        .filter_map(|w| {
            let ends = [(w[0].omega, w[0].amplitude), (w[1].omega, w[1].amplitude)];
            let span = (w[0].omega.min(w[1].omega), w[0].omega.max(w[1].omega));
            match (w[0].stable == Some(true), w[1].stable == Some(true)) {
                (true, true) => Some((span, ends, None)),
                (true, false) => Some((span, ends, Some(0))),
                (false, true) => Some((span, ends, Some(1))),
                (false, false) => None,
            }
        })
        .collect();
    let at = |(_, [a, b], end): &Segment, omega: f64, amplitude: f64| match end {
        Some(k) => [a, b][*k].1,
        None if a.0 == b.0 => {
            if (a.1 - amplitude).abs() <= (b.1 - amplitude).abs() {
                a.1
            } else {
                b.1
            }
        }
        None => a.1 + (b.1 - a.1) * (omega - a.0) / (b.0 - a.0),
    };
    let mut out = AmplitudeComparison::default();
    for p in sweep {
        let why = if !p.ok || !p.amplitude.is_finite() {
            Some("failed")
        } else if p.period != Some(1) {
            Some("not period 1")
        } else {
            None
        };
        if let Some(why) = why {
            out.unmatched.push((p.omega, p.direction.clone(), why));
            continue;
        }
        let nearest = segments
            .iter()
            .filter(|s| s.0.0 <= p.omega && p.omega <= s.0.1)
            .map(|s| at(s, p.omega, p.amplitude))
            .min_by(|x, y| (x - p.amplitude).abs().total_cmp(&(y - p.amplitude).abs()));
        let Some(hbm) = nearest else {
            out.unmatched.push((
                p.omega,
                p.direction.clone(),
                "no stable HBM branch at this Omega",
            ));
            continue;
        };
        out.compared += 1;
        let d = (p.amplitude - hbm).abs();
        let relative = if d == 0.0 { 0.0 } else { d / hbm.abs() };
        if out.worst.as_ref().is_none_or(|w| relative > w.relative) {
            out.worst = Some(Mismatch {
                omega: p.omega,
                direction: p.direction.clone(),
                sweep: p.amplitude,
                hbm,
                relative,
            });
        }
    }
    out
}

/// The rows of `dir/<item>/<file>` as maps from column name to cell.
fn csv_rows(dir: &Path, item: &str, file: &str) -> Result<Vec<BTreeMap<String, String>>, String> {
    let path = dir.join(item).join(file);
    let mut r = csv::Reader::from_path(&path).map_err(|e| format!("{item}/{file}: {e}"))?;
    let header = r
        .headers()
        .map_err(|e| format!("{item}/{file}: {e}"))?
        .clone();
    r.records()
        .map(|rec| {
            let rec = rec.map_err(|e| format!("{item}/{file}: {e}"))?;
            Ok(header
                .iter()
                .zip(rec.iter())
                .map(|(h, c)| (h.to_string(), c.to_string()))
                .collect())
        })
        .collect()
}

/// The cell `name` of a row, or an error naming the file and column.
fn cell<'a>(row: &'a BTreeMap<String, String>, name: &str, file: &str) -> Result<&'a str, String> {
    row.get(name)
        .map(String::as_str)
        .ok_or_else(|| format!("{file}: no column `{name}`"))
}

/// The points of `dir/<item>/summary.csv`.
pub fn read_sweep_amplitudes(dir: &Path, item: &str) -> Result<Vec<SweepAmplitude>, String> {
    let file = format!("{item}/summary.csv");
    csv_rows(dir, item, "summary.csv")?
        .iter()
        .map(|r| {
            let num = |n: &str| -> Result<f64, String> {
                cell(r, n, &file)?
                    .trim()
                    .parse()
                    .map_err(|_| format!("{file}: `{n}` is not a number"))
            };
            Ok(SweepAmplitude {
                omega: num("param")?,
                direction: cell(r, "direction", &file)?.to_string(),
                amplitude: num("amplitude").unwrap_or(f64::NAN),
                period: cell(r, "period", &file)?.trim().parse().ok(),
                ok: cell(r, "status", &file)? == "ok",
            })
        })
        .collect()
}

/// The points of `dir/<item>/branch.csv` at forcing `forcing`, in file order.
pub fn read_branch_amplitudes(
    dir: &Path,
    item: &str,
    forcing: f64,
) -> Result<Vec<BranchAmplitude>, String> {
    let file = format!("{item}/branch.csv");
    let mut out = Vec::new();
    for r in csv_rows(dir, item, "branch.csv")? {
        let num = |n: &str| -> Result<f64, String> {
            cell(&r, n, &file)?
                .trim()
                .parse()
                .map_err(|_| format!("{file}: `{n}` is not a number"))
        };
        if num("forcing")? != forcing {
            continue;
        }
        out.push(BranchAmplitude {
            branch: r.get("branch").cloned().unwrap_or_default(),
            omega: num("omega")?,
            amplitude: num("amplitude")?,
            stable: match cell(&r, "stable", &file)? {
                "true" => Some(true),
                "false" => Some(false),
                _ => None,
            },
        });
    }
    if out.is_empty() {
        return Err(format!(
            "{file}: no row with forcing = {}",
            fmt_num(forcing)
        ));
    }
    Ok(out)
}

fn agreement_row(a: &Agreement, dir: &Path) -> CheckRow {
    let mut row = CheckRow {
        item: a.item.clone(),
        what: a.what.clone(),
        printed: a.printed.clone(),
        computed: "-".into(),
        difference: String::new(),
        verdict: Verdict::NotReproduced,
        erratum: a.erratum,
        note: a.note.clone(),
    };
    let data = read_sweep_amplitudes(dir, &a.item)
        .and_then(|s| Ok((s, read_branch_amplitudes(dir, &a.hbm, a.forcing)?)));
    let (sweep, branch) = match data {
        Ok(x) => x,
        Err(e) => {
            row.difference = format!("cannot read: {e}");
            return row;
        }
    };
    let c = compare_amplitudes(&sweep, &branch);
    let holds = c.agrees(a.tolerance);
    if let Some(m) = &c.worst {
        row.computed = format!(
            "largest |A_sweep − A_HBM| / A_HBM = {} at Ω = {} ({}: sweep {}, HBM {})",
            fmt_num(m.relative),
            fmt_num(m.omega),
            m.direction,
            fmt_num(m.sweep),
            fmt_num(m.hbm)
        );
        row.difference = format!(
            "{} {} {} over {} points",
            fmt_num(m.relative),
            if m.relative <= a.tolerance {
                "≤"
            } else {
                ">"
            },
            fmt_num(a.tolerance),
            c.compared
        );
    }
    if let Some((w, d, why)) = c.unmatched.first() {
        if !row.difference.is_empty() {
            row.difference.push_str("; ");
        }
        let _ = write!(
            row.difference,
            "{} of {} points not compared (first: Ω = {}, {d}: {why})",
            c.unmatched.len(),
            sweep.len(),
            fmt_num(*w)
        );
    }
    if holds {
        row.verdict = a.erratum.map_or(Verdict::Reproduced, Verdict::AfterErratum);
    } else {
        if row.difference.is_empty() {
            row.difference = "no sweep point".into();
        }
        row.difference.push_str(": does not hold");
    }
    row
}

/// The Poincaré points of `dir/<item>/poincare.csv` at the `param` nearest to `omega` (of the
/// first sweep direction listed there, for a forward-and-backward sweep).
pub fn poincare_near(dir: &Path, item: &str, omega: f64) -> Result<(f64, Vec<[f64; 2]>), String> {
    let path = dir.join(item).join("poincare.csv");
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{item}/poincare.csv: {e}"))?;
    let mut r = csv::Reader::from_reader(text.as_bytes());
    let mut rows: Vec<(f64, String, [f64; 2])> = Vec::new();
    let header = r.headers().map_err(|e| e.to_string())?.clone();
    let idx = |n: &str| {
        header
            .iter()
            .position(|h| h == n)
            .ok_or_else(|| format!("{item}/poincare.csv: no column `{n}`"))
    };
    let (ip, iy, iyd) = (idx("param")?, idx("y")?, idx("ydot")?);
    let id = idx("direction").ok();
    for rec in r.records() {
        let rec = rec.map_err(|e| e.to_string())?;
        let num = |i: usize| rec.get(i).and_then(|c| c.parse::<f64>().ok());
        let direction = id.and_then(|i| rec.get(i)).unwrap_or("").to_string();
        if let (Some(p), Some(y), Some(yd)) = (num(ip), num(iy), num(iyd)) {
            rows.push((p, direction, [y, yd]));
        }
    }
    let best = rows
        .iter()
        .min_by(|a, b| (a.0 - omega).abs().total_cmp(&(b.0 - omega).abs()))
        .map(|r| (r.0, r.1.clone()))
        .ok_or_else(|| format!("{item}/poincare.csv has no points"))?;
    let pts = rows
        .into_iter()
        .filter(|r| r.0 == best.0 && r.1 == best.1)
        .map(|r| r.2)
        .collect();
    Ok((best.0, pts))
}

fn claim_row(c: &Claim, dir: &Path) -> ClaimRow {
    let mut row = ClaimRow {
        item: c.item.clone(),
        omega: c.omega,
        omega_used: f64::NAN,
        printed: c.printed.clone(),
        computed: None,
        points: "-".into(),
        lambda1: None,
        verdict: Verdict::NotReproduced,
        erratum: c.erratum,
        note: c.note.clone(),
    };
    let (omega_used, pts) = match poincare_near(dir, &c.item, c.omega) {
        Ok(x) => x,
        Err(e) => {
            row.note = Some(format!("cannot read the Poincaré points: {e}"));
            return row;
        }
    };
    row.omega_used = omega_used;
    let p = detect_period(&pts, &PeriodOptions::default());
    row.computed = Some(p);
    row.points = match p {
        Periodicity::Periodic(n) => {
            let mut last: Vec<[f64; 2]> = pts[pts.len().saturating_sub(n)..].to_vec();
            last.sort_by(|a, b| a[0].total_cmp(&b[0]));
            last.iter()
                .map(|q| format!("({:.4}, {:.4})", q[0], q[1]))
                .collect::<Vec<_>>()
                .join(" ")
        }
        Periodicity::NotPeriodic => {
            let (lo, hi) = pts.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, q| {
                (a.0.min(q[0]), a.1.max(q[0]))
            });
            format!("{} points, y in [{lo:.4}, {hi:.4}]", pts.len())
        }
    };
    row.lambda1 = lambda1_near(dir, &c.item, omega_used);
    // A claim of chaos (period 0) needs λ1 significantly above 0 when the run computed it;
    // without λ1 the absence of a period up to 16 is the only evidence.
    let chaotic = row.lambda1.is_none_or(|(l, se)| {
        l > crate::lyapunov::ZERO_SIGMAS * se + crate::lyapunov::LAMBDA_FLOOR
    });
    let ok = match p {
        Periodicity::Periodic(n) => n == c.period,
        Periodicity::NotPeriodic => c.period == 0 && chaotic,
    };
    if ok {
        row.verdict = c.erratum.map_or(Verdict::Reproduced, Verdict::AfterErratum);
    }
    row
}

/// λ1 and its standard error of run `item` at `omega`: `[lyapunov]` of a `simulate` run's
/// `run.toml`, or the `summary.csv` row of a sweep nearest `omega` (when its exponents are
/// finite).
fn lambda1_near(dir: &Path, item: &str, omega: f64) -> Option<(f64, f64)> {
    let folder = dir.join(item);
    if let Ok(text) = std::fs::read_to_string(folder.join("run.toml"))
        && let Ok(t) = toml::from_str::<toml::Value>(&text)
        && let Some(l) = t.get("lyapunov")
    {
        let v = |k: &str| l.get(k).and_then(toml::Value::as_float);
        return Some((v("lambda1")?, v("lambda1_stderr")?));
    }
    let mut rd = csv::Reader::from_path(folder.join("summary.csv")).ok()?;
    let h = rd.headers().ok()?.clone();
    let col = |n: &str| h.iter().position(|c| c == n);
    let (cp, cl, cs) = (col("param")?, col("lambda1")?, col("lambda1_stderr")?);
    let mut best: Option<(f64, f64, f64)> = None;
    for r in rd.records().flatten() {
        let num = |i: usize| r.get(i).and_then(|x| x.parse::<f64>().ok());
        let (Some(w), Some(l), Some(se)) = (num(cp), num(cl), num(cs)) else {
            continue;
        };
        if l.is_finite() && best.is_none_or(|b| (w - omega).abs() < (b.0 - omega).abs()) {
            best = Some((w, l, se));
        }
    }
    best.map(|(_, l, se)| (l, se))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn printed_digits() {
        assert!(matches_printed(3.404289, "3.4043"));
        assert!(!matches_printed(3.40424, "3.4043"));
        assert!(matches_printed(0.01066, "0.01"));
        assert!(!matches_printed(0.0227, "0.0228"));
        assert!(matches_printed(0.02275, "0.0228"));
        assert!(matches_printed(-0.406437, "-0.4064"));
        assert!(!matches_printed(0.406437, "-0.4064"));
        assert!(matches_printed(0.0895, "0.09"));
        assert!(matches_printed(3.0, "3"));
        assert!(matches_printed(-5.7e-4, "-5.7e-4"));
        assert!(!matches_printed(-5.8e-4, "-5.7e-4"));
    }

    #[test]
    fn numbers_for_the_report() {
        assert_eq!(fmt_num(3.0), "3");
        assert_eq!(fmt_num(3.404289215797731), "3.40429");
        assert_eq!(fmt_num(0.02269948807858493), "0.0226995");
        assert_eq!(fmt_num(-0.00057), "-0.00057");
        assert_eq!(fmt_num(4e-15), "4.00000e-15");
    }

    fn source(file: &str, column: &str, reduce: Reduce) -> Source {
        Source {
            item: None,
            file: file.into(),
            key: None,
            filter: BTreeMap::new(),
            column: Some(column.into()),
            reduce,
        }
    }

    fn sweep_point(omega: f64, direction: &str, amplitude: f64) -> SweepAmplitude {
        SweepAmplitude {
            omega,
            direction: direction.into(),
            amplitude,
            period: Some(1),
            ok: true,
        }
    }

    /// A bent resonance curve as continuation traces it: the lower stable branch from Ω = 0.5
    /// to a fold at 0.9, the unstable middle branch back to a fold at 0.8, the upper stable
    /// branch on to 1.0 (amplitudes linear in Ω on each part).
    fn bent_branch() -> Vec<BranchAmplitude> {
        let mut b = Vec::new();
        let mut push = |omega: f64, amplitude: f64, stable: bool| {
            b.push(BranchAmplitude {
                branch: "0".into(),
                omega,
                amplitude,
                stable: Some(stable),
            })
        };
        for i in 0..=4 {
            let w = 0.5 + 0.1 * f64::from(i); // 0.5 .. 0.9, amplitude 0.1 .. 0.5
            push(w, w - 0.4, true);
        }
        push(0.85, 0.8, false);
        push(0.8, 1.2, true);
        for i in 1..=2 {
            let w = 0.8 + 0.1 * f64::from(i); // upper branch: 1.2 -> 2.0 at 1.0
            push(w, 1.2 + 4.0 * (w - 0.8), true);
        }
        b
    }

    #[test]
    fn sweep_points_are_compared_with_the_stable_branch_they_lie_on() {
        let b = bent_branch();
        // Between the folds two stable solutions coexist: a forward sweep on the lower one,
        // a backward sweep on the upper one; each is compared with its own.
        let sweep = vec![
            sweep_point(0.55, "forward", 0.15 * 1.001),
            sweep_point(0.85, "forward", 0.45),
            sweep_point(0.85, "backward", 1.4 * 0.99),
            sweep_point(1.0, "backward", 2.0),
        ];
        let c = compare_amplitudes(&sweep, &b);
        assert_eq!(c.compared, 4);
        assert!(c.unmatched.is_empty(), "{c:?}");
        let w = c.worst.clone().unwrap();
        assert_eq!((w.omega, w.direction.as_str()), (0.85, "backward"));
        assert!(
            (w.hbm - 1.4).abs() < 1e-12 && (w.relative - 0.01).abs() < 1e-9,
            "{w:?}"
        );
        assert!(c.agrees(0.02));
        assert!(!c.agrees(0.005));
        // On the unstable middle solution (amplitude 0.8 at 0.85): the nearest stable
        // amplitude there, 0.5 (the stable end of the step to the unstable point), is 0.3
        // away, so it disagrees.
        let c = compare_amplitudes(&[sweep_point(0.85, "forward", 0.8)], &b);
        assert!(c.worst.unwrap().relative > 0.3);
        // A point beyond the branches, a failed point and a period-2 point are not compared,
        // and an agreement needs every point.
        let mut p2 = sweep_point(0.6, "forward", 0.2);
        p2.period = Some(2);
        let mut failed = sweep_point(0.7, "forward", f64::NAN);
        failed.ok = false;
        failed.period = None;
        let c = compare_amplitudes(&[sweep_point(1.2, "forward", 2.8), p2, failed], &b);
        assert_eq!(c.compared, 0);
        let why: Vec<&str> = c.unmatched.iter().map(|u| u.2).collect();
        assert_eq!(
            why,
            [
                "no stable HBM branch at this Omega",
                "not period 1",
                "failed"
            ]
        );
        assert!(!c.agrees(1.0));
        // Segments never join two branches: a gap between branches is no branch.
        let mut split = b.clone();
        for q in split.iter_mut().skip(8) {
            q.branch = "1".into();
        }
        let c = compare_amplitudes(&[sweep_point(0.95, "backward", 1.8)], &split);
        assert_eq!(c.unmatched.len(), 1, "{c:?}");
    }

    /// The report row: read from the runs' files, with the verdict of the tolerance.
    #[test]
    fn agreement_row_reads_the_runs_and_can_fail() {
        let dir = tempfile::tempdir().unwrap();
        let (sw, hb) = (dir.path().join("sw"), dir.path().join("hb"));
        std::fs::create_dir_all(&sw).unwrap();
        std::fs::create_dir_all(&hb).unwrap();
        let mut branch = String::from("forcing,point,omega,amplitude,stable,branch\n");
        for (i, q) in bent_branch().iter().enumerate() {
            branch.push_str(&format!(
                "0.03,{i},{},{},{},0\n",
                q.omega,
                q.amplitude,
                q.stable.unwrap()
            ));
            // Another forcing level far away, which must not be used.
            branch.push_str(&format!("0.01,{i},{},9.0,true,0\n", q.omega));
        }
        std::fs::write(hb.join("branch.csv"), branch).unwrap();
        let summary = |a: f64| {
            format!(
                "param,direction,period,amplitude,status\n0.6,forward,1,0.2,ok\n\
                 0.9,backward,1,{a},ok\n"
            )
        };
        let agreement = Agreement {
            item: "sw".into(),
            hbm: "hb".into(),
            forcing: 0.03,
            what: "w".into(),
            printed: "agree".into(),
            tolerance: 0.02,
            erratum: None,
            note: None,
        };
        std::fs::write(sw.join("summary.csv"), summary(1.61)).unwrap();
        let row = agreement_row(&agreement, dir.path());
        assert_eq!(row.verdict, Verdict::Reproduced, "{row:?}");
        assert!(row.difference.contains("over 2 points"), "{row:?}");
        std::fs::write(sw.join("summary.csv"), summary(1.7)).unwrap();
        let row = agreement_row(&agreement, dir.path());
        assert_eq!(row.verdict, Verdict::NotReproduced, "{row:?}");
        assert!(row.computed.contains("Ω = 0.9"), "{row:?}");
        assert!(row.difference.ends_with("does not hold"), "{row:?}");
        let mut other = agreement.clone();
        other.forcing = 0.02;
        let row = agreement_row(&other, dir.path());
        assert!(row.difference.contains("no row with forcing"), "{row:?}");
    }

    #[test]
    fn csv_queries() {
        let text = "param,period,amplitude\n0.5,1,2.0\n0.6,2,3.5\n0.7,1,1.0\n0.8,0,4.0\n";
        let mut s = source("s.csv", "amplitude", Reduce::Max);
        assert_eq!(read_csv(text, &s), Ok(Value::Num(4.0)));
        s.reduce = Reduce::Min;
        assert_eq!(read_csv(text, &s), Ok(Value::Num(1.0)));
        s.filter.insert("period".into(), "1".into());
        s.reduce = Reduce::Count;
        assert_eq!(read_csv(text, &s), Ok(Value::Num(2.0)));
        let d = source("s.csv", "period", Reduce::Distinct);
        assert_eq!(read_csv(text, &d), Ok(Value::Text("0, 1, 2".into())));
        let mut f = source("s.csv", "amplitude", Reduce::First);
        f.filter.insert("param".into(), "0.60".into());
        assert_eq!(read_csv(text, &f), Ok(Value::Num(3.5)));
        f.filter.insert("param".into(), "0.9".into());
        assert!(read_csv(text, &f).is_err());
        let bad = source("s.csv", "nope", Reduce::First);
        assert!(read_csv(text, &bad).unwrap_err().contains("nope"));
    }
}
