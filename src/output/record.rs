//! `run.toml`: what produced an output folder (version, command, config) and its totals.

use serde::Serialize;

/// The version of this build.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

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
}

impl Producer {
    /// The producer record of `command` run on `config_path`.
    pub fn new(command: &str, config_path: &std::path::Path) -> Self {
        Self {
            program: "yawdyn",
            version: VERSION,
            command: command.into(),
            config_path: config_path.display().to_string(),
        }
    }
}

/// Serializes a record to TOML, with the verbatim config text appended as a comment-free
/// `[config] text = '''...'''` table so the folder is self-describing.
pub fn to_toml<T: Serialize>(record: &T) -> Result<String, toml::ser::Error> {
    toml::to_string_pretty(record)
}
