//! The shell around the engine: completions, man pages, `-o`, negative option values,
//! `--version` (issue 17).

use std::path::{Path, PathBuf};

use crate::common::repo;
use crate::common::yawdyn;
/// Every subcommand users run (the completions and the man pages must know them all).
const SUBCOMMANDS: [&str; 13] = [
    "params",
    "simulate",
    "turn",
    "trial",
    "compare",
    "hbm",
    "sweep",
    "map",
    "basins",
    "reproduce",
    "merge",
    "completions",
    "man",
];

fn stdout_of(args: &[&str]) -> String {
    let out = yawdyn().args(args).output().unwrap();
    assert!(
        out.status.success(),
        "yawdyn {args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

#[test]
fn completions_generate_for_every_shell_and_name_every_subcommand() {
    for shell in ["bash", "zsh", "fish", "powershell", "elvish"] {
        let script = stdout_of(&["completions", shell]);
        assert!(script.len() > 1000, "{shell}: {} bytes", script.len());
        for sub in SUBCOMMANDS {
            assert!(script.contains(sub), "{shell} completions lack `{sub}`");
        }
        assert!(script.contains("--out"), "{shell} completions lack --out");
    }
}

#[test]
fn bash_completion_script_is_valid_bash() {
    let script = stdout_of(&["completions", "bash"]);
    let tmp = tempfile::tempdir().unwrap();
    let path = tmp.path().join("yawdyn.bash");
    std::fs::write(&path, &script).unwrap();
    match std::process::Command::new("bash")
        .arg("-n")
        .arg(&path)
        .output()
    {
        Ok(out) => assert!(
            out.status.success(),
            "bash -n: {}",
            String::from_utf8_lossy(&out.stderr)
        ),
        Err(e) => eprintln!("bash not available ({e}); syntax check skipped"),
    }
}

#[test]
fn unknown_shell_is_a_usage_error() {
    let out = yawdyn().args(["completions", "tcsh"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("possible values"));
}

#[test]
fn man_page_on_stdout_lists_the_subcommands() {
    let page = stdout_of(&["man"]);
    assert!(
        page.contains(".TH yawdyn 1"),
        "{}",
        &page[..200.min(page.len())]
    );
    assert!(page.contains(env!("CARGO_PKG_VERSION")));
    for sub in SUBCOMMANDS {
        assert!(page.contains(sub), "yawdyn.1 lacks `{sub}`");
    }
}

#[test]
fn man_pages_into_a_directory_with_short_o() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("man1");
    yawdyn().args(["man", "-o"]).arg(&dir).assert().success();
    let main = std::fs::read_to_string(dir.join("yawdyn.1")).unwrap();
    assert!(main.contains(".TH yawdyn 1"));
    for sub in SUBCOMMANDS {
        let page = std::fs::read_to_string(dir.join(format!("yawdyn-{sub}.1")))
            .unwrap_or_else(|e| panic!("yawdyn-{sub}.1: {e}"));
        assert!(
            page.contains(&format!(".TH yawdyn-{sub} 1")),
            "yawdyn-{sub}.1"
        );
    }
    let sweep = std::fs::read_to_string(dir.join("yawdyn-sweep.1")).unwrap();
    assert!(sweep.contains("\\-o"), "yawdyn-sweep.1 lacks -o");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        SUBCOMMANDS.len() + 1
    );
    // The pages are valid roff: groff renders them without a warning.
    for entry in std::fs::read_dir(&dir).unwrap() {
        let page = entry.unwrap().path();
        let out = std::process::Command::new("groff")
            .args(["-man", "-Tutf8", "-ww", "-z"])
            .arg(&page)
            .output();
        match out {
            Ok(o) => assert!(
                o.status.success() && o.stderr.is_empty(),
                "groff {}: {}",
                page.display(),
                String::from_utf8_lossy(&o.stderr)
            ),
            Err(e) => {
                eprintln!("groff not available ({e}); roff check skipped");
                break;
            }
        }
    }
}

#[test]
fn a_closed_pipe_is_not_an_error() {
    use assert_cmd::cargo::CommandCargoExt;
    use std::io::Read;
    use std::process::Stdio;
    // cargo_bin honours the target runner (qemu-aarch64 in .ci/aarch64).
    let mut child = std::process::Command::cargo_bin("yawdyn")
        .unwrap()
        .args(["completions", "zsh"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take()); // the reader goes away before yawdyn writes
    let mut err = String::new();
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    let status = child.wait().unwrap();
    assert!(err.is_empty(), "{err}");
    assert!(status.success(), "{status:?}");
}

#[test]
fn short_o_is_out_for_a_real_run() {
    let tmp = tempfile::tempdir().unwrap();
    let cfg = tmp.path().join("tiny.toml");
    std::fs::write(
        &cfg,
        "[duffing]\ngamma = 0.1\nalpha1 = 1.0\nalpha2 = 0.5\nF = 0.2\n\
         [forcing]\nomega = 1.2\n\
         [time]\ntransient_periods = 5\nrecord_periods = 4\nsamples_per_period = 16\n\
         [output]\npng = false\n",
    )
    .unwrap();
    let out = tmp.path().join("short-o");
    yawdyn()
        .arg("simulate")
        .arg(&cfg)
        .args(["-q", "-o"])
        .arg(&out)
        .assert()
        .success();
    for f in ["timeseries.csv", "poincare.csv", "spectrum.csv", "run.toml"] {
        assert!(out.join(f).is_file(), "{f} not written under -o");
    }
    assert!(!tmp.path().join("out").exists());
}

#[test]
fn every_subcommand_with_out_takes_short_o() {
    for sub in [
        "simulate", "turn", "trial", "compare", "hbm", "sweep", "man",
    ] {
        let help = stdout_of(&[sub, "--help"]);
        assert!(help.contains("-o, --out"), "{sub} --help:\n{help}");
    }
}

#[test]
fn negative_numbers_parse_as_option_values() {
    let ship = repo("configs/ships/container-paper.toml");
    for args in [["--kp", "-10"], ["--kp=-10", ""]] {
        let out = yawdyn()
            .arg("params")
            .arg(&ship)
            .args(args.iter().filter(|a| !a.is_empty()))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        // Parsed: the chain's validation judges kp = -10 (b11 < 0), not clap.
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains("kp = -10"), "{err}");
        assert!(!err.contains("unexpected argument"), "{err}");
    }
    // A negative value that the chain accepts runs through.
    let v: serde_json::Value = serde_json::from_str(&stdout_of(&[
        "params",
        ship.to_str().unwrap(),
        "--kd",
        "-0.1",
        "--json",
    ]))
    .unwrap();
    assert!(v.is_object());
}

#[test]
fn version_names_the_version_and_the_commit_of_a_checkout() {
    let short = stdout_of(&["-V"]);
    let expected = format!("yawdyn {}", env!("CARGO_PKG_VERSION"));
    assert!(short.starts_with(&expected), "{short}");
    assert_eq!(short.lines().count(), 1, "{short}");
    let long = stdout_of(&["--version"]);
    assert!(long.starts_with(short.trim_end()), "{long}");
    for needle in ["MIT OR Apache-2.0", "DejaVu", "CITATION.cff", "Kambali"] {
        assert!(long.contains(needle), "--version lacks {needle}:\n{long}");
    }
    for file in [
        "LICENSE-MIT",
        "LICENSE-APACHE",
        "licenses/DejaVu-fonts-LICENSE.txt",
        "CITATION.cff",
    ] {
        assert!(long.contains(file), "--version does not name {file}");
        assert!(repo(file).is_file(), "{file} missing from the repository");
    }
    // Built from this checkout (not a tarball): the commit is named.
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    let top = git(&["rev-parse", "--show-toplevel"]).map(PathBuf::from);
    let ours = top.and_then(|t| t.canonicalize().ok()) == repo("").canonicalize().ok();
    match git(&["rev-parse", "--short", "HEAD"]) {
        Some(hash) if ours => assert!(short.contains(&format!("(git {hash}")), "{short}"),
        _ => eprintln!("not a git checkout of this package; commit check skipped"),
    }
}

#[test]
fn set_overrides_a_key_for_every_config_command() {
    // A bad value: exit 2, the message naming --set, nothing written.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("o");
    for (cmd, cfg, set, needle) in [
        (
            "simulate",
            "configs/paper/fig5bcd.toml",
            "forcing.omega=-1",
            "--set forcing.omega=-1: key `forcing.omega`: -1 is out of range",
        ),
        (
            "sweep",
            "configs/paper/fig6b.toml",
            "sweep.pionts=3",
            "--set sweep.pionts=3: key `sweep.pionts`: unknown field `pionts`",
        ),
        (
            "hbm",
            "configs/paper/fig3.toml",
            "hbm.method=triple",
            "--set hbm.method=triple",
        ),
        (
            "turn",
            "configs/abkowitz/turn-paper.toml",
            "turn.rudder_max_deg=95",
            "--set turn.rudder_max_deg=95",
        ),
        (
            "map",
            "configs/maps/omega-F.toml",
            "sweep.kernel=avx2",
            "--set sweep.kernel=avx2: key `sweep.kernel`: `yawdyn map` does not read [sweep]",
        ),
        (
            "params",
            "configs/paper/table2.toml",
            "omega",
            "is not KEY=VALUE",
        ),
    ] {
        let mut c = yawdyn();
        c.args([cmd, repo(cfg).to_str().unwrap(), "--set", set]);
        if cmd != "params" {
            c.arg("-o").arg(&out);
        }
        let o = c.output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{cmd} --set {set}: {err}");
        assert!(err.contains(needle), "{cmd} --set {set}: {err}");
        assert!(!out.exists(), "{cmd} --set {set} wrote {}", out.display());
    }
    // A good value changes the run: the Eq 17 parameters of a ship-derived config follow
    // ship.coefficients (into the ship file) and the wave.
    let base = stdout_of(&[
        "params",
        repo("configs/paper/table2.toml").to_str().unwrap(),
        "--json",
    ]);
    let set = stdout_of(&[
        "params",
        repo("configs/paper/table2.toml").to_str().unwrap(),
        "--json",
        "--set",
        "ship.coefficients.N_r=-0.0025",
        "--set",
        "wave.sea_state=moderate",
    ]);
    let (b, s): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&base).unwrap(),
        serde_json::from_str(&set).unwrap(),
    );
    assert_ne!(b["nomoto"]["T1"], s["nomoto"]["T1"], "{set}");
    assert_ne!(b["duffing"]["F"], s["duffing"]["F"], "{set}");
}

