//! The tracker's watch over its own health (docs/reliability.md, "The
//! health watch"). It rests on invariants of a loop that tracks, not on one
//! growth factor:
//!
//! - **A bounded command gap.** Where the inputs have velocity limits, a
//!   command is never further from the measurement than
//!   [`GAP_FACTOR`]`·v·τ/k` (`k` the servo gain the law inverts, 1 without
//!   one): a command beyond it is held at it, and a whole window of held
//!   steps over which the error did not shrink ([`HOLD_SHRINK`]) is a
//!   runaway.
//! - **An error that stays within its bound, and actuators that are not
//!   held at their limits.** The task error past the task's own tolerance
//!   ([`WatchConfig::tolerance`]), reached by growth window after window
//!   ([`RISE_FACTOR`]), flags the step within two windows (0.05 s);
//!   lasting [`WatchConfig::diverge_after`] with, in at least half its
//!   windows, commands held at their gap bound or changed by the inputs'
//!   limits while the arm missed them (a limit cycle), it ends the loop. A
//!   path out of reach, an arm resting at its limit, or a steady lag behind
//!   a servo is flagged but is no divergence.
//! - **A measurement the model predicted.** Each measurement is compared
//!   with the law's prediction of it: the command for the paper's law
//!   (which assumes the arm reaches it), the actuator model's target
//!   otherwise (a law told of a latency is not compared). A window whose
//!   miss, projected on the predicted motion, exceeds [`MISMATCH_SHARE`]
//!   of that motion (the arm fell short of it, or overshot it; noise
//!   averages out) says that the model does not match the plant.
//! - **Actuators not held at their limits.** A rigid-body servo's model
//!   knows the actuators' effort limits (the URDF's `effort`); a window in
//!   which most commands ask for more torque than that is flagged
//!   (`saturated`), and it makes an excess a divergence.
//! - Fast growth: the error and the gap both growing tenfold
//!   ([`HEALTH_GROWTH`]) in each of two windows ends the loop at once.
//!
//! It costs a few comparisons per step and a pass over the inputs per
//! window.

use crate::error::{ControlError, DivergingCause, Result};

/// The length of a window (s).
pub const HEALTH_WINDOW: f64 = 0.025;

/// The growth over one window of both the error and the gap that counts as
/// fast (tenfold).
pub const HEALTH_GROWTH: f64 = 10.0;

/// Errors (m or rad) below this never count as growing or in excess: a start
/// from rest or a lag building up rises from rounding level.
pub const HEALTH_ERROR_FLOOR: f64 = 1e-6;

/// Command gaps (rad or m per step) below this never count as growing.
pub const HEALTH_GAP_FLOOR: f64 = 1e-3;

/// The bound on a command's gap, in steps of the velocity limit:
/// `|c_i − x_i| ≤ 10·v_i·τ/k`, `k` the servo gain the law inverts (an
/// estimate's floor while it estimates; 1 for the paper's law).
pub const GAP_FACTOR: f64 = 10.0;

/// A window of commands held at the gap bound is a runaway unless the error
/// shrank below this share of its value when the holding began (an offset
/// start corrected at the bound).
pub const HOLD_SHRINK: f64 = 0.9;

/// The growth per window that makes a rise: an error reaches excess through
/// two windows in a row that each grew by at least this factor (a lag
/// building up after a start or a ramp grows by less).
pub const RISE_FACTOR: f64 = 1.5;

/// The share of its predicted motion the arm may fall short of or overshoot
/// over a window before the watch says the model does not match the plant.
pub const MISMATCH_SHARE: f64 = 0.5;

/// The run's systematic prediction miss, as a share of the predicted motion
/// per step ([`crate::ZdTracker::model_miss`]), past which the watch notes that
/// the model does not match the plant exactly ([`HealthFlags::inexact`]).
pub const MODEL_MISS_NOTE: f64 = 1e-5;

/// The windows a model is graded over before [`HealthFlags::inexact`] may
/// be set.
pub const MODEL_MISS_WINDOWS: u32 = 10;

