//! Monte Carlo ensembles under irregular seas (`yawdyn sweep` on a config with
//! `[monte_carlo]`, issue 15): determinism (seeds, threads), the one-component sea against the
//! regular-wave `simulate`, the confidence intervals' 1/sqrt(K), the linear model's RMS against
//! the spectral prediction, the monotone exceedance, and bad input.

use std::path::{Path, PathBuf};
use yawdyn::config::{Command as Cmd, EnsembleSpec, RunSpec, Task, load_str};
use yawdyn::run::ensemble::{EnsembleRun, run_ensemble};

use crate::common::yawdyn;
/// A linear oscillator (α2 = 0) under a JONSWAP sea whose peak is its natural frequency.
const LINEAR: &str = "[duffing]\ngamma = 0.2\nalpha1 = 1.0\nalpha2 = 0.0\nF = 0.1\n\
    [wave]\nspectrum = \"jonswap\"\nhs_m = 2.0\ntp_s = 6.283185307179586\ncomponents = 100\n\
    [integrator]\nmethod = \"rk4\"\nsteps_per_period = 64\n\
    [time]\ntransient_periods = 20\nrecord_periods = 200\nsamples_per_period = 16\n";

/// Eq 17 of Fig 6 under a short sea record: cheap members with a large branch.
const SMALL: &str = "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.5\n\
    [wave]\nspectrum = \"jonswap\"\nhs_m = 3.2\ntp_s = 9.0\ncomponents = 20\ntime_unit_s = 1.6\n\
    [integrator]\nmethod = \"dopri5\"\nrtol = 1e-7\n\
    [time]\ntransient_periods = 10\nrecord_periods = 30\nsamples_per_period = 8\n\
    [monte_carlo]\nmembers = 3\nseed = 5\nover = \"hs_m\"\nvalues = [1.0, 5.0]\n\
    threshold = 1.0\nlarge_branch = 0.8\n";

fn load(text: &str) -> (RunSpec, EnsembleSpec) {
    match load_str(Path::new("t.toml"), text, Cmd::Sweep)
        .unwrap()
        .task
    {
        Task::Ensemble { run, ensemble } => (run, ensemble),
        other => panic!("not an ensemble: {other:?}"),
    }
}

fn ensemble(text: &str) -> EnsembleRun {
    let (run, e) = load(text);
    run_ensemble(&run, &e, &|_| {})
}

/// Runs `yawdyn sweep` on `text` into `tmp/name` with `envs`; the output folder.
fn sweep(tmp: &Path, name: &str, text: &str, envs: &[(&str, &str)]) -> PathBuf {
    // One config name for every run: the figure's title is the config's stem.
    let cfg_dir = tmp.join(format!("{name}-config"));
    std::fs::create_dir_all(&cfg_dir).unwrap();
    let p = cfg_dir.join("ensemble.toml");
    std::fs::write(&p, text).unwrap();
    let out = tmp.join(name);
    let o = yawdyn()
        .arg("sweep")
        .arg(&p)
        .arg("--out")
        .arg(&out)
        .arg("--quiet")
        .envs(envs.iter().copied())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn read(dir: &Path, f: &str) -> Vec<u8> {
    std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}: {e}", dir.join(f).display()))
}

#[test]
fn same_seed_same_bytes_and_threads_do_not_matter() {
    let tmp = tempfile::tempdir().unwrap();
    let a = sweep(tmp.path(), "a", SMALL, &[("RAYON_NUM_THREADS", "1")]);
    let b = sweep(tmp.path(), "b", SMALL, &[("RAYON_NUM_THREADS", "2")]);
    let c = sweep(tmp.path(), "c", SMALL, &[("RAYON_NUM_THREADS", "2")]);
    for f in ["members.csv", "ensemble.csv", "exceedance.png"] {
        assert!(read(&a, f) == read(&b, f), "{f}: 1 vs 2 threads");
        assert!(read(&b, f) == read(&c, f), "{f}: the same run twice");
    }
    let members = String::from_utf8(read(&a, "members.csv")).unwrap();
    assert_eq!(members.lines().count(), 1 + 6);
    assert!(!a.join("members.csv.partial").exists());
    let run = String::from_utf8(read(&a, "run.toml")).unwrap();
    assert!(
        run.contains("over = \"hs_m\"") && run.contains("[totals]"),
        "{run}"
    );
    // Another base seed: other members.
    let d = sweep(tmp.path(), "d", &SMALL.replace("seed = 5", "seed = 6"), &[]);
    assert!(read(&a, "members.csv") != read(&d, "members.csv"));
}

