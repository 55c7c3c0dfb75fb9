//! The tracker's watch over its own health (docs/real-plants.md, "No
//! silent divergence"): a loop that runs away shows as the task error and
//! the command gap `‖x_{k+1} − x_k‖_∞` both growing tenfold and more, window
//! after window. The watch compares each window's largest error and its last
//! gap with the window before: one window of such growth makes the step
//! unhealthy (a warning), two in a row end the loop with
//! [`ControlError::Diverging`]. It costs a comparison per step and a pass
//! over the inputs per window. A servo-inverting law's command is also held
//! within a gap of the measurement derived from the velocity limits
//! ([`GAP_FACTOR`]); a loop held there for a whole window has run away.

use crate::error::{ControlError, Result};

/// The length of a window (s); a divergence is told within two windows of
/// its growth, 0.05 s.
pub const HEALTH_WINDOW: f64 = 0.025;

/// The growth over one window that counts (tenfold).
pub const HEALTH_GROWTH: f64 = 10.0;

/// Errors (m or rad) below this never count as growing: a start from rest or
/// a lag building up rises from rounding level.
pub const HEALTH_ERROR_FLOOR: f64 = 1e-6;

/// Command gaps (rad or m per step) below this never count as growing.
pub const HEALTH_GAP_FLOOR: f64 = 1e-3;

/// The bound on a servo-inverting law's command gap, in steps of the
/// velocity limit: `|c_i − x_i| ≤ 10·v_i·τ/k_p`, `k_p` the servo gain the
/// law inverts (an estimate's floor while it estimates). A command beyond
/// it is held at it; held for a whole window, the loop has run away.
pub const GAP_FACTOR: f64 = 10.0;

/// What the watch saw at its last window.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct HealthFlags {
    /// The task error grew tenfold over the last window.
    pub error_growing: bool,
    /// The command gap grew tenfold over the last window.
    pub gap_growing: bool,
    /// The last command was held at its gap bound ([`GAP_FACTOR`]).
    pub gap_bounded: bool,
    /// An estimate identified online has gone twice its window without a
    /// fit accepted ([`zd_core::Law::estimate_overdue`]): the law still
    /// runs on its guess.
    pub unidentified: bool,
}

impl HealthFlags {
    /// Whether nothing grew.
    pub fn healthy(self) -> bool {
        !(self.error_growing || self.gap_growing || self.gap_bounded || self.unidentified)
    }

    /// The warnings, one phrase each.
    pub fn warnings(self) -> Vec<&'static str> {
        let mut w = Vec::new();
        if self.error_growing {
            w.push("the task error grew tenfold over the last 0.025 s");
        }
        if self.gap_growing {
            w.push("the command's gap from the measurement grew tenfold over the last 0.025 s");
        }
        if self.gap_bounded {
            w.push("the command was held at its gap bound from the measurement");
        }
        if self.unidentified {
            w.push("the servo's estimate has not been accepted in twice its window: the law runs on its guess");
        }
        w
    }
}

/// The watch: per window, the largest error and the gap at its end.
#[derive(Clone, Debug)]
pub(crate) struct HealthWatch {
    window: u32,
    count: u32,
    error: f64,
    /// The last window's largest error and end gap, once there is one.
    previous: Option<(f64, f64)>,
    /// Windows in a row in which both grew.
    growing: u32,
    /// Per input, the largest gap a command may have from the measurement
    /// (a servo-inverting law with velocity limits; none otherwise).
    gap_limit: Option<Vec<f64>>,
    /// Steps in a row held at the gap bound.
    held: u32,
    flags: HealthFlags,
}

impl HealthWatch {
    /// A watch for steps of `tau` seconds (windows of at least 5 steps).
    pub fn new(tau: f64) -> Self {
        let window = (HEALTH_WINDOW / tau).round().clamp(5.0, 1e6) as u32;
        Self {
            window,
            count: 0,
            error: 0.0,
            previous: None,
            growing: 0,
            gap_limit: None,
            held: 0,
            flags: HealthFlags::default(),
        }
    }

    /// With a bound on the command's gap from the measurement, per input
    /// (infinite entries: none for that input).
    pub fn with_gap_limit(mut self, limit: Vec<f64>) -> Self {
        self.gap_limit = limit.iter().any(|l| l.is_finite()).then_some(limit);
        self
    }

    /// With a bound on the command's gap that is set each step
    /// ([`HealthWatch::set_gap_limit`], for a model whose gain per step
    /// changes with the state), none for an input until then.
    pub fn with_gap_limit_per_step(mut self, inputs: usize) -> Self {
        self.gap_limit = Some(vec![f64::INFINITY; inputs]);
        self
    }

    /// Flags (or clears) an online estimate not accepted in time.
    pub fn set_unidentified(&mut self, overdue: bool) {
        self.flags.unidentified = overdue;
    }

    /// Sets input `i`'s gap bound (see
    /// [`HealthWatch::with_gap_limit_per_step`]); nothing without a bound.
    pub fn set_gap_limit(&mut self, i: usize, limit: f64) {
        if let Some(l) = self.gap_limit.as_mut().and_then(|l| l.get_mut(i)) {
            *l = limit;
        }
    }

    /// Back to a fresh start.
    pub fn reset(&mut self) {
        *self = Self {
            window: self.window,
            gap_limit: self.gap_limit.take(),
            ..Self::new(1.0)
        };
    }

    /// What the last window showed.
    pub fn flags(&self) -> HealthFlags {
        self.flags
    }

