//! The run layer: specs from configs turned into library calls, and the layering rule that
//! only the run layer (and the binary) reads the config.

mod from_config {
    use std::path::Path;
    use yawdyn::config::{Command, ConfigError, RunSpec, SweepSpec, Task, load_str};
    use yawdyn::run::run_config;

    fn try_sweep(text: &str) -> Result<(RunSpec, SweepSpec), ConfigError> {
        match load_str(Path::new("t.toml"), text, Command::Sweep)?.task {
            Task::Sweep { run, sweep } => Ok((run, sweep)),
            other => panic!("not a sweep task: {other:?}"),
        }
    }

    fn sweep(text: &str) -> (RunSpec, SweepSpec) {
        try_sweep(text).unwrap()
    }

    const FIG6B: &str =
        "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.5\n";

    #[test]
    fn dopri5_and_rk4_sweeps_agree() {
        let tail = "[sweep]\nvalues = [1.5, 1.8]\ntransient_periods = 300\nrecord_periods = 20\np_max = 4\n";
        let (spec_a, sa) = sweep(&format!(
            "{FIG6B}[integrator]\nmethod = \"dopri5\"\nrtol = 1e-9\natol = 1e-9\n{tail}"
        ));
        let (spec_b, sb) = sweep(&format!(
            "{FIG6B}[integrator]\nmethod = \"rk4\"\nsteps_per_period = 200\n{tail}"
        ));
        let a = run_config(&spec_a, &sa, &|_| {}).unwrap();
        let b = run_config(&spec_b, &sb, &|_| {}).unwrap();
        assert_eq!(a.failures() + b.failures(), 0);
        for (p, q) in a.points.iter().zip(&b.points) {
            let (ra, rb) = (
                p.result.outcome.as_ref().unwrap(),
                q.result.outcome.as_ref().unwrap(),
            );
            assert_eq!(ra.periodicity, rb.periodicity);
            assert!(
                (ra.amplitude - rb.amplitude).abs() < 1e-6,
                "{} vs {}",
                ra.amplitude,
                rb.amplitude
            );
            for (x, y) in ra.poincare.iter().zip(&rb.poincare) {
                assert!((x[0] - y[0]).abs() < 1e-6 && (x[1] - y[1]).abs() < 1e-6);
            }
            // Dopri5 rejects steps sometimes and takes fewer, larger steps than RK4 here.
            assert!(p.result.stats.accepted < q.result.stats.accepted);
        }
    }

    fn ship(tail: &str) -> String {
        let file = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/ships/container-paper.toml");
        format!(
            "[ship]\nfile = {:?}\n[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\na = 1.6\n\
             b = -0.052\nc = 2.7\nd = -0.00057\n[wave]\nsea_state = \"slight\"\n{tail}",
            file.display().to_string()
        )
    }

    #[test]
    fn ship_derived_parameters_go_through_the_chain() {
        // Wave height H: f = H/2 and F = (F/f) f (ERRATA 9, 10); H = 1 m is Table 3's slight sea.
        let (spec, s) = sweep(&ship(
            "[forcing]\nomega = 0.85\n[sweep]\nparameter = \"wave_height\"\nvalues = [0.4, 1.0]\n",
        ));
        let f = s.family(&spec);
        let m = f.model(1.0).unwrap();
        assert!((m.p.forcing - 0.0358).abs() < 5e-5, "F = {}", m.p.forcing);
        assert!((f.model(0.4).unwrap().p.forcing - 0.0143).abs() < 5e-5);
        assert_eq!(m.omega, 0.85);
        assert!((m.p.alpha1 - 0.6457).abs() < 5e-5);
        // kp: the chain is rebuilt; at the paper's kp it gives the paper's alpha1, and a kp that
        // makes b11 <= 0 is a failed point, not a config error.
        let (spec, s) = sweep(&ship(
            "[forcing]\nomega = 0.85\n[sweep]\nparameter = \"kp\"\nvalues = [-10.0, 1.0, 1.9]\n",
        ));
        let f = s.family(&spec);
        assert!((f.model(1.9).unwrap().p.alpha1 - 0.6457).abs() < 5e-5);
        assert_ne!(f.model(1.0).unwrap().p.gamma, f.model(1.9).unwrap().p.gamma);
        let e = f.model(-10.0).unwrap_err().to_string();
        assert!(e.contains("parameter chain"), "{e}");
        // A short sweep runs, with the bad kp as a failed row.
        let (spec, s) = sweep(&ship(
            "[forcing]\nomega = 0.85\n[integrator]\nmethod = \"rk4\"\nsteps_per_period = 50\n\
             [sweep]\nparameter = \"kp\"\nvalues = [-10.0, 1.9]\ntransient_periods = 20\n\
             record_periods = 4\np_max = 2\n",
        ));
        let r = run_config(&spec, &s, &|_| {}).unwrap();
        assert_eq!(r.points[0].result.status(), "failed");
        assert_eq!(r.points[1].result.status(), "ok");
        // Eq 17's own coefficients are the chain's output, not sweepable for a ship.
        let e = try_sweep(&ship(
            "[forcing]\nomega = 0.85\n[sweep]\nparameter = \"gamma\"\nvalues = [0.1]\n",
        ))
        .unwrap_err()
        .to_string();
        assert!(e.contains("parameter chain"), "{e}");
    }
}

