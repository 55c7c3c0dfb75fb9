//! The law's second-order actuator model running (docs/real-plants.md,
//! "Second-order actuators"): per input the difference equation
//! [`Arx`] it inverts, the last two measurements and acting commands it
//! steps from, the prediction across a latency, and the online
//! identification by recursive least squares with forgetting.
//!
//! The identification fits, per input, the increments
//! `Δx_{k+1} = α Δx_k + β₀ g_k + β₁ g_{k−1} + ε` (`g = c − x`, the gap of
//! the acting command): a PD servo's difference equation with its unit
//! static gain built in, `ε` a load's sag. Exponentially weighted normal
//! equations are solved each step, scaled by their diagonal and held
//! softly at the last accepted fit where the motion does not excite them.

use alloc::vec;
use alloc::vec::Vec;

use super::servo::{Arx, PdActuator};
use crate::{CoreError, InputError, Result};

/// What the law knows of a second-order actuator.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum SecondOrderModel {
    /// The actuator's parameters: one for every input, or one per input.
    Known(Vec<PdActuator>),
    /// Identified online per input.
    Identified(ArxEstimate),
    /// PD servos on the arm's rigid body, coupled through its mass matrix,
    /// which the caller hands the law each step ([`super::Law::set_dynamics`]).
    Rigid(super::RigidPd),
}

/// Online identification of a second-order servo per input.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct ArxEstimate {
    /// The first-order gain assumed until a fit is accepted (default 1:
    /// the plant reaches each command).
    pub initial_gain: f64,
    /// A time constant `T` (s) to guess the initial gain from instead,
    /// `1 − exp(−τ/T)` at each sampling gap (0: take `initial_gain`). A
    /// PD servo's is about `k_v/k_p`.
    pub initial_time_constant: f64,
    /// Forgetting factor of the least squares per step, in `(0, 1]`
    /// (default 0.999: a memory of about 1000 steps).
    pub forgetting: f64,
    /// Steps of data before a fit is accepted, and over which the law's
    /// trust in it then rises from the initial guess (default 100).
    pub window: usize,
    /// Smallest steady gain of a fit accepted ([`Arx::steady_gain`],
    /// default 1e-4): the command amplifies a step by at most about its
    /// inverse.
    pub floor: f64,
    /// Largest `|−b₁/b₀|` of a fit accepted (default 0.98): the inverting
    /// command's own pole stays inside the unit circle by this margin.
    pub max_pole: f64,
    /// Smallest weighted `Σ g²` (squared input units) a fit is taken from
    /// (default 1e-14).
    pub min_excitation: f64,
}

impl Default for ArxEstimate {
    fn default() -> Self {
        Self {
            initial_gain: 1.0,
            initial_time_constant: 0.0,
            forgetting: 0.999,
            window: 100,
            floor: 1e-4,
            max_pole: 0.98,
            min_excitation: 1e-14,
        }
    }
}

impl SecondOrderModel {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`InputError::InvalidParameter`] naming the bad one.
    pub fn check(&self) -> Result<()> {
        let e = match self {
            SecondOrderModel::Known(ps) if ps.is_empty() => {
                return super::invalid(
                    "servo parameters",
                    0.0,
                    "give one actuator for every input, or one per input",
                )
            }
            SecondOrderModel::Known(ps) => return ps.iter().try_for_each(PdActuator::check),
            SecondOrderModel::Rigid(r) => return r.check(),
            SecondOrderModel::Identified(e) => e,
        };
        let bad = super::invalid;
        let unit = |v: f64| v > 0.0 && v <= 1.0;
        if !unit(e.initial_gain) {
            return bad(
                "identify initial_gain",
                e.initial_gain,
                "must lie in (0, 1]",
            );
        }
        if !unit(e.forgetting) {
            return bad("identify forgetting", e.forgetting, "must lie in (0, 1]");
        }
        if !(e.initial_time_constant >= 0.0 && e.initial_time_constant.is_finite()) {
            return bad(
                "identify initial_time_constant",
                e.initial_time_constant,
                "must be finite and not negative (0: none)",
            );
        }
        if !unit(e.floor) || (e.floor > e.initial_gain && e.initial_time_constant == 0.0) {
            return bad("identify floor", e.floor, "must lie in (0, initial_gain]");
        }
        if !(e.max_pole > 0.0 && e.max_pole < 1.0) {
            return bad("identify max_pole", e.max_pole, "must lie in (0, 1)");
        }
        if e.window < 4 || e.window > super::MAX_WINDOW {
            return bad(
                "identify window",
                e.window as f64,
                "a window of 4 to 100000 steps",
            );
        }
        if !(e.min_excitation >= 0.0 && e.min_excitation.is_finite()) {
            return bad(
                "identify min_excitation",
                e.min_excitation,
                "must be finite and not negative",
            );
        }
        Ok(())
    }
}

