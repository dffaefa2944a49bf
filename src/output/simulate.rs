//! The tables of one time integration (`yawdyn simulate`): `timeseries.csv`, `poincare.csv`
//! (the schema of [`crate::output::sweep`], with Ω as `param`), `spectrum.csv`, and the
//! `[resolved]` part of its `run.toml`. Columns and units: `docs/outputs.md`.

use super::sweep::{POINCARE_FILE, POINCARE_HEADER, poincare_row};
use super::{OutputError, csv_bytes, num, push_num, write_atomic};
use crate::abkowitz::sea::ShipSample;
use crate::analysis::spectrum::Spectrum;
use crate::integrate::Stats;
use crate::ship::Reduced;
use crate::waves::response::{SeaResponse, SeaSpectra, VariableStats};
use serde::Serialize;
use std::path::Path;

/// The dimensional columns of a ship-derived run (`t_s`, `r_rad_s`, `r_deg_s`).
#[derive(Debug, Clone, Copy)]
pub struct Dimensional<'a> {
    /// Seconds per unit of Eq 17's time (`L/U / ω`).
    pub seconds_per_t: f64,
    /// Seconds per prime time unit (`L/U`).
    pub time_unit_s: f64,
    /// The reduced model, for r from y.
    pub reduced: &'a Reduced,
}

impl Dimensional<'_> {
    /// The header of the dimensional columns.
    pub const HEADER: [&'static str; 3] = ["t_s", "r_rad_s", "r_deg_s"];

    fn cells(&self, t: f64, y: f64) -> [f64; 3] {
        let r = self.reduced.r_from_y(y) / self.time_unit_s;
        [t * self.seconds_per_t, r, r.to_degrees()]
    }
}

/// `timeseries.csv`: `t,y,ydot` (and the dimensional columns; under a sea, `eta_m` and
/// `wave_moment_F` last).
pub fn timeseries_csv(
    samples: &[(f64, [f64; 2])],
    dim: Option<&Dimensional>,
    sea: Option<&SeaResponse>,
) -> Vec<u8> {
    let mut header = vec!["t", "y", "ydot"];
    if dim.is_some() {
        header.extend(Dimensional::HEADER);
    }
    if sea.is_some() {
        header.extend(["eta_m", "wave_moment_F"]);
    }
    let rows = samples.iter().enumerate().map(|(k, (t, x))| {
        let mut r = vec![num(*t), num(x[0]), num(x[1])];
        if let Some(d) = dim {
            r.extend(d.cells(*t, x[0]).map(num));
        }
        if let Some(s) = sea {
            r.push(num(s.eta_m[k]));
            r.push(num(s.moment[k]));
        }
        r
    });
    csv_bytes(&header, rows)
}

/// The header of `sea_stats.csv`.
pub const SEA_STATS_HEADER: [&str; 16] = [
    "variable",
    "samples",
    "mean",
    "rms",
    "std_dev",
    "min",
    "max",
    "max_abs",
    "upcrossings",
    "zero_upcrossing_period_s",
    "waves",
    "significant_amplitude",
    "significant_amplitude_spectral",
    "threshold",
    "fraction_above",
    "fraction_abs_above",
];

fn opt(x: Option<f64>) -> String {
    x.map(num).unwrap_or_default()
}

/// `sea_stats.csv`: one row per variable (`y`, `r_deg_s`, `eta_m`, `wave_moment_F`).
pub fn sea_stats_csv(stats: &[VariableStats]) -> Vec<u8> {
    let rows = stats.iter().map(|v| {
        let s = &v.stats;
        vec![
            v.variable.to_string(),
            s.samples.to_string(),
            num(s.mean),
            num(s.rms),
            num(s.std_dev),
            num(s.min),
            num(s.max),
            num(s.max_abs),
            s.upcrossings.to_string(),
            opt(s.zero_upcrossing_period),
            s.waves.to_string(),
            opt(s.significant_amplitude),
            num(s.significant_amplitude_spectral),
            opt(s.threshold),
            opt(s.fraction_above),
            opt(s.fraction_abs_above),
        ]
    });
    csv_bytes(&SEA_STATS_HEADER, rows)
}