/// The column `name` of a CSV text, as floats.
fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap_or_else(|| {
        panic!("no column {name} in {header:?}");
    });
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_regular_sea_gives_every_member_the_regular_simulate_statistics() {
    let tmp = tempfile::tempdir().unwrap();
    let base = "[duffing]\ngamma = 0.1\nalpha1 = 1.0\nalpha2 = 0.3\ndelta = 0.02\nF = 0.2\n\
        [forcing]\nomega = 1.1\n[time]\ntransient_periods = 30\nrecord_periods = 20\n\
        samples_per_period = 32\n";
    // The regular-wave simulate run.
    let p = tmp.path().join("regular.toml");
    std::fs::write(&p, base).unwrap();
    let sim = tmp.path().join("regular");
    yawdyn()
        .arg("simulate")
        .arg(&p)
        .arg("--out")
        .arg(&sim)
        .arg("--quiet")
        .assert()
        .success();
    let ts = String::from_utf8(read(&sim, "timeseries.csv")).unwrap();
    let y = column(&ts, "y");
    let period = std::f64::consts::TAU / 1.1;
    let want = yawdyn::waves::response_stats(&y[..y.len() - 1], period / 32.0, Some(0.5)).unwrap();
    // The same config as a one-component sea, three members.
    let mc = format!(
        "{base}[wave]\nspectrum = \"regular\"\n[monte_carlo]\nmembers = 3\nthreshold = 0.5\n\
         large_branch = 0.3\n"
    );
    let out = sweep(tmp.path(), "mc", &mc, &[]);
    let m = String::from_utf8(read(&out, "members.csv")).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-12 * b.abs().max(1e-300);
    for (col, v) in [
        ("mean_y", want.mean),
        ("rms_y", want.rms),
        ("std_dev_y", want.std_dev),
        (
            "significant_amplitude_y",
            want.significant_amplitude.unwrap(),
        ),
        ("max_y", want.max),
        ("max_abs_y", want.max_abs),
        (
            "zero_upcrossing_period_s",
            want.zero_upcrossing_period.unwrap(),
        ),
        ("fraction_above", want.fraction_abs_above.unwrap()),
    ] {
        let got = column(&m, col);
        assert_eq!(got.len(), 3);
        for g in got {
            assert!(close(g, v), "{col}: {g} vs simulate's {v}");
        }
    }
    // The ensemble's interval of a constant statistic is a point.
    let e = String::from_utf8(read(&out, "ensemble.csv")).unwrap();
    assert_eq!(column(&e, "rms_y_ci95_lo"), column(&e, "rms_y_ci95_hi"));
}

#[test]
fn confidence_intervals_shrink_like_one_over_sqrt_k() {
    let cfg = |k: usize| {
        format!("{LINEAR}[monte_carlo]\nmembers = {k}\nthreshold = 1.0\nlarge_branch = 1.0\n")
            .replace("record_periods = 200", "record_periods = 40")
            .replace("components = 100", "components = 30")
    };
    let half = |k: usize| {
        let r = ensemble(&cfg(k));
        let s = r.values[0].summaries[1].unwrap(); // rms
        assert_eq!(s.n, k);
        0.5 * (s.ci95_hi - s.ci95_lo)
    };
    let (h8, h32) = (half(8), half(32));
    // 1/sqrt(4) = 0.5, times t(31)/t(7) = 0.86, times the ratio of two sample deviations.
    let ratio = h32 / h8;
    assert!((0.3..0.65).contains(&ratio), "h(32)/h(8) = {ratio}");
}

#[test]
fn linear_rms_matches_the_spectral_prediction() {
    let (run, e) = load(&format!(
        "{LINEAR}[monte_carlo]\nmembers = 16\nseed = 3\nthreshold = 1.0\nlarge_branch = 1.0\n"
    ));
    let r = run_ensemble(&run, &e, &|_| {});
    let sea = run.sea.as_deref().unwrap();
    let density = sea.forcing_density().unwrap();
    // ∫ |H|² S_F dω over the realised range (Eq 17 units), by the midpoint rule.
    let (lo, hi) = sea.realisation.omega_range;
    let (lo, hi) = (lo * sea.eq17_scale, hi * sea.eq17_scale);
    let n = 200_000;
    let dw = (hi - lo) / n as f64;
    let p = run.model.duffing();
    let var: f64 = (0..n)
        .map(|i| {
            let w = lo + (i as f64 + 0.5) * dw;
            yawdyn::run::simulate::linear_gain_squared(p.gamma, p.alpha1, w) * density(w) * dw
        })
        .sum();
    let s = r.values[0].summaries[1].unwrap();
    let predicted = var.sqrt();
    assert!(
        s.ci95_lo <= predicted && predicted <= s.ci95_hi,
        "predicted RMS {predicted} outside the ensemble's [{}, {}] (mean {})",
        s.ci95_lo,
        s.ci95_hi,
        s.mean
    );
    // And the interval is informative: within 10 % of the mean.
    assert!(s.ci95_hi - s.ci95_lo < 0.1 * s.mean, "{s:?}");
}

