//! Command-line arguments (clap derive).

use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand, ValueHint};
use std::path::PathBuf;

/// `yawdyn -V`: the version, and the git commit when built from a checkout (see `build.rs`).
const VERSION: &str = env!("YAWDYN_VERSION");

/// `yawdyn --version`: also the target, the licenses, the embedded font's notice and the paper.
const LONG_VERSION: &str = concat!(
    env!("YAWDYN_VERSION"),
    "\ntarget: ",
    env!("YAWDYN_TARGET"),
    "\nlicense: ",
    env!("CARGO_PKG_LICENSE"),
    " (LICENSE-MIT, LICENSE-APACHE)",
    "\nembedded font: DejaVu Sans, from the dejavu crate (Bitstream Vera license; DejaVu changes",
    " public domain; notice in licenses/DejaVu-fonts-LICENSE.txt)",
    "\ncite: CITATION.cff; implements P. N. Kambali and C. Nataraj, Nonlinear Dynamics of Yaw",
    " Motion of Surface Vehicles (2022), doi:10.21203/rs.3.rs-1515787/v1",
);

/// The exit codes, shown by `--help`.
pub const EXIT_CODES: &str = "Exit codes:\n  0  success\n  1  the run failed (a diverging trajectory, a step-size underflow, a sweep in \
which every point failed, an incomplete branch, an output that could not be written)\n  2  bad \
input: usage or config error, or an output directory that is a file or not writable; \
reported before any work\n  130, 143  a sweep stopped by SIGINT or SIGTERM (resume it with --resume)";

/// Nonlinear yaw dynamics of ships: Abkowitz -> Nomoto -> Duffing-like yaw model, harmonic
/// balance, time integration and bifurcation sweeps (Kambali & Nataraj 2022, corrected).
#[derive(Debug, Parser)]
#[command(name = "yawdyn", version = VERSION, long_version = LONG_VERSION, about, long_about = None)]
#[command(after_help = EXIT_CODES)]
pub struct Cli {
    /// Override a config key by its dotted path, validated as the file is (repeatable):
    /// `--set forcing.omega=0.3255`, `--set sweep.points=200`, `--set integrator.method=rk4`,
    /// `--set ship.coefficients.N_r=-0.0017` (into the ship file a [ship] table names).
    #[arg(
        long = "set",
        value_name = "KEY=VALUE",
        global = true,
        allow_hyphen_values = true
    )]
    pub set: Vec<String>,
    /// Run even when the run's estimated work, memory or output is above the documented
    /// limits (config::MAX_RHS_EVALS, MAX_MEMORY_BYTES, MAX_OUTPUT_BYTES).
    #[arg(long, global = true)]
    pub force: bool,
    /// Print the run's summary as one line of JSON on stdout (command, config, output folder,
    /// the files in it, wall time, the run record without the config texts) and nothing else
    /// there; `params` prints the parameter chain as JSON. Schema: docs/outputs.md.
    #[arg(long, global = true)]
    pub json: bool,
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the parameter chain: Nomoto constants, reduced model, Eq 17 parameters.
    #[command(after_help = EXIT_CODES)]
    Params(ParamsArgs),
    /// Integrate one run: time history, phase plane with Poincare points, power spectrum.
    #[command(after_help = EXIT_CODES)]
    Simulate(SimulateArgs),
    /// Steady turns of the Abkowitz 3-DOF model (the spiral curve, Fig 2) and the H(r) fit.
    #[command(after_help = EXIT_CODES)]
    Turn(crate::cmd_turn::TurnArgs),
    /// IMO maneuvering trials of the Abkowitz model: turning circle and zig-zags.
    #[command(after_help = EXIT_CODES)]
    Trial(crate::cmd_trial::TrialArgs),
    /// The reduced yaw model (Eq 15) against the Abkowitz model: same autopilot, same wave.
    #[command(after_help = EXIT_CODES)]
    Compare(crate::cmd_compare::CompareArgs),
    /// Frequency-response curves by harmonic balance or shooting: folds, stability, Floquet
    /// multipliers (paper Figs 3-4).
    #[command(after_help = EXIT_CODES)]
    Hbm(crate::cmd_hbm::HbmArgs),
    /// Sweep a parameter: bifurcation diagram, amplitude with forward/backward hysteresis.
    #[command(after_help = EXIT_CODES)]
    Sweep(crate::cmd_sweep::SweepArgs),
    /// Two-parameter regime map: periodicity, largest Lyapunov exponent and amplitude per cell.
    #[command(after_help = EXIT_CODES)]
    Map(crate::cmd_map::MapArgs),
    /// Basins of attraction at fixed parameters: a grid of initial states, the distinct
    /// attractors they reach and each one's basin fraction.
    #[command(after_help = EXIT_CODES)]
    Basins(crate::cmd_basins::BasinsArgs),
    /// Every table and figure of the paper: the shipped paper configs run in parallel, and a
    /// report (report.md, self-contained report.html) with printed and computed values and a
    /// verdict per row.
    #[command(after_help = EXIT_CODES)]
    Reproduce(crate::cmd_reproduce::ReproduceArgs),
    /// Join the shards of a sweep, map or basins run (`--shard K/N`) into the unsharded run's output.
    #[command(after_help = EXIT_CODES)]
    Merge(crate::cmd_merge::MergeArgs),
    /// Print a shell completion script (bash, zsh, fish, powershell, elvish) on stdout.
    Completions(crate::cmd_completions::CompletionsArgs),
    /// Print the man page yawdyn.1 on stdout, or write all pages into a directory (--out).
    Man(crate::cmd_man::ManArgs),
}

