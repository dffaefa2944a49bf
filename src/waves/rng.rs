//! A small, documented, platform-independent pseudo-random number generator for the wave
//! phases and frequency offsets.
//!
//! - [`SplitMix64`] (Steele, Lea & Flood, "Fast splittable pseudorandom number generators",
//!   OOPSLA 2014; the 64-bit finaliser of Stafford's "Mix13"): expands a 64-bit seed into the
//!   state of the main generator, so that nearby seeds (0, 1, 2, ...) give unrelated streams.
//! - [`Xoshiro256StarStar`] (Blackman & Vigna, "Scrambled linear pseudorandom number
//!   generators", ACM TOMS 47(4), 2021): the generator itself, period 2^256 − 1.
//!
//! Why our own and not `rand` + `rand_chacha`: about 40 lines with published reference outputs
//! (tested) against two new dependencies whose stream for a given seed is only stable within a
//! major version (`rand`'s `seed_from_u64` and float conversion have changed before); a wave
//! record must stay the same bytes across releases. Statistical quality is ample for phases
//! (xoshiro256** passes BigCrush); nothing here needs a cryptographic generator.
//!
//! Both use only wrapping integer arithmetic, shifts and rotations, so a seed gives the same
//! stream, bit for bit, on every platform. [`Xoshiro256StarStar::next_f64`] maps the top 53 bits
//! to `[0, 1)` exactly (`(x >> 11) · 2^-53`), so the derived doubles are platform-independent
//! too.

/// SplitMix64: a 64-bit state advanced by the golden-ratio increment, output scrambled.
#[derive(Debug, Clone)]
pub struct SplitMix64 {
    state: u64,
}

impl SplitMix64 {
    /// The generator started at `seed`.
    pub fn new(seed: u64) -> Self {
        Self { state: seed }
    }

    /// The next 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// xoshiro256**: four 64-bit words of state, the `**` scrambler (`rotl(s1 · 5, 7) · 9`).
#[derive(Debug, Clone)]
pub struct Xoshiro256StarStar {
    s: [u64; 4],
}

impl Xoshiro256StarStar {
    /// The generator seeded from `seed` through four [`SplitMix64`] outputs (the seeding the
    /// authors recommend; the state can never be all zero this way in practice, and
    /// [`Xoshiro256StarStar::from_state`] rejects it).
    pub fn seed_from_u64(seed: u64) -> Self {
        let mut sm = SplitMix64::new(seed);
        let s = [sm.next_u64(), sm.next_u64(), sm.next_u64(), sm.next_u64()];
        Self::from_state(s).unwrap_or(Self { s: [1, 2, 3, 4] })
    }

    /// The generator with the given raw state; `None` for the all-zero state (a fixed point).
    pub fn from_state(s: [u64; 4]) -> Option<Self> {
        (s != [0; 4]).then_some(Self { s })
    }

    /// The next 64-bit output.
    pub fn next_u64(&mut self) -> u64 {
        let s = &mut self.s;
        let result = s[1].wrapping_mul(5).rotate_left(7).wrapping_mul(9);
        let t = s[1] << 17;
        s[2] ^= s[0];
        s[3] ^= s[1];
        s[1] ^= s[2];
        s[0] ^= s[3];
        s[2] ^= t;
        s[3] = s[3].rotate_left(45);
        result
    }

    /// A uniform double in `[0, 1)`: the top 53 bits of [`Xoshiro256StarStar::next_u64`] times
    /// `2^-53` (exact, so platform-independent).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix64_reference_values() {
        // The first outputs for seed 0, as printed by the reference C implementation.
        let mut g = SplitMix64::new(0);
        assert_eq!(g.next_u64(), 0xE220_A839_7B1D_CDAF);
        assert_eq!(g.next_u64(), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(g.next_u64(), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn xoshiro_reference_values() {
        // From the state {1, 2, 3, 4}: worked by hand from the reference algorithm.
        // 1st: rotl(2 * 5, 7) * 9 = 1280 * 9; then s = {7, 0, 262146, rotl(6, 45)}, so the 2nd
        // output uses s1 = 0.
        let mut g = Xoshiro256StarStar::from_state([1, 2, 3, 4]).unwrap();
        assert_eq!(g.next_u64(), 11520);
        assert_eq!(g.next_u64(), 0);
        assert_eq!(g.next_u64(), 1_509_978_240);
        assert_eq!(g.next_u64(), 1_215_971_899_390_074_240);
        assert!(Xoshiro256StarStar::from_state([0; 4]).is_none());
    }

    #[test]
    fn uniform_doubles_are_in_range_and_balanced() {
        let mut g = Xoshiro256StarStar::seed_from_u64(42);
        let n = 100_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = g.next_f64();
            assert!((0.0..1.0).contains(&u));
            sum += u;
        }
        // Mean 1/2, standard error 1/sqrt(12 n) ~ 9e-4.
        assert!((sum / n as f64 - 0.5).abs() < 5e-3);
    }
}
