//! The basins of attraction of a `[basins]` table: every initial state of the grid integrated
//! at the model's fixed parameters on the sweep's engine (`run::sweep::run_made`: the SIMD
//! kernels when the method allows, λ1 in the lanes when `[lyapunov]` asks for it), each
//! reduced at once to its [`Outcome`], then all clustered into distinct attractors
//! ([`cluster`], labels in the order of first appearance in state order).
//!
//! The states go to the engine in blocks of [`STATES_PER_BLOCK`], each block one independent
//! sweep whose grid numbers its states and whose point `i` starts from state `i`
//! (`run::sweep::run_made_from`), so one kernel call fills its lanes with different initial
//! states; the chunks of a block run in parallel. Each state's result is a pure function of the
//! model, the state and the options, so neither the blocks, the chunks nor the thread count
//! change a bit of it (the same bits as a one-state run from that state).

use crate::analysis::attractors::{Attractor, Outcome, cluster};
use crate::config::{BasinsSpec, RunSpec, SweepSpec};
use crate::integrate::{IntegrationError, State, Stats};
use crate::models::Duffing;
use crate::output::basins::{AttractorRow, BasinCell, outcome_of};
use crate::sweep::{Grid, Mode, Part, SweepParameter, SweepPoint};

/// Initial states per call of the sweep engine: only one block's Poincaré points are held at
/// once.
pub const STATES_PER_BLOCK: usize = crate::config::map::MAP_BLOCK_CELLS;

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
    let make = |_: f64| Ok(model);
    // Grid values are state indices (exact as f64 up to 2^53).
    let x0 = |v: f64| {
        let [y, ydot] = basins.states.state(v as usize);
        State::<2>::new(y, ydot)
    };
    let mut outcomes = Vec::with_capacity(n);
    let mut work = Stats::default();
    let mut kernel = "reference";
    let mut start = 0;
    while start < n {
        let end = (start + STATES_PER_BLOCK).min(n);
        let Ok(grid) = Grid::list((start..end).map(|i| i as f64).collect()) else {
            unreachable!("state indices are finite and increasing")
        };
        let sweep = SweepSpec {
            grid,
            ..engine_sweep(basins)
        };
        let run = super::sweep::run_made_from(
            spec,
            &sweep,
            Part::all(end - start),
            &make,
            Some(&x0),
            &|p: &SweepPoint| on_state(start + p.index, &outcome_of(&p.result), &p.result.stats),
        )?;
        for p in &run.result.points {
            outcomes.push(outcome_of(&p.result));
            work.add(&p.result.stats);
        }
        kernel = run.kernel;
        start = end;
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
