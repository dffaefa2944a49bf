//! Distinct attractors at one parameter point, from the results of several initial states, and
//! the fraction of the initial states (the basin fraction) that reaches each.
//!
//! Each initial state's result is reduced to an [`Outcome`]: its regime, its period, its last
//! `p` Poincaré points (periodic) or the bounding box of its Poincaré cloud (not periodic), λ1
//! and the amplitude. [`cluster`] takes the outcomes in initial-state order and gives each
//! the label of the first [`Attractor`] it matches, or a new label (labels count from 0 in the
//! order of first appearance, so the same outcomes always get the same labels):
//!
//! - **periodic** (a period `p` was detected): same `p`, and the `p` points of one equal the
//!   other's up to a cyclic shift `s`:
//!   `max_j max(|y_j − y'_{(j+s) mod p}|, |ẏ_j − ẏ'_{(j+s) mod p}|) ≤ tol`, with
//!   `tol = MATCH_FACTOR · rtol · S`, `rtol` the period-detection tolerance (`tolerance` of the
//!   map or basins table), `S` the larger section size `max |coordinate|` of the two point sets.
//!   The factor allows for the residual of the transient: a trajectory whose points repeat to
//!   `rtol · S` after `p` periods is still up to `rtol · S / (1 − q)` from the cycle when it
//!   contracts by `q` per `p` periods ([`MATCH_FACTOR`] = 1000 covers `q ≤ 0.999`), while distinct
//!   coexisting cycles differ by a fraction of `S`.
//! - **not periodic** (quasi-periodic, chaotic, undecided without a period): same regime, and
//!   the bounding boxes `[y_min, y_max] × [ẏ_min, ẏ_max]` of the two Poincaré clouds overlap
//!   once each is widened by `tol` on every side. A cloud that joins an attractor widens the
//!   attractor's box to the union of both. This is deliberately simple: two distinct chaotic
//!   attractors whose boxes overlap count as one.
//! - **diverged** and **failed** states: one label for all the diverged states and one for
//!   all the failed ones.
//!
//! The basin fraction of an attractor reached by `n` of `K` states is `p = n / K`, with the
//! binomial sampling error `sqrt(p (1 − p) / K)` (of a fraction estimated from `K` states drawn
//! at random; for a regular grid of states it is the same formula, a rough guide).

use super::period::section_scale;
use crate::lyapunov::Regime;

/// The factor by which the attractor-matching tolerance exceeds the period-detection
/// tolerance (see the module docs).
pub const MATCH_FACTOR: f64 = 1000.0;

/// One initial state's result at a parameter point, reduced to what the clustering needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// The regime ([`Regime::Diverged`] / [`Regime::Failed`] for a state without a response).
    pub regime: Regime,
    /// The detected period `p >= 1` (`None`: no period, or no response).
    pub period: Option<usize>,
    /// Periodic: the last `p` Poincaré points in time order; not periodic: the last point;
    /// none without a response.
    pub points: Vec<[f64; 2]>,
    /// The bounding box `[y_min, y_max, ẏ_min, ẏ_max]` of all recorded Poincaré points (NaN
    /// without a response).
    pub bbox: [f64; 4],
    /// λ1 (NaN when not computed or without a response).
    pub lambda1: f64,
    /// `(max y − min y)/2` over the recorded window (NaN without a response).
    pub amplitude: f64,
}

impl Outcome {
    /// The outcome of a response: its regime, period, λ1, amplitude and Poincaré points.
    pub fn of_response(
        regime: Regime,
        period: Option<usize>,
        poincare: &[[f64; 2]],
        lambda1: f64,
        amplitude: f64,
    ) -> Self {
        let mut bbox = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for p in poincare {
            bbox[0] = bbox[0].min(p[0]);
            bbox[1] = bbox[1].max(p[0]);
            bbox[2] = bbox[2].min(p[1]);
            bbox[3] = bbox[3].max(p[1]);
        }
        let keep = match period {
            Some(p) => p.min(poincare.len()),
            None => poincare.len().min(1),
        };
        Self {
            regime,
            period,
            points: poincare[poincare.len() - keep..].to_vec(),
            bbox,
            lambda1,
            amplitude,
        }
    }

