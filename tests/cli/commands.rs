//! The `yawdyn` binary as a user meets it: shipped configs, outputs, bad input.

use std::path::Path;

use crate::common::repo;
use crate::common::yawdyn;
fn json(args: &[&str]) -> serde_json::Value {
    let out = yawdyn().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap()
}

fn round4(v: &serde_json::Value) -> f64 {
    (v.as_f64().unwrap() * 1e4).round() / 1e4
}

#[test]
fn params_of_the_paper_ship_file_print_table2() {
    let v = json(&[
        "params",
        repo("configs/ships/container-paper.toml").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(round4(&v["nomoto"]["T1"]), 3.4043);
    assert_eq!(round4(&v["nomoto"]["T2"]), 0.1544);
    assert_eq!(round4(&v["nomoto"]["T3"]), -0.4064);
    assert_eq!(round4(&v["nomoto"]["K"]), 3.5728);
    assert_eq!(round4(&v["duffing"]["alpha1"]), 0.6457);
    assert_eq!(round4(&v["duffing"]["alpha2"]), 0.0716);
    assert_eq!(round4(&v["duffing"]["delta"]), 0.0107);
    let g = v["duffing"]["gamma"].as_f64().unwrap();
    assert!((g / 0.0228 - 1.0).abs() < 0.005, "gamma = {g}");
    for k in [
        "a11", "a12", "a13", "a14", "a15", "a16", "b11", "b12", "b13",
    ] {
        assert!(v["reduced"].get(k).is_some(), "reduced.{k}");
    }
    for k in [
        "gamma", "alpha1", "alpha2", "delta", "F", "F_per_f", "omega",
    ] {
        assert!(v["duffing"].get(k).is_some(), "duffing.{k}");
    }
}

#[test]
fn params_of_the_run_config_include_the_sea_state_forcing() {
    let v = json(&[
        "params",
        repo("configs/paper/table2.toml").to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(round4(&v["nomoto"]["K"]), 3.5728);
    // Slight sea, H = 1.0 m, f = 0.5: F = 0.0358 (Fig 3, Fig 5).
    let f = v["duffing"]["F"].as_f64().unwrap();
    assert!((f - 0.0358).abs() < 5e-5, "F = {f}");
    let b13 = v["reduced"]["b13"].as_f64().unwrap();
    assert!((b13 - 0.5 * v["reduced"]["b13_per_f"].as_f64().unwrap()).abs() < 1e-15);
}

#[test]
fn corrected_t3_flips_the_sign() {
    let v = json(&[
        "params",
        repo("configs/ships/container-paper.toml").to_str().unwrap(),
        "--json",
        "--corrected-t3",
    ]);
    assert_eq!(round4(&v["nomoto"]["T3"]), 0.4064);
}

#[test]
fn params_text_names_the_equations() {
    let out = yawdyn()
        .args([
            "params",
            repo("configs/paper/table2.toml").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "T1 =    3.4043",
        "K  =    3.5728",
        "Eq 28",
        "alpha1 = 0.645",
        "omega  =",
    ] {
        assert!(s.contains(needle), "missing {needle:?} in\n{s}");
    }
}

#[test]
fn mss_preset_gives_its_own_chain() {
    let v = json(&[
        "params",
        repo("configs/ships/container-mss.toml").to_str().unwrap(),
        "--json",
    ]);
    // Added masses and N_r = -0.00222 change the time constants (no Table 2 for these data).
    let t1 = v["nomoto"]["T1"].as_f64().unwrap();
    assert!(t1 > 0.0 && (t1 - 3.4043).abs() > 0.1, "T1 = {t1}");
}

fn check_files(dir: &Path, names: &[&str]) {
    for n in names {
        let p = dir.join(n);
        let len = std::fs::metadata(&p).map(|m| m.len()).unwrap_or(0);
        assert!(len > 0, "{} missing or empty", p.display());
    }
}

#[test]
fn simulate_fig5_writes_csv_png_and_record() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("fig5");
    yawdyn()
        .args([
            "simulate",
            repo("configs/paper/fig5bcd.toml").to_str().unwrap(),
            "--quiet",
            "--out",
        ])
        .arg(&out)
        .assert()
        .success();
    check_files(
        &out,
        &[
            "timeseries.csv",
            "poincare.csv",
            "spectrum.csv",
            "run.toml",
            "time_history.png",
            "phase_plane.png",
            "spectrum.png",
        ],
    );
    // Period 1: every stroboscopic point is the same.
    let text = std::fs::read_to_string(out.join("poincare.csv")).unwrap();
    let mut rdr = csv::Reader::from_reader(text.as_bytes());
    let iy = rdr
        .headers()
        .unwrap()
        .iter()
        .position(|h| h == "y")
        .unwrap();
    let ys: Vec<f64> = rdr
        .records()
        .map(|r| r.unwrap()[iy].parse().unwrap())
        .collect();
    assert_eq!(ys.len(), 41);
    let spread =
        ys.iter().cloned().fold(f64::MIN, f64::max) - ys.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread < 1e-6, "Poincare spread {spread}");
    let rec = std::fs::read_to_string(out.join("run.toml")).unwrap();
    assert!(rec.contains(env!("CARGO_PKG_VERSION")) && rec.contains("[config]"));
    // Reproducible: a second run gives identical CSV bytes.
    let out2 = tmp.path().join("fig5-again");
    yawdyn()
        .args([
            "simulate",
            repo("configs/paper/fig5bcd.toml").to_str().unwrap(),
            "--quiet",
            "--out",
        ])
        .arg(&out2)
        .assert()
        .success();
    for f in ["timeseries.csv", "poincare.csv", "spectrum.csv"] {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(out2.join(f)).unwrap(),
            "{f}"
        );
    }
    // run.toml too, but for [machine] (wall time, threads).
    assert_eq!(record_without_machine(&out), record_without_machine(&out2));
}

/// `DIR/run.toml` without its `[machine]` table.
fn record_without_machine(dir: &Path) -> toml::Table {
    let mut t: toml::Table = std::fs::read_to_string(dir.join("run.toml"))
        .unwrap()
        .parse()
        .unwrap();
    assert!(t.remove("machine").is_some(), "run.toml has [machine]");
    t
}

#[test]
fn simulate_ship_derived_eq15_agrees_with_eq17() {
    // Eq 15 integrated in the ship's own time and mapped back must match Eq 17.
    let tmp = tempfile::tempdir().unwrap();
    let cfg = |eq: &str| {
        format!(
            "[ship]\nfile = \"{}\"\n[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\na = 1.6\nb = -0.052\nc = 2.7\nd = -0.00057\n\
             [wave]\nsea_state = \"slight\"\n[forcing]\nomega = 0.85\n[integrator]\nmethod = \"dop853\"\nrtol = 1e-11\natol = 1e-11\n\
             [time]\ntransient_periods = 20\nrecord_periods = 5\n[simulate]\nequation = \"{eq}\"\n[output]\npng = false\n",
            repo("configs/ships/container-paper.toml").display()
        )
    };
    let mut ys = Vec::new();
    for eq in ["eq17", "eq15"] {
        let p = tmp.path().join(format!("{eq}.toml"));
        std::fs::write(&p, cfg(eq)).unwrap();
        let out = tmp.path().join(eq);
        yawdyn()
            .arg("simulate")
            .arg(&p)
            .arg("--quiet")
            .arg("--out")
            .arg(&out)
            .assert()
            .success();
        let text = std::fs::read_to_string(out.join("poincare.csv")).unwrap();
        let mut rdr = csv::Reader::from_reader(text.as_bytes());
        let rows: Vec<(f64, f64)> = rdr
            .records()
            .map(|r| {
                let r = r.unwrap();
                (r[2].parse().unwrap(), r[6].parse().unwrap())
            })
            .collect();
        ys.push(rows);
    }
    assert_eq!(ys[0].len(), ys[1].len());
    for (a, b) in ys[0].iter().zip(&ys[1]) {
        assert!((a.0 - b.0).abs() < 1e-7, "y {} vs {}", a.0, b.0);
        assert!((a.1 - b.1).abs() < 1e-7, "r_deg_s {} vs {}", a.1, b.1);
    }
}

/// Bad configs: each gets exit code 2, one clear line naming the problem, and no output.
#[test]
fn bad_configs_are_rejected_with_exit_code_2() {
    let good = "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.5\n\
                [forcing]\nomega = 1.8\n[time]\ntransient_periods = 2\nrecord_periods = 2\n";
    let cases: Vec<(&str, String, &str)> = vec![
        ("malformed", "[duffing\ngamma = 1".into(), "bad.toml:1:"),
        ("misspelled key", good.replace("gamma", "gama"), "unknown field `gama`"),
        ("missing value", good.replace("alpha2 = 0.5\n", ""), "missing field `alpha2`"),
        ("nan", good.replace("F = 0.5", "F = nan"), "key `duffing.F`"),
        ("inf", good.replace("alpha1 = 0.1", "alpha1 = inf"), "key `duffing.alpha1`"),
        ("negative damping", good.replace("gamma = 0.05", "gamma = -0.05"), "must be finite and >= 0"),
        ("negative tolerance", format!("{good}[integrator]\nrtol = -1e-9\n"), "key `integrator.rtol`"),
        ("zero periods", good.replace("record_periods = 2", "record_periods = 0"), "key `time.record_periods`"),
        ("zero steps", format!("{good}[integrator]\nmethod = \"rk4\"\nsteps_per_period = 0\n"), "key `integrator.steps_per_period`"),
        ("negative omega", good.replace("omega = 1.8", "omega = -1.8"), "key `forcing.omega`"),
        ("unknown method", format!("{good}[integrator]\nmethod = \"euler\"\n"), "unknown variant `euler`"),
        ("rk4 with rtol", format!("{good}[integrator]\nmethod = \"rk4\"\nrtol = 1e-6\n"), "not to rk4"),
        ("no model", "[forcing]\nomega = 1.0\n".into(), "needs a model"),
        ("no omega", good.replace("[forcing]\nomega = 1.8\n", ""), "missing `omega`"),
        (
            "unknown sea state",
            "[ship]\nfile = \"SHIP\"\n[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\na = 1.6\nc = 2.7\n[wave]\nsea_state = \"stormy\"\n[forcing]\nomega = 1.0\n".into(),
            "unknown sea state \"stormy\"",
        ),
        (
            "height outside band",
            "[ship]\nfile = \"SHIP\"\n[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\na = 1.6\nc = 2.7\n[wave]\nsea_state = \"slight\"\nwave_height_m = 3.0\n[forcing]\nomega = 1.0\n".into(),
            "outside the band",
        ),
        (
            "missing ship file",
            "[ship]\nfile = \"nowhere.toml\"\n[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\na = 1.6\nc = 2.7\n[wave]\nF = 0.1\n[forcing]\nomega = 1.0\n".into(),
            "cannot read ship file",
        ),
        (
            "complex Nomoto poles",
            "[ship]\nm = 0.00792\nIz = 0.000456\nlength_m = 175.0\nspeed_mps = 15.0\n[ship.coefficients]\nY_v = -0.0116\nY_r = 0.00242\nY_d = -0.002578\nN_v = 0.01\nN_r = -0.00242\nN_d = 0.00126\n[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\na = 1.6\nc = 2.7\n[wave]\nF = 0.1\n[forcing]\nomega = 1.0\n".into(),
            "the Nomoto poles are complex",
        ),
        (
            "misspelled ship coefficient",
            "[ship]\nm = 0.00792\nIz = 0.000456\nlength_m = 175.0\nspeed_mps = 15.0\n[ship.coefficients]\nY_vv = 1.0\n[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\na = 1.6\nc = 2.7\n[wave]\nF = 0.1\n[forcing]\nomega = 1.0\n".into(),
            "unknown field `Y_vv`",
        ),
    ];
    let ship = repo("configs/ships/container-paper.toml");
    for (what, text, needle) in cases {
        let tmp = tempfile::tempdir().unwrap();
        let p = tmp.path().join("bad.toml");
        std::fs::write(&p, text.replace("SHIP", ship.to_str().unwrap())).unwrap();
        let out_dir = tmp.path().join("out");
        let out = yawdyn()
            .arg("simulate")
            .arg(&p)
            .arg("--out")
            .arg(&out_dir)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{what}: {err}");
        assert!(
            err.contains(needle),
            "{what}: expected {needle:?} in {err:?}"
        );
        assert!(
            err.contains("bad.toml") || what == "missing ship file",
            "{what}: no file name in {err:?}"
        );
        assert!(!err.contains("panicked"), "{what}: {err}");
        assert!(!out_dir.exists(), "{what}: output directory was created");
    }
}

#[test]
fn misspelled_key_error_has_line_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("c.toml");
    std::fs::write(
        &p,
        "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpah2 = 0.5\nF = 0.5\n",
    )
    .unwrap();
    let out = yawdyn().arg("simulate").arg(&p).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("c.toml:4:1"), "{err}");
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn range_error_points_at_the_value() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("c.toml");
    std::fs::write(
        &p,
        "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\nF = 0.5\n[integrator]\nrtol = -1.0\n",
    )
    .unwrap();
    let out = yawdyn().arg("simulate").arg(&p).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("c.toml:7:8: key `integrator.rtol`"), "{err}");
}

