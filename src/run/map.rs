//! A two-parameter map from a validated run config: the cells run on the sweep's engine
//! (`run::sweep::run_made`: the SIMD kernels when the method allows, the Lyapunov observer
//! when `[lyapunov]` asks for it) with a grid of cell indices, in blocks of
//! [`MAP_BLOCK_CELLS`], once per initial state. Each (cell, state) result is reduced at once
//! to its [`Outcome`] (at most `p_max` Poincaré points and a bounding box), so a map's memory
//! does not grow with the recorded periods; each cell becomes a [`MapCell`] (its first state's
//! results and its attractor count) and its distinct attractors.
//!
//! Cell `i` is at `(x[i % nx], y[i / nx])` ([`MapSpec::cell`]); its model is the run's model
//! with the two axis parameters set: the ship's chain inputs (kp, kd, wave amplitude or height)
//! first, through the parameter chain, then Eq 17's coefficients (Ω, F, γ, α1, α2, Δ) as a 1-D
//! sweep sets them, so that a row of the map is bit for bit the 1-D sweep over x at that y.

use crate::analysis::attractors::{Outcome, cluster};
use crate::config::map::MAP_BLOCK_CELLS;
use crate::config::{MapSpec, RunSpec, SweepSpec};
use crate::integrate::IntegrationError;
use crate::models::{Duffing, DuffingParams};
use crate::output::basins::{AttractorRow, outcome_of};
use crate::output::map::{CellAttractor, MapCell, MapEntry};
use crate::ship::{Autopilot, Chain};
use crate::sweep::ModelError;
use crate::sweep::{FamilyError, Grid, Mode, Part, ShipBase, SweepParameter, SweepPoint};
use std::sync::Mutex;

/// A map's cells (in cell order), their attractors and the kernel that ran.
#[derive(Debug, Clone, PartialEq)]
pub struct MapRun {
    /// One per cell, in cell order: the first initial state's results, the attractor count,
    /// and the work of all its states.
    pub cells: Vec<MapCell>,
    /// The distinct attractors of every cell, in cell order, then label order.
    pub attractors: Vec<CellAttractor>,
    /// The kernel that ran ([`super::ConfigRun::kernel`]).
    pub kernel: &'static str,
}

/// The models of a map's cells.
#[derive(Debug, Clone)]
pub struct CellModels {
    x: SweepParameter,
    y: SweepParameter,
    base: DuffingParams,
    omega: Option<f64>,
    ship: Option<ShipBase>,
}

impl CellModels {
    /// The models of `map` over the run config `run`.
    pub fn new(run: &RunSpec, map: &MapSpec) -> Self {
        Self {
            x: map.x.parameter,
            y: map.y.parameter,
            base: run.model.duffing(),
            omega: map.omega,
            ship: crate::config::sweep::ship_base(run),
        }
    }

    /// Eq 17 at `x`, `y` (see the module docs for the order).
    pub fn model(&self, x: f64, y: f64) -> Result<Duffing, ModelError> {
        use SweepParameter as P;
        let axes = [(self.x, x), (self.y, y)];
        let mut p = self.base;
        if axes.iter().any(|(q, _)| !q.is_eq17()) {
            let first = axes.iter().find(|(q, _)| !q.is_eq17()).map(|a| a.0);
            let s = self
                .ship
                .as_ref()
                .ok_or(FamilyError::NotShipDerived(first.unwrap_or(P::Kp)))?;
            let (mut autopilot, mut f, mut rebuild) = (s.autopilot, s.f, None);
            for &(q, v) in &axes {
                match q {
                    P::Kp => {
                        autopilot = Autopilot { kp: v, ..autopilot };
                        rebuild = rebuild.or(Some((q, v)));
                    }
                    P::Kd => {
                        autopilot = Autopilot { kd: v, ..autopilot };
                        rebuild = rebuild.or(Some((q, v)));
                    }
                    P::WaveAmplitude => f = v,
                    P::WaveHeight => f = v / 2.0,
                    _ => {}
                }
            }
            let chain = match rebuild {
                None => s.chain,
                Some((parameter, value)) => Chain::new(&s.ship, &autopilot, &s.curve, &s.options)
                    .map_err(|source| FamilyError::Chain {
                    parameter,
                    value,
                    source,
                })?,
            };
            p = chain.duffing_params(f);
        }
        // Ω is overwritten below when it is an axis.
        let mut omega = self.omega.unwrap_or(f64::NAN);
        for &(q, v) in &axes {
            if q.is_eq17() {
                let m = q.apply(p, omega, v)?;
                (p, omega) = (m.p, m.omega);
            }
        }
        if !(omega.is_finite() && omega > 0.0) {
            return Err(FamilyError::NoOmega.into());
        }
        Ok(Duffing::new(p, omega))
    }
}

