//! Run configs: TOML → [`raw`] serde structs (unknown keys rejected) → a validated [`Spec`].
//!
//! Every error names the file, the line and column, and the key, e.g.
//! `configs/x.toml:12:8: integrator.rtol = -1e-9 is out of range: must be > 0`.
//! Subcommands with their own tables (`[sweep]`, `[hbm]`, ...) add a field to
//! [`raw::RawConfig`] and validate it with the same [`Source::error`] helper.

pub mod abkowitz;
pub mod hbm;
pub mod raw;
pub mod sea_state;
mod spec;
pub mod sweep;

pub use spec::{IntegratorSpec, ModelSpec, ShipModel, Spec, TimeSpec, WaveSource, load, load_str};

use std::fmt;
use std::path::{Path, PathBuf};

/// A config file's text and where it came from, for error positions.
#[derive(Debug, Clone)]
pub struct Source {
    /// Path as given (used in messages).
    pub path: PathBuf,
    /// The file's text.
    pub text: String,
}

/// A config error with its position. Displays as `file:line:col: message`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ConfigError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line and column, when known.
    pub position: Option<(usize, usize)>,
    /// The dotted key, when known.
    pub key: Option<String>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some((l, c)) = self.position {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": ")?;
        if let Some(k) = &self.key {
            write!(f, "key `{k}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl Source {
    /// Reads a file.
    pub fn read(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|e| ConfigError {
            path: path.to_path_buf(),
            position: None,
            key: None,
            message: format!("cannot read the config file: {e}"),
        })?;
        Ok(Self {
            path: path.to_path_buf(),
            text,
        })
    }

    /// Parses the text into `T`, turning TOML and serde errors into positioned messages.
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T, ConfigError> {
        toml::from_str(&self.text).map_err(|e| ConfigError {
            path: self.path.clone(),
            position: e.span().map(|s| self.line_col(s.start)),
            key: None,
            message: e.message().trim().to_string(),
        })
    }

    /// 1-based line and column of a byte offset.
    pub fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let col = before
            .rfind('\n')
            .map_or(before.chars().count(), |i| before[i + 1..].chars().count())
            + 1;
        (line, col)
    }

    /// Position of the value of a dotted key (`["integrator", "rtol"]`), or of the deepest
    /// table on the path that exists.
    pub fn locate(&self, key: &[&str]) -> Option<(usize, usize)> {
        use toml::de::{DeTable, DeValue};
        fn find<'a, 'i>(t: &'a DeTable<'i>, k: &str) -> Option<&'a toml::Spanned<DeValue<'i>>> {
            t.iter()
                .find(|(name, _)| name.get_ref().as_ref() == k)
                .map(|(_, v)| v)
        }
        let root = DeTable::parse(&self.text).ok()?;
        let mut table = root.get_ref();
        let mut span = None;
        for k in key {
            let Some(v) = find(table, k) else { break };
            span = Some(v.span());
            match v.get_ref().as_table() {
                Some(t) => table = t,
                None => break,
            }
        }
        span.map(|s| self.line_col(s.start))
    }

    /// An error about `key` (dotted path as a slice), positioned at its value.
    pub fn error(&self, key: &[&str], message: impl Into<String>) -> ConfigError {
        ConfigError {
            path: self.path.clone(),
            position: self.locate(key),
            key: (!key.is_empty()).then(|| key.join(".")),
            message: message.into(),
        }
    }
}

/// Range checks with messages that say what is allowed.
pub(crate) mod check {
    use super::{ConfigError, Source};

    /// `v` must be finite.
    pub fn finite(src: &Source, key: &[&str], v: f64) -> Result<f64, ConfigError> {
        if v.is_finite() {
            Ok(v)
        } else {
            Err(src.error(key, format!("{v} is not a finite number")))
        }
    }

    /// `v` must be finite and > 0.
    pub fn positive(src: &Source, key: &[&str], v: f64) -> Result<f64, ConfigError> {
        if v.is_finite() && v > 0.0 {
            Ok(v)
        } else {
            Err(src.error(key, format!("{v} is out of range: must be finite and > 0")))
        }
    }

    /// `v` must be finite and ≥ 0.
    pub fn non_negative(src: &Source, key: &[&str], v: f64) -> Result<f64, ConfigError> {
        if v.is_finite() && v >= 0.0 {
            Ok(v)
        } else {
            Err(src.error(key, format!("{v} is out of range: must be finite and >= 0")))
        }
    }

    /// An integer count in `[min, max]`.
    pub fn count(
        src: &Source,
        key: &[&str],
        v: u64,
        min: u64,
        max: u64,
    ) -> Result<u64, ConfigError> {
        if (min..=max).contains(&v) {
            Ok(v)
        } else {
            Err(src.error(
                key,
                format!("{v} is out of range: must be in {min}..={max}"),
            ))
        }
    }
}