// ---------------------------------------------------------------------------------------------
// Layering: the numerical and output modules know nothing of configs.

mod layering {
    use std::path::{Path, PathBuf};

    /// The modules below the config boundary: none may import `crate::config` or `crate::run`.
    const BELOW_CONFIG: [&str; 11] = [
        "models",
        "ship",
        "integrate",
        "grid",
        "sweep",
        "hbm",
        "continuation",
        "analysis",
        "abkowitz",
        "output",
        "figures",
    ];

    fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
        let Ok(entries) = std::fs::read_dir(dir) else {
            return;
        };
        for e in entries.flatten() {
            let p = e.path();
            if p.is_dir() {
                rust_files(&p, out);
            } else if p.extension().is_some_and(|x| x == "rs") {
                out.push(p);
            }
        }
    }

    /// The lines of `text` that name `crate::<module>` (a `use` or a path in code; doc comments
    /// and intra-doc links are prose, not imports).
    pub fn imports_of(text: &str, module: &str) -> Vec<String> {
        let needle = format!("crate::{module}");
        let mut hits = Vec::new();
        for line in text.lines() {
            let code = line.trim_start();
            if code.starts_with("//") {
                continue;
            }
            let mut rest = code;
            while let Some(i) = rest.find(&needle) {
                let after = &rest[i + needle.len()..];
                if !after.starts_with(|c: char| c.is_alphanumeric() || c == '_') {
                    hits.push(line.trim().to_string());
                    break;
                }
                rest = after;
            }
        }
        hits
    }

    #[test]
    fn the_rule_finds_imports_and_ignores_prose() {
        let text = "use crate::config::Spec;\n/// See [`crate::config::load`].\nlet x = \
                    crate::configure();\nfn f(s: &crate::config::RunSpec) {}\n";
        assert_eq!(
            imports_of(text, "config"),
            vec![
                "use crate::config::Spec;".to_string(),
                "fn f(s: &crate::config::RunSpec) {}".to_string()
            ]
        );
    }

    #[test]
    fn numerical_and_output_modules_do_not_import_config_or_run() {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut bad = Vec::new();
        for m in BELOW_CONFIG {
            let mut files = Vec::new();
            rust_files(&src.join(m), &mut files);
            let single = src.join(format!("{m}.rs"));
            if single.is_file() {
                files.push(single);
            }
            for f in files {
                let text = std::fs::read_to_string(&f).unwrap();
                for upper in ["config", "run"] {
                    for line in imports_of(&text, upper) {
                        bad.push(format!("{}: {line}", f.display()));
                    }
                }
            }
        }
        assert!(
            bad.is_empty(),
            "modules below the config boundary import it:\n{}",
            bad.join("\n")
        );
    }

    /// The top-level modules of `src/` that `text` names as `crate::<module>` in code (doc
    /// comments are prose; a file's `#[cfg(test)]` tail is test code, not structure).
    fn modules_named(text: &str, modules: &[String]) -> Vec<String> {
        let code = text.split("#[cfg(test)]").next().unwrap_or("");
        modules
            .iter()
            .filter(|m| !imports_of(code, m).is_empty())
            .cloned()
            .collect()
    }

    /// The import graph of the library's top-level modules (`src/<m>/` or `src/<m>.rs`, without
    /// the binary and the `tests.rs` files of test modules).
    fn module_graph() -> std::collections::BTreeMap<String, Vec<String>> {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let mut modules: Vec<String> = std::fs::read_dir(&src)
            .unwrap()
            .flatten()
            .filter_map(|e| {
                let name = e.file_name().into_string().ok()?;
                let m = name.strip_suffix(".rs").unwrap_or(&name).to_string();
                (m != "bin" && m != "lib").then_some(m)
            })
            .collect();
        modules.sort();
        let mut graph = std::collections::BTreeMap::new();
        for m in &modules {
            let mut files = Vec::new();
            rust_files(&src.join(m), &mut files);
            let single = src.join(format!("{m}.rs"));
            if single.is_file() {
                files.push(single);
            }
            let mut deps: Vec<String> = Vec::new();
            for f in files.iter().filter(|f| !f.ends_with("tests.rs")) {
                let text = std::fs::read_to_string(f).unwrap();
                for d in modules_named(&text, &modules) {
                    if &d != m && !deps.contains(&d) {
                        deps.push(d);
                    }
                }
            }
            deps.sort();
            graph.insert(m.clone(), deps);
        }
        graph
    }

    /// A cycle of `graph` (as the path `a -> b -> ... -> a`), if it has one.
    fn find_cycle(graph: &std::collections::BTreeMap<String, Vec<String>>) -> Option<Vec<String>> {
        fn visit(
            m: &str,
            graph: &std::collections::BTreeMap<String, Vec<String>>,
            state: &mut std::collections::BTreeMap<String, u8>,
            path: &mut Vec<String>,
        ) -> Option<Vec<String>> {
            match state.get(m) {
                Some(2) => return None,
                Some(1) => {
                    let start = path.iter().position(|p| p == m).unwrap();
                    let mut cycle = path[start..].to_vec();
                    cycle.push(m.to_string());
                    return Some(cycle);
                }
                _ => {}
            }
            state.insert(m.to_string(), 1);
            path.push(m.to_string());
            for d in graph.get(m).into_iter().flatten() {
                if let Some(c) = visit(d, graph, state, path) {
                    return Some(c);
                }
            }
            path.pop();
            state.insert(m.to_string(), 2);
            None
        }
        let mut state = std::collections::BTreeMap::new();
        graph
            .keys()
            .find_map(|m| visit(m, graph, &mut state, &mut Vec::new()))
    }

    #[test]
    fn the_cycle_finder_finds_a_cycle_and_passes_a_dag() {
        let g = |edges: &[(&str, &[&str])]| {
            edges
                .iter()
                .map(|(a, b)| (a.to_string(), b.iter().map(|x| x.to_string()).collect()))
                .collect::<std::collections::BTreeMap<String, Vec<String>>>()
        };
        let dag = g(&[("a", &["b", "c"]), ("b", &["c"]), ("c", &[])]);
        assert_eq!(find_cycle(&dag), None);
        let cyclic = g(&[("a", &["b"]), ("b", &["c"]), ("c", &["a"])]);
        assert_eq!(
            find_cycle(&cyclic),
            Some(
                vec!["a", "b", "c", "a"]
                    .into_iter()
                    .map(String::from)
                    .collect()
            )
        );
        let names = ["sweep".to_string(), "grid".to_string()];
        let text =
            "use crate::grid::Grid;\n/// [`crate::sweep::run`]\n#[cfg(test)]\nuse crate::sweep;\n";
        assert_eq!(modules_named(text, &names), vec!["grid".to_string()]);
    }

    /// The library's modules form layers: no module imports, directly or through others, a
    /// module that imports it (e.g. the SIMD kernels sit inside `sweep`, below its driver, and
    /// the index grid is its own module so that `analysis` can use it without `sweep`).
    #[test]
    fn top_level_modules_import_no_cycle() {
        let graph = module_graph();
        assert!(graph.contains_key("sweep") && graph["sweep"].contains(&"models".to_string()));
        if let Some(cycle) = find_cycle(&graph) {
            panic!(
                "the library's modules import each other in a cycle: {}\n(graph: {graph:?})",
                cycle.join(" -> ")
            );
        }
    }
}

