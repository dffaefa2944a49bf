//! The integration methods, by name: the one enum every layer (config, sweep, run) uses.

use serde::{Deserialize, Serialize};

/// The integration method.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Method {
    /// Classic RK4, fixed step `T / steps_per_period`.
    Rk4,
    /// Dormand–Prince 5(4) with dense output (default).
    #[default]
    Dopri5,
    /// Dormand–Prince 8(5,3).
    Dop853,
}

impl Method {
    /// The name used in configs and reports.
    pub fn name(self) -> &'static str {
        match self {
            Method::Rk4 => "rk4",
            Method::Dopri5 => "dopri5",
            Method::Dop853 => "dop853",
        }
    }
}