    /// A state without a response (`regime` is [`Regime::Diverged`] or [`Regime::Failed`]).
    pub fn failed(regime: Regime) -> Self {
        let nan = f64::NAN;
        Self {
            regime,
            period: None,
            points: Vec::new(),
            bbox: [nan; 4],
            lambda1: nan,
            amplitude: nan,
        }
    }

    fn has_response(&self) -> bool {
        !matches!(self.regime, Regime::Diverged | Regime::Failed)
    }
}

/// One distinct attractor at a parameter point.
#[derive(Debug, Clone, PartialEq)]
pub struct Attractor {
    /// Its label: 0, 1, ... in the order of first appearance among the initial states.
    pub label: usize,
    /// The regime of its first state ([`Regime::Diverged`] / [`Regime::Failed`] for the
    /// label of the states without a response).
    pub regime: Regime,
    /// Its period (`None`: not periodic, or no response).
    pub period: Option<usize>,
    /// The Poincaré points of its first state (periodic: the `p` points of the cycle; not
    /// periodic: the last point).
    pub points: Vec<[f64; 2]>,
    /// The union of its states' Poincaré bounding boxes `[y_min, y_max, ẏ_min, ẏ_max]`.
    pub bbox: [f64; 4],
    /// The index of its first initial state.
    pub first: usize,
    /// How many initial states reach it.
    pub count: usize,
    /// The mean λ1 of its states (NaN when none was computed).
    pub lambda1: f64,
    /// The amplitude of its first state.
    pub amplitude: f64,
    lambda_sum: f64,
    lambda_n: usize,
}

impl Attractor {
    /// The representative Poincaré point: of a cycle, its point of largest `y` (the same
    /// whichever phase of the cycle a state ended on; the first such point in time order on
    /// ties); otherwise the first state's last point; NaN without a response.
    pub fn representative(&self) -> [f64; 2] {
        let mut best: Option<[f64; 2]> = None;
        for &p in &self.points {
            if best.is_none_or(|b| p[0] > b[0]) {
                best = Some(p);
            }
        }
        best.unwrap_or([f64::NAN; 2])
    }

    /// The basin fraction `count / total` and its binomial sampling error
    /// `sqrt(p (1 − p) / total)`.
    pub fn fraction(&self, total: usize) -> (f64, f64) {
        basin_fraction(self.count, total)
    }

    /// Whether outcome `o` lies on this attractor (see the module docs); `rtol` is the
    /// period-detection tolerance.
    pub fn matches(&self, o: &Outcome, rtol: f64) -> bool {
        if o.regime != self.regime && !(self.period.is_some() && o.period == self.period) {
            // Periodic states match by period (their regime may differ only as periodic vs
            // undecided, which the period decides); the rest by regime.
            return false;
        }
        match (self.period, o.period) {
            (Some(p), Some(q)) => p == q && cycles_match(&self.points, &o.points, rtol),
            (None, None) => {
                if !o.has_response() {
                    // Diverged with diverged, failed with failed (the regimes are equal here).
                    return true;
                }
                let s = section_scale(&[
                    [self.bbox[0], self.bbox[2]],
                    [self.bbox[1], self.bbox[3]],
                    [o.bbox[0], o.bbox[2]],
                    [o.bbox[1], o.bbox[3]],
                ]);
                let tol = MATCH_FACTOR * rtol * s;
                boxes_overlap(&self.bbox, &o.bbox, tol)
            }
            _ => false,
        }
    }
}

/// `n / total` and `sqrt(p (1 − p) / total)` (both NaN for `total = 0`).
pub fn basin_fraction(n: usize, total: usize) -> (f64, f64) {
    if total == 0 {
        return (f64::NAN, f64::NAN);
    }
    let p = n as f64 / total as f64;
    (p, (p * (1.0 - p) / total as f64).sqrt())
}

