//! The tables of the Abkowitz commands — `[turn]` (`yawdyn turn`), `[trial]` (`yawdyn trial`),
//! `[compare]` (`yawdyn compare`) — and H(r) from the steady-turn fit
//! (`[maneuvering] source = "fit"`).
//!
//! `yawdyn turn` and `yawdyn trial` accept a run config with a `[ship]` table (a file or inline
//! data; `[autopilot]`, `[maneuvering]`, `[wave]` are not needed) or a ship file itself
//! (`configs/ships/*.toml`), which then runs with every default. `yawdyn compare` reads a full
//! ship-derived run config (autopilot, maneuvering curve, forcing frequency) plus `[compare]`.
//!
//! ```toml
//! [turn]
//! rudder_min_deg = -35.0      # steady-turn curve over this rudder range (within ±90)
//! rudder_max_deg = 35.0
//! surge = "frozen"            # "frozen" (u = u0, default) or "dynamic" (surge balance)
//! fit_max_rudder_deg = 35.0   # the H(r) fit covers |δ| <= this
//! fit_points = 71
//! fit_sampling = "rudder"     # "rudder" (uniform δ, default) or "yaw-rate" (uniform r)
//! ds_max = 0.01               # largest continuation step (arclength in (v', r', δ rad))
//!
//! [trial]
//! rudder = "servo"            # "servo" (angle and rate limits, default) or "instant"
//! max_rudder_deg = 35.0
//! max_rudder_rate_deg_s = 2.5
//! servo_time_constant_s = 1.0
//! turning_rudder_deg = 35.0
//! heading_change_deg = 540.0
//! steady_from_deg = 360.0
//! zigzag = [[10.0, 10.0], [20.0, 20.0]]   # [rudder, checking heading] in degrees
//! zigzag_reversals = 4
//! max_time_s = 3600.0
//! dt_s = 1.0                  # output interval
//! step_s = 0.1                # RK4 step
//! outline_every_s = 30.0      # ship outlines on track.png
//!
//! [compare]
//! amplitudes = [0.05, 0.5, 2.0]   # Eq 15 wave amplitudes f; default: Table 3's sea states
//! periods = 60                    # wave periods simulated
//! transient_periods = 30          # ... of which left out of the statistics
//! samples_per_period = 64
//! steps_per_period = 512          # RK4 steps per wave period
//! ```

use super::raw::{RawConfig, RawManeuvering, RudderModel};
use super::{ConfigError, Num, Source, check, sea_state};
use crate::abkowitz::{
    Abkowitz, FitOptions, Rudder, SurgeMode, TurningOptions, ZigZagOptions, maneuvering_fit,
};
use crate::ship::{ManeuveringCurve, Ship};
use std::path::PathBuf;

/// Validated `[turn]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TurnSpec {
    /// Rudder range (rad).
    pub rudder_min: f64,
    /// Rudder range (rad).
    pub rudder_max: f64,
    /// Surge mode.
    pub surge: SurgeMode,
    /// The fit.
    pub fit: FitOptions,
    /// Largest continuation step.
    pub ds_max: f64,
}

/// The rudder of the trials.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TrialRudder {
    /// Instantaneous, with an angle limit (rad).
    Instant {
        /// Angle limit (rad).
        max_angle: f64,
    },
    /// A steering machine.
    Servo(Rudder),
}

/// Validated `[trial]` (times converted to prime units).
#[derive(Debug, Clone, PartialEq)]
pub struct TrialSpec {
    /// The rudder.
    pub rudder: TrialRudder,
    /// The turning circle.
    pub turning: TurningOptions,
    /// The zig-zags.
    pub zigzags: Vec<ZigZagOptions>,
    /// RK4 step (prime units).
    pub step: f64,
    /// Outline interval, seconds.
    pub outline_every_s: f64,
    /// Seconds per prime time unit (L/U), to convert the prime times back.
    pub time_unit_s: f64,
}

