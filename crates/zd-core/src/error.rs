//! The one error type of zd-core.

use crate::formula::FormulaName;
use crate::Rational;

/// A bad input, in the words every crate of the workspace uses: zd-core,
/// zd-kinematics and zd-control report these three the same way (their
/// errors wrap this one), each naming the argument.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// A slice had the wrong length.
    #[error("{what} has length {found}, expected {expected}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Required length.
        expected: usize,
        /// Given length.
        found: usize,
    },
    /// A value that must be finite was NaN or infinite.
    #[error("{what}[{index}] is not finite")]
    NotFinite {
        /// Which argument.
        what: &'static str,
        /// Position of the first bad entry.
        index: usize,
    },
    /// A scalar parameter is out of its domain (e.g. `τ ≤ 0`).
    #[error("{what} = {value} is invalid: {reason}")]
    InvalidParameter {
        /// Which parameter.
        what: &'static str,
        /// Its value.
        value: f64,
        /// What it must satisfy.
        reason: &'static str,
    },
}

/// Checks that `values` has length `expected` and only finite entries.
///
/// # Errors
/// [`InputError::DimensionMismatch`] or [`InputError::NotFinite`] naming `what`.
#[inline]
pub fn check_input(
    what: &'static str,
    values: &[f64],
    expected: usize,
) -> core::result::Result<(), InputError> {
    check_length(what, values, expected)?;
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(InputError::NotFinite { what, index }),
        None => Ok(()),
    }
}

/// Checks the length of a slice.
///
/// # Errors
/// [`InputError::DimensionMismatch`] naming `what`.
#[inline]
pub fn check_length(
    what: &'static str,
    values: &[f64],
    expected: usize,
) -> core::result::Result<(), InputError> {
    if values.len() != expected {
        return Err(InputError::DimensionMismatch {
            what,
            expected,
            found: values.len(),
        });
    }
    Ok(())
}

/// Everything that can go wrong in zd-core: building a formula, analysing it,
/// stepping with it, or solving with it.
///
/// Every variant names what is wrong; none of zd-core's functions panics on
/// user-supplied numbers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum CoreError {
    /// A bad input (a wrong length, a non-finite value, a parameter out of
    /// its domain): the vocabulary every crate of the workspace shares.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A formula needs at least two instants (`x_{k+1}` and `x_k`).
    #[error("a formula needs at least 2 instants, got {instants}")]
    TooFewInstants {
        /// Number of coefficients given.
        instants: usize,
    },
    /// More instants than [`crate::MAX_INSTANTS`].
    #[error("a formula has at most {max} instants (coefficients), got {instants}")]
    TooManyInstants {
        /// Number of coefficients given.
        instants: usize,
        /// The supported maximum.
        max: usize,
    },
    /// A formula name that is empty or longer than [`crate::MAX_NAME_LEN`] bytes.
    #[error("a formula name has 1 to {max} bytes, got {len}")]
    NameTooLong {
        /// Its length in bytes.
        len: usize,
        /// The supported maximum.
        max: usize,
    },
    /// `a_0 = 0`: the formula cannot be solved for `x_{k+1}`.
    #[error(
        "coefficient a_0 is zero: the formula is not one-step-ahead (cannot be solved for x_(k+1))"
    )]
    LeadingCoefficientZero,
    /// A coefficient has a zero denominator.
    #[error("coefficient a_{index} has a zero denominator")]
    ZeroDenominator {
        /// Index `i` of `a_i`.
        index: usize,
    },
    /// A coefficient could not be read as a fraction or decimal.
    #[error("coefficient a_{index} is not a number: {reason}")]
    ParseCoefficient {
        /// Index `i` of `a_i`.
        index: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// The formula is not consistent: it needs `M_0 = Σ a_i = 0` and
    /// `M_1 = Σ a_i (1 − i) = 1`.
    #[error("formula is not consistent: needs M_0 = 0 and M_1 = 1, has M_0 = {m0} and M_1 = {m1}")]
    Inconsistent {
        /// `M_0 = Σ a_i`.
        m0: Rational,
        /// `M_1 = Σ a_i s_i`.
        m1: Rational,
    },
    /// Exact arithmetic on the coefficients overflowed 128-bit integers.
    #[error("exact arithmetic overflowed: coefficients' numerators or denominators are too large")]
    Overflow,
    /// A 0-unstable formula was given to a stepper without the explicit opt-in.
    #[error("formula is not 0-stable (largest parasitic root modulus {max_parasitic_modulus:.6}); use StabilityPolicy::AllowUnstable to step with it anyway")]
    ZeroUnstable {
        /// Largest modulus among the parasitic roots.
        max_parasitic_modulus: f64,
    },
    /// The gain `h = λτ` lies outside the formula's stable range.
    #[error("gain h = {h} is outside the stable range (0, {hi:.6}) of formula {formula}")]
    UnstableGain {
        /// The rejected gain.
        h: f64,
        /// Upper end of the stable range that contains small gains.
        hi: f64,
        /// Name of the formula.
        formula: FormulaName,
    },
    /// No gain `h > 0` makes the formula's recursion stable, so no ZD
    /// stepper can be built on it.
    #[error("formula {formula} has no stable gain: no h > 0 keeps its roots inside the unit circle (h = {h} asked for)")]
    NoStableGain {
        /// The asked-for gain.
        h: f64,
        /// Name of the formula.
        formula: FormulaName,
    },
    /// The next state `x_(k+1)` came out NaN or infinite although every
    /// input was finite: the iteration diverged.
    #[error("the next state (entry {index}) is not finite: the iteration diverged")]
    Diverged {
        /// Position of the first bad entry.
        index: usize,
    },
    /// The problem's Jacobian changes too fast for the gain: the coupling
    /// `‖H_k − H_(k−1)‖/σ_min(H_k)` (times the backward-difference weights
    /// when `f_t` is estimated) reached the formula's stability margin at
    /// `h`, so convergence can no longer be certified.
    #[error("the Jacobian keeps changing too fast for h: coupling {coupling:.3e} reaches the stability margin {margin:.3e} of the formula at h; use a smaller tau or a larger h")]
    Uncertified {
        /// `‖ΔH‖_F / σ_min`, weighted in estimated mode.
        coupling: f64,
        /// [`crate::Formula::stability_margin`] at `h`.
        margin: f64,
    },
    /// A commanded input outside its limits under `LimitPolicy::Error`.
    #[error(transparent)]
    Limit(LimitViolation),
    /// A command beyond a motion limit under `MotionPolicy::Error`.
    #[error("input {index} would move with {quantity} {value:.6}, beyond its limit {limit:.6}")]
    MotionLimit {
        /// Which input (from 0).
        index: usize,
        /// `velocity`, `acceleration` or `jerk`.
        quantity: &'static str,
        /// The commanded value (units per second, per second², per second³).
        value: f64,
        /// Its limit.
        limit: f64,
    },
    /// A backward difference of an unsupported order was asked for.
    #[error("backward differences exist for orders 1 to 4, got {order}")]
    BackwardOrder {
        /// The order asked for.
        order: usize,
    },
    /// The linear system of the minimum-norm solve could not be factorised
    /// even with damping.
    #[error("minimum-norm solve failed: the Jacobian is singular and no damping is allowed")]
    Singular,
    /// The problem was asked for its time derivative `f_t` but does not provide it.
    #[error("the problem does not provide f_t; use Derivative::Estimated")]
    MissingTimeDerivative,
    /// A formula design request that cannot be met.
    #[error("no formula: {reason}")]
    DesignInfeasible {
        /// Why.
        reason: &'static str,
    },
    /// A quadratic program of [`crate::qp`] has no solution.
    #[error("the quadratic program has no solution: {reason}")]
    QpInfeasible {
        /// Why.
        reason: &'static str,
    },
    /// A polynomial root search did not converge.
    #[error("root finding did not converge for a polynomial of degree {degree}")]
    RootsNotConverged {
        /// Degree of the polynomial.
        degree: usize,
    },
}

