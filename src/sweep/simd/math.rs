//! Vectorized elementary functions on [`Lanes`]: the cosine of the forcing (Dormand–Prince
//! stages) and the rough `log2`/`exp2` of the step-size controller.
//!
//! All use only IEEE operations of the lane type, so they give the same bits on every lane type
//! with the same FMA flag.

use super::lanes::Lanes;

/// `1.5 · 2^52`: adding and subtracting it rounds to the nearest integer (ties to even) for
/// `|x| < 2^51`.
const ROUND_MAGIC: f64 = 6755399441055744.0;

/// Round to the nearest integer (ties to even), for `|x| < 2^51`.
#[inline(always)]
pub(crate) fn round<L: Lanes>(x: L) -> L {
    let m = L::splat(ROUND_MAGIC);
    x.add(m).sub(m)
}

// π/2 = P1 + P2 + P3 (fdlibm's split): P1 has 31 significant bits and P2 32, so `k · P1` and
// `k · P2` are exact for |k| < 2^21; the residual π/2 − (P1 + P2 + P3) is 1.0e-37.
const PIO2_1: f64 = f64::from_bits(0x3ff9_21fb_5440_0000); // 1.57079632673412561417
const PIO2_2: f64 = f64::from_bits(0x3dd0_b461_1a60_0000); // 6.07710050630396597660e-11
const PIO2_3: f64 = f64::from_bits(0x3ba3_198a_2e03_7073); // 2.02226624879595063154e-21

// sin r = r + r³ S(r²) on [−π/2, π/2]: least-squares fit of the relative error on Chebyshev
// nodes in 200-bit arithmetic; the polynomial's own relative error is 1.0e-17 (0.1 ulp).
const SIN: [f64; 8] = [
    2.721066875073698e-15,
    -7.642980306560046e-13,
    1.6058939232146187e-10,
    -2.5052106862247402e-08,
    2.7557319211005384e-06,
    -0.0001984126984120831,
    0.008333333333333191,
    -0.16666666666666666,
];

#[inline(always)]
fn horner<L: Lanes, const K: usize>(c: &[f64; K], z: L) -> L {
    let mut p = L::splat(c[0]);
    for &a in &c[1..] {
        p = p.mul_add(z, L::splat(a));
    }
    p
}

/// `cos x` lane by lane, for `|x| < 6·10^6` (the reduction is exact up to there); within
/// 2 ulp of `f64::cos` (the tests measure it), 19 operations and no table or branch.
///
/// `cos x = sin(x + π/2) = (−1)^j sin r` with `j = round(x/π + 1/2)` and
/// `r = x − (j − 1/2) π ∈ [−π/2, π/2]`. `(j − 1/2) π = k · π/2` with `k = 2j − 1` odd, so the
/// reduction by the three-part π/2 (Cody–Waite) is exact in its first two parts and `r` keeps
/// its relative accuracy near the zeros of the cosine. The parity of `j` is read from the bits
/// of the rounded value (the `1.5·2^52` trick) and flips the sign bit.
#[inline(always)]
pub(crate) fn cos<L: Lanes>(x: L) -> L {
    let magic = L::splat(ROUND_MAGIC);
    let t = x
        .mul_add(L::splat(std::f64::consts::FRAC_1_PI), L::splat(0.5))
        .add(magic);
    // k = 2j − 1, exact.
    let k = L::splat(2.0).mul_sub(t.sub(magic), L::splat(1.0));
    let r = k.neg_mul_add(L::splat(PIO2_1), x);
    let r = k.neg_mul_add(L::splat(PIO2_2), r);
    let r = k.neg_mul_add(L::splat(PIO2_3), r);
    let z = r.mul(r);
    let s = r.mul(z).mul_add(horner(&SIN, z), r);
    s.flip_sign_if_odd(t)
}

/// `p0 + p1 u + … + p5 u⁵` by Estrin's scheme (dependency depth 3 instead of Horner's 5: these
/// polynomials sit on the step-size controller's loop-carried path).
#[inline(always)]
fn estrin5<L: Lanes>(p: &[f64; 6], u: L) -> L {
    let c = |i: usize| L::splat(p[i]);
    let u2 = u.mul(u);
    let a = c(1).mul_add(u, c(0));
    let b = c(3).mul_add(u, c(2));
    let d = c(5).mul_add(u, c(4));
    d.mul_add(u2, b).mul_add(u2, a)
}

