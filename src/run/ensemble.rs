//! A Monte Carlo ensemble from a validated run config with `[monte_carlo]`: every member is
//! one point of the ensemble driver's grid ([`crate::sweep::run`], grid of member indices,
//! independent mode, chunks of one member, rayon), integrated on the scalar path of
//! `simulate` ([`super::simulate::run`]: the same model, stepper and uniform sampler as
//! `yawdyn simulate` under the member's sea), reduced to the statistics of
//! [`crate::waves::stats`] as it finishes and streamed in member order; then each value's
//! members are summarised ([`ValueRow`]).
//!
//! Member `i` is value `i / K`, member `k = i % K` ([`EnsembleSpec::member`]); its sea is the
//! config's with its value of Hs or Tp and the seed `member_seed(seed, k)`
//! ([`EnsembleSpec::member_sea`]). A member is a pure function of its index, so the rows do
//! not depend on the thread count. The sweep's [`crate::sweep::StepperSolver`] records
//! Poincaré points and located extrema, not the uniform samples the statistics read, so the
//! batch solver here ([`MemberSolver`]) runs `simulate`'s integration for each member (also
//! what makes a member bit for bit the `simulate` run of its sea).

use super::simulate::{self, SimulateError};
use crate::analysis::period::Periodicity;
use crate::config::ensemble::Variable;
use crate::config::{EnsembleSpec, RunSpec, SeaRun};
use crate::integrate::State;
use crate::output::ensemble::{MemberRow, MemberStats, ValueRow};
use crate::sweep::ModelError;
use crate::sweep::{
    BatchSolver, Grid, Mode, PointError, PointOptions, PointResult, Response, SweepOptions,
    SweepPoint,
};
use crate::waves::response_stats;
use std::sync::OnceLock;

/// One member: its index and the run config under its sea.
#[derive(Debug, Clone)]
pub struct Member {
    index: usize,
    spec: RunSpec,
}

/// The batch solver of an ensemble: each member's `simulate` integration, reduced to its
/// statistics (kept in `slots[index]`, read back as the driver releases the member) and a
/// [`PointResult`] (work, status, reason; the response without Poincaré points).
pub struct MemberSolver<'a> {
    ensemble: &'a EnsembleSpec,
    slots: &'a [OnceLock<MemberStats>],
}

impl BatchSolver<Member> for MemberSolver<'_> {
    fn kernel(&self) -> &'static str {
        "reference"
    }

    fn chunk_len(&self) -> usize {
        1
    }

    fn solve(&self, models: &[Member], _x0: &State<2>, _opts: &PointOptions) -> Vec<PointResult> {
        models.iter().map(|m| self.member(m)).collect()
    }
}

impl MemberSolver<'_> {
    fn member(&self, m: &Member) -> PointResult {
        let Some(sea) = m.spec.sea.as_deref() else {
            return PointResult::failed(ModelError::Message("the member has no sea".into()).into());
        };
        let omega = sea.reference_omega;
        let sim = match simulate::run(&m.spec, omega) {
            Ok(s) => s,
            Err(SimulateError::Integration { source, .. }) => {
                return PointResult::failed(PointError::Integration(source));
            }
            Err(e) => return PointResult::failed(ModelError::Message(e.to_string()).into()),
        };
        let stats = match member_stats(&m.spec, sea, &sim, self.ensemble) {
            Ok(s) => s,
            Err(e) => {
                return PointResult {
                    stats: sim.stats,
                    outcome: Err(ModelError::Message(format!("response statistics: {e}")).into()),
                };
            }
        };
        // Set once: each index is one member of one chunk.
        let _ = self.slots[m.index].set(stats);
        let y: Vec<f64> = sim.samples.iter().map(|s| s.1[0]).collect();
        let (lo, hi) = y
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let last = sim.samples.last().map_or([0.0; 2], |s| s.1);
        PointResult {
            stats: sim.stats,
            outcome: Ok(Response {
                poincare: Vec::new(),
                amplitude: 0.5 * (hi - lo),
                mean: y.iter().sum::<f64>() / y.len().max(1) as f64,
                max_abs_ydot: sim.samples.iter().fold(0.0, |m, s| m.max(s.1[1].abs())),
                periodicity: Periodicity::NotPeriodic,
                final_state: State::<2>::new(last[0], last[1]),
                lyapunov: None,
            }),
        }
    }
}