/// Whether the cycles `a` and `b` (the same length `p`) are equal up to a cyclic shift within
/// `MATCH_FACTOR · rtol · S`.
pub fn cycles_match(a: &[[f64; 2]], b: &[[f64; 2]], rtol: f64) -> bool {
    let p = a.len();
    if p == 0 || b.len() != p {
        return false;
    }
    let s = section_scale(a).max(section_scale(b));
    if !s.is_finite() {
        return false;
    }
    let tol = MATCH_FACTOR * rtol * s;
    (0..p).any(|shift| {
        (0..p).all(|j| {
            let (u, v) = (a[j], b[(j + shift) % p]);
            (u[0] - v[0]).abs() <= tol && (u[1] - v[1]).abs() <= tol
        })
    })
}

/// Whether the boxes `[x0, x1, y0, y1]` overlap once each is widened by `tol` on every side.
fn boxes_overlap(a: &[f64; 4], b: &[f64; 4], tol: f64) -> bool {
    a[0] - tol <= b[1] + tol
        && b[0] - tol <= a[1] + tol
        && a[2] - tol <= b[3] + tol
        && b[2] - tol <= a[3] + tol
}

/// The attractors of `outcomes` (in initial-state order) and each outcome's label; `rtol` is
/// the period-detection tolerance. See the module docs.
pub fn cluster(outcomes: &[Outcome], rtol: f64) -> (Vec<Attractor>, Vec<usize>) {
    let mut attractors: Vec<Attractor> = Vec::new();
    let mut labels = Vec::with_capacity(outcomes.len());
    for (i, o) in outcomes.iter().enumerate() {
        let label = match attractors.iter().position(|a| a.matches(o, rtol)) {
            Some(k) => {
                let a = &mut attractors[k];
                a.count += 1;
                if o.has_response() {
                    a.bbox = [
                        a.bbox[0].min(o.bbox[0]),
                        a.bbox[1].max(o.bbox[1]),
                        a.bbox[2].min(o.bbox[2]),
                        a.bbox[3].max(o.bbox[3]),
                    ];
                }
                k
            }
            None => {
                attractors.push(Attractor {
                    label: attractors.len(),
                    regime: o.regime,
                    period: o.period,
                    points: o.points.clone(),
                    bbox: o.bbox,
                    first: i,
                    count: 1,
                    lambda1: f64::NAN,
                    amplitude: o.amplitude,
                    lambda_sum: 0.0,
                    lambda_n: 0,
                });
                attractors.len() - 1
            }
        };
        if o.lambda1.is_finite() {
            let a = &mut attractors[label];
            a.lambda_sum += o.lambda1;
            a.lambda_n += 1;
        }
        labels.push(label);
    }
    for a in &mut attractors {
        if a.lambda_n > 0 {
            a.lambda1 = a.lambda_sum / a.lambda_n as f64;
        }
    }
    (attractors, labels)
}

/// The initial states of a point (a map's cell, or a basins run): one state, a list, a grid of
/// `y` × `ẏ` by index, or `K` seeded random states in a box. State `i` is computed from `i`
/// alone, so the states need not be stored and any part of them can be run in any order.
#[derive(Debug, Clone, PartialEq)]
pub enum StateSet {
    /// The listed states (at least one), in order.
    List(Vec<[f64; 2]>),
    /// `y.len() · ydot.len()` states; state `i = iv · ny + iy` is `(y[iy], ydot[iv])` (row by
    /// row, the first state at both lower ends).
    Grid {
        /// The `y` values.
        y: crate::grid::Grid,
        /// The `ẏ` values.
        ydot: crate::grid::Grid,
    },
    /// `count` states uniform in the box `[y0, y1) × [ẏ0, ẏ1)`: state `i`'s coordinates are
    /// `y0 + (y1 − y0) u_{2i}`, `ẏ0 + (ẏ1 − ẏ0) u_{2i+1}`, where `u_n` is the `n`-th output
    /// of SplitMix64 ([`splitmix64_at`]) seeded with `seed`, mapped to `[0, 1)` by its top 53
    /// bits (`(x >> 11) · 2^-53`).
    Random {
        /// `[y0, y1]`.
        y: [f64; 2],
        /// `[ẏ0, ẏ1]`.
        ydot: [f64; 2],
        /// The number of states (>= 1).
        count: usize,
        /// The seed.
        seed: u64,
    },
}

