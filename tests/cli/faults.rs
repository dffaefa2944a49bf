//! Runs that survive (issue 13): a sweep killed (SIGKILL, SIGTERM) at several points and
//! resumed, a torn last row, shards merged, missing, duplicated or of mixed kernels, two runs
//! into one folder, a write error during a run. Every resumed or merged output is compared
//! byte for byte with an uninterrupted run, for 1 and 2 threads.

use crate::common::{
    Case, journal, journal_entries, kill_and_resume, stderr, terminate_and_resume,
    wait_for_entries, yawdyn_process as yawdyn,
};
use std::path::{Path, PathBuf};

/// The files of a finished sweep that must be byte-identical.
const FILES: [&str; 4] = [
    "summary.csv",
    "poincare.csv",
    "bifurcation.png",
    "amplitude.png",
];

/// Points of the independent sweep: enough to be killed half way natively; fewer elsewhere
/// (the aarch64 suite runs under qemu, tens of times slower).
const N: usize = if cfg!(target_arch = "x86_64") {
    1600
} else {
    96
};

/// An independent sweep long enough to be killed half way (fig6b's model, shorter windows),
/// of [`N`] points.
fn independent() -> String {
    format!(
        r#"title = "faults: independent"
[duffing]
gamma = 0.05
alpha1 = 0.1
alpha2 = 0.5
delta = 0.01
F = 0.5
[integrator]
method = "rk4"
steps_per_period = 200
[sweep]
parameter = "omega"
range = [0.2, 2.0]
points = {N}
mode = "independent"
transient_periods = 300
record_periods = 60
p_max = 16
tolerance = 1e-6
"#
    )
}

/// Forward and backward passes: each point starts from the previous point's final state.
const BOTH: &str = r#"title = "faults: both"
[duffing]
gamma = 0.0228
alpha1 = 0.6457
alpha2 = 0.0716
delta = 0.0106
F = 0.0358
[integrator]
method = "rk4"
steps_per_period = 100
[sweep]
parameter = "omega"
range = [0.6, 1.2]
points = 80
mode = "both"
transient_periods = 150
record_periods = 40
p_max = 8
tolerance = 1e-6
"#;

/// The independent sweep of [`independent`] or the passes of [`BOTH`].
fn case(text: &str) -> Case {
    Case::new("sweep", text, &FILES)
}

#[test]
fn kill_9_at_several_points_then_resume_gives_the_uninterrupted_bytes() {
    let case = case(&independent());
    let reference = case.reference(2);
    // (threads of the killed run, points done when it is killed, threads of the resumed run)
    for (k, (t_run, at, t_resume)) in [(1, 1, 2), (2, N * 5 / 16, 1), (2, N * 3 / 4, 2)]
        .into_iter()
        .enumerate()
    {
        kill_and_resume(
            &case,
            &reference,
            &format!("killed-{k}"),
            at,
            (t_run, t_resume),
        );
    }
    // The reference with 1 thread is the same as with 2.
    case.assert_same(&reference, &case.reference(1));
}

#[test]
fn sigterm_stops_cleanly_and_the_run_resumes() {
    let case = case(&independent());
    let reference = case.reference(2);
    terminate_and_resume(&case, &reference, N * 3 / 16);
}

