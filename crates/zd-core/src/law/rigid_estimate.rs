//! The rigid-body servos' gains identified online (docs/real-plants.md,
//! "The arm's own dynamics"): exponentially weighted least squares on the
//! prediction error of the next measurement, linearised at the estimate
//! (a recursive Gauss–Newton step in information form). Each step the model predicts
//! where the joints go under the acting command, with the sensitivity of
//! that end to every joint's `k_p` and `k_v` (relative to the guess); the
//! measurement then corrects the estimate.

use alloc::vec;
use alloc::vec::Vec;

use crate::Result;

/// How the rigid-body servos' gains are identified online: the `kp` and
/// `kv` given are the initial guess (better too stiff than too soft: a
/// guess of half the true `k_p` makes the command overshoot by all of its
/// correction).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct RigidEstimate {
    /// Forgetting factor per step, in `(0, 1]` (default 0.99: a memory of
    /// about 100 steps, so that the equations linearised at earlier, wronger
    /// estimates fade).
    pub forgetting: f64,
    /// Steps before a fit is accepted, and over which the law's trust in
    /// it then rises from the guess (default 100).
    pub window: usize,
    /// A fit is accepted after a window in which it explained the motion
    /// (a root-mean-square innovation within `settled` of the motion's,
    /// default 3e-3: all but 0.3 % of each step's motion predicted), or in
    /// which no gain moved by more than `10·settled` (3 %) and the fit
    /// predicted the motion at least twice as well as the guess
    /// ([`RIGID_BETTER`]); never while a gain sits outside its range or the
    /// motion leaves one unexcited (docs/real-plants.md, "The arm's own
    /// dynamics").
    pub settled: f64,
    /// How far from the guess an estimate may go, as a factor either way
    /// (default 4): a fit outside `[guess/range, guess·range]` is not taken.
    pub range: f64,
}

impl Default for RigidEstimate {
    fn default() -> Self {
        Self {
            forgetting: 0.99,
            window: 100,
            settled: 3e-3,
            range: 4.0,
        }
    }
}

impl RigidEstimate {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`crate::InputError::InvalidParameter`] naming the bad one.
    pub fn check(&self) -> Result<()> {
        if !(self.forgetting > 0.0 && self.forgetting <= 1.0) {
            return super::invalid("identify forgetting", self.forgetting, "must lie in (0, 1]");
        }
        if self.window < 4 || self.window > super::MAX_WINDOW {
            return super::invalid(
                "identify window",
                self.window as f64,
                "a window of 4 to 100000 steps",
            );
        }
        if !(self.settled > 0.0 && self.settled.is_finite()) {
            return super::invalid(
                "identify settled",
                self.settled,
                "must be finite and positive",
            );
        }
        if !(self.range > 1.0 && self.range.is_finite()) {
            return super::invalid("identify range", self.range, "must be finite and above 1");
        }
        Ok(())
    }
}

/// How much better than the guess a fit must predict the motion before it
/// is accepted: its root-mean-square innovation at most this share of the
/// guess's.
pub const RIGID_BETTER: f64 = 0.5;

/// A parameter counts as excited when its diagonal entry of the normal
/// equations is at least this share of the largest.
pub const RIGID_EXCITATION: f64 = 1e-9;

/// Why a rigid-body fit has not been accepted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NotIdentified {
    /// Fewer steps than the window were observed.
    TooFewSteps,
    /// The motion left a gain unexcited (its column of the normal
    /// equations below [`RIGID_EXCITATION`] of the largest).
    Unexcited,
    /// A fit came out outside `[guess/range, guess·range]`.
    OutOfRange,
    /// The fit did not predict the motion at least [`RIGID_BETTER`] times
    /// better than the guess, nor explain it.
    NoBetterThanGuess,
}

impl NotIdentified {
    /// The reason in words.
    pub fn reason(self) -> &'static str {
        match self {
            Self::TooFewSteps => "fewer steps than the identification window",
            Self::Unexcited => "the motion does not excite every gain",
            Self::OutOfRange => "a fitted gain left its range around the guess",
            Self::NoBetterThanGuess => "the fit does not predict the motion better than the guess",
        }
    }
}

/// The gains of one joint as identified, and the law's trust in them.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct IdentifiedGains {
    /// `k_p`.
    pub kp: f64,
    /// `k_v`.
    pub kv: f64,
    /// The law's trust in them, rising from 0 to 1 over the window.
    pub trust: f64,
    /// The share of the motion the fit left unexplained over the window in
    /// which it was accepted (its root-mean-square innovation over the
    /// motion's): the fit's spread.
    pub unexplained: f64,
}

