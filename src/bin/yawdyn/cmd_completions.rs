//! `yawdyn completions SHELL`: a shell completion script on stdout (clap_complete).

use crate::Failure;
use clap::Args;
use clap_complete::Shell;

/// `yawdyn completions`.
#[derive(Debug, Args)]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: Shell,
}

/// Writes the completion script for `a.shell` to stdout.
pub fn run(a: &CompletionsArgs) -> Result<(), Failure> {
    let mut script = Vec::new();
    clap_complete::generate(a.shell, &mut crate::args::command(), "yawdyn", &mut script);
    crate::write_stdout(&script)
}