#[test]
fn json_summary_lists_the_files_written_and_set_is_recorded() {
    let dir = tempfile::tempdir().unwrap();
    for (cmd, cfg, sets) in [
        (
            "sweep",
            "configs/paper/fig6b.toml",
            &[
                "sweep.points=4",
                "sweep.transient_periods=50",
                "sweep.record_periods=40",
            ][..],
        ),
        (
            "simulate",
            "configs/paper/fig5bcd.toml",
            &["time.transient_periods=20", "time.record_periods=10"][..],
        ),
    ] {
        let out = dir.path().join(cmd);
        let mut c = yawdyn();
        c.args([cmd, repo(cfg).to_str().unwrap(), "--json", "-q", "-o"])
            .arg(&out);
        for s in sets {
            c.args(["--set", s]);
        }
        let o = c.output().unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let stdout = String::from_utf8(o.stdout).unwrap();
        assert_eq!(stdout.lines().count(), 1, "{stdout}");
        let v: serde_json::Value = serde_json::from_str(&stdout).unwrap();
        assert_eq!(v["command"], cmd);
        assert_eq!(v["out"], out.display().to_string());
        let files: Vec<&str> = v["files"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f.as_str().unwrap())
            .collect();
        assert!(files.contains(&"run.toml"), "{files:?}");
        assert!(files.iter().any(|f| f.ends_with(".csv")), "{files:?}");
        for f in &files {
            assert!(out.join(f).is_file(), "{f} listed but missing");
        }
        assert!(v["record"]["producer"].is_object(), "{v}");
        assert!(
            v["record"].get("config").is_none(),
            "config texts left in: {v}"
        );
        assert!(v["wall_s"].as_f64().unwrap() >= 0.0);
        // The overrides are recorded with the config text.
        let rt: toml::Table = std::fs::read_to_string(out.join("run.toml"))
            .unwrap()
            .parse()
            .unwrap();
        let recorded: Vec<&str> = rt["config"]["overrides"]
            .as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap())
            .collect();
        assert_eq!(recorded, sets);
    }
}

