//! The basins of attraction of a `[basins]` table: every initial state of the grid integrated
//! at the model's fixed parameters on the sweep's engine (`run::sweep::run_made`: the SIMD
//! kernels when the method allows, λ1 in the lanes when `[lyapunov]` asks for it), each
//! reduced at once to its [`Outcome`], then all clustered into distinct attractors
//! ([`cluster`], labels in the order of first appearance in state order).
//!
//! The engine starts every point of one call from one state, so each state is one call of a
//! one-point grid; the states run in parallel, in fixed chunks of [`STATES_PER_TASK`] (the
//! results do not depend on the thread count: each state's result is a pure function of the
//! model, the state and the options).

use crate::analysis::attractors::{Attractor, Outcome, cluster};
use crate::config::{BasinsSpec, RunSpec, SweepSpec};
use crate::integrate::{IntegrationError, Stats};
use crate::models::Duffing;
use crate::output::basins::{AttractorRow, BasinCell, outcome_of};
use crate::sweep::{Grid, Mode, Part, SweepParameter, SweepPoint};
use rayon::prelude::*;

/// Initial states per parallel task.
pub const STATES_PER_TASK: usize = 16;

/// A basins run's results.
#[derive(Debug, Clone, PartialEq)]
pub struct BasinsRun {
    /// One per initial state, in state order.
    pub cells: Vec<BasinCell>,
    /// The distinct attractors, in label order.
    pub attractors: Vec<Attractor>,
    /// Their table rows.
    pub rows: Vec<AttractorRow>,
    /// The work of all states.
    pub work: Stats,
    /// The kernel that ran.
    pub kernel: &'static str,
}

/// The one-point sweep the engine runs for each initial state of `basins`.
fn engine_sweep(basins: &BasinsSpec) -> SweepSpec {
    let Ok(grid) = Grid::list(vec![basins.omega]) else {
        unreachable!("a validated Omega is finite")
    };
    SweepSpec {
        parameter: SweepParameter::Omega,
        grid,
        mode: Mode::Independent,
        point: basins.point,
        omega: None,
        kernel: basins.kernel,
    }
}

/// The kernel a basins run of `spec` runs on, known before it runs (a resumed run or a shard
/// must use the same one).
pub fn basins_kernel_name(spec: &RunSpec, basins: &BasinsSpec) -> &'static str {
    super::sweep::kernel_name(spec, &engine_sweep(basins))
}

/// Runs every initial state of `basins` over the run config `spec`; `on_state()` is called
/// once per finished state (progress).
pub fn run_basins<PB>(
    spec: &RunSpec,
    basins: &BasinsSpec,
    on_state: &PB,
) -> Result<BasinsRun, IntegrationError>
where
    PB: Fn() + Sync,
{
    run_basins_with(spec, basins, &|_: usize, _: &Outcome, _: &Stats| on_state())
}

/// [`run_basins`], handing every finished state to `on_state(i, outcome, work)` (the sink of a
/// resumable run).
pub fn run_basins_with<PB>(
    spec: &RunSpec,
    basins: &BasinsSpec,
    on_state: &PB,
) -> Result<BasinsRun, IntegrationError>
where
    PB: Fn(usize, &Outcome, &Stats) + Sync,
{
    let model = Duffing::new(spec.model.duffing(), basins.omega);
    let n = basins.states.len();
    let sweep = engine_sweep(basins);
    let make = |_: f64| Ok(model);
    let one = |i: usize| -> Result<(Outcome, Stats, &'static str), IntegrationError> {
        let spec_i = RunSpec {
            initial: basins.states.state(i),
            ..spec.clone()
        };
        let run =
            super::sweep::run_made(&spec_i, &sweep, Part::all(1), &make, &|_: &SweepPoint| {})?;
        let p = &run.result.points[0].result;
        let o = outcome_of(p);
        on_state(i, &o, &p.stats);
        Ok((o, p.stats, run.kernel))
    };
    let chunks: Vec<Result<Vec<_>, IntegrationError>> = (0..n.div_ceil(STATES_PER_TASK))
        .into_par_iter()
        .map(|c| {
            (c * STATES_PER_TASK..((c + 1) * STATES_PER_TASK).min(n))
                .map(one)
                .collect()
        })
        .collect();
    let mut outcomes = Vec::with_capacity(n);
    let mut work = Stats::default();
    let mut kernel = "reference";
    for c in chunks {
        for (o, s, k) in c? {
            outcomes.push(o);
            work.add(&s);
            kernel = k;
        }
    }
    Ok(basins_of(basins, &outcomes, work, kernel))
}

/// The basins run of the outcomes of every initial state of `basins` (in state order), with
/// their work and kernel: the outcomes clustered into attractors, the states labelled.
pub fn basins_of(
    basins: &BasinsSpec,
    outcomes: &[Outcome],
    work: Stats,
    kernel: &'static str,
) -> BasinsRun {
    let n = outcomes.len();
    let (attractors, labels) = cluster(outcomes, basins.point.period.rtol);
    let cells = outcomes
        .iter()
        .zip(&labels)
        .enumerate()
        .map(|(i, (o, &label))| {
            let [y0, ydot0] = basins.states.state(i);
            BasinCell {
                y0,
                ydot0,
                label,
                period: o.period,
                regime: o.regime,
                lambda1: o.lambda1,
            }
        })
        .collect();
    let rows = attractors.iter().map(|a| AttractorRow::of(a, n)).collect();
    BasinsRun {
        cells,
        attractors,
        rows,
        work,
        kernel,
    }
}