/// The estimate running, for `n` joints: `2n` parameters, the gains
/// relative to the guess (`k_p = guess·θ`).
#[derive(Clone, Debug)]
pub(super) struct RigidFit {
    settings: RigidEstimate,
    n: usize,
    /// `θ` (kp's, then kv's), and its value a window ago.
    pub(super) theta: Vec<f64>,
    theta_then: Vec<f64>,
    /// The prediction of the next measurement and its sensitivity to `θ`
    /// (n × 2n), once `predicted`.
    pub(super) prediction: Vec<f64>,
    pub(super) sens: Vec<f64>,
    pub(super) predicted: bool,
    /// Over the current window: the squared innovations and the squared
    /// motion they are measured against, and the last measurement.
    residual: f64,
    motion: f64,
    /// The window's squared innovations of the guess (linearised at the
    /// fit's prediction), whether a solve came out of range, and the
    /// spread and reason of the last judgement.
    guess_residual: f64,
    out_of_range: bool,
    unexplained: f64,
    why: NotIdentified,
    last_x: Vec<f64>,
    has_last: bool,
    /// Steps observed, and steps since the fit was accepted.
    seen: usize,
    accepted: Option<usize>,
    /// The normal equations `H θ = g` (2n × 2n, lower triangle; 2n), and
    /// workspaces.
    h: Vec<f64>,
    g: Vec<f64>,
    work: Vec<f64>,
    rhs: Vec<f64>,
    r: Vec<f64>,
}

impl RigidFit {
    pub(super) fn new(settings: RigidEstimate, n: usize) -> Self {
        let m = 2 * n;
        Self {
            settings,
            n,
            theta: vec![1.0; m],
            theta_then: vec![1.0; m],
            prediction: vec![0.0; n],
            sens: vec![0.0; n * m],
            predicted: false,
            residual: 0.0,
            motion: 0.0,
            guess_residual: 0.0,
            out_of_range: false,
            unexplained: f64::NAN,
            why: NotIdentified::TooFewSteps,
            last_x: vec![0.0; n],
            has_last: false,
            seen: 0,
            accepted: None,
            h: vec![0.0; m * m],
            g: vec![0.0; m],
            work: vec![0.0; m * m],
            rhs: vec![0.0; m],
            r: vec![0.0; n],
        }
    }

    /// The relative gains the law uses: the guess (1) until a fit is
    /// accepted, then moving to the fit as the trust rises.
    pub(super) fn used(&self, i: usize) -> f64 {
        1.0 + self.trust() * (self.theta[i] - 1.0)
    }

    fn trust(&self) -> f64 {
        match self.accepted {
            Some(since) => (since as f64 / self.settings.window as f64).min(1.0),
            None => 0.0,
        }
    }

    /// The gains of joint `i` (their guesses `kp`, `kv`), once accepted.
    pub(super) fn identified(&self, i: usize, kp: f64, kv: f64) -> Option<IdentifiedGains> {
        self.accepted?;
        Some(IdentifiedGains {
            kp: kp * self.theta[i],
            kv: kv * self.theta[self.n + i],
            trust: self.trust(),
            unexplained: self.unexplained,
        })
    }

    /// Why no fit has been accepted yet (`None` once one has).
    pub(super) fn not_identified(&self) -> Option<NotIdentified> {
        self.accepted.is_none().then_some(self.why)
    }

    /// Corrects the estimate with the measurement `x` of the state
    /// predicted last; returns the innovation `x − prediction` in `out`
    /// (zeros when nothing was predicted). The normal equations of the
    /// linearised predictions, `H = Σ λ^{k−j} JᵀJ` and `g = Σ λ^{k−j}
    /// Jᵀ(r + Jθ_j)`, are accumulated and solved each step (with a prior of
    /// 1e-12 of a step's weight at the guess; the shared Cholesky of
    /// `crate::linalg`).
    pub(super) fn observe(&mut self, x: &[f64], out: &mut [f64]) {
        let (n, m) = (self.n, 2 * self.n);
        out.iter_mut().for_each(|v| *v = 0.0);
        if !self.predicted {
            return;
        }
        for i in 0..n {
            out[i] = x[i] - self.prediction[i];
            self.residual += out[i] * out[i];
            // The guess's innovation: the prediction (made at θ) moved
            // back to the guess along its sensitivity.
            let row = &self.sens[i * m..(i + 1) * m];
            let shift: f64 = row
                .iter()
                .zip(&self.theta)
                .map(|(j, t)| j * (t - 1.0))
                .sum();
            let r = out[i] + shift;
            self.guess_residual += r * r;
            if self.has_last {
                let d = x[i] - self.last_x[i];
                self.motion += d * d;
            }
        }
        self.last_x.copy_from_slice(x);
        self.has_last = true;
        // Each step's equations scaled to a unit sensitivity: every step
        // weighs alike.
        let scale = self.sens.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if !(scale > 1e-300 && scale.is_finite()) {
            return;
        }
        let lambda = self.settings.forgetting;
        self.sens.iter_mut().for_each(|v| *v /= scale);
        for ((r, row), o) in self.r.iter_mut().zip(self.sens.chunks_exact(m)).zip(&*out) {
            // r + J θ, scaled.
            let jt: f64 = row.iter().zip(&self.theta).map(|(j, t)| j * t).sum();
            *r = o / scale + jt;
        }
        // H ← λH + JᵀJ and g ← λg + Jᵀr, row by row of J (the lower
        // triangle of H, which the Cholesky factor reads).
        self.h.iter_mut().for_each(|h| *h *= lambda);
        self.g.iter_mut().for_each(|g| *g *= lambda);
        for (row, r) in self.sens.chunks_exact(m).zip(&self.r) {
            for (a, &ja) in row.iter().enumerate() {
                self.g[a] += ja * r;
                let h = &mut self.h[a * m..a * m + a + 1];
                for (hab, jb) in h.iter_mut().zip(row) {
                    *hab += ja * jb;
                }
            }
        }
        self.solve();
        self.settle();
    }