/// A fit of one input, as reported.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct IdentifiedServo {
    /// The difference equation accepted last.
    pub arx: Arx,
    /// The law's trust in it, rising from 0 to 1 over the window.
    pub trust: f64,
}

/// The model running: allocated once for `n` inputs.
#[derive(Clone, Debug)]
pub(super) struct SecondOrderState {
    /// Per input, the known actuator's difference equation.
    known: Vec<Arx>,
    /// The sampling gap.
    tau: f64,
    estimate: Option<ArxEstimate>,
    fits: Vec<Fit>,
    /// The last two measurements and the commands that acted over the
    /// steps into them: `x1 = x_{k−1}`, `c1` took `x_{k−1}` to `x_k`.
    x1: Vec<f64>,
    x2: Vec<f64>,
    c1: Vec<f64>,
    c2: Vec<f64>,
    /// Steps observed (saturating).
    seen: usize,
    /// Per input, the state the command acts from one step before the
    /// prediction's end and the command acting into it, set by
    /// [`SecondOrderState::predict`] for the next inversion.
    base_prev: Vec<f64>,
    c_prev: Vec<f64>,
    predicted: bool,
}

/// One input's least squares.
#[derive(Clone, Debug)]
struct Fit {
    /// Weighted normal equations, `Σ φφᵀ` and `Σ φ y`, with `Σ y²`,
    /// the weights' sum and the steps seen.
    s: [[f64; 4]; 4],
    r: [f64; 4],
    syy: f64,
    weight: f64,
    count: usize,
    /// The difference equation the law inverts now, and the one it
    /// started from.
    used: Arx,
    initial: Arx,
    /// The last accepted fit, and the steps since the first acceptance.
    accepted: Option<Arx>,
    since: usize,
}

impl SecondOrderState {
    /// The model for `n` inputs at sampling gap `tau`.
    ///
    /// # Errors
    /// [`InputError::DimensionMismatch`] for known parameters neither one
    /// nor one per input.
    pub(super) fn new(model: &SecondOrderModel, tau: f64, n: usize) -> Result<Self> {
        let (known, estimate) = match model {
            // Checked: parameters fine one by one can still sample to NaN.
            SecondOrderModel::Known(ps) if ps.len() == 1 => {
                (vec![ps[0].checked_arx(tau)?; n], None)
            }
            SecondOrderModel::Known(ps) if ps.len() == n => (
                ps.iter()
                    .map(|p| p.checked_arx(tau))
                    .collect::<Result<_>>()?,
                None,
            ),
            SecondOrderModel::Known(ps) => {
                return Err(CoreError::Input(InputError::DimensionMismatch {
                    what: "servo parameters (one, or one per input)",
                    expected: n,
                    found: ps.len(),
                }))
            }
            SecondOrderModel::Identified(e) => (Vec::new(), Some(*e)),
            SecondOrderModel::Rigid(_) => {
                return super::invalid("servo", 0.0, "a rigid-body servo runs as RigidState")
            }
        };
        let mut s = Self {
            known,
            tau,
            estimate,
            fits: Vec::with_capacity(n),
            x1: vec![0.0; n],
            x2: vec![0.0; n],
            c1: vec![0.0; n],
            c2: vec![0.0; n],
            seen: 0,
            base_prev: vec![0.0; n],
            c_prev: vec![0.0; n],
            predicted: false,
        };
        s.fits = (0..n).map(|i| Fit::new(s.initial(i))).collect();
        Ok(s)
    }

    /// Input `i`'s model before anything is learnt.
    fn initial(&self, i: usize) -> Arx {
        match self.estimate {
            Some(e) if e.initial_time_constant > 0.0 => {
                Arx::first_order(-libm::expm1(-self.tau / e.initial_time_constant))
            }
            Some(e) => Arx::first_order(e.initial_gain),
            None => self.known[i],
        }
    }

