//! What every command does the same way: its output directory (resolved, created and checked
//! before any work) and whether it draws figures.

use crate::{Failure, input};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The output directory this run created, if it did (removed again on bad input, when empty).
static CREATED: Mutex<Option<PathBuf>> = Mutex::new(None);
use yawdyn::output::journal::Entry;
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

/// Sets the output directory of this run (for `--json`), for a command that writes into
/// folders of its own (`reproduce`).
pub fn set_written_dir(dir: &Path) {
    *WRITTEN.lock().unwrap_or_else(|e| e.into_inner()) = Some(dir.to_path_buf());
}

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

/// A resumable run in an output directory, the same for every command that computes an
/// ensemble (`sweep`: points; `map`: cells with all their initial states; `basins`: initial
/// states; the journal's [`Entry`]): the folder's lock, the journal of finished entries
/// (continued with `--resume`, else fresh), the interrupt handler, the staging folder, and the
/// swap of the finished set.
pub struct Session<E: Entry = yawdyn::sweep::SweepPoint> {
    dir: PathBuf,
    lock: Option<output::rundir::DirLock>,
    live: std::sync::Arc<Live>,
    /// The entries an interrupted run left (when resuming).
    pub done: Vec<E>,
    resume_hint: String,
}

/// What [`Session::open`] found.
pub enum Opened<E: Entry = yawdyn::sweep::SweepPoint> {
    /// A run to do.
    Run(Session<E>),
    /// `--resume` on a folder holding the complete result of this very run: the message.
    Complete(String),
}

/// The journal, and what the interrupt handler reports.
struct Live {
    journal: Mutex<output::journal::Journal>,
    saved: std::sync::atomic::AtomicU64,
}

impl<E: Entry> Session<E> {
    /// Takes `dir`'s lock and opens its journal for a run of `identity` over `total` points:
    /// with `resume`, the interrupted run's journal (refused, exit 2, when its identity differs);
    /// else a fresh one (an interrupted run is discarded, with a note). `resume_hint` is the
    /// command that continues this run, for the messages. Installs the SIGINT/SIGTERM handler.
    pub fn open(
        dir: &Path,
        identity: &output::journal::Identity,
        total: usize,
        resume: bool,
        quiet: bool,
        resume_hint: String,
    ) -> Result<Opened<E>, Failure> {
        use output::journal::{self, JOURNAL_FILE, Journal};
        use output::rundir;
        let lock = lock_dir(dir, quiet)?;
        let path = rundir::work_dir(dir).join(JOURNAL_FILE);
        let mut done = Vec::new();
        let journal = if resume && path.is_file() {
            let c = journal::read::<E>(&path).map_err(|e| {
                input(anyhow::anyhow!(
                    "cannot resume {}: {e}; run without --resume to start over",
                    dir.display()
                ))
            })?;
            if let Some(why) = c.identity.mismatch(identity) {
                return Err(input(anyhow::anyhow!(
                    "cannot resume {}: its interrupted run was made with another config or \
                     program ({why}); run without --resume to start over, or choose another \
                     --out",
                    dir.display()
                )));
            }
            if c.torn && !quiet {
                eprintln!(
                    "note: dropped the torn last row of {} (a point cut off when the run \
                     stopped; it is computed again)",
                    path.display()
                );
            }
            done = c.points;
            if !quiet {
                eprintln!(
                    "resuming {}: {} of {total} {} are done",
                    dir.display(),
                    done.len(),
                    E::UNIT,
                );
            }
            Journal::resume(&path, c.valid_len)?
        } else {
            if resume {
                if let Some(msg) = complete_result(dir, identity)? {
                    return Ok(Opened::Complete(msg));
                }
                if !quiet {
                    eprintln!(
                        "note: no interrupted run in {}; starting from the first point",
                        dir.display()
                    );
                }
            } else if path.is_file() && !quiet {
                eprintln!(
                    "note: discarding the interrupted run in {} (continue such a run with \
                     --resume)",
                    dir.display()
                );
            }
            rundir::discard_work(dir)?;
            rundir::create_work(dir)?;
            Journal::create(&path, identity)?
        };
        let stage = rundir::stage_dir(dir);
        std::fs::create_dir_all(&stage).map_err(|e| output::OutputError::io(&stage, e))?;
        let live = std::sync::Arc::new(Live {
            journal: Mutex::new(journal),
            saved: (done.len() as u64).into(),
        });
        {
            let live = std::sync::Arc::clone(&live);
            let lock_path = lock.path().to_path_buf();
            let dir = dir.to_path_buf();
            let hint = resume_hint.clone();
            on_interrupt(move |sig| {
                let mut j = live.journal.lock().unwrap_or_else(|e| e.into_inner());
                let _ = j.sync();
                let saved = live.saved.load(std::sync::atomic::Ordering::SeqCst);
                // The lock is ours unless the run has finished and released it.
                let mine = format!("pid={}\n", std::process::id());
                if std::fs::read_to_string(&lock_path).is_ok_and(|t| t.starts_with(&mine)) {
                    let _ = std::fs::remove_file(&lock_path);
                }
                eprintln!(
                    "\ninterrupted by {sig}: {saved} of {total} {} are saved in {}; \
                     continue with: {hint}",
                    E::UNIT,
                    dir.display()
                );
            })?;
        }
        Ok(Opened::Run(Session {
            dir: dir.to_path_buf(),
            lock: Some(lock),
            live,
            done,
            resume_hint,
        }))
    }