impl StateSet {
    /// The number of states.
    pub fn len(&self) -> usize {
        match self {
            StateSet::List(v) => v.len(),
            StateSet::Grid { y, ydot } => y.len() * ydot.len(),
            StateSet::Random { count, .. } => *count,
        }
    }

    /// Whether there are none (never, once validated).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// State `i` (`i < len`).
    pub fn state(&self, i: usize) -> [f64; 2] {
        match self {
            StateSet::List(v) => v[i],
            StateSet::Grid { y, ydot } => [y.value(i % y.len()), ydot.value(i / y.len())],
            StateSet::Random { y, ydot, seed, .. } => {
                let u =
                    |n: u64| (splitmix64_at(*seed, n) >> 11) as f64 * (1.0 / (1u64 << 53) as f64);
                let n = 2 * i as u64;
                [
                    y[0] + (y[1] - y[0]) * u(n),
                    ydot[0] + (ydot[1] - ydot[0]) * u(n + 1),
                ]
            }
        }
    }

    /// The name in configs and `run.toml`: `list`, `grid` or `random`.
    pub fn kind(&self) -> &'static str {
        match self {
            StateSet::List(_) => "list",
            StateSet::Grid { .. } => "grid",
            StateSet::Random { .. } => "random",
        }
    }
}

/// SplitMix64's increment (the golden-ratio constant).
const SPLITMIX_GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;

