//! Irregular seas (issue 15): the target spectra against closed forms, realisations against
//! their target, determinism, the irregular Eq 17 against the regular one, the linear
//! oscillator's response variance against `∫ |H|² S_F dω`, response statistics of analytic
//! signals, and typed errors for bad parameters.

use std::f64::consts::{PI, TAU};
use yawdyn::analysis::spectrum::{SpectrumOptions, power_spectrum};
use yawdyn::integrate::{
    AdaptiveOptions, Dopri5, DriveOptions, OdeSystem, Rk4, Sampler, State, Stepper, integrate,
};
use yawdyn::models::{Duffing, DuffingParams, IrregularDuffing, IrregularReducedYaw, ReducedYaw};
use yawdyn::ship::{Autopilot, Chain, ChainOptions, ManeuveringCurve, PdLaw, Ship};
use yawdyn::waves::{
    Encounter, EncounterSpectrum, GRAVITY, Realisation, RealisationOptions, Spectrum, WaveError,
    WaveForcing, response_stats, significant_height_of_band,
};

// ---------------------------------------------------------------------------------------------
// Helpers

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// Composite Simpson on `[a, b]` with `n` (even) intervals.
fn simpson(f: impl Fn(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    let h = (b - a) / n as f64;
    let mut s = f(a) + f(b);
    for k in 1..n {
        s += f(a + k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// The states at `t_k = t_first + k dt`, `k < count`, of `sys` from rest at `t = 0`.
fn trajectory<S: OdeSystem<2>, St: Stepper<2>>(
    sys: &S,
    stepper: &mut St,
    t_first: f64,
    dt: f64,
    count: usize,
) -> Vec<State<2>> {
    sample(sys, stepper, State::<2>::zeros(), t_first, dt, count)
}

/// The states at `t_k = k dt`, `k < count`, of `sys` from `x0` at `t = 0`.
fn trajectory_from<S: OdeSystem<2>, St: Stepper<2>>(
    sys: &S,
    stepper: &mut St,
    x0: State<2>,
    dt: f64,
    count: usize,
) -> Vec<State<2>> {
    sample(sys, stepper, x0, 0.0, dt, count)
}

fn sample<S: OdeSystem<2>, St: Stepper<2>>(
    sys: &S,
    stepper: &mut St,
    x0: State<2>,
    t_first: f64,
    dt: f64,
    count: usize,
) -> Vec<State<2>> {
    let mut obs = Sampler::new(t_first, dt, count);
    let t_end = t_first + (count - 1) as f64 * dt;
    integrate(
        sys,
        stepper,
        0.0,
        &x0,
        t_end,
        &mut obs,
        &DriveOptions::default(),
    )
    .unwrap();
    assert_eq!(obs.samples.len(), count);
    obs.samples.into_iter().map(|(_, x)| x).collect()
}

// ---------------------------------------------------------------------------------------------
// Target spectra

#[test]
fn hs_is_four_sqrt_m0() {
    // Exact for PM (B = 4A/Hs²) and Bretschneider (A = 5/16 Hs² ωp⁴, B = 5/4 ωp⁴).
    for s in [
        Spectrum::pierson_moskowitz(3.2).unwrap(),
        Spectrum::bretschneider(3.2, 9.5).unwrap(),
        Spectrum::pierson_moskowitz_wind(20.0).unwrap(),
    ] {
        let hs = 4.0 * s.m0().sqrt();
        assert!(
            rel(hs, s.significant_height()) < 1e-10,
            "{:?}: {hs}",
            s.kind()
        );
    }
    // JONSWAP's A_γ = 1 - 0.287 ln γ normalises to about 1 % for 1 <= γ <= 7.
    for gamma in [1.0, 2.0, 3.3, 5.0, 7.0] {
        for tp in [6.0, 10.0, 14.0] {
            let s = Spectrum::jonswap(2.5, tp, gamma).unwrap();
            let hs = 4.0 * s.m0().sqrt();
            assert!(rel(hs, 2.5) < 0.01, "gamma {gamma}, Tp {tp}: Hs = {hs}");
        }
    }
}

#[test]
fn bretschneider_mean_periods() {
    // Closed forms of the Bretschneider shape (B = 5/4 ωp⁴): the mean period
    // T1 = 2π m0/m1 = Tp / ((5/4)^(1/4) Γ(3/4)) = 0.7718 Tp and the zero-crossing period
    // Tz = 2π sqrt(m0/m2) = Tp / ((5/4)^(1/4) π^(1/4)) = 0.7104 Tp (the ITTC relations
    // T1 = 0.772 Tp, Tz = 0.710 Tp).
    let gamma_3_4 = 1.225_416_702_465_177_6;
    let c = 1.25f64.powf(0.25);
    for tp in [5.0, 8.0, 12.0] {
        let s = Spectrum::bretschneider(2.0, tp).unwrap();
        let m0 = s.m0();
        let m1 = s.moment(1, 0.0, f64::INFINITY);
        let m2 = s.moment(2, 0.0, f64::INFINITY);
        assert!(rel(TAU * m0 / m1 / tp, 1.0 / (c * gamma_3_4)) < 1e-10);
        assert!(rel(TAU * (m0 / m2).sqrt() / tp, 1.0 / (c * PI.powf(0.25))) < 1e-10);
        assert!((1.0 / (c * gamma_3_4) - 0.7718).abs() < 1e-4);
        assert!((1.0 / (c * PI.powf(0.25)) - 0.7104).abs() < 1e-4);
    }
    assert!(s_inf_m4_diverges());
}

fn s_inf_m4_diverges() -> bool {
    Spectrum::bretschneider(1.0, 8.0)
        .unwrap()
        .moment(4, 0.0, f64::INFINITY)
        .is_infinite()
}

#[test]
fn pm_peak_frequency() {
    // ωp = (4β/5)^(1/4) g/U ≈ 0.877 g/U, found here as the maximum of the density on a grid.
    let u = 12.0;
    let s = Spectrum::pierson_moskowitz_wind(u).unwrap();
    let want = (0.8f64 * 0.74).powf(0.25) * GRAVITY / u;
    let (mut best, mut wbest) = (0.0, 0.0);
    for k in 1..200_000 {
        let w = k as f64 * 1e-5;
        let d = s.density(w);
        if d > best {
            best = d;
            wbest = w;
        }
    }
    assert!((wbest - want).abs() < 2e-5, "{wbest} vs {want}");
    assert!(rel(s.peak_frequency(), want) < 1e-12);
    // From Hs, the same spectrum.
    let h = Spectrum::pierson_moskowitz(s.significant_height()).unwrap();
    assert!(rel(h.peak_frequency(), want) < 1e-12);
}

#[test]
fn jonswap_is_peakier_than_bretschneider() {
    let b = Spectrum::bretschneider(2.0, 8.0).unwrap();
    let j = Spectrum::jonswap(2.0, 8.0, 3.3).unwrap();
    let wp = TAU / 8.0;
    // At the peak, S_J = A_γ γ S_B.
    let ratio = j.density(wp) / b.density(wp);
    assert!(rel(ratio, (1.0 - 0.287 * 3.3f64.ln()) * 3.3) < 1e-12);
    // Far from the peak the enhancement vanishes: S_J -> A_γ S_B.
    assert!(
        rel(
            j.density(3.0 * wp) / b.density(3.0 * wp),
            1.0 - 0.287 * 3.3f64.ln()
        ) < 1e-12
    );
}

#[test]
fn encounter_spectrum_conserves_energy() {
    let s = Spectrum::jonswap(3.0, 9.0, 3.3).unwrap();
    let wmax = 5.0 * s.peak_frequency();
    let m0 = s.moment(0, 0.0, wmax);
    // Head seas, bow quartering, and following seas below the turning point.
    for (u, beta, wmax) in [
        (8.0, 180.0, wmax),
        (8.0, 135.0, wmax),
        (0.0, 0.0, wmax),
        (3.0, 0.0, 1.2),
    ] {
        let e = Encounter::new(u, beta).unwrap();
        let es = EncounterSpectrum::new(s, e, wmax).unwrap();
        let m0e = simpson(|we| es.density(we), 0.0, es.omega_e_max(), 200_000);
        let m0 = if wmax == 1.2 {
            s.moment(0, 0.0, 1.2)
        } else {
            m0
        };
        assert!(rel(m0e, m0) < 1e-4, "U {u} beta {beta}: {m0e} vs {m0}");
    }
    // Following seas beyond the turning point g / (2 U cos β): refused.
    let e = Encounter::new(7.7, 0.0).unwrap();
    let err = EncounterSpectrum::new(s, e, wmax).unwrap_err();
    assert!(matches!(err, WaveError::EncounterNotMonotone { .. }));
    let msg = err.to_string();
    assert!(
        msg.contains("omega_max_rad_s") && msg.contains("heading_deg"),
        "{msg}"
    );
}

#[test]
fn sea_state_bands_give_hs_inside_the_band() {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/sea_states.toml"),
    )
    .unwrap();
    let table: toml::Table = text.parse().unwrap();
    let bands = table["sea_state"].as_array().unwrap();
    assert_eq!(bands.len(), 9);
    for b in bands {
        let name = b["name"].as_str().unwrap();
        let lo = b["height_min_m"].as_float().unwrap();
        let hi = b.get("height_max_m").and_then(|v| v.as_float());
        let rep = b.get("representative_height_m").and_then(|v| v.as_float());
        match significant_height_of_band(name, lo, rep) {
            Ok(hs) => {
                assert!(hs >= lo && hs <= hi.unwrap(), "{name}: {hs}");
                // A spectrum of that height: Hs = 4 sqrt(m0).
                let s = Spectrum::pierson_moskowitz(hs).unwrap();
                assert!(rel(4.0 * s.m0().sqrt(), hs) < 1e-10);
                if name == "rough" {
                    assert_eq!(hs, 3.2);
                }
            }
            Err(e) => {
                assert_eq!(name, "phenomenal");
                assert!(matches!(e, WaveError::OpenSeaStateBand { .. }));
                assert!(e.to_string().contains("hs_m"));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Realisations

#[test]
fn realised_elevation_matches_target_moments() {
    let s = Spectrum::jonswap(2.5, 9.0, 3.3).unwrap();
    let opts = RealisationOptions {
        components: 300,
        seed: 2026,
        ..Default::default()
    };
    let r = Realisation::from_spectrum(&s, &opts).unwrap();
    let (lo, hi) = r.omega_range;
    // The realisation's own moments against the target's over the cut-off range.
    for n in 0..3 {
        let want = s.moment(n, lo, hi);
        assert!(
            rel(r.moment(n), want) < 0.02,
            "m{n}: {} vs {want}",
            r.moment(n)
        );
    }
    // The sample spectrum of a long record: 2^16 samples, dt = 0.25 s (Nyquist 12.6 rad/s).
    let n = 1 << 16;
    let dt = 0.25;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
    let eta: Vec<f64> = t.iter().map(|&t| r.elevation(t)).collect();
    let sp = power_spectrum(&t, &eta, 1.0, &SpectrumOptions::default()).unwrap();
    let m = |k: i32| -> f64 {
        sp.omega
            .iter()
            .zip(&sp.power)
            .map(|(w, p)| w.powi(k) * p)
            .sum()
    };
    for k in 0..3 {
        let want = s.moment(k as u32, lo, hi);
        let got = m(k);
        assert!(rel(got, want) < 0.03, "sample m{k}: {got} vs target {want}");
    }
    let hs = 4.0 * m(0).sqrt();
    assert!(rel(hs, 2.5) < 0.03, "sample Hs = {hs}");
    // The spectrum's peak sits near ωp.
    let wpk = sp.omega[sp.peak_index()];
    assert!(
        (wpk - s.peak_frequency()).abs() < 0.1 * s.peak_frequency(),
        "{wpk}"
    );
}

#[test]
fn same_seed_same_bits_other_seed_other_record() {
    let s = Spectrum::bretschneider(2.0, 8.0).unwrap();
    let opts = RealisationOptions {
        components: 4,
        seed: 7,
        ..Default::default()
    };
    let a = Realisation::from_spectrum(&s, &opts).unwrap();
    let b = Realisation::from_spectrum(&s, &opts).unwrap();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(bits(&a.omega), bits(&b.omega));
    assert_eq!(bits(&a.phase), bits(&b.phase));
    assert_eq!(bits(&a.amplitude), bits(&b.amplitude));
    // Golden frequencies and phases for seed 7 (computed independently from the published
    // SplitMix64 / xoshiro256** algorithms): integer and IEEE arithmetic only, so these are
    // the same on every platform.
    let omega = [
        0x3ff0_2ff6_4cd1_53ec_u64,
        0x4000_2528_bdef_9c4c,
        0x4008_4861_8792_d6b0,
        0x4008_c6da_acb5_4d1b,
    ];
    let phase = [
        0x3ffc_05eb_da2f_17ae_u64,
        0x4018_a85d_679b_940f,
        0x4015_ef69_5e78_191a,
        0x3fe4_ff80_f27d_1afc,
    ];
    assert_eq!(bits(&a.omega), omega);
    assert_eq!(bits(&a.phase), phase);
    let c = Realisation::from_spectrum(&s, &RealisationOptions { seed: 8, ..opts }).unwrap();
    assert_ne!(bits(&a.phase), bits(&c.phase));
    assert_ne!(bits(&a.omega), bits(&c.omega));
}

#[test]
fn encountered_realisation_matches_encounter_spectrum() {
    // Head seas at 8 m/s: each component keeps its energy, its frequency moves to ω_e, and the
    // realisation's encounter moments match those of S_e(ω_e).
    let s = Spectrum::jonswap(3.0, 9.0, 3.3).unwrap();
    let r = Realisation::from_spectrum(
        &s,
        &RealisationOptions {
            components: 400,
            seed: 5,
            ..Default::default()
        },
    )
    .unwrap();
    let e = Encounter::new(8.0, 180.0).unwrap();
    let re = r.encountered(&e);
    assert_eq!(re.amplitude, r.amplitude);
    assert_eq!(re.moment(0), r.moment(0));
    let (lo, hi) = r.omega_range;
    let es = EncounterSpectrum::new(s, e, hi).unwrap();
    let (lo_e, hi_e) = re.omega_range;
    assert_eq!((lo_e, hi_e), (e.omega_e(lo), e.omega_e(hi)));
    for n in 0..3 {
        let want = simpson(|w| w.powi(n) * es.density(w), lo_e, hi_e, 100_000);
        let got = re.moment(n as u32);
        assert!(rel(got, want) < 0.02, "encounter m{n}: {got} vs {want}");
    }
    // m1 grows in head seas (the ship meets the waves more often).
    assert!(re.moment(1) > 1.2 * r.moment(1));
}

#[test]
fn record_does_not_repeat() {
    // Equally spaced frequencies would repeat after 2π/Δω; the random offsets prevent it.
    let s = Spectrum::bretschneider(2.0, 8.0).unwrap();
    let r = Realisation::from_spectrum(&s, &RealisationOptions::default()).unwrap();
    let period = TAU / r.d_omega;
    let mut diff = 0.0f64;
    for k in 0..200 {
        let t = k as f64 * 0.7;
        diff = diff.max((r.elevation(t) - r.elevation(t + period)).abs());
    }
    assert!(diff > 0.1 * r.significant_height(), "{diff}");
}

// ---------------------------------------------------------------------------------------------
// The irregular Eq 17

fn paper_params() -> DuffingParams {
    DuffingParams {
        gamma: 0.0228,
        alpha1: 0.6457,
        alpha2: 0.0716,
        delta: 0.0106,
        forcing: 0.0,
    }
}

#[test]
fn one_component_reproduces_regular_duffing() {
    // Slight sea, H = 1 m: f = 0.5 m, F = (F/f) f with F/f = α2 (ERRATA 9), Ω = 0.85.
    let p = paper_params();
    let f = 0.5;
    let omega = 0.85;
    let f_per_f = p.alpha2;
    let regular = Duffing::new(
        DuffingParams {
            forcing: f_per_f * f,
            ..p
        },
        omega,
    );
    let wave = Realisation::regular(f, omega)
        .unwrap()
        .forcing(f_per_f, 1.0)
        .unwrap();
    let irregular = IrregularDuffing::new(p, wave);
    let period = TAU / omega;
    let count = 401;
    let dt = period / 8.0;
    let a = trajectory(
        &regular,
        &mut Rk4::new(period / 64.0).unwrap(),
        0.0,
        dt,
        count,
    );
    let b = trajectory(
        &irregular,
        &mut Rk4::new(period / 64.0).unwrap(),
        0.0,
        dt,
        count,
    );
    let opts = AdaptiveOptions {
        rtol: 1e-10,
        atol: 1e-10,
        ..Default::default()
    };
    let c = trajectory(&regular, &mut Dopri5::new(opts).unwrap(), 0.0, dt, count);
    let d = trajectory(&irregular, &mut Dopri5::new(opts).unwrap(), 0.0, dt, count);
    let mut worst = 0.0f64;
    for k in 0..count {
        worst = worst.max((a[k] - b[k]).amax()).max((c[k] - d[k]).amax());
    }
    assert!(worst <= 1e-12, "max difference {worst}");
    // The response is not trivial, and the Jacobians agree.
    assert!(a.iter().map(|x| x[0].abs()).fold(0.0, f64::max) > 0.01);
    let x = State::<2>::new(0.3, -0.1);
    assert_eq!(regular.jacobian(&x), irregular.jacobian(&x));
}

#[test]
fn one_component_reproduces_regular_eq15() {
    let regular = ReducedYaw {
        a: [1.1, 0.45, 0.8, 0.05, 2.0, 0.01],
        f: 0.5,
        omega_bar: 0.9,
    };
    let wave = Realisation::regular(0.5, 0.9)
        .unwrap()
        .forcing(1.0, 1.0)
        .unwrap();
    let irregular = IrregularReducedYaw::new(&regular, wave);
    let period = TAU / 0.9;
    let a = trajectory(
        &regular,
        &mut Rk4::new(period / 64.0).unwrap(),
        0.0,
        period / 8.0,
        401,
    );
    let b = trajectory(
        &irregular,
        &mut Rk4::new(period / 64.0).unwrap(),
        0.0,
        period / 8.0,
        401,
    );
    let worst = a
        .iter()
        .zip(&b)
        .map(|(a, b)| (a - b).amax())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-12, "{worst}");
    assert!(a.iter().map(|x| x[0].abs()).fold(0.0, f64::max) > 0.01);
}

/// The paper's container ship and autopilot (the chain of Tables 1-2).
fn paper_chain() -> (Ship, Chain) {
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/ships/container-paper.toml"),
    )
    .unwrap();
    let ship: Ship = toml::from_str(&text).unwrap();
    let ap = Autopilot {
        kp: 1.9,
        kd: 0.1986,
        law: PdLaw::Paper,
    };
    let chain = Chain::new(
        &ship,
        &ap,
        &ManeuveringCurve::PAPER,
        &ChainOptions::default(),
    )
    .unwrap();
    (ship, chain)
}

#[test]
fn eq15_and_eq17_agree_under_the_same_irregular_sea() {
    // One physical sea (JONSWAP, Hs = 3.2 m "rough", Tp = 10 s, head seas at the ship's
    // 15 m/s), given to Eq 15 in the prime time t' = t_s U/L with factor 1 (its right side is
    // the wave amplitude), and to Eq 17 in t = sqrt(b11) t' with factor F/f. Eq 17 is Eq 15
    // rescaled exactly (r = y / a15^(1/3) - a14/(3 a15)), so r(t') = r_from_y(y(sqrt(b11) t')).
    let (ship, chain) = paper_chain();
    let sea = Spectrum::jonswap(3.2, 10.0, 3.3).unwrap();
    let r = Realisation::from_spectrum(
        &sea,
        &RealisationOptions {
            components: 50,
            seed: 1,
            ..Default::default()
        },
    )
    .unwrap()
    .encountered(&Encounter::new(ship.speed_mps, 180.0).unwrap());
    let tu = ship.time_unit_s();
    let w = chain.duffing.omega;
    let red = &chain.reduced;
    let eq15 =
        IrregularReducedYaw::new(&ReducedYaw::new(red, 0.0, 1.0), r.forcing(1.0, tu).unwrap());
    let eq17 = IrregularDuffing::new(
        chain.duffing_params(0.0),
        r.forcing(chain.duffing.F_per_f, tu / w).unwrap(),
    );
    let opts = AdaptiveOptions {
        rtol: 1e-11,
        atol: 1e-13,
        ..Default::default()
    };
    // Both from the equilibrium-free start y = 0, y' = 0 <-> r = r_from_y(0), r' = 0.
    let count = 201;
    let dt_prime = 0.25; // 0.25 L/U = 2.9 s
    let x0 = State::<2>::new(red.r_from_y(0.0), 0.0);
    let a = trajectory_from(&eq15, &mut Dopri5::new(opts).unwrap(), x0, dt_prime, count);
    let b = trajectory_from(
        &eq17,
        &mut Dopri5::new(opts).unwrap(),
        State::<2>::zeros(),
        dt_prime * w,
        count,
    );
    let scale = a.iter().map(|x| x[0].abs()).fold(0.0, f64::max);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(a, b)| (a[0] - red.r_from_y(b[0])).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-9 * scale,
        "max |r15 - r17| = {worst} (scale {scale})"
    );
    // The sea moves the ship: r varies by more than 1e-3 (prime units).
    let (lo, hi) = a
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), x| {
            (l.min(x[0]), h.max(x[0]))
        });
    assert!(hi - lo > 1e-3, "{lo} .. {hi}");
}

#[test]
fn linear_oscillator_variance_matches_transfer_function() {
    // y'' + γ y' + α1 y = F(t) with F = (F/f) η, F/f = 1 per metre, model time in seconds.
    let (gamma, alpha1) = (0.2, 0.81);
    let p = DuffingParams {
        gamma,
        alpha1,
        alpha2: 0.0,
        delta: 0.0,
        forcing: 0.0,
    };
    let s = Spectrum::bretschneider(2.0, 8.0).unwrap();
    let r = Realisation::from_spectrum(
        &s,
        &RealisationOptions {
            components: 200,
            seed: 11,
            ..Default::default()
        },
    )
    .unwrap();
    let sys = IrregularDuffing::new(p, r.forcing(1.0, 1.0).unwrap());
    let h2 = |w: f64| 1.0 / ((alpha1 - w * w).powi(2) + (gamma * w).powi(2));
    // The realisation's own steady-state variance, and the spectral integral.
    let discrete: f64 = r
        .amplitude
        .iter()
        .zip(&r.omega)
        .map(|(a, &w)| 0.5 * a * a * h2(w))
        .sum();
    let (lo, hi) = r.omega_range;
    let integral = simpson(|w| h2(w) * s.density(w), lo, hi, 20_000);
    assert!(rel(discrete, integral) < 0.05, "{discrete} vs {integral}");

    // Integrate: transient of ~2/γ = 10 s dropped (start sampling at 200 s), record T.
    let t_rec = 16_000.0;
    let dt = 0.5;
    let count = (t_rec / dt) as usize;
    let xs = trajectory(&sys, &mut Rk4::new(0.1).unwrap(), 200.0, dt, count);
    let y: Vec<f64> = xs.iter().map(|x| x[0]).collect();
    let st = response_stats(&y, dt, None).unwrap();
    let var = st.std_dev * st.std_dev;
    // Sampling error of a variance estimate over T with correlation time 1/(ζ ωn) = 2/γ:
    // about sqrt(2 (2/γ) / T) = 3.5 % for a Gaussian process (an upper bound here: the
    // amplitudes are not random, only the phases; found 0.25 %); allow two of those, and the
    // Riemann-sum error of the discretisation (found 1 %) on top against the integral.
    let sigma = (2.0 * (2.0 / gamma) / t_rec).sqrt();
    assert!(
        rel(var, discrete) < 2.0 * sigma,
        "{var} vs {discrete} (sigma {sigma})"
    );
    assert!(
        rel(var, integral) < 2.0 * sigma + 0.03,
        "{var} vs {integral}"
    );

    // The response spectrum against |H|² S_F, band by band. Each band is a run of the
    // realisation's own bands [lo + j Δω, lo + (j+1) Δω), j in ja..jb, so that
    // - the sampled power equals the realisation's own Σ |H(ω_j)|² a_j²/2 (the record resolves
    //   every component: Hann leakage across a band edge needs a component within two bins of
    //   it), and
    // - that sum, Σ g(ω_j) Δω with g = |H|² S_F and ω_j uniform in band j, is an unbiased
    //   estimate of ∫ g over the band with variance Σ Δω² Var_j(g): its sampling error.
    // S_F is the encounter spectrum at rest in model units (F/f = 1, T = 1 s). (Found: sampled
    // = own to 1e-5; own - target within 2 sigma. Over 400 seeds the sums are unbiased to
    // 0.07 %.)
    let t: Vec<f64> = (0..count).map(|k| 200.0 + k as f64 * dt).collect();
    let sp = power_spectrum(&t, &y, 1.0, &SpectrumOptions::default()).unwrap();
    let es = EncounterSpectrum::new(s, Encounter::at_rest(), hi).unwrap();
    let g = |w: f64| h2(w) * es.forcing_density(w, 1.0, 1.0);
    let dw = r.d_omega;
    let edge = |j: usize| lo + j as f64 * dw;
    for (ja, jb) in [(0, 17), (17, 26), (26, 32), (32, 40), (40, 70), (70, 200)] {
        let (a, b) = (edge(ja), edge(jb));
        let sampled: f64 = sp
            .omega
            .iter()
            .zip(&sp.power)
            .filter(|(w, _)| **w >= a && **w < b)
            .map(|(_, p)| p)
            .sum();
        let own: f64 = (ja..jb)
            .map(|j| 0.5 * r.amplitude[j] * r.amplitude[j] * h2(r.omega[j]))
            .sum();
        assert!(
            rel(sampled, own) < 1e-3,
            "band {a:.3}..{b:.3}: {sampled} vs {own}"
        );
        let (mut target, mut var) = (0.0, 0.0);
        for j in ja..jb {
            let mean = simpson(g, edge(j), edge(j + 1), 64) / dw;
            let mean_sq = simpson(|w| g(w) * g(w), edge(j), edge(j + 1), 64) / dw;
            target += mean * dw;
            var += dw * dw * (mean_sq - mean * mean).max(0.0);
        }
        let sigma = var.sqrt();
        assert!(
            (own - target).abs() < 4.0 * sigma + 1e-6 * target,
            "band {a:.3}..{b:.3}: {own} vs {target} +- {sigma}"
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Response statistics

#[test]
fn stats_of_a_sine() {
    let (a, w) = (2.0, 1.3);
    let period = TAU / w;
    let dt = period / 137.3;
    let n = (50.0 * period / dt) as usize;
    let y: Vec<f64> = (0..n).map(|k| a * (w * k as f64 * dt).sin()).collect();
    let s = response_stats(&y, dt, Some(a / 2.0)).unwrap();
    assert!(s.mean.abs() < 1e-3, "{}", s.mean);
    assert!(rel(s.rms, a / 2f64.sqrt()) < 1e-3);
    assert!(rel(s.std_dev, a / 2f64.sqrt()) < 1e-3);
    assert!(rel(s.zero_upcrossing_period.unwrap(), period) < 1e-6);
    assert!(rel(s.significant_amplitude.unwrap(), a) < 1e-4);
    assert!(rel(s.significant_amplitude_spectral, 2f64.sqrt() * a) < 1e-3);
    assert!(rel(s.max, a) < 1e-3 && rel(s.max_abs, a) < 1e-3);
    assert!((s.fraction_above.unwrap() - 1.0 / 3.0).abs() < 2e-3);
    assert!((s.fraction_abs_above.unwrap() - 2.0 / 3.0).abs() < 2e-3);
    assert!(s.upcrossings >= 49 && s.waves == s.upcrossings - 1);
}

#[test]
fn stats_of_an_offset_two_tone_signal() {
    // c + A1 cos(ω t) + A2 cos(3ω t): mean c, variance (A1² + A2²)/2, one up-crossing of the
    // mean per period 2π/ω when A2 is small.
    let (c, a1, a2, w) = (0.4, 1.0, 0.1, 0.7);
    let period = TAU / w;
    let dt = period / 400.0;
    let n = 400 * 40;
    let y: Vec<f64> = (0..n)
        .map(|k| {
            let t = k as f64 * dt;
            c + a1 * (w * t).cos() + a2 * (3.0 * w * t).cos()
        })
        .collect();
    let s = response_stats(&y, dt, None).unwrap();
    assert!((s.mean - c).abs() < 1e-12);
    assert!(rel(s.std_dev, ((a1 * a1 + a2 * a2) / 2.0).sqrt()) < 1e-9);
    assert!(rel(s.rms, (c * c + (a1 * a1 + a2 * a2) / 2.0).sqrt()) < 1e-9);
    assert!(rel(s.zero_upcrossing_period.unwrap(), period) < 1e-6);
    // The crest above the mean is A1 + A2 (at t = 0 mod the period).
    assert!(rel(s.significant_amplitude.unwrap(), a1 + a2) < 1e-5);
}

#[test]
fn narrow_band_sea_has_rayleigh_significant_amplitude() {
    // For a narrow-band Gaussian record a_1/3 ≈ 2 sqrt(m0) (half of Hs = 4 sqrt(m0)).
    let s = Spectrum::jonswap(2.0, 8.0, 7.0).unwrap();
    let r = Realisation::from_spectrum(
        &s,
        &RealisationOptions {
            components: 400,
            seed: 3,
            omega_min: Some(0.55),
            omega_max: Some(1.3),
        },
    )
    .unwrap();
    let dt = 0.2;
    let y: Vec<f64> = (0..100_000).map(|k| r.elevation(k as f64 * dt)).collect();
    let st = response_stats(&y, dt, None).unwrap();
    let a13 = st.significant_amplitude.unwrap();
    assert!(
        rel(a13, st.significant_amplitude_spectral) < 0.08,
        "{a13} vs {}",
        st.significant_amplitude_spectral
    );
    // And Tz ≈ 2π sqrt(m0/m2).
    let tz = TAU * (r.moment(0) / r.moment(2)).sqrt();
    assert!(rel(st.zero_upcrossing_period.unwrap(), tz) < 0.03);
}

// ---------------------------------------------------------------------------------------------
// Bad parameters

fn assert_invalid(e: WaveError, key: &str) {
    let msg = e.to_string();
    match e {
        WaveError::InvalidParameter { name, .. } => assert_eq!(name, key, "{msg}"),
        other => panic!("expected InvalidParameter for {key}, got {other:?}"),
    }
    assert!(msg.contains(key) && msg.contains("allowed"), "{msg}");
}

#[test]
fn bad_parameters_give_typed_errors() {
    assert_invalid(Spectrum::bretschneider(0.0, 8.0).unwrap_err(), "hs_m");
    assert_invalid(Spectrum::bretschneider(-1.0, 8.0).unwrap_err(), "hs_m");
    assert_invalid(Spectrum::bretschneider(f64::NAN, 8.0).unwrap_err(), "hs_m");
    assert_invalid(Spectrum::bretschneider(2.0, 0.0).unwrap_err(), "tp_s");
    assert_invalid(Spectrum::jonswap(2.0, -3.0, 3.3).unwrap_err(), "tp_s");
    assert_invalid(Spectrum::jonswap(2.0, 8.0, 0.99).unwrap_err(), "gamma");
    assert_invalid(Spectrum::jonswap(2.0, 8.0, 11.0).unwrap_err(), "gamma");
    assert_invalid(
        Spectrum::jonswap_with_widths(2.0, 8.0, 3.3, 0.0, 0.09).unwrap_err(),
        "sigma_a",
    );
    assert_invalid(Spectrum::pierson_moskowitz(0.0).unwrap_err(), "hs_m");
    assert_invalid(
        Spectrum::pierson_moskowitz_wind(-5.0).unwrap_err(),
        "wind_speed_mps",
    );
    assert_invalid(Encounter::new(5.0, -181.0).unwrap_err(), "heading_deg");
    assert_invalid(Encounter::new(5.0, 360.5).unwrap_err(), "heading_deg");
    assert!(Encounter::new(5.0, -180.0).is_ok() && Encounter::new(5.0, 360.0).is_ok());
    assert_invalid(Encounter::new(-1.0, 180.0).unwrap_err(), "speed_mps");

    let s = Spectrum::jonswap(2.0, 8.0, 3.3).unwrap();
    let opts = |components, lo, hi| RealisationOptions {
        components,
        seed: 0,
        omega_min: lo,
        omega_max: hi,
    };
    let e = Realisation::from_spectrum(&s, &opts(0, None, None)).unwrap_err();
    assert!(e.to_string().contains("1 <= components <= 100000"), "{e}");
    assert_invalid(e, "components");
    assert_invalid(
        Realisation::from_spectrum(&s, &opts(10, Some(-0.1), None)).unwrap_err(),
        "omega_min_rad_s",
    );
    assert_invalid(
        Realisation::from_spectrum(&s, &opts(10, Some(2.0), Some(1.0))).unwrap_err(),
        "omega_max_rad_s",
    );
    // A cut-off range beside the peak (ωp = 0.785 rad/s) holds almost nothing.
    let e = Realisation::from_spectrum(&s, &opts(10, Some(2.0), Some(4.0))).unwrap_err();
    assert!(
        matches!(e, WaveError::CutoffOutsideSpectrum { .. }),
        "{e:?}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("omega_min_rad_s") && msg.contains("at least 90 %"),
        "{msg}"
    );
    assert_invalid(Realisation::regular(-1.0, 1.0).unwrap_err(), "amplitude_m");
    assert_invalid(
        WaveForcing::new(vec![1.0], vec![f64::NAN], vec![0.0]).unwrap_err(),
        "omega",
    );
    let r = Realisation::regular(1.0, 1.0).unwrap();
    assert_invalid(r.forcing(1.0, 0.0).unwrap_err(), "seconds_per_model_time");
}

#[test]
fn forcing_density_scales_with_units() {
    // ∫ S_F dω_m = k² m0 whatever the time unit T, and S_F(ω_m) = k² S(ω_m/T)/T.
    let s = Spectrum::bretschneider(2.0, 8.0).unwrap();
    let es = EncounterSpectrum::new(s, Encounter::at_rest(), 4.0).unwrap();
    let m0 = s.moment(0, 0.0, 4.0);
    for (k, t) in [(1.0, 1.0), (0.0716, 2.5), (3.0, 0.1)] {
        let total = simpson(|w| es.forcing_density(w, k, t), 0.0, 4.0 * t, 20_000);
        assert!(rel(total, k * k * m0) < 1e-6, "k {k} T {t}: {total}");
    }
}

#[test]
fn irregular_jacobian_matches_finite_differences() {
    let s = Spectrum::jonswap(2.0, 8.0, 3.3).unwrap();
    let r = Realisation::from_spectrum(&s, &RealisationOptions::default()).unwrap();
    let sys = IrregularDuffing::new(paper_params(), r.forcing(0.0716, 1.0).unwrap());
    for (t, y, v) in [(0.0, 0.1, -0.2), (13.7, 1.5, 0.4), (250.0, -2.0, 1.0)] {
        let x = State::<2>::new(y, v);
        let j = sys.jacobian(&x);
        let h = 1e-6;
        for c in 0..2 {
            let mut dx = State::<2>::zeros();
            dx[c] = h;
            let fd = (sys.rhs(t, &(x + dx)) - sys.rhs(t, &(x - dx))) / (2.0 * h);
            for row in 0..2 {
                assert!(
                    (fd[row] - j[(row, c)]).abs() < 1e-8,
                    "({row}, {c}) at t = {t}"
                );
            }
        }
    }
}
