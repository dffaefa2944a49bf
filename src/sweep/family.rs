//! The models of a sweep: a one-parameter family of Eq 17, with one coefficient varied directly
//! or one input of the ship's parameter chain (kp, kd, the wave amplitude or height) varied and
//! the chain re-evaluated at each value.

use super::param::SweepParameter;
use crate::models::{Duffing, DuffingParams};
use crate::ship::{Autopilot, Chain, ChainError, ChainOptions, ManeuveringCurve, Ship};

/// The ship-derived model a family varies: the chain's inputs and its evaluation at the base
/// values.
#[derive(Debug, Clone, PartialEq)]
pub struct ShipBase {
    /// The ship data.
    pub ship: Ship,
    /// The autopilot at the base values.
    pub autopilot: Autopilot,
    /// H(r).
    pub curve: ManeuveringCurve,
    /// Chain options (T3 sign).
    pub options: ChainOptions,
    /// The chain at the base values.
    pub chain: Chain,
    /// The wave-moment amplitude f of Eq 15 at the base values.
    pub f: f64,
}

/// Why a family has no model at a value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FamilyError {
    /// The parameter varies an input of the ship's chain, and the family has no ship.
    #[error("the parameter {0} needs a ship-derived run ([ship])")]
    NotShipDerived(SweepParameter),
    /// The parameter chain has no solution at this value.
    #[error("the parameter chain fails at {parameter} = {value}: {source}")]
    Chain {
        /// The swept parameter.
        parameter: SweepParameter,
        /// Its value.
        value: f64,
        /// Why the chain fails.
        source: ChainError,
    },
    /// The family does not sweep Ω and has no fixed Ω.
    #[error("no forcing frequency: Omega is neither swept nor given")]
    NoOmega,
}

/// A one-parameter family of Eq 17 models, built once per sweep ([`Family::model`] at each
/// grid value). The values themselves (Ω > 0, F ≥ 0, ...) are checked where they are parsed;
/// the family only fails where the ship's parameter chain does.
#[derive(Debug, Clone, PartialEq)]
pub struct Family {
    parameter: SweepParameter,
    base: DuffingParams,
    omega: Option<f64>,
    ship: Option<ShipBase>,
}

impl Family {
    /// The family varying `parameter` from Eq 17's `base` coefficients at forcing frequency
    /// `omega` (`None` when Ω is the swept parameter); `ship` is the ship-derived model behind
    /// `base`, if any (needed for kp, kd, wave_amplitude, wave_height).
    pub fn new(
        parameter: SweepParameter,
        base: DuffingParams,
        omega: Option<f64>,
        ship: Option<ShipBase>,
    ) -> Self {
        Self {
            parameter,
            base,
            omega,
            ship,
        }
    }

    /// The swept parameter.
    pub fn parameter(&self) -> SweepParameter {
        self.parameter
    }

    /// Eq 17 at parameter value `v`.
    pub fn model(&self, v: f64) -> Result<Duffing, FamilyError> {
        use SweepParameter as P;
        let omega = match (self.parameter, self.omega) {
            (P::Omega, _) => v,
            (_, Some(w)) => w,
            (_, None) => return Err(FamilyError::NoOmega),
        };
        let p = match self.parameter {
            p @ (P::Kp | P::Kd | P::WaveAmplitude | P::WaveHeight) => p,
            eq17 => {
                return eq17
                    .apply(self.base, omega, v)
                    .map_err(|e| FamilyError::NotShipDerived(e.param));
            }
        };
        let s = self.ship.as_ref().ok_or(FamilyError::NotShipDerived(p))?;
        let chain_at = |autopilot: Autopilot| {
            Chain::new(&s.ship, &autopilot, &s.curve, &s.options).map_err(|source| {
                FamilyError::Chain {
                    parameter: p,
                    value: v,
                    source,
                }
            })
        };
        let params = match p {
            P::Kp => chain_at(Autopilot {
                kp: v,
                ..s.autopilot
            })?
            .duffing_params(s.f),
            P::Kd => chain_at(Autopilot {
                kd: v,
                ..s.autopilot
            })?
            .duffing_params(s.f),
            P::WaveAmplitude => s.chain.duffing_params(v),
            _ => s.chain.duffing_params(v / 2.0),
        };
        Ok(Duffing::new(params, omega))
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
    fn eq17_parameters_vary_one_coefficient() {
        let f = Family::new(SweepParameter::Omega, P, None, None);
        assert_eq!(f.model(1.2).unwrap(), Duffing::new(P, 1.2));
        let f = Family::new(SweepParameter::Alpha2, P, Some(0.8), None);
        let m = f.model(0.7).unwrap();
        assert_eq!((m.p.alpha2, m.p.gamma, m.omega), (0.7, 0.05, 0.8));
        let f = Family::new(SweepParameter::Forcing, P, None, None);
        assert_eq!(f.model(0.2), Err(FamilyError::NoOmega));
    }

    #[test]
    fn chain_inputs_need_a_ship_and_rebuild_the_chain() {
        let f = Family::new(SweepParameter::Kp, P, Some(1.0), None);
        assert_eq!(
            f.model(1.9),
            Err(FamilyError::NotShipDerived(SweepParameter::Kp))
        );
        let ship = crate::abkowitz::presets::container_paper();
        let autopilot = Autopilot {
            kp: 1.9,
            kd: 0.1986,
            law: crate::ship::PdLaw::Paper,
        };
        let curve = ManeuveringCurve::PAPER;
        let options = ChainOptions::default();
        let chain = Chain::new(&ship, &autopilot, &curve, &options).unwrap();
        let base = ShipBase {
            ship: ship.clone(),
            autopilot,
            curve,
            options,
            chain,
            f: 0.5,
        };
        let fam = |p| Family::new(p, chain.duffing_params(0.5), Some(0.9), Some(base.clone()));
        // At the base gains the family gives the base model, bit for bit.
        assert_eq!(
            fam(SweepParameter::Kp).model(1.9).unwrap(),
            Duffing::new(chain.duffing_params(0.5), 0.9)
        );
        // Another gain is the chain evaluated there.
        let other = Chain::new(
            &ship,
            &Autopilot {
                kd: 0.3,
                ..autopilot
            },
            &curve,
            &options,
        )
        .unwrap();
        assert_eq!(
            fam(SweepParameter::Kd).model(0.3).unwrap().p,
            other.duffing_params(0.5)
        );
        // The wave height is twice the amplitude (ERRATA 10).
        assert_eq!(
            fam(SweepParameter::WaveHeight).model(3.0).unwrap(),
            fam(SweepParameter::WaveAmplitude).model(1.5).unwrap()
        );
    }
}
