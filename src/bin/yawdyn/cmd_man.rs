//! `yawdyn man`: roff man pages (clap_mangen), `yawdyn.1` on stdout or one page per command in
//! a directory.

use crate::Failure;
use anyhow::Context;
use clap::Args;
use clap_mangen::Man;
use std::path::PathBuf;

/// `yawdyn man`.
#[derive(Debug, Args)]
pub struct ManArgs {
    /// Write `yawdyn.1` and one `yawdyn-<command>.1` per subcommand into this directory
    /// (created if missing) instead of printing `yawdyn.1` on stdout.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// The pages: `yawdyn.1` first, then one per visible subcommand, as (file name, roff text).
pub fn pages() -> std::io::Result<Vec<(String, Vec<u8>)>> {
    let mut cmd = crate::args::command().disable_help_subcommand(true);
    cmd.build();
    let source = format!("yawdyn {}", cmd.get_version().unwrap_or_default());
    let mut pages = Vec::new();
    for c in std::iter::once(&cmd).chain(cmd.get_subcommands().filter(|s| !s.is_hide_set())) {
        let man = Man::new(c.clone())
            .source(source.clone())
            .manual("yawdyn manual");
        let mut text = Vec::new();
        man.render(&mut text)?;
        pages.push((man.get_filename(), text));
    }
    Ok(pages)
}

/// Prints `yawdyn.1`, or writes every page into `a.out`. All pages are rendered before the
/// first file is written.
pub fn run(a: &ManArgs) -> Result<(), Failure> {
    let pages = pages()?;
    match &a.out {
        None => crate::write_stdout(&pages[0].1)?,
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            for (name, text) in &pages {
                let path = dir.join(name);
                std::fs::write(&path, text)
                    .with_context(|| format!("cannot write {}", path.display()))?;
            }
            eprintln!("man: {} pages -> {}", pages.len(), dir.display());
        }
    }
    Ok(())
}
