//! `run.toml`: what produced an output folder, written by every command under that name.
//!
//! One shape ([`RunRecord`]), in this order:
//! - `[producer]`: program, version, command, the config path as given;
//! - `[resolved]`: the command's inputs after validation and defaults (its own struct);
//! - the command's results and totals (its own tables, e.g. `[totals]` of a sweep, `[[branch]]`
//!   of `hbm`, `[fit]` of `turn`);
//! - `[config]`: the config text verbatim, and the ship file's path and text when the ship came
//!   from one, so that the folder is self-describing;
//! - `[machine]`: wall time, threads, CPU model, operating system and the SIMD kernel (sweeps):
//!   the only part that differs between repeated runs.

use super::OutputError;
use serde::Serialize;
use std::path::Path;

/// The version of this build.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The file name every command writes its record to.
pub const RUN_FILE: &str = "run.toml";

/// The header every `run.toml` starts with.
#[derive(Debug, Clone, Serialize)]
pub struct Producer {
    /// "yawdyn".
    pub program: &'static str,
    /// Crate version.
    pub version: &'static str,
    /// Subcommand.
    pub command: String,
    /// The config path as given.
    pub config_path: String,
    /// Sweeps: the hash of the config text, its `--set` overrides and the ship file
    /// ([`ConfigText::hash`]), which `--resume` and `merge` compare.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub config_hash: Option<String>,
}

impl Producer {
    /// The producer record of `command` run on `config_path`.
    pub fn new(command: &str, config_path: &Path) -> Self {
        Self {
            program: "yawdyn",
            version: VERSION,
            command: command.into(),
            config_path: config_path.display().to_string(),
            config_hash: None,
        }
    }
}

/// `[config]`: the config text, and the ship file when the ship came from one.
#[derive(Debug, Clone, Serialize)]
pub struct ConfigText {
    /// The config file's text.
    pub text: String,
    /// The ship file's path, as resolved.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ship_file: Option<String>,
    /// The ship file's text.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ship_text: Option<String>,
    /// The `--set KEY=VALUE` overrides applied to the config (and the ship file), in order.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub overrides: Vec<String>,
}

impl ConfigText {
    /// The config text, the overrides applied to it, and, when given, the ship file (read
    /// again here; the overrides say what was changed in it).
    pub fn new(
        text: &str,
        overrides: &[String],
        ship_file: Option<&Path>,
    ) -> Result<Self, OutputError> {
        let ship_text = match ship_file {
            Some(f) => Some(std::fs::read_to_string(f).map_err(|e| OutputError::io(f, e))?),
            None => None,
        };
        Ok(Self {
            text: text.to_string(),
            ship_file: ship_file.map(|f| f.display().to_string()),
            ship_text,
            overrides: overrides.to_vec(),
        })
    }
}

impl ConfigText {
    /// The identity of the inputs: [`super::journal::config_hash`] of the config text, the
    /// overrides and the ship file's text (FNV-1a 64, 16 hex digits).
    pub fn hash(&self) -> String {
        let mut parts: Vec<&str> = vec![&self.text, "overrides"];
        parts.extend(self.overrides.iter().map(String::as_str));
        parts.push("ship");
        parts.push(self.ship_text.as_deref().unwrap_or(""));
        super::journal::config_hash(parts)
    }
}

/// `[machine]`: where and how long the run ran.
#[derive(Debug, Clone, Serialize)]
pub struct Machine {
    /// Wall time of the computation and the writing of the tables, in seconds.
    pub wall_time_s: f64,
    /// Worker threads (rayon's pool).
    pub threads: usize,
    /// The CPU model (`/proc/cpuinfo`), else the architecture.
    pub cpu: String,
    /// Operating system, architecture and (on Linux) the kernel release.
    pub os: String,
    /// The integration kernel of a sweep (a SIMD kernel's name, or the scalar path).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kernel: Option<String>,
}

impl Machine {
    /// This machine, after `wall_time_s` seconds of work with `kernel`.
    pub fn here(wall_time_s: f64, kernel: Option<&str>) -> Self {
        let cpu = std::fs::read_to_string("/proc/cpuinfo")
            .ok()
            .and_then(|s| {
                s.lines()
                    .find(|l| l.starts_with("model name"))
                    .and_then(|l| l.split_once(':'))
                    .map(|(_, v)| v.trim().to_string())
            })
            .unwrap_or_else(|| std::env::consts::ARCH.to_string());
        let release = std::fs::read_to_string("/proc/sys/kernel/osrelease")
            .map(|s| format!(" {}", s.trim()))
            .unwrap_or_default();
        Self {
            wall_time_s,
            threads: rayon::current_num_threads(),
            cpu,
            os: format!(
                "{}{release} ({})",
                std::env::consts::OS,
                std::env::consts::ARCH
            ),
            kernel: kernel.map(str::to_string),
        }
    }
}

/// The record of one run: `R` the resolved inputs, `T` the results (flattened into the top
/// level: its fields become tables of their own).
#[derive(Debug, Serialize)]
pub struct RunRecord<R: Serialize, T: Serialize> {
    /// `[producer]`.
    pub producer: Producer,
    /// `[resolved]`.
    pub resolved: R,
    /// The command's result tables.
    #[serde(flatten)]
    pub results: T,
    /// `[config]`.
    pub config: ConfigText,
    /// `[machine]`.
    pub machine: Machine,
}

impl<R: Serialize, T: Serialize> RunRecord<R, T> {
    /// The TOML text.
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string_pretty(self)
    }

    /// Writes `dir/run.toml` atomically.
    pub fn write(&self, dir: &Path) -> Result<(), OutputError> {
        let path = dir.join(RUN_FILE);
        let text = self.to_toml().map_err(|e| OutputError::Format {
            path: path.clone(),
            message: format!("cannot serialize the run record: {e}"),
        })?;
        super::write_atomic(&path, text.as_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Serialize)]
    struct Resolved {
        omega: f64,
    }
    #[derive(Serialize)]
    struct Results {
        totals: Totals,
        folds: Vec<Totals>,
    }
    #[derive(Serialize)]
    struct Totals {
        points: usize,
    }

    #[test]
    fn every_record_has_the_same_sections() {
        let dir = tempfile::tempdir().unwrap();
        let ship = dir.path().join("ship.toml");
        std::fs::write(&ship, "m = 1.0\n").unwrap();
        let rec = RunRecord {
            producer: Producer::new("sweep", Path::new("c.toml")),
            resolved: Resolved { omega: 0.5 },
            results: Results {
                totals: Totals { points: 3 },
                folds: vec![Totals { points: 1 }],
            },
            config: ConfigText::new("[sweep]\n", &["sweep.points=3".into()], Some(&ship)).unwrap(),
            machine: Machine::here(0.25, Some("avx2x4")),
        };
        rec.write(dir.path()).unwrap();
        let text = std::fs::read_to_string(dir.path().join(RUN_FILE)).unwrap();
        let v: toml::Table = text.parse().unwrap();
        for k in [
            "producer", "resolved", "totals", "folds", "config", "machine",
        ] {
            assert!(v.contains_key(k), "no [{k}] in\n{text}");
        }
        assert_eq!(v["config"]["ship_text"].as_str(), Some("m = 1.0\n"));
        assert_eq!(v["config"]["overrides"][0].as_str(), Some("sweep.points=3"));
        assert_eq!(v["machine"]["kernel"].as_str(), Some("avx2x4"));
        assert!(v["machine"]["threads"].as_integer().unwrap() >= 1);
        assert!(ConfigText::new("", &[], Some(&dir.path().join("missing"))).is_err());
    }
}
