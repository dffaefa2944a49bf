//! A config file's text, the `--set` overrides applied to it, and errors positioned in either.
//!
//! Overrides are applied to the parsed TOML tree (a key is created where the file lacks it), and
//! the result is what the tables are deserialized from. Every error is then located where its
//! key was written: a line and column of the file, or the `--set KEY=VALUE` argument that
//! supplied the key, with the same message the file would have given.

use std::fmt;
use std::io::Read;
use std::path::{Path, PathBuf};
use toml::de::{DeTable, DeValue};

/// The largest config or ship file read, in bytes (1 MiB; the shipped ones are below 4 KiB).
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// A config error with its position. Displays as `file:line:col: key `k`: message`, or
/// `file: --set k=v: key `k`: message` for a key given on the command line.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct ConfigError {
    /// The file.
    pub path: PathBuf,
    /// 1-based line and column, when known.
    pub position: Option<(usize, usize)>,
    /// The `--set` argument that gave the key, when it came from the command line.
    pub set: Option<String>,
    /// The dotted key, when known.
    pub key: Option<String>,
    /// What is wrong and what is allowed.
    pub message: String,
}

impl ConfigError {
    /// An error about the file as a whole (no position, no key). Numbers of more than 20
    /// digits in `message` are shortened (`1e308`, not 309 digits).
    pub fn file(path: &Path, message: impl Into<String>) -> Self {
        Self {
            path: path.to_path_buf(),
            position: None,
            set: None,
            key: None,
            message: short_numbers(&message.into()),
        }
    }
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.path.display())?;
        if let Some((l, c)) = self.position {
            write!(f, ":{l}:{c}")?;
        }
        write!(f, ": ")?;
        if let Some(s) = &self.set {
            write!(f, "--set {s}: ")?;
        }
        if let Some(k) = &self.key {
            write!(f, "key `{k}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

/// One `--set KEY=VALUE` override: a dotted key path and a TOML value (a bare word that is not
/// a TOML value, such as `rk4`, is a string).
#[derive(Debug, Clone, PartialEq)]
pub struct Override {
    /// The key path, e.g. `["forcing", "omega"]`.
    pub key: Vec<String>,
    /// The value.
    pub value: toml::Value,
    /// The argument as given (`forcing.omega=0.3255`), for messages and the run record.
    pub text: String,
}

impl Override {
    /// Parses `KEY=VALUE`.
    pub fn parse(arg: &str) -> Result<Self, String> {
        let (key, value) = arg.split_once('=').ok_or_else(|| {
            format!("`{arg}` is not KEY=VALUE (a dotted key such as forcing.omega=0.85)")
        })?;
        let key: Vec<String> = key
            .trim()
            .split('.')
            .map(|k| k.trim().to_string())
            .collect();
        if key.iter().any(|k| k.is_empty()) {
            return Err(format!(
                "`{arg}`: the key must be a dotted path of names, such as forcing.omega"
            ));
        }
        let value = value.trim();
        let value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
            Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(value.into())),
            Err(_) => toml::Value::String(value.to_string()),
        };
        Ok(Self {
            key,
            value,
            text: arg.to_string(),
        })
    }

    /// Whether this override gave `key` or a table above it or a key inside it.
    fn covers(&self, key: &[&str]) -> bool {
        let n = self.key.len().min(key.len());
        n > 0 && self.key[..n].iter().zip(&key[..n]).all(|(a, b)| a == b)
    }

    /// The override with its first key dropped (for a file the first table refers to).
    fn strip(&self, first: &str) -> Option<Self> {
        (self.key.len() > 1 && self.key[0] == first).then(|| Self {
            key: self.key[1..].to_vec(),
            ..self.clone()
        })
    }
}

