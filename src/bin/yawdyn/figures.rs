//! The PNGs of each subcommand, drawn from the same values the CSV files hold.

use std::path::Path;
use yawdyn::analysis::spectrum::Spectrum;
use yawdyn::config::Common;
use yawdyn::output::plot::{
    self, draw_panels, phase_plane_figure, spectrum_figure, time_history_figure,
};
use yawdyn::run::simulate::Simulation;

/// Largest ω/Ω shown in spectra: the forcing and its first few harmonics and subharmonics.
const SPECTRUM_MAX_RATIO: f64 = 5.0;

/// `time_history.png`, `phase_plane.png`, `spectrum.png` and the three side by side in
/// `overview.png`.
pub fn simulate(
    spec: &Common,
    sim: &Simulation,
    spectrum: &Spectrum,
    dir: &Path,
) -> Result<(), plot::PlotError> {
    let t: Vec<f64> = sim.samples.iter().map(|s| s.0).collect();
    let y: Vec<f64> = sim.samples.iter().map(|s| s.1[0]).collect();
    let v: Vec<f64> = sim.samples.iter().map(|s| s.1[1]).collect();
    let py: Vec<f64> = sim.poincare.iter().map(|s| s.1[0]).collect();
    let pv: Vec<f64> = sim.poincare.iter().map(|s| s.1[1]).collect();
    let tag = format!("{}, Ω = {}", spec.title, sim.omega);
    let th = time_history_figure(&t, &y, format!("Time history — {tag}"));
    let pp = phase_plane_figure(&y, &v, &py, &pv, format!("Phase plane — {tag}"));
    let ps = spectrum_figure(
        spectrum,
        SPECTRUM_MAX_RATIO,
        format!("Power spectrum — {tag}"),
    );
    plot::draw(dir.join("time_history.png"), &th.0, &th.1)?;
    plot::draw(dir.join("phase_plane.png"), &pp.0, &pp.1)?;
    plot::draw(dir.join("spectrum.png"), &ps.0, &ps.1)?;
    let short = |mut f: plot::Figure, what: &str| {
        f.title = what.into();
        f
    };
    draw_panels(
        dir.join("overview.png"),
        1,
        3,
        &[
            (short(th.0, "(a) time history"), th.1),
            (short(pp.0, "(b) phase plane, Poincaré points"), pp.1),
            (short(ps.0, "(c) power spectrum"), ps.1),
        ],
    )
}
