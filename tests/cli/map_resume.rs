//! Maps and basins that survive (issue 13), as sweeps do (tests/cli/faults.rs): a `map` or
//! `basins` run killed (SIGKILL, SIGTERM) half way and resumed, shards merged, missing,
//! overlapping or of another command, another config on `--resume`, a busy folder, a complete
//! result left whole by a run killed into its folder. Every resumed or merged output is compared
//! byte for byte with an uninterrupted run, for 1 and 2 threads.

use crate::common::{
    Case, kill_and_resume, stderr, terminate_and_resume, wait_for_entries, yawdyn_process as yawdyn,
};
use std::path::{Path, PathBuf};
use std::process::{Output, Stdio};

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

const MAP_FILES: &[&str] = &[
    "map.csv",
    "attractors.csv",
    "periodicity.png",
    "amplitude.png",
    "multistability.png",
];
const BASINS_FILES: &[&str] = &["basins.csv", "attractors.csv", "basins.png"];

/// The map of [`map_config`] with [`MAP_X`] points along x.
fn map_case() -> Case {
    Case::new("map", &map_config(MAP_X), MAP_FILES)
}

/// The basins of [`basins_config`] with [`BASINS_Y`] points along y0.
fn basins_case() -> Case {
    Case::new("basins", &basins_config(BASINS_Y), BASINS_FILES)
}

#[test]
fn a_map_killed_or_terminated_resumes_to_the_uninterrupted_bytes() {
    let case = map_case();
    let reference = case.reference(2);
    let cells = MAP_X * 20;
    kill_and_resume(&case, &reference, "killed-a", cells / 4, (1, 2));
    kill_and_resume(&case, &reference, "killed-b", cells * 3 / 4, (2, 1));
    terminate_and_resume(&case, &reference, cells / 3);
    case.assert_same(&reference, &case.reference(1));
}

#[test]
fn basins_killed_or_terminated_resume_to_the_uninterrupted_bytes() {
    let case = basins_case();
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
    let case = Case::new("map", &map_config(6), MAP_FILES);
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
    let other = Case::new(
        "map",
        &map_config(6).replace("F = 0.3", "F = 0.31"),
        MAP_FILES,
    );
    let od = other.dir("other");
    let o = other.run(&od, 1, &["--quiet", "--shard", "3/3"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = merge([&shards[0], &shards[1], &od], &case.dir("mixed"));
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("config hash"), "{}", stderr(&o));
    // A shard of a basins run.
    let b = Case::new("basins", &basins_config(4), BASINS_FILES);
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
    let case = Case::new("basins", &basins_config(4), BASINS_FILES);
    let reference = case.reference(1);
    let (_, merged) = shards_and_merge(&case, 3);
    case.assert_same(&reference, &merged);
}

#[test]
fn resume_refuses_another_config_and_a_complete_result_is_left_alone() {
    let case = map_case();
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
    let killed = wait_for_entries(&mut child, &reference, MAP_X * 2);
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
    let case = map_case();
    let d = case.dir("busy");
    let mut first = case.cmd(&d, 1, &["--quiet"]).spawn().unwrap();
    if !wait_for_entries(&mut first, &d, 1) {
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
        let b = basins_case();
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