// log2(1 + u) / u on u ∈ [√2/2 − 1, √2 − 1]: least-squares fit on Chebyshev nodes; the product
// with u has an absolute error of 3.8e-6 (the tests measure it).
const LOG2P: [f64; 6] = [
    1.4427018018935533,
    -0.7212084425136925,
    0.47979363912788675,
    -0.36641372051466903,
    0.318410576970584,
    -0.20686046088943877,
];

// 2^f on f ∈ [−1/2, 1/2]: least-squares fit on Chebyshev nodes, relative error 1.1e-7.
const EXP2P: [f64; 6] = [
    1.0000000755142247,
    0.6931472067162179,
    0.24022107265229514,
    0.05550327202262255,
    0.00967604192990834,
    0.00134004369447205,
];

/// `log2 x` for positive normal `x` to an absolute error of 4e-6: controller grade (a step size
/// factor `err^0.17` then carries a relative error below 1e-6), with no division.
#[inline(always)]
pub(crate) fn log2<L: Lanes>(x: L) -> L {
    let (m, e) = x.frexp1();
    let big = L::lt(L::splat(std::f64::consts::SQRT_2), m);
    let m = L::select(big, m.mul(L::splat(0.5)), m);
    let e = L::select(big, e.add(L::splat(1.0)), e);
    let u = m.sub(L::splat(1.0));
    u.mul_add(estrin5(&LOG2P, u), e)
}

/// `2^x` to a relative error of 1.1e-7 (controller grade) for `|x| ≤ 1000`; the callers' arguments
/// are bounded by the controller's clamps (within `[−3, 17]`).
#[inline(always)]
pub(crate) fn exp2<L: Lanes>(x: L) -> L {
    let n = round(x);
    estrin5(&EXP2P, x.sub(n)).mul(L::exp2i(n))
}

