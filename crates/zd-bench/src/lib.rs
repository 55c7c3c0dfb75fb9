#![doc = include_str!("../README.md")]
#![deny(missing_docs)]

/// `count` joint configurations of length `n` in `[-1, 1)`, from a fixed
/// seed (a 64-bit linear congruential generator), so every run benchmarks
/// the same inputs.
pub fn seeded_configurations(n: usize, count: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut state = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    (0..count)
        .map(|_| (0..n).map(|_| next()).collect())
        .collect()
}
