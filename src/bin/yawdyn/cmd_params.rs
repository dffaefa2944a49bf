//! `yawdyn params`: the parameter chain, as text or JSON.

use crate::args::ParamsArgs;
use crate::{Failure, input};
use serde_json::json;
use yawdyn::config::{Command, ModelSpec, ParamsInput, Task, WaveSource};
use yawdyn::models::DuffingParams;
use yawdyn::ship::{Autopilot, Chain, ChainOptions, ManeuveringCurve, PdLaw, Ship, T3Convention};

/// The paper's autopilot gains (Sec 2.1).
const PAPER_KP: f64 = 1.9;
const PAPER_KD: f64 = 0.1986;

struct ShipRun {
    ship: Ship,
    autopilot: Autopilot,
    curve: ManeuveringCurve,
    t3: T3Convention,
    chain: Chain,
    /// Wave-moment amplitude and how it was given, when known.
    wave: Option<(f64, WaveSource)>,
}

/// The parameter chain of `a.config`: its title, the ship chain (for ship-derived configs and
/// ship files) and Eq 17's parameters.
fn evaluate(a: &ParamsArgs) -> Result<(String, Option<ShipRun>, DuffingParams), Failure> {
    let loaded = crate::load_config(&a.config, Command::Params)?;
    let Task::Params(what) = &loaded.task else {
        unreachable!("a config loaded for params has a params task")
    };
    let title = loaded.common.title.clone();
    let t3_flag = a.corrected_t3.then_some(T3Convention::Corrected);
    let (ship_run, duffing) = match what {
        ParamsInput::ShipFile(s) => {
            let autopilot = Autopilot {
                kp: a.kp.unwrap_or(PAPER_KP),
                kd: a.kd.unwrap_or(PAPER_KD),
                law: PdLaw::Paper,
            };
            let t3 = t3_flag.unwrap_or_default();
            let curve = ManeuveringCurve::PAPER;
            let chain = Chain::new(&s.ship, &autopilot, &curve, &ChainOptions { t3 })
                .map_err(|e| input(anyhow::anyhow!("{}: {e}", a.config.display())))?;
            let run = ShipRun {
                ship: s.ship.clone(),
                autopilot,
                curve,
                t3,
                chain,
                wave: None,
            };
            let d = run.chain.duffing_params(0.0);
            (Some(run), d)
        }
        ParamsInput::Run(spec) => {
            if a.kp.is_some() || a.kd.is_some() {
                return Err(input(anyhow::anyhow!(
                    "--kp/--kd apply to a ship file; a run config sets them in [autopilot]"
                )));
            }
            match &spec.model {
                ModelSpec::Duffing(p) => {
                    if a.corrected_t3 {
                        return Err(input(anyhow::anyhow!(
                            "--corrected-t3 applies to ship-derived configs; {} gives Eq 17's \
                             parameters directly",
                            a.config.display()
                        )));
                    }
                    (None, *p)
                }
                ModelSpec::Ship(s) => {
                    let t3 = t3_flag.unwrap_or(s.options.t3);
                    let chain =
                        Chain::new(&s.ship, &s.autopilot, &s.curve, &ChainOptions { t3 })
                            .map_err(|e| input(anyhow::anyhow!("{}: {e}", a.config.display())))?;
                    let d = chain.duffing_params(s.f);
                    let run = ShipRun {
                        ship: s.ship.clone(),
                        autopilot: s.autopilot,
                        curve: s.curve,
                        t3,
                        chain,
                        wave: Some((s.f, s.wave.clone())),
                    };
                    (Some(run), d)
                }
            }
        }
    };
    Ok((title, ship_run, duffing))
}

pub fn run(a: &ParamsArgs) -> Result<(), Failure> {
    if a.out.is_some() && !a.sea_states {
        return Err(input(anyhow::anyhow!(
            "--out applies to --sea-states (params prints the chain on stdout)"
        )));
    }
    if a.sea_states {
        return sea_states(a);
    }
    let (title, ship_run, duffing) = evaluate(a)?;
    if crate::json() {
        println!("{}", to_json(&title, ship_run.as_ref(), &duffing));
    } else {
        print!("{}", to_text(&title, ship_run.as_ref(), &duffing));
    }
    Ok(())
}

/// The chain as `params --json` prints it (for `reproduce`).
pub fn chain_json(a: &ParamsArgs) -> Result<String, Failure> {
    let (title, ship_run, duffing) = evaluate(a)?;
    Ok(to_json(&title, ship_run.as_ref(), &duffing))
}

/// Table 3 for the config's ship: F/f and the rows. Bad input when the config gives Eq 17's
/// parameters directly (it has no F/f).
pub fn sea_state_rows(
    a: &ParamsArgs,
) -> Result<(f64, Vec<yawdyn::run::reproduce::SeaStateRow>), Failure> {
    let (_, ship_run, _) = evaluate(a)?;
    let Some(s) = ship_run else {
        return Err(input(anyhow::anyhow!(
            "{}: --sea-states needs a ship (a ship file or a config with [ship]): F/f comes \
             from its parameter chain; this config gives Eq 17's parameters directly",
            a.config.display()
        )));
    };
    let per_f = s.chain.duffing.F_per_f;
    Ok((per_f, yawdyn::run::reproduce::sea_state_table(per_f)))
}

