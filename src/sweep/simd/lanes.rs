//! Lane types: one vector register's worth of `f64` with the few operations the kernels use.
//!
//! Every kernel is written once, generic over [`Lanes`], and instantiated per instruction set:
//!
//! | type          | lanes | FMA | where                                          |
//! |---------------|-------|-----|------------------------------------------------|
//! | [`Avx512`]    | 8     | yes | x86-64 with AVX-512F (detected at run time)     |
//! | [`Avx2`]      | 4     | yes | x86-64 with AVX2 + FMA (detected at run time)   |
//! | [`Sse2`]      | 2     | no  | every x86-64 (baseline)                        |
//! | [`Arr<W, F>`] | W     | F   | portable (aarch64, others) and the scalar path |
//!
//! The operations are the IEEE ones (no fast-math), so a kernel gives bit-identical lanes on
//! every type with the same FMA flag: `Avx512`, `Avx2`, `Arr<_, true>` agree bit for bit, and
//! so do `Sse2` and `Arr<_, false>`. The tests rely on this.
//!
//! # Safety invariant of the x86 types
//! The methods of [`Avx512`], [`Avx2`] and [`Sse2`] call `core::arch` intrinsics. They are only
//! ever executed inside the `#[target_feature]` entry points of `super::x86`, which are called
//! only after `is_x86_feature_detected!` confirmed the features (SSE2 is part of the x86-64
//! baseline). The methods are `#[inline(always)]`, so they are compiled into those entry points
//! with the features enabled. Every `unsafe` block below relies on this invariant.

// Lane-indexed loops read best in the portable implementation.
#![allow(clippy::needless_range_loop)]

/// A vector of `W` lanes of `f64`, with its comparison mask type.
pub(crate) trait Lanes: Copy {
    /// Number of lanes.
    const W: usize;
    /// A lane mask (result of a comparison).
    type M: Copy;

    fn splat(x: f64) -> Self;
    /// Loads `s[..W]` (panics if `s` is shorter).
    fn load(s: &[f64]) -> Self;
    /// Stores into `s[..W]` (panics if `s` is shorter).
    fn store(self, s: &mut [f64]);
    fn add(self, b: Self) -> Self;
    fn sub(self, b: Self) -> Self;
    fn mul(self, b: Self) -> Self;
    fn div(self, b: Self) -> Self;
    /// `self * b + c` (one rounding when the type has FMA).
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// `c - self * b`.
    fn neg_mul_add(self, b: Self, c: Self) -> Self;
    /// `self * b - c`.
    fn mul_sub(self, b: Self, c: Self) -> Self;
    /// `if self < b { self } else { b }` (x86 `minpd` semantics, also for NaN and ±0).
    fn min(self, b: Self) -> Self;
    /// `if self > b { self } else { b }`.
    fn max(self, b: Self) -> Self;
    fn abs(self) -> Self;
    fn sqrt(self) -> Self;
    /// `self < b` (false when either is NaN).
    fn lt(self, b: Self) -> Self::M;
    /// `self <= b` (false when either is NaN).
    fn le(self, b: Self) -> Self::M;
    fn m_and(a: Self::M, b: Self::M) -> Self::M;
    /// `a & !b`.
    fn m_andnot(a: Self::M, b: Self::M) -> Self::M;
    /// Bit `i` set when lane `i` is set.
    fn m_bits(m: Self::M) -> u64;
    /// `m ? a : b`, lane by lane.
    fn select(m: Self::M, a: Self, b: Self) -> Self;
    /// For positive normal `self`: `(m, e)` with `self = m · 2^e`, `m` in `[1, 2)`, `e` an
    /// integer-valued float.
    fn frexp1(self) -> (Self, Self);
    /// `2^n` for integer-valued `n` in `[-1022, 1023]`.
    fn exp2i(n: Self) -> Self;

    /// `self` with the sign flipped in the lanes where the integer carried by `t` is odd, where
    /// `t = j + 1.5·2^52` exactly (so the low mantissa bit of `t` is the parity of `j`).
    fn flip_sign_if_odd(self, t: Self) -> Self;

    /// Whether any lane of `m` is set.
    #[inline(always)]
    fn m_any(m: Self::M) -> bool {
        Self::m_bits(m) != 0
    }
}

/// Portable lanes on a plain array; `FMA` selects fused multiply-add (`f64::mul_add`) or
/// separate multiply and add. `Arr<1, _>` is the scalar path.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Arr<const W: usize, const FMA: bool>(pub [f64; W]);

