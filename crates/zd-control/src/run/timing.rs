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
    /// 99.9th percentile (what a real-time loop's budget is judged by).
    #[cfg_attr(feature = "serde", serde(default))]
    pub p999_ns: f64,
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
            p999_ns: at(0.999),
            max_ns: samples[n - 1] as f64,
        }
    }
}

/// Per-update times kept in constant memory whatever the run's length: a
/// histogram with one bin per nanosecond below 64 ns and bins 1 % wide
/// above (to 10¹² ns), about 15 KB. The mean and the largest are exact;
/// the median and the 99th and 99.9th percentiles are within 0.5 % of the true order
/// statistic (the bin's geometric middle), exact below 64 ns.
#[derive(Clone, Debug)]
pub struct TimingSketch {
    counts: Vec<u64>,
    n: u64,
    sum: f64,
    max: u64,
}

impl Default for TimingSketch {
    fn default() -> Self {
        Self::new()
    }
}

impl TimingSketch {
    /// Values below this have a bin each.
    const EXACT: u64 = 64;
    /// The relative width of a bin above [`TimingSketch::EXACT`].
    const WIDTH: f64 = 0.01;
    /// Bins above [`TimingSketch::EXACT`], up to 10¹² ns.
    const LOG_BINS: usize = 1700;

    /// An empty sketch.
    pub fn new() -> Self {
        Self {
            counts: vec![0; Self::EXACT as usize + Self::LOG_BINS],
            n: 0,
            sum: 0.0,
            max: 0,
        }
    }

    /// Counts one time of `ns` nanoseconds.
    pub fn push(&mut self, ns: u64) {
        self.n += 1;
        self.sum += ns as f64;
        self.max = self.max.max(ns);
        let bin = Self::bin(ns).min(self.counts.len() - 1);
        self.counts[bin] += 1;
    }

    fn bin(ns: u64) -> usize {
        if ns < Self::EXACT {
            return ns as usize;
        }
        let k = ((ns as f64 / Self::EXACT as f64).ln() / Self::WIDTH.ln_1p()).floor();
        Self::EXACT as usize + k as usize
    }

    /// The value a bin stands for: itself below 64 ns, its geometric middle above.
    fn value(bin: usize) -> f64 {
        if bin < Self::EXACT as usize {
            return bin as f64;
        }
        let k = (bin - Self::EXACT as usize) as f64;
        Self::EXACT as f64 * (1.0 + Self::WIDTH).powf(k + 0.5)
    }

    /// The value of rank `round(q (n − 1))` (0-based), as [`Timing::from_nanos`] takes it.
    fn quantile(&self, q: f64) -> f64 {
        let rank = (q * (self.n - 1) as f64).round() as u64;
        let mut seen = 0;
        for (bin, &c) in self.counts.iter().enumerate() {
            seen += c;
            if seen > rank {
                return Self::value(bin).min(self.max as f64);
            }
        }
        self.max as f64
    }

    /// The statistics.
    pub fn timing(&self) -> Timing {
        if self.n == 0 {
            return Timing::default();
        }
        Timing {
            mean_ns: self.sum / self.n as f64,
            median_ns: self.quantile(0.5),
            p99_ns: self.quantile(0.99),
            p999_ns: self.quantile(0.999),
            max_ns: self.max as f64,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sketch_agrees_with_the_sorted_samples_to_half_a_percent() {
        let mut rng = zd_core::SplitMix(7);
        let mut samples: Vec<u64> = (0..200_000)
            .map(|_| {
                let x = rng.next_f64();
                // Most near 300 ns, a tail to 50 µs, a few tiny.
                (if x < 0.01 {
                    40.0
                } else {
                    250.0 + 100.0 * rng.next_f64()
                } + if x > 0.995 { 5e4 * rng.next_f64() } else { 0.0 }) as u64
            })
            .collect();
        let mut sketch = TimingSketch::new();
        samples.iter().for_each(|&s| sketch.push(s));
        let (exact, approx) = (Timing::from_nanos(&mut samples), sketch.timing());
        assert_eq!(approx.max_ns, exact.max_ns);
        assert!((approx.mean_ns - exact.mean_ns).abs() <= 1e-9 * exact.mean_ns);
        for (a, e) in [
            (approx.median_ns, exact.median_ns),
            (approx.p99_ns, exact.p99_ns),
        ] {
            assert!((a - e).abs() <= 0.005 * e + 0.5, "{a} vs {e}");
        }
        let mut small = TimingSketch::new();
        (1..=50).for_each(|v| small.push(v));
        assert_eq!(small.timing().median_ns, 26.0);
        assert_eq!(TimingSketch::new().timing(), Timing::default());
    }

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