    /// `θ = (H + εI)⁻¹ (g + ε·1)` by Cholesky (`H` symmetric positive
    /// semi-definite, its lower triangle kept), kept where not definite.
    fn solve(&mut self) {
        let m = 2 * self.n;
        const PRIOR: f64 = 1e-12;
        self.work.copy_from_slice(&self.h);
        for a in 0..m {
            self.work[a * m + a] += PRIOR;
            self.rhs[a] = self.g[a] + PRIOR;
        }
        if crate::linalg::cholesky_in_place(&mut self.work, m, 0.0) {
            crate::linalg::cholesky_solve(&self.work, m, &mut self.rhs);
            let range = self.settings.range;
            let plausible = |t: &f64| t.is_finite() && *t >= 1.0 / range && *t <= range;
            if self.rhs.iter().all(plausible) {
                self.theta.copy_from_slice(&self.rhs);
            } else {
                self.out_of_range = true;
            }
        }
    }

    /// Counts the step and, at the end of each window, accepts the fit when
    /// it passes [`RigidFit::judge`].
    fn settle(&mut self) {
        self.seen += 1;
        let w = self.settings.window;
        if let Some(since) = self.accepted.as_mut() {
            *since += 1;
            return;
        }
        if !self.seen.is_multiple_of(w) {
            return;
        }
        let verdict = self.judge();
        self.theta_then.copy_from_slice(&self.theta);
        (self.residual, self.motion, self.guess_residual) = (0.0, 0.0, 0.0);
        self.out_of_range = false;
        match verdict {
            Ok(()) => self.accepted = Some(0),
            Err(why) => self.why = why,
        }
    }

    /// The window's judgement of the fit (see [`RigidEstimate::settled`]):
    /// accepted when, with every solve in range and every gain excited, it
    /// explains the motion, or it has settled and predicts the motion at
    /// least [`RIGID_BETTER`] times better than the guess.
    fn judge(&mut self) -> core::result::Result<(), NotIdentified> {
        let tol = self.settings.settled;
        let motion = self.motion;
        if self.seen <= self.settings.window || motion.is_nan() || motion <= 0.0 {
            return Err(NotIdentified::TooFewSteps);
        }
        self.unexplained = libm::sqrt(self.residual / motion);
        if self.out_of_range {
            return Err(NotIdentified::OutOfRange);
        }
        if !self.excited() {
            return Err(NotIdentified::Unexcited);
        }
        let explained = self.residual <= tol * tol * motion;
        let moved = self
            .theta
            .iter()
            .zip(&self.theta_then)
            .fold(0.0f64, |m, (a, b)| m.max((a - b).abs() / b.abs()));
        let better = self.residual <= RIGID_BETTER * RIGID_BETTER * self.guess_residual;
        if explained || (moved <= 10.0 * tol && better) {
            Ok(())
        } else {
            Err(NotIdentified::NoBetterThanGuess)
        }
    }

    /// Whether every parameter's diagonal entry of the normal equations is
    /// at least [`RIGID_EXCITATION`] of the largest.
    fn excited(&self) -> bool {
        let m = 2 * self.n;
        let diag = (0..m).map(|a| self.h[a * m + a]);
        let largest = diag.clone().fold(0.0f64, f64::max);
        largest > 0.0 && diag.fold(f64::INFINITY, f64::min) >= RIGID_EXCITATION * largest
    }

    /// Forgets what was learnt.
    pub(super) fn reset(&mut self) {
        *self = Self::new(self.settings, self.n);
    }
}