    /// The difference equation of input `i` the law inverts now.
    pub(super) fn arx(&self, i: usize) -> Arx {
        self.fits[i].used
    }

    /// Per input, the fit accepted and the trust in it (`None` where none
    /// was accepted, and for a known model).
    pub(super) fn identified(&self, i: usize) -> Option<IdentifiedServo> {
        let e = self.estimate?;
        let f = &self.fits[i];
        f.accepted.map(|arx| IdentifiedServo {
            arx,
            trust: trust(f.since, e.window),
        })
    }

    /// The smallest steady gain the law may invert: the known servos'
    /// smallest, or the identification's floor.
    pub(super) fn smallest_gain(&self) -> f64 {
        match self.estimate {
            Some(e) => e.floor,
            None => self
                .known
                .iter()
                .map(Arx::steady_gain)
                .fold(f64::INFINITY, f64::min),
        }
    }

    /// `(x_{k−1}, c_{k−1})` of input `i` for an inversion from `x_k`: the
    /// prediction's, else the last measurement's (at rest on `x_k` before
    /// any).
    fn previous(&self, i: usize, x: f64) -> (f64, f64) {
        if self.predicted {
            (self.base_prev[i], self.c_prev[i])
        } else {
            self.previous_measured(i, x)
        }
    }

    /// The command that takes input `i` from `x` to `target`.
    pub(super) fn invert(&self, i: usize, target: f64, x: f64) -> f64 {
        let (x_prev, c_prev) = self.previous(i, x);
        self.fits[i].used.invert(target, x, x_prev, c_prev)
    }

    /// Where the servo takes input `i` from `x` under command `c`.
    pub(super) fn target_of(&self, i: usize, c: f64, x: f64) -> f64 {
        let (x_prev, c_prev) = self.previous(i, x);
        self.fits[i].used.predict(x, x_prev, c, c_prev)
    }

    /// Moves the measured `x` (in `out`) through the commands in flight,
    /// oldest first (`in_flight(j)` for `j < latency`), and keeps the
    /// prediction's last step for the inversion.
    pub(super) fn predict<'a>(
        &mut self,
        out: &mut [f64],
        latency: usize,
        in_flight: impl Fn(usize) -> &'a [f64],
    ) {
        for (i, o) in out.iter_mut().enumerate() {
            let (mut xb, mut cb) = self.previous_measured(i, *o);
            for j in 0..latency {
                let c = in_flight(j)[i];
                let next = self.fits[i].used.predict(*o, xb, c, cb);
                (xb, cb, *o) = (*o, c, next);
            }
            self.base_prev[i] = xb;
            self.c_prev[i] = cb;
        }
        self.predicted = true;
    }

    /// `(x_{k−1}, c_{k−1})` of input `i` as measured (at rest on `x`
    /// before any measurement).
    fn previous_measured(&self, i: usize, x: f64) -> (f64, f64) {
        if self.seen == 0 {
            (x, x)
        } else {
            (self.x1[i], self.c1[i])
        }
    }

    /// Takes the step's measurement `x` and the command that acts from it:
    /// the fit learns the step into `x`, then the history moves on.
    pub(super) fn commit(&mut self, x: &[f64], acting: &[f64]) {
        self.predicted = false;
        if self.seen == 0 {
            // At rest: the start held.
            self.x1.copy_from_slice(x);
            self.c1.copy_from_slice(x);
        }
        if let Some(e) = self.estimate {
            if self.seen >= 1 {
                let full = self.seen >= 2;
                for (i, (fit, xi)) in self.fits.iter_mut().zip(x).enumerate() {
                    let phi = [
                        self.x1[i] - self.x2[i],
                        self.c1[i] - self.x1[i],
                        self.c2[i] - self.x2[i],
                        1.0,
                    ];
                    fit.learn(&e, phi, xi - self.x1[i], full);
                }
            }
        }
        self.x2.copy_from_slice(&self.x1);
        self.x1.copy_from_slice(x);
        self.c2.copy_from_slice(&self.c1);
        self.c1.copy_from_slice(acting);
        self.seen = self.seen.saturating_add(1);
    }

    /// Starts again: the initial model, no history, nothing learnt.
    pub(super) fn reset(&mut self) {
        for i in 0..self.fits.len() {
            self.fits[i] = Fit::new(self.initial(i));
        }
        self.seen = 0;
        self.predicted = false;
    }
}

