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
    let tag = format!("{title}, Ω = {omega}");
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
                (short(pp.0, "(b) phase plane, Poincaré points"), pp.1),
                (short(ps.0, "(c) power spectrum"), ps.1),
            ],
        )?;
    }
    Ok(())
}
