//! The workspace's one seeded generator: SplitMix64, small, the same
//! stream on every platform. The formula design search samples with it, and
//! the tests of every crate draw their seeded cases from it.

/// SplitMix64 from a seed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// The next value in `[0, 1)` (53 random bits).
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// The next value in `[-1, 1)`.
    pub fn next_signed(&mut self) -> f64 {
        2.0 * self.next_f64() - 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stream_is_splitmix64() {
        // The first output of SplitMix64 from seed 0 (its published test value).
        assert_eq!(SplitMix(0).next_u64(), 0xE220_A839_7B1D_CDAF);
        let mut r = SplitMix(7);
        for _ in 0..1000 {
            let (u, s) = (r.clone().next_f64(), r.next_signed());
            assert!((0.0..1.0).contains(&u) && (-1.0..1.0).contains(&s));
            assert_eq!(s, 2.0 * u - 1.0);
        }
    }
}
