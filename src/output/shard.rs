//! Shards of a sweep: `--shard K/N` computes the K-th of N index-contiguous parts of the grid
//! into a folder of its own, with a manifest (`shard.toml`) and the journal of its points
//! ([`super::journal`]); `merge` checks that shards belong together and cover the grid exactly
//! once, and joins their points into the output of the unsharded run.

use super::OutputError;
use super::journal::Identity;
use serde::{Deserialize, Serialize};
use std::ops::Range;
use std::path::Path;

/// File name of a shard's manifest.
pub const MANIFEST_FILE: &str = "shard.toml";

/// The grid indices of shard `k` (1-based) of `n` over a grid of `len` points: the
/// index-contiguous part `floor((k-1) len / n) .. floor(k len / n)`.
pub fn shard_range(len: usize, k: usize, n: usize) -> Range<usize> {
    let at = |j: usize| ((j as u128 * len as u128) / n.max(1) as u128) as usize;
    at(k.saturating_sub(1))..at(k)
}

/// `K/N` of `--shard`: `1 <= K <= N`.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = || format!("--shard `{s}`: expected K/N with 1 <= K <= N (e.g. 3/8)");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if k == 0 || n == 0 || k > n {
        return Err(bad());
    }
    Ok((k, n))
}

/// `shard.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// `[shard]`: which part of which run.
    pub shard: ShardInfo,
    /// `[totals]` of the shard's points (the counts of a sweep's `run.toml`).
    pub totals: toml::Table,
}

/// `[shard]` of a manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardInfo {
    /// K (1-based).
    pub index: usize,
    /// N.
    pub count: usize,
    /// First grid index of the shard.
    pub first: usize,
    /// One past its last grid index.
    pub end: usize,
    /// Points in the whole grid.
    pub grid_points: usize,
    /// The sweep mode.
    pub mode: String,
    /// The program's full version.
    pub version: String,
    /// The config hash (config text, `--set` overrides, ship file; FNV-1a 64).
    pub config_hash: String,
    /// The kernel that computed the points.
    pub kernel: String,
    /// The config path as given to the shard's run.
    pub config: String,
    /// The config's absolute path, which `merge` reads.
    pub config_abs: String,
    /// The `--set` overrides of the shard's run, in order.
    pub overrides: Vec<String>,
}

impl ShardInfo {
    /// The journal identity this shard's points must carry.
    pub fn identity(&self) -> Identity {
        Identity {
            version: self.version.clone(),
            config_hash: self.config_hash.clone(),
            kernel: self.kernel.clone(),
            grid: self.grid_points,
            range: (self.first, self.end),
            mode: self.mode.clone(),
        }
    }
}

impl Manifest {
    /// The TOML text.
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Reads `dir/shard.toml`.
    pub fn read(dir: &Path) -> Result<Manifest, OutputError> {
        let path = dir.join(MANIFEST_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| OutputError::io(&path, e))?;
        toml::from_str(&text).map_err(|e| OutputError::Format {
            path,
            message: format!("not a shard manifest: {e}"),
        })
    }
}

/// Checks that the index ranges `parts` (with a name each) cover `0..len` exactly once: the
/// message names the missing and the overlapping indices.
pub fn check_cover(len: usize, parts: &[(String, Range<usize>)]) -> Result<(), String> {
    let mut edges: Vec<(usize, i64)> = Vec::new();
    for (_, r) in parts {
        if r.start < r.end {
            edges.push((r.start, 1));
            edges.push((r.end, -1));
        }
    }
    edges.sort();
    let (mut missing, mut overlap) = (Vec::new(), Vec::new());
    let mut depth = 0i64;
    let mut at = 0usize;
    let mut note = |from: usize, to: usize, depth: i64| {
        if from < to {
            let span = if to - from == 1 {
                format!("{from}")
            } else {
                format!("{from}..={}", to - 1)
            };
            if depth == 0 {
                missing.push(span);
            } else if depth > 1 {
                overlap.push(format!("{span} ({depth} times)"));
            }
        }
    };
    for (x, d) in edges {
        note(at.min(len), x.min(len), depth);
        at = at.max(x);
        depth += d;
    }
    note(at.min(len), len, 0);
    if parts.iter().any(|(_, r)| r.end > len) {
        overlap.push(format!("indices beyond the grid of {len} points"));
    }
    let mut msg = Vec::new();
    if !missing.is_empty() {
        msg.push(format!(
            "grid indices missing (no shard has them): {}",
            missing.join(", ")
        ));
    }
    if !overlap.is_empty() {
        msg.push(format!(
            "grid indices in more than one shard: {}",
            overlap.join(", ")
        ));
    }
    if msg.is_empty() {
        Ok(())
    } else {
        let names: Vec<String> = parts
            .iter()
            .map(|(n, r)| format!("{n}: {}..{}", r.start, r.end))
            .collect();
        Err(format!(
            "{} (the shards: {})",
            msg.join("; "),
            names.join(", ")
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cut_the_grid_into_contiguous_parts() {
        for (len, n) in [(10, 3), (1000, 4), (5, 5), (3, 7), (1, 1)] {
            let mut next = 0;
            for k in 1..=n {
                let r = shard_range(len, k, n);
                assert_eq!(r.start, next);
                next = r.end;
            }
            assert_eq!(next, len);
        }
        assert_eq!(shard_range(10, 2, 3), 3..6);
        assert_eq!(parse_shard("2/3"), Ok((2, 3)));
        for bad in ["0/3", "4/3", "3", "a/b", "1/0", "-1/2"] {
            assert!(parse_shard(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn cover_names_missing_and_overlapping_indices() {
        let p = |v: &[(usize, usize)]| -> Vec<(String, Range<usize>)> {
            v.iter()
                .enumerate()
                .map(|(k, &(a, b))| (format!("s{k}"), a..b))
                .collect()
        };
        assert!(check_cover(10, &p(&[(0, 3), (3, 6), (6, 10)])).is_ok());
        let e = check_cover(10, &p(&[(0, 3), (6, 10)])).unwrap_err();
        assert!(e.contains("missing") && e.contains("3..=5"), "{e}");
        let e = check_cover(10, &p(&[(0, 6), (3, 6), (6, 10)])).unwrap_err();
        assert!(
            e.contains("more than one") && e.contains("3..=5 (2 times)"),
            "{e}"
        );
        let e = check_cover(10, &p(&[(0, 9)])).unwrap_err();
        assert!(e.contains("missing") && e.contains(": 9 "), "{e}");
    }
}
