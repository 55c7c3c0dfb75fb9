//! Axis ranges and tick labels: nice steps (1, 2, 5 × 10^k), one label
//! format per axis, `10^k` on log axes, and the robust range of a log axis.

/// How an axis maps its values.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Scale {
    /// Evenly spaced values.
    #[default]
    Linear,
    /// Evenly spaced decades (positive values only).
    Log,
}

impl Scale {
    /// The drawn coordinate of a value (`log10` on a log axis), `None` when
    /// it cannot be drawn.
    pub(crate) fn map(self, v: f64) -> Option<f64> {
        match self {
            Scale::Linear => v.is_finite().then_some(v),
            Scale::Log => (v.is_finite() && v > 0.0).then(|| v.log10()),
        }
    }
}

/// The nice step (1, 2 or 5 × 10^k) that cuts `span` into about `count` parts.
pub fn nice_step(span: f64, count: usize) -> f64 {
    let raw = (span / count.max(1) as f64).abs();
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let decade = 10f64.powf(raw.log10().floor());
    let m = raw / decade;
    let nice = if m <= 1.0 {
        1.0
    } else if m <= 2.0 {
        2.0
    } else if m <= 5.0 {
        5.0
    } else {
        10.0
    };
    nice * decade
}

/// The range of drawn coordinates `lo..hi` and its step, for values `v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Axis {
    pub lo: f64,
    pub hi: f64,
    pub step: f64,
    pub scale: Scale,
}

impl Axis {
    /// Fitted to the drawn coordinates `coords` (already mapped), with `pad`
    /// (a fraction of the span) on each side; a log axis spans whole decades.
    pub fn fit(coords: &[f64], scale: Scale, pad: f64) -> Self {
        let (mut lo, mut hi) = coords
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        if hi - lo < 1e-12 * lo.abs().max(1.0) {
            let d = if scale == Scale::Log {
                0.5
            } else {
                0.5 * lo.abs().max(1e-3)
            };
            (lo, hi) = (lo - d, hi + d);
        }
        let span = hi - lo;
        match scale {
            Scale::Linear => Self::with_range(lo - pad * span, hi + pad * span, scale),
            // A curve never lies on the frame: at least a sixth of a decade
            // inside it.
            Scale::Log => Self::with_range((lo - 0.15).floor(), (hi + 0.15).ceil(), scale),
        }
    }

    /// The axis over `lo..hi` with its step.
    pub fn with_range(lo: f64, hi: f64, scale: Scale) -> Self {
        let step = match scale {
            Scale::Linear => nice_step(hi - lo, 6),
            Scale::Log => nice_step(hi - lo, 8).max(1.0).round(),
        };
        Self {
            lo,
            hi,
            step,
            scale,
        }
    }

    /// How many labels plotters should aim for.
    pub fn label_count(&self) -> usize {
        (((self.hi - self.lo) / self.step).round() as usize + 1).clamp(2, 20)
    }

    /// The label of the drawn coordinate `c`: one fixed format per linear
    /// axis (as many decimals as its step needs), `10^k` at whole decades of
    /// a log axis and nothing between them.
    pub fn label(&self, c: f64) -> String {
        match self.scale {
            Scale::Linear => {
                let decimals = (-self.step.log10().floor()).max(0.0) as usize;
                let v = if c.abs() < 1e-9 * self.step { 0.0 } else { c };
                format!("{v:.decimals$}")
            }
            Scale::Log => {
                let k = c.round();
                if (c - k).abs() > 1e-6 || (k as i64) % (self.step as i64).max(1) != 0 {
                    String::new()
                } else {
                    format!("10{}", superscript(k as i64))
                }
            }
        }
    }
}

/// `k` in superscript digits (`⁻¹²`).
fn superscript(k: i64) -> String {
    const DIGITS: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if k < 0 {
        s.push('⁻');
    }
    for c in k.unsigned_abs().to_string().chars() {
        s.push(DIGITS[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

/// The robust lower end of a log axis's data (drawn coordinates): a decade
/// below the 1st percentile, or the minimum if that is higher. Values
/// below it are outliers, clipped and marked.
pub(crate) fn robust_floor(coords: &[f64]) -> Option<f64> {
    if coords.is_empty() {
        return None;
    }
    let mut sorted = coords.to_vec();
    sorted.sort_by(f64::total_cmp);
    let p01 = sorted[(sorted.len() - 1) / 100];
    Some(sorted[0].max(p01 - 1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_one_two_or_five_times_a_power_of_ten() {
        assert_eq!(nice_step(1.0, 5), 0.2);
        assert_eq!(nice_step(0.39, 6), 0.1);
        assert_eq!(nice_step(7.0, 6), 2.0);
        assert!((nice_step(3e-4, 6) - 5e-5).abs() < 1e-18);
    }

    #[test]
    fn labels_share_one_format_and_log_axes_say_ten_to_the_k() {
        let a = Axis::with_range(-0.133, 0.257, Scale::Linear);
        assert_eq!(a.step, 0.1);
        assert_eq!(
            (a.label(0.2), a.label(-0.1), a.label(1e-17)),
            ("0.2".into(), "-0.1".into(), "0.0".into())
        );
        let b = Axis::with_range(0.0, 0.03, Scale::Linear);
        assert_eq!((b.step, b.label(0.005)), (0.005, "0.005".into()));
        let l = Axis::with_range(-13.0, -3.0, Scale::Log);
        assert_eq!(l.label(-4.0), "10⁻⁴");
        assert_eq!(l.label(-4.5), "");
        assert_eq!(Axis::with_range(-3.0, 2.0, Scale::Log).label(0.0), "10⁰");
    }

    #[test]
    fn an_outlier_far_below_the_data_does_not_set_a_log_axis() {
        let mut v: Vec<f64> = (0..1000).map(|i| -5.0 + (i as f64) * 1e-3).collect();
        v.push(-19.0);
        // A decade below the 1st percentile (-4.991), not the outlier's -19.
        assert!((robust_floor(&v).unwrap() + 5.991).abs() < 1e-12);
        let fit = Axis::fit(&[-5.0, -4.0], Scale::Log, 0.0);
        // Whole decades, with the data at least a sixth of one inside.
        assert_eq!((fit.lo, fit.hi), (-6.0, -3.0));
        let fit = Axis::fit(&[-4.7, -4.3], Scale::Log, 0.0);
        assert_eq!((fit.lo, fit.hi), (-5.0, -4.0));
        assert_eq!(Scale::Log.map(-1.0), None);
    }
}