#[test]
fn diverging_trajectory_is_an_error_not_nan_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let p = tmp.path().join("div.toml");
    // Negative cubic stiffness: the softening oscillator escapes to infinity.
    std::fs::write(
        &p,
        "[duffing]\ngamma = 0.01\nalpha1 = 0.1\nalpha2 = -1.0\nF = 2.0\n[forcing]\nomega = 0.5\n[time]\ntransient_periods = 5\nrecord_periods = 5\n",
    )
    .unwrap();
    let out_dir = tmp.path().join("out");
    let out = yawdyn()
        .arg("simulate")
        .arg(&p)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("diverged at t ="), "{err}");
    assert!(!out_dir.join("timeseries.csv").exists());
}

#[test]
fn unknown_subcommand_and_missing_file() {
    yawdyn().arg("frobnicate").assert().code(2);
    let out = yawdyn()
        .args(["simulate", "no/such/file.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no/such/file.toml"));
}

/// A small Ω sweep of Eq 17 (with `extra` appended).
fn small_sweep(extra: &str) -> String {
    format!(
        "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.5\n\
         [integrator]\nmethod = \"rk4\"\nsteps_per_period = 50\n{extra}\
         [sweep]\nparameter = \"omega\"\nrange = [1.6, 2.0]\npoints = 3\n\
         transient_periods = 20\nrecord_periods = 8\np_max = 4\n"
    )
}

