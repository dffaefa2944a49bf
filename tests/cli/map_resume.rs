//! Maps and basins that survive (issue 13), as sweeps do (tests/cli/faults.rs): a `map` or
//! `basins` run killed (SIGKILL, SIGTERM) half way and resumed, shards merged, missing,
//! overlapping or of another command, another config on `--resume`, a busy folder, a complete
//! result left whole by a run killed into its folder. Every resumed or merged output is compared
//! byte for byte with an uninterrupted run, for 1 and 2 threads.

use crate::common::{stderr, yawdyn_process as yawdyn};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

/// Natively the runs are long enough to be killed half way; under qemu (aarch64) smaller.
const NATIVE: bool = cfg!(target_arch = "x86_64");

/// A map of Fig 6's model, two random initial states per cell (x points by 20).
fn map_config(x_points: usize) -> String {
    format!(
        r#"title = "map resume"
[duffing]
gamma = 0.05
alpha1 = 0.1
alpha2 = 0.5
delta = 0.01
F = 0.3
[integrator]
method = "rk4"
steps_per_period = 100
[map]
x = {{ parameter = "omega", range = [0.3, 1.9], points = {x_points} }}
y = {{ parameter = "F", range = [0.1, 0.6], points = 20 }}
initial_states = {{ kind = "random", y = [-1.0, 1.0], ydot = [-1.0, 1.0], count = 2 }}
transient_periods = 150
record_periods = 40
p_max = 8
"#
    )
}

/// Cells of the map of [`map_config`] the kill tests use.
const MAP_X: usize = if NATIVE { 60 } else { 6 };

/// Basins at Fig 5(a)'s hysteresis band (two period-1 attractors), `ny` by 6 states.
fn basins_config(ny: usize) -> String {
    format!(
        r#"title = "basins resume"
[duffing]
gamma = 0.0228
alpha1 = 0.6457
alpha2 = 0.0716
delta = 0.0106
F = 0.0358
[integrator]
method = "rk4"
steps_per_period = 60
[forcing]
omega = 0.87
[basins]
y0 = {{ range = [-3.0, 3.0], points = {ny} }}
ydot0 = {{ range = [-3.0, 3.0], points = 6 }}
transient_periods = 120
record_periods = 16
p_max = 4
"#
    )
}

const BASINS_Y: usize = if NATIVE { 30 } else { 4 };

/// A command and its config in a folder of its own.
struct Case {
    _tmp: tempfile::TempDir,
    root: PathBuf,
    config: PathBuf,
    command: &'static str,
    files: &'static [&'static str],
}

const MAP_FILES: &[&str] = &[
    "map.csv",
    "attractors.csv",
    "periodicity.png",
    "amplitude.png",
    "multistability.png",
];
const BASINS_FILES: &[&str] = &["basins.csv", "attractors.csv", "basins.png"];

impl Case {
    fn new(command: &'static str, text: &str) -> Self {
        let tmp = tempfile::tempdir().unwrap();
        let root = tmp.path().to_path_buf();
        let config = root.join(format!("{command}.toml"));
        std::fs::write(&config, text).unwrap();
        let files = if command == "map" {
            MAP_FILES
        } else {
            BASINS_FILES
        };
        Self {
            _tmp: tmp,
            root,
            config,
            command,
            files,
        }
    }

    fn map() -> Self {
        Self::new("map", &map_config(MAP_X))
    }

    fn basins() -> Self {
        Self::new("basins", &basins_config(BASINS_Y))
    }

    fn dir(&self, name: &str) -> PathBuf {
        self.root.join(name)
    }

    fn cmd(&self, out: &Path, threads: usize, extra: &[&str]) -> Command {
        let mut c = yawdyn();
        c.arg(self.command)
            .arg(&self.config)
            .arg("--out")
            .arg(out)
            .args(extra)
            .env("RAYON_NUM_THREADS", threads.to_string())
            .stdin(Stdio::null());
        c
    }

    fn run(&self, out: &Path, threads: usize, extra: &[&str]) -> Output {
        self.cmd(out, threads, extra).output().unwrap()
    }