impl Command {
    /// The subcommand's name.
    pub fn name(&self) -> &'static str {
        match self {
            Command::Params(_) => "params",
            Command::Simulate(_) => "simulate",
            Command::Turn(_) => "turn",
            Command::Trial(_) => "trial",
            Command::Compare(_) => "compare",
            Command::Hbm(_) => "hbm",
            Command::Sweep(_) => "sweep",
            Command::Map(_) => "map",
            Command::Basins(_) => "basins",
            Command::Reproduce(_) => "reproduce",
            Command::Merge(_) => "merge",
            Command::Completions(_) => "completions",
            Command::Man(_) => "man",
        }
    }

    /// The config file the subcommand reads, if any.
    pub fn config(&self) -> Option<&std::path::Path> {
        Some(match self {
            Command::Params(a) => &a.config,
            Command::Simulate(a) => &a.config,
            Command::Turn(a) => &a.config,
            Command::Trial(a) => &a.config,
            Command::Compare(a) => &a.config,
            Command::Hbm(a) => &a.config,
            Command::Sweep(a) => &a.config,
            Command::Map(a) => &a.config,
            Command::Basins(a) => &a.config,
            Command::Reproduce(a) => &a.manifest,
            Command::Completions(_) | Command::Man(_) | Command::Merge(_) => return None,
        })
    }
}

/// The command-line definition: the derive above plus the conventions every subcommand shares,
/// applied here so that subcommands defined elsewhere follow them too:
/// - `-o` is short for `--out` (and `--out` completes as a directory);
/// - every option that takes a value accepts a negative number (`--kp -10`, not only
///   `--kp=-10`); validation then judges the value. A float option takes any value after it,
///   also `-1e-3` (which clap's negative-number rule, digits with one dot or exponent, misses);
///   other options take only numbers that start with `-`, so `--out --quiet` stays an error.
///
/// Parsing, completions and man pages all use this definition.
pub fn command() -> clap::Command {
    Cli::command().mut_subcommands(shared_conventions)
}

fn shared_conventions(sub: clap::Command) -> clap::Command {
    let float: clap::builder::ValueParser = clap::value_parser!(f64).into();
    sub.mut_args(|a| {
        let a = if !a.get_action().takes_values() {
            a
        } else if a.get_value_parser().type_id() == float.type_id() {
            a.allow_hyphen_values(true)
        } else {
            a.allow_negative_numbers(true)
        };
        if a.get_id() == "out" && a.get_short().is_none() {
            a.short('o').value_hint(ValueHint::DirPath)
        } else {
            a
        }
    })
    .mut_subcommands(shared_conventions)
}