/// `params --sea-states`: Table 3 as text, as CSV on stdout (`--csv`), or as
/// `DIR/sea_states.csv` (`--out DIR`, the text still printed).
fn sea_states(a: &ParamsArgs) -> Result<(), Failure> {
    use yawdyn::run::reproduce::{sea_state_csv, sea_state_text};
    let (per_f, rows) = sea_state_rows(a)?;
    if let Some(dir) = &a.out {
        yawdyn::output::prepare_dir(dir).map_err(input)?;
        yawdyn::output::write_atomic(&dir.join(SEA_STATES_FILE), &sea_state_csv(&rows))?;
    }
    if a.csv {
        crate::write_stdout(&sea_state_csv(&rows))
    } else {
        crate::write_stdout(sea_state_text(&rows, per_f).as_bytes())
    }
}

/// The file `params --sea-states --out DIR` writes.
pub const SEA_STATES_FILE: &str = "sea_states.csv";

fn to_json(title: &str, s: Option<&ShipRun>, d: &DuffingParams) -> String {
    let mut v = json!({ "title": title });
    if let Some(s) = s {
        let n = &s.chain.nomoto;
        let r = &s.chain.reduced;
        let dc = &s.chain.duffing;
        let f = s.wave.as_ref().map(|w| w.0);
        v["ship"] = json!({
            "name": s.ship.name,
            "length_m": s.ship.length_m,
            "speed_mps": s.ship.speed_mps,
            "time_unit_s": s.ship.time_unit_s(),
        });
        v["linear"] = json!({
            "M": [[n.M[(0, 0)], n.M[(0, 1)]], [n.M[(1, 0)], n.M[(1, 1)]]],
            "N": [[n.N[(0, 0)], n.N[(0, 1)]], [n.N[(1, 0)], n.N[(1, 1)]]],
            "b": [n.b[0], n.b[1]],
            "A": n.A, "B": n.B, "C": n.C,
        });
        v["nomoto"] = json!({
            "T1": n.T1, "T2": n.T2, "T3": n.T3, "K": n.K,
            "t3_convention": match s.t3 { T3Convention::Paper => "paper", T3Convention::Corrected => "corrected" },
            "units": "prime system: T in units of L/U, K in 1/(L/U) per radian",
        });
        v["autopilot"] = json!({
            "kp": s.autopilot.kp, "kd": s.autopilot.kd, "law": s.autopilot.law.formula(),
        });
        v["maneuvering"] =
            json!({ "a": s.curve.a, "b": s.curve.b, "c": s.curve.c, "d": s.curve.d });
        v["reduced"] = json!({
            "a11": r.a11, "a12": r.a12, "a13": r.a13, "a14": r.a14, "a15": r.a15, "a16": r.a16,
            "b11": r.b11, "b12": r.b12,
            "b13": f.map(|f| f * r.b13_per_f),
            "b13_per_f": r.b13_per_f,
        });
        v["duffing"] = json!({
            "gamma": d.gamma, "alpha1": d.alpha1, "alpha2": d.alpha2, "delta": d.delta,
            "F": f.map(|_| d.forcing), "F_per_f": dc.F_per_f, "omega": dc.omega,
            "f": f,
        });
        if let Some((
            _,
            WaveSource::SeaState {
                name,
                wave_height_m,
            },
        )) = &s.wave
        {
            v["wave"] = json!({ "sea_state": name, "wave_height_m": wave_height_m, "f": wave_height_m / 2.0 });
        }
    } else {
        v["duffing"] = json!({
            "gamma": d.gamma, "alpha1": d.alpha1, "alpha2": d.alpha2, "delta": d.delta,
            "F": d.forcing,
        });
    }
    // serde_json cannot fail on these values.
    serde_json::to_string_pretty(&v).unwrap_or_default()
}

