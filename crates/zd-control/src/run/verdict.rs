//! Whether a run tracked: the verdict every run summary carries, the
//! tolerance it is judged against, and the warnings in words beside it
//! (docs/reliability.md, "Verdicts").

use std::fmt;

use crate::tracker::GainReport;

/// What a run achieved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Verdict {
    /// The steady-state error stayed within the tolerance, with no clamp,
    /// damped step or gain caution in the steady-state window.
    Tracked,
    /// Within the tolerance, but with clamps, damped steps, least-squares
    /// tracking or a gain or formula caution in the steady-state window.
    Degraded,
    /// The steady-state error exceeded the tolerance, the run diverged or it
    /// ended in an error.
    Failed,
}

impl Verdict {
    /// `"tracked"`, `"degraded"` or `"failed"`.
    pub fn name(self) -> &'static str {
        match self {
            Verdict::Tracked => "tracked",
            Verdict::Degraded => "degraded",
            Verdict::Failed => "failed",
        }
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The largest steady-state errors a run may have and still count as tracking.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Tolerance {
    /// Position (m).
    pub position: f64,
    /// Orientation (rad; pose tasks only).
    pub orientation: f64,
}

impl Tolerance {
    /// The share of the path's size that is the default position tolerance.
    pub const SIZE_FRACTION: f64 = 0.01;
    /// The default orientation tolerance (rad), about 0.57°.
    pub const DEFAULT_ORIENTATION: f64 = 0.01;
    /// The position tolerance used when the path has no size (a point).
    pub const FLOOR: f64 = 1e-6;

    /// 1 % of a path's size (m), and [`Tolerance::DEFAULT_ORIENTATION`].
    pub fn for_size(size: f64) -> Self {
        let position = Self::SIZE_FRACTION * size;
        Self {
            position: if position.is_finite() && position > 0.0 {
                position
            } else {
                Self::FLOOR
            },
            orientation: Self::DEFAULT_ORIENTATION,
        }
    }
}

/// What happened in the steady-state window (the updates `k ≥ K/2`), the
/// evidence a verdict is drawn from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct WindowCounts {
    /// Updates in the window.
    pub updates: u64,
    /// Updates in which damping engaged.
    pub damped: u64,
    /// Clamped joints (or legs), summed over the window's updates.
    pub clamps: u64,
}

/// Everything a verdict is drawn from.
pub(crate) struct Evidence<'a> {
    pub msste: f64,
    pub msste_orientation: f64,
    pub tolerance: Tolerance,
    pub window: WindowCounts,
    pub min_sigma: f64,
    pub gain: &'a GainReport,
    pub least_squares: Option<String>,
    /// Steps whose task the bounds held, in words.
    pub bounds: Option<String>,
    /// Why collision pairs held the task, when they did on any step.
    pub collision: Option<String>,
    /// Steps whose null-space objectives were scaled down, in words.
    pub objectives: Option<String>,
    /// The input the run's first clamp held, in words.
    pub first_clamped: Option<String>,
}

impl Evidence<'_> {
    /// The verdict and its warnings, most serious first.
    pub fn judge(&self) -> (Verdict, Vec<String>) {
        let mut failed = Vec::new();
        if self.msste > self.tolerance.position {
            failed.push(format!(
                "the steady-state position error {:.3e} m exceeds the tolerance {:.3e} m",
                self.msste, self.tolerance.position
            ));
        }
        if self.msste_orientation > self.tolerance.orientation {
            failed.push(format!(
                "the steady-state orientation error {:.3e} rad exceeds the tolerance {:.3e} rad",
                self.msste_orientation, self.tolerance.orientation
            ));
        }
        let mut degraded = Vec::new();
        let w = self.window;
        if w.damped > 0 {
            degraded.push(format!(
                "{} of {} steady-state updates were damped near a singularity (smallest sigma_min {:.3e}, scaled)",
                w.damped, w.updates, self.min_sigma
            ));
        }
        if w.clamps > 0 {
            let first = self
                .first_clamped
                .as_ref()
                .map_or(String::new(), |j| format!(" (the run's first held {j})"));
            degraded.push(format!(
                "{} clamps at the limits in the steady-state window{first}",
                w.clamps
            ));
        }
        degraded.extend(self.gain.cautions());
        degraded.extend(self.least_squares.clone());
        degraded.extend(self.bounds.clone());
        degraded.extend(self.collision.clone());
        degraded.extend(self.objectives.clone());
        let verdict = if !failed.is_empty() {
            Verdict::Failed
        } else if !degraded.is_empty() {
            Verdict::Degraded
        } else {
            Verdict::Tracked
        };
        failed.extend(degraded);
        (verdict, failed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn evidence(msste: f64, window: WindowCounts, gain: &GainReport) -> Evidence<'_> {
        Evidence {
            msste,
            msste_orientation: 0.0,
            tolerance: Tolerance::for_size(0.05),
            window,
            min_sigma: 0.3,
            gain,
            least_squares: None,
            bounds: None,
            collision: None,
            objectives: None,
            first_clamped: None,
        }
    }

    #[test]
    fn verdicts_follow_the_tolerance_and_the_window() {
        let g = GainReport::newton();
        let quiet = WindowCounts {
            updates: 10,
            ..WindowCounts::default()
        };
        assert_eq!(
            evidence(4e-4, quiet, &g).judge(),
            (Verdict::Tracked, vec![])
        );
        let (v, w) = evidence(6e-4, quiet, &g).judge();
        assert_eq!(v, Verdict::Failed);
        assert!(w[0].contains("exceeds the tolerance 5.000e-4 m"), "{w:?}");
        let damped = WindowCounts { damped: 3, ..quiet };
        let (v, w) = evidence(1e-6, damped, &g).judge();
        assert_eq!(v, Verdict::Degraded);
        assert!(
            w[0].starts_with("3 of 10 steady-state updates were damped"),
            "{w:?}"
        );
        // A failure keeps the degraded evidence as further warnings.
        let (v, w) = evidence(1.0, damped, &g).judge();
        assert_eq!((v, w.len()), (Verdict::Failed, 2));
        let mut pose = evidence(1e-6, quiet, &g);
        pose.msste_orientation = 0.02;
        assert_eq!(pose.judge().0, Verdict::Failed);
    }

    #[test]
    fn a_sizeless_path_gets_the_floor() {
        assert_eq!(Tolerance::for_size(0.0).position, Tolerance::FLOOR);
        assert_eq!(Tolerance::for_size(f64::NAN).position, Tolerance::FLOOR);
        assert_eq!(Tolerance::for_size(2.0).position, 0.02);
    }
}