impl<const W: usize, const FMA: bool> Arr<W, FMA> {
    #[inline(always)]
    fn map2(self, b: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = f(self.0[i], b.0[i]);
        }
        Self(r)
    }
    #[inline(always)]
    fn map3(self, b: Self, c: Self, f: impl Fn(f64, f64, f64) -> f64) -> Self {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = f(self.0[i], b.0[i], c.0[i]);
        }
        Self(r)
    }
    #[inline(always)]
    fn cmp(self, b: Self, f: impl Fn(f64, f64) -> bool) -> [bool; W] {
        let mut r = [false; W];
        for i in 0..W {
            r[i] = f(self.0[i], b.0[i]);
        }
        r
    }
}

impl<const W: usize, const FMA: bool> Lanes for Arr<W, FMA> {
    const W: usize = W;
    type M = [bool; W];

    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self([x; W])
    }
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        let mut r = [0.0; W];
        r.copy_from_slice(&s[..W]);
        Self(r)
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        s[..W].copy_from_slice(&self.0);
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        self.map2(b, |x, y| x + y)
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        self.map2(b, |x, y| x - y)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        self.map2(b, |x, y| x * y)
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        self.map2(b, |x, y| x / y)
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        if FMA {
            self.map3(b, c, |x, y, z| x.mul_add(y, z))
        } else {
            self.map3(b, c, |x, y, z| x * y + z)
        }
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        if FMA {
            self.map3(b, c, |x, y, z| (-x).mul_add(y, z))
        } else {
            self.map3(b, c, |x, y, z| z - x * y)
        }
    }
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        if FMA {
            self.map3(b, c, |x, y, z| x.mul_add(y, -z))
        } else {
            self.map3(b, c, |x, y, z| x * y - z)
        }
    }
    #[inline(always)]
    fn min(self, b: Self) -> Self {
        self.map2(b, |x, y| if x < y { x } else { y })
    }
    #[inline(always)]
    fn max(self, b: Self) -> Self {
        self.map2(b, |x, y| if x > y { x } else { y })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map2(self, |x, _| x.abs())
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        self.map2(self, |x, _| x.sqrt())
    }
    #[inline(always)]
    fn lt(self, b: Self) -> [bool; W] {
        self.cmp(b, |x, y| x < y)
    }
    #[inline(always)]
    fn le(self, b: Self) -> [bool; W] {
        self.cmp(b, |x, y| x <= y)
    }
    #[inline(always)]
    fn m_and(a: [bool; W], b: [bool; W]) -> [bool; W] {
        let mut r = [false; W];
        for i in 0..W {
            r[i] = a[i] & b[i];
        }
        r
    }
    #[inline(always)]
    fn m_andnot(a: [bool; W], b: [bool; W]) -> [bool; W] {
        let mut r = [false; W];
        for i in 0..W {
            r[i] = a[i] & !b[i];
        }
        r
    }
    #[inline(always)]
    fn m_bits(m: [bool; W]) -> u64 {
        let mut b = 0u64;
        for (i, &x) in m.iter().enumerate() {
            b |= (x as u64) << i;
        }
        b
    }
    #[inline(always)]
    fn select(m: [bool; W], a: Self, b: Self) -> Self {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = if m[i] { a.0[i] } else { b.0[i] };
        }
        Self(r)
    }
    #[inline(always)]
    fn frexp1(self) -> (Self, Self) {
        let mut m = [0.0; W];
        let mut e = [0.0; W];
        for i in 0..W {
            let bits = self.0[i].to_bits();
            m[i] = f64::from_bits((bits & 0x000f_ffff_ffff_ffff) | 0x3ff0_0000_0000_0000);
            e[i] = ((bits >> 52) & 0x7ff) as f64 - 1023.0;
        }
        (Self(m), Self(e))
    }
    #[inline(always)]
    fn exp2i(n: Self) -> Self {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = f64::from_bits(((n.0[i] as i64 + 1023) as u64) << 52);
        }
        Self(r)
    }
    #[inline(always)]
    fn flip_sign_if_odd(self, t: Self) -> Self {
        let mut r = [0.0; W];
        for i in 0..W {
            r[i] = f64::from_bits(self.0[i].to_bits() ^ (t.0[i].to_bits() << 63));
        }
        Self(r)
    }
}