#[test]
fn help_lists_the_exit_codes() {
    let out = yawdyn().arg("--help").output().unwrap();
    assert!(out.status.success());
    let s = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "Exit codes:",
        "0  success",
        "1  the run failed",
        "2  bad input",
    ] {
        assert!(s.contains(needle), "missing {needle:?} in\n{s}");
    }
}

/// Every command refuses an `--out` that is a file, or below a file, with exit code 2 and
/// before any work (a fraction of a second even for the slow configs).
#[test]
fn an_out_that_is_a_file_is_refused_before_any_work() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("a-file");
    std::fs::write(&file, b"keep").unwrap();
    for (cmd, cfg) in [
        ("simulate", "configs/paper/fig5bcd.toml"),
        ("sweep", "configs/paper/fig6b.toml"),
        ("hbm", "configs/paper/fig3.toml"),
        ("turn", "configs/abkowitz/turn-paper.toml"),
        ("trial", "configs/abkowitz/trial-paper.toml"),
        ("compare", "configs/abkowitz/compare-paper.toml"),
    ] {
        for (out, needle) in [
            (file.clone(), "is not a directory"),
            (file.join("below"), "cannot write"),
        ] {
            let t0 = std::time::Instant::now();
            let o = yawdyn()
                .arg(cmd)
                .arg(repo(cfg))
                .arg("--quiet")
                .arg("--out")
                .arg(&out)
                .output()
                .unwrap();
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(
                o.status.code(),
                Some(2),
                "{cmd} --out {}: {err}",
                out.display()
            );
            assert!(err.contains(needle), "{cmd}: {err}");
            assert!(err.contains("a-file"), "{cmd}: names the path: {err}");
            assert!(
                t0.elapsed().as_secs_f64() < 5.0,
                "{cmd}: refused only after {:?}",
                t0.elapsed()
            );
        }
    }
    assert_eq!(std::fs::read(&file).unwrap(), b"keep");
}