/// The trust in a fit accepted `since` steps ago, over a `window`.
fn trust(since: usize, window: usize) -> f64 {
    (since as f64 / window as f64).min(1.0)
}

impl Fit {
    fn new(initial: Arx) -> Self {
        Self {
            s: [[0.0; 4]; 4],
            r: [0.0; 4],
            syy: 0.0,
            weight: 0.0,
            count: 0,
            used: initial,
            initial,
            accepted: None,
            since: 0,
        }
    }

    /// Adds one step (`phi`, `y`) with forgetting; when `full` (the
    /// regressor's history is real) and enough has been seen, solves and
    /// accepts a fit that passes, then blends the used model toward it.
    fn learn(&mut self, e: &ArxEstimate, phi: [f64; 4], y: f64, full: bool) {
        if !(phi.iter().all(|v| v.is_finite()) && y.is_finite()) {
            return;
        }
        for (i, row) in self.s.iter_mut().enumerate() {
            for (j, v) in row.iter_mut().enumerate() {
                *v = e.forgetting * *v + phi[i] * phi[j];
            }
            self.r[i] = e.forgetting * self.r[i] + phi[i] * y;
        }
        self.syy = e.forgetting * self.syy + y * y;
        self.weight = e.forgetting * self.weight + 1.0;
        self.count = self.count.saturating_add(1);
        if !full || self.count < e.window {
            return;
        }
        if self.s[1][1] >= e.min_excitation {
            if let Some((arx, _)) = self.solve().filter(|(a, q)| passes(a, e) && q.sure()) {
                self.accepted = Some(arx);
            }
        }
        if let Some(a) = self.accepted {
            self.since = self.since.saturating_add(1);
            self.used = self.initial.blend(&a, trust(self.since, e.window));
        }
    }

    /// The weighted least squares, scaled by its diagonal and held softly
    /// at the last accepted fit (or the initial guess), and how sure it is.
    fn solve(&self) -> Option<(Arx, FitQuality)> {
        let prior = increments(&self.accepted.unwrap_or(self.initial));
        let d: [f64; 4] = core::array::from_fn(|i| libm::sqrt(self.s[i][i].max(1e-300)));
        let mut a = [[0.0; 4]; 4];
        let mut b = [0.0; 4];
        for i in 0..4 {
            for j in 0..4 {
                a[i][j] = self.s[i][j] / (d[i] * d[j]);
            }
            // A ridge of RIDGE of each scaled diagonal toward the prior.
            a[i][i] += RIDGE;
            b[i] = self.r[i] / d[i] + RIDGE * prior[i] * d[i];
        }
        // The fit, and the column of the scaled inverse that b₀'s error needs.
        let [z, column] = solve4(a, [b, [0.0, 1.0, 0.0, 0.0]])?;
        let theta: [f64; 4] = core::array::from_fn(|i| z[i] / d[i]);
        // The residual sum of squares, Σy² − 2θ·r + θᵀSθ, and b₀'s
        // standard error, σ √((S⁻¹)₁₁).
        let mut rss = self.syy;
        for i in 0..4 {
            rss -= 2.0 * theta[i] * self.r[i];
            for j in 0..4 {
                rss += theta[i] * self.s[i][j] * theta[j];
            }
        }
        let rss = rss.max(0.0);
        let inverse = column[1] / (d[1] * d[1]);
        let spread = libm::sqrt(rss / self.weight.max(1.0) * inverse.max(0.0)) / theta[1].abs();
        let quality = FitQuality {
            residual: rss / self.syy.max(f64::MIN_POSITIVE),
            spread,
        };
        Some((from_increments(theta), quality))
    }
}

/// How well a fit explains its data and how sure its `b₀` is.
#[derive(Clone, Copy, Debug)]
struct FitQuality {
    /// The residual sum of squares over `Σ y²`.
    residual: f64,
    /// `b₀`'s standard error over `b₀`.
    spread: f64,
}

impl FitQuality {
    /// Whether the fit explains all but 1e-4 of the motion's square and
    /// knows `b₀` within 2 %.
    fn sure(&self) -> bool {
        self.residual <= 1e-4 && self.spread <= 0.02
    }
}

/// The soft hold of a fit at its prior, relative to the scaled diagonal.
const RIDGE: f64 = 1e-12;

