//! Velocity, acceleration and jerk limits on the command stream
//! (docs/real-plants.md, "Command limits"): the command `c_k` with the
//! commands before it, as backward differences over the sampling gap,
//! kept inside per-input bounds by a policy.

use alloc::vec;
use alloc::vec::Vec;

use crate::{CoreError, InputError, Result};

/// What to do with a command that would break a motion limit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum MotionPolicy {
    /// Shorten the whole step `c_k − c_{k−1}` along its direction, by the
    /// largest factor in `[0, 1]` that keeps every input within its limits
    /// (the path is followed more slowly, not bent); per input, as
    /// `Saturate`, when no factor does.
    #[default]
    Scale,
    /// Bring each input's step within its own limits.
    Saturate,
    /// Refuse the step with [`CoreError::MotionLimit`].
    Error,
    /// Bounds as constraints of the step: the tracker solves one small
    /// quadratic program per step that keeps the task first and these
    /// limits, with the inputs' position limits, as hard bounds on the
    /// command (docs/redundancy.md, "Bounds as constraints"). The limiter
    /// itself then changes nothing.
    Qp,
}

crate::named_choices!(
    MotionPolicy,
    "motion limit policy",
    [
        ("scale", MotionPolicy::Scale),
        ("saturate", MotionPolicy::Saturate),
        ("error", MotionPolicy::Error),
        ("qp", MotionPolicy::Qp),
    ]
);

/// Which limit sets one side of an input's bounds in a step.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum BoundKind {
    /// None: the side is unbounded.
    #[default]
    None,
    /// The input's position limit (with its margin).
    Position,
    /// The command's velocity limit.
    Velocity,
    /// The command's acceleration limit.
    Acceleration,
    /// The command's jerk limit.
    Jerk,
}

impl BoundKind {
    /// In words: `"position"`, `"velocity"`, ….
    pub fn name(self) -> &'static str {
        match self {
            BoundKind::None => "none",
            BoundKind::Position => "position",
            BoundKind::Velocity => "velocity",
            BoundKind::Acceleration => "acceleration",
            BoundKind::Jerk => "jerk",
        }
    }
}

/// One input's bounds on the rate term `τẋ_k` of a step, and which limit
/// sets each side.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RateBound {
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
    /// What sets the lower bound.
    pub lo_kind: BoundKind,
    /// What sets the upper bound.
    pub hi_kind: BoundKind,
}

impl RateBound {
    /// No bound.
    pub const FREE: Self = Self {
        lo: f64::NEG_INFINITY,
        hi: f64::INFINITY,
        lo_kind: BoundKind::None,
        hi_kind: BoundKind::None,
    };

    /// The intersection with `[lo, hi]`, whose sides `kinds` set; where
    /// they do not meet, `self` stays as it is (what was there first wins)
    /// and the result says so.
    pub fn meet(&mut self, lo: f64, hi: f64, kinds: (BoundKind, BoundKind)) -> bool {
        let (nlo, nhi) = (self.lo.max(lo), self.hi.min(hi));
        if nlo > nhi {
            return false;
        }
        if lo > self.lo {
            self.lo_kind = kinds.0;
        }
        if hi < self.hi {
            self.hi_kind = kinds.1;
        }
        (self.lo, self.hi) = (nlo, nhi);
        true
    }

    /// Whether `v` is within (to a relative hair of rounding).
    pub fn contains(&self, v: f64) -> bool {
        let tol = 1e-12 * (1.0 + v.abs());
        v >= self.lo - tol && v <= self.hi + tol
    }
}

/// Per-input limits on the command stream, in units per second (rad/s,
/// rad/s², rad/s³ for a revolute joint; `f64::INFINITY` where there is
/// none). With the commands before the first equal to the start (the plant
/// at rest), the backward differences `Δc/τ`, `Δ²c/τ²` and `Δ³c/τ³` of the
/// commands stay within them.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MotionLimits {
    /// Largest speed of each input.
    pub velocity: Vec<f64>,
    /// Largest acceleration of each input.
    pub acceleration: Vec<f64>,
    /// Largest jerk of each input.
    pub jerk: Vec<f64>,
    /// What to do with a command beyond them.
    pub policy: MotionPolicy,
    /// Under [`MotionPolicy::Qp`]: how far inside its position limits each
    /// input's target stays (rad or m; 0 by default).
    #[cfg_attr(feature = "serde", serde(default))]
    pub position_margin: f64,
}

impl MotionLimits {
    /// No limits for `n` inputs (each an infinity), under `policy`.
    pub fn none(n: usize, policy: MotionPolicy) -> Self {
        Self {
            velocity: vec![f64::INFINITY; n],
            acceleration: vec![f64::INFINITY; n],
            jerk: vec![f64::INFINITY; n],
            policy,
            position_margin: 0.0,
        }
    }

