//! The sweep driver: independent points in parallel, or forward/backward continuation.

use super::grid::Grid;
use super::point::{PointError, PointOptions, PointResult, PointSolver};
use crate::integrate::{State, Stats};
use rayon::prelude::*;
use std::fmt;

/// How the points of a sweep are started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mode {
    /// Every point from the same initial state, all points in parallel (rayon).
    Independent,
    /// Increasing parameter; each point starts from the final state of the previous one.
    Forward,
    /// Decreasing parameter; each point starts from the final state of the previous one.
    Backward,
    /// Forward and backward, run concurrently.
    Both,
}

impl Mode {
    /// The name used in configs.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Independent => "independent",
            Mode::Forward => "forward",
            Mode::Backward => "backward",
            Mode::Both => "both",
        }
    }

    /// The directions this mode runs, in output order.
    pub fn directions(self) -> &'static [Direction] {
        match self {
            Mode::Independent => &[Direction::Independent],
            Mode::Forward => &[Direction::Forward],
            Mode::Backward => &[Direction::Backward],
            Mode::Both => &[Direction::Forward, Direction::Backward],
        }
    }
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Which pass a point belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Direction {
    /// From the initial state.
    Independent,
    /// Continued from the next lower grid value.
    Forward,
    /// Continued from the next higher grid value.
    Backward,
}

impl Direction {
    /// The name written to CSV files.
    pub fn name(self) -> &'static str {
        match self {
            Direction::Independent => "independent",
            Direction::Forward => "forward",
            Direction::Backward => "backward",
        }
    }
}

impl fmt::Display for Direction {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Options of a sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SweepOptions {
    /// How points are started. Default [`Mode::Independent`].
    pub mode: Mode,
    /// The initial state `[y, y']` at `t = 0` (of every point in independent mode, of the first
    /// point of each pass otherwise, and after a failed point). Default rest, `[0, 0]`.
    pub x0: State<2>,
    /// What each point integrates and records.
    pub point: PointOptions,
}

impl Default for SweepOptions {
    fn default() -> Self {
        Self {
            mode: Mode::Independent,
            x0: State::<2>::zeros(),
            point: PointOptions::default(),
        }
    }
}

/// One computed point.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepPoint {
    /// Index in the grid (increasing parameter).
    pub index: usize,
    /// The parameter value.
    pub param: f64,
    /// The pass.
    pub direction: Direction,
    /// The state it started from.
    pub x0: State<2>,
    /// The result.
    pub result: PointResult,
}

/// All points of a sweep, ordered by pass ([`Mode::directions`]) and, within a pass, by grid
/// index, whatever the number of threads.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepResult {
    /// The mode that was run.
    pub mode: Mode,
    /// The points.
    pub points: Vec<SweepPoint>,
}

impl SweepResult {
    /// The work of all points.
    pub fn totals(&self) -> Stats {
        let mut s = Stats::default();
        for p in &self.points {
            s.add(&p.result.stats);
        }
        s
    }

    /// The number of points without a response.
    pub fn failures(&self) -> usize {
        self.points
            .iter()
            .filter(|p| p.result.outcome.is_err())
            .count()
    }

    /// The points of one pass, in grid order.
    pub fn pass(&self, d: Direction) -> impl Iterator<Item = &SweepPoint> {
        self.points.iter().filter(move |p| p.direction == d)
    }
}

fn one_point<M, MF, P>(
    make: &MF,
    solver: &P,
    param: f64,
    x0: &State<2>,
    opts: &PointOptions,
) -> PointResult
where
    MF: Fn(f64) -> Result<M, String> + Sync,
    P: PointSolver<M>,
{
    match make(param) {
        Ok(m) => solver.solve(&m, x0, opts),
        Err(e) => PointResult::failed(PointError::Model(e)),
    }
}