#[test]
fn forward_and_backward_passes_resume_from_the_saved_final_states() {
    let case = case(BOTH);
    let reference = case.reference(2);
    let d = case.dir("killed");
    let mut child = case.cmd(&d, 2, &["--quiet"]).spawn().unwrap();
    let killed = wait_for_entries(&mut child, &d, 50);
    child.kill().unwrap();
    child.wait().unwrap();
    if killed {
        assert!(journal_entries(&d) <= 160);
        let o = case.run(&d, 1, &["--resume", "--quiet"]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        case.assert_same(&reference, &d);
    }
    // Shards need independent points.
    let o = case.run(&case.dir("shard"), 1, &["--shard", "1/2"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("independent"), "{}", stderr(&o));
}

#[test]
fn a_torn_last_row_is_dropped_and_computed_again() {
    let case = case(&independent());
    let reference = case.reference(1);
    let d = case.dir("torn");
    let mut child = case.cmd(&d, 2, &["--quiet"]).spawn().unwrap();
    if !wait_for_entries(&mut child, &d, N / 8) {
        child.wait().unwrap();
        eprintln!("skipped: the run finished before the kill");
        return;
    }
    child.kill().unwrap();
    child.wait().unwrap();
    // Half of a row, as a crash in the middle of a write leaves it.
    let j = journal(&d);
    let text = std::fs::read_to_string(&j).unwrap();
    let last = text.lines().last().unwrap().to_string();
    let mut f = std::fs::OpenOptions::new().append(true).open(&j).unwrap();
    std::io::Write::write_all(&mut f, &last.as_bytes()[..last.len() / 2]).unwrap();
    drop(f);
    let o = case.run(&d, 2, &["--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("torn last row"), "{}", stderr(&o));
    case.assert_same(&reference, &d);
}

#[test]
fn resume_refuses_another_config_and_a_complete_result_is_left_alone() {
    let case = case(&independent());
    let d = case.dir("other");
    let mut child = case.cmd(&d, 1, &["--quiet"]).spawn().unwrap();
    let killed = wait_for_entries(&mut child, &d, 20);
    child.kill().unwrap();
    child.wait().unwrap();
    if killed {
        let other = format!("sweep.points={}", N + 1);
        let o = case.run(&d, 1, &["--resume", "--set", &other]);
        assert_eq!(o.status.code(), Some(2));
        let e = stderr(&o);
        assert!(e.contains("cannot resume") && e.contains("config"), "{e}");
        assert!(journal_entries(&d) >= 20, "the interrupted run is kept");
    }
    // A complete result, then a new run into the same folder killed half way: the complete
    // result is still there, whole.
    let reference = case.reference(2);
    let before: Vec<Vec<u8>> = FILES
        .iter()
        .map(|f| std::fs::read(reference.join(f)).unwrap())
        .collect();
    let mut child = case
        .cmd(
            &reference,
            2,
            &["--quiet", "--set", &format!("sweep.points={}", N - N / 16)],
        )
        .spawn()
        .unwrap();
    let killed = wait_for_entries(&mut child, &reference, N / 16);
    child.kill().unwrap();
    child.wait().unwrap();
    for (f, b) in FILES.iter().zip(&before).filter(|_| killed) {
        assert!(
            std::fs::read(reference.join(f)).unwrap() == *b,
            "{f} changed"
        );
    }
    // --resume on the complete result of this config: nothing to do.
    let again = case.reference(1);
    let o = case.run(&again, 1, &["--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("nothing to resume"), "{}", stderr(&o));
}

#[test]
fn a_second_run_into_a_busy_folder_is_refused_before_any_work() {
    let case = case(&independent());
    let reference = case.reference(2);
    let d = case.dir("busy");
    let mut first = case.cmd(&d, 1, &["--quiet"]).spawn().unwrap();
    if !wait_for_entries(&mut first, &d, 1) {
        first.wait().unwrap();
        eprintln!("skipped: the first run finished before the second started");
        return;
    }
    let o = case.run(&d, 1, &["--quiet"]);
    let done = first.try_wait().unwrap().is_some();
    if !done {
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains("in use by yawdyn process") && e.contains(".yawdyn.lock"),
            "{e}"
        );
        let o = case.run(&d, 1, &["--resume", "--quiet"]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    }
    assert!(first.wait().unwrap().success());
    case.assert_same(&reference, &d);
}

#[test]
fn a_write_error_exits_1_with_the_path_and_leaves_a_resumable_folder() {
    if !cfg!(debug_assertions) {
        return; // the fault is injected by debug builds only
    }
    let case = case(&independent());
    let reference = case.reference(2);
    // Into a folder that holds an earlier complete result of another config.
    let d = case.dir("full");
    let o = case.run(&d, 2, &["--quiet", "--set", "sweep.points=40"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let before: Vec<Vec<u8>> = FILES
        .iter()
        .chain(&["run.toml"])
        .map(|f| std::fs::read(d.join(f)).unwrap())
        .collect();
    let o = case
        .cmd(&d, 2, &["--quiet"])
        .env("YAWDYN_FAULT_WRITE_AFTER", (N / 4).to_string())
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("points.journal")
            && e.contains("injected write fault")
            && e.contains("--resume"),
        "{e}"
    );
    for (f, b) in FILES.iter().chain(&["run.toml"]).zip(&before) {
        assert!(std::fs::read(d.join(f)).unwrap() == *b, "{f} changed");
    }
    assert!(!d.join(".yawdyn.lock").exists());
    assert_eq!(
        journal_entries(&d),
        N / 4,
        "the whole rows before the fault"
    );
    let o = case.run(&d, 1, &["--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stderr(&o).contains("torn last row"), "{}", stderr(&o));
    case.assert_same(&reference, &d);
}

#[test]
fn shards_merge_into_the_unsharded_bytes_and_bad_sets_are_refused() {
    let case = case(&independent());
    let reference = case.reference(1);
    let shards: Vec<PathBuf> = (1..=4)
        .map(|k| {
            let d = case.dir(&format!("shard-{k}"));
            let spec = format!("{k}/4");
            let o = case.run(&d, 1 + k % 2, &["--quiet", "--shard", &spec]);
            assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
            let m: toml::Table = std::fs::read_to_string(d.join("shard.toml"))
                .unwrap()
                .parse()
                .unwrap();
            assert_eq!(m["shard"]["index"].as_integer(), Some(k as i64));
            assert_eq!(m["shard"]["grid_points"].as_integer(), Some(N as i64));
            assert!(m["shard"]["kernel"].as_str().is_some());
            assert!(m["totals"]["points"].as_integer() == Some(N as i64 / 4));
            d
        })
        .collect();
    let merge = |dirs: &[&PathBuf], out: &Path| {
        let mut c = yawdyn();
        c.arg("merge").args(dirs).arg("--out").arg(out);
        c.output().unwrap()
    };
    let all: Vec<&PathBuf> = vec![&shards[2], &shards[0], &shards[3], &shards[1]];
    let out = case.dir("merged");
    let o = merge(&all, &out);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    case.assert_same(&reference, &out);

    // A shard missing: the indices are named.
    let bad = case.dir("bad");
    let o = merge(&[&shards[0], &shards[1], &shards[3]], &bad);
    assert_eq!(o.status.code(), Some(2));
    let third = format!("{}..={}", N / 2, N * 3 / 4 - 1);
    assert!(
        stderr(&o).contains("missing") && stderr(&o).contains(&third),
        "{}",
        stderr(&o)
    );
    // A shard twice.
    let o = merge(
        &[&shards[0], &shards[1], &shards[1], &shards[2], &shards[3]],
        &bad,
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("more than one")
            && stderr(&o).contains(&format!("{}..={}", N / 4, N / 2 - 1)),
        "{}",
        stderr(&o)
    );
    // A shard of another config.
    let other = case.dir("other");
    let o = case.run(
        &other,
        1,
        &[
            "--quiet",
            "--shard",
            "2/4",
            "--set",
            "sweep.record_periods=61",
        ],
    );
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = merge(&[&shards[0], &other, &shards[2], &shards[3]], &bad);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("config hash"), "{}", stderr(&o));
    // Mixed kernels.
    let m = shards[3].join("shard.toml");
    let text = std::fs::read_to_string(&m).unwrap();
    let kernel = text
        .lines()
        .find(|l| l.starts_with("kernel"))
        .unwrap()
        .to_string();
    std::fs::write(&m, text.replace(&kernel, "kernel = \"sse2x2\"")).unwrap();
    let o = merge(&all, &bad);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("different kernels") && e.contains("sse2x2"),
        "{e}"
    );
    assert!(!bad.exists(), "nothing written for a refused merge");
}

#[test]
fn plain_progress_lines_off_a_terminal() {
    let case = case(&independent());
    let d = case.dir("progress");
    let o = case
        .cmd(&d, 2, &["--set", "sweep.points=200"])
        .env("YAWDYN_PROGRESS_SECS", "0")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let e = stderr(&o);
    let line = e
        .lines()
        .find(|l| l.starts_with("progress: "))
        .unwrap_or_else(|| panic!("no progress line in\n{e}"));
    assert!(
        line.contains("/200 points") && line.contains("ETA"),
        "{line}"
    );
    let o = case
        .cmd(
            &case.dir("quiet"),
            2,
            &["--quiet", "--set", "sweep.points=40"],
        )
        .env("YAWDYN_PROGRESS_SECS", "0")
        .output()
        .unwrap();
    assert!(o.stderr.is_empty(), "{}", stderr(&o));
}

/// The driver underneath: any part of the grid, with any points already done, gives the
/// points of the whole run, and the sink sees only the new ones (every mode, on the SIMD
/// kernel and the reference path).
#[test]
fn run_part_with_done_points_gives_the_whole_runs_points() {
    use yawdyn::models::DuffingParams;
    use yawdyn::simd::Kernel;
    use yawdyn::sweep::{
        BatchSolver, Grid, Mode, Part, ReferenceRk4, Rk4Kernel, SweepOptions, SweepParameter, run,
        run_part,
    };
    let p = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    };
    let make = SweepParameter::Omega.duffing_factory(p, 1.0).unwrap();
    let grid = Grid::range(0.3, 1.8, 37).unwrap();
    fn check<P: BatchSolver<yawdyn::models::Duffing>>(
        grid: &Grid,
        make: &(dyn Fn(f64) -> Result<yawdyn::models::Duffing, yawdyn::sweep::ModelError> + Sync),
        solver: &P,
        mode: Mode,
    ) {
        let mut opts = SweepOptions {
            mode,
            ..SweepOptions::default()
        };
        opts.point.transient_periods = 30;
        opts.point.record_periods = 12;
        opts.point.period.p_max = 4;
        let whole = run(grid, make, solver, &opts, &|_| {});
        // Every third point done; over the indices 5..29 for independent points (a shard), over
        // the whole grid for a pass (a pass over a part starts from x0 at the part's start).
        let range = if mode == Mode::Independent {
            5..29
        } else {
            0..grid.len()
        };
        let done: Vec<_> = whole
            .points
            .iter()
            .filter(|q| range.contains(&q.index) && q.index % 3 == 0)
            .cloned()
            .collect();
        let seen = std::sync::Mutex::new(Vec::new());
        let part = run_part(
            grid,
            Part {
                range: range.clone(),
                done: done.clone(),
            },
            make,
            solver,
            &opts,
            &|q| seen.lock().unwrap().push((q.direction, q.index)),
        );
        let want: Vec<_> = whole
            .points
            .iter()
            .filter(|q| range.contains(&q.index))
            .cloned()
            .collect();
        assert_eq!(part.points, want, "{mode}");
        let seen = seen.into_inner().unwrap();
        assert_eq!(seen.len(), want.len() - done.len(), "{mode}");
        assert!(
            done.iter().all(|d| !seen.contains(&(d.direction, d.index))),
            "{mode}: a done point was computed again"
        );
    }
    let reference = ReferenceRk4::new(60).unwrap();
    for mode in [Mode::Independent, Mode::Forward, Mode::Backward, Mode::Both] {
        check(&grid, &make, &reference, mode);
    }
    let kernel = Rk4Kernel::new(Kernel::Auto, 60).unwrap();
    check(&grid, &make, &kernel, Mode::Independent);
}