/// A config file's text and where it came from, for error positions.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// Path as given (used in messages).
    pub path: PathBuf,
    /// The file's text.
    pub text: String,
    /// The `--set` overrides applied to this file, in order.
    pub overrides: Vec<Override>,
    /// The `ship.*` overrides for the ship file this config names.
    routed: Vec<Override>,
    /// The file with the overrides applied, as TOML text: what is parsed when there are any.
    merged: Option<String>,
}

impl Source {
    /// A config given as text.
    pub fn new(path: &Path, text: &str) -> Self {
        Self {
            path: path.to_path_buf(),
            text: text.to_string(),
            overrides: Vec::new(),
            routed: Vec::new(),
            merged: None,
        }
    }

    /// Reads a file: a regular file of at most [`MAX_CONFIG_BYTES`] in UTF-8 (a FIFO, a
    /// device or a directory is refused before anything is read from it).
    pub fn read(path: &Path) -> Result<Self, ConfigError> {
        let fail = |m: String| ConfigError::file(path, m);
        let meta = std::fs::metadata(path).map_err(|e| fail(format!("cannot read it: {e}")))?;
        if !meta.is_file() {
            return Err(fail("not a regular file (a TOML file is needed)".into()));
        }
        if meta.len() > MAX_CONFIG_BYTES {
            return Err(fail(format!(
                "the file is {} bytes; config and ship files are limited to {MAX_CONFIG_BYTES} \
                 bytes",
                meta.len()
            )));
        }
        let mut text = String::new();
        std::fs::File::open(path)
            .and_then(|f| f.take(MAX_CONFIG_BYTES + 1).read_to_string(&mut text))
            .map_err(|e| fail(format!("cannot read it: {e}")))?;
        if text.len() as u64 > MAX_CONFIG_BYTES {
            return Err(fail(format!(
                "the file grew past the limit of {MAX_CONFIG_BYTES} bytes while being read"
            )));
        }
        Ok(Self::new(path, &text))
    }

    /// This file with `overrides` applied (the file's own syntax is checked first, with its
    /// own positions).
    pub fn with_overrides(mut self, overrides: &[Override]) -> Result<Self, ConfigError> {
        if overrides.is_empty() {
            return Ok(self);
        }
        let mut table: toml::Table = self.parse_text(&self.text)?;
        // A `[ship]` that names a ship file takes its `ship.*` overrides into that file
        // ([`Source::overrides_under`]); `ship.file` itself is the run config's.
        let into_ship_file =
            |o: &Override| o.key.len() > 1 && o.key[0] == "ship" && o.key[1] != "file";
        let mut here: Vec<&Override> = overrides.iter().filter(|o| !into_ship_file(o)).collect();
        for o in &here {
            set(&mut table, o).map_err(|m| ConfigError {
                set: Some(o.text.clone()),
                key: Some(o.key.join(".")),
                ..ConfigError::file(&self.path, m)
            })?;
        }
        let names_a_file = table
            .get("ship")
            .and_then(|s| s.as_table())
            .is_some_and(|s| s.contains_key("file"));
        if names_a_file {
            self.routed = overrides
                .iter()
                .filter(|o| into_ship_file(o))
                .cloned()
                .collect();
        } else {
            for o in overrides.iter().filter(|o| into_ship_file(o)) {
                set(&mut table, o).map_err(|m| ConfigError {
                    set: Some(o.text.clone()),
                    key: Some(o.key.join(".")),
                    ..ConfigError::file(&self.path, m)
                })?;
                here.push(o);
            }
        }
        self.merged = Some(toml::to_string(&table).map_err(|e| ConfigError {
            set: Some(overrides[0].text.clone()),
            ..ConfigError::file(&self.path, format!("the overrides do not form TOML: {e}"))
        })?);
        self.overrides = here.into_iter().cloned().collect();
        Ok(self)
    }

    /// The `ship.*` overrides for the ship file that `[ship] file` names, with `ship.`
    /// dropped from their keys.
    pub fn ship_file_overrides(&self) -> Vec<Override> {
        self.routed.iter().filter_map(|o| o.strip("ship")).collect()
    }