/// Parses the process's arguments with [`command`].
pub fn parse() -> Result<Cli, clap::Error> {
    let mut cmd = command();
    let mut matches = cmd.try_get_matches_from_mut(std::env::args_os())?;
    Cli::from_arg_matches_mut(&mut matches).map_err(|e| e.format(&mut cmd))
}

/// `yawdyn params`.
#[derive(Debug, Args)]
pub struct ParamsArgs {
    /// A run config (with [ship] or [duffing]) or a ship file (configs/ships/*.toml).
    pub config: PathBuf,
    /// For a ship file: the autopilot's kp (default 1.9, the paper's).
    #[arg(long)]
    pub kp: Option<f64>,
    /// For a ship file: the autopilot's kd (default 0.1986, the paper's).
    #[arg(long)]
    pub kd: Option<f64>,
    /// Use the corrected sign of T3 (ERRATA 5) instead of Eq 28 as printed.
    #[arg(long)]
    pub corrected_t3: bool,
    /// Print Table 3 for this ship: each sea state's wave heights, the wave amplitude f = H/2
    /// and the forcing F = (F/f) f of Eq 17.
    #[arg(long)]
    pub sea_states: bool,
    /// With --sea-states: print CSV (the columns of sea_states.csv) instead of text.
    #[arg(long, requires = "sea_states")]
    pub csv: bool,
    /// With --sea-states: also write DIR/sea_states.csv.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

/// `yawdyn simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The run config.
    pub config: PathBuf,
    /// Output directory (default: [output] dir, else out/<config name>; see README).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Run one point of a finished sweep: DIR is the sweep's output folder (its run.toml gives
    /// the swept parameter, the grid, the time span and the initial state); with --point.
    #[arg(long, value_name = "DIR", requires = "point")]
    pub from_sweep: Option<PathBuf>,
    /// With --from-sweep: the point's index in the sweep's grid (0-based, as in summary.csv).
    #[arg(long, value_name = "N", requires = "from_sweep")]
    pub point: Option<usize>,
}

#[cfg(test)]
mod tests {
    use super::command;

    #[test]
    fn command_definition_is_consistent() {
        command().debug_assert();
    }

    #[test]
    fn every_out_has_short_o_and_every_value_takes_negative_numbers() {
        let mut cmd = command();
        cmd.build();
        let mut outs = 0;
        for sub in cmd.get_subcommands() {
            for a in sub.get_arguments() {
                if a.get_id() == "out" {
                    outs += 1;
                    assert_eq!(a.get_short(), Some('o'), "{} --out", sub.get_name());
                }
                if a.get_action().takes_values() {
                    assert!(
                        a.is_allow_negative_numbers_set() || a.is_allow_hyphen_values_set(),
                        "{} {}",
                        sub.get_name(),
                        a.get_id()
                    );
                }
            }
        }
        assert!(outs >= 6, "{outs} subcommands with --out");
    }

    #[test]
    fn negative_kp_parses() {
        use clap::FromArgMatches;
        let m = command()
            .try_get_matches_from([
                "yawdyn",
                "params",
                "ship.toml",
                "--kp",
                "-10",
                "--kd",
                "-1e-3",
            ])
            .unwrap();
        let cli = super::Cli::from_arg_matches(&m).unwrap();
        match cli.command {
            super::Command::Params(p) => {
                assert_eq!(p.kp, Some(-10.0));
                assert_eq!(p.kd, Some(-1e-3));
            }
            c => panic!("{c:?}"),
        }
        // A float option takes a following `--flag` as its value; the float parser rejects it.
        let e = command()
            .try_get_matches_from(["yawdyn", "params", "ship.toml", "--kp", "--json"])
            .unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::ValueValidation);
        // A path option does not: `--out --quiet` is a missing value, not a directory.
        let e = command()
            .try_get_matches_from(["yawdyn", "sweep", "c.toml", "--out", "--quiet"])
            .unwrap_err();
        assert_eq!(e.kind(), clap::error::ErrorKind::InvalidValue);
        // Without the convention clap takes `-10` for a flag.
        let plain = <super::Cli as clap::CommandFactory>::command().try_get_matches_from([
            "yawdyn",
            "params",
            "ship.toml",
            "--kp",
            "-10",
        ]);
        assert!(plain.is_err());
    }
}