/// The independent points `range`: models built one by one, the buildable ones solved as one
/// batch.
fn independent_batch<M, MF, P, CB>(
    grid: &Grid,
    range: std::ops::Range<usize>,
    make: &MF,
    solver: &P,
    opts: &SweepOptions,
    on_point: &CB,
) -> Vec<SweepPoint>
where
    MF: Fn(f64) -> Result<M, String> + Sync,
    P: PointSolver<M>,
    CB: Fn(&SweepPoint) + Sync,
{
    let mut models = Vec::with_capacity(range.len());
    let mut built = Vec::with_capacity(range.len());
    for i in range.clone() {
        match make(grid.value(i)) {
            Ok(m) => {
                models.push(m);
                built.push(Ok(()));
            }
            Err(e) => built.push(Err(e)),
        }
    }
    let mut solved = solver
        .solve_batch(&models, &opts.x0, &opts.point)
        .into_iter();
    range
        .zip(built)
        .map(|(i, b)| {
            let result = match b {
                Ok(()) => solved
                    .next()
                    .expect("solve_batch returns one result per model"),
                Err(e) => PointResult::failed(PointError::Model(e)),
            };
            let p = SweepPoint {
                index: i,
                param: grid.value(i),
                direction: Direction::Independent,
                x0: opts.x0,
                result,
            };
            on_point(&p);
            p
        })
        .collect()
}

/// A continuation pass over `order` (grid indices): each point starts from the previous
/// point's final state; a failed point is followed by a restart from `opts.x0`.
fn follow<M, MF, P, CB>(
    grid: &Grid,
    order: impl Iterator<Item = usize>,
    direction: Direction,
    make: &MF,
    solver: &P,
    opts: &SweepOptions,
    on_point: &CB,
) -> Vec<SweepPoint>
where
    MF: Fn(f64) -> Result<M, String> + Sync,
    P: PointSolver<M>,
    CB: Fn(&SweepPoint) + Sync,
{
    let mut out = Vec::with_capacity(grid.len());
    let mut x = opts.x0;
    for i in order {
        let param = grid.value(i);
        let result = one_point(make, solver, param, &x, &opts.point);
        let next = match &result.outcome {
            Ok(r) => r.final_state,
            Err(_) => opts.x0,
        };
        let p = SweepPoint {
            index: i,
            param,
            direction,
            x0: x,
            result,
        };
        on_point(&p);
        out.push(p);
        x = next;
    }
    out
}

/// Runs a sweep over `grid`: for each value `v`, the model `make(v)` is integrated by `solver`
/// with `opts.point`; `on_point` sees every point as soon as it is done (from the worker
/// thread; use it for progress and partial files).
///
/// Independent points run in parallel on the current rayon pool; a forward or backward pass is
/// sequential, and [`Mode::Both`] runs the two passes concurrently (`rayon::join`). A point
/// whose model cannot be built, or whose integration fails or diverges, is a result with that
/// error and the sweep goes on. Each point is a pure function of its model, initial state and
/// options, and the result is in a fixed order, so it does not depend on the thread count.
pub fn run<M, MF, P, CB>(
    grid: &Grid,
    make: &MF,
    solver: &P,
    opts: &SweepOptions,
    on_point: &CB,
) -> SweepResult
where
    MF: Fn(f64) -> Result<M, String> + Sync,
    P: PointSolver<M>,
    CB: Fn(&SweepPoint) + Sync,
{
    let n = grid.len();
    let points = match opts.mode {
        Mode::Independent => {
            // Fixed batches of consecutive grid points (the solver's preferred size), so that
            // the grouping, like everything else, is independent of the thread count.
            let b = solver.batch().max(1);
            let starts: Vec<usize> = (0..n).step_by(b).collect();
            let chunks: Vec<Vec<SweepPoint>> = starts
                .par_iter()
                .map(|&i0| {
                    independent_batch(grid, i0..(i0 + b).min(n), make, solver, opts, on_point)
                })
                .collect();
            chunks.into_iter().flatten().collect()
        }
        Mode::Forward => follow(grid, 0..n, Direction::Forward, make, solver, opts, on_point),
        Mode::Backward => {
            let mut v = follow(
                grid,
                (0..n).rev(),
                Direction::Backward,
                make,
                solver,
                opts,
                on_point,
            );
            v.reverse();
            v
        }
        Mode::Both => {
            let (mut f, mut b) = rayon::join(
                || follow(grid, 0..n, Direction::Forward, make, solver, opts, on_point),
                || {
                    follow(
                        grid,
                        (0..n).rev(),
                        Direction::Backward,
                        make,
                        solver,
                        opts,
                        on_point,
                    )
                },
            );
            b.reverse();
            f.append(&mut b);
            f
        }
    };
    SweepResult {
        mode: opts.mode,
        points,
    }
}