/// The statistics of a member's response variable over the recorded window (whole reference
/// periods: the closing sample left out, as `simulate`'s `sea_stats.csv`).
fn member_stats(
    spec: &RunSpec,
    sea: &SeaRun,
    sim: &simulate::Simulation,
    e: &EnsembleSpec,
) -> Result<MemberStats, crate::waves::StatsError> {
    let n = sim.samples.len().saturating_sub(1);
    let dt = sim.period / spec.time.samples_per_period as f64;
    let dt_s = dt * sea.seconds_per_t;
    let y = sim.samples[..n].iter().map(|s| s.1[0]);
    let series: Vec<f64> = match (e.variable, spec.model.ship()) {
        (Variable::RDegS, Some(s)) => {
            let unit = s.ship.time_unit_s();
            y.map(|v| (s.chain.reduced.r_from_y(v) / unit).to_degrees())
                .collect()
        }
        _ => y.collect(),
    };
    let r = response_stats(&series, dt_s, Some(e.threshold))?;
    let nan = f64::NAN;
    let a13 = r.significant_amplitude.unwrap_or(nan);
    Ok(MemberStats {
        mean: r.mean,
        rms: r.rms,
        std_dev: r.std_dev,
        significant_amplitude: a13,
        max: r.max,
        max_abs: r.max_abs,
        zero_upcrossing_period_s: r.zero_upcrossing_period.unwrap_or(nan),
        fraction_above: r.fraction_abs_above.unwrap_or(nan),
        realised_hs_m: if sea.is_irregular() {
            sea.realisation.significant_height()
        } else {
            nan
        },
        exceeds: r.max_abs > e.threshold,
        large_branch: a13 > e.large_branch,
    })
}

/// An ensemble's members (in member order) and values.
#[derive(Debug, Clone, PartialEq)]
pub struct EnsembleRun {
    /// One row per member.
    pub members: Vec<MemberRow>,
    /// One row per value.
    pub values: Vec<ValueRow>,
}

/// `(Hs, Tp)` of value `v` (NaN for `regular`).
pub fn value_sea(e: &EnsembleSpec, base: &SeaRun, v: usize) -> (f64, f64) {
    match e.sea_spec(base, v, 0) {
        Some(s) => (s.hs_m, s.spectrum().map_or(f64::NAN, |sp| sp.peak_period())),
        None => (f64::NAN, f64::NAN),
    }
}