/// What the watch is told of the task: how large an error may grow and how
/// long an excess may last.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct WatchConfig {
    /// The task's tolerance (m for a position, plus rad for a pose's
    /// orientation): an error past it, reached by growth, is in excess
    /// whatever its settled level. [`WatchConfig::DEFAULT_TOLERANCE`] by
    /// default; a run sets its own ([`crate::Tolerance`]).
    pub tolerance: f64,
    /// How long (s) an excess may last before the loop ends with
    /// [`ControlError::Diverging`].
    pub diverge_after: f64,
}

impl WatchConfig {
    /// The default tolerance, 0.01 (1 cm, or 1 cm and 0.01 rad together).
    pub const DEFAULT_TOLERANCE: f64 = 0.01;
    /// The default time an excess may last, 0.25 s.
    pub const DEFAULT_DIVERGE_AFTER: f64 = 0.25;

    /// Checks both values: positive (the tolerance may be infinite: no
    /// absolute bound) and the time finite.
    ///
    /// # Errors
    /// [`ControlError::InvalidConfig`] naming the bad one.
    pub fn check(&self) -> Result<()> {
        if self.tolerance.is_nan() || self.tolerance <= 0.0 {
            return Err(ControlError::InvalidConfig {
                field: "watch.tolerance",
                reason: format!("must be positive, got {}", self.tolerance),
            });
        }
        if !(self.diverge_after > 0.0 && self.diverge_after.is_finite()) {
            return Err(ControlError::InvalidConfig {
                field: "watch.diverge_after",
                reason: format!("must be a positive time (s), got {}", self.diverge_after),
            });
        }
        Ok(())
    }
}

impl Default for WatchConfig {
    fn default() -> Self {
        Self {
            tolerance: Self::DEFAULT_TOLERANCE,
            diverge_after: Self::DEFAULT_DIVERGE_AFTER,
        }
    }
}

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
    /// The task error rose past the tolerance window after window, and
    /// has not come back.
    pub error_excess: bool,
    /// Over the last window the arm fell short of (or overshot) more than
    /// [`MISMATCH_SHARE`] of the motion the law's model predicted: the
    /// model does not match the plant.
    pub mismatch: bool,
    /// Over most of the last window the commands asked an actuator for
    /// more than its effort limit (the URDF's `effort`): held at its
    /// limit, the arm does not follow them as the model predicts.
    pub saturated: bool,
    /// A note, not a fault (it leaves [`HealthFlags::healthy`] true): over
    /// the run the arm's motion missed the model's prediction by more than
    /// [`MODEL_MISS_NOTE`] of it, systematically (above the noise; see
    /// [`crate::ZdTracker::model_miss`]): the model does not match the plant
    /// exactly, and the tracking error is that much above what the law
    /// reaches with the right model.
    pub inexact: bool,
}

impl HealthFlags {
    /// Whether nothing grew, nothing was held and the model matched.
    pub fn healthy(self) -> bool {
        !(self.error_growing
            || self.gap_growing
            || self.gap_bounded
            || self.unidentified
            || self.error_excess
            || self.mismatch
            || self.saturated)
    }

    /// The warnings, one phrase each.
    pub fn warnings(self) -> Vec<&'static str> {
        let phrases = [
            (self.error_growing, "the task error grew tenfold over the last 0.025 s"),
            (self.gap_growing, "the command's gap from the measurement grew tenfold over the last 0.025 s"),
            (self.gap_bounded, "the command was held at its gap bound from the measurement"),
            (self.unidentified, "the servo's estimate has not been accepted in twice its window: the law runs on its guess"),
            (self.error_excess, "the task error rose past the tolerance window after window and stays there"),
            (self.mismatch, "the arm does not move as the law's model predicts (the model does not match the plant: is there a servo lag or a latency to tell it?)"),
            (self.saturated, "the commands asked the actuators for more than their effort limits over most of the last 0.025 s (held at their limits, the arm cannot follow)"),
            (self.inexact, "the arm's motion misses the model's prediction systematically (by more than 1e-5 of the motion): the model does not match the plant exactly (its gains, inertia, gravity, damping, substeps or latency)"),
        ];
        phrases
            .into_iter()
            .filter(|(on, _)| *on)
            .map(|(_, p)| p)
            .collect()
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
    /// Windows in a row in which both grew tenfold.
    growing: u32,
    /// Per input, the largest gap a command may have from the measurement
    /// (inputs with velocity limits; none otherwise).
    gap_limit: Option<Vec<f64>>,
    /// Steps in a row held at the gap bound, and the error when they began.
    held: u32,
    hold_error: f64,
    /// Whether a step of the current window was held, or had its command
    /// changed by the inputs' limits ([`HealthWatch::note_limited`]).
    held_in_window: bool,
    limited_in_window: bool,
    /// Whether a constraint of the step (a collision pair) kept a step of
    /// the current window from its task ([`HealthWatch::note_constrained`]).
    constrained_in_window: bool,
    /// Steps of the current window whose command asked an actuator for
    /// more than its effort ([`HealthWatch::note_saturated`]).
    saturated_steps: u32,
    excess: Excess,
    /// The paper's law's prediction of the next measurement (its command),
    /// when the law has no actuator model.
    prediction: Option<Box<Prediction>>,
    flags: HealthFlags,
}