    /// Whether an override gives a key at or under `key`.
    pub fn is_overridden(&self, key: &[&str]) -> bool {
        self.overrides.iter().any(|o| o.covers(key))
    }

    /// The file name without its extension (`"run"` when there is none).
    pub fn stem(&self) -> String {
        self.path
            .file_stem()
            .map_or_else(|| "run".into(), |s| s.to_string_lossy().into_owned())
    }

    /// Parses the text (with the overrides) into `T`, turning TOML and serde errors into
    /// positioned messages.
    pub fn parse<T: serde::de::DeserializeOwned>(&self) -> Result<T, ConfigError> {
        match &self.merged {
            None => self.parse_text(&self.text),
            Some(m) => toml::from_str(m).map_err(|e| {
                let message = e.message().trim();
                let key = e.span().map(|s| key_at(m, s.start)).unwrap_or_default();
                let key: Vec<&str> = key.iter().map(String::as_str).collect();
                self.error(&key, message)
            }),
        }
    }

    fn parse_text<T: serde::de::DeserializeOwned>(&self, text: &str) -> Result<T, ConfigError> {
        toml::from_str(text).map_err(|e| {
            let message = e.message().trim();
            let at = e.span().map(|s| s.start);
            // A type or range error of serde names the key it is at.
            let key = at.map(|a| key_at(text, a)).unwrap_or_default();
            let error = ConfigError {
                position: at.map(|a| self.line_col(a)),
                key: (!key.is_empty()).then(|| key.join(".")),
                ..ConfigError::file(&self.path, message)
            };
            // toml says "duplicate key" without the key or the first definition.
            match at.filter(|_| message == "duplicate key") {
                Some(at) => {
                    let (key, first) = duplicate_key(text, at);
                    let first = match first {
                        Some(o) => {
                            let (l, c) = self.line_col(o);
                            format!(" (first given at line {l}, column {c})")
                        }
                        None => String::new(),
                    };
                    ConfigError {
                        key: (!key.is_empty()).then(|| key.join(".")),
                        message: format!("duplicate key{first}: give each key and table once"),
                        ..error
                    }
                }
                None => error,
            }
        })
    }

    /// 1-based line and column of a byte offset of the file.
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

    /// Position in the file of the value of a dotted key (`["integrator", "rtol"]`), or of the
    /// deepest table on the path that exists.
    pub fn locate(&self, key: &[&str]) -> Option<(usize, usize)> {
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

    /// An error about `key` (dotted path as a slice): at its value in the file, or naming the
    /// `--set` argument that gave it.
    pub fn error(&self, key: &[&str], message: impl Into<String>) -> ConfigError {
        let key_text = (!key.is_empty()).then(|| key.join("."));
        // The most specific override wins (the last one given, as it is the one applied).
        if !key.is_empty()
            && let Some(o) = self
                .overrides
                .iter()
                .rev()
                .filter(|o| o.covers(key))
                .max_by_key(|o| o.key.len())
        {
            return ConfigError {
                set: Some(o.text.clone()),
                key: key_text,
                ..ConfigError::file(&self.path, message)
            };
        }
        ConfigError {
            position: self.locate(key),
            key: key_text,
            ..ConfigError::file(&self.path, message)
        }
    }
}

/// Sets `o.key = o.value` in `table`, creating the tables on the way.
fn set(table: &mut toml::Table, o: &Override) -> Result<(), String> {
    let (last, path) = o.key.split_last().expect("an override has a key");
    let mut t = table;
    for (i, k) in path.iter().enumerate() {
        let entry = t
            .entry(k.clone())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| {
            format!(
                "`{}` is a value, not a table: it has no key `{}`",
                o.key[..=i].join("."),
                o.key[i + 1]
            )
        })?;
    }
    t.insert(last.clone(), o.value.clone());
    Ok(())
}

