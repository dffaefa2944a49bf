//! Which parameter a sweep varies.

use super::ModelError;
use crate::models::{Duffing, DuffingParams};
use std::fmt;
use std::str::FromStr;

/// The swept parameter.
///
/// The first six are the coefficients of Eq 17 itself; the last four act on a ship-derived run
/// (Table 1 → Eq 17 through [`crate::ship::Chain`]) and are mapped to Eq 17 by the config layer,
/// since that needs the ship, the autopilot and the maneuvering curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SweepParameter {
    /// Forcing frequency Ω of Eq 17 (nondimensional).
    Omega,
    /// Forcing amplitude F of Eq 17.
    #[serde(rename = "F")]
    Forcing,
    /// Damping γ of Eq 17.
    Gamma,
    /// Linear stiffness α1 of Eq 17.
    Alpha1,
    /// Cubic stiffness α2 of Eq 17.
    Alpha2,
    /// Constant offset Δ of Eq 17.
    Delta,
    /// Proportional autopilot gain kp (ship-derived runs).
    Kp,
    /// Derivative autopilot gain kd (ship-derived runs).
    Kd,
    /// Wave-moment amplitude f (ship-derived runs; F = (F/f) · f, ERRATA 9).
    WaveAmplitude,
    /// Significant wave height H in metres of the sea state (ship-derived runs; f = H/2,
    /// ERRATA 10).
    WaveHeight,
}

/// A parameter name that is not one of [`SweepParameter::ALL`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "unknown sweep parameter {name:?}; expected one of {}",
    SweepParameter::names()
)]
pub struct UnknownParameter {
    /// The name given.
    pub name: String,
}

/// A swept parameter that the model being swept does not have.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "the parameter {param} is not a coefficient of Eq 17; it needs a ship-derived run \
     (sweepable directly: omega, F, gamma, alpha1, alpha2, delta)"
)]
pub struct NotAnEq17Parameter {
    /// The parameter.
    pub param: SweepParameter,
}

impl SweepParameter {
    /// Every parameter, in documentation order.
    pub const ALL: [SweepParameter; 10] = [
        SweepParameter::Omega,
        SweepParameter::Forcing,
        SweepParameter::Gamma,
        SweepParameter::Alpha1,
        SweepParameter::Alpha2,
        SweepParameter::Delta,
        SweepParameter::Kp,
        SweepParameter::Kd,
        SweepParameter::WaveAmplitude,
        SweepParameter::WaveHeight,
    ];

