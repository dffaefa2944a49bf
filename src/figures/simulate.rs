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

/// What drives the run: a periodic forcing of period 2π/Ω (Poincaré points are meaningful,
/// the time unit of the time history is a forcing period), or an irregular sea (a spectrum of
/// many components: no single forcing period, so no Poincaré section; Ω is the sea's peak
/// encounter frequency).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Forcing {
    /// `F cos(Ω t)`: stroboscopic (Poincaré) points once per period.
    Periodic,
    /// A sea spectrum: no Poincaré points are drawn.
    Irregular,
}

impl Forcing {
    /// The period the time history counts in ("periods" or "peak periods").
    fn periods(self) -> &'static str {
        match self {
            Forcing::Periodic => "periods",
            Forcing::Irregular => "peak periods",
        }
    }

    /// The reference frequency's symbol in titles and axis labels.
    fn omega(self) -> &'static str {
        match self {
            Forcing::Periodic => "Ω",
            Forcing::Irregular => "Ω_peak",
        }
    }
}

/// The last [`TIME_HISTORY_PERIODS`] periods `2π/omega` of `t` (sorted): the index of the
/// first sample shown (one before the window, so that the line starts at its edge), and
/// whether the window is shorter than the record.
fn last_periods(t: &[f64], omega: f64) -> (usize, bool) {
    let t_end = t.last().copied().unwrap_or(0.0);
    let t_from = t_end - TIME_HISTORY_PERIODS * std::f64::consts::TAU / omega;
    let shown = t.partition_point(|&s| s < t_from);
    (shown.saturating_sub(1), shown > 0)
}

/// The first sample the phase plane draws: every sample under a periodic forcing (the
/// attractor, with its Poincaré points), the time history's window (from `first`) under an
/// irregular sea.
fn phase_plane_from(forcing: Forcing, first: usize) -> usize {
    match forcing {
        Forcing::Periodic => 0,
        Forcing::Irregular => first,
    }
}

/// The run's title with the reference frequency after it, unless the title already names it
/// ("…, Omega = 0.85").
fn tagged(title: &str, symbol: &str, omega: f64) -> String {
    let exact = omega.to_string();
    if title.contains(&format!("= {exact}")) {
        title.to_string()
    } else if exact.len() > 8 {
        // A computed frequency (a sea's peak): four significant digits.
        let digits = (3 - omega.abs().log10().floor() as i32).clamp(0, 12) as usize;
        format!("{title}, {symbol} ≈ {omega:.digits$}")
    } else {
        format!("{title}, {symbol} = {exact}")
    }
}

/// Writes the four figures into `dir` in each of `formats`; `samples` and `poincare` are
/// `(t, [y, y'])`, `title` names the run and `omega` is Ω. The time history shows the last
/// [`TIME_HISTORY_PERIODS`] forcing periods; the phase plane and the spectrum use every sample.
/// Under [`Forcing::Irregular`] `poincare` is not drawn, the labels say "peak", and the phase
/// plane shows the time history's window too (a long irregular record fills the plane with a
/// solid band).
#[allow(clippy::too_many_arguments)]
pub fn simulate(
    dir: &Path,
    formats: &[Format],
    title: &str,
    omega: f64,
    forcing: Forcing,
    samples: &[(f64, [f64; 2])],
    poincare: &[(f64, [f64; 2])],
    spectrum: &Spectrum,
) -> Result<(), PlotError> {
    let poincare = match forcing {
        Forcing::Periodic => poincare,
        Forcing::Irregular => &[],
    };
    let y: Vec<f64> = samples.iter().map(|s| s.1[0]).collect();
    let v: Vec<f64> = samples.iter().map(|s| s.1[1]).collect();
    let t_all: Vec<f64> = samples.iter().map(|s| s.0).collect();
    let (first, cut) = last_periods(&t_all, omega);
    let t = &t_all[first..];
    let yt = &y[first..];
    let th_what = if cut {
        format!("last {TIME_HISTORY_PERIODS} {}", forcing.periods())
    } else {
        "time history".to_string()
    };
    let py: Vec<f64> = poincare.iter().map(|s| s.1[0]).collect();
    let pv: Vec<f64> = poincare.iter().map(|s| s.1[1]).collect();
    let tag = tagged(title, forcing.omega(), omega);
    let overview_pp = if poincare.is_empty() {
        "(b) phase plane".to_string()
    } else {
        "(b) phase plane, Poincaré points (red)".to_string()
    };
    for &f in formats {
        let file = |stem: &str| dir.join(format!("{stem}.{}", f.extension()));
        let mut th = time_history_figure(t, yt, format!("Time history ({th_what}) — {tag}"));
        if cut {
            th.0.x_label = format!("{} ({th_what})", th.0.x_label);
        }
        let p0 = phase_plane_from(forcing, first);
        let pp_title = if p0 > 0 {
            format!("Phase plane ({th_what}) — {tag}")
        } else {
            format!("Phase plane — {tag}")
        };
        let pp = phase_plane_figure(&y[p0..], &v[p0..], &py, &pv, pp_title);
        let mut ps = spectrum_figure(
            spectrum,
            SPECTRUM_MAX_RATIO,
            format!("Power spectrum — {tag}"),
        );
        ps.0.x_label = format!("ω/{}", forcing.omega());
        plot::draw(file("time_history"), &th.0, &th.1)?;
        plot::draw(file("phase_plane"), &pp.0, &pp.1)?;
        plot::draw(file("spectrum"), &ps.0, &ps.1)?;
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
                        ..short(pp.0, &overview_pp)
                    },
                    pp.1,
                ),
                (short(ps.0, "(c) power spectrum"), ps.1),
            ],
        )?;
    }
    Ok(())
}

