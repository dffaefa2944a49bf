//! `simulate`'s Lyapunov outputs: `lyapunov.csv` (the running estimates) and the `[lyapunov]`
//! results of its `run.toml`. Columns and units: `docs/outputs.md`.

use super::{csv_bytes, num};
use crate::lyapunov::Exponents;
use serde::Serialize;

/// File name of the running estimates.
pub const LYAPUNOV_FILE: &str = "lyapunov.csv";

/// `lyapunov.csv`: `t,lambda1,lambda2` (Eq 17's time and exponents per unit of it) at every
/// recorded period end, and `lambda1_per_s,lambda2_per_s` for a ship-derived run with
/// `seconds_per_t` seconds per unit of Eq 17's time.
pub fn lyapunov_csv(running: &[(f64, [f64; 2])], seconds_per_t: Option<f64>) -> Vec<u8> {
    let mut header = vec!["t", "lambda1", "lambda2"];
    if seconds_per_t.is_some() {
        header.extend(["lambda1_per_s", "lambda2_per_s"]);
    }
    let rows = running.iter().map(|(t, l)| {
        let mut r = vec![num(*t), num(l[0]), num(l[1])];
        if let Some(s) = seconds_per_t {
            r.extend([num(l[0] / s), num(l[1] / s)]);
        }
        r
    });
    csv_bytes(&header, rows)
}

/// `[lyapunov]` of `simulate`'s `run.toml`: the final estimates over the recorded window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LyapunovSummary {
    /// λ1 per unit of Eq 17's time.
    pub lambda1: f64,
    /// λ2 per unit of Eq 17's time.
    pub lambda2: f64,
    /// Standard error of λ1 (block averages).
    pub lambda1_stderr: f64,
    /// Standard error of λ2.
    pub lambda2_stderr: f64,
    /// `λ1 + λ2 + γ` (0 for the exact flow: the integration error of the tangent frame).
    pub lambda_sum_plus_gamma: f64,
    /// λ1 per second (ship-derived runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda1_per_s: Option<f64>,
    /// λ2 per second (ship-derived runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda2_per_s: Option<f64>,
    /// Re-orthonormalisations per forcing period.
    pub qr_per_period: u32,
    /// Blocks of the standard errors.
    pub blocks: u32,
    /// Periods before the recorded window at which the tangent frame started (absent: at 0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub align_periods: Option<u64>,
}

impl LyapunovSummary {
    /// The summary of `e` (per unit of Eq 17's time).
    pub fn new(
        e: &Exponents,
        seconds_per_t: Option<f64>,
        opts: &crate::lyapunov::LyapunovOptions,
    ) -> Self {
        Self {
            lambda1: e.lambda[0],
            lambda2: e.lambda[1],
            lambda1_stderr: e.stderr[0],
            lambda2_stderr: e.stderr[1],
            lambda_sum_plus_gamma: e.sum_error,
            lambda1_per_s: seconds_per_t.map(|s| e.lambda[0] / s),
            lambda2_per_s: seconds_per_t.map(|s| e.lambda[1] / s),
            qr_per_period: opts.qr_per_period,
            blocks: opts.blocks,
            align_periods: opts.align_periods,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_csv_has_per_second_columns_for_ship_runs() {
        let run = [(10.0, [0.01, -0.06]), (20.0, [0.02, -0.07])];
        let plain = String::from_utf8(lyapunov_csv(&run, None)).unwrap();
        assert_eq!(plain.lines().next(), Some("t,lambda1,lambda2"));
        assert_eq!(plain.lines().count(), 3);
        let ship = String::from_utf8(lyapunov_csv(&run, Some(2.0))).unwrap();
        let mut lines = ship.lines();
        assert_eq!(
            lines.next(),
            Some("t,lambda1,lambda2,lambda1_per_s,lambda2_per_s")
        );
        assert_eq!(lines.next(), Some("10.0,0.01,-0.06,0.005,-0.03"));
    }
}