    /// The name used in configs and CSV files (`"omega"`, `"F"`, …).
    pub fn name(self) -> &'static str {
        match self {
            SweepParameter::Omega => "omega",
            SweepParameter::Forcing => "F",
            SweepParameter::Gamma => "gamma",
            SweepParameter::Alpha1 => "alpha1",
            SweepParameter::Alpha2 => "alpha2",
            SweepParameter::Delta => "delta",
            SweepParameter::Kp => "kp",
            SweepParameter::Kd => "kd",
            SweepParameter::WaveAmplitude => "wave_amplitude",
            SweepParameter::WaveHeight => "wave_height",
        }
    }

    /// An axis label with the symbol and unit (`"Ω [-]"`, `"H [m]"`).
    pub fn label(self) -> &'static str {
        match self {
            SweepParameter::Omega => "Ω [-]",
            SweepParameter::Forcing => "F [-]",
            SweepParameter::Gamma => "γ [-]",
            SweepParameter::Alpha1 => "α1 [-]",
            SweepParameter::Alpha2 => "α2 [-]",
            SweepParameter::Delta => "Δ [-]",
            SweepParameter::Kp => "kp [-]",
            SweepParameter::Kd => "kd [-]",
            SweepParameter::WaveAmplitude => "f [m]",
            SweepParameter::WaveHeight => "H [m]",
        }
    }

    /// The accepted names, comma-separated, for error messages.
    pub fn names() -> String {
        Self::ALL.map(|p| p.name()).join(", ")
    }

    /// Whether this is a coefficient of Eq 17 (sweepable without a ship).
    pub fn is_eq17(self) -> bool {
        matches!(
            self,
            SweepParameter::Omega
                | SweepParameter::Forcing
                | SweepParameter::Gamma
                | SweepParameter::Alpha1
                | SweepParameter::Alpha2
                | SweepParameter::Delta
        )
    }

    /// Eq 17 with this parameter set to `value` and the rest from `(p, omega)`.
    pub fn apply(
        self,
        mut p: DuffingParams,
        mut omega: f64,
        value: f64,
    ) -> Result<Duffing, NotAnEq17Parameter> {
        match self {
            SweepParameter::Omega => omega = value,
            SweepParameter::Forcing => p.forcing = value,
            SweepParameter::Gamma => p.gamma = value,
            SweepParameter::Alpha1 => p.alpha1 = value,
            SweepParameter::Alpha2 => p.alpha2 = value,
            SweepParameter::Delta => p.delta = value,
            _ => return Err(NotAnEq17Parameter { param: self }),
        }
        Ok(Duffing::new(p, omega))
    }

    /// A model factory for [`crate::sweep::run`] that sweeps this coefficient of Eq 17 around
    /// `(p, omega)`. Fails for the ship-derived parameters. Ω must stay positive: a value
    /// `Ω ≤ 0` gives a model error for that point.
    pub fn duffing_factory(
        self,
        p: DuffingParams,
        omega: f64,
    ) -> Result<impl Fn(f64) -> Result<Duffing, ModelError> + Sync + Clone, NotAnEq17Parameter>
    {
        // Check once, so that each point only fails for its own value.
        self.apply(p, omega, 0.0)?;
        Ok(move |v: f64| {
            let m = self.apply(p, omega, v)?;
            if !(m.omega > 0.0 && m.omega.is_finite()) {
                return Err(ModelError::Omega(m.omega));
            }
            Ok(m)
        })
    }
}

impl fmt::Display for SweepParameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SweepParameter {
    type Err = UnknownParameter;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| UnknownParameter { name: s.into() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const P: DuffingParams = DuffingParams {
        gamma: 0.05,
        alpha1: 0.1,
        alpha2: 0.5,
        delta: 0.01,
        forcing: 0.5,
    };

    #[test]
    fn names_round_trip() {
        for p in SweepParameter::ALL {
            assert_eq!(p.name().parse::<SweepParameter>().unwrap(), p);
        }
        let e = "Omega".parse::<SweepParameter>().unwrap_err().to_string();
        assert!(e.contains("omega, F, gamma"), "{e}");
    }

    #[test]
    fn apply_sets_exactly_one_coefficient() {
        let m = SweepParameter::Omega.apply(P, 1.0, 0.7).unwrap();
        assert_eq!((m.p, m.omega), (P, 0.7));
        let m = SweepParameter::Alpha2.apply(P, 1.0, 0.7).unwrap();
        assert_eq!(m.p.alpha2, 0.7);
        assert_eq!(DuffingParams { alpha2: 0.5, ..m.p }, P, "others unchanged");
        assert_eq!(
            SweepParameter::Forcing
                .apply(P, 1.0, 0.2)
                .unwrap()
                .p
                .forcing,
            0.2
        );
        assert_eq!(
            SweepParameter::Gamma.apply(P, 1.0, 0.2).unwrap().p.gamma,
            0.2
        );
        assert_eq!(
            SweepParameter::Alpha1.apply(P, 1.0, 0.2).unwrap().p.alpha1,
            0.2
        );
        assert_eq!(
            SweepParameter::Delta.apply(P, 1.0, 0.2).unwrap().p.delta,
            0.2
        );
        assert!(SweepParameter::Kp.apply(P, 1.0, 0.2).is_err());
        assert!(SweepParameter::WaveHeight.duffing_factory(P, 1.0).is_err());
        let f = SweepParameter::Omega.duffing_factory(P, 1.0).unwrap();
        assert!(f(0.0).is_err());
        assert_eq!(f(0.3).unwrap().omega, 0.3);
    }
}
