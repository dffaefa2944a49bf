//! Issue 14's remaining figure defects: smooth phase planes of the shipped Figs 5, 7 and 8
//! configs, no Poincaré points under an irregular sea, the Abkowitz ship's figure set, and
//! the `compare` title.

use crate::common::{repo, yawdyn};
use std::path::Path;
use yawdyn::analysis::spectrum::{SpectrumOptions, power_spectrum_uniform};
use yawdyn::figures::Format;
use yawdyn::figures::simulate::{Forcing, simulate};

/// The red of the Poincaré points in the SVG figures.
const POINCARE_RED: &str = "#CD1414";

/// The columns `names` of a CSV file.
fn columns(path: &Path, names: &[&str]) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = names
        .iter()
        .map(|n| header.iter().position(|h| h == n).unwrap())
        .collect();
    let mut out = vec![Vec::new(); names.len()];
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        for (k, &i) in idx.iter().enumerate() {
            out[k].push(f[i].parse().unwrap());
        }
    }
    out
}

/// The largest distance, in pixels of a 960 × 470 px axes box spanning the data, of a sample
/// from the midpoint of its two neighbours: how far the polyline through the samples bends
/// at a vertex (a few pixels or more is a visible corner).
fn corner_px(x: &[f64], y: &[f64]) -> f64 {
    let span = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &q| {
                (a.min(q), b.max(q))
            });
        (lo, hi - lo)
    };
    let ((x0, w), (y0, h)) = (span(x), span(y));
    let px = |i: usize| ((x[i] - x0) / w * 960.0, (y[i] - y0) / h * 470.0);
    (1..x.len() - 1)
        .map(|i| {
            let (a, b, c) = (px(i - 1), px(i), px(i + 1));
            (b.0 - 0.5 * (a.0 + c.0)).hypot(b.1 - 0.5 * (a.1 + c.1))
        })
        .fold(0.0, f64::max)
}