/// `message` with every number of more than 20 digits (serde prints `1e308` as 309 digits)
/// in the short form of [`Num`](super::Num).
fn short_numbers(message: &str) -> String {
    let mut out = String::with_capacity(message.len());
    let mut rest = message;
    while let Some(i) = rest.find(|c: char| c.is_ascii_digit()) {
        let run = rest[i..]
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .map_or(rest.len(), |j| i + j);
        let digits = rest[i..run].chars().filter(char::is_ascii_digit).count();
        out.push_str(&rest[..i]);
        match rest[i..run].parse::<f64>() {
            Ok(v) if digits > 20 => out.push_str(&super::Num(v).to_string()),
            _ => out.push_str(&rest[i..run]),
        }
        rest = &rest[run..];
    }
    out.push_str(rest);
    out
}

/// The dotted key that toml reports as a duplicate at byte `at` of `text` (the duplicated key
/// of a `key = value` line, in the table of the header above it, or a table header's name),
/// and the byte offset of its first definition on an earlier line, if found.
fn duplicate_key(text: &str, at: usize) -> (Vec<String>, Option<usize>) {
    fn split_key(k: &str) -> Vec<String> {
        k.split('.')
            .map(|p| p.trim().trim_matches(['"', '\'']).to_string())
            .collect()
    }
    /// Tables opened by a header (`[a.b]`, `[[a]]`), with the header's offset.
    fn headers(
        t: &DeTable<'_>,
        text: &[u8],
        path: &mut Vec<String>,
        out: &mut Vec<(Vec<String>, usize)>,
    ) {
        for (k, v) in t.iter() {
            path.push(k.get_ref().to_string());
            let tables: Vec<&toml::Spanned<DeValue<'_>>> = match v.get_ref() {
                DeValue::Array(a) => a.iter().collect(),
                _ => vec![v],
            };
            for e in tables {
                if let Some(inner) = e.get_ref().as_table() {
                    if text.get(e.span().start) == Some(&b'[') {
                        out.push((path.clone(), e.span().start));
                    }
                    headers(inner, text, path, out);
                }
            }
            path.pop();
        }
    }
    let at = at.min(text.len());
    let start = text[..at].rfind('\n').map_or(0, |i| i + 1);
    let end = text[at..].find('\n').map_or(text.len(), |i| at + i);
    let line = text[start..end].trim();
    let (prefix, _) = DeTable::parse_recoverable(&text[..start]);
    let key = if let Some(h) = line.strip_prefix('[') {
        let h = h.trim_start_matches('[');
        split_key(&h[..h.find(']').unwrap_or(h.len())])
    } else {
        let mut found = Vec::new();
        headers(
            prefix.get_ref(),
            text.as_bytes(),
            &mut Vec::new(),
            &mut found,
        );
        let mut key = found
            .into_iter()
            .max_by_key(|(_, offset)| *offset)
            .map(|(p, _)| p)
            .unwrap_or_default();
        key.extend(split_key(&line[..line.find('=').unwrap_or(line.len())]));
        key
    };
    let mut table = prefix.get_ref();
    let mut first = None;
    for (i, k) in key.iter().enumerate() {
        let Some((name, v)) = table
            .iter()
            .find(|(n, _)| n.get_ref().as_ref() == k.as_str())
        else {
            first = None;
            break;
        };
        first = (i + 1 == key.len()).then(|| name.span().start);
        match v.get_ref() {
            DeValue::Table(t) => table = t,
            DeValue::Array(a) => match a.iter().last().and_then(|e| e.get_ref().as_table()) {
                Some(t) => table = t,
                None => break,
            },
            _ => break,
        }
    }
    (key, first)
}