#[test]
fn exceedance_is_monotone_in_hs_for_a_linear_model() {
    let r = ensemble(
        &format!(
            "{LINEAR}[monte_carlo]\nmembers = 10\nover = \"hs_m\"\n\
             values = [0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 4.0]\nthreshold = 0.15\nlarge_branch = 0.1\n"
        )
        .replace("record_periods = 200", "record_periods = 30")
        .replace("components = 100", "components = 30"),
    );
    let p: Vec<f64> = r.values.iter().map(|v| v.exceed.unwrap().p).collect();
    for w in p.windows(2) {
        assert!(w[1] >= w[0], "{p:?}");
    }
    assert_eq!((p[0], p[p.len() - 1]), (0.0, 1.0), "{p:?}");
    assert!(p.iter().any(|&x| x > 0.0 && x < 1.0), "{p:?}");
    let l: Vec<f64> = r.values.iter().map(|v| v.large.unwrap().p).collect();
    for w in l.windows(2) {
        assert!(w[1] >= w[0], "{l:?}");
    }
}

#[test]
fn bad_input_exits_2_naming_the_key_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let table = |body: &str| {
        format!(
            "{}[monte_carlo]\n{body}",
            SMALL.split("[monte_carlo]").next().unwrap()
        )
    };
    let ok = "threshold = 1.0\nlarge_branch = 0.5\n";
    let cases = [
        (
            table(&format!("members = 0\n{ok}")),
            "monte_carlo.members",
            "1..=100000",
        ),
        (
            table(&format!("members = 2\nover = \"hs_m\"\nvalues = []\n{ok}")),
            "monte_carlo.values",
            "",
        ),
        (
            table(&format!(
                "members = 2\nover = \"hs_m\"\nvalues = [-2.0, 1.0]\n{ok}"
            )),
            "monte_carlo.values",
            "> 0",
        ),
        (
            table(&format!(
                "members = 2\nover = \"hs_m\"\nvalues = [0.0, 2.0]\n{ok}"
            )),
            "monte_carlo.values",
            "> 0",
        ),
        (
            table("members = 2\nthreshold = 0.0\nlarge_branch = 0.5\n"),
            "monte_carlo.threshold",
            "> 0",
        ),
        (
            table("members = 2\nthreshold = -1.0\nlarge_branch = 0.5\n"),
            "monte_carlo.threshold",
            "> 0",
        ),
        (
            table(&format!(
                "members = 5000\nover = \"hs_m\"\nvalues = [1.0, 2.0, 3.0]\n{ok}"
            )),
            "monte_carlo.members",
            "--force",
        ),
        (
            table(&format!(
                "members = 2\nover = \"tp_s\"\nrange = [5.0, 9.0]\n{ok}"
            )),
            "monte_carlo.range",
            "points",
        ),
    ];
    for (i, (text, key, what)) in cases.iter().enumerate() {
        let p = tmp.path().join(format!("bad{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let out = tmp.path().join(format!("bad{i}"));
        let o = yawdyn()
            .arg("sweep")
            .arg(&p)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{text}: {err}");
        assert!(err.contains(&format!("key `{key}`")), "{text}: {err}");
        assert!(err.contains(what), "{text}: {err}");
        // file:line:col.
        let loc = format!("{}:", p.display());
        let rest = &err[err.find(&loc).unwrap_or_else(|| panic!("{err}")) + loc.len()..];
        let mut parts = rest.splitn(3, ':');
        assert!(parts.next().unwrap().parse::<u32>().is_ok(), "{err}");
        assert!(parts.next().unwrap().parse::<u32>().is_ok(), "{err}");
        assert!(!out.exists(), "{text}: {} was created", out.display());
    }
}