    /// One step's task error, from `x_k` to the command `next`.
    ///
    /// # Errors
    /// [`ControlError::Diverging`] after two windows in a row of tenfold
    /// growth of both the error and the gap.
    #[inline]
    pub fn observe(&mut self, error: f64, x_k: &[f64], next: &mut [f64]) -> Result<()> {
        if self.gap_limit.is_some() {
            self.bound_gap(x_k, next)?;
        }
        self.error = self.error.max(error);
        self.count += 1;
        if self.count < self.window {
            return Ok(());
        }
        self.end_window(x_k, next)
    }

    /// Holds the command within its gap bound; a window of held steps in a
    /// row is a runaway.
    fn bound_gap(&mut self, x_k: &[f64], next: &mut [f64]) -> Result<()> {
        let Some(limit) = &self.gap_limit else {
            return Ok(());
        };
        let mut held = false;
        let mut gap = 0.0f64;
        for ((c, x), l) in next.iter_mut().zip(x_k).zip(limit) {
            let d = *c - x;
            gap = gap.max(d.abs());
            if d.abs() > *l {
                *c = x + l.copysign(d);
                held = true;
            }
        }
        self.flags.gap_bounded = held;
        self.held = if held { self.held + 1 } else { 0 };
        if self.held >= self.window {
            return Err(ControlError::Diverging {
                error: self.error,
                gap,
                held: true,
            });
        }
        Ok(())
    }

    fn end_window(&mut self, x_k: &[f64], next: &[f64]) -> Result<()> {
        let gap = x_k
            .iter()
            .zip(next)
            .fold(0.0f64, |g, (a, b)| g.max((b - a).abs()));
        let error = self.error;
        (self.count, self.error) = (0, 0.0);
        let Some((e0, g0)) = self.previous.replace((error, gap)) else {
            return Ok(());
        };
        self.flags = HealthFlags {
            error_growing: error > HEALTH_ERROR_FLOOR && error > HEALTH_GROWTH * e0,
            gap_growing: gap > HEALTH_GAP_FLOOR && gap > HEALTH_GROWTH * g0,
            gap_bounded: self.flags.gap_bounded,
            unidentified: self.flags.unidentified,
        };
        let both = self.flags.error_growing && self.flags.gap_growing;
        self.growing = if both { self.growing + 1 } else { 0 };
        if self.growing >= 2 {
            return Err(ControlError::Diverging {
                error,
                gap,
                held: false,
            });
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds `steps` steps whose error and gap are `f(k)`.
    fn feed(
        w: &mut HealthWatch,
        steps: usize,
        mut f: impl FnMut(usize) -> (f64, f64),
    ) -> Result<usize> {
        for k in 0..steps {
            let (e, g) = f(k);
            w.observe(e, &[0.0], &mut [g])?;
        }
        Ok(steps)
    }

    #[test]
    fn a_runaway_is_told_within_two_windows_of_its_growth() {
        let mut w = HealthWatch::new(1e-3);
        assert_eq!(w.window, 25);
        // Steady for 0.2 s, then both grow by 15 % per step (×33 per window).
        feed(&mut w, 200, |_| (1e-5, 1e-4)).unwrap();
        assert!(w.flags().healthy());
        let mut last = 0;
        let r = feed(&mut w, 200, |k| {
            last = k;
            let g = 1.15f64.powi(k as i32);
            (1e-5 * g, 1e-4 * g)
        });
        assert!(matches!(r, Err(ControlError::Diverging { .. })), "{r:?}");
        assert!(last < 3 * 25, "told after {last} steps");
    }

    #[test]
    fn a_lag_building_up_or_an_error_alone_is_not_a_divergence() {
        // A lag rising from 0 to 1e-4 m within the first window, gaps small.
        let mut w = HealthWatch::new(1e-3);
        feed(&mut w, 2000, |k| {
            (1e-4 * (1.0 - (-(k as f64) / 10.0).exp()), 2e-4)
        })
        .unwrap();
        assert!(w.flags().healthy());
        // An error that grows alone (a path leaving the reach, a
        // singularity crossed) warns, but the commands stay near the arm.
        let mut w = HealthWatch::new(1e-3);
        feed(&mut w, 50, |_| (1e-9, 1e-4)).unwrap();
        feed(&mut w, 200, |k| (1e-9 * 1.2f64.powi(k as i32), 1e-4)).unwrap();
        assert!(w.flags().error_growing && !w.flags().gap_growing);
        assert_eq!(w.flags().warnings().len(), 1);
    }

    #[test]
    fn a_command_beyond_its_gap_bound_is_held_and_a_window_of_it_ends_the_loop() {
        let mut w = HealthWatch::new(1e-3).with_gap_limit(vec![0.5, f64::INFINITY]);
        let mut next = [0.2, 3.0];
        w.observe(1e-5, &[0.0, 0.0], &mut next).unwrap();
        assert_eq!(next, [0.2, 3.0]);
        assert!(w.flags().healthy());
        let mut next = [-2.0, 3.0];
        w.observe(1e-5, &[0.0, 0.0], &mut next).unwrap();
        assert_eq!(next, [-0.5, 3.0]);
        assert!(w.flags().gap_bounded && !w.flags().healthy());
        let r = (0..30).try_for_each(|_| w.observe(1e-5, &[0.0, 0.0], &mut [7.0, 0.0]));
        assert!(matches!(r, Err(ControlError::Diverging { .. })), "{r:?}");
        assert!(HealthWatch::new(1e-3)
            .with_gap_limit(vec![f64::INFINITY])
            .gap_limit
            .is_none());
    }
}
