//! The Abkowitz coefficients of Eq 5 and the ship's rigid-body data, in the prime system.

use serde::{Deserialize, Serialize};

/// Every coefficient of the Abkowitz expansion (Eq 5), nondimensional (prime system, Table 1).
///
/// Field names follow the paper with `d` for δ (rudder angle) and `dot` for a time derivative:
/// `Y_rrv` multiplies `r² v`, `N_vdot` multiplies `v'`. Each coefficient includes its `1/n!`
/// factor. `u` in the expansion is the surge *perturbation* `u − u0` (ERRATA 3). A coefficient
/// missing from a config is 0.
#[allow(non_snake_case)]
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Coefficients {
    /// X term in constant surge force (usually balanced by thrust).
    pub X_0: f64,
    /// X term in added mass in surge (acceleration derivative, on the mass side).
    pub X_udot: f64,
    /// X term in u.
    pub X_u: f64,
    /// X term in u^2.
    pub X_uu: f64,
    /// X term in v^2.
    pub X_vv: f64,
    /// X term in r^2.
    pub X_rr: f64,
    /// X term in δ^2.
    pub X_dd: f64,
    /// X term in r v.
    pub X_rv: f64,
    /// X term in r δ (printed X_{rδr}δ, ERRATA 3).
    pub X_rd: f64,
    /// X term in v δ.
    pub X_vd: f64,
    /// X term in u^3.
    pub X_uuu: f64,
    /// X term in v^2 u (printed X_vvv, ERRATA 3).
    pub X_vvu: f64,
    /// X term in r^2 u (printed X_rrr, ERRATA 3).
    pub X_rru: f64,
    /// X term in δ^2 u.
    pub X_ddu: f64,
    /// X term in r v u.
    pub X_rvu: f64,
    /// X term in r δ u.
    pub X_rdu: f64,
    /// X term in v δ u.
    pub X_vdu: f64,
    /// sway force term in constant term.
    pub Y_0: f64,
    /// sway force term in u.
    pub Y_u: f64,
    /// sway force term in v.
    pub Y_v: f64,
    /// sway force term in r.
    pub Y_r: f64,
    /// sway force term in δ.
    pub Y_d: f64,
    /// sway force term in v' (added mass, on the mass side).
    pub Y_vdot: f64,
    /// sway force term in r' (added mass, on the mass side).
    pub Y_rdot: f64,
    /// sway force term in u^2.
    pub Y_uu: f64,
    /// sway force term in v u.
    pub Y_vu: f64,
    /// sway force term in r u.
    pub Y_ru: f64,
    /// sway force term in δ u.
    pub Y_du: f64,
    /// sway force term in v^3.
    pub Y_vvv: f64,
    /// sway force term in r^3.
    pub Y_rrr: f64,
    /// sway force term in δ^3.
    pub Y_ddd: f64,
    /// sway force term in r^2 δ.
    pub Y_rrd: f64,
    /// sway force term in δ^2 r.
    pub Y_ddr: f64,
    /// sway force term in r^2 v.
    pub Y_rrv: f64,
    /// sway force term in v^2 r.
    pub Y_vvr: f64,
    /// sway force term in δ^2 v.
    pub Y_ddv: f64,
    /// sway force term in v^2 δ.
    pub Y_vvd: f64,
    /// sway force term in δ v r.
    pub Y_dvr: f64,
    /// sway force term in v u^2.
    pub Y_vuu: f64,
    /// sway force term in r u^2.
    pub Y_ruu: f64,
    /// sway force term in δ u^2.
    pub Y_duu: f64,
    /// yaw moment term in constant term.
    pub N_0: f64,
    /// yaw moment term in u.
    pub N_u: f64,
    /// yaw moment term in v.
    pub N_v: f64,
    /// yaw moment term in r.
    pub N_r: f64,
    /// yaw moment term in δ.
    pub N_d: f64,
    /// yaw moment term in v' (added mass, on the mass side).
    pub N_vdot: f64,
    /// yaw moment term in r' (added mass, on the mass side).
    pub N_rdot: f64,
    /// yaw moment term in u^2.
    pub N_uu: f64,
    /// yaw moment term in v u.
    pub N_vu: f64,
    /// yaw moment term in r u.
    pub N_ru: f64,
    /// yaw moment term in δ u.
    pub N_du: f64,
    /// yaw moment term in v^3.
    pub N_vvv: f64,
    /// yaw moment term in r^3.
    pub N_rrr: f64,
    /// yaw moment term in δ^3.
    pub N_ddd: f64,
    /// yaw moment term in r^2 δ.
    pub N_rrd: f64,
    /// yaw moment term in δ^2 r.
    pub N_ddr: f64,
    /// yaw moment term in r^2 v.
    pub N_rrv: f64,
    /// yaw moment term in v^2 r.
    pub N_vvr: f64,
    /// yaw moment term in δ^2 v.
    pub N_ddv: f64,
    /// yaw moment term in v^2 δ.
    pub N_vvd: f64,
    /// yaw moment term in δ v r.
    pub N_dvr: f64,
    /// yaw moment term in v u^2.
    pub N_vuu: f64,
    /// yaw moment term in r u^2.
    pub N_ruu: f64,
    /// yaw moment term in δ u^2.
    pub N_duu: f64,
}