// ---------------------------------------------------------------------------------------------
// `--set` overrides: validated as the file is, errors naming the override.

mod overrides {

    use yawdyn::config::{Command, ModelSpec, Override, ParamsInput, Task, load, load_with};

    use crate::common::repo;
    fn sets(s: &[&str]) -> Vec<Override> {
        s.iter().map(|a| Override::parse(a).unwrap()).collect()
    }

    fn ship_of(task: &Task) -> &yawdyn::config::ShipModel {
        match task {
            Task::Params(ParamsInput::Run(r)) => match &r.model {
                ModelSpec::Ship(s) => s,
                other => panic!("{other:?}"),
            },
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn ship_coefficients_reach_the_ship_file_and_change_the_chain() {
        let cfg = repo("configs/paper/table2.toml");
        let base = load(&cfg, Command::Params).unwrap();
        let n_r = ship_of(&base.task).ship.coefficients.N_r;
        let set = load_with(
            &cfg,
            Command::Params,
            &sets(&[&format!("ship.coefficients.N_r={}", 1.1 * n_r)]),
        )
        .unwrap();
        let s = ship_of(&set.task);
        assert_eq!(s.ship.coefficients.N_r, 1.1 * n_r);
        assert_ne!(s.chain.nomoto.T1, ship_of(&base.task).chain.nomoto.T1);
        // With no override the result is the file's, bit for bit.
        let same = load_with(&cfg, Command::Params, &[]).unwrap();
        assert_eq!(same.task, base.task);
    }

    #[test]
    fn an_override_is_validated_as_the_file_is() {
        let cfg = repo("configs/paper/fig5bcd.toml");
        let s = load_with(&cfg, Command::Simulate, &sets(&["forcing.omega=0.3255"])).unwrap();
        let Task::Simulate { omega, .. } = s.task else {
            panic!()
        };
        assert_eq!(omega, 0.3255);
        let e = load_with(&cfg, Command::Simulate, &sets(&["forcing.omega=-1"])).unwrap_err();
        assert_eq!(e.set.as_deref(), Some("forcing.omega=-1"));
        assert!(e.to_string().contains("must be finite and > 0"), "{e}");
        let e = load_with(&cfg, Command::Simulate, &sets(&["forcing.omga=1"])).unwrap_err();
        assert!(e.to_string().contains("--set forcing.omga=1"), "{e}");
        assert!(e.to_string().contains("unknown field `omga`"), "{e}");
        let e = load_with(&cfg, Command::Simulate, &sets(&["integrator.method=rk5"])).unwrap_err();
        assert!(e.to_string().contains("--set integrator.method=rk5"), "{e}");
        assert!(e.to_string().contains("unknown variant `rk5`"), "{e}");
    }

    /// A `--set` in a table the command does not read is refused, naming the override and the
    /// tables the command reads; one in a table it reads goes on to the table's own checks.
    #[test]
    fn an_override_of_a_table_the_command_does_not_read_is_refused() {
        let cfg = repo("configs/maps/omega-F.toml");
        let e = load_with(&cfg, Command::Map, &sets(&["sweep.kernel=avx2"])).unwrap_err();
        assert_eq!(e.set.as_deref(), Some("sweep.kernel=avx2"));
        let m = e.to_string();
        assert!(m.contains("`yawdyn map` does not read [sweep]"), "{m}");
        assert!(m.contains("[map]") && m.contains("[lyapunov]"), "{m}");
        // The map's own kernel key is read, and changes the run.
        load_with(&cfg, Command::Map, &sets(&["map.kernel=reference"])).unwrap();
        // Every top-level table of a run config.
        let all = "duffing ship autopilot nomoto maneuvering wave forcing integrator initial output \
                   time simulate lyapunov hbm sweep map monte_carlo basins turn trial compare";
        for (command, file) in [
            (Command::Params, "configs/paper/table2.toml"),
            (Command::Simulate, "configs/paper/fig5bcd.toml"),
            (Command::Sweep, "configs/paper/fig6b.toml"),
            (Command::Map, "configs/maps/omega-F.toml"),
            (Command::Basins, "configs/basins/fig6a-1.2.toml"),
            (Command::Hbm, "configs/paper/fig3.toml"),
            (Command::Turn, "configs/abkowitz/turn-paper.toml"),
            (Command::Trial, "configs/abkowitz/trial-paper.toml"),
            (Command::Compare, "configs/abkowitz/compare-paper.toml"),
        ] {
            let cfg = repo(file);
            let read = command.tables();
            for table in all.split_whitespace() {
                let set = format!("{table}.zz_not_a_key=1");
                let r = load_with(&cfg, command, &sets(&[&set]));
                let refused = r
                    .as_ref()
                    .is_err_and(|e| e.to_string().contains("does not read"));
                assert_eq!(
                    refused,
                    !read.contains(&table),
                    "{} {file} --set {set}: {:?}",
                    command.name(),
                    r.err().map(|e| e.to_string())
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Errors found at load, not after the work.

mod found_at_load {
    use std::path::Path;
    use yawdyn::config::{Command, load_str};

    const DUFFING: &str =
        "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.5\n";

    fn err(text: &str, command: Command) -> String {
        load_str(Path::new("t.toml"), text, command)
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn h_min_above_the_default_h_max() {
        // T/10 at Omega = 2 is 0.314.
        let e = err(
            &format!("{DUFFING}[forcing]\nomega = 2.0\n[integrator]\nh_min = 0.5\n"),
            Command::Simulate,
        );
        assert!(
            e.contains("t.toml:") && e.contains("integrator.h_min"),
            "{e}"
        );
        assert!(e.contains("a tenth of the forcing period"), "{e}");
        // In an Omega sweep the highest Omega decides.
        let e = err(
            &format!(
                "{DUFFING}[integrator]\nh_min = 0.5\n[sweep]\nrange = [0.2, 2.0]\npoints = 3\n"
            ),
            Command::Sweep,
        );
        assert!(e.contains("Omega = 2"), "{e}");
        // Below it, fine.
        load_str(
            Path::new("t.toml"),
            &format!("{DUFFING}[forcing]\nomega = 2.0\n[integrator]\nh_min = 0.1\n"),
            Command::Simulate,
        )
        .unwrap();
    }

    #[test]
    fn a_missing_overlay_file() {
        let e = err(
            &format!("{DUFFING}[hbm]\noverlay = \"no/such/summary.csv\"\n"),
            Command::Hbm,
        );
        assert!(
            e.contains("hbm.overlay") && e.contains("is not a file"),
            "{e}"
        );
    }

    #[test]
    fn turn_ds_max_below_ds_min() {
        let ship = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/ships/container-paper.toml");
        let e = err(
            &format!(
                "[ship]\nfile = \"{}\"\n[turn]\nds_max = 1e-9\n",
                ship.display()
            ),
            Command::Turn,
        );
        assert!(e.contains("turn.ds_max") && e.contains(">= ds_min"), "{e}");
    }
}

/// Sizes and work refused at load from an estimate (issue 13): each error has the position of
/// its key (or the `--set` argument), the key, the estimated figure and the limit; `force`
/// accepts the run and still reports the estimate. Floats in messages print short.
mod refused_at_load {
    use std::path::{Path, PathBuf};
    use yawdyn::config::{
        Command, ConfigError, LoadOptions, MAX_MEMORY_BYTES, MAX_RHS_EVALS, Num, Override,
        load_str, load_str_with_options, load_with,
    };

    const DUFFING: &str =
        "[duffing]\ngamma = 0.05\nalpha1 = 0.1\nalpha2 = 0.5\ndelta = 0.01\nF = 0.5\n";

    fn ship_file() -> String {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("configs/ships/container-paper.toml")
            .display()
            .to_string()
    }

    fn compare(tail: &str) -> String {
        format!(
            "[ship]\nfile = {:?}\n[autopilot]\nkp = 1.9\nkd = 0.1986\n[maneuvering]\na = 1.6\n\
             b = -0.052\nc = 2.7\nd = -0.00057\n[wave]\nsea_state = \"slight\"\n\
             [forcing]\nomega = 0.85\n{tail}",
            ship_file()
        )
    }

    fn trial(tail: &str) -> String {
        format!("[ship]\nfile = {:?}\n{tail}", ship_file())
    }

    fn err(text: &str, command: Command) -> ConfigError {
        match load_str(Path::new("t.toml"), text, command) {
            Ok(_) => panic!("accepted:\n{text}"),
            Err(e) => e,
        }
    }

    /// The error is at `key`'s line and column, names it, and says `what` with the limit.
    fn assert_refused(text: &str, command: Command, key: &str, what: &str, limit: &str) {
        let e = err(text, command);
        let shown = e.to_string();
        let (line, col) = e.position.unwrap_or_else(|| panic!("no position: {shown}"));
        let line_text = text.lines().nth(line - 1).unwrap();
        let name = key.rsplit('.').next().unwrap();
        assert!(
            line_text.trim_start().starts_with(name) || line_text.contains(name),
            "{shown}: line {line} is {line_text:?}"
        );
        assert!(col > 1, "{shown}");
        assert!(
            shown.starts_with(&format!("t.toml:{line}:{col}: key `{key}`: ")),
            "{shown}"
        );
        assert!(shown.contains(what), "{shown}");
        assert!(shown.contains(&format!("the limit is {limit}")), "{shown}");
        assert!(shown.contains("--force"), "{shown}");
    }

    const MEMORY: &str = "2.000 GiB";
    const WORK: &str = "1e12";

    #[test]
    fn simulate_sizes() {
        // record_periods at its documented maximum, with the documented sample maximum.
        let t = format!(
            "{DUFFING}[forcing]\nomega = 1.0\n[time]\nrecord_periods = 100000000\n\
             samples_per_period = 100000\n"
        );
        assert_refused(
            &t,
            Command::Simulate,
            "time.record_periods",
            "10000000000001 samples",
            MEMORY,
        );
        // record_periods at its maximum alone (64 samples per period).
        let t = format!("{DUFFING}[forcing]\nomega = 1.0\n[time]\nrecord_periods = 100000000\n");
        assert_refused(
            &t,
            Command::Simulate,
            "time.record_periods",
            "of memory",
            MEMORY,
        );
        // samples_per_period is the larger factor.
        let t = format!(
            "{DUFFING}[forcing]\nomega = 1.0\n[time]\nrecord_periods = 10000\n\
             samples_per_period = 100000\n"
        );
        assert_refused(
            &t,
            Command::Simulate,
            "time.samples_per_period",
            "of memory",
            MEMORY,
        );
        // Work: a long transient at a fine step with the step limit raised.
        let t = format!(
            "{DUFFING}[forcing]\nomega = 1.0\n[integrator]\nmethod = \"rk4\"\nsteps_per_period = 1000000\n\
             max_steps = 1000000000000000\n[time]\ntransient_periods = 100000000\n"
        );
        assert_refused(
            &t,
            Command::Simulate,
            "time.transient_periods",
            "right-hand-side evaluations",
            WORK,
        );
    }

    #[test]
    fn sweep_sizes() {
        let t = format!("{DUFFING}[sweep]\nrange = [0.2, 2.0]\npoints = 100000000\n");
        assert_refused(&t, Command::Sweep, "sweep.points", "Poincare rows", MEMORY);
        // Many recorded periods at few points.
        let t = format!(
            "{DUFFING}[sweep]\nrange = [0.2, 2.0]\npoints = 100\nrecord_periods = 100000000\n"
        );
        assert_refused(
            &t,
            Command::Sweep,
            "sweep.record_periods",
            "of memory",
            MEMORY,
        );
        // Work only: 1e5 points with a transient of 1e5 periods (8e12 evaluations).
        let t = format!(
            "{DUFFING}[sweep]\nrange = [0.2, 2.0]\npoints = 100000\ntransient_periods = 100000\n\
             record_periods = 20\np_max = 4\n"
        );
        assert_refused(
            &t,
            Command::Sweep,
            "sweep.transient_periods",
            "would take",
            WORK,
        );
        // Adaptive: dopri5 at 1e-14 over 1e5 points, estimated from the tolerance.
        let t = format!(
            "{DUFFING}[integrator]\nmethod = \"dopri5\"\nrtol = 1e-14\natol = 1e-14\n\
             [sweep]\nrange = [0.2, 2.0]\npoints = 1000000\nrecord_periods = 4\np_max = 2\n"
        );
        assert_refused(&t, Command::Sweep, "sweep.points", "would take", WORK);
        // The same sweep at 1000 points is accepted, with its estimate.
        let ok = t.replace("points = 1000000\n", "points = 1000\n");
        let s = load_str(Path::new("t.toml"), &ok, Command::Sweep).unwrap();
        let e = s.common.estimate;
        assert!(e.rhs_evals > 1e9 && e.rhs_evals < MAX_RHS_EVALS, "{e}");
    }

    #[test]
    fn trial_compare_and_hbm_sizes() {
        let t = trial("[trial]\nmax_time_s = 1e9\n");
        assert_refused(&t, Command::Trial, "trial.max_time_s", "rows", MEMORY);
        let t = trial("[trial]\ndt_s = 1e-6\nstep_s = 1e-6\n");
        assert_refused(&t, Command::Trial, "trial.dt_s", "of memory", MEMORY);
        let t = trial("[trial]\nstep_s = 1e-9\n");
        assert_refused(&t, Command::Trial, "trial.step_s", "RK4 steps", WORK);
        let t = compare("[compare]\nperiods = 1000000\n");
        assert_refused(&t, Command::Compare, "compare.periods", "samples", MEMORY);
        let t = compare(
            "[compare]\nperiods = 20000\nsamples_per_period = 8\nsteps_per_period = 10000000\n",
        );
        assert_refused(
            &t,
            Command::Compare,
            "compare.steps_per_period",
            "RK4 steps",
            WORK,
        );
        // A 512-harmonic balance (about 10 minutes per curve and more), one and two levels.
        for levels in ["", "forcing_levels = [0.0143, 0.0358]\n"] {
            let t = format!(
                "[duffing]\ngamma = 0.0228\nalpha1 = 0.6457\nalpha2 = 0.0716\nF = 0.0358\n\
                 [hbm]\nmethod = \"multi\"\nharmonics = 512\nomega_min = 0.4\nomega_max = 1.4\n\
                 {levels}"
            );
            assert_refused(&t, Command::Hbm, "hbm.harmonics", "dense LU solves", WORK);
            // 64 harmonics pass.
            let ok = t.replace("harmonics = 512", "harmonics = 64");
            load_str(Path::new("t.toml"), &ok, Command::Hbm).unwrap();
        }
        let t = format!("{DUFFING}[hbm]\nmethod = \"shooting\"\nmax_points = 10000000\n");
        assert_refused(
            &t,
            Command::Hbm,
            "hbm.max_points",
            "continuation points",
            MEMORY,
        );
    }

    #[test]
    fn force_accepts_and_reports_the_estimate() {
        let t = format!(
            "{DUFFING}[forcing]\nomega = 1.0\n[time]\nrecord_periods = 100000000\n\
             samples_per_period = 100000\n"
        );
        let s = load_str_with_options(
            Path::new("t.toml"),
            &t,
            Command::Simulate,
            LoadOptions { force: true },
        )
        .unwrap();
        let e = s.common.estimate;
        assert!(e.memory_bytes > MAX_MEMORY_BYTES as f64, "{e}");
        assert!(e.output_bytes > 1e13, "{e}");
        assert!(e.to_string().contains("of memory"), "{e}");
        // The shipped Fig 6(b) sweep: 1000 points x 700 periods x 200 RK4 steps x 4.
        let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper/fig6b.toml");
        let s = yawdyn::config::load(&p, Command::Sweep).unwrap();
        assert_eq!(s.common.estimate.rhs_evals, 1000.0 * 700.0 * 200.0 * 4.0);
    }

    #[test]
    fn an_override_that_is_too_large_names_the_override() {
        let dir = std::env::temp_dir().join(format!("yawdyn-badinput-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path: PathBuf = dir.join("s.toml");
        std::fs::write(
            &path,
            format!("{DUFFING}[sweep]\nrange = [0.2, 2.0]\npoints = 10\n"),
        )
        .unwrap();
        let o = [Override::parse("sweep.points=100000000").unwrap()];
        let e = load_with(&path, Command::Sweep, &o).unwrap_err();
        let shown = e.to_string();
        assert!(
            shown.starts_with(&format!(
                "{}: --set sweep.points=100000000: key `sweep.points`: ",
                path.display()
            )),
            "{shown}"
        );
        assert!(shown.contains("the limit is 2.000 GiB"), "{shown}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn floats_in_messages_print_short() {
        assert_eq!(Num(1e-300).to_string(), "1e-300");
        assert_eq!(Num(-1e308).to_string(), "-1e308");
        assert_eq!(Num(0.85).to_string(), "0.85");
        assert_eq!(Num(1e15).to_string(), "1e15");
        assert_eq!(Num(123456.5).to_string(), "123456.5");
        assert_eq!(Num(0.0001).to_string(), "0.0001");
        assert_eq!(Num(0.00001).to_string(), "1e-5");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
        let cases = [
            (
                format!(
                    "{DUFFING}[forcing]\nomega = 1.0\n[integrator]\nmethod = \"dopri5\"\nrtol = -1e-300\n"
                ),
                Command::Simulate,
                "integrator.rtol",
                "-1e-300 is out of range: must be finite and > 0",
            ),
            (
                DUFFING.replace("gamma = 0.05", "gamma = -1e-300"),
                Command::Params,
                "duffing.gamma",
                "-1e-300 is out of range: must be finite and >= 0",
            ),
            (
                format!("{DUFFING}[sweep]\nvalues = [1.0]\ntolerance = 1e300\n"),
                Command::Sweep,
                "sweep.tolerance",
                "1e300 is out of range: must be >= 0 and < 1",
            ),
            (
                trial("[trial]\ndt_s = 1e20\nstep_s = 0.1\n"),
                Command::Trial,
                "trial.dt_s",
                "1e20 s exceeds max_time_s = 3600 s",
            ),
            (
                format!("{DUFFING}[sweep]\nrange = [1e308, 2.0]\npoints = 3\n"),
                Command::Sweep,
                "sweep.range",
                "1e308",
            ),
            (
                format!("{DUFFING}[sweep]\nvalues = [1.0]\npoints = 1e308\n"),
                Command::Sweep,
                "sweep.points",
                "floating point `1e308`",
            ),
        ];
        for (text, command, key, needle) in cases {
            let e = err(&text, command);
            let shown = e.to_string();
            assert!(e.position.is_some(), "{shown}");
            assert!(shown.contains(&format!("key `{key}`")), "{shown}");
            assert!(shown.contains(needle), "{shown}");
            assert!(shown.len() < 400, "{shown}");
        }
    }

    #[test]
    fn duplicate_keys_name_the_key() {
        let t = format!("{DUFFING}gamma = 0.06\n");
        let e = err(&t, Command::Params);
        assert_eq!(
            e.to_string(),
            "t.toml:7:1: key `duffing.gamma`: duplicate key (first given at line 2, column 1): \
             give each key and table once"
        );
        let t = format!("{DUFFING}[forcing]\nomega = 1.0\n[duffing]\n");
        let e = err(&t, Command::Params);
        assert_eq!(e.key.as_deref(), Some("duffing"), "{e}");
        assert!(e.to_string().starts_with("t.toml:9:2: "), "{e}");
        assert!(e.message.contains("first given at line 1, column 2"), "{e}");
    }
}

// ---------------------------------------------------------------------------------------------
// `--set` round trip: every key of every shipped config, set to its own value, changes nothing.

mod set_round_trip {
    use std::path::{Path, PathBuf};
    use yawdyn::config::{Command, Override, load_with};

    fn leaves(prefix: &str, t: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
        for (k, v) in t {
            let key = if prefix.is_empty() {
                k.clone()
            } else {
                format!("{prefix}.{k}")
            };
            match v {
                toml::Value::Table(inner) => leaves(&key, inner, out),
                other => out.push((key, other.clone())),
            }
        }
    }

    fn value_text(v: &toml::Value) -> String {
        let mut t = toml::Table::new();
        t.insert("v".into(), v.clone());
        toml::to_string(&t)
            .unwrap()
            .trim()
            .trim_start_matches("v = ")
            .to_string()
    }

    #[test]
    fn every_key_of_every_shipped_config() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs");
        let mut checked = 0;
        for (dir, commands) in [
            (
                "paper",
                &[
                    Command::Params,
                    Command::Simulate,
                    Command::Sweep,
                    Command::Hbm,
                ][..],
            ),
            (
                "abkowitz",
                &[Command::Turn, Command::Trial, Command::Compare][..],
            ),
            ("seas", &[Command::Params, Command::Simulate][..]),
        ] {
            let mut files: Vec<PathBuf> = std::fs::read_dir(root.join(dir))
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|x| x == "toml"))
                .collect();
            files.sort();
            for f in files {
                let text = std::fs::read_to_string(&f).unwrap();
                let table: toml::Table = text.parse().unwrap();
                let mut keys = Vec::new();
                leaves("", &table, &mut keys);
                for &cmd in commands {
                    let Ok(base) = load_with(&f, cmd, &[]) else {
                        continue;
                    };
                    for (k, v) in &keys {
                        let arg = format!("{k}={}", value_text(v));
                        let o = Override::parse(&arg).unwrap();
                        let unread = !cmd.tables().contains(&o.key[0].as_str());
                        let r = load_with(&f, cmd, &[o]);
                        if unread && let Err(e) = &r {
                            // A run config's table this command does not read: refused, not
                            // ignored (a ship file's own keys are not a run config's tables).
                            let e = e.to_string();
                            assert!(e.contains("does not read"), "{} {arg}: {e}", f.display());
                            continue;
                        }
                        let set = r.unwrap_or_else(|e| panic!("{} {arg}: {e}", f.display()));
                        assert_eq!(set.task, base.task, "{} --set {arg}", f.display());
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 100, "{checked} keys checked");
    }
}
