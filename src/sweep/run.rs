//! The one ensemble driver: a batch of forced initial-value problems (the grid's parameter
//! points, by index, from an initial state) cut into fixed chunks, each chunk integrated by a
//! [`BatchSolver`], finished points streamed in grid order to a sink, failures kept as rows.
//!
//! - **Independent** points: the grid is cut into chunks of [`BatchSolver::chunk_len`]
//!   consecutive points (a property of the solver, never of the thread count); the chunks run
//!   in parallel (rayon); each chunk's models are built one by one (a point whose model cannot
//!   be built is a [`PointError::Model`] row) and the buildable ones go to the solver as one
//!   batch from `x0`.
//! - **Forward / backward** passes: a chunk of one point carried along the grid; each point
//!   starts from the previous point's final state (from `x0` again after a failed point).
//!   [`Mode::Both`] runs the two passes concurrently.
//!
//! The sink sees each pass's points in its grid order (increasing index, decreasing for a
//! backward pass) as soon as they and all points before them are done; the result holds them in
//! [`Mode::directions`] order. Every point is a pure function of (model, initial state,
//! options), so neither the chunking nor the thread count changes a bit of the result.
//!
//! Batch solvers: the SIMD kernels ([`super::kernel::Rk4Kernel`], [`super::kernel::Dp5Kernel`],
//! Eq 17 only), the reference RK4 ([`super::ReferenceRk4`]) and the reference path for any
//! [`crate::integrate::Stepper`] ([`super::StepperSolver`]: Dormand–Prince, DOP853, RK4).

use super::point::ModelError;
use super::point::{PointError, PointOptions, PointResult};
use crate::grid::Grid;
use crate::integrate::{State, Stats};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::fmt;
use std::sync::Mutex;

/// Integrates a chunk of sweep points: configuration only (a step count, a stepper factory, a
/// kernel), deterministic, and each point's result a pure function of its model, `x0` and the
/// options, whatever else is in the chunk.
pub trait BatchSolver<M>: Sync {
    /// The name `run.toml` reports: a SIMD kernel's ([`crate::sweep::simd::Kernel::name`]) or
    /// `"reference"`.
    fn kernel(&self) -> &'static str;

    /// Points per chunk in independent sweeps (fixed, at least 1).
    fn chunk_len(&self) -> usize;

    /// The points for `models`, in order, each from `x0` at `t = 0` (forcing phase 0): one
    /// result per model.
    fn solve(&self, models: &[M], x0: &State<2>, opts: &PointOptions) -> Vec<PointResult>;

    /// The points for `models`, model `i` from `x0[i]` (one state per model): what
    /// [`BatchSolver::solve`] gives each model from its own state. By default one call per run
    /// of equal states; the SIMD kernels fill their lanes with the different states at once.
    fn solve_each(&self, models: &[M], x0: &[State<2>], opts: &PointOptions) -> Vec<PointResult> {
        let mut out = Vec::with_capacity(models.len());
        let mut i = 0;
        while i < models.len().min(x0.len()) {
            let j = (i..models.len().min(x0.len()))
                .find(|&j| x0[j] != x0[i])
                .unwrap_or(models.len().min(x0.len()));
            out.extend(self.solve(&models[i..j], &x0[i], opts));
            i = j;
        }
        out
    }

    /// One point (a chunk of one).
    fn solve_point(&self, model: &M, x0: &State<2>, opts: &PointOptions) -> PointResult {
        self.solve(std::slice::from_ref(model), x0, opts)
            .pop()
            .unwrap_or_default()
    }
}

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

/// Hands the points of one pass to the sink in pass order: chunks may finish in any order; a
/// chunk's points are released once every earlier chunk's are.
struct Ordered<'a, CB: ?Sized> {
    sink: &'a CB,
    state: Mutex<Released>,
}

/// The next chunk to release, the finished chunks waiting for it, and the released points.
#[derive(Default)]
struct Released {
    next: usize,
    pending: BTreeMap<usize, Vec<SweepPoint>>,
    out: Vec<SweepPoint>,
}

impl<'a, CB: Fn(&SweepPoint) + Sync + ?Sized> Ordered<'a, CB> {
    fn new(sink: &'a CB, n: usize) -> Self {
        Self {
            sink,
            state: Mutex::new(Released {
                out: Vec::with_capacity(n),
                ..Released::default()
            }),
        }
    }

    /// Chunk number `k` (counted from 0 in pass order) is done.
    fn done(&self, k: usize, points: Vec<SweepPoint>) {
        let mut g = self.state.lock().unwrap_or_else(|e| e.into_inner());
        let r = &mut *g;
        r.pending.insert(k, points);
        while let Some(chunk) = r.pending.remove(&r.next) {
            for p in &chunk {
                (self.sink)(p);
            }
            r.out.extend(chunk);
            r.next += 1;
        }
    }

    fn into_points(self) -> Vec<SweepPoint> {
        let r = self.state.into_inner().unwrap_or_else(|e| e.into_inner());
        debug_assert!(r.pending.is_empty(), "every chunk was released");
        r.out
    }
}

