//! `yawdyn reproduce` and `yawdyn params --sea-states`: every section of the report, the
//! verdict of every named claim, Table 3, byte-identical reports, bad input.

use std::path::Path;

use crate::common::repo;
use crate::common::yawdyn;
fn manifest() -> String {
    repo("configs/reproduce.toml").to_str().unwrap().to_string()
}

/// Runs `reproduce --manifest <shipped> --out DIR ARGS` and returns report.md.
fn reproduce(dir: &Path, args: &[&str]) -> String {
    let out = yawdyn()
        .args(["reproduce", "--quiet", "--manifest", &manifest(), "--out"])
        .arg(dir)
        .args(args)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(dir.join("report.md")).unwrap()
}

/// The report row of `run` whose second cell is `second` (a check's quantity or a claim's Ω).
fn row<'a>(report: &'a str, run: &str, second: &str) -> &'a str {
    let start = format!("| {run} | {second} |");
    report
        .lines()
        .find(|l| l.starts_with(&start))
        .unwrap_or_else(|| panic!("no row `{start}` in\n{report}"))
}

/// The verdict cell of a row (checks: 6th cell; claims: 7th).
fn verdict(row: &str, claim: bool) -> &str {
    let cells: Vec<&str> = row.split(" | ").collect();
    cells[if claim { 7 } else { 5 }].trim()
}

const SECTIONS: [&str; 10] = [
    "## Table 2",
    "## Table 3",
    "## Fig 2",
    "## Fig 3",
    "## Fig 4",
    "## Fig 5",
    "## Fig 6",
    "## Fig 7",
    "## Figs 8-10",
    "## Fig 11",
];

#[test]
fn quick_report_has_every_section_figure_and_record() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("rep");
    let md = reproduce(&dir, &["--quick"]);
    for s in SECTIONS {
        assert!(md.contains(s), "{s} missing");
    }
    let html = std::fs::read_to_string(dir.join("report.html")).unwrap();
    for s in SECTIONS {
        let s = s.trim_start_matches("## ");
        assert!(html.contains(&format!(">{s}")), "{s} missing in html");
    }
    // Self-contained: every figure a data URI, no file reference.
    assert!(html.matches("src=\"data:image/png;base64,").count() >= 15);
    assert!(!html.contains("src=\"fig"));
    for item in [
        "table2",
        "table3",
        "fig2",
        "fig3",
        "fig4a",
        "fig4b",
        "fig5a",
        "fig5bcd",
        "fig6a",
        "fig6b",
        "fig6a-caption",
        "fig6b-caption",
        "fig7-0.86",
        "fig7-1.2",
        "fig8-0.3255",
        "fig8-0.633",
        "fig8-1.1",
        "fig8-1.8",
        "fig11a",
        "fig11b",
    ] {
        assert!(dir.join(item).is_dir(), "{item}/ missing");
    }
    assert!(dir.join("fig6b/summary.csv").is_file());
    // Fig 3(a): both forcings' sweeps (forward and backward, 21 points each in --quick) over
    // the HBM curves.
    let overlay = std::fs::read_to_string(dir.join("fig3/overlay_summary.csv")).unwrap();
    assert_eq!(overlay.lines().count(), 1 + 2 * 2 * 21);
    assert_eq!(overlay.matches("param,").count(), 1);
    let hbm_run = std::fs::read_to_string(dir.join("fig3/run.toml")).unwrap();
    assert!(hbm_run.contains("overlay_summary.csv"), "{hbm_run}");
    assert!(dir.join("fig6b/run.toml").is_file());
    let run: toml::Table = std::fs::read_to_string(dir.join("run.toml"))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(run["producer"]["command"].as_str(), Some("reproduce"));
    assert_eq!(run["resolved"]["quick"].as_bool(), Some(true));
    let v = &run["verdicts"];
    let n = |k: &str| v[k].as_integer().unwrap();
    assert_eq!(
        n("rows"),
        n("reproduced") + n("after_erratum") + n("not_reproduced")
    );
    // The item's own record names the item's overrides.
    let cap = std::fs::read_to_string(dir.join("fig6b-caption/run.toml")).unwrap();
    assert!(cap.contains("duffing.alpha2=0.7"), "{cap}");
    // Fig 3(a)'s agreement rows: the --quick sweeps keep the full transient, so every point is
    // decided (period 1) and lies on a stable HBM branch.
    for (run, f) in [
        ("fig3-sweep-smooth", "0.0143"),
        ("fig3-sweep-slight", "0.0358"),
    ] {
        let what = format!("time integration against the stable HBM branch, F = {f}");
        let r = row(&md, run, &what);
        assert_eq!(verdict(r, false), "reproduced", "{r}");
        assert!(r.contains("over 42 points"), "{r}");
    }
    // Every row of the claims of Fig 6 is there, with a verdict.
    for (run, omega) in [
        ("fig6a", "0.86"),
        ("fig6a", "1.2"),
        ("fig6b", "0.3255"),
        ("fig6b", "0.633"),
        ("fig6b", "1.1"),
        ("fig6b", "1.8"),
        ("fig6b-caption", "0.633"),
    ] {
        let r = row(&md, run, omega);
        assert!(verdict(r, true).contains("reproduced"), "{r}");
    }
}

