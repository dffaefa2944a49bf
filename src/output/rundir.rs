//! An output directory shared safely between runs: a lock held while a run works in it, a work
//! area for the run in progress, and the swap of the finished set of files.
//!
//! - [`DirLock`]: `DIR/.yawdyn.lock` (process id, host name, the process's start time),
//!   created exclusively. A second run into `DIR` is refused before any work; a lock left by a
//!   process of this host that no longer runs is stale and taken over.
//! - [`WORK_DIR`] (`DIR/.yawdyn-run/`): the run in progress: its journal
//!   ([`super::journal`]) and, at the end, the staged final files (`stage/`). A complete
//!   earlier result in `DIR` is untouched until the new set is complete.
//! - [`commit`]: the staged set replaces the old one. A marker written first makes the swap
//!   restartable: the old `run.toml` goes first (a folder without `run.toml` is not a complete
//!   result), the old set's other files next, then the new files and the new `run.toml` last.
//!   A run killed during the swap leaves the marker; the next run into `DIR` finishes the swap
//!   ([`recover`]) before anything else.

use super::OutputError;
use super::record::RUN_FILE;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

/// The lock file's name.
pub const LOCK_FILE: &str = ".yawdyn.lock";
/// The work area of the run in progress.
pub const WORK_DIR: &str = ".yawdyn-run";
/// The staged final files, inside [`WORK_DIR`].
pub const STAGE_DIR: &str = "stage";
/// The marker of a complete staged set (its file names, one a line), inside [`STAGE_DIR`].
pub const COMPLETE_FILE: &str = ".complete";

/// Files a resumable command (`sweep`, `map`, `basins`, `merge`) writes into its folder:
/// removed when a new set replaces an old one that had them, so that no file of the old run
/// stays beside the new ones.
pub const OWNED_FILES: &[&str] = &[
    "run.toml",
    "summary.csv",
    "poincare.csv",
    "bifurcation.png",
    "bifurcation.svg",
    "amplitude.png",
    "amplitude.svg",
    "map.csv",
    "attractors.csv",
    "basins.csv",
    "periodicity.png",
    "periodicity.svg",
    "lambda1.png",
    "lambda1.svg",
    "multistability.png",
    "multistability.svg",
    "basins.png",
    "basins.svg",
    "shard.toml",
    super::journal::JOURNAL_FILE,
];

/// A directory in use by another process.
#[derive(Debug, thiserror::Error)]
#[error(
    "{} is in use by yawdyn process {pid} on {host} (lock file {}); wait for that run to end, \
     or remove the lock file if that process is gone",
    dir.display(),
    lock.display()
)]
pub struct Busy {
    /// The output directory.
    pub dir: PathBuf,
    /// The lock file.
    pub lock: PathBuf,
    /// The holder's process id.
    pub pid: u32,
    /// The holder's host.
    pub host: String,
}

/// Why a lock could not be taken.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// Another live run holds it.
    #[error(transparent)]
    Busy(#[from] Busy),
    /// The lock file could not be created or read.
    #[error(transparent)]
    Io(#[from] OutputError),
}

/// The lock of an output directory, held until dropped (or [`DirLock::release`]).
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    /// The process id of a stale lock that was taken over.
    pub took_over: Option<u32>,
}

/// This host's name.
pub fn host_name() -> String {
    fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| fs::read_to_string("/etc/hostname"))
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "localhost".into())
}

/// The start time of process `pid` (clock ticks since boot, `/proc/PID/stat` field 22), where
/// the system tells it.
fn start_time(pid: u32) -> Option<u64> {
    let s = fs::read_to_string(format!("/proc/{pid}/stat")).ok()?;
    // The command name (field 2) is in parentheses and may hold spaces.
    let rest = &s[s.rfind(')')? + 2..];
    rest.split(' ').nth(19)?.parse().ok()
}

/// Whether process `pid` (started at `start`, when known) is gone: only where `/proc` tells.
fn is_dead(pid: u32, start: Option<u64>) -> bool {
    if !Path::new("/proc/self/stat").exists() {
        return false;
    }
    match start_time(pid) {
        None => true,
        Some(t) => start.is_some_and(|s| s != t),
    }
}

struct Holder {
    pid: u32,
    host: String,
    start: Option<u64>,
}

fn parse_lock(text: &str) -> Option<Holder> {
    let mut pid = None;
    let mut host = None;
    let mut start = None;
    for l in text.lines() {
        match l.split_once('=') {
            Some(("pid", v)) => pid = v.parse().ok(),
            Some(("host", v)) => host = Some(v.to_string()),
            Some(("start", v)) => start = v.parse().ok(),
            _ => {}
        }
    }
    Some(Holder {
        pid: pid?,
        host: host?,
        start,
    })
}