/// Two commands on one config write two default folders: `hbm` on a sweep config no longer
/// overwrites the sweep's `run.toml`.
#[test]
fn two_commands_on_one_config_keep_their_own_default_folders() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(tmp.path().join("c.toml"), small_sweep("")).unwrap();
    for cmd in ["sweep", "hbm", "simulate"] {
        let mut c = yawdyn();
        c.current_dir(tmp.path()).args([cmd, "c.toml", "--quiet"]);
        if cmd == "simulate" {
            // The sweep config has no [forcing] omega: simulate refuses it (before any work,
            // leaving no folder behind).
            c.assert().code(2);
            assert!(!tmp.path().join("out/c-simulate").exists());
        } else {
            c.assert().success();
        }
    }
    let record = |d: &str| -> toml::Table {
        std::fs::read_to_string(tmp.path().join("out").join(d).join("run.toml"))
            .unwrap()
            .parse()
            .unwrap()
    };
    assert_eq!(record("c")["producer"]["command"].as_str(), Some("sweep"));
    assert_eq!(record("c-hbm")["producer"]["command"].as_str(), Some("hbm"));
    assert!(tmp.path().join("out/c/summary.csv").exists());
    assert!(tmp.path().join("out/c-hbm/branch.csv").exists());
    assert!(!tmp.path().join("out/c/branch.csv").exists());
}

