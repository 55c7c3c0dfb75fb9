//! Where a gain sits in its formula's stability analysis.

use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

use crate::formula::{Analysis, GainInterval};
use crate::Result;

/// How a tracker's formula and gain sit in the stability analysis: what a
/// run summary reports so that a gain at the edge of its stable range, or a
/// 0-unstable formula accepted by opt-in, is never silent.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct GainReport {
    /// The gain `h = λτ` (0 for NI, which has none).
    pub h: f64,
    /// The stable interval of `h` that contains the gain (`None` for NI and
    /// for a gain outside every stable interval, possible only with a
    /// 0-unstable formula).
    pub stable_range: Option<GainInterval>,
    /// Spectral radius of the error recursion at `h` (0 for NI): how much of
    /// the error each step keeps; near 1 the error decays slowly.
    pub spectral_radius: f64,
    /// `h` lies in the top [`GainReport::EDGE_FRACTION`] of its stable
    /// interval (or above `(1 − EDGE_FRACTION)·h_max` of an interval from 0),
    /// where rounding or a slightly different τ can tip the loop into
    /// instability.
    pub edge_of_range: bool,
    /// The formula fails the root condition and was accepted only through
    /// [`crate::StabilityPolicy::AllowUnstable`]: its errors grow.
    pub zero_unstable: bool,
}

impl GainReport {
    /// The share of a stable interval, at its upper end, counted as its edge.
    pub const EDGE_FRACTION: f64 = 0.1;

    /// The report of NI (no gain, nothing to flag).
    pub fn newton() -> Self {
        Self {
            h: 0.0,
            stable_range: None,
            spectral_radius: 0.0,
            edge_of_range: false,
            zero_unstable: false,
        }
    }

    /// The report for `h` from a formula's analysis.
    ///
    /// # Errors
    /// As [`crate::Formula::spectral_radius`].
    pub fn from_analysis(analysis: &Analysis, h: f64) -> Result<Self> {
        let range = analysis
            .stable_intervals()
            .iter()
            .find(|i| i.contains(h))
            .copied();
        let edge = range.is_some_and(|i| h >= i.hi - Self::EDGE_FRACTION * (i.hi - i.lo));
        Ok(Self {
            h,
            stable_range: range,
            spectral_radius: analysis.formula().spectral_radius(h)?,
            edge_of_range: edge,
            zero_unstable: !analysis.zero_stable(),
        })
    }

    /// One-line cautions for a run summary (empty when there is nothing to say).
    pub fn cautions(&self) -> Vec<String> {
        let mut out = Vec::new();
        if self.zero_unstable {
            out.push(format!(
                "the formula is 0-unstable (accepted by opt-in): its errors grow; spectral radius {:.4} at h = {}",
                self.spectral_radius, self.h
            ));
        }
        if let (true, Some(GainInterval { lo, hi })) = (self.edge_of_range, self.stable_range) {
            out.push(format!(
                "h = {} is at the edge of its stable range ({lo:.6}, {hi:.6}): spectral radius {:.4}",
                self.h, self.spectral_radius
            ));
        }
        out
    }
}