    /// Checks the lengths (`n` inputs) and that every limit is positive
    /// (an infinity is none).
    ///
    /// # Errors
    /// [`InputError::DimensionMismatch`], [`InputError::InvalidParameter`].
    pub fn check(&self, n: usize) -> Result<()> {
        for (what, v) in [
            ("velocity limits", &self.velocity),
            ("acceleration limits", &self.acceleration),
            ("jerk limits", &self.jerk),
        ] {
            crate::check_length(what, v, n)?;
            if let Some(&bad) = v.iter().find(|x| x.is_nan() || **x <= 0.0) {
                return Err(CoreError::Input(InputError::InvalidParameter {
                    what,
                    value: bad,
                    reason: "every limit must be positive (infinity for none)",
                }));
            }
        }
        Ok(())
    }
}

/// The backward differences `[Δc, Δ²c, Δ³c]` of a command `c` after the
/// commands `p1 = c_{k−1}`, `p2`, `p3` (per step; divide by `τ`, `τ²`, `τ³`
/// for the velocity, acceleration and jerk).
///
/// ```
/// assert_eq!(zd_core::command_differences(3.0, 2.0, 2.0, 2.0), [1.0, 1.0, 1.0]);
/// ```
pub fn command_differences(c: f64, p1: f64, p2: f64, p3: f64) -> [f64; 3] {
    let (d, d1, d2) = (c - p1, p1 - p2, p2 - p3);
    [d, d - d1, d - 2.0 * d1 + d2]
}

/// The limiter's state: the limits per step and the last three commands.
#[derive(Clone, Debug)]
pub(super) struct MotionLimiter {
    /// Per step: `v·τ`, `a·τ²`, `j·τ³`.
    per_step: [Vec<f64>; 3],
    /// `1/τ`, to report a broken limit per second.
    rate: f64,
    policy: MotionPolicy,
    /// `c_{k−1}, c_{k−2}, c_{k−3}`, valid once `started`.
    past: [Vec<f64>; 3],
    started: bool,
    /// The command of the step being taken.
    pending: Vec<f64>,
    /// `(lower, upper)` bounds of each input's step this step.
    bounds: Vec<(f64, f64)>,
    /// Which limit sets each side of `bounds`.
    kinds: Vec<(BoundKind, BoundKind)>,
}

impl MotionLimiter {
    /// The limiter of `n` inputs, its limits checked for them.
    pub(super) fn new(limits: &MotionLimits, n: usize, tau: f64) -> Result<Self> {
        limits.check(n)?;
        if !(tau.is_finite() && tau > 0.0) {
            return Err(CoreError::Input(InputError::InvalidParameter {
                what: "tau",
                value: tau,
                reason: "motion limits need a finite positive sampling gap",
            }));
        }
        let scale = |v: &[f64], p: i32| v.iter().map(|x| x * libm::pow(tau, p.into())).collect();
        Ok(Self {
            per_step: [
                scale(&limits.velocity, 1),
                scale(&limits.acceleration, 2),
                scale(&limits.jerk, 3),
            ],
            rate: 1.0 / tau,
            policy: limits.policy,
            past: [vec![0.0; n], vec![0.0; n], vec![0.0; n]],
            started: false,
            pending: vec![0.0; n],
            bounds: vec![(0.0, 0.0); n],
            kinds: vec![(BoundKind::None, BoundKind::None); n],
        })
    }

    /// Whether its policy is [`MotionPolicy::Qp`].
    pub(super) fn is_qp(&self) -> bool {
        self.policy == MotionPolicy::Qp
    }