/// Every named claim of Figs 6 and 11 (period n or chaos at a named Ω, the counts of the
/// bifurcation diagrams) with its verdict in the full (not `--quick`) runs: what the shipped
/// configs compute, including the claims the paper's figures do not bear out (from rest at the
/// grid Ω nearest 0.3255 Fig 6(b) is on a period-3 orbit, at 1.0991 not yet periodic; the
/// caption's α2 = 0.7 gives period 1 at every named Ω but 1.8). Figs 7-10's claims:
/// [`named_claims_of_figs_5_7_8_to_10`].
#[test]
fn named_claims_of_figs_6_and_11_have_their_verdicts() {
    let tmp = tempfile::tempdir().unwrap();
    let md = reproduce(tmp.path(), &["--only", "fig6,fig11"]);
    let ok = "reproduced";
    let e15 = "reproduced after erratum 15";
    let no = "not reproduced";
    for (run, omega, v) in [
        ("fig6a", "0.86", e15),
        ("fig6a", "1.2", no),
        ("fig6b", "0.3255", no),
        ("fig6b", "0.633", e15),
        ("fig6b", "1.1", no),
        ("fig6b", "1.8", e15),
        ("fig6a-caption", "0.86", no),
        ("fig6a-caption", "1.2", no),
        ("fig6b-caption", "0.3255", no),
        ("fig6b-caption", "0.633", no),
        ("fig6b-caption", "1.1", no),
        ("fig6b-caption", "1.8", ok),
    ] {
        let r = row(&md, run, omega);
        assert_eq!(verdict(r, true), v, "{r}");
    }
    for (run, quantity, v) in [
        ("fig6a", "period-2 points, F = 0.2", e15),
        ("fig6a", "period-3 points, F = 0.2", no),
        ("fig6b", "chaotic Omega (lambda1 > 0), F = 0.5", e15),
        ("fig6b", "period-3 points, F = 0.5", e15),
        (
            "fig6b-caption",
            "chaotic Omega (lambda1 > 0), F = 0.5, alpha2 = 0.7",
            ok,
        ),
        ("fig11a", "chaotic Omega (lambda1 > 0), (a)", ok),
        ("fig11b", "Omega with no period up to 16, (b)", ok),
        (
            "fig11b",
            "Omega with no period up to 16, (b) against (a)",
            no,
        ),
    ] {
        let r = row(&md, run, quantity);
        assert_eq!(verdict(r, false), v, "{r}");
    }
}

#[test]
fn table_verdicts() {
    let tmp = tempfile::tempdir().unwrap();
    let md = reproduce(tmp.path(), &["--only", "table2,table3,fig2,fig3,fig4"]);
    for (run, q, v) in [
        ("table2", "T1", "reproduced"),
        ("table2", "T2", "reproduced"),
        ("table2", "T3", "reproduced"),
        ("table2", "K", "reproduced"),
        ("table2", "gamma", "reproduced after erratum 11"),
        // Eq 17 prints alpha1 = 1/a11: the number needs no erratum.
        ("table2", "alpha1", "reproduced"),
        ("table2", "alpha2", "reproduced after erratum 11"),
        ("table2", "Delta", "reproduced"),
        ("table2", "F / f", "reproduced after erratum 9"),
        ("table3", "calm, F at 0.1 m", "reproduced after erratum 10"),
        (
            "table3",
            "very high, F at 14 m",
            "reproduced after erratum 10",
        ),
        // Table 3 has no phenomenal row: the text's claim that F = 0.6 is phenomenal.
        (
            "table3",
            "phenomenal band (above 14 m) starts below Fig 11(b)'s F = 0.6",
            "reproduced after erratum 10",
        ),
        ("fig2", "a", "not reproduced"),
        ("fig2", "b", "not reproduced"),
        ("fig2", "c", "not reproduced"),
        ("fig2", "d", "not reproduced"),
        ("fig3", "folds, F = 0.0358", "reproduced"),
        // Fig 3(a): every sweep point on a stable HBM branch within 2 % (computed from the
        // runs' files: src/reproduce's unit tests show the same row failing).
        (
            "fig3-sweep-smooth",
            "time integration against the stable HBM branch, F = 0.0143",
            "reproduced",
        ),
        (
            "fig3-sweep-slight",
            "time integration against the stable HBM branch, F = 0.0358",
            "reproduced",
        ),
        ("fig4b", "peak amplitude, F = 0.2", "reproduced"),
        ("fig4b", "peak amplitude, F = 0.08", "reproduced"),
    ] {
        assert_eq!(verdict(row(&md, run, q), false), v, "{run} {q}");
    }
    // The errata the rows depend on are quoted.
    assert!(md.contains("> **Erratum 9.**"));
    assert!(md.contains("> **Erratum 7.**"));
    // Only the selected sections.
    assert!(!md.contains("## Fig 6"));
}

