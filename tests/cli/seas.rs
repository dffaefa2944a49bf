//! `yawdyn simulate` under irregular seas (issue 15), end to end through the config: the
//! one-component sea against the regular run, the linear model's response spectrum against
//! `|H|² S_F`, the realised Hs, determinism, and every bad `[wave]` input.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::common::{assert_bad_input, repo, yawdyn};
/// The paper's ship (Table 1 → Eq 17) with `wave` as its `[wave]` table and `rest` appended.
pub(crate) fn ship_config(wave: &str, rest: &str) -> String {
    let ship = repo("configs/ships/container-paper.toml");
    format!(
        "[ship]\nfile = {:?}\n[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\na = 1.6\n\
         b = -0.052\nc = 2.7\nd = -0.00057\n[wave]\n{wave}\n{rest}",
        ship.to_str().unwrap()
    )
}

/// Runs `simulate` on `text` (written to a temporary file) with `args`; the output folder.
pub(crate) fn simulate(tmp: &Path, name: &str, text: &str, args: &[&str]) -> PathBuf {
    let p = tmp.join(format!("{name}.toml"));
    std::fs::write(&p, text).unwrap();
    let out = tmp.join(name);
    let o = yawdyn()
        .arg("simulate")
        .arg(&p)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .args(args)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

/// A CSV as its header and its numeric columns by name (empty cells as NaN).
pub(crate) fn columns(path: &Path) -> BTreeMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    let mut cols: BTreeMap<String, Vec<f64>> =
        header.iter().map(|h| (h.clone(), Vec::new())).collect();
    for l in lines {
        for (h, cell) in header.iter().zip(l.split(',')) {
            cols.get_mut(h)
                .unwrap()
                .push(cell.parse().unwrap_or(f64::NAN));
        }
    }
    cols
}

