//! One irregular sea as a run describes it: the spectrum and its parameters, the ship's speed
//! and heading, and how to realise it — the `[wave]` table of issue 15 (`spectrum`, `hs_m`,
//! `tp_s`, `gamma`, `heading_deg`, `components`, `seed`) as one plain value, validated by
//! [`SeaSpec::spectrum`] and [`SeaSpec::realise`].

use super::WaveError;
use super::realisation::{Realisation, RealisationOptions};
use super::spectrum::{
    Encounter, JONSWAP_GAMMA, JONSWAP_SIGMA_A, JONSWAP_SIGMA_B, Spectrum, SpectrumKind,
};

/// An irregular sea and its realisation. Keys as in a config's `[wave]` table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SeaSpec {
    /// `spectrum`: which spectrum. Default JONSWAP.
    pub spectrum: SpectrumKind,
    /// `hs_m`: significant wave height, m (> 0). A Table 3 sea state gives it through
    /// [`super::significant_height_of_band`].
    pub hs_m: f64,
    /// `tp_s`: peak period, s (> 0); required for Bretschneider and JONSWAP, not allowed for
    /// Pierson–Moskowitz (whose peak follows from `Hs`).
    pub tp_s: Option<f64>,
    /// `gamma`: JONSWAP's peak enhancement in `[1, 10]`; default 3.3; JONSWAP only.
    pub gamma: Option<f64>,
    /// `sigma_a`, `sigma_b`: JONSWAP's widths; defaults 0.07, 0.09; JONSWAP only.
    pub sigma: Option<(f64, f64)>,
    /// `heading_deg`: heading relative to the waves in `[−180, 360]`, 180 = head seas.
    /// Default 180.
    pub heading_deg: f64,
    /// `components`, `seed`, `omega_min_rad_s`, `omega_max_rad_s`: see
    /// [`RealisationOptions`].
    pub realisation: RealisationOptions,
}

impl Default for SeaSpec {
    fn default() -> Self {
        Self {
            spectrum: SpectrumKind::Jonswap,
            hs_m: 2.0,
            tp_s: Some(8.0),
            gamma: None,
            sigma: None,
            heading_deg: 180.0,
            realisation: RealisationOptions::default(),
        }
    }
}

impl SeaSpec {
    /// The validated spectrum.
    pub fn spectrum(&self) -> Result<Spectrum, WaveError> {
        let kind = self.spectrum.name();
        let only_jonswap = |name: &'static str| WaveError::NotApplicable {
            name,
            spectrum: kind,
            allowed: "only with spectrum = \"jonswap\"",
        };
        if self.spectrum != SpectrumKind::Jonswap {
            if self.gamma.is_some() {
                return Err(only_jonswap("gamma"));
            }
            if self.sigma.is_some() {
                return Err(only_jonswap("sigma_a"));
            }
        }
        let tp = || {
            self.tp_s.ok_or(WaveError::MissingParameter {
                name: "tp_s",
                spectrum: kind,
            })
        };
        match self.spectrum {
            SpectrumKind::PiersonMoskowitz => {
                if self.tp_s.is_some() {
                    return Err(WaveError::NotApplicable {
                        name: "tp_s",
                        spectrum: kind,
                        allowed: "omit it (the peak follows from hs_m) or use spectrum = \
                                  \"bretschneider\"",
                    });
                }
                Spectrum::pierson_moskowitz(self.hs_m)
            }
            SpectrumKind::Bretschneider => Spectrum::bretschneider(self.hs_m, tp()?),
            SpectrumKind::Jonswap => {
                let (sa, sb) = self.sigma.unwrap_or((JONSWAP_SIGMA_A, JONSWAP_SIGMA_B));
                Spectrum::jonswap_with_widths(
                    self.hs_m,
                    tp()?,
                    self.gamma.unwrap_or(JONSWAP_GAMMA),
                    sa,
                    sb,
                )
            }
        }
    }

    /// The realisation as met by a ship at `speed_mps` on [`SeaSpec::heading_deg`] (frequencies
    /// are encounter frequencies in rad/s; see [`Realisation::encountered`]).
    pub fn realise(&self, speed_mps: f64) -> Result<Realisation, WaveError> {
        let encounter = Encounter::new(speed_mps, self.heading_deg)?;
        let spectrum = self.spectrum()?;
        Ok(Realisation::from_spectrum(&spectrum, &self.realisation)?.encountered(&encounter))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parameters_per_spectrum() {
        let j = SeaSpec::default();
        assert_eq!(j.spectrum().unwrap().gamma(), 3.3);
        let pm = SeaSpec {
            spectrum: SpectrumKind::PiersonMoskowitz,
            tp_s: None,
            ..j
        };
        assert!(pm.spectrum().is_ok());
        let e = SeaSpec {
            tp_s: Some(8.0),
            ..pm
        }
        .spectrum()
        .unwrap_err();
        assert!(e.to_string().contains("tp_s"), "{e}");
        let b = SeaSpec {
            spectrum: SpectrumKind::Bretschneider,
            tp_s: None,
            ..j
        };
        let e = b.spectrum().unwrap_err();
        assert!(
            matches!(e, WaveError::MissingParameter { name: "tp_s", .. }),
            "{e}"
        );
        let e = SeaSpec {
            gamma: Some(2.0),
            tp_s: Some(8.0),
            ..b
        }
        .spectrum()
        .unwrap_err();
        assert!(
            matches!(e, WaveError::NotApplicable { name: "gamma", .. }),
            "{e}"
        );
    }

    #[test]
    fn realise_at_rest_is_the_plain_realisation() {
        let s = SeaSpec::default();
        let r = s.realise(0.0).unwrap();
        let plain = Realisation::from_spectrum(&s.spectrum().unwrap(), &s.realisation).unwrap();
        assert_eq!(r, plain);
        let e = SeaSpec {
            heading_deg: 400.0,
            ..s
        }
        .realise(5.0)
        .unwrap_err();
        assert!(e.to_string().contains("heading_deg"), "{e}");
    }
}