/// `fig` with the short panel title `what` (the overview's panels).
fn short(mut fig: plot::Figure, what: &str) -> plot::Figure {
    fig.title = what.into();
    fig
}

/// The Abkowitz ship's run (`equation = "abkowitz"`): `time_history` (yaw rate r, heading ψ
/// and rudder δ against time in seconds, the last [`TIME_HISTORY_PERIODS`] reference periods),
/// `phase_plane` (r = dψ/dt against ψ; under an irregular sea over the same window), `spectrum` (of r, against ω/Ω) and the three side by
/// side in `overview` (yaw rate, phase plane, spectrum), from the samples `timeseries.csv`
/// holds. `period` is the reference period in prime time, `time_unit_s` the seconds per prime
/// time unit. No Poincaré points: the ship's run records none.
#[allow(clippy::too_many_arguments)]
pub fn ship(
    dir: &Path,
    formats: &[Format],
    title: &str,
    omega: f64,
    forcing: Forcing,
    period: f64,
    time_unit_s: f64,
    samples: &[crate::abkowitz::sea::ShipSample],
    spectrum: &Spectrum,
) -> Result<(), PlotError> {
    use super::chart::{Figure, LegendPosition, Rgb, Series, Style};
    let t_all: Vec<f64> = samples.iter().map(|s| s.t).collect();
    let (first, cut) = last_periods(&t_all, std::f64::consts::TAU / period);
    let recent = &samples[first..];
    let t: Vec<f64> = recent.iter().map(|s| s.t * time_unit_s).collect();
    let deg_s = |r: f64| (r / time_unit_s).to_degrees();
    let r: Vec<f64> = recent.iter().map(|s| deg_s(s.x[2])).collect();
    let psi: Vec<f64> = recent.iter().map(|s| s.x[3].to_degrees()).collect();
    let delta: Vec<f64> = recent.iter().map(|s| s.delta.to_degrees()).collect();
    // The phase plane: under an irregular sea the time history's window, as in [`simulate`].
    let p0 = phase_plane_from(forcing, first);
    let r_pp: Vec<f64> = samples[p0..].iter().map(|s| deg_s(s.x[2])).collect();
    let psi_pp: Vec<f64> = samples[p0..].iter().map(|s| s.x[3].to_degrees()).collect();
    let x_label = if cut {
        format!(
            "time (s) (last {TIME_HISTORY_PERIODS} {})",
            forcing.periods()
        )
    } else {
        "time (s)".to_string()
    };
    let tag = tagged(title, forcing.omega(), omega);
    let x_range = plot_range(&t);
    let panel = |name: &str, y_label: &str| Figure {
        x_range,
        legend: LegendPosition::Hidden,
        ..Figure::new(name, x_label.clone(), y_label)
    };
    let line = |color| Style::Line { color, width: 2 };
    let history = [
        (
            panel(
                &format!("Yaw rate, heading and rudder — {tag}"),
                "yaw rate r (deg/s)",
            ),
            vec![Series::new(&t[..], &r[..], line(Rgb::BLUE))],
        ),
        (
            panel("", "heading ψ (deg)"),
            vec![Series::new(&t[..], &psi[..], line(Rgb::BLUE))],
        ),
        (
            panel("", "rudder δ (deg)"),
            vec![Series::new(&t[..], &delta[..], line(Rgb::BLUE))],
        ),
    ];
    let pp = Figure {
        legend: LegendPosition::Hidden,
        ..Figure::new(
            if p0 > 0 {
                format!(
                    "Phase plane (last {TIME_HISTORY_PERIODS} {}) — {tag}",
                    forcing.periods()
                )
            } else {
                format!("Phase plane — {tag}")
            },
            "heading ψ (deg)",
            "yaw rate r = dψ/dt (deg/s)",
        )
    };
    let pp_series = vec![Series::new(
        &psi_pp[..],
        &r_pp[..],
        Style::Line {
            color: Rgb::LIGHT_BLUE,
            width: 1,
        },
    )];
    let mut ps = spectrum_figure(
        spectrum,
        SPECTRUM_MAX_RATIO,
        format!("Power spectrum of the yaw rate r — {tag}"),
    );
    ps.0.x_label = format!("ω/{}", forcing.omega());
    for &f in formats {
        let file = |stem: &str| dir.join(format!("{stem}.{}", f.extension()));
        draw_panels(file("time_history"), 3, 1, &history)?;
        plot::draw(file("phase_plane"), &pp, &pp_series)?;
        plot::draw(file("spectrum"), &ps.0, &ps.1)?;
        draw_panels(
            file("overview"),
            1,
            3,
            &[
                (
                    Figure {
                        title: "(a) yaw rate".into(),
                        ..history[0].0.clone()
                    },
                    history[0].1.clone(),
                ),
                (short(pp.clone(), "(b) phase plane"), pp_series.clone()),
                (short(ps.0.clone(), "(c) power spectrum of r"), ps.1.clone()),
            ],
        )?;
    }
    Ok(())
}