/// The independent points `range`: models built one by one, the buildable ones solved as one
/// batch.
fn independent_chunk<M, MF, XF, P>(
    grid: &Grid,
    range: Vec<usize>,
    make: &MF,
    start: Start<'_, XF>,
    solver: &P,
    opts: &SweepOptions,
) -> Vec<SweepPoint>
where
    MF: Fn(f64) -> Result<M, ModelError> + Sync + ?Sized,
    XF: Fn(f64) -> State<2> + Sync + ?Sized,
    P: BatchSolver<M>,
{
    let x0_of = |i: usize| match start {
        Start::Same => opts.x0,
        Start::Each(f) => f(grid.value(i)),
    };
    let mut models = Vec::with_capacity(range.len());
    let mut starts = Vec::with_capacity(range.len());
    let mut built = Vec::with_capacity(range.len());
    for &i in &range {
        match make(grid.value(i)) {
            Ok(m) => {
                models.push(m);
                starts.push(x0_of(i));
                built.push(Ok(()));
            }
            Err(e) => built.push(Err(e)),
        }
    }
    let mut solved = if models.is_empty() {
        Vec::new()
    } else {
        match start {
            Start::Same => solver.solve(&models, &opts.x0, &opts.point),
            Start::Each(_) => solver.solve_each(&models, &starts, &opts.point),
        }
    }
    .into_iter();
    range
        .into_iter()
        .zip(built)
        .map(|(i, b)| SweepPoint {
            index: i,
            param: grid.value(i),
            direction: Direction::Independent,
            x0: x0_of(i),
            result: match b {
                Ok(()) => solved.next().unwrap_or_default(),
                Err(e) => PointResult::failed(PointError::Model(e)),
            },
        })
        .collect()
}

/// A continuation pass over `order` (grid indices): a chunk of one point carried along the
/// grid, each point from the previous point's final state; a failed point is followed by a
/// restart from `opts.x0`. Points in `done` are not recomputed; the pass continues from them.
#[allow(clippy::too_many_arguments)]
fn follow<M, MF, P, CB>(
    grid: &Grid,
    order: impl Iterator<Item = usize>,
    direction: Direction,
    make: &MF,
    solver: &P,
    opts: &SweepOptions,
    sink: &CB,
    done: &Done,
) -> Vec<SweepPoint>
where
    MF: Fn(f64) -> Result<M, ModelError> + Sync + ?Sized,
    P: BatchSolver<M>,
    CB: Fn(&SweepPoint) + Sync + ?Sized,
{
    let out = Ordered::new(sink, grid.len());
    let mut x = opts.x0;
    for (k, i) in order.enumerate() {
        if let Some(p) = done.get(&(direction, i)) {
            // Computed by an earlier run: the pass goes on from its final state.
            x = match &p.result.outcome {
                Ok(r) => r.final_state,
                Err(_) => opts.x0,
            };
            out.done(k, Vec::new());
            continue;
        }
        let param = grid.value(i);
        let result = match make(param) {
            Ok(m) => solver.solve_point(&m, &x, &opts.point),
            Err(e) => PointResult::failed(PointError::Model(e)),
        };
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
        out.done(k, vec![p]);
        x = next;
    }
    out.into_points()
}

/// Where the independent points of a sweep start: all from `opts.x0`, or each from its own
/// state, a function of the grid value.
enum Start<'a, XF: ?Sized> {
    Same,
    Each(&'a XF),
}

impl<XF: ?Sized> Clone for Start<'_, XF> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<XF: ?Sized> Copy for Start<'_, XF> {}

/// Points computed earlier (by pass and grid index), which [`run_part`] does not recompute.
type Done = BTreeMap<(Direction, usize), SweepPoint>;

/// The part of a sweep that [`run_part`] computes: the grid indices `range` (a shard), less the
/// points already `done` (an interrupted run being resumed).
#[derive(Debug, Clone, Default)]
pub struct Part {
    /// Grid indices of this part (`0..grid.len()` for the whole sweep).
    pub range: std::ops::Range<usize>,
    /// Points computed earlier, returned as they are and not given to the sink again. Points
    /// outside `range` or of a pass the mode does not run are ignored.
    pub done: Vec<SweepPoint>,
}

impl Part {
    /// The whole grid of `n` points, nothing done.
    pub fn all(n: usize) -> Self {
        Self {
            range: 0..n,
            done: Vec::new(),
        }
    }
}

/// Runs a sweep over `grid`: for each value `v`, the model `make(v)` is integrated by `solver`
/// with `opts.point`; `on_point` sees every point, in its pass's grid order, as soon as it and
/// the points before it are done (use it for progress and partial files; it is called from the
/// worker threads, one call at a time per pass).
///
/// A point whose model cannot be built, or whose integration fails or diverges, is a result
/// with that error and the sweep goes on. See the module documentation for the chunking and
/// the determinism.
pub fn run<M, MF, P, CB>(
    grid: &Grid,
    make: &MF,
    solver: &P,
    opts: &SweepOptions,
    on_point: &CB,
) -> SweepResult
where
    MF: Fn(f64) -> Result<M, ModelError> + Sync + ?Sized,
    P: BatchSolver<M>,
    CB: Fn(&SweepPoint) + Sync + ?Sized,
{
    run_part(grid, Part::all(grid.len()), make, solver, opts, on_point)
}