/// `V` vectors of `L` processed as one wider vector: every operation is applied to the `V`
/// parts one after the other, so independent work sits side by side in the instruction stream
/// (the out-of-order window then hides the FMA latency without having to look across whole
/// steps). No closures here: they would be compiled without the entry point's target
/// features and could keep the intrinsics out of line.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Multi<L, const V: usize>(pub [L; V]);

macro_rules! multi_op {
    ($name:ident($($arg:ident),*)) => {
        #[inline(always)]
        fn $name(self $(, $arg: Self)*) -> Self {
            let mut r = self.0;
            for i in 0..V {
                r[i] = self.0[i].$name($($arg.0[i]),*);
            }
            Self(r)
        }
    };
}

macro_rules! multi_cmp {
    ($name:ident) => {
        #[inline(always)]
        fn $name(self, b: Self) -> Self::M {
            let mut r = [self.0[0].$name(b.0[0]); V];
            for i in 1..V {
                r[i] = self.0[i].$name(b.0[i]);
            }
            r
        }
    };
}

macro_rules! multi_mask {
    ($name:ident) => {
        #[inline(always)]
        fn $name(a: Self::M, b: Self::M) -> Self::M {
            let mut r = a;
            for i in 0..V {
                r[i] = L::$name(a[i], b[i]);
            }
            r
        }
    };
}

impl<L: Lanes, const V: usize> Lanes for Multi<L, V> {
    const W: usize = L::W * V;
    type M = [L::M; V];

    #[inline(always)]
    fn splat(x: f64) -> Self {
        Self([L::splat(x); V])
    }
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        let s = &s[..L::W * V];
        let mut r = [L::load(s); V];
        for i in 1..V {
            r[i] = L::load(&s[i * L::W..]);
        }
        Self(r)
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        let s = &mut s[..L::W * V];
        for i in 0..V {
            self.0[i].store(&mut s[i * L::W..]);
        }
    }
    multi_op!(add(b));
    multi_op!(sub(b));
    multi_op!(mul(b));
    multi_op!(div(b));
    multi_op!(mul_add(b, c));
    multi_op!(neg_mul_add(b, c));
    multi_op!(mul_sub(b, c));
    multi_op!(min(b));
    multi_op!(max(b));
    multi_op!(abs());
    multi_op!(sqrt());
    multi_op!(flip_sign_if_odd(t));
    multi_cmp!(lt);
    multi_cmp!(le);
    multi_mask!(m_and);
    multi_mask!(m_andnot);
    #[inline(always)]
    fn m_bits(m: Self::M) -> u64 {
        let mut b = 0u64;
        for (i, &x) in m.iter().enumerate() {
            b |= L::m_bits(x) << (i * L::W);
        }
        b
    }
    #[inline(always)]
    fn select(m: Self::M, a: Self, b: Self) -> Self {
        let mut r = a.0;
        for i in 0..V {
            r[i] = L::select(m[i], a.0[i], b.0[i]);
        }
        Self(r)
    }
    #[inline(always)]
    fn frexp1(self) -> (Self, Self) {
        let (mut m, mut e) = (self.0, self.0);
        for i in 0..V {
            (m[i], e[i]) = self.0[i].frexp1();
        }
        (Self(m), Self(e))
    }
    #[inline(always)]
    fn exp2i(n: Self) -> Self {
        let mut r = n.0;
        for i in 0..V {
            r[i] = L::exp2i(n.0[i]);
        }
        Self(r)
    }
}

#[cfg(target_arch = "x86_64")]
pub(crate) use x86::{Avx2, Avx512, Sse2};

#[cfg(target_arch = "x86_64")]
mod x86 {
    use super::Lanes;
    use core::arch::x86_64::*;

    /// 8 lanes in a `zmm` register (AVX-512F).
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct Avx512(__m512d);

    /// 4 lanes in a `ymm` register (AVX2 + FMA).
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct Avx2(__m256d);

    /// 2 lanes in an `xmm` register (SSE2, no FMA).
    #[derive(Clone, Copy, Debug)]
    pub(crate) struct Sse2(__m128d);

    impl Lanes for Avx512 {
        const W: usize = 8;
        type M = __mmask8;

