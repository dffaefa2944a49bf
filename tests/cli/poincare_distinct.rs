//! `[output] poincare = "distinct"` (issue 16): a sweep's `poincare.csv` with one row per
//! distinct Poincaré point of each periodic point and a `multiplicity` column. Its rows are the
//! `"all"` table's rows (the same bytes) of each point's last cycle, the multiplicities add up
//! to the recorded periods, and the table survives `--resume` and `--shard` + `merge` byte for
//! byte, as the default one does.

use crate::common::stderr;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

const RECORD: usize = 40;

/// Fig 6(b)'s model over a grid with period-1, -2, -3 and non-periodic points.
fn config(poincare: &str) -> String {
    format!(
        r#"title = "distinct Poincare points"
[duffing]
gamma = 0.05
alpha1 = 0.1
alpha2 = 0.5
delta = 0.01
F = 0.5
[integrator]
method = "rk4"
steps_per_period = 200
[sweep]
parameter = "omega"
range = [0.2, 2.0]
points = 96
mode = "independent"
transient_periods = 300
record_periods = {RECORD}
p_max = 16
tolerance = 1e-6
[output]
figures = []
{poincare}
"#
    )
}

fn yawdyn() -> Command {
    let mut c = crate::common::yawdyn_process();
    c.stdin(Stdio::null());
    c
}

struct Case {
    _tmp: tempfile::TempDir,
    root: PathBuf,
}

impl Case {
    fn new() -> Self {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path().to_path_buf();
        std::fs::write(root.join("all.toml"), config("")).unwrap();
        std::fs::write(
            root.join("distinct.toml"),
            config(r#"poincare = "distinct""#),
        )
        .unwrap();
        Self { _tmp: tmp, root }
    }

    fn sweep(&self, cfg: &str, out: &str, threads: usize, extra: &[&str]) -> (PathBuf, Output) {
        let d = self.root.join(out);
        let o = yawdyn()
            .arg("sweep")
            .arg(self.root.join(cfg))
            .arg("--out")
            .arg(&d)
            .arg("--quiet")
            .args(extra)
            .env("RAYON_NUM_THREADS", threads.to_string())
            .output()
            .unwrap();
        (d, o)
    }

    fn ok(&self, cfg: &str, out: &str, threads: usize, extra: &[&str]) -> PathBuf {
        let (d, o) = self.sweep(cfg, out, threads, extra);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        d
    }
}

fn read(d: &Path, f: &str) -> String {
    std::fs::read_to_string(d.join(f)).unwrap()
}

/// `period` of each point of `summary.csv`, by `param` text.
fn periods(d: &Path) -> BTreeMap<String, usize> {
    read(d, "summary.csv")
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].to_string(), f[2].parse().unwrap())
        })
        .collect()
}