fn to_text(title: &str, s: Option<&ShipRun>, d: &DuffingParams) -> String {
    use std::fmt::Write;
    let mut o = String::new();
    let _ = writeln!(o, "{title}");
    let Some(s) = s else {
        let _ = writeln!(
            o,
            "\nEq 17 (given directly): y'' + gamma y' + alpha1 y + alpha2 y^3 + Delta = F cos(Omega t)"
        );
        let _ = writeln!(
            o,
            "  gamma  = {:.6}\n  alpha1 = {:.6}\n  alpha2 = {:.6}\n  Delta  = {:.6}\n  F      = {:.6}",
            d.gamma, d.alpha1, d.alpha2, d.delta, d.forcing
        );
        return o;
    };
    let n = &s.chain.nomoto;
    let r = &s.chain.reduced;
    let dc = &s.chain.duffing;
    let tu = s.ship.time_unit_s();
    let _ = writeln!(
        o,
        "  L = {} m, U = {} m/s, time unit L/U = {:.4} s (prime system)",
        s.ship.length_m, s.ship.speed_mps, tu
    );
    let _ = writeln!(o, "\nLinear sway-yaw model (Eq 8)");
    let _ = writeln!(
        o,
        "  M = [{:.6e} {:.6e}; {:.6e} {:.6e}]",
        n.M[(0, 0)],
        n.M[(0, 1)],
        n.M[(1, 0)],
        n.M[(1, 1)]
    );
    let _ = writeln!(
        o,
        "  N = [{:.6e} {:.6e}; {:.6e} {:.6e}]",
        n.N[(0, 0)],
        n.N[(0, 1)],
        n.N[(1, 0)],
        n.N[(1, 1)]
    );
    let _ = writeln!(o, "  b = [{:.6e}; {:.6e}]", n.b[0], n.b[1]);
    let _ = writeln!(
        o,
        "  A = {:.6}, B = {:.6}, C = {:.6}   (Eqs 29-31)",
        n.A, n.B, n.C
    );
    let _ = writeln!(
        o,
        "\nNomoto 2nd-order constants (Eqs 27-33, Table 2), units of L/U"
    );
    let _ = writeln!(o, "  T1 = {:>9.4}   ({:.2} s)", n.T1, n.T1 * tu);
    let _ = writeln!(o, "  T2 = {:>9.4}   ({:.2} s)", n.T2, n.T2 * tu);
    let t3_note = match s.t3 {
        T3Convention::Paper => {
            "Eq 28 as printed; the true zero of r/delta has the opposite sign (ERRATA 5, --corrected-t3)"
        }
        T3Convention::Corrected => "corrected sign: the zero of r/delta (ERRATA 5)",
    };
    let _ = writeln!(o, "  T3 = {:>9.4}   ({:.2} s; {t3_note})", n.T3, n.T3 * tu);
    let _ = writeln!(o, "  K  = {:>9.4}   ({:.5} 1/s)", n.K, n.K / tu);
    let _ = writeln!(
        o,
        "\nAutopilot: {}, kp = {}, kd = {}",
        s.autopilot.law.formula(),
        s.autopilot.kp,
        s.autopilot.kd
    );
    let _ = writeln!(
        o,
        "Maneuvering curve H(r) = a r + b r^2 + c r^3 + d: a = {}, b = {}, c = {}, d = {}",
        s.curve.a, s.curve.b, s.curve.c, s.curve.d
    );
    let _ = writeln!(o, "\nReduced yaw-rate model (Eq 15, coefficients Eq 34)");
    let _ = writeln!(
        o,
        "  a11 = {:.6}\n  a12 = {:.6}\n  a13 = {:.6}\n  a14 = {:.6}\n  a15 = {:.6}\n  a16 = {:.6}",
        r.a11, r.a12, r.a13, r.a14, r.a15, r.a16
    );
    let _ = writeln!(
        o,
        "Rescaled model (Eq 16), r = y / a15^(1/3) - a14 / (3 a15)"
    );
    let _ = writeln!(
        o,
        "  b11 = {:.6}\n  b12 = {:.6}\n  b13 = f a15^(1/3), a15^(1/3) = {:.6}",
        r.b11, r.b12, r.b13_per_f
    );
    let _ = writeln!(
        o,
        "\nEq 17: y'' + gamma y' + alpha1 y + alpha2 y^3 + Delta = F cos(Omega t), t = omega t_prime"
    );
    let _ = writeln!(
        o,
        "  gamma  = {:.6}\n  alpha1 = {:.6}\n  alpha2 = {:.6}\n  Delta  = {:.6}",
        d.gamma, d.alpha1, d.alpha2, d.delta
    );
    let _ = writeln!(
        o,
        "  F / f  = {:.6}   (= alpha2; the paper's \"F = 2.66 f\" is wrong, ERRATA 9)",
        dc.F_per_f
    );
    match &s.wave {
        Some((f, w)) => {
            let how = match w {
                WaveSource::Forcing => "F given".to_string(),
                WaveSource::Amplitude => "f given".to_string(),
                WaveSource::SeaState {
                    name,
                    wave_height_m,
                } => format!("sea state {name}, H = {wave_height_m} m, f = H/2"),
            };
            let _ = writeln!(
                o,
                "  f      = {f:.6}   ({how})\n  F      = {:.6}",
                d.forcing
            );
        }
        None => {
            let _ = writeln!(
                o,
                "  F      = (F/f) f for wave amplitude f in metres (a run config's [wave] sets it)"
            );
        }
    }
    let _ = writeln!(
        o,
        "  omega  = sqrt(b11) = {:.6}   (1 unit of t = {:.4} s)",
        dc.omega,
        tu / dc.omega
    );
    o
}