    /// Per input, the interval the command may take this step (from
    /// `start`, `x_k`, at the first step) and which limit sets each side.
    pub(super) fn command_bounds(
        &mut self,
        start: &[f64],
    ) -> impl Iterator<Item = ((f64, f64), (BoundKind, BoundKind))> + '_ {
        if !self.started {
            for p in &mut self.past {
                p.copy_from_slice(start);
            }
        }
        self.bounds_for_step();
        let p1 = &self.past[0];
        self.bounds
            .iter()
            .zip(p1)
            .map(|(&(lo, hi), &p)| (p + lo, p + hi))
            .zip(self.kinds.iter().copied())
    }

    /// Keeps `command` (the step from `start` = `x_k` at the first step)
    /// within the limits; returns whether it changed. Stores the command
    /// for [`MotionLimiter::commit`].
    pub(super) fn limit(&mut self, start: &[f64], command: &mut [f64]) -> Result<bool> {
        if !self.started {
            for p in &mut self.past {
                p.copy_from_slice(start);
            }
        }
        let changed = if self.policy == MotionPolicy::Error {
            self.check_within(command)?;
            false
        } else if self.policy == MotionPolicy::Qp {
            // The step's QP already kept the command within the limits.
            false
        } else {
            let infeasible = self.bounds_for_step();
            let p1 = &self.past[0];
            let factor = (self.policy == MotionPolicy::Scale && !infeasible)
                .then(|| scale_factor(command, p1, &self.bounds))
                .flatten();
            match factor {
                Some(s) if s < 1.0 => {
                    for (c, p) in command.iter_mut().zip(p1) {
                        *c = p + s * (*c - p);
                    }
                    true
                }
                Some(_) => false,
                // Saturate, or no factor keeps every input within its bounds.
                None => saturate(command, p1, &self.bounds),
            }
        };
        self.pending.copy_from_slice(command);
        Ok(changed)
    }

    /// The bounds of each input's step `d = c_k − c_{k−1}` this step:
    /// `|d| ≤ vτ`, `|d − d_1| ≤ aτ²`, `|d − 2d_1 + d_2| ≤ jτ³`. Where they
    /// do not meet, the velocity bound wins over the acceleration's, and
    /// both over the jerk's; returns whether any input was so.
    fn bounds_for_step(&mut self) -> bool {
        let [p1, p2, p3] = &self.past;
        let [v, a, j] = &self.per_step;
        let mut infeasible = false;
        for i in 0..p1.len() {
            let (d1, d2) = (p1[i] - p2[i], p2[i] - p3[i]);
            let mut b = (-v[i], v[i]);
            let velocity = (v[i].is_finite()).then_some(BoundKind::Velocity);
            let mut k = (velocity.unwrap_or_default(), velocity.unwrap_or_default());
            if self.policy == MotionPolicy::Qp {
                // Under the QP the bounds must hold together step after
                // step: an acceleration the jerk cannot brake before the
                // velocity limit would later force one of them to break.
                b = braking(b, d1, v[i], j[i]);
            }
            for (centre, width, kind) in [
                (d1, a[i], BoundKind::Acceleration),
                (2.0 * d1 - d2, j[i], BoundKind::Jerk),
            ] {
                let (lo, hi) = (b.0.max(centre - width), b.1.min(centre + width));
                if lo <= hi {
                    if lo > b.0 {
                        k.0 = kind;
                    }
                    if hi < b.1 {
                        k.1 = kind;
                    }
                    b = (lo, hi);
                } else {
                    // The nearest end of the bounds kept so far.
                    let x = centre.clamp(b.0, b.1);
                    b = (x, x);
                    infeasible = true;
                }
            }
            self.bounds[i] = b;
            self.kinds[i] = k;
        }
        infeasible
    }

    /// [`CoreError::MotionLimit`] for the first limit `command` breaks.
    fn check_within(&self, command: &[f64]) -> Result<()> {
        let [p1, p2, p3] = &self.past;
        let names = ["velocity", "acceleration", "jerk"];
        for i in 0..command.len() {
            let diffs = command_differences(command[i], p1[i], p2[i], p3[i]);
            for (k, diff) in diffs.iter().enumerate() {
                let limit = self.per_step[k][i];
                // A hair of rounding is not a violation.
                if diff.abs() > limit * (1.0 + 1e-9) {
                    let per_second = libm::pow(self.rate, (k + 1) as f64);
                    return Err(CoreError::MotionLimit {
                        index: i,
                        quantity: names[k],
                        value: diff.abs() * per_second,
                        limit: limit * per_second,
                    });
                }
            }
        }
        Ok(())
    }

    /// The step's command becomes the newest past one.
    pub(super) fn commit(&mut self) {
        self.past.rotate_right(1);
        self.past[0].copy_from_slice(&self.pending);
        self.started = true;
    }

    /// The next step starts from rest again.
    pub(super) fn reset(&mut self) {
        self.started = false;
    }
}

/// The step bounds `b` (of `d = c_k − c_{k−1}`, after the step `d1`)
/// narrowed so that braking the acceleration `α = d − d1` to 0 at the jerk
/// `j` (all per step) keeps `|d|` within `v`: the velocity added while
/// braking is at most `α²/(2j)`, so `d1 + α + α²/(2j) ≤ v`, which gives
/// `α ≤ −j + √(j² + 2j(v − d1))` (and the mirror image below).
fn braking(b: (f64, f64), d1: f64, v: f64, j: f64) -> (f64, f64) {
    if !(v.is_finite() && j.is_finite()) {
        return b;
    }
    let most = |room: f64| -j + libm::sqrt(j * j + 2.0 * j * room.max(0.0));
    let (lo, hi) = (d1 - most(v + d1), d1 + most(v - d1));
    let (nlo, nhi) = (b.0.max(lo), b.1.min(hi));
    if nlo <= nhi {
        (nlo, nhi)
    } else {
        b
    }
}