/// The dotted key whose key or value holds byte `offset` of `text` (the deepest one; a table's
/// span need not cover its keys, so every table is searched).
fn key_at(text: &str, offset: usize) -> Vec<String> {
    fn walk(t: &DeTable<'_>, offset: usize, path: &mut Vec<String>) -> bool {
        for (k, v) in t.iter() {
            path.push(k.get_ref().to_string());
            if let Some(inner) = v.get_ref().as_table()
                && walk(inner, offset, path)
            {
                return true;
            }
            let (ks, vs) = (k.span(), v.span());
            if ks.contains(&offset) || vs.contains(&offset) {
                return true;
            }
            path.pop();
        }
        false
    }
    let mut path = Vec::new();
    if let Ok(root) = DeTable::parse(text) {
        walk(root.get_ref(), offset, &mut path);
    }
    path
}

#[cfg(test)]
mod tests {
    use super::*;

    const FILE: &str = "[duffing]\ngamma = 0.05\nalpha1 = 0.1\n\n[forcing]\nomega = 0.85\n";

    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Doc {
        duffing: Duffing,
        forcing: Option<Forcing>,
    }
    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    #[allow(dead_code)]
    struct Duffing {
        gamma: f64,
        alpha1: f64,
    }
    #[derive(Debug, serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Forcing {
        omega: f64,
    }

    fn with(sets: &[&str]) -> Result<Source, ConfigError> {
        let o: Vec<Override> = sets.iter().map(|s| Override::parse(s).unwrap()).collect();
        Source::new(Path::new("c.toml"), FILE).with_overrides(&o)
    }

    #[test]
    fn values_parse_as_toml_or_as_words() {
        let o = Override::parse("forcing.omega=0.3255").unwrap();
        assert_eq!(o.key, ["forcing", "omega"]);
        assert_eq!(o.value, toml::Value::Float(0.3255));
        assert_eq!(
            Override::parse("sweep.points = 10").unwrap().value,
            toml::Value::Integer(10)
        );
        assert_eq!(
            Override::parse("integrator.method=rk4").unwrap().value,
            toml::Value::String("rk4".into())
        );
        assert_eq!(
            Override::parse("sweep.values=[0.3, 0.6]").unwrap().value,
            toml::Value::Array(vec![toml::Value::Float(0.3), toml::Value::Float(0.6)])
        );
        assert!(Override::parse("omega").is_err());
        assert!(Override::parse("forcing..omega=1").is_err());
    }

    #[test]
    fn an_override_replaces_or_adds_a_key() {
        let s = with(&["forcing.omega=1.5"]).unwrap();
        assert_eq!(s.parse::<Doc>().unwrap().forcing.unwrap().omega, 1.5);
        let s = Source::new(
            Path::new("c.toml"),
            "[duffing]\ngamma = 0.05\nalpha1 = 0.1\n",
        )
        .with_overrides(&[Override::parse("forcing.omega=2").unwrap()])
        .unwrap();
        // An integer where a float is expected deserializes as the float.
        assert_eq!(s.parse::<Doc>().unwrap().forcing.unwrap().omega, 2.0);
    }

    #[test]
    fn errors_name_the_override_or_the_line() {
        // A wrong type from the command line: the same message the file would give, naming
        // --set instead of a line.
        let e = with(&["forcing.omega=fast"])
            .unwrap()
            .parse::<Doc>()
            .unwrap_err();
        let from_file = Source::new(
            Path::new("c.toml"),
            &FILE.replace("omega = 0.85", "omega = \"fast\""),
        )
        .parse::<Doc>()
        .unwrap_err();
        assert_eq!(e.message, from_file.message);
        assert_eq!(e.set.as_deref(), Some("forcing.omega=fast"));
        assert_eq!(e.position, None);
        assert!(from_file.position.is_some());
        // An unknown key.
        let e = with(&["forcing.omegaa=1.0"])
            .unwrap()
            .parse::<Doc>()
            .unwrap_err();
        assert!(e.message.contains("unknown field `omegaa`"), "{e}");
        assert!(e.to_string().contains("--set forcing.omegaa=1.0"), "{e}");
        // A range error on an overridden key names the override; on another key, its line.
        let s = with(&["forcing.omega=-1"]).unwrap();
        let e = s.error(&["forcing", "omega"], "must be > 0");
        assert_eq!(
            e.to_string(),
            "c.toml: --set forcing.omega=-1: key `forcing.omega`: must be > 0"
        );
        let e = s.error(&["duffing", "gamma"], "bad");
        assert_eq!(e.position, Some((2, 9)));
        assert_eq!(e.set, None);
        // A key below a value.
        let e = with(&["forcing.omega.x=1"]).unwrap_err();
        assert!(e.message.contains("is a value, not a table"), "{e}");
    }

    #[test]
    fn long_numbers_in_toml_messages_are_shortened() {
        let e = Source::new(Path::new("c.toml"), "[forcing]\nomega = 1e308\n")
            .parse::<toml::Table>()
            .map(|_| ());
        assert!(e.is_ok());
        let long = format!("floating point `1{}.0`, expected u64", "0".repeat(308));
        assert_eq!(short_numbers(&long), "floating point `1e308`, expected u64");
        assert_eq!(short_numbers("line 12, 0.5 and 3"), "line 12, 0.5 and 3");
        let tiny = format!("`0.{}1`", "0".repeat(40));
        assert_eq!(short_numbers(&tiny), "`1e-41`");
    }

    #[test]
    fn duplicate_keys_are_named_with_both_positions() {
        let cases = [
            // A key given twice in a table.
            (
                "[duffing]\ngamma = 0.05\ngamma = 0.06\n",
                "duffing.gamma",
                (3, 1),
                Some((2, 1)),
            ),
            // A table header given twice.
            (
                "[duffing]\ngamma = 0.05\n[forcing]\nomega = 1\n[duffing]\nalpha1 = 1\n",
                "duffing",
                (5, 2),
                Some((1, 2)),
            ),
            // A top-level key, and a dotted header.
            (
                "title = \"a\"\ntitle = \"b\"\n",
                "title",
                (2, 1),
                Some((1, 1)),
            ),
            (
                "[ship.coefficients]\nXu = 1\n[ship.coefficients]\n",
                "ship.coefficients",
                (3, 7),
                Some((1, 7)),
            ),
            // A dotted key in a table after an array of tables.
            (
                "[[a]]\nb = 1\n[[a]]\nc.d = 1\nc.d = 2\n",
                "a.c.d",
                (5, 3),
                Some((4, 3)),
            ),
        ];
        for (text, key, at, first) in cases {
            let e = Source::new(Path::new("c.toml"), text)
                .parse::<toml::Table>()
                .unwrap_err();
            assert_eq!(e.key.as_deref(), Some(key), "{text:?}: {e}");
            assert_eq!(e.position, Some(at), "{text:?}: {e}");
            let want = first.map_or(String::new(), |(l, c)| {
                format!("first given at line {l}, column {c}")
            });
            assert!(e.message.contains(&want), "{text:?}: {e}");
            assert!(
                e.to_string().starts_with(&format!(
                    "c.toml:{}:{}: key `{key}`: duplicate key",
                    at.0, at.1
                )),
                "{e}"
            );
        }
    }

    #[test]
    fn files_that_are_not_small_regular_files_are_refused() {
        let dir = std::env::temp_dir().join(format!("yawdyn-source-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let e = Source::read(&dir).unwrap_err();
        assert!(e.message.contains("not a regular file"), "{e}");
        let big = dir.join("big.toml");
        std::fs::write(&big, vec![b'#'; MAX_CONFIG_BYTES as usize + 1]).unwrap();
        let e = Source::read(&big).unwrap_err();
        assert!(e.message.contains("limited to 1048576 bytes"), "{e}");
        #[cfg(unix)]
        {
            let e = Source::read(Path::new("/dev/zero")).unwrap_err();
            assert!(e.message.contains("not a regular file"), "{e}");
        }
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