        #[inline(always)]
        fn splat(x: f64) -> Self {
            // SAFETY: AVX-512F is present (module invariant, see the top of lanes.rs).
            Self(unsafe { _mm512_set1_pd(x) })
        }
        #[inline(always)]
        fn load(s: &[f64]) -> Self {
            let s = &s[..8];
            // SAFETY: `s` holds 8 f64 (checked above); unaligned load; AVX-512F present.
            Self(unsafe { _mm512_loadu_pd(s.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, s: &mut [f64]) {
            let s = &mut s[..8];
            // SAFETY: `s` holds 8 f64 (checked above); unaligned store; AVX-512F present.
            unsafe { _mm512_storeu_pd(s.as_mut_ptr(), self.0) }
        }
        #[inline(always)]
        fn add(self, b: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_add_pd(self.0, b.0) })
        }
        #[inline(always)]
        fn sub(self, b: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_sub_pd(self.0, b.0) })
        }
        #[inline(always)]
        fn mul(self, b: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_mul_pd(self.0, b.0) })
        }
        #[inline(always)]
        fn div(self, b: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_div_pd(self.0, b.0) })
        }
        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_fmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn neg_mul_add(self, b: Self, c: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_fnmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn mul_sub(self, b: Self, c: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_fmsub_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn min(self, b: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_min_pd(self.0, b.0) })
        }
        #[inline(always)]
        fn max(self, b: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_max_pd(self.0, b.0) })
        }
        #[inline(always)]
        fn abs(self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_abs_pd(self.0) })
        }
        #[inline(always)]
        fn sqrt(self) -> Self {
            // SAFETY: AVX-512F present (module invariant).
            Self(unsafe { _mm512_sqrt_pd(self.0) })
        }
        #[inline(always)]
        fn lt(self, b: Self) -> __mmask8 {
            // SAFETY: AVX-512F present (module invariant).
            unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, b.0) }
        }
        #[inline(always)]
        fn le(self, b: Self) -> __mmask8 {
            // SAFETY: AVX-512F present (module invariant).
            unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, b.0) }
        }
        #[inline(always)]
        fn m_and(a: __mmask8, b: __mmask8) -> __mmask8 {
            a & b
        }
        #[inline(always)]
        fn m_andnot(a: __mmask8, b: __mmask8) -> __mmask8 {
            a & !b
        }
        #[inline(always)]
        fn m_bits(m: __mmask8) -> u64 {
            m as u64
        }
        #[inline(always)]
        fn select(m: __mmask8, a: Self, b: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant). Takes `a` where `m` is set.
            Self(unsafe { _mm512_mask_blend_pd(m, b.0, a.0) })
        }
        #[inline(always)]
        fn frexp1(self) -> (Self, Self) {
            // SAFETY: AVX-512F present (module invariant). For positive normal input,
            // getmant(NORM_1_2) and getexp are exact and equal the bit manipulation of `Arr`.
            unsafe {
                (
                    Self(_mm512_getmant_pd::<_MM_MANT_NORM_1_2, _MM_MANT_SIGN_SRC>(
                        self.0,
                    )),
                    Self(_mm512_getexp_pd(self.0)),
                )
            }
        }
        #[inline(always)]
        fn exp2i(n: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant). scalef(1, n) = 2^floor(n), exact.
            Self(unsafe { _mm512_scalef_pd(_mm512_set1_pd(1.0), n.0) })
        }
        #[inline(always)]
        fn flip_sign_if_odd(self, t: Self) -> Self {
            // SAFETY: AVX-512F present (module invariant). Integer shift and xor (AVX-512F).
            unsafe {
                let sign = _mm512_slli_epi64::<63>(_mm512_castpd_si512(t.0));
                Self(_mm512_castsi512_pd(_mm512_xor_si512(
                    _mm512_castpd_si512(self.0),
                    sign,
                )))
            }
        }
    }

    /// Shared body of the 256- and 128-bit implementations (they differ in intrinsic names
    /// only); the FMA operations are given separately.
    macro_rules! vec_common {
        ($v:ty, $w:expr,
         set1=$set1:ident, loadu=$loadu:ident, storeu=$storeu:ident, add=$add:ident,
         sub=$sub:ident, mul=$mul:ident, div=$div:ident, min=$min:ident, max=$max:ident,
         sqrt=$sqrt:ident, and=$and:ident, or=$or:ident, andnot=$andnot:ident,
         movemask=$movemask:ident, castpd_si=$castpd_si:ident, castsi_pd=$castsi_pd:ident,
         srli=$srli:ident, slli=$slli:ident, andi=$andi:ident, ori=$ori:ident,
         xori=$xori:ident, set1i=$set1i:ident) => {
            #[inline(always)]
            fn splat(x: f64) -> Self {
                // SAFETY: the feature is present (module invariant, top of lanes.rs).
                Self(unsafe { $set1(x) })
            }
            #[inline(always)]
            fn load(s: &[f64]) -> Self {
                let s = &s[..$w];
                // SAFETY: `s` holds W f64 (checked above); unaligned load; feature present.
                Self(unsafe { $loadu(s.as_ptr()) })
            }
            #[inline(always)]
            fn store(self, s: &mut [f64]) {
                let s = &mut s[..$w];
                // SAFETY: `s` holds W f64 (checked above); unaligned store; feature present.
                unsafe { $storeu(s.as_mut_ptr(), self.0) }
            }
            #[inline(always)]
            fn add(self, b: Self) -> Self {
                // SAFETY: feature present (module invariant).
                Self(unsafe { $add(self.0, b.0) })
            }
            #[inline(always)]
            fn sub(self, b: Self) -> Self {
                // SAFETY: feature present (module invariant).
                Self(unsafe { $sub(self.0, b.0) })
            }
            #[inline(always)]
            fn mul(self, b: Self) -> Self {
                // SAFETY: feature present (module invariant).
                Self(unsafe { $mul(self.0, b.0) })
            }
            #[inline(always)]
            fn div(self, b: Self) -> Self {
                // SAFETY: feature present (module invariant).
                Self(unsafe { $div(self.0, b.0) })
            }
            #[inline(always)]
            fn min(self, b: Self) -> Self {
                // SAFETY: feature present (module invariant).
                Self(unsafe { $min(self.0, b.0) })
            }
            #[inline(always)]
            fn max(self, b: Self) -> Self {
                // SAFETY: feature present (module invariant).
                Self(unsafe { $max(self.0, b.0) })
            }
            #[inline(always)]
            fn abs(self) -> Self {
                // SAFETY: feature present (module invariant). Clears the sign bit.
                Self(unsafe { $andnot($set1(-0.0), self.0) })
            }
            #[inline(always)]
            fn sqrt(self) -> Self {
                // SAFETY: feature present (module invariant).
                Self(unsafe { $sqrt(self.0) })
            }
            #[inline(always)]
            fn m_and(a: $v, b: $v) -> $v {
                // SAFETY: feature present (module invariant).
                unsafe { $and(a, b) }
            }
            #[inline(always)]
            fn m_andnot(a: $v, b: $v) -> $v {
                // SAFETY: feature present (module invariant). `andnot(b, a)` = `!b & a`.
                unsafe { $andnot(b, a) }
            }
            #[inline(always)]
            fn m_bits(m: $v) -> u64 {
                // SAFETY: feature present (module invariant).
                (unsafe { $movemask(m) }) as u32 as u64
            }
            #[inline(always)]
            fn frexp1(self) -> (Self, Self) {
                // SAFETY: feature present (module invariant). Integer bit operations on the
                // same register; exact for positive normal input.
                unsafe {
                    let bits = $castpd_si(self.0);
                    let mant = $ori(
                        $andi(bits, $set1i(0x000f_ffff_ffff_ffff)),
                        $set1i(0x3ff0_0000_0000_0000),
                    );
                    // Biased exponent as the low mantissa bits of 2^52, then unbiased.
                    let eb = $ori($srli::<52>(bits), $set1i(0x4330_0000_0000_0000));
                    let e = $sub($castsi_pd(eb), $set1(4503599627370496.0 + 1023.0));
                    (Self($castsi_pd(mant)), Self(e))
                }
            }
            #[inline(always)]
            fn exp2i(n: Self) -> Self {
                // SAFETY: feature present (module invariant). n + 2^52 + 1023 puts the biased
                // exponent in the low bits (exact for integer n in [-1022, 1023]).
                unsafe {
                    let t = $add(n.0, $set1(4503599627370496.0 + 1023.0));
                    Self($castsi_pd($slli::<52>($castpd_si(t))))
                }
            }
            #[inline(always)]
            fn flip_sign_if_odd(self, t: Self) -> Self {
                // SAFETY: feature present (module invariant). Integer shift and xor.
                unsafe {
                    let sign = $slli::<63>($castpd_si(t.0));
                    Self($castsi_pd($xori($castpd_si(self.0), sign)))
                }
            }
        };
    }

    impl Lanes for Avx2 {
        const W: usize = 4;
        type M = __m256d;

        vec_common!(
            __m256d,
            4,
            set1 = _mm256_set1_pd,
            loadu = _mm256_loadu_pd,
            storeu = _mm256_storeu_pd,
            add = _mm256_add_pd,
            sub = _mm256_sub_pd,
            mul = _mm256_mul_pd,
            div = _mm256_div_pd,
            min = _mm256_min_pd,
            max = _mm256_max_pd,
            sqrt = _mm256_sqrt_pd,
            and = _mm256_and_pd,
            or = _mm256_or_pd,
            andnot = _mm256_andnot_pd,
            movemask = _mm256_movemask_pd,
            castpd_si = _mm256_castpd_si256,
            castsi_pd = _mm256_castsi256_pd,
            srli = _mm256_srli_epi64,
            slli = _mm256_slli_epi64,
            andi = _mm256_and_si256,
            ori = _mm256_or_si256,
            xori = _mm256_xor_si256,
            set1i = _mm256_set1_epi64x
        );

        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            // SAFETY: AVX2 + FMA present (module invariant).
            Self(unsafe { _mm256_fmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn neg_mul_add(self, b: Self, c: Self) -> Self {
            // SAFETY: AVX2 + FMA present (module invariant).
            Self(unsafe { _mm256_fnmadd_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn mul_sub(self, b: Self, c: Self) -> Self {
            // SAFETY: AVX2 + FMA present (module invariant).
            Self(unsafe { _mm256_fmsub_pd(self.0, b.0, c.0) })
        }
        #[inline(always)]
        fn lt(self, b: Self) -> __m256d {
            // SAFETY: AVX present (module invariant).
            unsafe { _mm256_cmp_pd::<_CMP_LT_OQ>(self.0, b.0) }
        }
        #[inline(always)]
        fn le(self, b: Self) -> __m256d {
            // SAFETY: AVX present (module invariant).
            unsafe { _mm256_cmp_pd::<_CMP_LE_OQ>(self.0, b.0) }
        }
        #[inline(always)]
        fn select(m: __m256d, a: Self, b: Self) -> Self {
            // SAFETY: AVX present (module invariant). Takes `a` where `m` is set.
            Self(unsafe { _mm256_blendv_pd(b.0, a.0, m) })
        }
    }

    impl Lanes for Sse2 {
        const W: usize = 2;
        type M = __m128d;

        vec_common!(
            __m128d,
            2,
            set1 = _mm_set1_pd,
            loadu = _mm_loadu_pd,
            storeu = _mm_storeu_pd,
            add = _mm_add_pd,
            sub = _mm_sub_pd,
            mul = _mm_mul_pd,
            div = _mm_div_pd,
            min = _mm_min_pd,
            max = _mm_max_pd,
            sqrt = _mm_sqrt_pd,
            and = _mm_and_pd,
            or = _mm_or_pd,
            andnot = _mm_andnot_pd,
            movemask = _mm_movemask_pd,
            castpd_si = _mm_castpd_si128,
            castsi_pd = _mm_castsi128_pd,
            srli = _mm_srli_epi64,
            slli = _mm_slli_epi64,
            andi = _mm_and_si128,
            ori = _mm_or_si128,
            xori = _mm_xor_si128,
            set1i = _mm_set1_epi64x
        );

        #[inline(always)]
        fn mul_add(self, b: Self, c: Self) -> Self {
            self.mul(b).add(c)
        }
        #[inline(always)]
        fn neg_mul_add(self, b: Self, c: Self) -> Self {
            c.sub(self.mul(b))
        }
        #[inline(always)]
        fn mul_sub(self, b: Self, c: Self) -> Self {
            self.mul(b).sub(c)
        }
        #[inline(always)]
        fn lt(self, b: Self) -> __m128d {
            // SAFETY: SSE2 is part of the x86-64 baseline.
            unsafe { _mm_cmplt_pd(self.0, b.0) }
        }
        #[inline(always)]
        fn le(self, b: Self) -> __m128d {
            // SAFETY: SSE2 is part of the x86-64 baseline.
            unsafe { _mm_cmple_pd(self.0, b.0) }
        }
        #[inline(always)]
        fn select(m: __m128d, a: Self, b: Self) -> Self {
            // SAFETY: SSE2 is part of the x86-64 baseline. (m & a) | (!m & b).
            Self(unsafe { _mm_or_pd(_mm_and_pd(m, a.0), _mm_andnot_pd(m, b.0)) })
        }
    }
}
