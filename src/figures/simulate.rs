//! The figures of one time integration (`yawdyn simulate`): `time_history`, `phase_plane`,
//! `spectrum` and the three side by side in `overview`, drawn from the samples and Poincaré
//! points the CSV files hold.

use super::Format;
use super::chart::{
    self as plot, PlotError, draw_panels, phase_plane_figure, spectrum_figure, time_history_figure,
};
use crate::analysis::spectrum::Spectrum;
use std::path::Path;

/// Largest ω/Ω shown in spectra: the forcing and its first few harmonics and subharmonics.
const SPECTRUM_MAX_RATIO: f64 = 5.0;

/// Forcing periods shown in the time histories: the last ones of the recorded window, so that
/// a long record shows its waveform instead of a solid band (the CSV has every sample).
pub const TIME_HISTORY_PERIODS: f64 = 12.0;

/// Writes the four figures into `dir` in each of `formats`; `samples` and `poincare` are
/// `(t, [y, y'])`, `title` names the run and `omega` is Ω. The time history shows the last
/// [`TIME_HISTORY_PERIODS`] forcing periods; the phase plane and the spectrum use every sample.
pub fn simulate(
    dir: &Path,
    formats: &[Format],
    title: &str,
    omega: f64,
    samples: &[(f64, [f64; 2])],
    poincare: &[(f64, [f64; 2])],
    spectrum: &Spectrum,
) -> Result<(), PlotError> {
    let y: Vec<f64> = samples.iter().map(|s| s.1[0]).collect();
    let v: Vec<f64> = samples.iter().map(|s| s.1[1]).collect();
    let t_end = samples.last().map_or(0.0, |s| s.0);
    let t_from = t_end - TIME_HISTORY_PERIODS * std::f64::consts::TAU / omega;
    let shown = samples.partition_point(|s| s.0 < t_from);
    let recent = &samples[shown.saturating_sub(1)..];
    let t: Vec<f64> = recent.iter().map(|s| s.0).collect();
    let yt: Vec<f64> = recent.iter().map(|s| s.1[0]).collect();
    let th_what = if shown > 0 {
        format!("last {TIME_HISTORY_PERIODS} periods")
    } else {
        "time history".to_string()
    };
    let py: Vec<f64> = poincare.iter().map(|s| s.1[0]).collect();
    let pv: Vec<f64> = poincare.iter().map(|s| s.1[1]).collect();
    // Ω after the run's title, unless the title already names it ("…, Omega = 0.85").
    let tag = if title.contains(&format!("= {omega}")) {
        title.to_string()
    } else {
        format!("{title}, Ω = {omega}")
    };
    for &f in formats {
        let file = |stem: &str| dir.join(format!("{stem}.{}", f.extension()));
        let mut th = time_history_figure(&t, &yt, format!("Time history ({th_what}) — {tag}"));
        if shown > 0 {
            th.0.x_label = format!("{} ({th_what})", th.0.x_label);
        }
        let pp = phase_plane_figure(&y, &v, &py, &pv, format!("Phase plane — {tag}"));
        let ps = spectrum_figure(
            spectrum,
            SPECTRUM_MAX_RATIO,
            format!("Power spectrum — {tag}"),
        );
        plot::draw(file("time_history"), &th.0, &th.1)?;
        plot::draw(file("phase_plane"), &pp.0, &pp.1)?;
        plot::draw(file("spectrum"), &ps.0, &ps.1)?;
        let short = |mut fig: plot::Figure, what: &str| {
            fig.title = what.into();
            fig
        };
        draw_panels(
            file("overview"),
            1,
            3,
            &[
                (short(th.0, "(a) time history"), th.1),
                // No legend, so that the three axes line up: the title names the dots.
                (
                    plot::Figure {
                        legend: plot::LegendPosition::Hidden,
                        ..short(pp.0, "(b) phase plane, Poincaré points (red)")
                    },
                    pp.1,
                ),
                (short(ps.0, "(c) power spectrum"), ps.1),
            ],
        )?;
    }
    Ok(())
}

/// Under `[wave] spectrum`: `sea_spectrum` — the forcing spectrum (target and sampled) beside
/// the response spectrum (sampled, and the linear prediction `|H|²` × the sampled forcing), log scale, against
/// the encounter frequency in rad/s.
pub fn sea(
    dir: &Path,
    formats: &[Format],
    title: &str,
    r: &crate::waves::response::SeaResponse,
) -> Result<(), PlotError> {
    use super::chart::{Figure, LegendPosition, Rgb, Series, Style};
    let s = &r.spectra;
    // Up to the highest frequency with a forcing density above 1e-4 of its peak (at least
    // three times the peak), so the figure shows the sea, not the empty Nyquist range.
    let peak = s.forcing.iter().fold(0.0_f64, |m, &v| m.max(v));
    let k_peak = s.forcing.iter().position(|&v| v == peak).unwrap_or(0);
    let last = s
        .forcing
        .iter()
        .rposition(|&v| v > 1e-4 * peak)
        .unwrap_or(s.omega.len().saturating_sub(1))
        .max(3 * k_peak)
        .min(s.omega.len().saturating_sub(1));
    let x = &s.omega_rad_s[1..=last.max(1)];
    let cut = |v: &[f64]| v[1..=last.max(1)].to_vec();
    let floor = |v: Vec<f64>| {
        let top = v.iter().fold(0.0_f64, |m, &a| m.max(a));
        v.into_iter()
            .map(|a| a.max(1e-12 * top))
            .collect::<Vec<f64>>()
    };
    let line = |color, width| Style::Line { color, width };
    let mut series = vec![
        Series::new(x, floor(cut(&s.forcing)), line(Rgb(150, 150, 150), 1))
            .with_label("forcing F, sampled"),
        Series::new(x, floor(cut(&s.response)), line(Rgb::BLUE, 2))
            .with_label("response y, sampled"),
    ];
    if let Some(t) = &s.forcing_target {
        series.push(
            Series::new(x, floor(cut(t)), line(Rgb(0, 0, 0), 2)).with_label("forcing S_F, target"),
        );
    }
    series.push(
        Series::new(
            x,
            floor(cut(&s.response_linear)),
            Style::Dashed {
                color: Rgb(200, 30, 30),
                width: 2,
                dash: 8,
                gap: 5,
            },
        )
        .with_label("linear |H|² × sampled forcing"),
    );
    // The legend above the axes (the forcing fills the upper right); the unit is in
    // docs/outputs.md (per unit of Eq 17 frequency), the label kept short enough for the axis.
    let figure = Figure {
        log_y: true,
        legend: LegendPosition::Above,
        size: (1200, 900),
        ..Figure::new(
            format!("Forcing and response spectra — {title}"),
            "encounter frequency ω (rad/s)",
            "spectral density",
        )
    };
    for &f in formats {
        plot::draw(
            dir.join(format!("sea_spectrum.{}", f.extension())),
            &figure,
            &series,
        )?;
    }
    Ok(())
}