#[test]
fn from_sweep_reruns_one_point_with_its_parameters_and_state() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep");
    let cfg = repo("configs/paper/fig6b.toml");
    // The sweep's own transient (500 periods): the sweep's SIMD kernel and simulate's RK4
    // differ in rounding, which a stable orbit damps to below 1e-12 over it.
    let sets = ["sweep.points=4", "sweep.record_periods=40"];
    let mut c = yawdyn();
    c.args(["sweep", cfg.to_str().unwrap(), "-q", "-o"])
        .arg(&sweep);
    for s in sets {
        c.args(["--set", s]);
    }
    assert!(c.output().unwrap().status.success());
    let sim = dir.path().join("sim");
    let o = yawdyn()
        .args([
            "simulate",
            cfg.to_str().unwrap(),
            "-q",
            "--point",
            "3",
            "--from-sweep",
        ])
        .arg(&sweep)
        .arg("-o")
        .arg(&sim)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = |p: &Path| -> Vec<Vec<String>> {
        let text = std::fs::read_to_string(p).unwrap();
        text.lines()
            .skip(1)
            .map(|l| l.split(',').map(String::from).collect())
            .collect()
    };
    // poincare.csv: param,direction,n,t,y,ydot. The last grid point is Omega = 2.
    let from_sweep: Vec<Vec<String>> = rows(&sweep.join("poincare.csv"))
        .into_iter()
        .filter(|r| r[0] == "2.0")
        .collect();
    let simulated = rows(&sim.join("poincare.csv"));
    assert_eq!(from_sweep.len(), 40);
    let mut compared = 0;
    for a in &from_sweep {
        let b = simulated.iter().find(|b| b[2] == a[2]).expect("same n");
        for k in [4, 5] {
            let (x, y): (f64, f64) = (a[k].parse().unwrap(), b[k].parse().unwrap());
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(1.0),
                "n = {}: {x} vs {y}",
                a[2]
            );
        }
        compared += 1;
    }
    assert_eq!(compared, 40);
    // A point outside the grid, and a follow-mode sweep: exit 2.
    let o = yawdyn()
        .args([
            "simulate",
            cfg.to_str().unwrap(),
            "--point",
            "9",
            "--from-sweep",
        ])
        .arg(&sweep)
        .arg("-o")
        .arg(dir.path().join("x"))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("out of range"));
}