/// `(lo, hi)` of the finite values of `v`, `None` when there are none or they are all equal.
fn plot_range(v: &[f64]) -> Option<(f64, f64)> {
    let (lo, hi) = v
        .iter()
        .filter(|x| x.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    (lo < hi).then_some((lo, hi))
}

/// Under `[wave] spectrum`: `sea_spectrum` — the forcing spectrum (target and sampled) beside
/// the response spectrum (sampled, and the linear prediction `|H|²` × the sampled forcing), log scale, against
/// the encounter frequency in rad/s.
/// `ship`: the Abkowitz ship's run (the forcing is Eq 15's f, the response the yaw rate r and
/// the linear prediction Nomoto's); else Eq 17's (forcing F, response y).
pub fn sea(
    dir: &Path,
    formats: &[Format],
    title: &str,
    r: &crate::waves::response::SeaResponse,
    ship: bool,
) -> Result<(), PlotError> {
    let (forcing, response, target, linear) = if ship {
        (
            "forcing f, sampled",
            "yaw rate r, sampled",
            "forcing S_f, target",
            "Nomoto |H|² × sampled forcing",
        )
    } else {
        (
            "forcing F, sampled",
            "response y, sampled",
            "forcing S_F, target",
            "linear |H|² × sampled forcing",
        )
    };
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
        Series::new(x, floor(cut(&s.forcing)), line(Rgb(150, 150, 150), 1)).with_label(forcing),
        Series::new(x, floor(cut(&s.response)), line(Rgb::BLUE, 2)).with_label(response),
    ];
    if let Some(t) = &s.forcing_target {
        series.push(Series::new(x, floor(cut(t)), line(Rgb(0, 0, 0), 2)).with_label(target));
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
        .with_label(linear),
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

#[cfg(test)]
mod phase_window_tests {
    use super::*;

    #[test]
    fn an_irregular_phase_plane_shows_the_time_history_window() {
        let t: Vec<f64> = (0..=1000).map(|i| i as f64 * 0.1).collect();
        let (first, cut) = last_periods(&t, std::f64::consts::TAU);
        assert!(cut && first > 0);
        // 12 periods of 2π/Ω = 1 at 10 samples each (121 samples from t = 88 to 100), plus the
        // one before the window.
        assert_eq!(t.len() - first, 122);
        assert_eq!(phase_plane_from(Forcing::Irregular, first), first);
        assert_eq!(phase_plane_from(Forcing::Periodic, first), 0);
    }
}
