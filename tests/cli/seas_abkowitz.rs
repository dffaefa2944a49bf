//! `yawdyn simulate` with `equation = "abkowitz"` (issue 15, item 3 for the full ship): the
//! Abkowitz 3-DOF ship closed by the PD autopilot under an irregular sea. The one-component
//! sea against the regular run, determinism by seed, the yaw rate under a small sea against
//! the linear prediction of the ship's Nomoto transfer function (computed here from `params`'
//! K, T1, T2, T3 and the autopilot, independently of the program's own prediction), and bad
//! input.

use std::path::Path;

use crate::common::{assert_bad_input, yawdyn};
use crate::seas::{assert_close, columns, ship_config, simulate, stats_row};

const SHORT: &str = "[forcing]\nomega = 0.85\n[time]\ntransient_periods = 20\nrecord_periods = 10\n\
                     samples_per_period = 16\n";

const SEA: &str = "spectrum = \"jonswap\"\nhs_m = 1.0\ntp_s = 9.0\ncomponents = 200\nseed = 3\n\
                   threshold_deg_s = 0.01";

fn abkowitz(rest: &str) -> String {
    format!("{rest}[simulate]\nequation = \"abkowitz\"\n")
}

/// The one regular wave through the sea's path (`spectrum = "regular"`: one component of
/// phase 0) gives the run without a spectrum, column for column, for every method.
#[test]
fn a_one_component_sea_gives_the_regular_abkowitz_run() {
    let tmp = tempfile::tempdir().unwrap();
    for method in ["rk4", "dopri5", "dop853"] {
        let steps = if method == "rk4" {
            "steps_per_period = 256\n"
        } else {
            ""
        };
        let rest = abkowitz(&format!(
            "{SHORT}[integrator]\nmethod = \"{method}\"\n{steps}"
        ));
        let regular = simulate(
            tmp.path(),
            &format!("reg-{method}"),
            &ship_config("sea_state = \"moderate\"", &rest),
            &[],
        );
        let sea = simulate(
            tmp.path(),
            &format!("sea-{method}"),
            &ship_config("sea_state = \"moderate\"\nspectrum = \"regular\"", &rest),
            &[],
        );
        let a = columns(&regular.join("timeseries.csv"));
        let b = columns(&sea.join("timeseries.csv"));
        assert_eq!(a.len(), 11, "{method}: {:?}", a.keys());
        for (k, v) in &a {
            assert_close(&b[k], v, 1e-12, &format!("{method} {k}"));
        }
        assert!(
            a["r"].iter().any(|r| r.abs() > 1e-6),
            "{method}: no response"
        );
        // The elevation is f cos(Ω̄ t) in prime time, f = H/2 of the band (moderate: 1.0 m),
        // Ω̄ = Ω ω with ω of Eq 16.
        let w = duffing_omega(tmp.path());
        let eta: Vec<f64> = b["t"].iter().map(|t| (0.85 * w * t).cos()).collect();
        assert_close(&b["eta_m"], &eta, 1e-12, &format!("{method} eta_m"));
        let (x, y) = (
            columns(&regular.join("spectrum.csv")),
            columns(&sea.join("spectrum.csv")),
        );
        for (k, v) in &x {
            assert_close(&y[k], v, 1e-12, &format!("{method} spectrum.csv {k}"));
        }
        assert!(sea.join("sea_stats.csv").exists() && sea.join("sea_spectrum.csv").exists());
        assert!(!regular.join("sea_stats.csv").exists());
        assert!(!regular.join("poincare.csv").exists());
        let rec = std::fs::read_to_string(sea.join("run.toml")).unwrap();
        assert!(rec.contains("equation = \"abkowitz\""), "{rec}");
    }
}

/// ω of Eq 16 (prime time per unit of Eq 17's time) of the paper's ship, from `params`.
fn duffing_omega(tmp: &Path) -> f64 {
    params(tmp, &ship_config("f = 0.1", ""))["duffing"]["omega"]
        .as_f64()
        .unwrap()
}

