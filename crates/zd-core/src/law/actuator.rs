//! What the law knows of its plant between a command and the next
//! measurement (docs/real-plants.md): where the formula's past values come
//! from, and the servo whose lag the command makes up for.

use crate::Result;

pub use crate::formula::HistorySource;

crate::named_choices!(
    HistorySource,
    "history",
    [
        ("measured", HistorySource::Measured),
        ("commanded", HistorySource::Commanded),
    ]
);

/// The law's model of its plant. The default, measured history and no
/// servo, is the paper's law for a plant that reaches each command.
#[derive(Clone, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct ActuatorModel {
    /// Where the formula's values come from.
    pub history: HistorySource,
    /// A first-order servo that closes a fraction `k_p ∈ (0, 1]` of the gap
    /// per step, known or estimated online: the law then commands
    /// `c_k = x_k + (x*_{k+1} − x_k)/k_p`, which such a servo moves exactly
    /// to the target `x*_{k+1}`. `None`: the plant reaches each command.
    pub servo_gain: Option<ServoGain>,
    /// Steps between a command and the servo acting on it: the law then
    /// predicts the state the command will act on (the measurement moved
    /// by the servo through the commands still in flight) and steps from
    /// there, toward the desired sample `latency` steps ahead.
    pub latency: usize,
    /// A second-order servo (a PD loop on a rigid body) to make up for,
    /// known or identified online (docs/real-plants.md, "Second-order
    /// actuators"): the law then commands what takes the servo to its
    /// target in one step. Exclusive with `servo_gain`.
    pub second_order: Option<super::SecondOrderModel>,
}

/// Most steps of latency a plant (or a law's model of one) may have.
pub const MAX_LATENCY: usize = 10_000;

/// The servo gain a law makes up for.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ServoGain {
    /// This gain `k_p ∈ (0, 1]`.
    Known(f64),
    /// Identified online from the measured response (docs/real-plants.md).
    Estimate(ServoEstimate),
}

/// Online identification of a first-order servo's gain: the least-squares
/// `k̂_p = Σ Δx·g / Σ g²` over the last `window` steps (all joints), where
/// `Δx = x_{k+1} − x_k` is the measured motion and `g = c − x_k` the gap
/// of the command that acted. An estimate is accepted only when the window
/// has moved enough (`Σ g² ≥ min_excitation`) and it lies in
/// `[min_gain, 1]`; otherwise the last accepted one stays.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct ServoEstimate {
    /// Steps the least squares runs over (default 50).
    pub window: usize,
    /// The gain assumed until the first estimate is accepted (default 1:
    /// the plant reaches each command).
    pub initial: f64,
    /// Smallest gain accepted (default 0.01): the command amplifies the
    /// step by at most `1/min_gain`.
    pub min_gain: f64,
    /// Smallest `Σ g²` over the window (in squared input units) an
    /// estimate is taken from (default 1e-14).
    pub min_excitation: f64,
}

impl Default for ServoEstimate {
    fn default() -> Self {
        Self {
            window: 50,
            initial: 1.0,
            min_gain: 0.01,
            min_excitation: 1e-14,
        }
    }
}

/// Most steps an estimate's window may span.
pub const MAX_WINDOW: usize = 100_000;

impl ServoGain {
    /// The gain assumed before any measurement.
    pub fn initial(&self) -> f64 {
        match *self {
            ServoGain::Known(kp) => kp,
            ServoGain::Estimate(e) => e.initial,
        }
    }

    fn check(&self) -> Result<()> {
        let bad = super::invalid;
        let gap = "a first-order servo closes a fraction in (0, 1] of the gap per step";
        match *self {
            ServoGain::Known(kp) if !(kp > 0.0 && kp <= 1.0) => bad("servo_gain", kp, gap),
            ServoGain::Estimate(e) if !(e.min_gain > 0.0 && e.min_gain <= 1.0) => {
                bad("servo_gain estimate min_gain", e.min_gain, gap)
            }
            ServoGain::Estimate(e) if !(e.initial >= e.min_gain && e.initial <= 1.0) => bad(
                "servo_gain estimate initial",
                e.initial,
                "must lie in [min_gain, 1]",
            ),
            ServoGain::Estimate(e) if e.window < 2 || e.window > MAX_WINDOW => bad(
                "servo_gain estimate window",
                e.window as f64,
                "a window of 2 to 100000 steps",
            ),
            ServoGain::Estimate(e)
                if !(e.min_excitation >= 0.0 && e.min_excitation.is_finite()) =>
            {
                bad(
                    "servo_gain estimate min_excitation",
                    e.min_excitation,
                    "must be finite and not negative",
                )
            }
            _ => Ok(()),
        }
    }
}

