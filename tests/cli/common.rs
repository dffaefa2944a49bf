//! Helpers shared by every module of the integration suite.

use assert_cmd::Command;
use std::path::{Path, PathBuf};

/// The `yawdyn` binary under test. `cargo_bin` honours the target runner (qemu-aarch64 in
/// `.ci/aarch64`); the fault-injection and progress variables of the environment are removed so
/// that a developer's shell cannot change what a test sees.
pub fn yawdyn() -> Command {
    let mut c = Command::cargo_bin("yawdyn").unwrap();
    c.env_remove("YAWDYN_FAULT_WRITE_AFTER")
        .env_remove("YAWDYN_PROGRESS_SECS");
    c
}

/// The same binary as a plain [`std::process::Command`], for tests that spawn it and signal or
/// kill the child.
pub fn yawdyn_process() -> std::process::Command {
    use assert_cmd::cargo::CommandCargoExt;
    let mut c = std::process::Command::cargo_bin("yawdyn").unwrap();
    c.env_remove("YAWDYN_FAULT_WRITE_AFTER")
        .env_remove("YAWDYN_PROGRESS_SECS");
    c
}

/// A path inside the repository (configs, sources, docs).
pub fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// A finished process's standard error, as text.
pub fn stderr(o: &std::process::Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

// ---------------------------------------------------------------------------------------------
// Runs that survive (faults.rs for sweeps, map_resume.rs for maps and basins): a command on a
// config of its own, killed, terminated or resumed, compared byte for byte with a reference.

use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

/// A command (`sweep`, `map`, `basins`) and its config, written as `<command>.toml` in a
/// temporary folder that also holds the runs' output folders.
pub struct Case {
    _tmp: tempfile::TempDir,
    root: PathBuf,
    /// The config file.
    pub config: PathBuf,
    /// The subcommand.
    pub command: &'static str,
    /// The result files that a resumed or merged run must write byte for byte.
    pub files: &'static [&'static str],
}