/// The excess rule's state ([`WatchConfig`]).
#[derive(Clone, Copy, Debug)]
struct Excess {
    tolerance: f64,
    /// Windows an excess may last.
    limit: u32,
    /// Windows in a row that grew by [`RISE_FACTOR`].
    rising: u32,
    /// The windows of the excess in progress, and how many of them a held
    /// command or a missed prediction corroborated.
    windows: u32,
    corroborated: u32,
}

/// The law's prediction of the next measurement against the measurement:
/// over a window, the miss projected on the predicted motion, summed, and
/// the predicted motion's square, summed. Their ratio is 0 when the model
/// matches, −1 when the arm stays put (a latency, a lag the law was not
/// told), +1 when it overshoots by the whole motion; noise averages out.
///
/// Over the run it also grades the model ([`HealthWatch::model_miss`]):
/// per window the miss vectors' sum `s` and their squares' sum `q`, whose
/// difference `|s|² − q` (the products of distinct steps' misses) is the
/// window's systematic miss squared times its pairs of steps, while a
/// measurement's noise, which the next prediction carries with the opposite
/// sign, adds nothing to it on average, or less. What noise could add by
/// chance, three standard deviations of the sum (`3·√(2 Σ q²)`, the spread
/// of `|s|² − q` for independent misses), is taken off. A miss that
/// alternates from step to step (a limit cycle) cancels there: the grade is
/// for a loop the watch does not flag.
#[derive(Clone, Debug)]
struct Prediction {
    last_x: Vec<f64>,
    last_p: Vec<f64>,
    valid: bool,
    projected: f64,
    motion: f64,
    /// This window's miss vectors summed, their squares summed, and their
    /// number.
    miss_sum: Vec<f64>,
    miss_square: f64,
    compared: u32,
    /// Over the run: the windows' `|s|² − q`, `q²` and pairs of steps,
    /// summed; the predicted motion's square and the steps compared.
    cross: f64,
    square_square: f64,
    pairs: f64,
    run_motion: f64,
    run_compared: f64,
}