    fn reference(&self, threads: usize) -> PathBuf {
        let d = self.dir(&format!("reference-{threads}"));
        let o = self.run(&d, threads, &["--quiet"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        d
    }

    /// Asserts that `dir` holds the files of `reference`, byte for byte, and its `run.toml`
    /// apart from `[machine]`; no work area, no lock.
    fn assert_same(&self, reference: &Path, dir: &Path) {
        for f in self.files {
            let a = std::fs::read(reference.join(f)).unwrap();
            let b = std::fs::read(dir.join(f)).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
            assert!(
                a == b,
                "{f} differs: {} {}",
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

    fn no_final_files(&self, dir: &Path) {
        for f in self.files.iter().chain(&["run.toml"]) {
            assert!(!dir.join(f).exists(), "{f} before the run finished");
        }
    }
}

/// `run.toml` without `[machine]` (wall time, host).
fn record(d: &Path) -> toml::Table {
    let text = std::fs::read_to_string(d.join("run.toml")).unwrap();
    let mut t: toml::Table = text.parse().unwrap();
    t.remove("machine");
    t
}

fn journal_entries(dir: &Path) -> usize {
    std::fs::read(dir.join(".yawdyn-run").join("points.journal"))
        .map(|b| b.iter().filter(|&&c| c == b'\n').count().saturating_sub(1))
        .unwrap_or(0)
}

/// Waits until the journal of `dir` holds `n` entries (or the child ended); whether it did.
fn wait_for(child: &mut Child, dir: &Path, n: usize) -> bool {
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

/// Kills `case`'s run (threads `t_run`) with SIGKILL once `at` entries are saved, resumes it
/// with `t_resume` threads and compares with `reference`.
fn kill_and_resume(case: &Case, reference: &Path, name: &str, at: usize, threads: (usize, usize)) {
    let d = case.dir(name);
    let mut child = case.cmd(&d, threads.0, &["--quiet"]).spawn().unwrap();
    let killed = wait_for(&mut child, &d, at);
    child.kill().unwrap();
    child.wait().unwrap();
    if !killed {
        eprintln!("skipped: the run finished before {at} entries were saved");
        return;
    }
    case.no_final_files(&d);
    let o = case.run(&d, threads.1, &["--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("stale lock") && e.contains("resuming"), "{e}");
    case.assert_same(reference, &d);
}

/// SIGTERM once `at` entries are saved: exit 143 with the resume hint, the lock released,
/// nothing final written; then `--resume` gives the reference's bytes.
fn terminate_and_resume(case: &Case, reference: &Path, at: usize) {
    let d = case.dir("terminated");
    let mut child = case.cmd(&d, 2, &[]).stderr(Stdio::piped()).spawn().unwrap();
    if !wait_for(&mut child, &d, at) {
        eprintln!("skipped: the run finished before the signal");
        return;
    }
    let pid = child.id().to_string();
    assert!(
        Command::new("kill")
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
    assert!(!d.join(".yawdyn.lock").exists());
    case.no_final_files(&d);
    let o = case.run(&d, 1, &["--resume", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    case.assert_same(reference, &d);
}

#[test]
fn a_map_killed_or_terminated_resumes_to_the_uninterrupted_bytes() {
    let case = Case::map();
    let reference = case.reference(2);
    let cells = MAP_X * 20;
    kill_and_resume(&case, &reference, "killed-a", cells / 4, (1, 2));
    kill_and_resume(&case, &reference, "killed-b", cells * 3 / 4, (2, 1));
    terminate_and_resume(&case, &reference, cells / 3);
    case.assert_same(&reference, &case.reference(1));
}

#[test]
fn basins_killed_or_terminated_resume_to_the_uninterrupted_bytes() {
    let case = Case::basins();
    let reference = case.reference(2);
    let states = BASINS_Y * 6;
    kill_and_resume(&case, &reference, "killed", states / 3, (2, 1));
    terminate_and_resume(&case, &reference, states / 2);
    case.assert_same(&reference, &case.reference(1));
}

/// Runs the `n` shards of `case` (1 thread) and merges them in reverse order.
fn shards_and_merge(case: &Case, n: usize) -> (Vec<PathBuf>, PathBuf) {
    let shards: Vec<PathBuf> = (1..=n).map(|k| case.dir(&format!("shard-{k}"))).collect();
    for (k, d) in shards.iter().enumerate() {
        let o = case.run(d, 1, &["--quiet", "--shard", &format!("{}/{n}", k + 1)]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(d.join("shard.toml").is_file() && d.join("points.journal").is_file());
    }
    let merged = case.dir("merged");
    let o = merge(shards.iter().rev(), &merged);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    (shards, merged)
}

fn merge<'a>(shards: impl IntoIterator<Item = &'a PathBuf>, out: &Path) -> Output {
    yawdyn()
        .arg("merge")
        .args(shards)
        .arg("--out")
        .arg(out)
        .stdin(Stdio::null())
        .output()
        .unwrap()
}

#[test]
fn map_shards_merge_into_the_unsharded_bytes_and_bad_sets_are_refused() {
    let case = Case::new("map", &map_config(6));
    let reference = case.reference(2);
    let (shards, merged) = shards_and_merge(&case, 3);
    case.assert_same(&reference, &merged);
    // A shard missing: the indices named.
    let o = merge(&shards[..2], &case.dir("missing"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("missing") && e.contains("80..=119"), "{e}");
    assert!(!case.dir("missing").join("map.csv").exists());
    // A shard twice.
    let o = merge(
        [&shards[0], &shards[1], &shards[1], &shards[2]],
        &case.dir("twice"),
    );
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("more than one"), "{}", stderr(&o));
    // Another cut (2 shards) overlapping this one.
    let half = case.dir("half-1");
    let o = case.run(&half, 1, &["--quiet", "--shard", "1/2"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = merge([&half, &shards[1], &shards[2]], &case.dir("overlap"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("40..=59 (2 times)"), "{}", stderr(&o));
    // A shard of another config.
    let other = Case::new("map", &map_config(6).replace("F = 0.3", "F = 0.31"));
    let od = other.dir("other");
    let o = other.run(&od, 1, &["--quiet", "--shard", "3/3"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = merge([&shards[0], &shards[1], &od], &case.dir("mixed"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("config hash"), "{}", stderr(&o));
    // A shard of a basins run.
    let b = Case::new("basins", &basins_config(4));
    let bd = b.dir("b");
    let o = b.run(&bd, 1, &["--quiet", "--shard", "1/2"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = merge([&shards[0], &bd], &case.dir("kinds"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("mode is basins"), "{}", stderr(&o));
    // A damaged journal.
    let j = shards[1].join("points.journal");
    let text = std::fs::read_to_string(&j).unwrap();
    std::fs::write(&j, &text[..text.len() - 10]).unwrap();
    let o = merge(&shards, &case.dir("damaged"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("incomplete or damaged"),
        "{}",
        stderr(&o)
    );
    // More shards than cells.
    let o = case.run(&case.dir("many"), 1, &["--shard", "1/121"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("more shards than the grid's 120 cells"));
}

#[test]
fn basins_shards_merge_into_the_unsharded_bytes() {
    let case = Case::new("basins", &basins_config(4));
    let reference = case.reference(1);
    let (_, merged) = shards_and_merge(&case, 3);
    case.assert_same(&reference, &merged);
}

#[test]
fn resume_refuses_another_config_and_a_complete_result_is_left_alone() {
    let case = Case::map();
    let reference = case.reference(2);
    let before: Vec<Vec<u8>> = case
        .files
        .iter()
        .chain(&["run.toml"])
        .map(|f| std::fs::read(reference.join(f)).unwrap())
        .collect();
    // Another config into the folder of the complete result, killed half way: the result is
    // whole; --resume with the first config is refused (another interrupted run is there).
    let other = "map.transient_periods=151";
    let mut child = case
        .cmd(&reference, 2, &["--quiet", "--set", other])
        .spawn()
        .unwrap();
    let killed = wait_for(&mut child, &reference, MAP_X * 2);
    child.kill().unwrap();
    child.wait().unwrap();
    for (f, b) in case.files.iter().chain(&["run.toml"]).zip(&before) {
        assert!(
            std::fs::read(reference.join(f)).unwrap() == *b,
            "{f} changed"
        );
    }
    if killed {
        let o = case.run(&reference, 1, &["--resume"]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("cannot resume") && e.contains("config"), "{e}");
    }
    // --resume on a complete result of this config: nothing to do; of another: refused.
    let again = case.reference(1);
    let o = case.run(&again, 1, &["--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("nothing to resume"), "{}", stderr(&o));
    let o = case.run(&again, 1, &["--resume", "--set", other]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("another run"), "{}", stderr(&o));
}

#[test]
fn a_second_map_into_a_busy_folder_is_refused_before_any_work() {
    let case = Case::map();
    let d = case.dir("busy");
    let mut first = case.cmd(&d, 1, &["--quiet"]).spawn().unwrap();
    if !wait_for(&mut first, &d, 1) {
        first.wait().unwrap();
        eprintln!("skipped: the first run finished before the second started");
        return;
    }
    let o = case.run(&d, 1, &["--quiet"]);
    if first.try_wait().unwrap().is_none() {
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        assert!(
            stderr(&o).contains("in use by yawdyn process"),
            "{}",
            stderr(&o)
        );
        let b = Case::basins();
        let o = yawdyn()
            .args(["basins"])
            .arg(&b.config)
            .arg("--out")
            .arg(&d)
            .arg("--quiet")
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    }
    assert!(first.wait().unwrap().success());
    case.assert_same(&case.reference(2), &d);
}
