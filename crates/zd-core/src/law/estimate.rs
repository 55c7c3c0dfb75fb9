//! Online least squares of a first-order servo's gain
//! ([`ServoEstimate`], docs/real-plants.md): from the measured motion
//! `Δx = x_{k+1} − x_k` and the gap `g = c − x_k` of the command that
//! acted, `k̂_p = Σ Δx·g / Σ g²` over a window, accepted within bounds.

use alloc::vec;
use alloc::vec::Vec;

use super::actuator::ServoEstimate;

/// The estimator's state: allocated once, for inputs of length `n`.
#[derive(Clone, Debug)]
pub(super) struct GainEstimator {
    settings: ServoEstimate,
    /// The last accepted estimate (the initial guess before any).
    gain: f64,
    /// Whether an estimate has been accepted since the start or the last
    /// reset.
    accepted: bool,
    /// Per step of the window: `(Σ_i Δx_i g_i, Σ_i g_i²)`.
    window: Vec<(f64, f64)>,
    head: usize,
    filled: usize,
    /// The measurement the acting command started from, and that command,
    /// valid once `armed`.
    from: Vec<f64>,
    acting: Vec<f64>,
    armed: bool,
}

impl GainEstimator {
    pub(super) fn new(settings: ServoEstimate, n: usize) -> Self {
        Self {
            settings,
            gain: settings.initial,
            accepted: false,
            window: vec![(0.0, 0.0); settings.window],
            head: 0,
            filled: 0,
            from: vec![0.0; n],
            acting: vec![0.0; n],
            armed: false,
        }
    }

    /// The gain the law assumes now.
    pub(super) fn gain(&self) -> f64 {
        self.gain
    }

    /// The accepted estimate, `None` while none has been (the law then
    /// assumes the initial guess, which is no identification).
    pub(super) fn identified(&self) -> Option<f64> {
        self.accepted.then_some(self.gain)
    }

    /// Takes the measurement `x` the acting command led to: adds the step
    /// to the window and accepts the new estimate if it is within bounds.
    pub(super) fn observe(&mut self, x: &[f64]) {
        if !self.armed {
            return;
        }
        let (mut xy, mut xx) = (0.0, 0.0);
        for ((xi, fi), ci) in x.iter().zip(&self.from).zip(&self.acting) {
            let g = ci - fi;
            xy += (xi - fi) * g;
            xx += g * g;
        }
        if !(xy.is_finite() && xx.is_finite()) {
            return;
        }
        self.window[self.head] = (xy, xx);
        self.head = (self.head + 1) % self.window.len();
        self.filled = (self.filled + 1).min(self.window.len());
        let (sxy, sxx) = self.window[..self.filled]
            .iter()
            .fold((0.0, 0.0), |(a, b), (x, y)| (a + x, b + y));
        if sxx > 0.0 && sxx >= self.settings.min_excitation {
            let candidate = sxy / sxx;
            if candidate >= self.settings.min_gain && candidate <= 1.0 {
                self.gain = candidate;
                self.accepted = true;
            }
        }
    }

    /// Remembers the measurement `x` and the command that acts from it.
    pub(super) fn arm(&mut self, x: &[f64], acting: &[f64]) {
        self.from.copy_from_slice(x);
        self.acting.copy_from_slice(acting);
        self.armed = true;
    }

    /// Starts again: the initial guess, an empty window, nothing pending.
    pub(super) fn reset(&mut self) {
        self.armed = false;
        self.gain = self.settings.initial;
        self.accepted = false;
        self.head = 0;
        self.filled = 0;
    }
}