/// SplitMix64's output mixer (Steele, Lea and Flood 2014; Vigna's `splitmix64.c`).
fn splitmix64_mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// Output number `n` (from 0) of SplitMix64 seeded with `seed`: the generator's state after
/// `n + 1` steps is `seed + (n + 1) γ`, so any output is computed directly.
pub fn splitmix64_at(seed: u64, n: u64) -> u64 {
    splitmix64_mix(seed.wrapping_add(n.wrapping_add(1).wrapping_mul(SPLITMIX_GAMMA)))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn periodic(cycle: &[[f64; 2]], shift: usize, noise: f64) -> Outcome {
        // Ten periods of the cycle starting at phase `shift`, perturbed by `noise`.
        let p = cycle.len();
        let pts: Vec<[f64; 2]> = (0..10 * p)
            .map(|i| {
                let c = cycle[(i + shift) % p];
                [c[0] + noise, c[1] - noise]
            })
            .collect();
        Outcome::of_response(Regime::Periodic, Some(p), &pts, -0.02, 1.0)
    }

    fn cloud(regime: Regime, y: [f64; 2], yd: [f64; 2]) -> Outcome {
        let pts = [[y[0], yd[0]], [y[1], yd[1]], [(y[0] + y[1]) / 2.0, yd[1]]];
        Outcome::of_response(regime, None, &pts, 0.1, 2.0)
    }

    const P3: [[f64; 2]; 3] = [[1.0, 0.2], [-0.5, 0.7], [0.3, -1.1]];

    #[test]
    fn a_cycle_matches_itself_at_every_phase_and_within_the_tolerance_only() {
        let rtol = 1e-6;
        // S = 1.1: the tolerance is 1000 * 1e-6 * 1.1 = 1.1e-3.
        for shift in 0..3 {
            let a = periodic(&P3, 0, 0.0);
            let b = periodic(&P3, shift, 5e-4);
            let (att, labels) = cluster(&[a, b], rtol);
            assert_eq!(labels, vec![0, 0], "shift {shift}");
            assert_eq!(att[0].count, 2);
        }
        let far = periodic(&P3, 1, 2e-3);
        let (att, labels) = cluster(&[periodic(&P3, 0, 0.0), far], rtol);
        assert_eq!(labels, vec![0, 1]);
        assert_eq!(att.len(), 2);
        // The reversed cycle is not a cyclic shift.
        let rev: Vec<[f64; 2]> = P3.iter().rev().copied().collect();
        assert!(!cycles_match(&P3, &rev, rtol));
        // Different periods never match, even on the same points.
        let p1 = Outcome::of_response(Regime::Periodic, Some(1), &[[1.0, 0.2]; 6], 0.0, 1.0);
        let p2 = Outcome::of_response(Regime::Periodic, Some(2), &[[1.0, 0.2]; 6], 0.0, 1.0);
        assert_eq!(cluster(&[p1, p2], rtol).1, vec![0, 1]);
    }

    #[test]
    fn representative_point_does_not_depend_on_the_phase() {
        for shift in 0..3 {
            let (att, _) = cluster(&[periodic(&P3, shift, 0.0)], 1e-6);
            assert_eq!(att[0].representative(), [1.0, 0.2]);
            assert_eq!(att[0].points.len(), 3);
        }
    }

    #[test]
    fn clouds_group_by_regime_and_box_overlap() {
        let rtol = 1e-6;
        let a = cloud(Regime::Chaotic, [-1.0, 1.0], [-1.0, 1.0]);
        let b = cloud(Regime::Chaotic, [0.5, 2.0], [0.0, 0.5]);
        let c = cloud(Regime::Chaotic, [3.0, 4.0], [0.0, 0.5]);
        let d = cloud(Regime::QuasiPeriodic, [-1.0, 1.0], [-1.0, 1.0]);
        // b joins a and widens its box to y in [-1, 2]; c is still apart (3 > 2 + tol).
        let (att, labels) = cluster(&[a.clone(), b, c, d], rtol);
        assert_eq!(labels, vec![0, 0, 1, 2]);
        assert_eq!(att[0].bbox, [-1.0, 2.0, -1.0, 1.0]);
        assert_eq!(att[2].regime, Regime::QuasiPeriodic);
        // Touching within the widening: a box starting 1e-3 after another's end (S = 1) is
        // within 2 * 1e-3 of it.
        let e = cloud(Regime::Chaotic, [1.001, 1.5], [0.0, 0.5]);
        assert_eq!(cluster(&[a.clone(), e], rtol).1, vec![0, 0]);
        let f = cloud(Regime::Chaotic, [1.01, 1.5], [0.0, 0.5]);
        assert_eq!(cluster(&[a, f], rtol).1, vec![0, 1]);
    }

    #[test]
    fn diverged_and_failed_states_have_their_own_labels_in_order_of_appearance() {
        let rtol = 1e-6;
        let o = [
            Outcome::failed(Regime::Diverged),
            periodic(&P3, 0, 0.0),
            Outcome::failed(Regime::Failed),
            Outcome::failed(Regime::Diverged),
            periodic(&P3, 2, 0.0),
        ];
        let (att, labels) = cluster(&o, rtol);
        assert_eq!(labels, vec![0, 1, 2, 0, 1]);
        assert_eq!(
            att.iter().map(|a| a.regime).collect::<Vec<_>>(),
            vec![Regime::Diverged, Regime::Periodic, Regime::Failed]
        );
        assert_eq!(
            att.iter().map(|a| a.first).collect::<Vec<_>>(),
            vec![0, 1, 2]
        );
        assert!(att[0].lambda1.is_nan());
        assert!(att[0].representative()[0].is_nan());
        // The mean of the members' lambda1.
        assert_eq!(att[1].lambda1, -0.02);
        // Fractions sum to 1.
        let total: f64 = att.iter().map(|a| a.fraction(o.len()).0).sum();
        assert!((total - 1.0).abs() < 1e-15);
    }

    #[test]
    fn basin_fractions_and_their_binomial_errors() {
        assert_eq!(
            basin_fraction(25, 100),
            (0.25, (0.25f64 * 0.75 / 100.0).sqrt())
        );
        assert_eq!(basin_fraction(0, 10), (0.0, 0.0));
        assert_eq!(basin_fraction(10, 10), (1.0, 0.0));
        assert!(basin_fraction(0, 0).0.is_nan());
        // The error is largest at p = 1/2: 0.5 / sqrt(K).
        assert_eq!(basin_fraction(50, 100).1, 0.05);
    }

    #[test]
    fn labels_depend_only_on_the_order_of_the_outcomes() {
        let a = periodic(&P3, 0, 0.0);
        let b = Outcome::of_response(Regime::Periodic, Some(1), &[[0.1, 0.0]; 4], -0.1, 0.1);
        let (_, l1) = cluster(&[a.clone(), b.clone(), a.clone()], 1e-6);
        let (att, l2) = cluster(&[b, a.clone(), a], 1e-6);
        assert_eq!(l1, vec![0, 1, 0]);
        assert_eq!(l2, vec![0, 1, 1]);
        assert_eq!(att[0].period, Some(1));
    }

    #[test]
    fn splitmix64_gives_the_published_outputs() {
        // rand_xoshiro's test `reference` (from Vigna's splitmix64.c).
        let want = [
            1985237415132408290u64,
            2979275885539914483,
            13511426838097143398,
            8488337342461049707,
            15141737807933549159,
        ];
        for (n, w) in want.iter().enumerate() {
            assert_eq!(splitmix64_at(1477776061723855037, n as u64), *w);
        }
        // Rosetta Code's SplitMix64 task, seed 1234567.
        let want = [
            6457827717110365317u64,
            3203168211198807973,
            9817491932198370423,
            4593380528125082431,
            16408922859458223821,
        ];
        for (n, w) in want.iter().enumerate() {
            assert_eq!(splitmix64_at(1234567, n as u64), *w);
        }
    }

    #[test]
    fn state_sets_by_index() {
        let l = StateSet::List(vec![[0.0, 0.0], [1.0, -1.0]]);
        assert_eq!((l.len(), l.state(1), l.kind()), (2, [1.0, -1.0], "list"));
        let g = StateSet::Grid {
            y: crate::grid::Grid::range(-1.0, 1.0, 3).unwrap(),
            ydot: crate::grid::Grid::range(0.0, 2.0, 2).unwrap(),
        };
        assert_eq!(g.len(), 6);
        assert_eq!(g.state(0), [-1.0, 0.0]);
        assert_eq!(g.state(4), [0.0, 2.0]);
        assert_eq!(g.state(5), [1.0, 2.0]);
        let r = StateSet::Random {
            y: [-2.0, 2.0],
            ydot: [1.0, 1.5],
            count: 1000,
            seed: 7,
        };
        let s: Vec<[f64; 2]> = (0..r.len()).map(|i| r.state(i)).collect();
        assert!(
            s.iter()
                .all(|p| (-2.0..2.0).contains(&p[0]) && (1.0..1.5).contains(&p[1]))
        );
        // Deterministic, and a different seed gives other states.
        assert_eq!(r.state(17), s[17]);
        let r2 = StateSet::Random {
            y: [-2.0, 2.0],
            ydot: [1.0, 1.5],
            count: 1000,
            seed: 8,
        };
        assert_ne!(r2.state(0), s[0]);
        // Roughly uniform: the mean of y within 4 standard errors of 0.
        let mean = s.iter().map(|p| p[0]).sum::<f64>() / 1000.0;
        assert!(
            mean.abs() < 4.0 * (16.0f64 / 12.0 / 1000.0).sqrt(),
            "{mean}"
        );
        // The first state's y from the first output.
        let u0 = (splitmix64_at(7, 0) >> 11) as f64 / (1u64 << 53) as f64;
        assert_eq!(s[0][0], -2.0 + 4.0 * u0);
    }
}