/// `sea_spectrum.csv`: `omega,omega_rad_s,S_F_target,S_F,S_y,S_y_linear` (densities per unit
/// of `omega`; the target column empty where undefined).
pub fn sea_spectrum_csv(s: &SeaSpectra) -> Vec<u8> {
    spectra_table(
        s,
        &[
            "omega",
            "omega_rad_s",
            "S_F_target",
            "S_F",
            "S_y",
            "S_y_linear",
        ],
    )
}

/// The header of the Abkowitz ship's `sea_spectrum.csv` (prime-time frequency; Eq 15's
/// forcing `f = η` and the yaw rate r).
pub const SHIP_SEA_SPECTRUM_HEADER: [&str; 6] = [
    "omega",
    "omega_rad_s",
    "S_f_target",
    "S_f",
    "S_r",
    "S_r_linear",
];

/// The rows of [`SeaSpectra`] under `header`.
fn spectra_table(s: &SeaSpectra, header: &[&str; 6]) -> Vec<u8> {
    let at = |v: &Option<Vec<f64>>, i: usize| opt(v.as_ref().map(|v| v[i]));
    let rows = (0..s.omega.len()).map(|i| {
        vec![
            num(s.omega[i]),
            num(s.omega_rad_s[i]),
            at(&s.forcing_target, i),
            num(s.forcing[i]),
            num(s.response[i]),
            num(s.response_linear[i]),
        ]
    });
    csv_bytes(header, rows)
}

/// `poincare.csv`: `param,direction,n,t,y,ydot` with `param` = Ω, `direction` = `independent`,
/// `n` counted from `first_period` (and the dimensional columns).
pub fn poincare_csv(
    omega: f64,
    first_period: u64,
    points: &[(f64, [f64; 2])],
    dim: Option<&Dimensional>,
) -> Vec<u8> {
    let mut s = String::from(POINCARE_HEADER);
    if dim.is_some() {
        for h in Dimensional::HEADER {
            s.push(',');
            s.push_str(h);
        }
    }
    s.push('\n');
    for (k, (t, x)) in points.iter().enumerate() {
        poincare_row(
            &mut s,
            omega,
            "independent",
            first_period + k as u64,
            *t,
            *x,
        );
        if let Some(d) = dim {
            for v in d.cells(*t, x[0]) {
                s.push(',');
                push_num(&mut s, v);
            }
        }
        s.push('\n');
    }
    s.into_bytes()
}

/// `spectrum.csv`: `omega,omega_over_Omega,power`.
pub fn spectrum_csv(spectrum: &Spectrum) -> Vec<u8> {
    let rows = (0..spectrum.len()).map(|i| {
        vec![
            num(spectrum.omega[i]),
            num(spectrum.ratio[i]),
            num(spectrum.power[i]),
        ]
    });
    csv_bytes(&["omega", "omega_over_Omega", "power"], rows)
}

/// The tables of one run, as [`write_tables`] writes them.
#[derive(Debug, Clone, Copy)]
pub struct Tables<'a> {
    /// Ω (the `param` of `poincare.csv`).
    pub omega: f64,
    /// The first Poincaré point's period number.
    pub first_period: u64,
    /// `(t, [y, y'])` samples.
    pub samples: &'a [(f64, [f64; 2])],
    /// `(t_n, [y, y'])` Poincaré points.
    pub poincare: &'a [(f64, [f64; 2])],
    /// The power spectrum of `y`.
    pub spectrum: &'a Spectrum,
    /// The dimensional columns of a ship-derived run.
    pub dim: Option<&'a Dimensional<'a>>,
    /// Under `[wave] spectrum`: the sea's columns and tables.
    pub sea: Option<&'a SeaResponse>,
}

/// Writes the three tables into `dir` (and under a sea `sea_stats.csv`, `sea_spectrum.csv`).
pub fn write_tables(dir: &Path, t: &Tables) -> Result<(), OutputError> {
    write_atomic(
        &dir.join("timeseries.csv"),
        &timeseries_csv(t.samples, t.dim, t.sea),
    )?;
    write_atomic(
        &dir.join(POINCARE_FILE),
        &poincare_csv(t.omega, t.first_period, t.poincare, t.dim),
    )?;
    write_atomic(&dir.join("spectrum.csv"), &spectrum_csv(t.spectrum))?;
    if let Some(s) = t.sea {
        write_atomic(&dir.join("sea_stats.csv"), &sea_stats_csv(&s.stats))?;
        write_atomic(&dir.join("sea_spectrum.csv"), &sea_spectrum_csv(&s.spectra))?;
    }
    Ok(())
}