/// The sweep the engine runs for a block of `map`'s cells (`grid`: their indices).
fn engine_sweep(map: &MapSpec, grid: Grid) -> SweepSpec {
    SweepSpec {
        parameter: map.x.parameter,
        grid,
        mode: Mode::Independent,
        point: map.point,
        omega: map.omega,
        kernel: map.kernel,
    }
}

/// The kernel a map of `spec` runs on, known before it runs (a resumed run or a shard must use
/// the same one).
pub fn map_kernel_name(spec: &RunSpec, map: &MapSpec) -> &'static str {
    let Ok(grid) = Grid::list(vec![0.0]) else {
        unreachable!("one finite value is a grid")
    };
    super::sweep::kernel_name(spec, &engine_sweep(map, grid))
}

/// Runs every cell of `map` from each of its initial states over the run config `spec`;
/// `on_cell(i, cell)` sees each cell once all its states are done, and `on_run()` is called
/// once per finished (cell, state) pair (progress). See [`run_map_cells`].
pub fn run_map<CB, PB>(
    spec: &RunSpec,
    map: &MapSpec,
    on_cell: &CB,
    on_run: &PB,
) -> Result<MapRun, IntegrationError>
where
    CB: Fn(usize, &MapCell) + Sync,
    PB: Fn() + Sync,
{
    let all: Vec<usize> = (0..map.cells()).collect();
    let mut entries = Vec::with_capacity(all.len());
    let kernel = run_map_cells(
        spec,
        map,
        &all,
        &|e: &MapEntry| on_cell(e.index, &e.cell),
        on_run,
        &mut |block| entries.extend(block),
    )?;
    let attractors = entries.iter().flat_map(MapEntry::rows).collect();
    Ok(MapRun {
        cells: entries.into_iter().map(|e| e.cell).collect(),
        attractors,
        kernel,
    })
}

