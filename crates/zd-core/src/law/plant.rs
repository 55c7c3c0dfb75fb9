//! What the law knows of its plant between a command and the next
//! measurement (docs/real-plants.md): where the formula's past values come
//! from, and the servo whose lag the command makes up for.

use crate::{CoreError, InputError, Result};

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
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct PlantKnowledge {
    /// Where the formula's values come from.
    pub history: HistorySource,
    /// A first-order servo that closes this fraction `k_p ∈ (0, 1]` of the
    /// gap per step: the law then commands `c_k = x_k + (x*_{k+1} − x_k)/k_p`,
    /// which such a servo moves exactly to the target `x*_{k+1}`. `None`:
    /// the plant reaches each command.
    pub servo_gain: Option<f64>,
    /// Steps between a command and the servo acting on it: the law then
    /// predicts the state the command will act on (the measurement moved
    /// by the servo through the commands still in flight) and steps from
    /// there, toward the desired sample `latency` steps ahead.
    pub latency: usize,
}

/// Most steps of latency a plant (or a law's model of one) may have.
pub const MAX_LATENCY: usize = 10_000;

/// `measured history` or `commanded history`, with `, servo gain 0.1`
/// when it makes up for a servo.
impl core::fmt::Display for PlantKnowledge {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} history", self.history)?;
        if let Some(kp) = self.servo_gain {
            write!(f, ", servo gain {kp}")?;
        }
        if self.latency > 0 {
            let s = if self.latency == 1 { "" } else { "s" };
            write!(f, ", latency {} step{s}", self.latency)?;
        }
        Ok(())
    }
}

impl PlantKnowledge {
    /// With this history source.
    #[must_use]
    pub fn with_history(mut self, history: HistorySource) -> Self {
        self.history = history;
        self
    }

    /// With a first-order servo of gain `kp` to make up for.
    #[must_use]
    pub fn with_servo_gain(mut self, kp: f64) -> Self {
        self.servo_gain = Some(kp);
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
    /// [`InputError::InvalidParameter`] for a gain outside `(0, 1]` or a
    /// latency above [`MAX_LATENCY`].
    pub fn check(&self) -> Result<()> {
        if self.latency > MAX_LATENCY {
            return Err(CoreError::Input(InputError::InvalidParameter {
                what: "latency",
                value: self.latency as f64,
                reason: "more steps than MAX_LATENCY (10000)",
            }));
        }
        match self.servo_gain {
            Some(kp) if !(kp > 0.0 && kp <= 1.0) => {
                Err(CoreError::Input(InputError::InvalidParameter {
                    what: "servo_gain",
                    value: kp,
                    reason: "a first-order servo closes a fraction in (0, 1] of the gap per step",
                }))
            }
            _ => Ok(()),
        }
    }
}
