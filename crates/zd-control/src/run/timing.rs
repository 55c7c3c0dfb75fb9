//! Per-update compute time statistics.

/// Statistics of per-update compute times (monotonic clock), in nanoseconds.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Timing {
    /// Mean: the paper's ACTPU (average computing time per update).
    pub mean_ns: f64,
    /// Median.
    pub median_ns: f64,
    /// 99th percentile.
    pub p99_ns: f64,
    /// Largest.
    pub max_ns: f64,
}

impl Timing {
    /// Statistics of `samples` (sorted in place).
    pub fn from_nanos(samples: &mut [u64]) -> Self {
        if samples.is_empty() {
            return Self::default();
        }
        samples.sort_unstable();
        let n = samples.len();
        let at = |q: f64| samples[((q * (n - 1) as f64).round() as usize).min(n - 1)] as f64;
        Self {
            mean_ns: samples.iter().map(|&v| v as f64).sum::<f64>() / n as f64,
            median_ns: at(0.5),
            p99_ns: at(0.99),
            max_ns: samples[n - 1] as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics_of_known_samples() {
        let mut s: Vec<u64> = (1..=100).rev().collect();
        let t = Timing::from_nanos(&mut s);
        assert_eq!(t.mean_ns, 50.5);
        assert_eq!(t.median_ns, 51.0);
        assert_eq!(t.p99_ns, 99.0);
        assert_eq!(t.max_ns, 100.0);
        assert_eq!(Timing::from_nanos(&mut []), Timing::default());
    }
}