/// Validated `[compare]`.
#[derive(Debug, Clone, PartialEq)]
pub struct CompareSpec {
    /// Eq 15 amplitudes f.
    pub amplitudes: Vec<f64>,
    /// Periods simulated.
    pub periods: u64,
    /// Periods discarded.
    pub transient_periods: u64,
    /// Samples per period.
    pub samples_per_period: u64,
    /// RK4 steps per period.
    pub steps_per_period: u64,
}

/// The ship of `yawdyn turn` / `yawdyn trial` / `yawdyn params` (validated data).
#[derive(Debug, Clone, PartialEq)]
pub struct ShipData {
    /// The ship.
    pub ship: Ship,
    /// The ship file, when the ship came from one.
    pub ship_file: Option<PathBuf>,
}

/// Whether `src` is a ship file (`configs/ships/*.toml`) rather than a run config.
pub(super) fn is_ship_file(src: &Source) -> Result<bool, ConfigError> {
    let table: toml::Table = src.parse()?;
    Ok(table.contains_key("coefficients") || table.contains_key("m") || table.contains_key("Iz"))
}

/// The ship of a ship file.
pub(super) fn ship_file(src: &Source) -> Result<ShipData, ConfigError> {
    let ship: Ship = src.parse()?;
    super::spec::check_ship(src, &ship, &[])?;
    Ok(ShipData {
        ship,
        ship_file: Some(src.path.clone()),
    })
}

/// The `[ship]` of a run config given to `yawdyn turn` / `yawdyn trial` (which need no
/// `[autopilot]`, `[maneuvering]` or `[wave]`).
pub(super) fn ship_of_run_config(src: &Source, raw: &RawConfig) -> Result<ShipData, ConfigError> {
    if raw.duffing.is_some() {
        return Err(src.error(
            &["duffing"],
            "the Abkowitz commands need ship data ([ship]), not Eq 17's parameters",
        ));
    }
    let rs = raw.ship.as_ref().ok_or_else(|| {
        src.error(
            &[],
            "missing [ship]: give `file = \"configs/ships/...\"` or the ship data inline \
             (m, Iz, length_m, speed_mps, [ship.coefficients])",
        )
    })?;
    let (ship, ship_file) = super::spec::resolve_ship(src, rs)?;
    Ok(ShipData { ship, ship_file })
}

const RUDDER_RANGE: &str = "the rudder angle must be within [-90, 90] deg";

fn rudder_deg(src: &Source, key: &[&str], v: f64) -> Result<f64, ConfigError> {
    let v = check::finite(src, key, v)?;
    if v.abs() > 90.0 {
        return Err(src.error(key, format!("{} is out of range: {RUDDER_RANGE}", Num(v))));
    }
    Ok(v)
}

/// Validates `[turn]` (defaults when absent).
pub(super) fn turn_spec(src: &Source, raw: &RawConfig) -> Result<TurnSpec, ConfigError> {
    let t = raw.turn.clone().unwrap_or_default();
    let k = |n: &'static str| ["turn", n];
    let lo = rudder_deg(src, &k("rudder_min_deg"), t.rudder_min_deg.unwrap_or(-35.0))?;
    let hi = rudder_deg(src, &k("rudder_max_deg"), t.rudder_max_deg.unwrap_or(35.0))?;
    if !(lo < hi) {
        return Err(src.error(
            &k("rudder_max_deg"),
            format!(
                "the rudder range [{}, {}] deg must be increasing",
                Num(lo),
                Num(hi)
            ),
        ));
    }
    let fit_max = match t.fit_max_rudder_deg {
        Some(v) => {
            let v = rudder_deg(src, &k("fit_max_rudder_deg"), v)?;
            if !(v > 0.0) {
                return Err(src.error(&k("fit_max_rudder_deg"), format!("{} must be > 0", Num(v))));
            }
            v
        }
        None => 35f64.min(hi.abs().max(lo.abs())),
    };
    let points = check::count(
        src,
        &k("fit_points"),
        t.fit_points.unwrap_or(71),
        5,
        100_000,
    )?;
    let ds_max = check::positive(src, &k("ds_max"), t.ds_max.unwrap_or(0.01))?;
    let ds_min = crate::continuation::ContinuationOptions::default().ds_min;
    if !(ds_max >= ds_min) {
        return Err(src.error(
            &k("ds_max"),
            format!(
                "{} is out of range: must be >= ds_min = {}",
                Num(ds_max),
                Num(ds_min)
            ),
        ));
    }
    Ok(TurnSpec {
        rudder_min: lo.to_radians(),
        rudder_max: hi.to_radians(),
        surge: t.surge.unwrap_or_default(),
        fit: FitOptions {
            max_rudder: fit_max.to_radians(),
            points: points as usize,
            sampling: t.fit_sampling.unwrap_or_default(),
        },
        ds_max,
    })
}

