//! The two container-ship data sets (Son & Nomoto 1981/82) as Rust values, for tests, benches
//! and examples. The TOML presets in `configs/ships/` carry the same numbers.

use crate::ship::{Coefficients, Ship};

/// Table 1 of the paper as the paper used it (ERRATA 1): no added mass, `Y_r = 0.00242`,
/// `N_r = −0.00242`, with every nonlinear coefficient of Table 1. Reproduces Table 2.
pub fn container_paper() -> Ship {
    Ship {
        name: "container (paper Table 1)".into(),
        m: 0.00792,
        Iz: 45.6e-5,
        xG: 0.0,
        u0: 1.0,
        length_m: 175.0,
        speed_mps: 15.0,
        coefficients: Coefficients {
            X_uu: -0.0004226,
            X_vv: -0.00386,
            X_rr: 0.00020,
            X_rv: -0.00311,
            Y_v: -0.0116,
            Y_r: 0.00242,
            Y_d: -0.002578,
            Y_vvv: -0.109,
            Y_rrr: 0.00177,
            Y_rrv: -0.0405,
            Y_vvr: 0.0214,
            N_v: -0.0038545,
            N_r: -0.00242,
            N_d: 0.00126,
            N_vvv: 0.001492,
            N_rrr: -0.00229,
            ..Coefficients::default()
        },
    }
}

/// The same ship as in Fossen's MSS toolbox (ERRATA 2): added masses `m_x = 0.000238`,
/// `m_y = 0.007049`, `J_z = 0.000419`, `N_r = −0.00222`, `N_vvr = −0.0424`,
/// `N_rrv = 0.00156` (MSS's `N_vrr`), with the rudder derivatives of the linear model.
pub fn container_mss() -> Ship {
    let mut s = container_paper();
    s.name = "container (MSS)".into();
    let c = &mut s.coefficients;
    c.X_udot = -0.000238;
    c.Y_vdot = -0.007049;
    c.N_rdot = -0.000419;
    c.N_r = -0.00222;
    c.N_vvr = -0.0424;
    c.N_rrv = 0.00156;
    s
}

/// A directionally unstable variant of the paper ship: `N_r` raised from −0.00242 to −0.0016.
///
/// Straight-line stability needs `det N = Y_v N_r + N_v (m u0 − Y_r) > 0` for the linear damping
/// matrix N of Eq 8 (with `x_G = 0`); the paper ship has `det N = 6.87e-6`. The change makes it `−2.64e-6 < 0`, so `r/δ` has a negative slope at
/// `r = 0` and the cubic terms fold the steady-turn curve into an S.
pub fn container_unstable() -> Ship {
    let mut s = container_paper();
    s.name = "container, N_r = -0.0016 (directionally unstable)".into();
    s.coefficients.N_r = -0.0016;
    s
}