/// Every shipped time-history config of the paper (Figs 5(b-d), 7, 8-10) samples its
/// phase plane densely enough that the drawn curve has no visible corners (Fig 8(a) at
/// Ω = 0.3255 had 25 px corners at 64 samples per period; 256 give under 2).
#[test]
fn shipped_phase_planes_are_smooth() {
    let tmp = tempfile::tempdir().unwrap();
    let mut configs: Vec<String> = std::fs::read_dir(repo("configs/paper"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("fig7-") || n.starts_with("fig8-") || n == "fig5bcd.toml")
        .collect();
    configs.sort();
    assert!(configs.len() >= 7, "{configs:?}");
    for name in configs {
        let out = tmp.path().join(&name);
        yawdyn()
            .args(["simulate", "-q", "--set", "output.figures=[]", "--out"])
            .arg(&out)
            .arg(repo(&format!("configs/paper/{name}")))
            .assert()
            .success();
        let c = columns(&out.join("timeseries.csv"), &["y", "ydot"]);
        let corner = corner_px(&c[0], &c[1]);
        assert!(corner < 3.0, "{name}: corners of {corner:.1} px");
    }
}

/// The corner measure sees a coarse circle and not a fine one.
#[test]
fn the_corner_measure_sees_polygons() {
    let circle = |n: usize| -> (Vec<f64>, Vec<f64>) {
        (0..=2 * n)
            .map(|k| {
                let a = std::f64::consts::TAU * k as f64 / n as f64;
                (a.cos(), a.sin())
            })
            .unzip()
    };
    let (x, y) = circle(16);
    assert!(corner_px(&x, &y) > 10.0);
    let (x, y) = circle(512);
    assert!(corner_px(&x, &y) < 0.5);
}

/// A periodic run's four figures as SVG text, and an irregular one's, from the same samples.
fn simulate_svgs(forcing: Forcing) -> Vec<(String, String)> {
    let tmp = tempfile::tempdir().unwrap();
    let omega = 1.0;
    let dt = std::f64::consts::TAU / omega / 64.0;
    let samples: Vec<(f64, [f64; 2])> = (0..=64 * 20)
        .map(|k| {
            let t = k as f64 * dt;
            (t, [t.cos() + 0.3 * (2.7 * t).cos(), -t.sin()])
        })
        .collect();
    let poincare: Vec<(f64, [f64; 2])> = samples.iter().step_by(64).copied().collect();
    let y: Vec<f64> = samples[..samples.len() - 1]
        .iter()
        .map(|s| s.1[0])
        .collect();
    let spectrum = power_spectrum_uniform(&y, dt, omega, &SpectrumOptions::default()).unwrap();
    simulate(
        tmp.path(),
        &[Format::Svg],
        "test run",
        omega,
        forcing,
        &samples,
        &poincare,
        &spectrum,
    )
    .unwrap();
    ["overview", "phase_plane", "time_history", "spectrum"]
        .into_iter()
        .map(|f| {
            (
                f.to_string(),
                std::fs::read_to_string(tmp.path().join(format!("{f}.svg"))).unwrap(),
            )
        })
        .collect()
}

/// An irregular sea has no forcing period: its overview and phase plane draw no Poincaré
/// points and do not name them; a periodic run's do.
#[test]
fn irregular_seas_draw_no_poincare_points() {
    for (name, svg) in simulate_svgs(Forcing::Periodic) {
        if name == "overview" || name == "phase_plane" {
            assert!(svg.contains(POINCARE_RED), "{name}: the points are drawn");
            assert!(svg.contains("Poincaré"), "{name}: and named");
        }
    }
    for (name, svg) in simulate_svgs(Forcing::Irregular) {
        assert!(!svg.contains(POINCARE_RED), "{name}: red Poincaré points");
        assert!(!svg.contains("Poincaré"), "{name}: names Poincaré points");
        if name == "time_history" {
            assert!(svg.contains("peak periods"), "{name}: counts peak periods");
        }
        if name == "spectrum" {
            assert!(
                svg.contains("ω/Ω_peak"),
                "{name}: against the peak frequency"
            );
        }
    }
}

/// `yawdyn simulate` on the shipped irregular-sea config draws no Poincaré points.
#[test]
fn the_jonswap_config_overview_has_no_poincare_points() {
    let tmp = tempfile::tempdir().unwrap();
    yawdyn()
        .args(["simulate", "-q", "--out"])
        .arg(tmp.path())
        .arg(repo("configs/seas/jonswap-rough.toml"))
        .args([
            "--set",
            "time.transient_periods=20",
            "--set",
            "time.record_periods=40",
            "--set",
            "output.figures=[\"svg\"]",
        ])
        .assert()
        .success();
    for f in ["overview.svg", "phase_plane.svg"] {
        let svg = std::fs::read_to_string(tmp.path().join(f)).unwrap();
        assert!(!svg.contains(POINCARE_RED), "{f}");
        assert!(!svg.contains("Poincaré"), "{f}");
    }
}

/// The Abkowitz ship's run writes the overview set (time history of yaw rate, heading and
/// rudder; phase plane; spectrum; overview) and its sea spectrum, as PNG and SVG.
#[test]
fn the_abkowitz_simulate_run_writes_its_figures() {
    let tmp = tempfile::tempdir().unwrap();
    yawdyn()
        .args(["simulate", "-q", "--out"])
        .arg(tmp.path())
        .arg(repo("configs/seas/abkowitz-jonswap.toml"))
        .args([
            "--set",
            "time.transient_periods=10",
            "--set",
            "time.record_periods=40",
            "--set",
            "wave.components=60",
            "--set",
            "output.figures=[\"png\", \"svg\"]",
        ])
        .assert()
        .success();
    for stem in [
        "time_history",
        "phase_plane",
        "spectrum",
        "overview",
        "sea_spectrum",
    ] {
        let png = std::fs::read(tmp.path().join(format!("{stem}.png"))).unwrap();
        assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "{stem}.png");
        let svg = std::fs::read_to_string(tmp.path().join(format!("{stem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg"), "{stem}.svg");
        assert!(!svg.contains("Poincaré"), "{stem}.svg");
    }
    let th = std::fs::read_to_string(tmp.path().join("time_history.svg")).unwrap();
    for label in [
        "yaw rate r (deg/s)",
        "heading ψ (deg)",
        "rudder δ (deg)",
        "time (s)",
    ] {
        assert!(th.contains(label), "time_history.svg lacks {label}");
    }
    let sea = std::fs::read_to_string(tmp.path().join("sea_spectrum.svg")).unwrap();
    assert!(
        sea.contains("yaw rate r, sampled"),
        "the ship's response is r"
    );
    assert!(!sea.contains("response y"), "not Eq 17's y");
}

/// `compare`'s figures say "Eq 15 vs Abkowitz" once, with the T3 variant.
#[test]
fn the_compare_title_does_not_repeat_itself() {
    let tmp = tempfile::tempdir().unwrap();
    yawdyn()
        .args(["compare", "-q", "--out"])
        .arg(tmp.path())
        .arg(repo("configs/abkowitz/compare-paper.toml"))
        .args(["--set", "output.figures=[\"svg\"]"])
        .assert()
        .success();
    for (f, t3) in [
        ("compare_paper.svg", "T3 paper"),
        ("compare_corrected.svg", "T3 corrected"),
    ] {
        let svg = std::fs::read_to_string(tmp.path().join(f)).unwrap();
        assert_eq!(svg.matches("Abkowitz,").count(), 1, "{f}: title once");
        assert_eq!(svg.matches("Eq 15 vs").count(), 1, "{f}: title once");
        assert!(svg.contains(t3), "{f}: names {t3}");
    }
}
