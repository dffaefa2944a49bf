//! The default output directory of a command, chosen so that two commands run on one config
//! never write into the same folder.
//!
//! The rule (also in README.md): a config's *main command* is the one whose table it holds
//! (`[sweep]` or `[monte_carlo]` for `sweep`, `[hbm]`, `[turn]`, `[trial]`, `[compare]`,
//! `[simulate]`), or `simulate` when it
//! holds none of them. The main command writes to `out/<config name>`; any other command, and
//! every command on a config holding tables of several commands, to
//! `out/<config name>-<command>`. `--out` and `[output] dir` override the default.

use std::path::{Path, PathBuf};

/// The subcommands that write an output folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Command {
    /// `yawdyn simulate`.
    Simulate,
    /// `yawdyn sweep`.
    Sweep,
    /// `yawdyn map`.
    Map,
    /// `yawdyn basins`.
    Basins,
    /// `yawdyn hbm`.
    Hbm,
    /// `yawdyn turn`.
    Turn,
    /// `yawdyn trial`.
    Trial,
    /// `yawdyn compare`.
    Compare,
}

impl Command {
    /// Every command, in a fixed order.
    pub const ALL: [Command; 8] = [
        Command::Simulate,
        Command::Sweep,
        Command::Map,
        Command::Basins,
        Command::Hbm,
        Command::Turn,
        Command::Trial,
        Command::Compare,
    ];

    /// The subcommand's name, which is also its config table.
    pub fn name(self) -> &'static str {
        match self {
            Command::Simulate => "simulate",
            Command::Sweep => "sweep",
            Command::Map => "map",
            Command::Basins => "basins",
            Command::Hbm => "hbm",
            Command::Turn => "turn",
            Command::Trial => "trial",
            Command::Compare => "compare",
        }
    }
}

/// The config's main command (see the module docs); `None` when it holds the tables of several
/// commands. `config_text` that does not parse has no command tables.
pub fn main_command(config_text: &str) -> Option<Command> {
    let table: toml::Table = config_text.parse().unwrap_or_default();
    // `[monte_carlo]` is run by `yawdyn sweep`.
    let holds = |c: Command| {
        table.contains_key(c.name()) || (c == Command::Sweep && table.contains_key("monte_carlo"))
    };
    let held: Vec<Command> = Command::ALL.into_iter().filter(|&c| holds(c)).collect();
    match held.as_slice() {
        [] => Some(Command::Simulate),
        [one] => Some(*one),
        _ => None,
    }
}

/// The default output directory of `command` run on the config at `config_path` with text
/// `config_text` (see the module docs).
pub fn default_dir(config_path: &Path, config_text: &str, command: Command) -> PathBuf {
    let stem = config_path
        .file_stem()
        .map_or_else(|| "run".into(), |s| s.to_string_lossy().into_owned());
    let name = if main_command(config_text) == Some(command) {
        stem
    } else {
        format!("{stem}-{}", command.name())
    };
    PathBuf::from("out").join(name)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn two_commands_on_one_config_get_two_folders() {
        let p = Path::new("configs/paper/fig6b.toml");
        let sweep = "[duffing]\ngamma = 0.05\n[sweep]\nparameter = \"omega\"\n";
        assert_eq!(
            default_dir(p, sweep, Command::Sweep),
            Path::new("out/fig6b")
        );
        assert_eq!(
            default_dir(p, sweep, Command::Hbm),
            Path::new("out/fig6b-hbm")
        );
        assert_eq!(
            default_dir(p, sweep, Command::Simulate),
            Path::new("out/fig6b-simulate")
        );
        // No command table: the config is a simulate config.
        let plain = "[duffing]\ngamma = 0.05\n";
        assert_eq!(
            default_dir(p, plain, Command::Simulate),
            Path::new("out/fig6b")
        );
        assert_eq!(
            default_dir(p, plain, Command::Turn),
            Path::new("out/fig6b-turn")
        );
        // `[monte_carlo]` is run by `sweep`.
        let mc = "[duffing]\ngamma = 0.05\n[monte_carlo]\nmembers = 2\n";
        assert_eq!(default_dir(p, mc, Command::Sweep), Path::new("out/fig6b"));
        // Tables of two commands: every command names itself.
        let both = "[sweep]\n[hbm]\n";
        assert_eq!(main_command(both), None);
        assert_eq!(
            default_dir(p, both, Command::Sweep),
            Path::new("out/fig6b-sweep")
        );
        assert_eq!(
            default_dir(p, both, Command::Hbm),
            Path::new("out/fig6b-hbm")
        );
        let dirs: Vec<PathBuf> = Command::ALL
            .iter()
            .map(|&c| default_dir(p, sweep, c))
            .collect();
        for (i, a) in dirs.iter().enumerate() {
            assert!(!dirs[i + 1..].contains(a), "{} twice", a.display());
        }
    }
}
