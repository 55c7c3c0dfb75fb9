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

    /// The next standard normal value (Box–Muller on two uniform draws).
    pub fn next_gaussian(&mut self) -> f64 {
        let u1 = 1.0 - self.next_f64(); // in (0, 1], so the logarithm is finite
        let u2 = self.next_f64();
        libm::sqrt(-2.0 * libm::log(u1)) * libm::cos(core::f64::consts::TAU * u2)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_draws_have_mean_zero_and_unit_variance() {
        let mut r = SplitMix(3);
        let n = 200_000;
        let draws: alloc::vec::Vec<f64> = (0..n).map(|_| r.next_gaussian()).collect();
        let mean = draws.iter().sum::<f64>() / n as f64;
        let var = draws.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
        // Standard errors: 1/√n ≈ 2.2e-3 for the mean, √(2/n) ≈ 3.2e-3 for the variance.
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.015, "{var}");
        assert!(draws.iter().all(|x| x.is_finite()));
    }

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