/// Validates `[trial]` (defaults when absent), converting seconds with `time_unit_s` = L/U.
pub(super) fn trial_spec(
    src: &Source,
    raw: &RawConfig,
    time_unit_s: f64,
) -> Result<TrialSpec, ConfigError> {
    let t = raw.trial.clone().unwrap_or_default();
    let k = |n: &'static str| ["trial", n];
    let model = t.rudder.unwrap_or_default();
    let max_deg = t.max_rudder_deg.unwrap_or(35.0);
    if !(max_deg > 0.0 && max_deg <= 90.0) {
        return Err(src.error(
            &k("max_rudder_deg"),
            format!("{} is out of range: must be in (0, 90] deg", Num(max_deg)),
        ));
    }
    let servo_keys = [
        ("max_rudder_rate_deg_s", t.max_rudder_rate_deg_s.is_some()),
        ("servo_time_constant_s", t.servo_time_constant_s.is_some()),
    ];
    let rudder = match model {
        RudderModel::Instant => {
            if let Some((key, _)) = servo_keys.iter().find(|(_, given)| *given) {
                return Err(src.error(&k(key), "applies to rudder = \"servo\" only"));
            }
            TrialRudder::Instant {
                max_angle: max_deg.to_radians(),
            }
        }
        RudderModel::Servo => {
            let rate = check::positive(
                src,
                &k("max_rudder_rate_deg_s"),
                t.max_rudder_rate_deg_s.unwrap_or(2.5),
            )?;
            let tc = check::positive(
                src,
                &k("servo_time_constant_s"),
                t.servo_time_constant_s.unwrap_or(1.0),
            )?;
            TrialRudder::Servo(
                Rudder::from_dimensional(Some(max_deg), Some(rate), tc, time_unit_s)
                    .map_err(|e| src.error(&k("max_rudder_deg"), e.to_string()))?,
            )
        }
    };
    let turning_deg = rudder_deg(
        src,
        &k("turning_rudder_deg"),
        t.turning_rudder_deg.unwrap_or(35.0),
    )?;
    if turning_deg == 0.0 {
        return Err(src.error(
            &k("turning_rudder_deg"),
            "must be nonzero (its sign sets the turn side)",
        ));
    }
    if turning_deg.abs() > max_deg {
        return Err(src.error(
            &k("turning_rudder_deg"),
            format!(
                "{} deg exceeds the rudder limit max_rudder_deg = {}",
                Num(turning_deg),
                Num(max_deg)
            ),
        ));
    }
    let heading = check::positive(
        src,
        &k("heading_change_deg"),
        t.heading_change_deg.unwrap_or(540.0),
    )?;
    let steady = check::positive(
        src,
        &k("steady_from_deg"),
        t.steady_from_deg.unwrap_or(360.0),
    )?;
    let max_time_s = check::positive(src, &k("max_time_s"), t.max_time_s.unwrap_or(3600.0))?;
    let dt_s = check::positive(src, &k("dt_s"), t.dt_s.unwrap_or(1.0))?;
    let step_s = check::positive(src, &k("step_s"), t.step_s.unwrap_or(0.1))?;
    if step_s > dt_s {
        return Err(src.error(
            &k("step_s"),
            format!(
                "the RK4 step {} s must not exceed the output interval dt_s = {} s",
                Num(step_s),
                Num(dt_s)
            ),
        ));
    }
    if dt_s > max_time_s {
        return Err(src.error(
            &k("dt_s"),
            format!("{} s exceeds max_time_s = {} s", Num(dt_s), Num(max_time_s)),
        ));
    }
    let outline = check::positive(
        src,
        &k("outline_every_s"),
        t.outline_every_s.unwrap_or(30.0),
    )?;
    let reversals = check::count(
        src,
        &k("zigzag_reversals"),
        t.zigzag_reversals.unwrap_or(4),
        1,
        1000,
    )?;
    let pairs = t.zigzag.unwrap_or_else(|| vec![[10.0, 10.0], [20.0, 20.0]]);
    let mut zigzags = Vec::with_capacity(pairs.len());
    for [d, c] in pairs {
        if !(d > 0.0 && d <= max_deg) {
            return Err(src.error(
                &k("zigzag"),
                format!(
                    "zig-zag rudder angle {} deg must be in (0, max_rudder_deg = {}]",
                    Num(d),
                    Num(max_deg)
                ),
            ));
        }
        if !(c > 0.0 && c < 180.0) {
            return Err(src.error(
                &k("zigzag"),
                format!(
                    "zig-zag checking heading {} deg must be in (0, 180)",
                    Num(c)
                ),
            ));
        }
        zigzags.push(ZigZagOptions {
            delta: d.to_radians(),
            check: c.to_radians(),
            reversals: reversals as usize,
            max_time: max_time_s / time_unit_s,
            dt: dt_s / time_unit_s,
        });
    }
    Ok(TrialSpec {
        rudder,
        turning: TurningOptions {
            delta: turning_deg.to_radians(),
            heading_change: heading.to_radians(),
            steady_from: steady.to_radians(),
            max_time: max_time_s / time_unit_s,
            dt: dt_s / time_unit_s,
        },
        zigzags,
        step: step_s / time_unit_s,
        outline_every_s: outline,
        time_unit_s,
    })
}