impl Coefficients {
    /// The names of all coefficients, in declaration order.
    pub const NAMES: [&'static str; 65] = [
        "X_0", "X_udot", "X_u", "X_uu", "X_vv", "X_rr", "X_dd", "X_rv", "X_rd", "X_vd", "X_uuu",
        "X_vvu", "X_rru", "X_ddu", "X_rvu", "X_rdu", "X_vdu", "Y_0", "Y_u", "Y_v", "Y_r", "Y_d",
        "Y_vdot", "Y_rdot", "Y_uu", "Y_vu", "Y_ru", "Y_du", "Y_vvv", "Y_rrr", "Y_ddd", "Y_rrd",
        "Y_ddr", "Y_rrv", "Y_vvr", "Y_ddv", "Y_vvd", "Y_dvr", "Y_vuu", "Y_ruu", "Y_duu", "N_0",
        "N_u", "N_v", "N_r", "N_d", "N_vdot", "N_rdot", "N_uu", "N_vu", "N_ru", "N_du", "N_vvv",
        "N_rrr", "N_ddd", "N_rrd", "N_ddr", "N_rrv", "N_vvr", "N_ddv", "N_vvd", "N_dvr", "N_vuu",
        "N_ruu", "N_duu",
    ];

    /// Every coefficient with its name, in declaration order.
    pub fn entries(&self) -> [(&'static str, f64); 65] {
        [
            ("X_0", self.X_0),
            ("X_udot", self.X_udot),
            ("X_u", self.X_u),
            ("X_uu", self.X_uu),
            ("X_vv", self.X_vv),
            ("X_rr", self.X_rr),
            ("X_dd", self.X_dd),
            ("X_rv", self.X_rv),
            ("X_rd", self.X_rd),
            ("X_vd", self.X_vd),
            ("X_uuu", self.X_uuu),
            ("X_vvu", self.X_vvu),
            ("X_rru", self.X_rru),
            ("X_ddu", self.X_ddu),
            ("X_rvu", self.X_rvu),
            ("X_rdu", self.X_rdu),
            ("X_vdu", self.X_vdu),
            ("Y_0", self.Y_0),
            ("Y_u", self.Y_u),
            ("Y_v", self.Y_v),
            ("Y_r", self.Y_r),
            ("Y_d", self.Y_d),
            ("Y_vdot", self.Y_vdot),
            ("Y_rdot", self.Y_rdot),
            ("Y_uu", self.Y_uu),
            ("Y_vu", self.Y_vu),
            ("Y_ru", self.Y_ru),
            ("Y_du", self.Y_du),
            ("Y_vvv", self.Y_vvv),
            ("Y_rrr", self.Y_rrr),
            ("Y_ddd", self.Y_ddd),
            ("Y_rrd", self.Y_rrd),
            ("Y_ddr", self.Y_ddr),
            ("Y_rrv", self.Y_rrv),
            ("Y_vvr", self.Y_vvr),
            ("Y_ddv", self.Y_ddv),
            ("Y_vvd", self.Y_vvd),
            ("Y_dvr", self.Y_dvr),
            ("Y_vuu", self.Y_vuu),
            ("Y_ruu", self.Y_ruu),
            ("Y_duu", self.Y_duu),
            ("N_0", self.N_0),
            ("N_u", self.N_u),
            ("N_v", self.N_v),
            ("N_r", self.N_r),
            ("N_d", self.N_d),
            ("N_vdot", self.N_vdot),
            ("N_rdot", self.N_rdot),
            ("N_uu", self.N_uu),
            ("N_vu", self.N_vu),
            ("N_ru", self.N_ru),
            ("N_du", self.N_du),
            ("N_vvv", self.N_vvv),
            ("N_rrr", self.N_rrr),
            ("N_ddd", self.N_ddd),
            ("N_rrd", self.N_rrd),
            ("N_ddr", self.N_ddr),
            ("N_rrv", self.N_rrv),
            ("N_vvr", self.N_vvr),
            ("N_ddv", self.N_ddv),
            ("N_vvd", self.N_vvd),
            ("N_dvr", self.N_dvr),
            ("N_vuu", self.N_vuu),
            ("N_ruu", self.N_ruu),
            ("N_duu", self.N_duu),
        ]
    }
}

#[allow(non_snake_case)]
/// A ship: rigid-body data and hydrodynamic coefficients (prime system), plus the length and
/// speed that turn prime quantities into metres and seconds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Ship {
    /// Free-text name of the ship.
    #[serde(default)]
    pub name: String,
    /// Mass m' (prime system).
    pub m: f64,
    /// Yaw moment of inertia I_z' about the z axis (prime system).
    pub Iz: f64,
    /// Longitudinal position of the centre of gravity x_G' (prime system). Default 0.
    #[serde(default)]
    pub xG: f64,
    /// Steady forward speed u0' (prime system, normally 1). Default 1.
    #[serde(default = "one")]
    pub u0: f64,
    /// Length between perpendiculars in metres (for dimensional output).
    pub length_m: f64,
    /// Service speed U in m/s (for dimensional output).
    pub speed_mps: f64,
    /// The Abkowitz coefficients of Eq 5.
    #[serde(default)]
    pub coefficients: Coefficients,
}

fn one() -> f64 {
    1.0
}

impl Ship {
    /// The prime-system time unit L/U in seconds.
    pub fn time_unit_s(&self) -> f64 {
        self.length_m / self.speed_mps
    }
}
