//! The `[hbm]` table of `yawdyn hbm` (frequency responses by harmonic balance or shooting).
//!
//! ```toml
//! [hbm]
//! method = "single"            # "single" (paper, Eqs 18-25), "multi" (with A0 and Δ), "shooting"
//! harmonics = 7                # pins H of "multi" (default: adaptive, from 7 until the highest
//!                              # harmonic's share is <= 1e-6); orbit harmonics of "shooting"
//! omega_min = 0.4              # the Ω range; the branch is traced from omega_min upwards
//! omega_max = 1.4
//! forcing_levels = [0.0143, 0.0358]   # F values, one curve each (default: the model's F)
//! stability = true             # eigenvalues (single) or Floquet multipliers (multi, shooting)
//! orbit_samples = 256          # shooting: samples per period for amplitude and harmonics
//! overlay = "../sweep/summary.csv"    # optional: a sweep's amplitudes as black open circles
//! ds0 = 0.01                   # continuation: first, smallest and largest arclength step
//! ds_min = 1e-8
//! ds_max = 0.02
//! max_points = 2000
//! newton_tol = 1e-11           # |F|_inf at convergence
//! max_newton_iters = 12        # per step, before the step is shortened
//! ```
//! The period integrator (Floquet multipliers, shooting) comes from `[integrator]`: without that
//! table, RK4 with 1024 steps per period; `method = "rk4"` takes `steps_per_period` (default
//! 1024 here); `"dopri5"` / `"dop853"` take `rtol` / `atol` (default 1e-12 here).

use super::raw::Method as IntegratorMethod;
use super::raw::RawConfig;
use super::{ConfigError, Num, RunSpec, Source, check};
use crate::continuation::ContinuationOptions;
use crate::hbm::{self, HbmError, HbmOptions, PeriodIntegrator};
use crate::models::DuffingParams;
use std::path::PathBuf;

/// A validated `yawdyn hbm` run.
#[derive(Debug, Clone, PartialEq)]
pub struct HbmSpec {
    /// The options shared by all forcing levels.
    pub options: HbmOptions,
    /// Eq 17's parameters with the model's own F.
    pub params: DuffingParams,
    /// The forcing levels, in the order given.
    pub forcing_levels: Vec<f64>,
    /// The sweep summary to overlay, resolved against the config's directory.
    pub overlay: Option<PathBuf>,
}

impl HbmSpec {
    /// The parameters of level `i`.
    pub fn params_at(&self, i: usize) -> DuffingParams {
        DuffingParams {
            forcing: self.forcing_levels[i],
            ..self.params
        }
    }
}

/// Reads `[hbm]` (and `[integrator]`) of a loaded config. Every error names its key.
pub(super) fn hbm_spec(
    src: &Source,
    raw: &RawConfig,
    spec: &RunSpec,
) -> Result<HbmSpec, ConfigError> {
    let r = raw.hbm.clone().unwrap_or_default();
    let k = |n: &'static str| ["hbm", n];
    let mut o = HbmOptions::default();
    if let Some(m) = r.method {
        o.method = m;
    }
    if let Some(h) = r.harmonics {
        o.harmonics = check::count(src, &k("harmonics"), h, 1, 512)? as usize;
        o.harmonics_tol = None; // an explicit H pins it (default: adaptive)
    }
    if let Some(w) = r.omega_min {
        o.omega_min = check::positive(src, &k("omega_min"), w)?;
    }
    if let Some(w) = r.omega_max {
        o.omega_max = check::positive(src, &k("omega_max"), w)?;
    }
    if !(o.omega_max > o.omega_min) {
        return Err(src.error(
            &k("omega_max"),
            format!(
                "omega_max = {} must be above omega_min = {}",
                Num(o.omega_max),
                Num(o.omega_min)
            ),
        ));
    }
    if let Some(s) = r.stability {
        o.stability = s;
    }
    if let Some(n) = r.orbit_samples {
        o.orbit_samples = check::count(src, &k("orbit_samples"), n, 8, 65_536)? as usize;
    }
    let c = &mut o.continuation;
    if let Some(v) = r.ds0 {
        c.ds0 = check::positive(src, &k("ds0"), v)?;
    }
    if let Some(v) = r.ds_min {
        c.ds_min = check::positive(src, &k("ds_min"), v)?;
    }
    if let Some(v) = r.ds_max {
        c.ds_max = check::positive(src, &k("ds_max"), v)?;
    }
    if let Some(v) = r.max_points {
        c.max_points = check::count(src, &k("max_points"), v, 2, 10_000_000)? as usize;
    }
    if let Some(v) = r.newton_tol {
        c.newton_tol = check::positive(src, &k("newton_tol"), v)?;
    }
    if let Some(v) = r.max_newton_iters {
        c.max_newton_iters = check::count(src, &k("max_newton_iters"), v, 1, 1000)? as usize;
    }
    let cont = ContinuationOptions {
        lambda_min: o.omega_min,
        lambda_max: o.omega_max,
        ..*c
    };
    if let Err(e) = cont.validate() {
        let key = ["ds0", "ds_min", "ds_max", "newton_tol", "max_points"]
            .into_iter()
            .find(|n| e.to_string().contains(n))
            .unwrap_or("ds0");
        return Err(src.error(&["hbm", key], e.to_string()));
    }
    integrator(src, raw, spec, &mut o)?;
    let params = spec.model.duffing();
    let forcing_levels = match r.forcing_levels {
        Some(v) => {
            if v.is_empty() {
                return Err(src.error(
                    &k("forcing_levels"),
                    "the list is empty: give at least one forcing amplitude F",
                ));
            }
            for f in &v {
                check::non_negative(src, &k("forcing_levels"), *f)?;
            }
            v
        }
        None => vec![params.forcing],
    };
    let model_key: &[&str] = if spec.model.ship().is_some() {
        &["ship"]
    } else {
        &["duffing", "gamma"]
    };
    for f in &forcing_levels {
        let p = DuffingParams {
            forcing: *f,
            ..params
        };
        hbm::validate(&p, &o).map_err(|e| match e {
            HbmError::InvalidParameter(m) => src.error(model_key, m),
            other => src.error(&["hbm"], other.to_string()),
        })?;
    }
    let overlay = match r.overlay {
        Some(f) => {
            let p = src
                .path
                .parent()
                .unwrap_or(std::path::Path::new("."))
                .join(f);
            if !p.is_file() {
                return Err(src.error(
                    &k("overlay"),
                    format!(
                        "{} is not a file: give a sweep's summary.csv, relative to this config",
                        p.display()
                    ),
                ));
            }
            Some(p)
        }
        None => None,
    };
    Ok(HbmSpec {
        options: o,
        params,
        forcing_levels,
        overlay,
    })
}