/// `simulate` with `equation = "abkowitz"`: the ship data must make an Abkowitz plant (the
/// surge frozen, as in `compare`), the ship starts on a straight course at `u0` (`[initial]`,
/// Eq 17's `y`, `y'`, does not apply), and its Lyapunov exponents are `compare`'s (`[lyapunov]
/// enabled = true` is refused; by default they are off for this equation).
pub(super) fn check_simulate(
    src: &Source,
    raw: &RawConfig,
    run: &super::RunSpec,
) -> Result<(), ConfigError> {
    let Some(ship) = run.model.ship() else {
        return Err(src.error(
            &["simulate", "equation"],
            "abkowitz needs a ship-derived config ([ship] with Abkowitz coefficients)",
        ));
    };
    Abkowitz::new(&ship.ship, SurgeMode::Frozen)
        .map_err(|e| src.error(&["ship"], e.to_string()))?;
    if raw.initial.is_some() {
        return Err(src.error(
            &["initial"],
            "does not apply to equation = \"abkowitz\": the ship starts on a straight course \
             at u0 (v = r = psi = 0); remove [initial]",
        ));
    }
    if raw.lyapunov.as_ref().and_then(|l| l.enabled) == Some(true) {
        return Err(src.error(
            &["lyapunov", "enabled"],
            "equation = \"abkowitz\" computes no Lyapunov exponents (`yawdyn compare` gives the \
             full ship's); set enabled = false or remove [lyapunov]",
        ));
    }
    Ok(())
}

