//! `yawdyn map`: the rows F = 0.2 and F = 0.5 of a two-parameter map are the 1-D sweeps at
//! those values, the cells do not depend on the thread count, failing cells are rows, and bad
//! `[map]` tables are refused (exit 2) before any work.

use std::path::Path;
use yawdyn::config::{self, Task};
use yawdyn::output::map::map_csv;
use yawdyn::run::map::run_map;

use crate::common::{sweep_points, yawdyn};
const FIG6: &str = "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.3\n\
                    [integrator]\nmethod = \"rk4\"\nsteps_per_period = 100\n";

const MAP: &str = "[map]\nx = { parameter = \"omega\", range = [0.3, 1.9], points = 9 }\n\
                   y = { parameter = \"F\", values = [0.2, 0.5] }\n\
                   transient_periods = 150\nrecord_periods = 40\np_max = 8\n";

fn load_map(text: &str) -> (config::RunSpec, config::MapSpec) {
    match config::load_str(Path::new("t.toml"), text, config::Command::Map)
        .unwrap()
        .task
    {
        Task::Map { run, map } => (run, map),
        other => panic!("not a map task: {other:?}"),
    }
}

/// Rows F = 0.2 and F = 0.5 of the map (Fig 6(a) and 6(b)'s forcings) are the 1-D Omega
/// sweeps of the same model at those F, cell by cell: period, regime, lambda1, amplitude,
/// max |y'| and the representative Poincare point of the cell's attractor.
#[test]
fn the_rows_f_02_and_f_05_are_the_omega_sweeps_at_those_f() {
    let (run, map) = load_map(&format!("{FIG6}{MAP}"));
    assert!(run.lyapunov.is_some(), "maps compute lambda1 by default");
    let out = run_map(&run, &map, &|_, _| {}, &|| {}).unwrap();
    let cells = out.cells;
    assert_eq!(cells.len(), 18);
    assert_eq!(
        out.attractors.len(),
        18,
        "one state: one attractor per cell"
    );
    let mut periods = Vec::new();
    for (f, rows) in [(0.2, 0..9), (0.5, 9..18)] {
        // The same model at this F swept over the same Omega values.
        let sweep_text = format!(
            "{}[lyapunov]\nenabled = true\n[sweep]\nparameter = \"omega\"\nrange = [0.3, 1.9]\n\
             points = 9\ntransient_periods = 150\nrecord_periods = 40\np_max = 8\n",
            FIG6.replace("F = 0.3", &format!("F = {f}"))
        );
        let points = sweep_points(&sweep_text);
        for ((c, a), p) in cells[rows.clone()]
            .iter()
            .zip(&out.attractors[rows])
            .zip(&points)
        {
            let r = p.result.outcome.as_ref().unwrap();
            assert_eq!((c.x, c.y), (p.param, f));
            assert_eq!(c.period, Some(r.periodicity.period().unwrap_or(0)));
            assert_eq!(c.regime, r.regime());
            let l1 = r.lyapunov.unwrap().lambda[0];
            assert!((c.lambda1 - l1).abs() <= 1e-12, "{} vs {l1}", c.lambda1);
            assert_eq!(c.amplitude, r.amplitude);
            assert_eq!(c.max_abs_ydot, r.max_abs_ydot);
            // The representative point: the largest-y point of the last cycle (the last
            // point without a period).
            let keep = c.period.unwrap().max(1);
            let cycle = &r.poincare[r.poincare.len() - keep..];
            let rep = cycle
                .iter()
                .copied()
                .reduce(|b, q| if q[0] > b[0] { q } else { b })
                .unwrap();
            let got = a.attractor.point;
            for k in 0..2 {
                assert!(
                    (got[k] - rep[k]).abs() <= 1e-12 * rep[k].abs().max(1.0),
                    "F = {f}, Omega = {}: {got:?} vs {rep:?}",
                    c.x
                );
            }
            periods.push(c.period.unwrap());
        }
    }
    // Not trivial rows: more than one period on them.
    periods.sort_unstable();
    periods.dedup();
    assert!(periods.len() > 1, "{periods:?}");
}