/// Runs the cells `cells` (increasing indices) of `map` from each of its initial states over
/// the run config `spec`, and returns the kernel that ran. `on_cell` sees each cell once all
/// its states are done (the unit a resumable run journals; from the worker threads, in any
/// order), `on_run()` is called once per finished (cell, state) pair (progress), and
/// `on_block` gets each block's entries in cell order, block after block (so that a caller
/// can write them in order and keep none: [`crate::output::map::MapSink`]).
///
/// The cells go in blocks of [`MAP_BLOCK_CELLS`]; within a block, state `k` runs over every
/// cell of the block as one call of the sweep engine (so the SIMD lanes are filled with cells),
/// for `k = 0, 1, ...`; each (cell, state) result is reduced to its [`Outcome`] at once and the
/// cell's outcomes are clustered into attractors ([`cluster`]) when its last state is done. A
/// cell's result is a function of the cell alone (not of the cells beside it in the lanes), so
/// a resumed run that computes only the missing cells gives the bits of the whole run.
pub fn run_map_cells<CB, PB, BB>(
    spec: &RunSpec,
    map: &MapSpec,
    cells: &[usize],
    on_cell: &CB,
    on_run: &PB,
    on_block: &mut BB,
) -> Result<&'static str, IntegrationError>
where
    CB: Fn(&MapEntry) + Sync,
    PB: Fn() + Sync,
    BB: FnMut(Vec<MapEntry>),
{
    let models = CellModels::new(spec, map);
    let k_states = map.states.len();
    let rtol = map.point.period.rtol;
    let mut kernel = "reference";
    for chunk in cells.chunks(MAP_BLOCK_CELLS) {
        // Indices up to 2^53 are exact as f64.
        let Ok(grid) = Grid::list(chunk.iter().map(|&i| i as f64).collect()) else {
            unreachable!("cell indices are finite and increasing")
        };
        let make = |v: f64| {
            let (x, y) = map.cell_values(v as usize);
            models.model(x, y)
        };
        let sweep = engine_sweep(map, grid);
        // Per cell of the block: its first state's cell and the outcomes so far.
        let block: Mutex<Vec<(Option<MapCell>, Vec<Outcome>)>> = Mutex::new(
            chunk
                .iter()
                .map(|_| (None, Vec::with_capacity(k_states)))
                .collect(),
        );
        let done = Mutex::new(Vec::with_capacity(chunk.len()));
        for k in 0..k_states {
            let spec_k = RunSpec {
                initial: map.states.state(k),
                ..spec.clone()
            };
            let last = k + 1 == k_states;
            let run = super::sweep::run_made(
                &spec_k,
                &sweep,
                Part::all(sweep.grid.len()),
                &make,
                &|p: &SweepPoint| {
                    let i = p.param as usize;
                    let mut b = block.lock().unwrap_or_else(|e| e.into_inner());
                    let slot = &mut b[p.index];
                    if k == 0 {
                        let (x, y) = map.cell_values(i);
                        slot.0 = Some(MapCell::of(x, y, &p.result).in_band(map.band(i)));
                    } else if let Some(c) = slot.0.as_mut() {
                        c.stats.add(&p.result.stats);
                    }
                    slot.1.push(outcome_of(&p.result));
                    if last {
                        let outcomes = std::mem::take(&mut slot.1);
                        let mut cell = slot.0.take().unwrap_or_else(|| {
                            unreachable!("the first state of every cell ran first")
                        });
                        drop(b);
                        let (att, _) = cluster(&outcomes, rtol);
                        cell.attractors = att.len();
                        let entry = MapEntry {
                            index: i,
                            cell,
                            attractors: att.iter().map(|a| AttractorRow::of(a, k_states)).collect(),
                        };
                        on_cell(&entry);
                        done.lock().unwrap_or_else(|e| e.into_inner()).push(entry);
                    }
                    on_run();
                },
            )?;
            kernel = run.kernel;
        }
        let mut block_entries = done.into_inner().unwrap_or_else(|e| e.into_inner());
        block_entries.sort_by_key(|e| e.index);
        on_block(block_entries);
    }
    Ok(kernel)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ship::{ChainOptions, ManeuveringCurve, PdLaw};
    use crate::sweep::Family;

    fn ship_models(x: SweepParameter, y: SweepParameter) -> (CellModels, ShipBase) {
        let ship = crate::abkowitz::presets::container_paper();
        let autopilot = Autopilot {
            kp: 1.9,
            kd: 0.1986,
            law: PdLaw::Paper,
        };
        let (curve, options) = (ManeuveringCurve::PAPER, ChainOptions::default());
        let chain = Chain::new(&ship, &autopilot, &curve, &options).unwrap();
        let base = ShipBase {
            ship,
            autopilot,
            curve,
            options,
            chain,
            f: 0.5,
        };
        let m = CellModels {
            x,
            y,
            base: chain.duffing_params(0.5),
            omega: Some(0.9),
            ship: Some(base.clone()),
        };
        (m, base)
    }

    #[test]
    fn chain_inputs_then_eq17_coefficients() {
        use SweepParameter as P;
        // kp x kd: the chain at both gains.
        let (m, b) = ship_models(P::Kp, P::Kd);
        let ap = Autopilot {
            kp: 2.5,
            kd: 0.3,
            ..b.autopilot
        };
        let want = Chain::new(&b.ship, &ap, &b.curve, &b.options)
            .unwrap()
            .duffing_params(0.5);
        assert_eq!(m.model(2.5, 0.3).unwrap(), Duffing::new(want, 0.9));
        // Omega x kd: the 1-D kd family at that Omega, bit for bit.
        let (m, b) = ship_models(P::Omega, P::Kd);
        let fam = Family::new(P::Kd, b.chain.duffing_params(0.5), Some(1.3), Some(b));
        assert_eq!(m.model(1.3, 0.3).unwrap(), fam.model(0.3).unwrap());
        // wave_height x kp: f = H/2 on the chain at kp.
        let (m, b) = ship_models(P::WaveHeight, P::Kp);
        let fam = Family::new(
            P::Kp,
            b.chain.duffing_params(1.5),
            Some(0.9),
            Some(b.clone()),
        );
        let fam_f = Family::new(
            P::Kp,
            b.chain.duffing_params(0.5),
            Some(0.9),
            Some(ShipBase { f: 1.5, ..b }),
        );
        assert_eq!(m.model(3.0, 2.2).unwrap(), fam_f.model(2.2).unwrap());
        assert_ne!(m.model(3.0, 2.2).unwrap(), fam.model(1.9).unwrap());
        // Without a ship, a chain input is a model error of the cell, not a panic.
        let (mut m, _) = ship_models(P::Omega, P::Kp);
        m.ship = None;
        assert!(
            m.model(1.0, 2.0)
                .unwrap_err()
                .to_string()
                .contains("ship-derived")
        );
    }
}
