//! Random mutations of every shipped config, loaded for every command: the loader never
//! panics, and it returns either a spec or an input error that starts with the file's path
//! (issue 13, item 6).
//!
//! Mutations: deleted and duplicated lines, numbers replaced by extreme values (±1e308, 0, -0,
//! 1e-320, nan, ±inf, the integer limits), characters replaced by TOML punctuation or
//! letters, and truncation; one to four of them per case.

use proptest::prelude::*;
use proptest::sample::Index;
use std::path::{Path, PathBuf};
use yawdyn::config::{Command, load_str};

const COMMANDS: [Command; 8] = [
    Command::Params,
    Command::Simulate,
    Command::Sweep,
    Command::Map,
    Command::Hbm,
    Command::Turn,
    Command::Trial,
    Command::Compare,
];

const EXTREMES: [&str; 16] = [
    "1e308",
    "-1e308",
    "0",
    "-0",
    "0.0",
    "-0.0",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "-9223372036854775808",
    "18446744073709551615",
    "99999999999999999999999",
    "1",
    "-1",
];

const CHARS: [char; 16] = [
    '[', ']', '=', '"', '\'', '\n', '#', '.', ',', '{', '}', 'x', '0', '-', ' ', '\u{3a9}',
];

/// Every shipped config, with its path (ship files resolve relative to it).
fn shipped() -> Vec<(PathBuf, String)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
    let mut out = Vec::new();
    for dir in ["paper", "abkowitz", "ships", "seas", "maps"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "toml"))
            .collect();
        files.sort();
        for p in files {
            let text = std::fs::read_to_string(&p).unwrap();
            out.push((p, text));
        }
    }
    assert!(out.len() >= 15, "shipped configs not found: {}", out.len());
    out
}

#[derive(Debug, Clone)]
enum Mutation {
    DeleteLine(Index),
    DuplicateLine(Index),
    Number(Index, usize),
    Char(Index, usize),
    Truncate(Index),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        1 => any::<Index>().prop_map(Mutation::DeleteLine),
        1 => any::<Index>().prop_map(Mutation::DuplicateLine),
        3 => (any::<Index>(), 0..EXTREMES.len()).prop_map(|(i, v)| Mutation::Number(i, v)),
        1 => (any::<Index>(), 0..CHARS.len()).prop_map(|(i, c)| Mutation::Char(i, c)),
        1 => any::<Index>().prop_map(Mutation::Truncate),
    ]
}

/// Byte ranges of the number literals of `text` outside comments (not part of a name such
/// as `alpha1` or `a11`).
fn numbers(text: &str) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split('#').next().unwrap_or("");
        let b = code.as_bytes();
        let mut i = 0;
        while i < b.len() {
            let starts = (b[i].is_ascii_digit()
                || (b"+-".contains(&b[i]) && b.get(i + 1).is_some_and(u8::is_ascii_digit)))
                && (i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b"_.\"".contains(&b[i - 1])));
            if starts {
                let mut j = i + 1;
                while j < b.len() && (b[j].is_ascii_alphanumeric() || b"._+-".contains(&b[j])) {
                    j += 1;
                }
                out.push(offset + i..offset + j);
                i = j;
            } else {
                i += 1;
            }
        }
        offset += line.len();
    }
    out
}

fn apply(text: &str, m: &Mutation) -> String {
    match m {
        Mutation::DeleteLine(i) | Mutation::DuplicateLine(i) => {
            let mut lines: Vec<&str> = text.split_inclusive('\n').collect();
            if lines.is_empty() {
                return String::new();
            }
            let k = i.index(lines.len());
            if matches!(m, Mutation::DeleteLine(_)) {
                lines.remove(k);
            } else {
                lines.insert(k, lines[k]);
            }
            lines.concat()
        }
        Mutation::Number(i, v) => {
            let nums = numbers(text);
            if nums.is_empty() {
                return text.to_string();
            }
            let r = nums[i.index(nums.len())].clone();
            format!("{}{}{}", &text[..r.start], EXTREMES[*v], &text[r.end..])
        }
        Mutation::Char(i, c) => {
            let mut chars: Vec<char> = text.chars().collect();
            if chars.is_empty() {
                return String::new();
            }
            let k = i.index(chars.len());
            chars[k] = CHARS[*c];
            chars.into_iter().collect()
        }
        Mutation::Truncate(i) => {
            let chars: Vec<char> = text.chars().collect();
            let k = i.index(chars.len() + 1);
            chars[..k].iter().collect()
        }
    }
}

/// Loads `text` as `path` for every command and checks the outcome.
fn check_all(path: &Path, text: &str) -> Result<(), TestCaseError> {
    let prefix = path.display().to_string();
    for c in COMMANDS {
        if let Err(e) = load_str(path, text, c) {
            let shown = e.to_string();
            prop_assert!(
                shown.starts_with(&prefix),
                "{}: error does not start with the path: {shown}\n--- config ---\n{text}",
                c.name()
            );
            prop_assert!(
                !(e.message.contains("duplicate key") && e.key.is_none()),
                "a duplicate key without its name: {shown}"
            );
            let longest_digits = shown
                .split(|ch: char| !ch.is_ascii_digit())
                .map(str::len)
                .max()
                .unwrap_or(0);
            prop_assert!(
                longest_digits <= 40,
                "a number printed with {longest_digits} digits: {shown}"
            );
        }
    }
    Ok(())
}

#[test]
fn shipped_configs_load_for_their_commands() {
    // The unmutated configs: every one loads for at least one command.
    for (path, text) in shipped() {
        let ok = COMMANDS
            .iter()
            .filter(|&&c| load_str(&path, &text, c).is_ok())
            .count();
        assert!(ok > 0, "{} loads for no command", path.display());
        check_all(&path, &text).unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 250 * 25,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_configs_never_panic_and_errors_name_the_file(
        which in any::<Index>(),
        mutations in prop::collection::vec(mutation(), 1..=4),
    ) {
        let configs = shipped_cached();
        let (path, text) = &configs[which.index(configs.len())];
        let mut t = text.clone();
        for m in &mutations {
            t = apply(&t, m);
        }
        check_all(path, &t)?;
    }
}

fn shipped_cached() -> &'static [(PathBuf, String)] {
    static CONFIGS: std::sync::OnceLock<Vec<(PathBuf, String)>> = std::sync::OnceLock::new();
    CONFIGS.get_or_init(shipped)
}

#[test]
fn the_number_scanner_skips_names_and_comments() {
    let t = "alpha1 = 0.1  # 3 periods\na11 = -2.5e-3\nx = [1, 2_000]\nname = \"v2\"\n";
    let found: Vec<&str> = numbers(t).into_iter().map(|r| &t[r]).collect();
    assert_eq!(found, ["0.1", "-2.5e-3", "1", "2_000"]);
}
