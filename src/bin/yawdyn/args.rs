//! Command-line arguments (clap derive).

use clap::{Args, Parser, Subcommand};
use std::path::PathBuf;

/// The exit codes, shown by `--help`.
pub const EXIT_CODES: &str = "Exit codes:\n  0  success\n  1  the run failed (a diverging trajectory, a step-size underflow, a sweep in \
which every point failed, an incomplete branch, an output that could not be written)\n  2  bad \
input: usage or config error, or an output directory that is a file or not writable; \
reported before any work";

/// Nonlinear yaw dynamics of ships: Abkowitz -> Nomoto -> Duffing-like yaw model, harmonic
/// balance, time integration and bifurcation sweeps (Kambali & Nataraj 2022, corrected).
#[derive(Debug, Parser)]
#[command(name = "yawdyn", version, about, long_about = None, after_help = EXIT_CODES)]
pub struct Cli {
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
}

/// `yawdyn params`.
#[derive(Debug, Args)]
pub struct ParamsArgs {
    /// A run config (with [ship] or [duffing]) or a ship file (configs/ships/*.toml).
    pub config: PathBuf,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// For a ship file: the autopilot's kp (default 1.9, the paper's).
    #[arg(long)]
    pub kp: Option<f64>,
    /// For a ship file: the autopilot's kd (default 0.1986, the paper's).
    #[arg(long)]
    pub kd: Option<f64>,
    /// Use the corrected sign of T3 (ERRATA 5) instead of Eq 28 as printed.
    #[arg(long)]
    pub corrected_t3: bool,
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
}