fn params(tmp: &Path, text: &str) -> serde_json::Value {
    let p = tmp.join("params.toml");
    std::fs::write(&p, text).unwrap();
    let o = yawdyn()
        .arg("params")
        .arg(&p)
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

/// The same seed gives the same bytes; another seed another sea.
#[test]
fn the_seed_fixes_the_abkowitz_run() {
    let tmp = tempfile::tempdir().unwrap();
    let time = "[time]\ntransient_periods = 10\nrecord_periods = 20\nsamples_per_period = 16\n";
    let text = |seed: u32| {
        ship_config(
            &SEA.replace("seed = 3", &format!("seed = {seed}")),
            &abkowitz(time),
        )
    };
    let a = simulate(tmp.path(), "a", &text(3), &[]);
    let b = simulate(tmp.path(), "b", &text(3), &[]);
    let c = simulate(tmp.path(), "c", &text(4), &[]);
    for f in [
        "timeseries.csv",
        "sea_stats.csv",
        "sea_spectrum.csv",
        "spectrum.csv",
    ] {
        let (x, y) = (
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
        );
        assert!(x == y, "{f} differs between two runs with seed 3");
    }
    assert_ne!(
        std::fs::read(a.join("timeseries.csv")).unwrap(),
        std::fs::read(c.join("timeseries.csv")).unwrap()
    );
}

/// Under a small sea (Hs = 1 m) the ship's yaw rate is the linear prediction of its Nomoto
/// transfer function: `b11 r̈ + b12 ṙ + b13 r = η(t)`, Nomoto's second-order model with
/// `params`' K, T1, T2 and the corrected T3 closed by the PD law (`δ = −kp r + kd ṙ`),
/// integrated here by RK4 on the recorded `eta_m` (cubic interpolation between samples).
///
/// Tolerance, 5·10⁻⁴ of the yaw rate's standard deviation for the RMS difference of the two
/// histories and for the difference of the standard deviations (found 2.2·10⁻⁵): the ship's
/// moment is the one that
/// gives Eq 15's forcing exactly in the linear limit (a unit test of the map), so what is
/// left is (i) the nonlinear terms, of relative size (r/r_c)² with r about 3·10⁻³ in prime
/// units and the cubic terms' scale r_c of order 1 (below 10⁻⁴), and the steady offset of
/// `N_0`, `Y_0`, removed with the means; (ii) this test's own interpolation of η: a cubic on 64
/// samples per peak period is accurate to about 10⁻³ near the peak and to a few per cent for
/// the components at 5 ωp, which hold under 1 % of the yaw rate's variance (|H|² falls as
/// ω⁻⁴); (iii) the start of the linear model from the ship's state, whose error decays with
/// the slow closed-loop pole (about −1.5 per L/U, e⁻³⁰ over the 20 % of the record left out).
/// A wrong moment (amplitude or phase of a component) or a wrong gain moves the difference to
/// tens of per cent; T3's paper sign (Table 2 as printed) to 88 %.
#[test]
fn a_small_sea_gives_the_linear_nomoto_response() {
    let tmp = tempfile::tempdir().unwrap();
    let time = "[time]\ntransient_periods = 40\nrecord_periods = 300\nsamples_per_period = 64\n\
                [integrator]\nmethod = \"dopri5\"\nrtol = 1e-10\natol = 1e-12\n";
    let dir = simulate(tmp.path(), "small", &ship_config(SEA, &abkowitz(time)), &[]);
    let ts = columns(&dir.join("timeseries.csv"));
    let p = params(
        tmp.path(),
        &ship_config("f = 0.1", "[nomoto]\nt3 = \"corrected\"\n"),
    );
    let n = &p["nomoto"];
    let g = |k: &str| n[k].as_f64().unwrap();
    let (k, t1, t2, t3) = (g("K"), g("T1"), g("T2"), g("T3"));
    let (kp, kd) = (1.9, 0.1986);
    // δ = −kp r + kd ṙ in T1 T2 r̈ + (T1 + T2) ṙ + r = K (δ + T3 δ̇) + T1 T2 f(t).
    let kappa = k / (t1 * t2);
    let b11 = 1.0 - kappa * kd * t3;
    let b12 = 1.0 / t1 + 1.0 / t2 - kappa * (kd - kp * t3);
    let b13 = kappa * (1.0 / k + kp);
    let (t, eta, r) = (&ts["t"], &ts["eta_m"], &ts["r"]);
    let dt = t[1] - t[0];
    let m = t.len();
    // η between samples i and i+1 at fraction s (Catmull-Rom).
    let at = |i: usize, s: f64| {
        let p = |j: isize| eta[(i as isize + j).clamp(0, m as isize - 1) as usize];
        let (p0, p1, p2, p3) = (p(-1), p(0), p(1), p(2));
        0.5 * (2.0 * p1
            + (-p0 + p2) * s
            + (2.0 * p0 - 5.0 * p1 + 4.0 * p2 - p3) * s * s
            + (-p0 + 3.0 * p1 - 3.0 * p2 + p3) * s * s * s)
    };
    let f = |x: [f64; 2], e: f64| [x[1], (e - b12 * x[1] - b13 * x[0]) / b11];
    let mut x = [r[0], (r[1] - r[0]) / dt];
    let mut lin = vec![x[0]];
    for i in 0..m - 1 {
        let (e0, eh, e1) = (eta[i], at(i, 0.5), eta[i + 1]);
        let k1 = f(x, e0);
        let k2 = f([x[0] + 0.5 * dt * k1[0], x[1] + 0.5 * dt * k1[1]], eh);
        let k3 = f([x[0] + 0.5 * dt * k2[0], x[1] + 0.5 * dt * k2[1]], eh);
        let k4 = f([x[0] + dt * k3[0], x[1] + dt * k3[1]], e1);
        for j in 0..2 {
            x[j] += dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]);
        }
        lin.push(x[0]);
    }
    let skip = m / 5;
    let demean = |v: &[f64]| {
        let mu = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|x| x - mu).collect::<Vec<f64>>()
    };
    let (a, b) = (demean(&r[skip..]), demean(&lin[skip..]));
    let rms = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
    let diff: Vec<f64> = a.iter().zip(&b).map(|(x, y)| x - y).collect();
    let (sa, sb, sd) = (rms(&a), rms(&b), rms(&diff));
    eprintln!(
        "ship {sa:e}, linear {sb:e}, difference {sd:e} ({:.2e})",
        sd / sa
    );
    assert!(sa > 1e-4, "no response: {sa}");
    assert!(sd <= 5e-4 * sa, "difference {sd} vs {sa}");
    assert!((sa - sb).abs() <= 5e-4 * sa, "{sa} vs {sb}");
    // The statistics in sea_stats.csv are those of this column (deg/s).
    let s = stats_row(&dir, "r_deg_s");
    let unit = ts["t_s"][1] / ts["t"][1];
    let full: Vec<f64> = r[..m - 1].iter().map(|r| (r / unit).to_degrees()).collect();
    let std = rms(&demean(&full));
    assert!(
        (s["std_dev"] - std).abs() <= 1e-9 * std,
        "{} vs {std}",
        s["std_dev"]
    );
    assert!(s["fraction_abs_above"] > 0.0 && s["fraction_abs_above"] < 1.0);
    // The program's own prediction (sea_spectrum.csv, S_r_linear) carries the same variance
    // (found 1.4e-4 apart: the Hann window's leakage differs between the two products).
    let sp = columns(&dir.join("sea_spectrum.csv"));
    let dw = sp["omega"][1] - sp["omega"][0];
    let var = |c: &str| sp[c].iter().sum::<f64>() * dw;
    let (vr, vl) = (var("S_r"), var("S_r_linear"));
    assert!((vr - vl).abs() <= 2e-3 * vr, "S_r {vr} vs S_r_linear {vl}");
}

