//! Renders the figures of the paper's Figs 8-10 (Eq 17 with γ = 0.05, α1 = 0.1, α2 = 0.5,
//! Δ = 0.01, F = 0.5 at Ω = 0.3255, 0.633, 1.1, 1.8) with the plotting layer, as single figures
//! and as 2 × 2 panels, plus a demo of every series style.
//!
//! `cargo run --example plot_gallery [OUTPUT_DIR]` (default: a `yawdyn-gallery` folder in the
//! system temporary directory).

use std::f64::consts::TAU;
use std::path::PathBuf;
use yawdyn::analysis::spectrum::{SpectrumOptions, power_spectrum};
use yawdyn::figures::chart::{self as plot, Figure, MarkerShape, Rgb, Series, Style};
use yawdyn::integrate::{DriveOptions, Rk4, Sampler, State, integrate};
use yawdyn::models::{Duffing, DuffingParams};

struct Run {
    omega: f64,
    t: Vec<f64>,
    y: Vec<f64>,
    v: Vec<f64>,
    py: Vec<f64>,
    pv: Vec<f64>,
}

/// Integrates Eq 17 at `omega`: `transient` periods discarded, then `periods` periods sampled
/// `per_period` times each, with the Poincaré points at the period boundaries.
fn run(p: DuffingParams, omega: f64, transient: usize, periods: usize, per_period: usize) -> Run {
    let model = Duffing::new(p, omega);
    let period = TAU / omega;
    let mut rk = Rk4::new(period / 256.0).expect("step");
    let t_first = transient as f64 * period;
    let samples = Sampler::new(
        t_first,
        period / per_period as f64,
        periods * per_period + 1,
    );
    let strobe = Sampler::new(t_first, period, periods + 1);
    let mut obs = (samples, strobe);
    let t_end = t_first + periods as f64 * period;
    integrate(
        &model,
        &mut rk,
        0.0,
        &State::<2>::new(0.0, 0.0),
        t_end,
        &mut obs,
        &DriveOptions::default(),
    )
    .expect("integration");
    let (samples, strobe) = obs;
    Run {
        omega,
        t: samples.samples.iter().map(|s| s.0).collect(),
        y: samples.samples.iter().map(|s| s.1[0]).collect(),
        v: samples.samples.iter().map(|s| s.1[1]).collect(),
        py: strobe.samples.iter().map(|s| s.1[0]).collect(),
        pv: strobe.samples.iter().map(|s| s.1[1]).collect(),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args_os()
        .nth(1)
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("yawdyn-gallery"));
    std::fs::create_dir_all(&dir)?;
    let p = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    };
    let omegas = [0.3255, 0.633, 1.1, 1.8];
    let letters = ["(a)", "(b)", "(c)", "(d)"];
    let runs: Vec<Run> = omegas.iter().map(|&w| run(p, w, 400, 256, 128)).collect();

    let mut hist = Vec::new();
    let mut phase = Vec::new();
    let mut spectra = Vec::new();
    for r in &runs {
        let s = power_spectrum(&r.t, &r.y, r.omega, &SpectrumOptions::default())?;
        spectra.push(s);
    }
    for ((r, s), l) in runs.iter().zip(&spectra).zip(letters) {
        // The time history shows the last 40 forcing periods.
        let keep = (40 * 128 + 1).min(r.t.len());
        let from = r.t.len() - keep;
        let title = format!("{l} Ω = {}", r.omega);
        let th = plot::time_history_figure(&r.t[from..], &r.y[from..], title.clone());
        let pp = plot::phase_plane_figure(&r.y, &r.v, &r.py, &r.pv, title.clone());
        let ps = plot::spectrum_figure(s, 4.0, title);
        let tag = format!("{}", r.omega).replace('.', "_");
        plot::draw(dir.join(format!("time_history_{tag}.png")), &th.0, &th.1)?;
        plot::draw(dir.join(format!("phase_plane_{tag}.png")), &pp.0, &pp.1)?;
        plot::draw(dir.join(format!("spectrum_{tag}.png")), &ps.0, &ps.1)?;
        hist.push(th);
        phase.push(pp);
    }
    let spec_panels: Vec<_> = spectra
        .iter()
        .zip(letters)
        .zip(&omegas)
        .map(|((s, l), w)| plot::spectrum_figure(s, 4.0, format!("{l} Ω = {w}")))
        .collect();
    // Fig 5(b)-(d) style: one run's three figures side by side, smaller cells.
    let r = &runs[1];
    let keep = (40 * 128 + 1).min(r.t.len());
    let from = r.t.len() - keep;
    let mut row = vec![
        plot::time_history_figure(&r.t[from..], &r.y[from..], "(b) time history"),
        plot::phase_plane_figure(&r.y, &r.v, &r.py, &r.pv, "(c) phase plane"),
        plot::spectrum_figure(&spectra[1], 4.0, "(d) power spectrum"),
    ];
    for (f, _) in &mut row {
        f.size = (800, 600);
    }
    plot::draw_panels(dir.join("overview_0_633.png"), 1, 3, &row)?;
    plot::draw_panels(dir.join("fig08_time_histories.png"), 2, 2, &hist)?;
    plot::draw_panels(dir.join("fig09_phase_planes.png"), 2, 2, &phase)?;
    plot::draw_panels(dir.join("fig10_spectra.png"), 2, 2, &spec_panels)?;

    // Every style on one figure.
    let x: Vec<f64> = (0..=200).map(|i| i as f64 * 0.05).collect();
    let f = |a: f64| {
        x.iter()
            .map(|x| (x + a).sin() + 0.4 * a)
            .collect::<Vec<f64>>()
    };
    let (y0, y1, y2, y3, y4, y5) = (f(0.0), f(1.0), f(2.0), f(3.0), f(4.0), f(5.0));
    let every10 = |y: &[f64]| -> (Vec<f64>, Vec<f64>) {
        (
            x.iter().step_by(10).copied().collect(),
            y.iter().step_by(10).copied().collect(),
        )
    };
    let (x2, y2s) = every10(&y2);
    let (x3, y3s) = every10(&y3);
    let (x4, y4s) = every10(&y4);
    let (x5, y5s) = every10(&y5);
    let styles = vec![
        Series::new(
            &x,
            &y0,
            Style::Line {
                color: Rgb::BLUE,
                width: 2,
            },
        )
        .with_label("Line"),
        Series::new(
            &x,
            &y1,
            Style::Dashed {
                color: Rgb::RED,
                width: 2,
                dash: 14,
                gap: 8,
            },
        )
        .with_label("Dashed"),
        Series::new(
            x2,
            y2s,
            Style::Points {
                color: Rgb::BLACK,
                radius: 5,
            },
        )
        .with_label("Points"),
        Series::new(
            x3,
            y3s,
            Style::Markers {
                color: Rgb::BLUE,
                shape: MarkerShape::Circle,
                size: 16,
                width: 2,
            },
        )
        .with_label("Markers: circle"),
        Series::new(
            x4,
            y4s,
            Style::Markers {
                color: Rgb::RED,
                shape: MarkerShape::Cross,
                size: 16,
                width: 2,
            },
        )
        .with_label("Markers: cross"),
        Series::new(
            x5,
            y5s,
            Style::Markers {
                color: Rgb::RED,
                shape: MarkerShape::Star,
                size: 18,
                width: 2,
            },
        )
        .with_label("Markers: star"),
    ];
    let fig = Figure {
        x_range: Some((0.0, 10.0)),
        y_range: Some((-1.5, 3.6)),
        legend: plot::LegendPosition::UpperLeft,
        ..Figure::new("Series styles", "x", "y")
    };
    plot::draw(dir.join("styles.png"), &fig, &styles)?;
    println!("figures written to {}", dir.display());
    Ok(())
}
