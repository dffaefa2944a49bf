//! What every command does the same way: its output directory (resolved, created and checked
//! before any work) and whether it draws figures.

use crate::{Failure, input};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The output directory this run created, if it did (removed again on bad input, when empty).
static CREATED: Mutex<Option<PathBuf>> = Mutex::new(None);
use yawdyn::output::{self, Command, FigureFormat};

/// The output directory: `--out`, else `[output] dir`, else the command's default
/// ([`output::default_dir`]); created and checked writable now, so that a bad one is refused
/// (exit 2) before any work.
pub fn out_dir(
    flag: Option<&Path>,
    configured: Option<&Path>,
    config_path: &Path,
    config_text: &str,
    command: Command,
) -> Result<PathBuf, Failure> {
    let dir = flag
        .or(configured)
        .map(Path::to_path_buf)
        .unwrap_or_else(|| output::default_dir(config_path, config_text, command));
    *WRITTEN.lock().unwrap_or_else(|e| e.into_inner()) = Some(dir.clone());
    if output::prepare_dir(&dir).map_err(input)? {
        *CREATED.lock().unwrap_or_else(|e| e.into_inner()) = Some(dir.clone());
    }
    Ok(dir)
}

/// The output directory of this run, once [`out_dir`] has chosen it (for `--json`).
static WRITTEN: std::sync::Mutex<Option<PathBuf>> = std::sync::Mutex::new(None);

/// The output directory of this run, if it has one.
pub fn written_dir() -> Option<PathBuf> {
    WRITTEN.lock().unwrap_or_else(|e| e.into_inner()).clone()
}

/// After bad input found during the work: removes the output directory this run created, if
/// nothing was written into it.
pub fn forget_created_dir() {
    if let Some(d) = CREATED.lock().unwrap_or_else(|e| e.into_inner()).take() {
        output::remove_if_new_and_empty(&d);
    }
}

/// The figure formats this build can write: `formats`, or none (with a note unless `quiet`)
/// when the binary was built without the `plot` feature.
pub fn figure_formats(formats: &[FigureFormat], quiet: bool) -> Vec<FigureFormat> {
    if cfg!(feature = "plot") || formats.is_empty() {
        return formats.to_vec();
    }
    if !quiet {
        eprintln!("note: this yawdyn was built without the `plot` feature: no figures are written");
    }
    Vec::new()
}

/// Takes the lock of the output directory `dir` (a second run into it is refused: exit 2),
/// noting a stale lock taken over, and finishes the swap of a run killed while it replaced
/// its files ([`output::rundir::recover`]).
pub fn lock_dir(dir: &Path, quiet: bool) -> Result<output::rundir::DirLock, Failure> {
    let lock = output::rundir::DirLock::acquire(dir).map_err(input)?;
    if let (Some(pid), false) = (lock.took_over, quiet) {
        eprintln!(
            "note: took over the stale lock of process {pid}, which no longer runs ({})",
            lock.path().display()
        );
    }
    if output::rundir::recover(dir)? && !quiet {
        eprintln!(
            "note: finished replacing the files of an earlier run in {} that was stopped while \
             it replaced them",
            dir.display()
        );
    }
    Ok(lock)
}

/// What a SIGINT or SIGTERM does: `on_signal` runs on a thread of its own (it flushes what
/// the run has and says how to continue), then the process exits with 128 + the signal
/// number (130, 143).
pub fn on_interrupt<F>(on_signal: F) -> Result<(), Failure>
where
    F: Fn(&'static str) + Send + 'static,
{
    use signal_hook::consts::{SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM])?;
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            on_signal(if sig == SIGINT { "SIGINT" } else { "SIGTERM" });
            std::process::exit(128 + sig);
        }
    });
    Ok(())
}
