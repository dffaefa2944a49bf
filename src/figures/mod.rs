//! Figures, at the edge: PNG or SVG files drawn from the same result values the CSV writers
//! read (feature `plot`, on by default; the numerical modules never import this one).
//!
//! - [`chart`]: the figure API (a [`chart::Figure`] and its [`chart::Series`]) and its two
//!   backends, chosen by the file's extension; [`font`]: the embedded DejaVu Sans.
//! - [`simulate`], [`sweep`], [`map`], [`basins`], [`ensemble`], [`hbm`], [`abkowitz`]: each
//!   command's figures.
//!
//! [`Format`] names the formats (`[output] figures = ["png", "svg"]`); [`paths`] gives the
//! files of one figure.

pub mod abkowitz;
pub mod basins;
pub mod chart;
pub mod ensemble;
pub mod font;
pub mod hbm;
pub mod map;
pub mod simulate;
pub mod sweep;

pub use crate::output::FigureFormat as Format;
pub use chart::PlotError;

use std::path::{Path, PathBuf};

/// The axis label of the nondimensional forcing frequency Ω, the same in every command's
/// figures (`sweep`, `map`, `hbm`): the swept parameter's own label, `"Ω [-]"`.
pub fn omega_label() -> &'static str {
    crate::sweep::SweepParameter::Omega.label()
}

/// The files of figure `stem` in `dir`, one per format (`dir/stem.png`, `dir/stem.svg`).
pub fn paths(dir: &Path, stem: &str, formats: &[Format]) -> Vec<PathBuf> {
    formats
        .iter()
        .map(|f| dir.join(format!("{stem}.{}", f.extension())))
        .collect()
}

#[cfg(test)]
mod tests {
    /// Issue 14 (reviewer): sweep figures said "Ω [-]", hbm figures "Ω (forcing frequency)".
    #[test]
    fn one_forcing_frequency_label() {
        assert_eq!(super::omega_label(), "Ω [-]");
        assert_eq!(
            super::sweep::PlotOptions::default().param_label,
            super::omega_label()
        );
    }
}