/// Each input's step into its bounds; whether any moved.
fn saturate(command: &mut [f64], p1: &[f64], bounds: &[(f64, f64)]) -> bool {
    let mut changed = false;
    for ((c, p), &(lo, hi)) in command.iter_mut().zip(p1).zip(bounds) {
        let d = *c - p;
        if d < lo || d > hi {
            *c = p + d.clamp(lo, hi);
            changed = true;
        }
    }
    changed
}

/// The largest `s ∈ [0, 1]` with every `s·d_i` within its bounds, if any.
fn scale_factor(command: &[f64], p1: &[f64], bounds: &[(f64, f64)]) -> Option<f64> {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for ((c, p), &(blo, bhi)) in command.iter().zip(p1).zip(bounds) {
        let d = c - p;
        if d == 0.0 {
            if blo > 0.0 || bhi < 0.0 {
                return None;
            }
            continue;
        }
        let (a, b) = (blo / d, bhi / d);
        lo = lo.max(a.min(b));
        hi = hi.min(a.max(b));
    }
    (lo <= hi).then_some(hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn limiter(policy: MotionPolicy) -> MotionLimiter {
        let limits = MotionLimits {
            velocity: vec![1.0, 2.0],
            acceleration: vec![100.0, 100.0],
            jerk: vec![1e4, 1e4],
            policy,
            position_margin: 0.0,
        };
        MotionLimiter::new(&limits, 2, 0.01).unwrap()
    }

    #[test]
    fn a_step_from_rest_is_held_to_the_jerk_and_scaled_along_its_direction() {
        // From rest the jerk bound allows 1e4·τ³ = 0.01 per step.
        let mut m = limiter(MotionPolicy::Scale);
        let mut c = [0.02, 0.01];
        assert!(m.limit(&[0.0, 0.0], &mut c).unwrap());
        assert!(
            (c[0] - 0.01).abs() < 1e-15 && (c[1] - 0.005).abs() < 1e-15,
            "{c:?}"
        );
        let mut m = limiter(MotionPolicy::Saturate);
        let mut c = [0.02, 0.01];
        assert!(m.limit(&[0.0, 0.0], &mut c).unwrap());
        assert_eq!(c, [0.01, 0.01]);
        let mut m = limiter(MotionPolicy::Error);
        let e = m.limit(&[0.0, 0.0], &mut [0.02, 0.0]).unwrap_err();
        assert_eq!(
            e.to_string(),
            "input 0 would move with velocity 2.000000, beyond its limit 1.000000"
        );
    }

    #[test]
    fn a_stream_within_the_limits_is_left_alone() {
        let mut m = limiter(MotionPolicy::Scale);
        let mut c = [0.0, 0.0];
        // Constant jerk j: c = j t³/6 with τ = 0.01 stays within all three.
        let mut x = [0.0, 0.0];
        for k in 1..=20 {
            let t = k as f64 * 0.01;
            let target = 20.0 * t * t * t / 6.0;
            c = [target, -target];
            assert!(!m.limit(&x, &mut c).unwrap(), "step {k}");
            m.commit();
            x = c;
        }
        assert!(c[0] > 0.02);
    }

    #[test]
    fn under_the_qp_the_bounds_hold_together_even_flat_out() {
        // Each step takes the largest command the bounds allow, up to
        // the velocity limit and back down: with the braking bound, no
        // step ever has to break one limit to keep another.
        let limits = MotionLimits {
            velocity: vec![1.0],
            acceleration: vec![15.0],
            jerk: vec![7500.0],
            policy: MotionPolicy::Qp,
            position_margin: 0.0,
        };
        let tau = 1e-3;
        let mut m = MotionLimiter::new(&limits, 1, tau).unwrap();
        let mut stream = vec![0.0; 3];
        for k in 0..600 {
            let ((lo, hi), _) = m.command_bounds(&[0.0]).next().unwrap();
            let mut c = [if k < 300 { hi } else { lo }];
            assert!(!m.limit(&[0.0], &mut c).unwrap());
            m.commit();
            stream.push(c[0]);
        }
        for w in stream.windows(4) {
            let [v, a, j] = command_differences(w[3], w[2], w[1], w[0]);
            assert!(v.abs() <= 1.0 * tau * (1.0 + 1e-9), "{w:?}");
            assert!(a.abs() <= 15.0 * tau * tau * (1.0 + 1e-9), "{w:?}");
            assert!(j.abs() <= 7500.0 * tau * tau * tau * (1.0 + 1e-6), "{w:?}");
        }
    }

    #[test]
    fn bad_limits_are_refused() {
        let mut l = MotionLimits::none(2, MotionPolicy::Scale);
        l.jerk[1] = 0.0;
        assert!(MotionLimiter::new(&l, 2, 0.001).is_err());
        let l = MotionLimits::none(2, MotionPolicy::Scale);
        assert!(l.check(3).is_err());
        assert!(MotionLimiter::new(&l, 2, 0.0).is_err());
    }
}