/// Runs the ensemble `e` of the run config `spec` (validated together: `spec.sea` is the base
/// sea); `on_member` sees every member's row as soon as it and the members before it are done
/// (from the worker threads, one call at a time).
pub fn run_ensemble<CB>(spec: &RunSpec, e: &EnsembleSpec, on_member: &CB) -> EnsembleRun
where
    CB: Fn(&MemberRow) + Sync,
{
    let Some(base) = spec.sea.as_deref() else {
        return EnsembleRun {
            members: Vec::new(),
            values: Vec::new(),
        };
    };
    let n = e.total();
    let values: Vec<(f64, f64)> = (0..e.value_count())
        .map(|v| value_sea(e, base, v))
        .collect();
    // Indices up to 2^53 are exact as f64.
    let Ok(grid) = Grid::list((0..n).map(|i| i as f64).collect()) else {
        unreachable!("member indices are finite and increasing, and there is at least one")
    };
    let slots: Vec<OnceLock<MemberStats>> = (0..n).map(|_| OnceLock::new()).collect();
    let make = |x: f64| -> Result<Member, ModelError> {
        let index = x as usize;
        let (v, k) = e.member(index);
        let sea = e
            .member_sea(base, v, k)
            .map_err(|err| ModelError::Message(err.to_string()))?;
        let mut s = spec.clone();
        if sea.is_irregular() {
            s.omega = Some(sea.reference_omega);
        }
        s.sea = Some(Box::new(sea));
        s.lyapunov = None;
        Ok(Member { index, spec: s })
    };
    let row_of = |p: &SweepPoint| -> MemberRow {
        let i = p.param as usize;
        let (v, k) = e.member(i);
        let stats = slots[i].get().copied().filter(|_| p.result.outcome.is_ok());
        MemberRow {
            value: v,
            hs_m: values[v].0,
            tp_s: values[v].1,
            member: k,
            seed: base
                .is_irregular()
                .then(|| crate::config::ensemble::member_seed(e.seed, k)),
            status: p.result.status(),
            reason: p
                .result
                .outcome
                .as_ref()
                .err()
                .map_or_else(String::new, ToString::to_string),
            stats,
            work: p.result.stats,
        }
    };
    let solver = MemberSolver {
        ensemble: e,
        slots: &slots,
    };
    let opts = SweepOptions {
        mode: Mode::Independent,
        x0: State::<2>::new(spec.initial[0], spec.initial[1]),
        point: PointOptions::default(),
    };
    let result = crate::sweep::run(&grid, &make, &solver, &opts, &|p: &SweepPoint| {
        on_member(&row_of(p))
    });
    let members: Vec<MemberRow> = result.points.iter().map(row_of).collect();
    let values = (0..e.value_count())
        .map(|v| {
            let rows = &members[v * e.members..(v + 1) * e.members];
            ValueRow::of(values[v].0, values[v].1, rows)
        })
        .collect();
    EnsembleRun { members, values }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Command, Task, load_str};
    use std::path::Path;

    fn load(text: &str) -> (RunSpec, EnsembleSpec) {
        match load_str(Path::new("t.toml"), text, Command::Sweep)
            .unwrap()
            .task
        {
            Task::Ensemble { run, ensemble } => (run, ensemble),
            other => panic!("{other:?}"),
        }
    }

    const LINEAR: &str = "[duffing]\ngamma = 0.2\nalpha1 = 1.0\nalpha2 = 0.0\nF = 0.1\n\
        [wave]\nspectrum = \"jonswap\"\nhs_m = 2.0\ntp_s = 6.283185307179586\ncomponents = 30\n\
        [integrator]\nmethod = \"rk4\"\nsteps_per_period = 64\n\
        [time]\ntransient_periods = 20\nrecord_periods = 40\nsamples_per_period = 16\n";

    #[test]
    fn members_stream_in_order_and_are_simulate_runs() {
        let (run, e) = load(&format!(
            "{LINEAR}[monte_carlo]\nmembers = 3\nseed = 7\nover = \"hs_m\"\n\
             values = [1.0, 2.0]\nthreshold = 0.1\nlarge_branch = 0.05\n"
        ));
        let seen = std::sync::Mutex::new(Vec::new());
        let out = run_ensemble(&run, &e, &|r| {
            seen.lock().unwrap().push((r.value, r.member))
        });
        let seen = seen.into_inner().unwrap();
        assert_eq!(seen, vec![(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]);
        assert_eq!(out.members.len(), 6);
        assert!(out.members.iter().all(|m| m.status == "ok"));
        assert_eq!(out.values.len(), 2);
        assert_eq!(
            out.members[4].seed,
            Some(crate::config::ensemble::member_seed(7, 1))
        );
        // Linear model, common seeds: member k at Hs = 2 is twice member k at Hs = 1.
        for k in 0..3 {
            let (a, b) = (
                out.members[k].stats.unwrap(),
                out.members[3 + k].stats.unwrap(),
            );
            assert!((b.rms - 2.0 * a.rms).abs() < 1e-12 * b.rms, "{a:?} {b:?}");
            assert!((b.max_abs - 2.0 * a.max_abs).abs() < 1e-12 * b.max_abs);
        }
        // Member 1 of value 1 is the simulate run of its sea.
        let mut s = run.clone();
        let sea = e.member_sea(run.sea.as_deref().unwrap(), 1, 1).unwrap();
        s.omega = Some(sea.reference_omega);
        s.sea = Some(Box::new(sea));
        s.lyapunov = None;
        let sim = simulate::run(&s, s.omega.unwrap()).unwrap();
        let st = member_stats(&s, s.sea.as_deref().unwrap(), &sim, &e).unwrap();
        assert_eq!(out.members[4].stats.unwrap(), st);
    }
}