/// `measured history` or `commanded history`, with `, servo gain 0.1`
/// when it makes up for a servo.
impl core::fmt::Display for ActuatorModel {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let n = crate::ShortNumber;
        write!(f, "{} history", self.history)?;
        match self.servo_gain {
            Some(ServoGain::Known(kp)) => write!(f, ", servo gain {}", n(kp))?,
            Some(ServoGain::Estimate(e)) => {
                write!(f, ", servo gain estimated over {} steps", e.window)?;
            }
            None => {}
        }
        match &self.second_order {
            Some(super::SecondOrderModel::Known(ps)) if ps.len() == 1 => {
                let p = ps[0];
                let (kp, kv, m) = (n(p.kp), n(p.kv), n(p.inertia));
                write!(f, ", second-order servo kp {kp} kv {kv} inertia {m}")?;
                if p.load != 0.0 {
                    write!(f, " load {}", n(p.load))?;
                }
            }
            Some(super::SecondOrderModel::Known(ps)) => {
                write!(f, ", second-order servos known per input ({})", ps.len())?;
            }
            Some(super::SecondOrderModel::Identified(_)) => {
                write!(f, ", second-order servo identified online")?;
            }
            Some(super::SecondOrderModel::Rigid(r)) => {
                write!(f, ", PD servos on the rigid body")?;
                if let ([kp], [kv]) = (r.kp.as_slice(), r.kv.as_slice()) {
                    write!(f, " kp {} kv {}", n(*kp), n(*kv))?;
                }
            }
            None => {}
        }
        if self.latency > 0 {
            let s = if self.latency == 1 { "" } else { "s" };
            write!(f, ", latency {} step{s}", self.latency)?;
        }
        Ok(())
    }
}

impl ActuatorModel {
    /// With this history source.
    #[must_use]
    pub fn with_history(mut self, history: HistorySource) -> Self {
        self.history = history;
        self
    }

    /// With a first-order servo of gain `kp` to make up for.
    #[must_use]
    pub fn with_servo_gain(mut self, kp: f64) -> Self {
        self.servo_gain = Some(ServoGain::Known(kp));
        self
    }

    /// With a first-order servo whose gain is identified online.
    #[must_use]
    pub fn with_estimated_servo_gain(mut self, estimate: ServoEstimate) -> Self {
        self.servo_gain = Some(ServoGain::Estimate(estimate));
        self
    }

    /// With a second-order servo to make up for.
    #[must_use]
    pub fn with_second_order(mut self, model: super::SecondOrderModel) -> Self {
        self.second_order = Some(model);
        self
    }

    /// With this many steps of latency to predict across.
    #[must_use]
    pub fn with_latency(mut self, latency: usize) -> Self {
        self.latency = latency;
        self
    }

    /// Whether the law is the paper's (measured history, no servo, no latency).
    pub fn is_ideal(&self) -> bool {
        *self == Self::default()
    }

    /// Checks the servo gain and the latency.
    ///
    /// # Errors
    /// [`crate::InputError::InvalidParameter`] for a gain outside `(0, 1]`, an
    /// estimate's settings out of range, or a latency above [`MAX_LATENCY`].
    pub fn check(&self) -> Result<()> {
        if self.latency > MAX_LATENCY {
            return super::invalid(
                "latency",
                self.latency as f64,
                "more than 10000 steps, the most a latency may be",
            );
        }
        if let Some(m) = &self.second_order {
            if self.servo_gain.is_some() {
                return super::invalid(
                    "servo_gain",
                    self.servo_gain.map_or(f64::NAN, |g| g.initial()),
                    "give a first-order servo_gain or a second-order servo, not both",
                );
            }
            m.check()?;
        }
        self.servo_gain.as_ref().map_or(Ok(()), ServoGain::check)
    }
}