/// The header of the Abkowitz ship's `timeseries.csv` (`eta_m` before `wave_moment` under a
/// sea).
pub fn ship_timeseries_header(sea: bool) -> Vec<&'static str> {
    let mut h = vec![
        "t",
        "t_s",
        "u",
        "v",
        "r",
        "psi",
        "delta",
        "r_deg_s",
        "psi_deg",
        "delta_deg",
    ];
    if sea {
        h.push("eta_m");
    }
    h.push("wave_moment");
    h
}

/// `timeseries.csv` of the Abkowitz ship (`equation = "abkowitz"`): prime-system `t`, `u`,
/// `v`, `r`, `psi`, `delta`, then `t_s`, the angles in degrees and the yaw rate in deg/s, the
/// elevation under a sea and the wave yaw moment.
pub fn ship_timeseries_csv(
    samples: &[ShipSample],
    time_unit_s: f64,
    sea: Option<&SeaResponse>,
) -> Vec<u8> {
    let header = ship_timeseries_header(sea.is_some());
    let rows = samples.iter().enumerate().map(|(k, p)| {
        let [u, v, r, psi] = p.x;
        let mut row: Vec<String> = [
            p.t,
            p.t * time_unit_s,
            u,
            v,
            r,
            psi,
            p.delta,
            (r / time_unit_s).to_degrees(),
            psi.to_degrees(),
            p.delta.to_degrees(),
        ]
        .into_iter()
        .map(num)
        .collect();
        if let Some(s) = sea {
            row.push(num(s.eta_m[k]));
        }
        row.push(num(p.moment));
        row
    });
    csv_bytes(&header, rows)
}

/// Writes the Abkowitz ship's tables into `dir`: `timeseries.csv`, `spectrum.csv` (of the
/// yaw rate r, prime-time frequency), and under a sea `sea_stats.csv` and `sea_spectrum.csv`
/// ([`SHIP_SEA_SPECTRUM_HEADER`]).
pub fn write_ship_tables(
    dir: &Path,
    samples: &[ShipSample],
    time_unit_s: f64,
    spectrum: &Spectrum,
    sea: Option<&SeaResponse>,
) -> Result<(), OutputError> {
    write_atomic(
        &dir.join("timeseries.csv"),
        &ship_timeseries_csv(samples, time_unit_s, sea),
    )?;
    write_atomic(&dir.join("spectrum.csv"), &spectrum_csv(spectrum))?;
    if let Some(s) = sea {
        write_atomic(&dir.join("sea_stats.csv"), &sea_stats_csv(&s.stats))?;
        write_atomic(
            &dir.join("sea_spectrum.csv"),
            &spectra_table(&s.spectra, &SHIP_SEA_SPECTRUM_HEADER),
        )?;
    }
    Ok(())
}

/// `[sea]` of `simulate`'s `run.toml` under `[wave] spectrum`: the sea as realised and the
/// statistics by variable (as in `sea_stats.csv`).
#[derive(Debug, Clone, Serialize)]
pub struct SeaRecord {
    /// `regular`, `pierson_moskowitz`, `bretschneider` or `jonswap`.
    pub spectrum: &'static str,
    /// Hs, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hs_m: Option<f64>,
    /// The spectrum's peak period, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tp_s: Option<f64>,
    /// JONSWAP's γ.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f64>,
    /// Heading, degrees.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_deg: Option<f64>,
    /// Ship speed, m/s.
    pub speed_mps: f64,
    /// Components.
    pub components: usize,
    /// Seed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// Cut-off range in wave frequency, rad/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub omega_range_rad_s: Option<[f64; 2]>,
    /// The realisation's own `4 sqrt(Σ a_i²/2)`, m.
    pub realised_hs_m: f64,
    /// F/f.
    pub force_per_m: f64,
    /// Seconds per unit of Eq 17's time.
    pub seconds_per_t: f64,
    /// The reference frequency Ω of the time span (Eq 17 units).
    pub reference_omega: f64,
    /// Statistics by variable.
    pub stats: std::collections::BTreeMap<&'static str, StatsRecord>,
}

