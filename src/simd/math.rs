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

// π/2 = P1 + P2 + P3 (fdlibm's split): P1 has 31 significant bits and P2 32, so `j · P1` and
// `j · P2` are exact for |j| < 2^21; the residual π/2 − (P1 + P2 + P3) is 1.0e-37.
const PIO2_1: f64 = f64::from_bits(0x3ff9_21fb_5440_0000); // 1.57079632673412561417
const PIO2_2: f64 = f64::from_bits(0x3dd0_b461_1a60_0000); // 6.07710050630396597660e-11
const PIO2_3: f64 = f64::from_bits(0x3ba3_198a_2e03_7073); // 2.02226624879595063154e-21

// Minimax polynomials on [−π/4, π/4] (Cephes `sin.c`): sin r = r + r³ S(r²),
// cos r = 1 − r²/2 + r⁴ C(r²); their own relative error is below 0.1 ulp there.
#[allow(clippy::excessive_precision)] // the published digits
const SIN: [f64; 6] = [
    1.58962301576546568060e-10,
    -2.50507477628578072866e-8,
    2.75573136213857245213e-6,
    -1.98412698295895385996e-4,
    8.33333333332211858878e-3,
    -1.66666666666666307295e-1,
];
#[allow(clippy::excessive_precision)]
const COS: [f64; 6] = [
    -1.13585365213876817300e-11,
    2.08757008419747316778e-9,
    -2.75573141792967388112e-7,
    2.48015872888517045348e-5,
    -1.38888888888730564116e-3,
    4.16666666666665929218e-2,
];

#[inline(always)]
fn horner<L: Lanes>(c: &[f64; 6], z: L) -> L {
    let mut p = L::splat(c[0]);
    for &a in &c[1..] {
        p = p.mul_add(z, L::splat(a));
    }
    p
}

/// `cos x` lane by lane, for `|x| < 3·10^6` (the reduction is exact up to there); about 1 ulp
/// (the tests bound it against `f64::cos`).
///
/// Range reduction: `j = round(2x/π)`, `r = x − j·π/2` in three parts (Cody–Waite), so
/// `|r| ≤ π/4` and `cos x` is `±cos r` or `±sin r` by `j mod 4`. The quadrant is found in
/// floating point (`j − 4·round(j/4)` is in {−2, …, 2}), so no integer lanes are needed.
#[inline(always)]
pub(crate) fn cos<L: Lanes>(x: L) -> L {
    let j = round(x.mul(L::splat(std::f64::consts::FRAC_2_PI)));
    let r = j.neg_mul_add(L::splat(PIO2_1), x);
    let r = j.neg_mul_add(L::splat(PIO2_2), r);
    let r = j.neg_mul_add(L::splat(PIO2_3), r);
    let z = r.mul(r);
    let sin_r = r.mul(z).mul_add(horner(&SIN, z), r);
    let cos_r = z
        .mul(z)
        .mul_add(horner(&COS, z), L::splat(0.5).neg_mul_add(z, L::splat(1.0)));
    // q in {-2, -1, 0, 1, 2} with q ≡ j (mod 4).
    let q = L::splat(4.0).neg_mul_add(round(j.mul(L::splat(0.25))), j);
    let aq = q.abs();
    let odd = L::m_and(L::le(L::splat(0.5), aq), L::le(aq, L::splat(1.5)));
    // cos x = cos r, −sin r, −cos r, sin r for j ≡ 0, 1, 2, 3.
    let neg = L::m_or(L::lt(L::splat(0.5), q), L::lt(L::splat(1.5), aq));
    let v = L::select(odd, sin_r, cos_r);
    L::select(neg, L::splat(0.0).sub(v), v)
}

/// `log2 x` for positive normal `x`, relative error below 1e-9 (enough for step-size control).
#[inline(always)]
pub(crate) fn log2<L: Lanes>(x: L) -> L {
    let (m, e) = x.frexp1();
    let big = L::lt(L::splat(std::f64::consts::SQRT_2), m);
    let m = L::select(big, m.mul(L::splat(0.5)), m);
    let e = L::select(big, e.add(L::splat(1.0)), e);
    // ln m = 2 atanh z, z = (m − 1)/(m + 1), |z| ≤ 0.172.
    let one = L::splat(1.0);
    let z = m.sub(one).div(m.add(one));
    let z2 = z.mul(z);
    let mut p = L::splat(2.0 / 11.0);
    for a in [2.0 / 9.0, 2.0 / 7.0, 2.0 / 5.0, 2.0 / 3.0, 2.0] {
        p = p.mul_add(z2, L::splat(a));
    }
    z.mul(p).mul_add(L::splat(std::f64::consts::LOG2_E), e)
}

/// `2^x`, relative error below 1e-11 (enough for step-size control); `x` is clamped to
/// `[−1000, 1000]`.
#[inline(always)]
pub(crate) fn exp2<L: Lanes>(x: L) -> L {
    let x = x.max(L::splat(-1000.0)).min(L::splat(1000.0));
    let n = round(x);
    let t = x.sub(n).mul(L::splat(std::f64::consts::LN_2));
    // e^t by Taylor to degree 10 on |t| ≤ 0.347.
    let mut p = L::splat(1.0 / 3628800.0);
    for k in (0..10).rev() {
        let mut fact = 1.0;
        for i in 2..=k {
            fact *= i as f64;
        }
        p = p.mul_add(t, L::splat(1.0 / fact));
    }
    p.mul(L::exp2i(n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simd::lanes::Arr;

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
    fn cos_matches_libm_within_one_ulp_on_dp5_phases_and_two_elsewhere() {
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
        let mut x = 1e-30;
        while x < 1e30 {
            let l = log2(S::splat(x)).0[0];
            assert!(
                (l - x.log2()).abs() <= 1e-9 * x.log2().abs().max(1.0),
                "log2 {x}"
            );
            x *= 1.37;
        }
        let mut y = -60.0;
        while y < 60.0 {
            let e = exp2(S::splat(y)).0[0];
            assert!((e / y.exp2() - 1.0).abs() < 1e-11, "exp2 {y}");
            y += 0.173;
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
}