    /// The staging folder: the `.partial` tables and the final set go there.
    pub fn stage(&self) -> PathBuf {
        output::rundir::stage_dir(&self.dir)
    }

    /// Journals a finished entry (from the worker threads).
    pub fn record(&self, p: &E) {
        let mut j = self.live.journal.lock().unwrap_or_else(|e| e.into_inner());
        j.append(p);
        if j.error().is_none() {
            self.live
                .saved
                .fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        }
    }

    /// A write error during the run: exit 1, with the path and the command that continues.
    pub fn failed(&self, e: impl std::fmt::Display) -> Failure {
        Failure::Run(anyhow::anyhow!(
            "{e}; the {} finished before it are kept in {}: free space or fix the folder, \
             then continue with: {}",
            E::UNIT,
            output::rundir::work_dir(&self.dir).display(),
            self.resume_hint
        ))
    }

    /// [`Session::failed`] for an error from the writers of the final set.
    pub fn failed_run(&self, e: Failure) -> Failure {
        match e {
            Failure::Run(e) => Failure::Run(e.context(format!(
                "the {} are kept; continue with: {}",
                E::UNIT,
                self.resume_hint
            ))),
            other => other,
        }
    }

    /// Bad input found when the work starts (e.g. a solver option): the work area is removed,
    /// exit 2.
    pub fn bad_input<X: Into<anyhow::Error>>(&self, e: X) -> Failure {
        let _ = output::rundir::discard_work(&self.dir);
        input(e)
    }

    /// After the last point: the first journal write error, if any (exit 1), else the journal
    /// synced.
    pub fn finish_journal(&self) -> Result<(), Failure> {
        let mut j = self.live.journal.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(e) = j.error() {
            return Err(self.failed(e));
        }
        j.sync().map_err(|e| self.failed(e))
    }

    /// Puts the journal into the final set (a shard's folder keeps its points for `merge`).
    pub fn keep_journal(&self) -> Result<(), Failure> {
        let j = output::rundir::work_dir(&self.dir).join(output::journal::JOURNAL_FILE);
        std::fs::copy(&j, self.stage().join(output::journal::JOURNAL_FILE))
            .map_err(|e| self.failed(output::OutputError::io(&j, e)))?;
        Ok(())
    }

    /// Swaps the staged set into the folder and releases the lock. The interrupt handler waits
    /// for the journal's lock, held here: no signal ends the swap half way (and a kill -9
    /// during it is finished by the next run into the folder).
    pub fn commit(mut self) -> Result<(), Failure> {
        let guard = self.live.journal.lock().unwrap_or_else(|e| e.into_inner());
        output::rundir::commit(&self.dir).map_err(|e| self.failed(e))?;
        if let Some(l) = self.lock.take() {
            l.release();
        }
        drop(guard);
        Ok(())
    }
}

/// `--resume` on a folder without an interrupted run: the message when it holds the complete
/// result of this very run (nothing to do), an error when it holds another run's; `None` when
/// it holds no result.
fn complete_result(
    dir: &Path,
    identity: &output::journal::Identity,
) -> Result<Option<String>, Failure> {
    let rt = dir.join(output::record::RUN_FILE);
    let Ok(text) = std::fs::read_to_string(&rt) else {
        return Ok(None);
    };
    let t: toml::Table = text.parse().unwrap_or_default();
    let producer = t.get("producer").and_then(|p| p.as_table());
    let get = |k: &str| producer.and_then(|p| p.get(k)).and_then(|v| v.as_str());
    let range = match output::shard::Manifest::read(dir) {
        Ok(m) => (m.shard.first, m.shard.end),
        Err(_) => (0, identity.grid),
    };
    if get("config_hash") == Some(identity.config_hash.as_str())
        && get("version") == Some(output::record::VERSION)
        && range == identity.range
    {
        return Ok(Some(format!(
            "nothing to resume: {} holds the complete result of this run",
            dir.display()
        )));
    }
    Err(input(anyhow::anyhow!(
        "cannot resume {}: it holds the complete result of another run (another config, \
         version or shard) and no interrupted run; run without --resume to replace it",
        dir.display()
    )))
}