impl Case {
    /// `command` on the config `text`; `files` are its result files.
    pub fn new(command: &'static str, text: &str, files: &'static [&'static str]) -> Self {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path().to_path_buf();
        let config = root.join(format!("{command}.toml"));
        std::fs::write(&config, text).unwrap();
        Self {
            _tmp: tmp,
            root,
            config,
            command,
            files,
        }
    }

    /// The output folder `name` of a run (not created).
    pub fn dir(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    /// The command into `out` on `threads` threads, with the further arguments `extra`.
    pub fn cmd(&self, out: &Path, threads: usize, extra: &[&str]) -> std::process::Command {
        let mut c = yawdyn_process();
        c.arg(self.command)
            .arg(&self.config)
            .arg("--out")
            .arg(out)
            .args(extra)
            .env("RAYON_NUM_THREADS", threads.to_string())
            .stdin(Stdio::null());
        c
    }

    /// [`Self::cmd`], run to its end.
    pub fn run(&self, out: &Path, threads: usize, extra: &[&str]) -> Output {
        self.cmd(out, threads, extra).output().unwrap()
    }

    /// The uninterrupted run on `threads` threads (it must succeed), for comparison.
    pub fn reference(&self, threads: usize) -> PathBuf {
        let d = self.dir(&format!("reference-{threads}"));
        let o = self.run(&d, threads, &["--quiet"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        d
    }

    /// Asserts that `dir` holds the files of `reference`, byte for byte, and its `run.toml`
    /// apart from `[machine]`; no work area, no lock.
    pub fn assert_same(&self, reference: &Path, dir: &Path) {
        for f in self.files {
            let a = std::fs::read(reference.join(f)).unwrap();
            let b = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
            assert!(
                a == b,
                "{f} differs between {} and {}",
                reference.display(),
                dir.display()
            );
        }
        assert_eq!(record(reference), record(dir));
        assert!(
            !dir.join(".yawdyn-run").exists(),
            "the work area is removed"
        );
        assert!(!dir.join(".yawdyn.lock").exists(), "the lock is released");
    }

    /// Asserts that no result file and no `run.toml` is in `dir` (an unfinished run).
    pub fn no_final_files(&self, dir: &Path) {
        for f in self.files.iter().chain(&["run.toml"]) {
            assert!(
                !dir.join(f).exists(),
                "{f} in {} before the run finished",
                dir.display()
            );
        }
    }
}

/// `run.toml` without `[machine]` (wall time, host).
pub fn record(d: &Path) -> toml::Table {
    let text = std::fs::read_to_string(d.join("run.toml")).unwrap();
    let mut t: toml::Table = text.parse().unwrap();
    t.remove("machine");
    t
}

/// The journal of an unfinished run in `dir`.
pub fn journal(dir: &Path) -> PathBuf {
    dir.join(".yawdyn-run").join("points.journal")
}

/// Whole entry lines (points, cells, states) in the journal of `dir`, the header not counted.
pub fn journal_entries(dir: &Path) -> usize {
    std::fs::read(journal(dir))
        .map(|b| b.iter().filter(|&&c| c == b'\n').count().saturating_sub(1))
        .unwrap_or(0)
}

/// Waits until the journal of `dir` holds `n` entries (or the child ended); whether it did.
pub fn wait_for_entries(child: &mut Child, dir: &Path, n: usize) -> bool {
    let t0 = Instant::now();
    while t0.elapsed() < Duration::from_secs(600) {
        if journal_entries(dir) >= n {
            return true;
        }
        if child.try_wait().unwrap().is_some() {
            return false;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    panic!("no {n} entries in {} after 600 s", dir.display());
}

/// Kills `case`'s run into `name` (threads `threads.0`) with SIGKILL once `at` entries are
/// saved: nothing final written and at least `at` entries kept; `--resume` with `threads.1`
/// threads reports the stale lock and gives the bytes of `reference`.
pub fn kill_and_resume(
    case: &Case,
    reference: &Path,
    name: &str,
    at: usize,
    threads: (usize, usize),
) {
    let d = case.dir(name);
    let mut child = case.cmd(&d, threads.0, &["--quiet"]).spawn().unwrap();
    let killed = wait_for_entries(&mut child, &d, at);
    child.kill().unwrap();
    child.wait().unwrap();
    if !killed {
        // Finished before the kill point (a very fast machine): nothing to resume.
        eprintln!("skipped: the run finished before {at} entries were saved");
        return;
    }
    case.no_final_files(&d);
    let saved = journal_entries(&d);
    assert!(saved >= at, "{saved} entries saved, {at} were on disk");
    let o = case.run(&d, threads.1, &["--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("stale lock") && e.contains("resuming"), "{e}");
    case.assert_same(reference, &d);
}

/// SIGTERM to `case`'s run (2 threads) once `at` entries are saved: exit 143 with the command's
/// resume hint, the lock released, nothing final written; then `--resume` (1 thread, no stale
/// lock) gives the bytes of `reference`.
pub fn terminate_and_resume(case: &Case, reference: &Path, at: usize) {
    let d = case.dir("terminated");
    let mut child = case.cmd(&d, 2, &[]).stderr(Stdio::piped()).spawn().unwrap();
    if !wait_for_entries(&mut child, &d, at) {
        eprintln!("skipped: the run finished before the signal");
        return;
    }
    let pid = child.id().to_string();
    assert!(
        std::process::Command::new("kill")
            .args(["-TERM", &pid])
            .status()
            .unwrap()
            .success()
    );
    let o = child.wait_with_output().unwrap();
    if o.status.code() == Some(0) {
        return; // finished before the signal arrived
    }
    assert_eq!(o.status.code(), Some(143), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("interrupted by SIGTERM")
            && e.contains(&format!("{} ", case.command))
            && e.contains("--resume"),
        "{e}"
    );
    assert!(
        !d.join(".yawdyn.lock").exists(),
        "the lock is released on SIGTERM"
    );
    case.no_final_files(&d);
    let o = case.run(&d, 1, &["--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(!stderr(&o).contains("stale lock"), "{}", stderr(&o));
    case.assert_same(reference, &d);
}

/// Runs `yawdyn CMD` on the config `text` (written as `bad.toml` in `dir`) and asserts the
/// bad-input contract: exit 2, a message with `needle` and the file's `bad.toml:` location, no
/// panic, and no output folder (`dir/out-<what>`) written.
pub fn assert_bad_input(dir: &Path, what: &str, text: &str, cmd: &str, needle: &str) {
    let p = dir.join("bad.toml");
    std::fs::write(&p, text).unwrap();
    let out_dir = dir.join(format!("out-{}", what.replace(' ', "-")));
    let out = yawdyn()
        .arg(cmd)
        .arg(&p)
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{what}: {err}");
    assert!(err.contains(needle), "{what}: {err:?} lacks {needle:?}");
    assert!(err.contains("bad.toml:"), "{what}: {err}");
    assert!(!out_dir.exists(), "{what}: wrote {}", out_dir.display());
    assert!(!err.contains("panicked"), "{what}: {err}");
}

/// The points of the sweep that the sweep config `text` describes (loaded as `yawdyn sweep`
/// would, then run through the library).
pub fn sweep_points(text: &str) -> Vec<yawdyn::sweep::SweepPoint> {
    use yawdyn::config::{self, Task};
    let (run, sweep) = match config::load_str(Path::new("s.toml"), text, config::Command::Sweep)
        .unwrap()
        .task
    {
        Task::Sweep { run, sweep } => (run, sweep),
        other => panic!("not a sweep task: {other:?}"),
    };
    yawdyn::run::run_config(&run, &sweep, &|_| {})
        .unwrap()
        .points
}