/// Validates `[compare]`; `f` is the run config's own wave amplitude (always compared).
pub(super) fn compare_spec(
    src: &Source,
    raw: &RawConfig,
    f: f64,
) -> Result<CompareSpec, ConfigError> {
    let c = raw.compare.clone().unwrap_or_default();
    let k = |n: &'static str| ["compare", n];
    let mut amplitudes = match c.amplitudes {
        Some(a) => {
            if a.is_empty() {
                return Err(src.error(&k("amplitudes"), "must list at least one amplitude"));
            }
            for &v in &a {
                check::non_negative(src, &k("amplitudes"), v)?;
            }
            a
        }
        None => sea_state::sea_states()
            .iter()
            .filter_map(|s| s.representative_height_m.map(|h| h / 2.0))
            .collect(),
    };
    if !amplitudes.contains(&f) {
        amplitudes.push(f);
    }
    amplitudes.sort_by(|a, b| a.total_cmp(b));
    let periods = check::count(src, &k("periods"), c.periods.unwrap_or(60), 2, 1_000_000)?;
    let transient = check::count(
        src,
        &k("transient_periods"),
        c.transient_periods.unwrap_or(30),
        0,
        1_000_000,
    )?;
    if transient >= periods {
        return Err(src.error(
            &k("transient_periods"),
            format!("{transient} must be below periods = {periods}"),
        ));
    }
    let samples = check::count(
        src,
        &k("samples_per_period"),
        c.samples_per_period.unwrap_or(64),
        4,
        100_000,
    )?;
    let steps = check::count(
        src,
        &k("steps_per_period"),
        c.steps_per_period.unwrap_or(512),
        8,
        10_000_000,
    )?;
    if steps % samples != 0 {
        return Err(src.error(
            &k("steps_per_period"),
            format!("{steps} must be a multiple of samples_per_period = {samples}"),
        ));
    }
    Ok(CompareSpec {
        amplitudes,
        periods,
        transient_periods: transient,
        samples_per_period: samples,
        steps_per_period: steps,
    })
}

