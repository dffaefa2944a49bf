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
        "simd",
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
}

// ---------------------------------------------------------------------------------------------
// `--set` overrides: validated as the file is, errors naming the override.

mod overrides {
    use std::path::{Path, PathBuf};
    use yawdyn::config::{Command, ModelSpec, Override, ParamsInput, Task, load, load_with};

    fn repo(p: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
    }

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