/// Figs 5(b)-(d), 7, 8-10: the period the paper names at each Ω, from the shipped simulate
/// configs (not reduced by --quick).
#[test]
fn named_claims_of_figs_5_7_8_to_10() {
    let tmp = tempfile::tempdir().unwrap();
    let md = reproduce(tmp.path(), &["--only", "fig5bcd,fig7,fig8-10"]);
    for (run, omega, computed) in [
        ("fig5bcd", "0.85", "period 1"),
        ("fig7-0.86", "0.86", "period 2"),
        ("fig7-1.2", "1.2", "period 3"),
        ("fig8-0.3255", "0.3255", "not periodic up to 16"),
        ("fig8-0.633", "0.633", "period 3"),
        ("fig8-1.1", "1.1", "period 2"),
        ("fig8-1.8", "1.8", "period 1"),
    ] {
        let r = row(&md, run, omega);
        assert_eq!(verdict(r, true), "reproduced", "{r}");
        assert!(r.contains(computed), "{r}");
    }
    // Period 3: three Poincare points listed.
    let r = row(&md, "fig8-0.633", "0.633");
    assert_eq!(r.matches('(').count(), 3, "{r}");
}

#[test]
fn report_is_byte_identical_across_runs_and_threads() {
    let tmp = tempfile::tempdir().unwrap();
    let only = ["--only", "table2,fig3,fig8-1.8,fig11a", "--quick"];
    let a = tmp.path().join("a");
    let b = tmp.path().join("b");
    reproduce(&a, &only);
    let out = yawdyn()
        .env("RAYON_NUM_THREADS", "1")
        .args(["reproduce", "--quiet", "--manifest", &manifest(), "--out"])
        .arg(&b)
        .args(only)
        .output()
        .unwrap();
    assert!(out.status.success());
    for f in [
        "report.md",
        "report.html",
        "fig11a/summary.csv",
        "fig11a/bifurcation.png",
    ] {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f}"
        );
    }
}

/// `reproduce --manifest MANIFEST --out DIR`.
fn with_manifest(manifest: &Path, dir: &Path) -> std::process::Output {
    yawdyn()
        .args(["reproduce", "--manifest"])
        .arg(manifest)
        .arg("--out")
        .arg(dir)
        .output()
        .unwrap()
}

