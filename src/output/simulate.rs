//! The tables of one time integration (`yawdyn simulate`): `timeseries.csv`, `poincare.csv`
//! (the schema of [`crate::output::sweep`], with Ω as `param`), `spectrum.csv`, and the
//! `[resolved]` part of its `run.toml`. Columns and units: `docs/outputs.md`.

use super::sweep::{POINCARE_FILE, POINCARE_HEADER, poincare_row};
use super::{OutputError, csv_bytes, num, push_num, write_atomic};
use crate::analysis::spectrum::Spectrum;
use crate::integrate::Stats;
use crate::ship::Reduced;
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

/// `timeseries.csv`: `t,y,ydot` (and the dimensional columns).
pub fn timeseries_csv(samples: &[(f64, [f64; 2])], dim: Option<&Dimensional>) -> Vec<u8> {
    let mut header = vec!["t", "y", "ydot"];
    if dim.is_some() {
        header.extend(Dimensional::HEADER);
    }
    let rows = samples.iter().map(|(t, x)| {
        let mut r = vec![num(*t), num(x[0]), num(x[1])];
        if let Some(d) = dim {
            r.extend(d.cells(*t, x[0]).map(num));
        }
        r
    });
    csv_bytes(&header, rows)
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

/// Writes the three tables into `dir`.
pub fn write_tables(
    dir: &Path,
    omega: f64,
    first_period: u64,
    samples: &[(f64, [f64; 2])],
    poincare: &[(f64, [f64; 2])],
    spectrum: &Spectrum,
    dim: Option<&Dimensional>,
) -> Result<(), OutputError> {
    write_atomic(&dir.join("timeseries.csv"), &timeseries_csv(samples, dim))?;
    write_atomic(
        &dir.join(POINCARE_FILE),
        &poincare_csv(omega, first_period, poincare, dim),
    )?;
    write_atomic(&dir.join("spectrum.csv"), &spectrum_csv(spectrum))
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
