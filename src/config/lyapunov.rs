//! `[lyapunov]`: whether and how `simulate` and `sweep` compute Lyapunov exponents.
//!
//! ```toml
//! [lyapunov]
//! enabled = true      # default: true for simulate, false for sweep
//!                     # (on by default, a record shorter than `blocks` periods gets one block
//!                     # per period, and none below 2 periods; asked for, it is an error)
//! qr_per_period = 1   # re-orthonormalisations per forcing period (1..=10000)
//! blocks = 10         # blocks of the recorded window for the standard errors (2..=1000)
//! align_periods = 20  # the tangent frame starts this many periods before the recorded
//!                     # window (0..=the transient periods); default: at t = 0, aligning over
//!                     # the whole transient. The SIMD RK4 kernel skips the tangent work
//!                     # before it, so maps and sweeps with exponents run faster.
//! ```

use super::raw::RawConfig;
use super::source::{ConfigError, Source};
use crate::lyapunov::LyapunovOptions;

/// The validated `[lyapunov]` table for a command whose default is `default_on`, with
/// `transient` transient and `record` recorded periods (given under `record_key`): `None` when
/// disabled.
pub(super) fn lyapunov_spec(
    src: &Source,
    raw: &RawConfig,
    default_on: bool,
    (transient, record): (u64, u64),
    record_key: &[&str],
) -> Result<Option<LyapunovOptions>, ConfigError> {
    let rl = raw.lyapunov.clone().unwrap_or_default();
    let int = |name: &'static str, v: Option<i64>, default: i64, max: i64| {
        let v = v.unwrap_or(default);
        let min = if name == "blocks" { 2 } else { 1 };
        if (min..=max).contains(&v) {
            Ok(v as u32)
        } else {
            Err(src.error(
                &["lyapunov", name],
                format!("{v} is out of range: must be an integer in {min}..={max}"),
            ))
        }
    };
    let mut opts = LyapunovOptions {
        qr_per_period: int("qr_per_period", rl.qr_per_period, 1, 10_000)?,
        blocks: int("blocks", rl.blocks, 10, 1000)?,
        align_periods: match rl.align_periods {
            None => None,
            Some(a) if (0..=transient as i64).contains(&a) => Some(a as u64),
            Some(a) => {
                return Err(src.error(
                    &["lyapunov", "align_periods"],
                    format!(
                        "{a} is out of range: must be an integer in 0..={transient} (the \
                         transient periods: the tangent frame starts within the transient)"
                    ),
                ));
            }
        },
    };
    if !rl.enabled.unwrap_or(default_on) {
        return Ok(None);
    }
    if rl.enabled.is_none() && rl.blocks.is_none() && record < opts.blocks as u64 {
        // On by default only: a short record gets fewer blocks (down to 2), or no exponents,
        // rather than an error for a config that asked for none.
        if record < 2 {
            return Ok(None);
        }
        opts.blocks = record as u32;
    }
    if record < opts.blocks as u64 {
        let key = if rl.blocks.is_some() {
            vec!["lyapunov", "blocks"]
        } else {
            record_key.to_vec()
        };
        return Err(src.error(
            &key,
            format!(
                "the recorded window of {record} periods is too short to estimate Lyapunov \
                 exponents with {} blocks: record at least {} periods (one per block), lower \
                 [lyapunov] blocks (>= 2), or set [lyapunov] enabled = false",
                opts.blocks, opts.blocks
            ),
        ));
    }
    Ok(Some(opts))
}