/// `max(|y|, |v|)` of a scalar state, NaN-propagating (a NaN component gives NaN): the norm
/// reported with a divergence.
pub(crate) fn max_abs(y: f64, v: f64) -> f64 {
    let (a, b) = (y.abs(), v.abs());
    if !(a <= b) { a } else { b }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::simd::lanes::Arr;

    type S = Arr<1, true>;

    fn ulps(a: f64, b: f64) -> f64 {
        // Error in units of the last place of the reference value (at least of 2^-1074).
        let ulp = if b == 0.0 {
            f64::from_bits(1)
        } else {
            let bits = b.abs().to_bits();
            f64::from_bits(bits + 1) - b.abs()
        };
        (a - b).abs() / ulp
    }

    fn c1(x: f64) -> f64 {
        cos(S::splat(x)).0[0]
    }

    #[test]
    fn cos_matches_libm_within_two_ulp() {
        // Deterministic pseudo-random arguments over several ranges, plus the octant edges.
        let mut s = 0x2545_f491_4f6c_dd1du64;
        let mut next = || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        // The DP5 kernel's arguments are phases within a period: |x| < 2π + Ω h.
        let mut worst_small = 0.0f64;
        for _ in 0..100_000 {
            let x = (2.0 * next() - 1.0) * 8.0;
            worst_small = worst_small.max(ulps(c1(x), x.cos()));
        }
        let mut worst = 0.0f64;
        for &range in &[100.0, 5000.0, 1e6] {
            for _ in 0..20_000 {
                let x = (2.0 * next() - 1.0) * range;
                worst = worst.max(ulps(c1(x), x.cos()));
            }
        }
        for k in -2000i32..2000 {
            let x = k as f64 * std::f64::consts::FRAC_PI_4;
            for d in [-1e-9, 0.0, 1e-9] {
                worst = worst.max(ulps(c1(x + d), (x + d).cos()));
            }
        }
        eprintln!("cos vs f64::cos: {worst_small} ulp for |x| < 8, {worst} ulp up to 1e6");
        assert!(
            worst_small <= 1.0,
            "worst error {worst_small} ulp for |x| < 8"
        );
        assert!(worst <= 2.0, "worst error {worst} ulp");
    }

    #[test]
    fn cos_near_zeros_keeps_relative_accuracy() {
        // Close to odd multiples of π/2 the value is tiny; the three-part reduction keeps it.
        for k in [1.0, 3.0, 101.0, 20001.0] {
            let x = k * std::f64::consts::FRAC_PI_2;
            let rel = ((c1(x) - x.cos()) / x.cos()).abs();
            assert!(rel < 1e-14, "k = {k}: {} vs {}", c1(x), x.cos());
        }
    }

    #[test]
    fn log2_and_exp2_are_accurate_enough_for_control() {
        let (mut worst_l, mut worst_e) = (0.0f64, 0.0f64);
        let mut x = 1e-300;
        while x < 1e300 {
            worst_l = worst_l.max((log2(S::splat(x)).0[0] - x.log2()).abs());
            x *= 1.0137;
        }
        let mut y = -60.0;
        while y < 60.0 {
            worst_e = worst_e.max((exp2(S::splat(y)).0[0] / y.exp2() - 1.0).abs());
            y += 0.00173;
        }
        eprintln!("log2: {worst_l:.2e} absolute, exp2: {worst_e:.2e} relative");
        assert!(worst_l < 4e-6, "log2 error {worst_l:e}");
        assert!(worst_e < 1.2e-7, "exp2 error {worst_e:e}");
        // The controller's factor err^0.17 = exp2(0.17 log2 err) to better than 1e-6.
        for err in [1e-8, 3e-3, 0.5, 1.0, 7.0, 1e4] {
            let f = exp2(S::splat(0.17).mul(log2(S::splat(err)))).0[0];
            assert!((f / err.powf(0.17) - 1.0).abs() < 1e-6, "err {err}: {f}");
        }
    }

    #[test]
    fn round_is_nearest_even() {
        for (x, r) in [
            (0.5, 0.0),
            (1.5, 2.0),
            (-2.5, -2.0),
            (2.4999, 2.0),
            (-7.6, -8.0),
        ] {
            assert_eq!(round(S::splat(x)).0[0], r);
        }
    }

    /// cos, log2 and exp2 on `xs` with lane type `L`, mixed into one value per argument.
    fn apply<L: Lanes>(xs: &[f64]) -> Vec<f64> {
        let mut out = vec![0.0; xs.len()];
        for (x, o) in xs.chunks(L::W).zip(out.chunks_mut(L::W)) {
            let c = cos(L::load(x));
            let l = log2(L::load(x).abs().max(L::splat(1e-300)));
            let e = exp2(L::load(x).mul(L::splat(0.01)));
            c.add(l.mul(L::splat(1e-3)))
                .add(e.mul(L::splat(1e-6)))
                .store(o);
        }
        out
    }

    /// The arguments of the lane-type comparisons (a multiple of 8 long).
    fn lane_args() -> Vec<f64> {
        (0..4096).map(|i| (i as f64 - 2048.0) * 0.731).collect()
    }

    fn bits(v: &[f64]) -> Vec<u64> {
        v.iter().map(|x| x.to_bits()).collect()
    }

    /// The portable lane types (every architecture) give the bits of the scalar twin
    /// (`Arr<1, FMA>`), also as the `Multi` pair the portable DP5 kernel uses.
    #[test]
    fn portable_lane_types_give_the_scalar_bits() {
        use crate::sweep::simd::lanes::Multi;
        let xs = lane_args();
        let fma = bits(&apply::<Arr<1, true>>(&xs));
        assert_eq!(bits(&apply::<Arr<4, true>>(&xs)), fma);
        assert_eq!(bits(&apply::<Multi<Arr<4, true>, 2>>(&xs)), fma);
        let plain = bits(&apply::<Arr<1, false>>(&xs));
        assert_eq!(bits(&apply::<Arr<4, false>>(&xs)), plain);
    }

    /// `f` on every supported x86 lane type gives the bits of the scalar twin (`Arr<1, FMA>`).
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn every_lane_type_gives_the_scalar_bits() {
        use crate::sweep::simd::lanes::{Avx2, Avx512, Sse2};
        #[target_feature(enable = "avx512f")]
        fn on_avx512(xs: &[f64]) -> Vec<f64> {
            apply::<Avx512>(xs)
        }
        #[target_feature(enable = "avx2,fma")]
        fn on_avx2(xs: &[f64]) -> Vec<f64> {
            apply::<Avx2>(xs)
        }
        let xs = lane_args();
        let fma = apply::<Arr<1, true>>(&xs);
        let plain = apply::<Arr<1, false>>(&xs);
        assert_eq!(bits(&apply::<Sse2>(&xs)), bits(&plain));
        if std::arch::is_x86_feature_detected!("avx512f") {
            // SAFETY: AVX-512F was detected just above.
            assert_eq!(bits(&unsafe { on_avx512(&xs) }), bits(&fma));
        }
        if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
        {
            // SAFETY: AVX2 and FMA were detected just above.
            assert_eq!(bits(&unsafe { on_avx2(&xs) }), bits(&fma));
        }
    }
}