/// The grid indices a run computes: all `n`, or those of `--shard K/N` (refused, exit 2,
/// when N is above `n`; `unit` names the grid's units).
pub fn shard_part(
    shard: Option<(usize, usize)>,
    n: usize,
    unit: &str,
) -> Result<std::ops::Range<usize>, Failure> {
    match shard {
        None => Ok(0..n),
        Some((k, of)) if of > n => Err(input(anyhow::anyhow!(
            "--shard {k}/{of}: more shards than the grid's {n} {unit}"
        ))),
        Some((k, of)) => Ok(output::shard::shard_range(n, k, of)),
    }
}

/// The command line that continues a run of `command` on `config` into `dir`.
pub fn resume_command(
    command: &str,
    config: &Path,
    dir: &Path,
    shard: Option<(usize, usize)>,
) -> String {
    let mut s = String::from("yawdyn");
    for o in crate::override_texts() {
        s.push_str(&format!(" --set '{o}'"));
    }
    s.push_str(&format!(
        " {command} {} --out {}",
        config.display(),
        dir.display()
    ));
    if let Some((k, of)) = shard {
        s.push_str(&format!(" --shard {k}/{of}"));
    }
    s.push_str(" --resume");
    s
}

/// Writes the manifest (`shard.toml`) of shard `k` of `of` over the grid indices `range` into
/// `dir`: the run's `identity` (version, config hash, kernel, grid, mode), its config and
/// overrides, and `totals` (the `[totals]` of its `run.toml`).
pub fn write_manifest<T: serde::Serialize>(
    dir: &Path,
    (k, of): (usize, usize),
    identity: &output::journal::Identity,
    config: &Path,
    text: &output::record::ConfigText,
    totals: &T,
) -> Result<(), Failure> {
    use output::shard::{MANIFEST_FILE, Manifest, ShardInfo};
    let m = Manifest {
        shard: ShardInfo {
            index: k,
            count: of,
            first: identity.range.0,
            end: identity.range.1,
            grid_points: identity.grid,
            mode: identity.mode.clone(),
            version: identity.version.clone(),
            config_hash: identity.config_hash.clone(),
            kernel: identity.kernel.clone(),
            config: config.display().to_string(),
            config_abs: std::path::absolute(config)
                .unwrap_or_else(|_| config.to_path_buf())
                .display()
                .to_string(),
            overrides: text.overrides.clone(),
        },
        totals: toml::Table::try_from(totals).unwrap_or_default(),
    };
    output::write_atomic(&dir.join(MANIFEST_FILE), m.to_toml().as_bytes())?;
    Ok(())
}

/// The run config of a map or basins task.
fn engine_run(task: &yawdyn::config::Task) -> &yawdyn::config::RunSpec {
    use yawdyn::config::Task;
    match task {
        Task::Map { run, .. } | Task::Basins { run, .. } => run,
        _ => unreachable!("a config loaded for map or basins has its task"),
    }
}

/// Loads and checks the config of a command on the ensemble engine (`map`, `basins`):
/// everything that can be wrong with it, its integrator's step options included, is found
/// before any work. `extra` overrides apply after the command line's (`merge` passes the
/// shards'); returns the spec and every override's text, for the run record.
pub fn load_engine_config(
    path: &Path,
    command: yawdyn::config::Command,
    extra: &[yawdyn::config::Override],
) -> Result<(yawdyn::config::Spec, Vec<String>), Failure> {
    use yawdyn::integrate::Method;
    let loaded = crate::load_config_with(path, command, extra)?;
    let ig = &engine_run(&loaded.task).integrator;
    match ig.method {
        Method::Rk4 => {
            yawdyn::sweep::ReferenceRk4::new(ig.steps_per_period as usize).map_err(input)?;
        }
        Method::Dopri5 | Method::Dop853 => {
            ig.adaptive_for_period(1.0).validate().map_err(input)?;
        }
    }
    let mut overrides = crate::override_texts();
    overrides.extend(extra.iter().map(|o| o.text.clone()));
    Ok((loaded, overrides))
}

/// The config text a map or basins run records and hashes: the file, its overrides and the
/// ship file its model names.
pub fn engine_config_text(
    spec: &yawdyn::config::Spec,
    overrides: &[String],
) -> Result<output::record::ConfigText, Failure> {
    let run = engine_run(&spec.task);
    let ship_file = run.model.ship().and_then(|s| s.ship_file.clone());
    output::record::ConfigText::new(&spec.common.source.text, overrides, ship_file.as_deref())
        .map_err(input)
}