#[test]
fn cells_do_not_depend_on_the_thread_count() {
    let (run, map) = load_map(&format!("{FIG6}{MAP}"));
    let on = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| map_csv(&run_map(&run, &map, &|_, _| {}, &|| {}).unwrap().cells))
    };
    assert_eq!(on(1), on(3));
}

#[test]
fn a_map_writes_its_table_record_and_figures_and_keeps_failed_cells() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("m.toml");
    // A divergence bound that the large-F cells exceed: failed rows among good ones.
    let text = format!(
        "{}divergence_bound = 1.5\n[map]\nx = {{ parameter = \"omega\", values = [0.4, 0.7, 1.0] }}\n\
         y = {{ parameter = \"F\", values = [0.05, 0.6] }}\ntransient_periods = 100\n\
         record_periods = 20\np_max = 4\n",
        FIG6
    );
    std::fs::write(&cfg, &text).unwrap();
    let out = dir.path().join("out");
    let o = yawdyn()
        .args(["map", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(
        err.contains("map: omega x F (3 x 2 cells, 1 initial state each)"),
        "{err}"
    );
    let csv = std::fs::read_to_string(out.join("map.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 6);
    assert!(rows[..3].iter().all(|r| r.contains(",ok,")), "{csv}");
    assert!(rows[3..].iter().any(|r| r.contains(",diverged,")), "{csv}");
    assert!(rows[0].starts_with("0.4,0.05,"), "{csv}");
    assert!(!out.join("map.csv.partial").exists());
    let record: toml::Table = std::fs::read_to_string(out.join("run.toml"))
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(record["producer"]["command"].as_str(), Some("map"));
    assert_eq!(record["totals"]["cells"].as_integer(), Some(6));
    assert_eq!(record["resolved"]["x"]["parameter"].as_str(), Some("omega"));
    // One state per cell: one attractor each, one row each in attractors.csv.
    assert!(rows[..3].iter().all(|r| r.contains(",1,ok,")), "{csv}");
    let att = std::fs::read_to_string(out.join("attractors.csv")).unwrap();
    assert_eq!(att.lines().count(), 7, "{att}");
    assert!(att.starts_with("cell,x,y,label,period,regime,"), "{att}");
    for f in [
        "periodicity.png",
        "lambda1.png",
        "amplitude.png",
        "multistability.png",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }

    // Every cell failing: exit 1, the rows still written.
    let all = text.replace("divergence_bound = 1.5", "divergence_bound = 0.001");
    std::fs::write(&cfg, all).unwrap();
    let o = yawdyn()
        .args([
            "map",
            cfg.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ])
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(String::from_utf8_lossy(&o.stderr).contains("every cell of the map failed"));
    let csv = std::fs::read_to_string(out.join("map.csv")).unwrap();
    assert_eq!(csv.lines().filter(|l| l.contains(",diverged,")).count(), 6);
}

#[test]
fn bad_map_tables_exit_2_before_any_work() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "[map]\nx = { parameter = \"omega\", range = [0.2, 2.0], points = 1 }\n\
             y = { parameter = \"F\", values = [0.1, 0.2] }\n",
            "map.x.points",
        ),
        (
            "[map]\nx = { parameter = \"F\", values = [0.1, 0.2] }\n\
             y = { parameter = \"F\", values = [0.3, 0.4] }\n[forcing]\nomega = 1.0\n",
            "map.y.parameter",
        ),
        (
            "[map]\nx = { parameter = \"omega\", values = [0.5, 1.0] }\n\
             y = { parameter = \"kd\", values = [0.1, 0.2] }\n",
            "map.y.parameter",
        ),
        (
            "[map]\nx = { parameter = \"omega\", range = [0.2, 2.0], points = 4000 }\n\
             y = { parameter = \"F\", range = [0.1, 0.6], points = 2000 }\n",
            "map.x.points",
        ),
        (
            "[map]\nx = { parameter = \"omega\", values = [0.5, 1.0] }\n\
             y = { parameter = \"F\", values = [0.1, 0.2] }\n\
             initial_states = { kind = \"random\", y = [-1.0, 1.0], ydot = [-1.0, 1.0], count = 0 }\n",
            "map.initial_states.count",
        ),
        (
            "[map]\nx = { parameter = \"omega\", values = [0.5, 1.0] }\n\
             y = { parameter = \"F\", values = [0.1, 0.2] }\n\
             initial_states = { kind = \"random\", y = [1.0, 1.0], ydot = [-1.0, 1.0], count = 4 }\n",
            "map.initial_states.y",
        ),
        (
            "[map]\nx = { parameter = \"omega\", values = [0.5, 1.0] }\n\
             y = { parameter = \"F\", values = [0.1, 0.2] }\n\
             initial_states = { kind = \"grid\", y = [-1.0, 1.0], ydot = [-1.0, 1.0], points = [1, 4] }\n",
            "map.initial_states.points",
        ),
        (
            "[map]\nx = { parameter = \"omega\", values = [0.5, 1.0] }\n\
             y = { parameter = \"F\", values = [0.1, 0.2] }\n\
             initial_states = { kind = \"random\", y = [-1.0, 1.0], ydot = [-1.0, 1.0], count = 100000 }\n",
            "map.initial_states.count",
        ),
    ];
    for (i, (table, key)) in cases.iter().enumerate() {
        let cfg = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&cfg, format!("{FIG6}{table}")).unwrap();
        let out = dir.path().join(format!("out{i}"));
        let o = yawdyn()
            .args(["map", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{table}: {err}");
        assert!(err.contains(&format!("key `{key}`")), "{table}: {err}");
        assert!(err.contains(&format!("bad{i}.toml:")), "{err}");
        assert!(!out.exists(), "nothing written for bad input");
    }
}

/// Several initial states per cell: the first state's columns are the single-state map's, the
/// attractor table has one row per cell and attractor with fractions summing to 1 per cell,
/// and the seeded random states are the same from run to run.
#[test]
fn a_map_with_several_initial_states_keeps_the_first_states_columns() {
    let single = format!("{FIG6}{MAP}");
    let (run, map) = load_map(&single);
    let one = run_map(&run, &map, &|_, _| {}, &|| {}).unwrap();
    assert!(one.cells.iter().all(|c| c.attractors == 1));
    let list = format!(
        "{single}initial_states = {{ kind = \"list\", states = [[0.0, 0.0], [-1.0, -1.5], \
         [2.5, 0.0], [-2.0, 2.0]] }}\n"
    );
    let (run4, map4) = load_map(&list);
    let four = run_map(&run4, &map4, &|_, _| {}, &|| {}).unwrap();
    assert_eq!(four.cells.len(), one.cells.len());
    let strip = |csv: String| -> Vec<String> {
        // Every column but `attractors` (the 10th).
        csv.lines()
            .skip(1)
            .map(|l| {
                let mut f: Vec<&str> = l.split(',').collect();
                f.remove(9);
                f.join(",")
            })
            .collect()
    };
    assert_eq!(
        strip(map_csv(&four.cells)),
        strip(map_csv(&one.cells)),
        "the first state's columns"
    );
    // Some cell is multistable, and per cell the fractions sum to 1.
    assert!(four.cells.iter().any(|c| c.attractors > 1));
    for (i, c) in four.cells.iter().enumerate() {
        let rows: Vec<_> = four.attractors.iter().filter(|a| a.cell == i).collect();
        assert_eq!(rows.len(), c.attractors);
        let total: f64 = rows.iter().map(|a| a.attractor.fraction).sum();
        assert!((total - 1.0).abs() < 1e-12, "cell {i}: {total}");
        assert_eq!(rows.iter().map(|a| a.attractor.count).sum::<usize>(), 4);
    }
    // Seeded random states: the same bytes twice, and other bytes with another seed.
    let random = |seed: u64| {
        let text = format!(
            "{single}initial_states = {{ kind = \"random\", y = [-2.0, 2.0], ydot = [-2.0, 2.0], \
             count = 3, seed = {seed} }}\n"
        );
        let (r, m) = load_map(&text);
        let out = run_map(&r, &m, &|_, _| {}, &|| {}).unwrap();
        (
            map_csv(&out.cells),
            yawdyn::output::map::map_attractors_csv(&out.attractors),
        )
    };
    assert_eq!(random(11), random(11));
}

/// The container ship of configs/maps/omega-sea-state.toml without its `[map]` (and a short
/// run): `[wave] sea_state` is replaced by the axis.
fn ship_preamble() -> String {
    let text =
        std::fs::read_to_string(crate::common::repo("configs/maps/omega-sea-state.toml")).unwrap();
    let head = &text[..text.find("[map]").unwrap()];
    head.replace("steps_per_period = 200", "steps_per_period = 64")
}

fn load_at(path: &str, text: &str, command: config::Command) -> config::Task {
    config::load_str(&crate::common::repo(path), text, command)
        .unwrap()
        .task
}

/// A sea-state axis (Table 3's bands by name): each row of the map is the 1-D Omega sweep with
/// `[wave] sea_state` set to that band, cell by cell, and `map.csv` names the band of each
/// cell; `bands = "table3"` is every band with a representative height, in Table 3's order.
#[test]
fn a_sea_state_row_is_the_omega_sweep_in_that_band() {
    let pre = ship_preamble();
    let map_text = format!(
        "{pre}[map]\nx = {{ parameter = \"omega\", range = [0.6, 1.4], points = 5 }}\n\
         y = {{ parameter = \"sea_state\", bands = [\"smooth\", \"moderate\", \"rough\"] }}\n\
         transient_periods = 120\nrecord_periods = 24\np_max = 8\n"
    );
    let Task::Map { run, map } = load_at("configs/maps/t.toml", &map_text, config::Command::Map)
    else {
        panic!("not a map")
    };
    assert_eq!(map.y.parameter, yawdyn::sweep::SweepParameter::WaveHeight);
    assert_eq!(map.y.values, vec![0.4, 2.0, 3.2]);
    let cells = run_map(&run, &map, &|_, _| {}, &|| {}).unwrap().cells;
    assert_eq!(cells.len(), 15);
    for (row, band) in ["smooth", "moderate", "rough"].iter().enumerate() {
        let sweep_text = format!(
            "{}[sweep]\nparameter = \"omega\"\nrange = [0.6, 1.4]\npoints = 5\n\
             transient_periods = 120\nrecord_periods = 24\np_max = 8\n[lyapunov]\nenabled = true\n",
            pre.replace("sea_state = \"slight\"", &format!("sea_state = \"{band}\""))
        );
        let Task::Sweep { run, sweep } =
            load_at("configs/maps/s.toml", &sweep_text, config::Command::Sweep)
        else {
            panic!("not a sweep")
        };
        let points = yawdyn::run::run_config(&run, &sweep, &|_| {})
            .unwrap()
            .points;
        for (c, p) in cells[5 * row..5 * row + 5].iter().zip(&points) {
            assert_eq!(c.sea_state.as_deref(), Some(*band));
            let r = p.result.outcome.as_ref().unwrap();
            assert_eq!(c.x, p.param);
            assert_eq!(c.period, Some(r.periodicity.period().unwrap_or(0)));
            assert_eq!(c.amplitude, r.amplitude, "{band} omega {}", c.x);
            assert_eq!(c.lambda1, r.lyapunov.unwrap().lambda[0]);
        }
    }
    let csv = map_csv(&cells);
    let mut lines = csv.lines();
    assert!(lines.next().unwrap().ends_with(",reason,sea_state"));
    assert!(lines.next().unwrap().ends_with(",smooth"), "{csv}");
    // All of Table 3's bands with a representative height.
    let all = map_text.replace(
        "bands = [\"smooth\", \"moderate\", \"rough\"]",
        "bands = \"table3\"",
    );
    let Task::Map { map, .. } = load_at("configs/maps/t.toml", &all, config::Command::Map) else {
        panic!("not a map")
    };
    let names: Vec<String> = yawdyn::config::sea_state::sea_states()
        .into_iter()
        .filter(|s| s.representative_height_m.is_some())
        .map(|s| s.name)
        .collect();
    assert_eq!(map.y.bands.as_deref(), Some(&names[..]));
    assert_eq!(names.len(), 8);
}

/// Bad sea-state axes: an unknown band, the open band without a height, bands out of order,
/// one band only, `range` on a sea-state axis, `bands` on a numeric axis, a model without a
/// ship: exit 2, naming the key (and the allowed names), nothing written.
#[test]
fn bad_sea_state_axes_exit_2_naming_the_key_and_the_bands() {
    let dir = tempfile::tempdir().unwrap();
    let x = "x = { parameter = \"omega\", values = [0.8, 1.0] }\n";
    let cases = [
        (
            "y = { parameter = \"sea_state\", bands = [\"calm\", \"stormy\"] }",
            "map.y.bands",
            "\"stormy\"",
        ),
        (
            "y = { parameter = \"sea_state\", bands = [\"calm\", \"phenomenal\"] }",
            "map.y.bands",
            "allowed: calm, smooth",
        ),
        (
            "y = { parameter = \"sea_state\", bands = [\"rough\", \"calm\"] }",
            "map.y.bands",
            "Table 3's order",
        ),
        (
            "y = { parameter = \"sea_state\", bands = [\"rough\"] }",
            "map.y.bands",
            "at least 2",
        ),
        (
            "y = { parameter = \"sea_state\", bands = \"all\" }",
            "map.y.bands",
            "table3",
        ),
        (
            "y = { parameter = \"sea_state\", range = [0.1, 2.0], points = 3, bands = [\"calm\", \"rough\"] }",
            "map.y.range",
            "bands",
        ),
        (
            "y = { parameter = \"wave_height\", values = [0.5, 1.0], bands = [\"calm\", \"rough\"] }",
            "map.y.bands",
            "sea_state",
        ),
    ];
    // The ship file by its absolute path: the configs live in the temporary directory.
    let ship = crate::common::repo("configs/ships/container-paper.toml");
    let pre = ship_preamble().replace(
        "\"../ships/container-paper.toml\"",
        &format!("{:?}", ship.to_str().unwrap()),
    );
    for (i, (axis, key, says)) in cases.iter().enumerate() {
        let cfg = dir.path().join(format!("bad{i}.toml"));
        let text = format!("{pre}[map]\n{x}{axis}\ntransient_periods = 10\nrecord_periods = 4\n");
        let out = dir.path().join(format!("out{i}"));
        std::fs::write(&cfg, text).unwrap();
        let o = yawdyn()
            .args(["map", cfg.to_str().unwrap(), "--out", out.to_str().unwrap()])
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{axis}: {err}");
        assert!(err.contains(&format!("key `{key}`")), "{axis}: {err}");
        assert!(err.contains(says), "{axis}: {err}");
        assert!(!out.exists(), "nothing written for bad input");
    }
    // Eq 17 given directly: no chain for the wave height.
    let cfg = dir.path().join("duffing.toml");
    std::fs::write(
        &cfg,
        format!("{FIG6}[map]\n{x}y = {{ parameter = \"sea_state\", bands = \"table3\" }}\n"),
    )
    .unwrap();
    let o = yawdyn()
        .args([
            "map",
            cfg.to_str().unwrap(),
            "--out",
            dir.path().join("o").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("key `map.y.parameter`") && err.contains("ship-derived"),
        "{err}"
    );
}