#[test]
fn distinct_rows_are_the_last_cycle_of_the_full_table_with_their_multiplicities() {
    let case = Case::new();
    let all = case.ok("all.toml", "all", 2, &[]);
    let one = case.ok("distinct.toml", "distinct-1", 1, &[]);
    let two = case.ok("distinct.toml", "distinct-2", 2, &[]);
    let table = read(&one, "poincare.csv");
    assert_eq!(table, read(&two, "poincare.csv"), "thread counts agree");
    assert_eq!(read(&all, "summary.csv"), read(&one, "summary.csv"));

    let mut lines = table.lines();
    assert_eq!(
        lines.next(),
        Some("param,direction,n,t,y,ydot,multiplicity")
    );
    // The full table's rows, by point, in order.
    let mut full: BTreeMap<String, Vec<String>> = BTreeMap::new();
    for l in read(&all, "poincare.csv").lines().skip(1) {
        let param = l.split(',').next().unwrap().to_string();
        full.entry(param).or_default().push(l.to_string());
    }
    let mut distinct: BTreeMap<String, Vec<(String, u64)>> = BTreeMap::new();
    for l in lines {
        let (row, m) = l.rsplit_once(',').unwrap();
        let param = row.split(',').next().unwrap().to_string();
        distinct
            .entry(param)
            .or_default()
            .push((row.to_string(), m.parse().unwrap()));
    }
    let periods = periods(&one);
    let mut kinds = std::collections::BTreeSet::new();
    assert_eq!(distinct.len(), periods.len());
    for (param, rows) in &distinct {
        let p = periods[param];
        kinds.insert(p);
        let f = &full[param];
        assert_eq!(f.len(), RECORD);
        let keep = if p == 0 { RECORD } else { p };
        assert_eq!(rows.len(), keep, "Ω = {param}, period {p}");
        // The last `keep` rows of the full table, byte for byte.
        for (k, (row, m)) in rows.iter().enumerate() {
            let i = RECORD - keep + k;
            assert_eq!(row, &f[i], "Ω = {param}");
            let want = if p == 0 {
                1
            } else {
                (0..RECORD).filter(|j| j % p == i % p).count() as u64
            };
            assert_eq!(*m, want, "Ω = {param}, row {k}");
        }
        let total: u64 = rows.iter().map(|(_, m)| m).sum();
        assert_eq!(total, RECORD as u64);
    }
    for p in [0, 1, 2, 3] {
        assert!(kinds.contains(&p), "the grid has period {p}: {kinds:?}");
    }
    // run.toml counts the Poincaré points computed, in both layouts.
    let count = |d: &Path| {
        let t: toml::Table = read(d, "run.toml").parse().unwrap();
        t["totals"]["poincare_points"].as_integer().unwrap()
    };
    assert_eq!(count(&one), count(&all));
    assert_eq!(count(&one), (RECORD * periods.len()) as i64);
}

#[test]
fn distinct_tables_survive_resume_and_merge_byte_for_byte() {
    let case = Case::new();
    let reference = case.ok("distinct.toml", "reference", 1, &[]);
    let want = read(&reference, "poincare.csv");

    // Shards merged.
    let shards: Vec<PathBuf> = (1..=3)
        .map(|k| {
            let spec = format!("{k}/3");
            case.ok(
                "distinct.toml",
                &format!("shard-{k}"),
                1 + k % 2,
                &["--shard", &spec],
            )
        })
        .collect();
    let merged = case.root.join("merged");
    let o = yawdyn()
        .arg("merge")
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(read(&merged, "poincare.csv"), want);
    assert_eq!(
        read(&merged, "summary.csv"),
        read(&reference, "summary.csv")
    );
    // A shard's own table has the distinct layout too.
    assert!(
        read(&shards[0], "poincare.csv").starts_with("param,direction,n,t,y,ydot,multiplicity\n")
    );

    // An interrupted run (a write fault after 30 points, debug builds) resumed.
    if cfg!(debug_assertions) {
        let d = case.root.join("resumed");
        let o = yawdyn()
            .arg("sweep")
            .arg(case.root.join("distinct.toml"))
            .arg("--out")
            .arg(&d)
            .arg("--quiet")
            .env("RAYON_NUM_THREADS", "2")
            .env("YAWDYN_FAULT_WRITE_AFTER", "30")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
        let partial = d
            .join(".yawdyn-run")
            .join("stage")
            .join("poincare.csv.partial");
        let text = std::fs::read_to_string(&partial).unwrap();
        assert!(text.starts_with("param,direction,n,t,y,ydot,multiplicity\n"));
        let (_, o) = case.sweep("distinct.toml", "resumed", 1, &["--resume"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert_eq!(read(&d, "poincare.csv"), want);
        assert_eq!(read(&d, "summary.csv"), read(&reference, "summary.csv"));
    }
}

#[test]
fn an_unknown_layout_is_refused_with_the_key_and_the_choices() {
    let case = Case::new();
    std::fs::write(case.root.join("bad.toml"), config(r#"poincare = "unique""#)).unwrap();
    let (d, o) = case.sweep("bad.toml", "bad", 1, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("poincare") && e.contains("distinct") && e.contains("bad.toml"),
        "{e}"
    );
    assert!(!d.join("poincare.csv").exists());
}