/// A sweep in which every point fails writes its rows (with the reasons) and exits with 1.
#[test]
fn a_sweep_in_which_every_point_fails_exits_1() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("div.toml");
    std::fs::write(&cfg, small_sweep("divergence_bound = 1e-3\n")).unwrap();
    let out = tmp.path().join("o");
    let o = yawdyn()
        .arg("sweep")
        .arg(&cfg)
        .arg("--quiet")
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("every point of the sweep failed"), "{err}");
    let summary = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 4);
    assert!(
        summary.lines().skip(1).all(|l| l.contains(",diverged,")),
        "{summary}"
    );
    let rec: toml::Table = std::fs::read_to_string(out.join("run.toml"))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(rec["totals"]["diverged"].as_integer(), Some(3));
}

/// The CSV float format: every float field parses back and has a '.' or an exponent (pandas
/// and polars then type the column as float); `summary.csv` of a sweep is no exception.
#[test]
fn csv_floats_always_read_as_floats() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("s.toml");
    std::fs::write(&cfg, small_sweep("")).unwrap();
    let out = tmp.path().join("o");
    yawdyn()
        .arg("sweep")
        .arg(&cfg)
        .args(["--quiet", "--out"])
        .arg(&out)
        .assert()
        .success();
    let text = std::fs::read_to_string(out.join("summary.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    for l in lines {
        for (h, v) in header.iter().zip(l.split(',')) {
            if ["param", "amplitude", "mean"].contains(h) {
                assert!(v.contains(['.', 'e']) || v == "NaN", "{h} = {v}");
                v.parse::<f64>().unwrap();
            }
        }
    }
    // 1.6, 1.8, 2.0 exactly: the grid value, shortest form.
    assert!(text.contains("\n1.6,") && text.contains("\n2.0,"), "{text}");
}

/// `[output] figures` picks the formats; the older `png = false` still means none; an unknown
/// format is a config error naming the key.
#[test]
fn output_figures_choose_png_svg_or_none() {
    let base = "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\nF = 0.5\n[forcing]\n\
                omega = 1.8\n[time]\ntransient_periods = 4\nrecord_periods = 4\n[output]\n";
    let tmp = tempfile::tempdir().unwrap();
    for (name, output, png, svg) in [
        ("svg", "figures = [\"svg\"]\n", false, true),
        (
            "both",
            "figures = [\"png\", \"svg\"]\npng = false\n",
            true,
            true,
        ),
        ("none", "png = false\n", false, false),
        ("empty", "figures = []\n", false, false),
        ("default", "", true, false),
    ] {
        let cfg = tmp.path().join(format!("{name}.toml"));
        std::fs::write(&cfg, format!("{base}{output}")).unwrap();
        let out = tmp.path().join(name);
        yawdyn()
            .arg("simulate")
            .arg(&cfg)
            .args(["--quiet", "--out"])
            .arg(&out)
            .assert()
            .success();
        for stem in ["time_history", "phase_plane", "spectrum", "overview"] {
            assert_eq!(
                out.join(format!("{stem}.png")).exists(),
                png,
                "{name}: {stem}.png"
            );
            assert_eq!(
                out.join(format!("{stem}.svg")).exists(),
                svg,
                "{name}: {stem}.svg"
            );
        }
        if svg {
            let text = std::fs::read_to_string(out.join("overview.svg")).unwrap();
            assert!(text.contains("<text") && text.contains("(a) time history</text>"));
        }
    }
    let cfg = tmp.path().join("jpg.toml");
    std::fs::write(&cfg, format!("{base}figures = [\"jpg\"]\n")).unwrap();
    let o = yawdyn().arg("simulate").arg(&cfg).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("jpg.toml:12:") && err.contains("jpg"), "{err}");
}
