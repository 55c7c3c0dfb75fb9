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
}

/// `measured history` or `commanded history`, with `, servo gain 0.1`
/// when it makes up for a servo.
impl core::fmt::Display for PlantKnowledge {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} history", self.history)?;
        if let Some(kp) = self.servo_gain {
            write!(f, ", servo gain {kp}")?;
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

    /// Whether the law is the paper's (measured history, no servo).
    pub fn is_ideal(&self) -> bool {
        *self == Self::default()
    }

    /// Checks the servo gain.
    ///
    /// # Errors
    /// [`InputError::InvalidParameter`] for a gain outside `(0, 1]`.
    pub fn check(&self) -> Result<()> {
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
