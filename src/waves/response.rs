//! The results of a run under a sea, as plain data: the elevation and moment samples, the
//! statistics by variable, the forcing and response spectra, and the sea as realised. Made by
//! `crate::run::simulate::sea_response`, written by `crate::output::simulate`, drawn by
//! `crate::figures::simulate` (which therefore import nothing of the run or config layers).

use super::stats::ResponseStats;

/// One variable's statistics under a sea.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct VariableStats {
    /// The column it is computed from: `y`, `r_deg_s`, `eta_m` or `wave_moment_F`.
    pub variable: &'static str,
    /// The statistics; periods in seconds.
    #[serde(flatten)]
    pub stats: ResponseStats,
}

/// The forcing and response spectra of a run under a sea: the sampled spectrum (Hann window,
/// mean removed; densities `power / Δω`) averaged over blocks of [`SeaSpectra::block_bins`]
/// consecutive bins (the realisation is a line spectrum: a long record resolves its
/// components, so a density is read over bands holding several of them), the target and the
/// linear prediction averaged over the same bins.
#[derive(Debug, Clone, PartialEq)]
pub struct SeaSpectra {
    /// Bins per block.
    pub block_bins: usize,
    /// Frequency in Eq 17's units (rad per unit of Eq 17's time): the block's mean bin
    /// frequency.
    pub omega: Vec<f64>,
    /// The same in rad/s (encounter frequency).
    pub omega_rad_s: Vec<f64>,
    /// The target forcing density `S_F(ω) = (F/f)² S_e(ω/T)/T` (`None` for `regular` and in
    /// following seas beyond the monotone branch).
    pub forcing_target: Option<Vec<f64>>,
    /// The sampled density of the forcing `F(t)`.
    pub forcing: Vec<f64>,
    /// The sampled density of the response `y`.
    pub response: Vec<f64>,
    /// The linear prediction `|H(ω)|² S_F(ω)`, `H = 1/(α1 − ω² + iγω)` (Eq 17 linearised
    /// about y = 0), from the sampled forcing bin by bin (so that the record's own scatter,
    /// the beating of close components, cancels: a deviation from `response` is the
    /// nonlinearity or the offset Δ, not the sampling).
    pub response_linear: Vec<f64>,
}

/// What a run under `[wave] spectrum` adds to its simulation (`run::simulate::Simulation`).
#[derive(Debug, Clone, PartialEq)]
pub struct SeaResponse {
    /// The elevation η at each sample, m.
    pub eta_m: Vec<f64>,
    /// Eq 17's forcing `F(t) = (F/f) η` at each sample.
    pub moment: Vec<f64>,
    /// Statistics of `y`, `r_deg_s` (ship-derived), `eta_m`, `wave_moment_F` over the
    /// recorded window (whole reference periods: the closing sample left out).
    pub stats: Vec<VariableStats>,
    /// Forcing and response spectra.
    pub spectra: SeaSpectra,
    /// The sea as realised.
    pub description: SeaDescription,
}

/// The sea of a run as realised (what `run.toml` records).
#[derive(Debug, Clone, PartialEq)]
pub struct SeaDescription {
    /// `regular`, `pierson_moskowitz`, `bretschneider` or `jonswap`.
    pub spectrum: &'static str,
    /// Hs, m.
    pub hs_m: Option<f64>,
    /// The spectrum's peak period, s.
    pub tp_s: Option<f64>,
    /// JONSWAP's γ.
    pub gamma: Option<f64>,
    /// Heading, degrees.
    pub heading_deg: Option<f64>,
    /// Ship speed, m/s.
    pub speed_mps: f64,
    /// Components.
    pub components: usize,
    /// Seed.
    pub seed: Option<u64>,
    /// Cut-off range in wave frequency, rad/s.
    pub omega_range_rad_s: Option<[f64; 2]>,
    /// The realisation's own `4 sqrt(Σ a_i²/2)`, m.
    pub realised_hs_m: f64,
    /// F/f.
    pub force_per_m: f64,
    /// Seconds per unit of Eq 17's time.
    pub seconds_per_t: f64,
    /// The reference frequency Ω of the time span (Eq 17 units).
    pub reference_omega: f64,
}