/// `[maneuvering] source = "fit"`: H(r) from the steady turns of the ship (`[turn]` sets the
/// surge mode and the fit's sampling; `fit_max_rudder_deg` in `[maneuvering]` overrides the
/// fit's rudder range).
pub(super) fn fitted_curve(
    src: &Source,
    raw: &RawConfig,
    ship: &Ship,
    rm: &RawManeuvering,
) -> Result<ManeuveringCurve, ConfigError> {
    let mk = |n: &'static str| ["maneuvering", n];
    for (name, v) in [("a", rm.a), ("b", rm.b), ("c", rm.c), ("d", rm.d)] {
        if v.is_some() {
            return Err(src.error(
                &mk(name),
                "source = \"fit\" computes a, b, c, d: remove them or use source = \"given\"",
            ));
        }
    }
    let mut turn = turn_spec(src, raw)?;
    if let Some(v) = rm.fit_max_rudder_deg {
        let v = rudder_deg(src, &mk("fit_max_rudder_deg"), v)?;
        if !(v > 0.0) {
            return Err(src.error(&mk("fit_max_rudder_deg"), format!("{} must be > 0", Num(v))));
        }
        turn.fit.max_rudder = v.to_radians();
    }
    let plant = Abkowitz::new(ship, turn.surge).map_err(|e| src.error(&["ship"], e.to_string()))?;
    let (fit, _) = maneuvering_fit(&plant, &turn.fit).map_err(|e| {
        src.error(
            &mk("source"),
            format!("the H(r) fit of the steady turns failed: {e}"),
        )
    })?;
    Ok(fit.curve())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{Command, Task};
    use std::path::Path;

    /// What `yawdyn trial` loads.
    #[derive(Debug)]
    struct Loaded {
        ship: Ship,
        turn: TurnSpec,
        trial: TrialSpec,
    }

    fn load_str(path: &Path, text: &str) -> Result<Loaded, ConfigError> {
        loaded(crate::config::load_str(path, text, Command::Trial)?.task)
    }

    fn load(path: &Path) -> Result<Loaded, ConfigError> {
        loaded(crate::config::load(path, Command::Trial)?.task)
    }

    fn loaded(task: Task) -> Result<Loaded, ConfigError> {
        match task {
            Task::Trial { ship, turn, trial } => Ok(Loaded {
                ship: ship.ship,
                turn,
                trial,
            }),
            other => panic!("not a trial task: {other:?}"),
        }
    }

    fn ship_file() -> String {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("configs/ships/container-paper.toml")
            .display()
            .to_string()
    }

    #[test]
    fn presets_match_the_library_presets() {
        use crate::abkowitz::presets::{container_mss, container_paper};
        for (file, lib) in [
            ("container-paper.toml", container_paper()),
            ("container-mss.toml", container_mss()),
        ] {
            let p = Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("configs/ships")
                .join(file);
            let s = load(&p).unwrap();
            assert_eq!(s.ship.coefficients, lib.coefficients, "{file}");
            assert_eq!(
                (s.ship.m, s.ship.Iz, s.ship.xG, s.ship.u0, s.ship.length_m),
                (lib.m, lib.Iz, lib.xG, lib.u0, lib.length_m),
                "{file}"
            );
        }
    }

    #[test]
    fn defaults_and_conversions() {
        let s = load_str(
            Path::new("t.toml"),
            &format!("[ship]\nfile = \"{}\"\n", ship_file()),
        )
        .unwrap();
        assert_eq!(s.turn.rudder_max, 35f64.to_radians());
        assert_eq!(s.trial.zigzags.len(), 2);
        let tu = 175.0 / 15.0;
        assert!((s.trial.step - 0.1 / tu).abs() < 1e-15);
        match s.trial.rudder {
            TrialRudder::Servo(r) => assert!((r.max_rate - 2.5f64.to_radians() * tu).abs() < 1e-15),
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn bad_tables_name_their_keys() {
        let base = format!("[ship]\nfile = \"{}\"\n", ship_file());
        let cases = [
            ("[turn]\nrudder_max_deg = 95.0\n", "turn.rudder_max_deg"),
            (
                "[turn]\nrudder_min_deg = 10.0\nrudder_max_deg = 5.0\n",
                "must be increasing",
            ),
            ("[turn]\nsurge = \"fast\"\n", "unknown variant `fast`"),
            ("[trial]\nmax_rudder_deg = 120.0\n", "trial.max_rudder_deg"),
            ("[trial]\nzigzag = [[40.0, 10.0]]\n", "trial.zigzag"),
            (
                "[trial]\nrudder = \"instant\"\nmax_rudder_rate_deg_s = 2.0\n",
                "servo",
            ),
            ("[trial]\nstep_s = 5.0\n", "trial.step_s"),
            ("[turn]\nrudder_max = 35.0\n", "unknown field `rudder_max`"),
        ];
        for (extra, needle) in cases {
            let e = load_str(Path::new("t.toml"), &format!("{base}{extra}")).unwrap_err();
            assert!(e.to_string().contains(needle), "{extra}: {e}");
        }
        let e = load_str(
            Path::new("t.toml"),
            "[ship]\nIz = 0.000456\nlength_m = 175.0\nspeed_mps = 15.0\n",
        )
        .unwrap_err();
        assert!(e.to_string().contains("missing `m`"), "{e}");
        let e = load_str(
            Path::new("t.toml"),
            "m = 0.008\nIz = 0.0\nlength_m = 175.0\nspeed_mps = 15.0\n",
        )
        .unwrap_err();
        assert!(e.to_string().contains("Iz"), "{e}");
    }
}