/// [`run`] over a part of the grid: the indices `part.range`, without recomputing
/// `part.done`. The result holds the part's points (done and new) in the order of [`run`];
/// `on_point` sees the new ones only. Independent chunks stay aligned to the whole grid's
/// (`k * chunk_len`), and a forward or backward pass continues from a done point's final state
/// exactly as from a computed one, so a resumed run gives the same points as the whole sweep,
/// and so does a part of an independent sweep (a pass over a part starts from `opts.x0` at
/// the part's first point).
pub fn run_part<M, MF, P, CB>(
    grid: &Grid,
    part: Part,
    make: &MF,
    solver: &P,
    opts: &SweepOptions,
    on_point: &CB,
) -> SweepResult
where
    MF: Fn(f64) -> Result<M, ModelError> + Sync + ?Sized,
    P: BatchSolver<M>,
    CB: Fn(&SweepPoint) + Sync + ?Sized,
{
    run_part_with(
        grid,
        part,
        make,
        Start::<fn(f64) -> State<2>>::Same,
        solver,
        opts,
        on_point,
    )
}

/// [`run_part`] of an independent sweep whose point at grid value `v` starts from `x0(v)`
/// instead of `opts.x0` (the states of a basin grid at one parameter point, numbered by the
/// grid): the batch solvers get each chunk's points with their own states
/// ([`BatchSolver::solve_each`]), so the SIMD kernels fill their lanes with different states.
/// Each point is what [`run_part`] gives it with `opts.x0 = x0(v)`, bit for bit. `opts.mode`
/// must be [`Mode::Independent`] (the continuation passes carry their state along the grid;
/// other modes run as [`run_part`] does).
pub fn run_part_from<M, MF, XF, P, CB>(
    grid: &Grid,
    part: Part,
    make: &MF,
    x0: &XF,
    solver: &P,
    opts: &SweepOptions,
    on_point: &CB,
) -> SweepResult
where
    MF: Fn(f64) -> Result<M, ModelError> + Sync + ?Sized,
    XF: Fn(f64) -> State<2> + Sync + ?Sized,
    P: BatchSolver<M>,
    CB: Fn(&SweepPoint) + Sync + ?Sized,
{
    run_part_with(grid, part, make, Start::Each(x0), solver, opts, on_point)
}

fn run_part_with<M, MF, XF, P, CB>(
    grid: &Grid,
    part: Part,
    make: &MF,
    start: Start<'_, XF>,
    solver: &P,
    opts: &SweepOptions,
    on_point: &CB,
) -> SweepResult
where
    MF: Fn(f64) -> Result<M, ModelError> + Sync + ?Sized,
    XF: Fn(f64) -> State<2> + Sync + ?Sized,
    P: BatchSolver<M>,
    CB: Fn(&SweepPoint) + Sync + ?Sized,
{
    let n = grid.len();
    let (lo, hi) = (part.range.start.min(n), part.range.end.min(n));
    let dirs = opts.mode.directions();
    let done: Done = part
        .done
        .into_iter()
        .filter(|p| (lo..hi).contains(&p.index) && dirs.contains(&p.direction))
        .map(|p| ((p.direction, p.index), p))
        .collect();
    let forward = || {
        follow(
            grid,
            lo..hi,
            Direction::Forward,
            make,
            solver,
            opts,
            on_point,
            &done,
        )
    };
    let backward = || {
        follow(
            grid,
            (lo..hi).rev(),
            Direction::Backward,
            make,
            solver,
            opts,
            on_point,
            &done,
        )
    };
    let mut points = match opts.mode {
        Mode::Independent => {
            let c = solver.chunk_len().max(1);
            let out = Ordered::new(on_point, hi - lo);
            let (k0, k1) = (lo / c, hi.div_ceil(c));
            (k0..k1).into_par_iter().for_each(|k| {
                let todo: Vec<usize> = ((k * c).max(lo)..((k + 1) * c).min(hi))
                    .filter(|i| !done.contains_key(&(Direction::Independent, *i)))
                    .collect();
                let pts = if todo.is_empty() {
                    Vec::new()
                } else {
                    independent_chunk(grid, todo, make, start, solver, opts)
                };
                out.done(k - k0, pts);
            });
            out.into_points()
        }
        Mode::Forward => forward(),
        Mode::Backward => backward(),
        Mode::Both => {
            let (mut f, mut b) = rayon::join(forward, backward);
            f.append(&mut b);
            f
        }
    };
    points.extend(done.into_values());
    // Pass order (Direction's order is Mode::directions'), then increasing index.
    points.sort_by_key(|p| (p.direction, p.index));
    SweepResult {
        mode: opts.mode,
        points,
    }
}