/// The period integrator from `[integrator]` (see the module docs for the defaults).
fn integrator(
    src: &Source,
    raw: &RawConfig,
    spec: &RunSpec,
    o: &mut HbmOptions,
) -> Result<(), ConfigError> {
    let Some(ri) = raw.integrator.as_ref() else {
        return Ok(());
    };
    match ri.method {
        IntegratorMethod::Rk4 => {
            o.integrator = PeriodIntegrator::Rk4;
            if let Some(n) = ri.steps_per_period {
                o.steps_per_period =
                    check::count(src, &["integrator", "steps_per_period"], n, 8, 1_000_000)?
                        as usize;
            }
        }
        m => {
            o.integrator = if m == IntegratorMethod::Dopri5 {
                PeriodIntegrator::Dopri5
            } else {
                PeriodIntegrator::Dop853
            };
            o.adaptive.rtol = ri.rtol.unwrap_or(1e-12);
            o.adaptive.atol = ri.atol.unwrap_or(1e-12);
            o.adaptive.h_min = spec.integrator.adaptive.h_min.min(1e-12);
            if let Some(h) = ri.h_max {
                o.adaptive.h_max = h;
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::load_str;
    use crate::hbm::Method;
    use std::path::Path;

    const BASE: &str = "[duffing]\ngamma = 0.0228\nalpha1 = 0.6457\nalpha2 = 0.0716\nF = 0.0358\n";

    fn parse_text(text: &str) -> Result<HbmSpec, ConfigError> {
        match load_str(Path::new("x.toml"), text, crate::config::Command::Hbm)?.task {
            crate::config::Task::Hbm { hbm, .. } => Ok(hbm),
            other => panic!("not an hbm task: {other:?}"),
        }
    }

    fn parse(extra: &str) -> Result<HbmSpec, ConfigError> {
        parse_text(&format!("{BASE}{extra}"))
    }

    #[test]
    fn defaults_and_levels() {
        let s =
            parse("[hbm]\nomega_min = 0.4\nomega_max = 1.4\nforcing_levels = [0.0143, 0.0358]\n")
                .unwrap();
        assert_eq!(s.forcing_levels, vec![0.0143, 0.0358]);
        assert_eq!(s.options.method, Method::Single);
        assert_eq!(s.params_at(0).forcing, 0.0143);
        assert_eq!(s.options.integrator, PeriodIntegrator::Rk4);
        assert_eq!(s.options.steps_per_period, 1024);
        let s = parse("").unwrap();
        assert_eq!(s.forcing_levels, vec![0.0358]);
    }

    #[test]
    fn integrator_table_is_used() {
        let s = parse(
            "[integrator]\nmethod = \"dop853\"\nrtol = 1e-11\n[hbm]\nmethod = \"shooting\"\n",
        )
        .unwrap();
        assert_eq!(s.options.integrator, PeriodIntegrator::Dop853);
        assert_eq!(s.options.adaptive.rtol, 1e-11);
        assert_eq!(s.options.adaptive.atol, 1e-12);
        let s = parse("[integrator]\nmethod = \"rk4\"\nsteps_per_period = 512\n").unwrap();
        assert_eq!(s.options.steps_per_period, 512);
    }

    #[test]
    fn errors_name_their_key() {
        let e = parse("[hbm]\nharmonics = 0\n").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("hbm.harmonics"), "{e}");
        assert!(e.position.is_some());
        let e = parse("[hbm]\nomega_min = 1.5\nomega_max = 1.0\n").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("hbm.omega_max"), "{e}");
        let e = parse("[hbm]\nforcing_levels = []\n").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("hbm.forcing_levels"), "{e}");
        let e = parse("[hbm]\nmethod = \"triple\"\n").unwrap_err();
        assert!(e.message.contains("unknown variant"), "{e}");
        let e = parse("[hbm]\nharmonic = 3\n").unwrap_err();
        assert!(e.message.contains("unknown field"), "{e}");
        let e = parse("[hbm]\nds0 = 1.0\n").unwrap_err();
        assert_eq!(e.key.as_deref(), Some("hbm.ds0"), "{e}");
        // γ = 0 passes [duffing] (non-negative) but not the balance.
        let text = BASE.replace("gamma = 0.0228", "gamma = 0.0");
        let e = parse_text(&text).unwrap_err();
        assert_eq!(e.key.as_deref(), Some("duffing.gamma"), "{e}");
        assert!(e.message.contains("must be > 0"), "{e}");
    }
}