/// Whether a fit is a servo the law may invert.
fn passes(a: &Arx, e: &ArxEstimate) -> bool {
    let g = a.steady_gain();
    a.b0 > 0.0 && g >= e.floor && g <= 1.0 && a.command_pole().abs() <= e.max_pole
}

/// `(α, β₀, β₁, ε)` of a difference equation with unit static gain.
fn increments(a: &Arx) -> [f64; 4] {
    [-a.a1 - 1.0 + a.b0, a.b0, a.b1, a.e]
}

fn from_increments(t: [f64; 4]) -> Arx {
    let (alpha, b0, b1, e) = (t[0], t[1], t[2], t[3]);
    Arx {
        a1: -(1.0 + alpha - b0),
        a2: alpha + b1,
        b0,
        b1,
        e,
    }
}

/// `a z = b` for each of the right-hand sides `bs`, by one Gaussian
/// elimination with partial pivoting; `None` when singular or not finite.
fn solve4<const K: usize>(mut a: [[f64; 4]; 4], mut bs: [[f64; 4]; K]) -> Option<[[f64; 4]; K]> {
    for col in 0..4 {
        let p = (col..4).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if a[p][col].abs() < 1e-300 || !a[p][col].is_finite() {
            return None;
        }
        a.swap(col, p);
        bs.iter_mut().for_each(|b| b.swap(col, p));
        let pivot = a[col];
        for row in col + 1..4 {
            let f = a[row][col] / pivot[col];
            for (v, p) in a[row][col..].iter_mut().zip(&pivot[col..]) {
                *v -= f * p;
            }
            bs.iter_mut().for_each(|b| b[row] -= f * b[col]);
        }
    }
    let mut zs = [[0.0; 4]; K];
    for (z, b) in zs.iter_mut().zip(&bs) {
        for i in (0..4).rev() {
            let s: f64 = (i + 1..4).map(|k| a[i][k] * z[k]).sum();
            z[i] = (b[i] - s) / a[i][i];
        }
    }
    zs.iter().flatten().all(|v| v.is_finite()).then_some(zs)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::law::SampledPd;

    #[test]
    fn increments_and_the_difference_equation_are_one_model() {
        let a = PdActuator::new(4500.0, 450.0, 0.5)
            .with_load(-2.0)
            .arx(1e-3);
        let back = from_increments(increments(&a));
        for (x, y) in [
            (a.a1, back.a1),
            (a.a2, back.a2),
            (a.b0, back.b0),
            (a.b1, back.b1),
        ] {
            assert!((x - y).abs() < 1e-14, "{x} {y}");
        }
    }

    /// Drives input 0 of `st` through `s` with commands `c(k)` for `steps`.
    fn drive(st: &mut SecondOrderState, s: &SampledPd, steps: usize, c: impl Fn(usize) -> f64) {
        let (mut x, mut v) = (0.0, 0.0);
        for k in 0..steps {
            st.commit(&[x], &[c(k)]);
            (x, v) = s.step(x, v, c(k));
        }
    }

    #[test]
    fn the_fit_finds_a_servo_it_is_driven_through() {
        let pd = PdActuator::new(2000.0, 200.0, 0.05).with_load(0.3);
        let s = pd.sampled(1e-3);
        let truth = s.arx();
        let model = SecondOrderModel::Identified(ArxEstimate::default());
        let rel = |a: f64, b: f64| ((a - b) / b).abs();
        // Rich commands (a seeded random walk on a slow sine): the fit is
        // the servo's own difference equation.
        let mut st = SecondOrderState::new(&model, 1e-3, 1).unwrap();
        let mut rng = crate::SplitMix(7);
        let steps: Vec<f64> = (0..2000).map(|_| 1e-3 * rng.next_signed()).collect();
        drive(&mut st, &s, 2000, |k| {
            0.05 * (k as f64 * 2e-3).sin() + steps[k]
        });
        let fit = st.identified(0).expect("accepted");
        assert_eq!(fit.trust, 1.0);
        let pairs = [
            (fit.arx.b0, truth.b0, 1e-5),
            (fit.arx.b1, truth.b1, 1e-3),
            (fit.arx.a2, truth.a2, 1e-2),
        ];
        for (a, b, tol) in pairs {
            assert!(rel(a, b) < tol, "{:?} {:?}", fit.arx, truth);
        }
        // Smooth commands excite the slow mode only: the fast one is not
        // seen, and the fit predicts the servo where it is driven.
        let mut smooth = SecondOrderState::new(&model, 1e-3, 1).unwrap();
        let c = |k: usize| 0.05 * (k as f64 * 2e-3).sin() + 0.002 * (k as f64 * 0.05).sin();
        let (mut x, mut v, mut x_prev, mut c_prev) = (0.0, 0.0, 0.0, 0.0);
        for k in 0..2000 {
            smooth.commit(&[x], &[c(k)]);
            (x_prev, c_prev) = (x, c(k));
            (x, v) = s.step(x, v, c(k));
        }
        let fit = smooth.identified(0).expect("accepted").arx;
        assert!(
            rel(fit.steady_gain(), truth.steady_gain()) < 1e-2,
            "{fit:?}"
        );
        let next = s.step(x, v, c(2000)).0;
        let predicted = fit.predict(x, x_prev, c(2000), c_prev);
        assert!(
            (predicted - next).abs() < 1e-4 * (next - x).abs(),
            "{predicted} {next}"
        );
        // A reset forgets it.
        st.reset();
        assert!(st.identified(0).is_none());
        assert_eq!(st.arx(0), Arx::first_order(1.0));
    }

    #[test]
    fn bad_settings_are_named() {
        let bad = |e: ArxEstimate| {
            SecondOrderModel::Identified(e)
                .check()
                .unwrap_err()
                .to_string()
        };
        let d = ArxEstimate::default();
        assert!(bad(ArxEstimate {
            forgetting: 0.0,
            ..d
        })
        .contains("forgetting"));
        assert!(bad(ArxEstimate { floor: 2.0, ..d }).contains("floor"));
        assert!(bad(ArxEstimate { max_pole: 1.0, ..d }).contains("max_pole"));
        assert!(bad(ArxEstimate { window: 1, ..d }).contains("window"));
        assert!(
            SecondOrderModel::Known(vec![PdActuator::new(1.0, 1.0, 0.0)])
                .check()
                .is_err()
        );
        assert!(SecondOrderModel::Known(Vec::new()).check().is_err());
        let two = SecondOrderModel::Known(vec![PdActuator::new(1.0, 1.0, 1.0); 2]);
        assert!(SecondOrderState::new(&two, 1e-3, 3).is_err());
        assert!(SecondOrderState::new(&two, 1e-3, 2).is_ok());
    }

    /// A known servo whose coefficients sample to NaN is refused when the
    /// law is built, not inverted into NaN commands.
    #[test]
    fn a_known_servo_that_samples_to_nan_is_refused() {
        let extreme = PdActuator::new(1e300, 0.0, 1e-300);
        let model = SecondOrderModel::Known(vec![extreme]);
        model.check().unwrap();
        let e = SecondOrderState::new(&model, 1e-3, 2).err().unwrap();
        assert!(
            e.to_string().starts_with("servo a1 = NaN is invalid"),
            "{e}"
        );
        let per_joint = SecondOrderModel::Known(vec![PdActuator::new(1.0, 1.0, 1.0), extreme]);
        assert!(SecondOrderState::new(&per_joint, 1e-3, 2).is_err());
    }

    /// Per-joint servos of 10⁹ Euler substeps took seconds to build (each
    /// sampled substep by substep): refused at once, at the one cap.
    #[test]
    fn per_joint_servos_past_the_substep_cap_are_refused_at_once() {
        let pd = PdActuator::new(4500.0, 450.0, 0.5);
        let start = std::time::Instant::now();
        let model = SecondOrderModel::Known(vec![pd, pd.with_euler_substeps(1_000_000_000)]);
        let e = model.check().unwrap_err().to_string();
        assert!(
            e.starts_with("servo euler_substeps = 1000000000 is invalid"),
            "{e}"
        );
        let e = SecondOrderState::new(&model, 1e-3, 2)
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("to 10000 substeps"), "{e}");
        assert!(start.elapsed().as_secs_f64() < 1.0);
        let at_cap = SecondOrderModel::Known(vec![
            pd.with_euler_substeps(super::super::MAX_EULER_SUBSTEPS)
        ]);
        assert!(SecondOrderState::new(&at_cap, 1e-3, 2).is_ok());
    }
}