/// One variable's statistics in `run.toml` (the `sea_stats.csv` columns).
#[derive(Debug, Clone, Serialize)]
pub struct StatsRecord {
    /// Mean.
    pub mean: f64,
    /// RMS.
    pub rms: f64,
    /// Standard deviation.
    pub std_dev: f64,
    /// Largest |value|.
    pub max_abs: f64,
    /// Significant amplitude (highest third of the crests).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub significant_amplitude: Option<f64>,
    /// Mean zero-up-crossing period, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zero_upcrossing_period_s: Option<f64>,
    /// Threshold.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub threshold: Option<f64>,
    /// Fraction of time above it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fraction_above: Option<f64>,
    /// Fraction of time with |value| above it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fraction_abs_above: Option<f64>,
}

impl SeaRecord {
    /// The record of the response `r`.
    pub fn new(r: &SeaResponse) -> Self {
        let d = &r.description;
        let stats = r
            .stats
            .iter()
            .map(|v| {
                let s = &v.stats;
                (
                    v.variable,
                    StatsRecord {
                        mean: s.mean,
                        rms: s.rms,
                        std_dev: s.std_dev,
                        max_abs: s.max_abs,
                        significant_amplitude: s.significant_amplitude,
                        zero_upcrossing_period_s: s.zero_upcrossing_period,
                        threshold: s.threshold,
                        fraction_above: s.fraction_above,
                        fraction_abs_above: s.fraction_abs_above,
                    },
                )
            })
            .collect();
        Self {
            spectrum: d.spectrum,
            hs_m: d.hs_m,
            tp_s: d.tp_s,
            gamma: d.gamma,
            heading_deg: d.heading_deg,
            speed_mps: d.speed_mps,
            components: d.components,
            seed: d.seed,
            omega_range_rad_s: d.omega_range_rad_s,
            realised_hs_m: d.realised_hs_m,
            force_per_m: d.force_per_m,
            seconds_per_t: d.seconds_per_t,
            reference_omega: d.reference_omega,
            stats,
        }
    }
}

/// `[resolved]` of `simulate`'s `run.toml`.
#[derive(Debug, Clone, Serialize)]
pub struct Resolved {
    /// Config title.
    pub title: String,
    /// `eq17`, `eq15` or `eq10`.
    pub equation: &'static str,
    /// `duffing` or `ship`.
    pub model: &'static str,
    /// γ.
    pub gamma: f64,
    /// α1.
    pub alpha1: f64,
    /// α2.
    pub alpha2: f64,
    /// Δ.
    pub delta: f64,
    /// F.
    #[serde(rename = "F")]
    pub forcing: f64,
    /// Ω.
    pub omega: f64,
    /// Integration method.
    pub method: &'static str,
    /// RK4 steps per forcing period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub steps_per_period: Option<u64>,
    /// Relative tolerance of an adaptive method.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rtol: Option<f64>,
    /// Absolute tolerance of an adaptive method.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub atol: Option<f64>,
    /// `[y(0), y'(0)]`.
    pub initial: [f64; 2],
    /// Forcing periods discarded.
    pub transient_periods: u64,
    /// Forcing periods recorded.
    pub record_periods: u64,
    /// Samples per forcing period in `timeseries.csv`.
    pub samples_per_period: u64,
    /// Rows of `poincare.csv`.
    pub poincare_points: usize,
}

/// The results part of `simulate`'s `run.toml`: `[stats]` and `[lyapunov]`.
#[derive(Debug, Clone, Serialize)]
pub struct Results {
    /// Work counters.
    pub stats: Stats,
    /// The Lyapunov exponents, when computed.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov: Option<super::lyapunov::LyapunovSummary>,
    /// Under `[wave] spectrum`: the sea and the statistics.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sea: Option<SeaRecord>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poincare_csv_has_the_sweep_schema() {
        let pts = [(10.0, [0.5, -1.0]), (20.0, [0.25, 1e-9])];
        let s = String::from_utf8(poincare_csv(0.5, 7, &pts, None)).unwrap();
        let mut lines = s.lines();
        assert_eq!(lines.next(), Some(POINCARE_HEADER));
        assert_eq!(lines.next(), Some("0.5,independent,7,10.0,0.5,-1.0"));
        assert_eq!(lines.next(), Some("0.5,independent,8,20.0,0.25,1e-9"));
        assert_eq!(lines.next(), None);
    }
}