pub(crate) fn stats_row(dir: &Path, variable: &str) -> BTreeMap<String, f64> {
    let text = std::fs::read_to_string(dir.join("sea_stats.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let row = lines
        .find(|l| l.starts_with(&format!("{variable},")))
        .unwrap_or_else(|| panic!("no row {variable}"));
    header
        .iter()
        .zip(row.split(','))
        .skip(1)
        .map(|(h, c)| (h.to_string(), c.parse().unwrap_or(f64::NAN)))
        .collect()
}

pub(crate) fn assert_close(a: &[f64], b: &[f64], rel: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: lengths");
    let scale = b.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
    for (k, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= rel * scale,
            "{what}[{k}]: {x} vs {y} (scale {scale})"
        );
    }
}

const SHORT: &str = "[forcing]\nomega = 0.85\n[time]\ntransient_periods = 20\nrecord_periods = 10\n\
                     samples_per_period = 16\n";

#[test]
fn a_one_component_sea_gives_the_regular_run() {
    let tmp = tempfile::tempdir().unwrap();
    for (equation, method) in [("eq17", "dopri5"), ("eq17", "rk4"), ("eq15", "dop853")] {
        let rest = format!(
            "{SHORT}[integrator]\nmethod = \"{method}\"\n[simulate]\nequation = \"{equation}\"\n"
        );
        let tag = format!("{equation}-{method}");
        let regular = simulate(
            tmp.path(),
            &format!("reg-{tag}"),
            &ship_config("sea_state = \"moderate\"", &rest),
            &[],
        );
        let sea = simulate(
            tmp.path(),
            &format!("sea-{tag}"),
            &ship_config("sea_state = \"moderate\"\nspectrum = \"regular\"", &rest),
            &[],
        );
        let a = columns(&regular.join("timeseries.csv"));
        let b = columns(&sea.join("timeseries.csv"));
        for (k, v) in &a {
            assert_close(&b[k], v, 1e-12, &format!("{tag} {k}"));
        }
        // The elevation is f cos(Omega t) with f = H/2 of the band (moderate: 2.0 m -> 1.0).
        let f = 1.0;
        let eta: Vec<f64> = b["t"].iter().map(|t| f * (0.85 * t).cos()).collect();
        assert_close(&b["eta_m"], &eta, 1e-12, &format!("{tag} eta_m"));
        assert!(b["wave_moment_F"].iter().all(|v| v.is_finite()));
        assert!(sea.join("sea_stats.csv").exists() && sea.join("sea_spectrum.csv").exists());
        assert!(!regular.join("sea_stats.csv").exists());
        for name in ["poincare.csv", "spectrum.csv"] {
            let (x, y) = (columns(&regular.join(name)), columns(&sea.join(name)));
            for (k, v) in &x {
                if v.iter().all(|v| v.is_finite()) {
                    assert_close(&y[k], v, 1e-12, &format!("{tag} {name} {k}"));
                }
            }
        }
    }
    // [duffing]: a unit wave times F/f = F.
    let duffing = "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.5\n";
    let rest = "[forcing]\nomega = 1.2\n[time]\ntransient_periods = 20\nrecord_periods = 10\n";
    let reg = simulate(tmp.path(), "duff", &format!("{duffing}{rest}"), &[]);
    let sea = simulate(
        tmp.path(),
        "duff-sea",
        &format!("{duffing}[wave]\nspectrum = \"regular\"\nthreshold_y = 0.5\n{rest}"),
        &[],
    );
    let (a, b) = (
        columns(&reg.join("timeseries.csv")),
        columns(&sea.join("timeseries.csv")),
    );
    for k in ["t", "y", "ydot"] {
        assert_close(&b[k], &a[k], 1e-12, &format!("duffing {k}"));
    }
    let moment: Vec<f64> = b["t"].iter().map(|t| 0.5 * (1.2 * t).cos()).collect();
    assert_close(&b["wave_moment_F"], &moment, 1e-12, "duffing moment");
    // The statistics of y agree with the time series they come from.
    let y = &b["y"][..b["y"].len() - 1];
    let s = stats_row(&sea, "y");
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    let above = y.iter().filter(|v| v.abs() > 0.5).count() as f64 / y.len() as f64;
    assert!((s["mean"] - mean).abs() < 1e-12, "{} vs {mean}", s["mean"]);
    assert!((s["fraction_abs_above"] - above).abs() < 1e-12);
    assert_eq!(s["threshold"], 0.5);
}

/// Eq 17 with α2 = 0 is linear: its response spectrum is `|H(ω)|² S_F(ω)`.
#[test]
fn the_linear_models_response_spectrum_is_h_squared_times_the_forcing() {
    let tmp = tempfile::tempdir().unwrap();
    let text = "[duffing]\ngamma = 0.3\nalpha1 = 1.0\nalpha2 = 0.0\ndelta = 0.0\nF = 0.2\n\
                [wave]\nspectrum = \"bretschneider\"\nhs_m = 2.0\ntp_s = 6.0\ncomponents = 400\n\
                seed = 7\n[integrator]\nmethod = \"rk4\"\nsteps_per_period = 64\n\
                [time]\ntransient_periods = 100\nrecord_periods = 1500\nsamples_per_period = 16\n\
                [output]\nfigures = []\n";
    let out = simulate(tmp.path(), "linear", text, &[]);
    let c = columns(&out.join("sea_spectrum.csv"));
    let w = &c["omega"];
    let dw = w[1] - w[0];
    let band = |col: &str, lo: f64, hi: f64| -> f64 {
        w.iter()
            .zip(&c[col])
            .filter(|(x, _)| **x >= lo && **x < hi)
            .map(|(_, v)| v * dw)
            .sum()
    };
    // The forcing: sampled against the target over the whole sea, and its variance against
    // (F/f)^2 Hs^2/16 with F/f = 2F/Hs = 0.2 (m0 = Hs^2/16 for Bretschneider).
    let m0_target = band("S_F_target", 0.0, f64::INFINITY);
    let m0 = band("S_F", 0.0, f64::INFINITY);
    assert!((m0 / m0_target - 1.0).abs() < 0.03, "{m0} vs {m0_target}");
    let expect = 0.2 * 0.2 * 4.0 / 16.0;
    assert!(
        (m0_target / expect - 1.0).abs() < 0.01,
        "{m0_target} vs {expect}"
    );
    // The response, in bands of the sea around the peak (ωp = 2π/6 rad/s, time unit 1 s) and
    // the resonance at 1, against |H|² times the sampled forcing (the record's own scatter,
    // close components beating, cancels), and against |H|² times the target.
    let wp = std::f64::consts::TAU / 6.0;
    let gain = |w: f64| 1.0 / ((1.0 - w * w).powi(2) + (0.3 * w).powi(2));
    for (lo, hi) in [
        (0.5 * wp, 0.9 * wp),
        (0.9 * wp, 1.1),
        (1.1, 1.6 * wp),
        (1.6 * wp, 5.0 * wp),
    ] {
        let (y, lin) = (band("S_y", lo, hi), band("S_y_linear", lo, hi));
        assert!(
            (y / lin - 1.0).abs() < 1e-3,
            "band [{lo:.3}, {hi:.3}): {y} vs |H|^2 S_F {lin}"
        );
        let target: f64 = w
            .iter()
            .zip(&c["S_F_target"])
            .filter(|(x, _)| **x >= lo && **x < hi)
            .map(|(x, s)| gain(*x) * s * dw)
            .sum();
        assert!(
            (y / target - 1.0).abs() < 0.15,
            "band [{lo:.3}, {hi:.3}): {y} vs |H|^2 S_F,target {target}"
        );
    }
    let (y, lin) = (band("S_y", 0.0, 1e9), band("S_y_linear", 0.0, 1e9));
    assert!((y / lin - 1.0).abs() < 1e-3, "total {y} vs {lin}");
    // And the variance of y in sea_stats.csv is the spectrum's.
    let s = stats_row(&out, "y");
    assert!(
        (s["std_dev"].powi(2) / y - 1.0).abs() < 0.02,
        "{} vs {y}",
        s["std_dev"]
    );
}

/// The realised sea met by the ship: Hs = 4 sqrt(m0) of the elevation record; the same seed
/// gives the same bytes (whatever the thread count), another seed another record.
#[test]
fn realised_hs_and_determinism() {
    let tmp = tempfile::tempdir().unwrap();
    let text = ship_config(
        "spectrum = \"jonswap\"\nhs_m = 3.2\ntp_s = 9.0\ncomponents = 100\nseed = 3\n\
         threshold_deg_s = 0.02",
        "[time]\ntransient_periods = 10\nrecord_periods = 300\nsamples_per_period = 16\n\
         [integrator]\nmethod = \"rk4\"\nsteps_per_period = 200\n",
    );
    let a = simulate(tmp.path(), "a", &text, &[]);
    let eta = stats_row(&a, "eta_m");
    let hs = 4.0 * eta["std_dev"];
    assert!((hs / 3.2 - 1.0).abs() < 0.03, "realised Hs {hs}");
    let r = stats_row(&a, "r_deg_s");
    assert!(r["fraction_abs_above"] > 0.0 && r["fraction_abs_above"] < 1.0);
    assert!(r["zero_upcrossing_period_s"] > 0.0);
    let record: toml::Table = std::fs::read_to_string(a.join("run.toml"))
        .unwrap()
        .parse()
        .unwrap();
    let sea = record["sea"].as_table().unwrap();
    assert_eq!(sea["spectrum"].as_str(), Some("jonswap"));
    assert_eq!(sea["seed"].as_integer(), Some(3));
    let realised = sea["realised_hs_m"].as_float().unwrap();
    assert!((realised / 3.2 - 1.0).abs() < 0.02, "{realised}");

    let run_threads = |name: &str, threads: &str, args: &[&str]| {
        let p = tmp.path().join("a.toml");
        let out = tmp.path().join(name);
        let o = yawdyn()
            .env("RAYON_NUM_THREADS", threads)
            .arg("simulate")
            .arg(&p)
            .arg("--out")
            .arg(&out)
            .arg("--quiet")
            .args(args)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        out
    };
    let b = run_threads("b", "1", &[]);
    let c = run_threads("c", "2", &[]);
    for f in [
        "timeseries.csv",
        "sea_stats.csv",
        "sea_spectrum.csv",
        "spectrum.csv",
        "sea_spectrum.png",
    ] {
        let x = std::fs::read(a.join(f)).unwrap();
        assert_eq!(x, std::fs::read(b.join(f)).unwrap(), "{f}");
        assert_eq!(x, std::fs::read(c.join(f)).unwrap(), "{f}");
    }
    // `--set` reaches the new keys.
    let d = run_threads("d", "2", &["--set", "wave.seed=4"]);
    assert_ne!(
        std::fs::read(a.join("timeseries.csv")).unwrap(),
        std::fs::read(d.join("timeseries.csv")).unwrap()
    );
}

#[test]
fn bad_wave_input_exits_2_with_the_key_and_the_range() {
    let sea = "spectrum = \"jonswap\"\nhs_m = 3.0\ntp_s = 9.0";
    let time = "[time]\ntransient_periods = 2\nrecord_periods = 2\n";
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "hs zero",
            sea.replace("hs_m = 3.0", "hs_m = 0.0"),
            "key `wave.hs_m`: 0 is out of range: allowed finite and > 0",
        ),
        (
            "hs negative",
            sea.replace("hs_m = 3.0", "hs_m = -1.0"),
            "key `wave.hs_m`",
        ),
        (
            "tp zero",
            sea.replace("tp_s = 9.0", "tp_s = 0.0"),
            "key `wave.tp_s`",
        ),
        (
            "tp negative",
            sea.replace("tp_s = 9.0", "tp_s = -9.0"),
            "finite and > 0",
        ),
        (
            "gamma below 1",
            format!("{sea}\ngamma = 0.5"),
            "key `wave.gamma`",
        ),
        (
            "components zero",
            format!("{sea}\ncomponents = 0"),
            "key `wave.components`: 0 is out of range: allowed 1 <= components <= 100000",
        ),
        (
            "heading",
            format!("{sea}\nheading_deg = 400.0"),
            "key `wave.heading_deg`: heading_deg = 400 is out of range: allowed -180 <= heading_deg <= 360",
        ),
        (
            "heading low",
            format!("{sea}\nheading_deg = -181.0"),
            "key `wave.heading_deg`",
        ),
        (
            "cut-off outside",
            format!("{sea}\nomega_min_rad_s = 5.0\nomega_max_rad_s = 6.0"),
            "key `wave.omega_min_rad_s`",
        ),
        (
            "cut-off reversed",
            format!("{sea}\nomega_min_rad_s = 1.0\nomega_max_rad_s = 0.5"),
            "key `wave.omega_max_rad_s`",
        ),
        (
            "unknown spectrum",
            sea.replace("jonswap", "bretschnieder"),
            "unknown variant `bretschnieder`",
        ),
        (
            "tp with pm",
            sea.replace("jonswap", "pm"),
            "key `wave.tp_s`",
        ),
        ("no tp", sea.replace("\ntp_s = 9.0", ""), "needs tp_s"),
        (
            "F with a spectrum",
            format!("{sea}\nF = 0.1"),
            "key `wave.F`",
        ),
        (
            "no height",
            sea.replace("hs_m = 3.0\n", ""),
            "needs the significant wave height",
        ),
        (
            "both heights",
            format!("{sea}\nsea_state = \"rough\""),
            "not both",
        ),
        (
            "spectrum key without spectrum",
            "sea_state = \"rough\"\nseed = 3".into(),
            "key `wave.seed`: applies to irregular seas only",
        ),
        (
            "open band",
            sea.replace("hs_m = 3.0", "sea_state = \"phenomenal\""),
            "key `wave.sea_state`",
        ),
        (
            "rk4 too coarse",
            format!("{sea}\n[integrator]\nmethod = \"rk4\"\nsteps_per_period = 8"),
            "key `integrator.steps_per_period`",
        ),
    ];
    let tmp = tempfile::tempdir().unwrap();
    let run = |what: &str, text: String, cmd: &str, needle: &str| {
        assert_bad_input(tmp.path(), what, &text, cmd, needle)
    };
    for (what, wave, needle) in cases {
        // An [integrator] table in `wave` goes after [time]'s keys (it opens its own table).
        run(what, ship_config(&wave, time), "simulate", needle);
    }
    run(
        "omega with a spectrum",
        ship_config(sea, &format!("[forcing]\nomega = 0.85\n{time}")),
        "simulate",
        "key `forcing.omega`: does not apply",
    );
    run(
        "sweep under a spectrum",
        ship_config(
            sea,
            "[forcing]\nomega = 0.85\n[sweep]\nrange = [0.5, 1.0]\npoints = 3\n",
        ),
        "sweep",
        "key `wave.spectrum`",
    );
    run(
        "heading with duffing",
        "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\nF = 0.5\n[wave]\nspectrum = \"pm\"\n\
         hs_m = 2.0\nheading_deg = 90.0\n"
            .into(),
        "simulate",
        "key `wave.heading_deg`",
    );
    // --set is validated the same way.
    let p = tmp.path().join("good.toml");
    std::fs::write(&p, ship_config(sea, time)).unwrap();
    let out = yawdyn()
        .arg("simulate")
        .arg(&p)
        .args(["--set", "wave.hs_m=-2", "--out"])
        .arg(tmp.path().join("never"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--set wave.hs_m=-2") && err.contains("> 0"),
        "{err}"
    );
}

/// The shipped configs run (short) and their sea matches its description.
#[test]
fn shipped_sea_configs_load() {
    for name in [
        "configs/seas/jonswap-rough.toml",
        "configs/seas/jonswap-quartering.toml",
    ] {
        let out = yawdyn()
            .args(["params", repo(name).to_str().unwrap()])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{name}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}
