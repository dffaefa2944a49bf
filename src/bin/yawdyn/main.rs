//! The `yawdyn` command line: a thin layer over the library.
//!
//! Exit codes (also in `--help`): 0 success; 1 a run that failed (divergence, step-size
//! underflow, a sweep in which every point failed, an incomplete branch, I/O while writing
//! results); 2 bad input (usage, config errors, an output directory that is a file or cannot
//! be written), reported before any work starts.

mod args;
mod cmd_basins;
mod cmd_common;
mod cmd_compare;
mod cmd_completions;
mod cmd_ensemble;
mod cmd_hbm;
mod cmd_man;
mod cmd_map;
mod cmd_merge;
mod cmd_params;
mod cmd_reproduce;
mod cmd_simulate;
mod cmd_sweep;
mod cmd_trial;
mod cmd_turn;
mod progress;

use std::process::ExitCode;

/// What went wrong, and which exit code it gets.
#[derive(Debug)]
pub enum Failure {
    /// Bad input: exit code 2.
    Input(anyhow::Error),
    /// The run failed: exit code 1.
    Run(anyhow::Error),
}

impl<E: Into<anyhow::Error>> From<E> for Failure {
    fn from(e: E) -> Self {
        Failure::Run(e.into())
    }
}

/// Marks an error as bad input (exit code 2).
pub fn input<E: Into<anyhow::Error>>(e: E) -> Failure {
    Failure::Input(e.into())
}

fn main() -> ExitCode {
    let cli = match args::parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Failure::Input(e)) => {
            cmd_common::forget_created_dir();
            eprintln!("error: {}", chain(&e));
            ExitCode::from(2)
        }
        Err(Failure::Run(e)) => {
            eprintln!("error: {}", chain(&e));
            ExitCode::from(1)
        }
    }
}

/// Writes `bytes` to stdout. A closed pipe (`yawdyn man | head`) is not an error.
pub fn write_stdout(bytes: &[u8]) -> Result<(), Failure> {
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => Err(e.into()),
        _ => Ok(()),
    }
}

fn chain(e: &anyhow::Error) -> String {
    let mut s = e.to_string();
    for c in e.chain().skip(1) {
        let c = c.to_string();
        if !s.contains(&c) {
            s.push_str(": ");
            s.push_str(&c);
        }
    }
    s
}

/// The `--set` overrides of this process, parsed once in [`run`].
static OVERRIDES: std::sync::OnceLock<Vec<yawdyn::config::Override>> = std::sync::OnceLock::new();

thread_local! {
    /// Overrides of the command running on this thread, after the command line's (`reproduce`
    /// runs each item's config with its own; see [`with_overrides`]).
    static EXTRA: std::cell::RefCell<Vec<yawdyn::config::Override>> =
        const { std::cell::RefCell::new(Vec::new()) };
}

/// Runs `f` with `extra` overrides applied to every config it loads on this thread (and
/// recorded by [`override_texts`]); the previous ones are restored after, so nested runs on
/// one rayon thread see their own.
pub fn with_overrides<T>(extra: Vec<yawdyn::config::Override>, f: impl FnOnce() -> T) -> T {
    let old = EXTRA.with(|e| e.replace(extra));
    let out = f();
    EXTRA.with(|e| *e.borrow_mut() = old);
    out
}

/// The `--set` arguments as given (and this thread's [`with_overrides`]), for the run record.
pub fn override_texts() -> Vec<String> {
    let mut v: Vec<String> = OVERRIDES
        .get()
        .map(|o| o.iter().map(|o| o.text.clone()).collect())
        .unwrap_or_default();
    EXTRA.with(|e| v.extend(e.borrow().iter().map(|o| o.text.clone())));
    v
}

/// `--json`: the summary as one line of JSON on stdout, nothing else there.
pub static JSON: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether `--json` was given.
pub fn json() -> bool {
    JSON.load(std::sync::atomic::Ordering::Relaxed)
}

/// `--force`: run above the estimated-size limits.
static FORCE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Loads `path` for `command` with this process's `--set` overrides: the one way every
/// subcommand reads its config.
pub fn load_config(
    path: &std::path::Path,
    command: yawdyn::config::Command,
) -> Result<yawdyn::config::Spec, Failure> {
    load_config_with(path, command, &[])
}

/// [`load_config`] with `extra` overrides applied after the command line's.
pub fn load_config_with(
    path: &std::path::Path,
    command: yawdyn::config::Command,
    extra: &[yawdyn::config::Override],
) -> Result<yawdyn::config::Spec, Failure> {
    let mut overrides = OVERRIDES.get().cloned().unwrap_or_default();
    EXTRA.with(|e| overrides.extend_from_slice(&e.borrow()));
    overrides.extend_from_slice(extra);
    let overrides = &overrides;
    let options = yawdyn::config::LoadOptions {
        force: FORCE.load(std::sync::atomic::Ordering::Relaxed),
    };
    yawdyn::config::load_with_options(path, command, overrides, options).map_err(input)
}

fn run(cli: args::Cli) -> Result<(), Failure> {
    let overrides = cli
        .set
        .iter()
        .map(|s| {
            yawdyn::config::Override::parse(s).map_err(|e| input(anyhow::anyhow!("--set {e}")))
        })
        .collect::<Result<Vec<_>, _>>()?;
    FORCE.store(cli.force, std::sync::atomic::Ordering::Relaxed);
    JSON.store(cli.json, std::sync::atomic::Ordering::Relaxed);
    let t0 = std::time::Instant::now();
    let name = cli.command.name();
    OVERRIDES
        .set(overrides)
        .expect("the overrides are set once, before any config is loaded");
    let config = cli.command.config().map(std::path::Path::to_path_buf);
    match cli.command {
        args::Command::Params(a) => return cmd_params::run(&a),
        args::Command::Simulate(a) => cmd_simulate::run(&a),
        args::Command::Turn(a) => cmd_turn::run(&a),
        args::Command::Trial(a) => cmd_trial::run(&a),
        args::Command::Compare(a) => cmd_compare::run(&a),
        args::Command::Hbm(a) => cmd_hbm::run(&a),
        args::Command::Sweep(a) => cmd_sweep::run(&a),
        args::Command::Map(a) => cmd_map::run(&a),
        args::Command::Basins(a) => cmd_basins::run(&a),
        args::Command::Reproduce(a) => cmd_reproduce::run(&a),
        args::Command::Merge(a) => cmd_merge::run(&a),
        args::Command::Completions(a) => return cmd_completions::run(&a),
        args::Command::Man(a) => return cmd_man::run(&a),
    }?;
    if json() {
        let out = cmd_common::written_dir();
        let summary = yawdyn::output::json_summary(
            name,
            config.as_deref(),
            out.as_deref(),
            t0.elapsed().as_secs_f64(),
        )?;
        write_stdout(format!("{summary}\n").as_bytes())?;
    }
    Ok(())
}