/// Shorthand for `Result<T, CoreError>`.
pub type Result<T> = core::result::Result<T, CoreError>;

/// Checks that every entry of `values` is finite.
pub(crate) fn check_finite(what: &'static str, values: &[f64]) -> Result<()> {
    Ok(check_input(what, values, values.len())?)
}

/// Checks the length of an output slice.
pub(crate) fn check_len(what: &'static str, values: &[f64], expected: usize) -> Result<()> {
    Ok(check_length(what, values, expected)?)
}

/// Which input a value belongs to, as the layer that names it knows it:
/// the law by its index, a serial arm by its joint's name, a platform by its
/// leg.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum InputName {
    /// Input `i`, from 0.
    Index(usize),
    /// Leg `l` of a platform, 1 to 6.
    Leg(usize),
    /// A joint, by its URDF name.
    #[cfg(feature = "alloc")]
    Joint(alloc::string::String),
}

impl core::fmt::Display for InputName {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            InputName::Index(i) => write!(f, "input {i}"),
            InputName::Leg(l) => write!(f, "leg {l}"),
            #[cfg(feature = "alloc")]
            InputName::Joint(name) => write!(f, "joint {name:?}"),
        }
    }
}

/// A value outside its position limits: the one limit-violation error of
/// the workspace, carrying the input's name, its value and its bounds. A
/// command the law would send is `commanded`; a given state (a start
/// configuration, a measured joint) is not.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitViolation {
    /// The input.
    pub input: InputName,
    /// Its value (rad or m).
    pub value: f64,
    /// Lower limit (−∞ when absent).
    pub lower: f64,
    /// Upper limit (+∞ when absent).
    pub upper: f64,
    /// Whether the value is a command (`would move to`) or a state (`is at`).
    pub commanded: bool,
}

impl core::fmt::Display for LimitViolation {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let (input, value, lower, upper) = (&self.input, self.value, self.lower, self.upper);
        if self.commanded {
            write!(
                f,
                "{input} would move to {value:.6}, outside its limits [{lower}, {upper}]"
            )
        } else {
            write!(
                f,
                "{input} is at {value}, outside its limits [{lower}, {upper}]"
            )
        }
    }
}

impl core::error::Error for LimitViolation {}

impl LimitViolation {
    /// The same violation with its input renamed (the law knows an index;
    /// the tracker knows the joint or the leg).
    pub fn named(self, input: InputName) -> Self {
        Self { input, ..self }
    }
}

/// A non-finite entry of a computed next state is a divergence.
pub(crate) fn check_next(values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(CoreError::Diverged { index }),
        None => Ok(()),
    }
}