impl DirLock {
    /// Takes the lock of `dir` (which exists), taking over a stale one.
    pub fn acquire(dir: &Path) -> Result<DirLock, LockError> {
        let path = dir.join(LOCK_FILE);
        let me = std::process::id();
        let host = host_name();
        let text = format!(
            "pid={me}\nhost={host}\nstart={}\n",
            start_time(me).map_or_else(String::new, |t| t.to_string())
        );
        let mut took_over = None;
        for _ in 0..3 {
            match OpenOptions::new().write(true).create_new(true).open(&path) {
                Ok(mut f) => {
                    f.write_all(text.as_bytes())
                        .and_then(|()| f.sync_all())
                        .map_err(|e| OutputError::io(&path, e))?;
                    return Ok(DirLock { path, took_over });
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {}
                Err(e) => return Err(OutputError::io(&path, e).into()),
            }
            let held = fs::read_to_string(&path).unwrap_or_default();
            let stale = match parse_lock(&held) {
                Some(h) if h.host == host && is_dead(h.pid, h.start) => {
                    took_over = Some(h.pid);
                    true
                }
                Some(h) => {
                    return Err(Busy {
                        dir: dir.to_path_buf(),
                        lock: path,
                        pid: h.pid,
                        host: h.host,
                    }
                    .into());
                }
                // Unreadable: a holder killed while writing it, unless it is being written now.
                None => fs::metadata(&path)
                    .and_then(|m| m.modified())
                    .ok()
                    .and_then(|t| t.elapsed().ok())
                    .is_some_and(|age| age.as_secs() >= 5),
            };
            if !stale {
                return Err(Busy {
                    dir: dir.to_path_buf(),
                    lock: path,
                    pid: 0,
                    host: "unknown".into(),
                }
                .into());
            }
            // Take the stale lock over: moved aside under a name of our own, so that of two
            // runs taking it over at once only one removes it.
            let aside = super::temp_path(&path);
            if fs::rename(&path, &aside).is_ok() {
                let _ = fs::remove_file(&aside);
            }
        }
        Err(OutputError::io(
            &path,
            io::Error::other("could not take over the stale lock"),
        )
        .into())
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Removes the lock file.
    pub fn release(self) {
        drop(self);
    }
}

impl Drop for DirLock {
    fn drop(&mut self) {
        let _ = fs::remove_file(&self.path);
    }
}

/// The work area of `dir`'s run in progress.
pub fn work_dir(dir: &Path) -> PathBuf {
    dir.join(WORK_DIR)
}

/// The staging folder of `dir`'s run in progress.
pub fn stage_dir(dir: &Path) -> PathBuf {
    work_dir(dir).join(STAGE_DIR)
}

/// Creates an empty staging folder (a stale one from an earlier run is cleared).
pub fn new_stage(dir: &Path) -> Result<PathBuf, OutputError> {
    let stage = stage_dir(dir);
    if stage.exists() {
        fs::remove_dir_all(&stage).map_err(|e| OutputError::io(&stage, e))?;
    }
    fs::create_dir_all(&stage).map_err(|e| OutputError::io(&stage, e))?;
    Ok(stage)
}

/// Replaces the result in `dir` by the staged set (see the module docs), then removes the work
/// area. Call with the lock held.
pub fn commit(dir: &Path) -> Result<(), OutputError> {
    let stage = stage_dir(dir);
    let mut names: Vec<String> = Vec::new();
    for e in fs::read_dir(&stage).map_err(|e| OutputError::io(&stage, e))? {
        let e = e.map_err(|e| OutputError::io(&stage, e))?;
        let name = e.file_name().to_string_lossy().into_owned();
        if !name.starts_with('.') {
            names.push(name);
        }
    }
    names.sort();
    let mut list = names.join("\n");
    list.push('\n');
    super::write_atomic(&stage.join(COMPLETE_FILE), list.as_bytes())?;
    finish_swap(dir)
}

/// Finishes a swap that a killed run began: `Ok(true)` when there was one. Call with the lock
/// held, before anything else is done in `dir`.
pub fn recover(dir: &Path) -> Result<bool, OutputError> {
    if stage_dir(dir).join(COMPLETE_FILE).is_file() {
        finish_swap(dir)?;
        Ok(true)
    } else {
        Ok(false)
    }
}

fn finish_swap(dir: &Path) -> Result<(), OutputError> {
    let stage = stage_dir(dir);
    let marker = stage.join(COMPLETE_FILE);
    let list = fs::read_to_string(&marker).map_err(|e| OutputError::io(&marker, e))?;
    let new: Vec<&str> = list.lines().filter(|l| !l.is_empty()).collect();
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |e| OutputError::io(&p, e)
    };
    // 1. The old record: from now on the folder is marked incomplete.
    let old_record = dir.join(RUN_FILE);
    if old_record.exists() && stage.join(RUN_FILE).exists() {
        fs::remove_file(&old_record).map_err(io(&old_record))?;
    }
    // 2. The old set's other files that the new set does not replace.
    for f in OWNED_FILES {
        let p = dir.join(f);
        if !new.contains(f) && p.is_file() {
            fs::remove_file(&p).map_err(io(&p))?;
        }
    }
    // 3. The new files, the record last (a name already moved is skipped on a restart).
    let mut order: Vec<&str> = new.iter().copied().filter(|f| *f != RUN_FILE).collect();
    if new.contains(&RUN_FILE) {
        order.push(RUN_FILE);
    }
    for f in order {
        let from = stage.join(f);
        if from.exists() {
            fs::rename(&from, dir.join(f)).map_err(io(&from))?;
        }
    }
    super::sync_dir(dir).map_err(io(dir))?;
    let work = work_dir(dir);
    fs::remove_dir_all(&work).map_err(io(&work))?;
    super::sync_dir(dir).map_err(io(dir))
}

/// Removes the work area of `dir` (a fresh run discarding an interrupted one).
pub fn discard_work(dir: &Path) -> Result<(), OutputError> {
    let work = work_dir(dir);
    if work.exists() {
        fs::remove_dir_all(&work).map_err(|e| OutputError::io(&work, e))?;
    }
    Ok(())
}

/// Creates the work area of `dir`.
pub fn create_work(dir: &Path) -> Result<PathBuf, OutputError> {
    let work = work_dir(dir);
    fs::create_dir_all(&work).map_err(|e| OutputError::io(&work, e))?;
    Ok(work)
}

/// Whether a file exists and is a regular file (used for `run.toml` of a complete result).
pub fn has_result(dir: &Path) -> bool {
    File::open(dir.join(RUN_FILE)).is_ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_second_lock_is_refused_and_a_dead_holders_taken_over() {
        let dir = tempfile::tempdir().unwrap();
        let l = DirLock::acquire(dir.path()).unwrap();
        assert!(l.took_over.is_none());
        let e = DirLock::acquire(dir.path()).unwrap_err();
        let m = e.to_string();
        assert!(matches!(e, LockError::Busy(_)), "{m}");
        assert!(
            m.contains(&std::process::id().to_string()) && m.contains(LOCK_FILE),
            "{m}"
        );
        l.release();
        assert!(!dir.path().join(LOCK_FILE).exists());
        // A lock of a process that no longer runs (pid beyond any pid_max) is stale.
        let host = host_name();
        fs::write(
            dir.path().join(LOCK_FILE),
            format!("pid=4999999\nhost={host}\nstart=1\n"),
        )
        .unwrap();
        let l = DirLock::acquire(dir.path()).unwrap();
        assert_eq!(l.took_over, Some(4999999));
        drop(l);
        // Another host's lock cannot be judged: refused.
        fs::write(
            dir.path().join(LOCK_FILE),
            "pid=1\nhost=some-other-node\nstart=1\n",
        )
        .unwrap();
        assert!(DirLock::acquire(dir.path()).is_err());
    }

    #[test]
    fn a_staged_set_replaces_the_old_one_and_a_broken_swap_is_finished() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path();
        for f in ["run.toml", "summary.csv", "amplitude.svg"] {
            fs::write(d.join(f), "old").unwrap();
        }
        fs::write(d.join("notes.txt"), "mine").unwrap();
        let stage = new_stage(d).unwrap();
        for f in ["run.toml", "summary.csv", "poincare.csv"] {
            fs::write(stage.join(f), "new").unwrap();
        }
        commit(d).unwrap();
        let mut names: Vec<String> = fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        assert_eq!(
            names,
            ["notes.txt", "poincare.csv", "run.toml", "summary.csv"]
        );
        assert_eq!(fs::read_to_string(d.join("summary.csv")).unwrap(), "new");
        // A swap stopped half way (marker written, one file moved) is finished by recover.
        let stage = new_stage(d).unwrap();
        for f in ["run.toml", "summary.csv"] {
            fs::write(stage.join(f), "newer").unwrap();
        }
        fs::write(stage.join(COMPLETE_FILE), "run.toml\nsummary.csv\n").unwrap();
        fs::rename(stage.join("summary.csv"), d.join("summary.csv")).unwrap();
        assert!(recover(d).unwrap());
        assert_eq!(fs::read_to_string(d.join("run.toml")).unwrap(), "newer");
        assert!(!d.join("poincare.csv").exists());
        assert!(!work_dir(d).exists());
        assert!(!recover(d).unwrap());
    }
}