impl HealthWatch {
    /// A watch for steps of `tau` seconds (windows of at least 5 steps).
    pub fn new(tau: f64, config: WatchConfig) -> Self {
        let window = (HEALTH_WINDOW / tau).round().clamp(5.0, 1e6) as u32;
        let windows = (config.diverge_after / (f64::from(window) * tau)).ceil();
        Self {
            window,
            count: 0,
            error: 0.0,
            previous: None,
            growing: 0,
            gap_limit: None,
            held: 0,
            hold_error: 0.0,
            held_in_window: false,
            limited_in_window: false,
            constrained_in_window: false,
            saturated_steps: 0,
            excess: Excess {
                tolerance: config.tolerance,
                limit: windows.clamp(1.0, 1e9) as u32,
                rising: 0,
                windows: 0,
                corroborated: 0,
            },
            prediction: None,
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

    /// With each measurement compared to the law's prediction of it (the
    /// command for the paper's law, the model's target otherwise: see
    /// [`HealthWatch::observe`]).
    pub fn predicting(mut self, inputs: usize) -> Self {
        self.prediction = Some(Box::new(Prediction {
            last_x: vec![0.0; inputs],
            last_p: vec![0.0; inputs],
            valid: false,
            projected: 0.0,
            motion: 0.0,
            miss_sum: vec![0.0; inputs],
            miss_square: 0.0,
            compared: 0,
            cross: 0.0,
            square_square: 0.0,
            pairs: 0.0,
            run_motion: 0.0,
            run_compared: 0.0,
        }));
        self
    }

    /// Notes that this step's command was changed by the inputs' limits (a
    /// joint clamped, the motion limits, a bound of the QP active): an
    /// actuator held at its limit, which makes an excess a divergence.
    #[inline]
    pub fn note_limited(&mut self) {
        self.limited_in_window = true;
    }

    /// Notes that a constraint of the step (a collision pair) kept this
    /// step from its task: the window's error is the constraint's doing,
    /// said by the step's status, so it is neither growth nor an excess.
    #[inline]
    pub fn note_constrained(&mut self) {
        self.constrained_in_window = true;
    }

    /// Notes that this step's command asks an actuator for more than its
    /// effort limit (a rigid-body model told the actuators' efforts).
    #[inline]
    pub fn note_saturated(&mut self) {
        self.saturated_steps += 1;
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
        let excess = Excess {
            rising: 0,
            windows: 0,
            corroborated: 0,
            ..self.excess
        };
        let mut prediction = self.prediction.take();
        if let Some(p) = prediction.as_mut() {
            p.restart();
        }
        *self = Self {
            window: self.window,
            gap_limit: self.gap_limit.take(),
            excess,
            prediction,
            ..Self::new(1.0, WatchConfig::default())
        };
    }

    /// What the last window showed.
    pub fn flags(&self) -> HealthFlags {
        self.flags
    }

    /// How well the law's model predicted the measurements over the run:
    /// the systematic miss per step (the part that persists over a window,
    /// with a measurement's noise taken out) over the predicted motion per
    /// step, both root mean squares over the windows since the start or the
    /// last reset. 0 for a model that matches the plant, 1e-5 to 1e-3 for
    /// one a little off (docs/reliability.md, "The health watch"). `None`
    /// when the watch does not predict (a law told of a latency), before
    /// any motion, and while its last window saw a mismatch or saturated
    /// actuators: the grade is for a loop that tracks (in a limit cycle
    /// the misses alternate and cancel in it; the flags say what is wrong).
    pub fn model_miss(&self) -> Option<f64> {
        if self.flags.mismatch || self.flags.saturated {
            return None;
        }
        self.prediction.as_ref().and_then(|p| p.model_miss())
    }

    /// One step's task error, from `x_k` to the command `next`, and the
    /// law's prediction of the next measurement (`None`: the command).
    ///
    /// # Errors
    /// [`ControlError::Diverging`] when a rule of the module's ends the loop.
    #[inline]
    pub fn observe(
        &mut self,
        error: f64,
        x_k: &[f64],
        next: &mut [f64],
        predicted: Option<&[f64]>,
    ) -> Result<()> {
        if let Some(p) = self.prediction.as_mut() {
            p.compare(x_k);
        }
        if self.gap_limit.is_some() {
            self.bound_gap(error, x_k, next)?;
        }
        if let Some(p) = self.prediction.as_mut() {
            p.predict(x_k, predicted.unwrap_or(next));
        }
        self.error = self.error.max(error);
        self.count += 1;
        if self.count < self.window {
            return Ok(());
        }
        self.end_window(x_k, next)
    }

    /// Holds the command within its gap bound; a window of held steps in a
    /// row over which the error did not shrink is a runaway.
    fn bound_gap(&mut self, error: f64, x_k: &[f64], next: &mut [f64]) -> Result<()> {
        let Some(limit) = &self.gap_limit else {
            return Ok(());
        };
        let mut held = false;
        let mut gap = 0.0f64;
        for ((c, x), l) in next.iter_mut().zip(x_k).zip(limit) {
            let d = *c - x;
            gap = gap.max(d.abs());
            // Not `d.abs() > l`: a NaN gap is held too.
            if d.is_nan() || d.abs() > *l {
                *c = x + l.copysign(d);
                held = true;
            }
        }
        self.flags.gap_bounded = held;
        self.held_in_window |= held;
        if !held {
            self.held = 0;
            return Ok(());
        }
        if self.held == 0 {
            self.hold_error = error;
        }
        self.held += 1;
        if self.held < self.window {
            return Ok(());
        }
        if error < HOLD_SHRINK * self.hold_error {
            // Held, but converging: an offset start corrected at the bound.
            (self.held, self.hold_error) = (1, error);
            return Ok(());
        }
        Err(ControlError::Diverging {
            error: self.worst(error),
            gap,
            cause: DivergingCause::Held,
        })
    }

    /// The largest error of this window and the last.
    fn worst(&self, error: f64) -> f64 {
        let last = self.previous.map_or(0.0, |(e, _)| e);
        error.max(self.error).max(last)
    }

    fn end_window(&mut self, x_k: &[f64], next: &[f64]) -> Result<()> {
        let gap = x_k
            .iter()
            .zip(next)
            .fold(0.0f64, |g, (a, b)| g.max((b - a).abs()));
        let error = self.error;
        (self.count, self.error) = (0, 0.0);
        self.flags.mismatch = self.prediction.as_mut().is_some_and(|p| p.end_window());
        self.flags.inexact = self.prediction.as_ref().is_some_and(|p| {
            p.run_compared >= f64::from(MODEL_MISS_WINDOWS * self.window)
                && p.model_miss().is_some_and(|m| m > MODEL_MISS_NOTE)
        });
        self.flags.saturated = 2 * std::mem::take(&mut self.saturated_steps) > self.window;
        let limited = std::mem::take(&mut self.limited_in_window) && self.flags.mismatch;
        let corroborated =
            std::mem::take(&mut self.held_in_window) || limited || self.flags.saturated;
        let previous = self.previous.replace((error, gap));
        if std::mem::take(&mut self.constrained_in_window) {
            let x = &mut self.excess;
            (x.rising, x.windows, x.corroborated) = (0, 0, 0);
            self.flags.error_excess = false;
            self.flags.error_growing = false;
            self.flags.gap_growing = false;
            self.growing = 0;
            return Ok(());
        }
        self.watch_excess(error, previous.map(|(e, _)| e), corroborated)?;
        let Some((e0, g0)) = previous else {
            return Ok(());
        };
        self.flags.error_growing = error > HEALTH_ERROR_FLOOR && error > HEALTH_GROWTH * e0;
        self.flags.gap_growing = gap > HEALTH_GAP_FLOOR && gap > HEALTH_GROWTH * g0;
        let both = self.flags.error_growing && self.flags.gap_growing;
        self.growing = if both { self.growing + 1 } else { 0 };
        if self.growing >= 2 {
            return Err(ControlError::Diverging {
                error,
                gap,
                cause: DivergingCause::Growth,
            });
        }
        Ok(())
    }

    /// The excess rule over one window's largest error: past the tolerance,
    /// reached by two windows of growth ([`RISE_FACTOR`]), flagged while it
    /// lasts; it ends the loop once it has lasted the configured time with,
    /// in at least half its windows, a command held at its gap bound, or
    /// commands changed by the inputs' limits while the arm missed them (a
    /// limit cycle against the limits). A path out of reach, an arm resting
    /// at its limit, or a steady lag behind a servo is flagged but is no
    /// divergence.
    fn watch_excess(&mut self, error: f64, last: Option<f64>, corroborated: bool) -> Result<()> {
        let x = &mut self.excess;
        let bound = x.tolerance.max(HEALTH_ERROR_FLOOR);
        let rose = last.is_some_and(|e0| error > HEALTH_ERROR_FLOOR && error > RISE_FACTOR * e0);
        x.rising = if rose { x.rising + 1 } else { 0 };
        if x.windows > 0 && error <= bound {
            (x.windows, x.corroborated) = (0, 0);
        } else if x.windows > 0 || (x.rising >= 2 && error > bound) {
            x.windows += 1;
            x.corroborated += u32::from(corroborated);
        }
        let (windows, limit, held) = (x.windows, x.limit, x.corroborated);
        self.flags.error_excess = windows > 0;
        if windows >= limit && 2 * held >= windows {
            return Err(ControlError::Diverging {
                error: self.worst(error),
                gap: 0.0,
                cause: DivergingCause::Excess { bound },
            });
        }
        Ok(())
    }
}

impl Prediction {
    /// The miss of the last prediction by the measurement `x_k`.
    fn compare(&mut self, x_k: &[f64]) {
        if !self.valid {
            return;
        }
        let points = x_k.iter().zip(&self.last_p).zip(&self.last_x);
        let mut projected = 0.0;
        for (((x, p), x0), s) in points.zip(self.miss_sum.iter_mut()) {
            let (d, m) = (p - x0, x - p);
            projected += m * d;
            self.motion += d * d;
            *s += m;
            self.miss_square += m * m;
        }
        self.projected += projected;
        self.compared += 1;
    }

    /// Back to no prediction and nothing summed.
    fn restart(&mut self) {
        self.valid = false;
        self.start_window();
        (self.cross, self.square_square, self.pairs) = (0.0, 0.0, 0.0);
        (self.run_motion, self.run_compared) = (0.0, 0.0);
    }

    fn start_window(&mut self) {
        (self.projected, self.motion, self.miss_square, self.compared) = (0.0, 0.0, 0.0, 0);
        self.miss_sum.fill(0.0);
    }

    /// The run's systematic miss per step over its motion per step, both
    /// root mean squares (see [`HealthWatch::model_miss`]).
    fn model_miss(&self) -> Option<f64> {
        if self.pairs < 1.0 || self.run_motion <= 1e-24 {
            return None;
        }
        let chance = 3.0 * (2.0 * self.square_square).sqrt();
        let miss = ((self.cross - chance).max(0.0) / self.pairs).sqrt();
        Some(miss / (self.run_motion / self.run_compared).sqrt())
    }

    /// The prediction made from `x_k`.
    fn predict(&mut self, x_k: &[f64], predicted: &[f64]) {
        self.last_x.copy_from_slice(x_k);
        self.last_p.copy_from_slice(predicted);
        self.valid = true;
    }

    /// Whether the window's projected miss exceeds [`MISMATCH_SHARE`] of
    /// its predicted motion (above rounding); starts the next window.
    fn end_window(&mut self) -> bool {
        let mismatch = self.projected.abs() > MISMATCH_SHARE * self.motion && self.motion > 1e-24;
        let n = f64::from(self.compared);
        let sum: f64 = self.miss_sum.iter().map(|s| s * s).sum();
        self.cross += sum - self.miss_square;
        self.square_square += self.miss_square * self.miss_square;
        self.pairs += n * (n - 1.0);
        self.run_motion += self.motion;
        self.run_compared += n;
        self.start_window();
        mismatch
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
            w.observe(e, &[0.0], &mut [g], None)?;
        }
        Ok(steps)
    }

    fn watch() -> HealthWatch {
        HealthWatch::new(1e-3, WatchConfig::default())
    }

    #[test]
    fn a_runaway_is_told_within_two_windows_of_its_growth() {
        let mut w = watch();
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
        assert!(
            matches!(
                r,
                Err(ControlError::Diverging {
                    cause: DivergingCause::Growth,
                    ..
                })
            ),
            "{r:?}"
        );
        assert!(last < 3 * 25, "told after {last} steps");
    }

    #[test]
    fn a_lag_building_up_or_a_ramp_from_rest_is_not_a_divergence() {
        // A lag rising from 0 to 1e-4 m within the first window, gaps small.
        let mut w = watch();
        feed(&mut w, 2000, |k| {
            (1e-4 * (1.0 - (-(k as f64) / 10.0).exp()), 2e-4)
        })
        .unwrap();
        assert!(w.flags().healthy());
        // NI's lag on a smooth ramp from rest: it grows as the speed, from
        // rounding level to 1e-3 m over 0.5 s (×4, ×2.25, ×1.8 … per window).
        let mut w = watch();
        feed(&mut w, 3000, |k| {
            let s = (k as f64 * 1e-3 / 0.5).min(1.0);
            (1e-3 * s * s * (3.0 - 2.0 * s) + 1e-16, 1e-3 * s)
        })
        .unwrap();
        assert!(w.flags().healthy(), "{:?}", w.flags());
    }

    #[test]
    fn an_error_that_rises_past_the_tolerance_and_stays_ends_the_loop_after_its_time() {
        // A loop running away: the error grows ×95 per window and saturates
        // at 0.3 m, the arm never moving as commanded (an untold latency).
        let run = |config: WatchConfig| {
            let mut w = HealthWatch::new(1e-3, config).predicting(1);
            feed(&mut w, 50, |_| (1e-9, 0.0)).unwrap();
            let mut flagged = None;
            let mut k = 0;
            let r = (0..2000).try_for_each(|_| {
                k += 1;
                let e = (1e-9 * 1.2f64.powi(k)).min(0.3);
                if e == 0.3 {
                    w.note_limited(); // saturated: a limit cycle at the joints' limits
                }
                // The arm never moves: every command missed.
                let r = w.observe(e, &[0.0], &mut [1e-4], None);
                if flagged.is_none() && w.flags().error_excess {
                    flagged = Some((k, w.flags()));
                }
                r
            });
            let (at, flags) = flagged.unwrap();
            (r, at, k, flags)
        };
        let (r, flagged, raised, flags) = run(WatchConfig::default());
        assert!(
            flags.error_growing && flags.error_excess && flags.mismatch,
            "{flags:?}"
        );
        assert!(flagged <= 100, "flagged after {flagged} steps");
        assert!(
            matches!(r, Err(ControlError::Diverging { cause: DivergingCause::Excess { bound }, error, .. })
                if bound == WatchConfig::DEFAULT_TOLERANCE && error == 0.3),
            "{r:?}"
        );
        let waited = (raised - flagged) as f64 * 1e-3;
        assert!((0.2..=0.25 + 0.025).contains(&waited), "{flagged} {raised}");
        // Told a longer time, it waits that long.
        let slow = WatchConfig {
            diverge_after: 1.0,
            ..WatchConfig::default()
        };
        let (r, flagged, raised, _) = run(slow);
        assert!(
            r.is_err() && (raised - flagged) as f64 * 1e-3 > 0.95,
            "{flagged} {raised}"
        );
        let lax = WatchConfig {
            tolerance: f64::INFINITY,
            ..WatchConfig::default()
        };
        let mut w = HealthWatch::new(1e-3, lax).predicting(1);
        feed(&mut w, 2000, |k| {
            ((1e-9 * 1.2f64.powi(k as i32)).min(0.3), 1e-4)
        })
        .unwrap();
        assert!(!w.flags().error_excess);
        assert!(WatchConfig {
            tolerance: 0.0,
            ..lax
        }
        .check()
        .is_err());
        assert!(WatchConfig {
            diverge_after: f64::NAN,
            ..lax
        }
        .check()
        .is_err());
    }

    #[test]
    fn a_measurement_that_misses_the_commands_is_a_mismatch_and_a_limit_cycle_ends_the_loop() {
        // The law's command is x + 1e-4 each step; the arm reaches it (an
        // ideal plant) or reaches a fifth of it.
        let drive = |share: f64, e: &dyn Fn(usize) -> f64, limited: bool| {
            let mut w = watch().predicting(1);
            let mut x = 0.0;
            let mut mismatch = false;
            let r = (0..1000).try_for_each(|k| {
                let mut next = [x + 1e-4];
                if limited {
                    w.note_limited();
                }
                let r = w.observe(e(k), &[x], &mut next, None);
                x += share * 1e-4;
                mismatch |= w.flags().mismatch;
                r
            });
            (r, mismatch, w.flags())
        };
        let rising = |k: usize| (1e-5 * 1.2f64.powi(k as i32)).min(0.3);
        let (r, mismatch, flags) = drive(1.0, &|_| 1e-6, false);
        assert!(r.is_ok() && !mismatch && flags.healthy());
        let (r, mismatch, flags) = drive(0.2, &|_| 1e-6, false);
        assert!(
            r.is_ok() && mismatch && !flags.healthy(),
            "a mismatch alone is a warning"
        );
        assert!(flags.warnings()[0].contains("model does not match"));
        // A rise past the tolerance is flagged; against the limits it ends
        // the loop, a steady lag or a path out of reach does not.
        let (r, _, _) = drive(0.2, &rising, true);
        assert!(
            matches!(
                r,
                Err(ControlError::Diverging {
                    cause: DivergingCause::Excess { .. },
                    ..
                })
            ),
            "{r:?}"
        );
        let (r, _, flags) = drive(0.2, &rising, false);
        assert!(r.is_ok() && flags.error_excess && !flags.healthy(), "{r:?}");
    }

    #[test]
    fn the_model_miss_grades_a_systematic_miss_and_not_the_noise() {
        // The law commands x + 1e-4 each step; the arm reaches `share` of it,
        // its measurement carries `noise` (a fixed pseudo-random sequence).
        let drive = |share: f64, noise: f64| {
            let mut w = watch().predicting(2);
            let (mut x, mut seed) = ([0.0f64; 2], 12345u64);
            let mut uniform = || {
                seed = seed
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                (seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5
            };
            for _ in 0..2000 {
                let measured = [x[0] + noise * uniform(), x[1] + noise * uniform()];
                let mut next = [measured[0] + 1e-4, measured[1] - 2e-4];
                w.observe(1e-6, &measured, &mut next, None).unwrap();
                // The arm goes `share` of the way to the command.
                x[0] += share * (next[0] - x[0]);
                x[1] += share * (next[1] - x[1]);
            }
            (w.model_miss().unwrap(), w.flags())
        };
        let (miss, flags) = drive(1.0, 0.0);
        assert!(miss < 1e-12 && !flags.inexact && flags.healthy(), "{miss}");
        // 1e-4 of each step missed: graded as such, a note that leaves the
        // step healthy.
        let (miss, flags) = drive(1.0 - 1e-4, 0.0);
        assert!((miss / 1e-4 - 1.0).abs() < 0.05, "{miss}");
        assert!(flags.inexact && flags.healthy(), "{flags:?}");
        assert!(flags.warnings()[0].contains("does not match the plant exactly"));
        let (miss, flags) = drive(1.0 - 1e-6, 0.0);
        assert!((miss / 1e-6 - 1.0).abs() < 0.05 && !flags.inexact, "{miss}");
        // Noise of 1e-6 on steps of 1e-4 (each miss 1e-2 of its step) is no
        // systematic miss; under it, a miss of 1e-3 still shows.
        let (miss, flags) = drive(1.0, 1e-6);
        assert!(miss < MODEL_MISS_NOTE && !flags.inexact, "{miss}");
        let (miss, flags) = drive(1.0 - 1e-3, 1e-6);
        assert!((miss / 1e-3 - 1.0).abs() < 0.1 && flags.inexact, "{miss}");
        // Nothing to grade before any motion, or without predictions.
        assert_eq!(watch().model_miss(), None);
        assert_eq!(watch().predicting(1).model_miss(), None);
    }

    #[test]
    fn a_command_beyond_its_gap_bound_is_held_and_a_window_of_it_ends_the_loop() {
        let mut w = watch().with_gap_limit(vec![0.5, f64::INFINITY]);
        let mut next = [0.2, 3.0];
        w.observe(1e-5, &[0.0, 0.0], &mut next, None).unwrap();
        assert_eq!(next, [0.2, 3.0]);
        assert!(w.flags().healthy());
        let mut next = [-2.0, 3.0];
        w.observe(1e-5, &[0.0, 0.0], &mut next, None).unwrap();
        assert_eq!(next, [-0.5, 3.0]);
        assert!(w.flags().gap_bounded && !w.flags().healthy());
        let mut next = [f64::NAN, 0.0];
        w.observe(1e-5, &[0.0, 0.0], &mut next, None).unwrap();
        assert!(
            next[0].is_nan() || next[0].abs() <= 0.5,
            "a NaN gap is held: {next:?}"
        );
        let r = (0..30).try_for_each(|_| w.observe(1e-5, &[0.0, 0.0], &mut [7.0, 0.0], None));
        assert!(
            matches!(r, Err(ControlError::Diverging { cause: DivergingCause::Held, gap, .. }) if gap == 7.0),
            "{r:?}"
        );
        assert!(watch()
            .with_gap_limit(vec![f64::INFINITY])
            .gap_limit
            .is_none());
        // An offset start corrected at the bound: held for 0.1 s while the
        // error shrinks window after window, never a divergence.
        let mut w = watch().with_gap_limit(vec![0.01]);
        let mut x = 0.0;
        for k in 0..100 {
            let e = 1.0 - x;
            let mut next = [1.0];
            w.observe(e, &[x], &mut next, None)
                .unwrap_or_else(|e| panic!("step {k}: {e}"));
            x = next[0];
        }
    }
}