#[test]
fn bad_input_exits_2_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("never");
    let out = yawdyn()
        .args([
            "reproduce",
            "--manifest",
            &manifest(),
            "--only",
            "fig6b,nope",
        ])
        .arg("--out")
        .arg(&dir)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("unknown name `nope`") && err.contains("table2"),
        "{err}"
    );
    assert!(!dir.exists());

    let file = tmp.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let out = yawdyn()
        .args(["reproduce", "--manifest", &manifest(), "--out"])
        .arg(&file)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&file).unwrap(), "x");

    // A manifest error names the file, line and column.
    let bad = tmp.path().join("bad.toml");
    std::fs::write(
        &bad,
        "title = \"t\"\n[[section]]\nname = \"x\"\ntitel = 1\n",
    )
    .unwrap();
    let out = with_manifest(&bad, &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("bad.toml:"), "{err}");
    assert!(!dir.exists());

    // A check against an item that does not exist.
    let text = std::fs::read_to_string(manifest())
        .unwrap()
        .replace("item = \"fig4a\", file", "item = \"fig4c\", file");
    // (validated before the configs are looked up, so the copy may live anywhere)
    let bad = tmp.path().join("bad-ref.toml");
    std::fs::write(&bad, text).unwrap();
    let out = with_manifest(&bad, &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no item `fig4c`"));
    assert!(!dir.exists());

    // An overlay that is not a sweep.
    let text = std::fs::read_to_string(manifest())
        .unwrap()
        .replace("overlay = [\"fig3-sweep-smooth\"", "overlay = [\"fig4a\"");
    let bad = tmp.path().join("bad-overlay.toml");
    std::fs::write(&bad, text).unwrap();
    let out = with_manifest(&bad, &dir);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("`fig4a` is not a sweep item"));
    assert!(!dir.exists());

    // An agreement whose run is not a sweep.
    let text = std::fs::read_to_string(manifest()).unwrap().replace(
        "item = \"fig3-sweep-smooth\"\nhbm = \"fig3\"",
        "item = \"fig4a\"\nhbm = \"fig3\"",
    );
    let bad = tmp.path().join("bad-agreement.toml");
    std::fs::write(&bad, text).unwrap();
    let out = with_manifest(&bad, &dir);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("`item` must name a sweep run"), "{err}");
    assert!(!dir.exists());
}

/// Table 3 of the paper: the F column at each band's upper edge, printed to two significant
/// digits, is F/f · H/2 for the paper's ship (ERRATA 10).
#[test]
fn sea_states_match_table3() {
    let out = yawdyn()
        .args([
            "params",
            repo("configs/paper/table2.toml").to_str().unwrap(),
            "--sea-states",
            "--csv",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let mut r = csv::Reader::from_reader(&out.stdout[..]);
    let h = r.headers().unwrap().clone();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    // As printed: the computed F rounds to each at its printed number of decimals.
    let printed = [
        ("calm", "0.0036"),
        ("smooth", "0.018"),
        ("slight", "0.045"),
        ("moderate", "0.09"),
        ("rough", "0.14"),
        ("very-rough", "0.21"),
        ("high", "0.32"),
        ("very-high", "0.5"),
    ];
    let rows: Vec<csv::StringRecord> = r.records().map(Result::unwrap).collect();
    assert_eq!(rows.len(), 9);
    for (rec, (name, p)) in rows.iter().zip(printed) {
        assert_eq!(&rec[col("band")], name);
        let f: f64 = rec[col("F_max")].parse().unwrap();
        let decimals = p.len() - 2;
        assert_eq!(format!("{f:.decimals$}"), p, "{name}: {f}");
        let h_max: f64 = rec[col("height_max_m")].parse().unwrap();
        let f_max: f64 = rec[col("f_max_m")].parse().unwrap();
        assert_eq!(f_max, h_max / 2.0);
    }
    // Fig 3's two forcing levels are the smooth and slight representative heights.
    let rep = |i: usize| rows[i][col("F_representative")].parse::<f64>().unwrap();
    assert_eq!((rep(1) * 1e4).round() / 1e4, 0.0143);
    assert_eq!((rep(2) * 1e4).round() / 1e4, 0.0358);
    assert_eq!(&rows[8][col("F_max")], "");

    // Text, and the CSV file with --out.
    let tmp = tempfile::tempdir().unwrap();
    let out = yawdyn()
        .args([
            "params",
            repo("configs/paper/table2.toml").to_str().unwrap(),
            "--sea-states",
            "--out",
        ])
        .arg(tmp.path())
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("very-rough") && text.contains("above 14.00"),
        "{text}"
    );
    let file = std::fs::read_to_string(tmp.path().join("sea_states.csv")).unwrap();
    assert!(file.starts_with("band,wmo_code,height_min_m"));

    // A config with Eq 17's parameters has no F/f; --out without --sea-states is misuse.
    for args in [
        vec![repo("configs/paper/fig6b.toml"), "--sea-states".into()],
        vec![
            repo("configs/paper/table2.toml"),
            "--out".into(),
            tmp.path().into(),
        ],
    ] {
        let out = yawdyn().arg("params").args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
    }
}

/// src/reproduce reads output files, never configs (the run layer does).
#[test]
fn reproduce_module_does_not_import_config_or_run() {
    let dir = repo("src/reproduce");
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let text = std::fs::read_to_string(&p).unwrap();
        for line in text.lines() {
            let code = line.trim_start();
            if code.starts_with("//") {
                continue;
            }
            assert!(
                !code.contains("crate::config") && !code.contains("crate::run"),
                "{}: {line}",
                p.display()
            );
        }
    }
}