/// Bad input: exit 2 naming the key, nothing written.
#[test]
fn bad_abkowitz_input_is_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let time = "[time]\ntransient_periods = 10\nrecord_periods = 20\n";
    let cases: Vec<(&str, String, &str, &str)> = vec![
        (
            "no tp",
            ship_config(&SEA.replace("tp_s = 9.0\n", ""), &abkowitz(time)),
            "simulate",
            "needs tp_s",
        ),
        (
            "no height",
            ship_config(&SEA.replace("hs_m = 1.0\n", ""), &abkowitz(time)),
            "simulate",
            "needs the significant wave height",
        ),
        (
            "initial",
            ship_config(SEA, &abkowitz(&format!("{time}[initial]\ny = 0.1\n"))),
            "simulate",
            "key `initial`",
        ),
        (
            "lyapunov",
            ship_config(
                SEA,
                &abkowitz(&format!("{time}[lyapunov]\nenabled = true\n")),
            ),
            "simulate",
            "key `lyapunov.enabled`",
        ),
        (
            "duffing",
            abkowitz(&format!(
                "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.5\n\
                 [forcing]\nomega = 1.2\n{time}"
            )),
            "simulate",
            "key `simulate.equation`",
        ),
        (
            "monte carlo",
            ship_config(
                SEA,
                &abkowitz(&format!("{time}[monte_carlo]\nmembers = 4\nseed = 1\n")),
            ),
            "sweep",
            "key `simulate.equation`",
        ),
    ];
    for (what, text, cmd, needle) in cases {
        assert_bad_input(tmp.path(), what, &text, cmd, needle);
    }
}
