//! The one error type of zd-kinematics.

/// Everything that can go wrong loading a chain or evaluating kinematics.
///
/// Each variant names what is wrong and where; no function of this crate
/// panics on user input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// A bad input (a wrong length, a non-finite value, a parameter out of
    /// its domain), in the workspace's shared words.
    #[error(transparent)]
    Input(#[from] zd_core::InputError),
    /// The file could not be read, or is larger than a URDF may be
    /// ([`zd_core::FileCap::URDF`]).
    #[error(transparent)]
    File(zd_core::FileError),
    /// The text is not valid URDF XML (message from the parser).
    #[error("invalid URDF: {message}")]
    Urdf {
        /// The parser's message, on one line.
        message: String,
    },
    /// The chain has no rigid-body dynamics: the URDF's `<inertial>`
    /// elements are missing (every link the joints move is massless) or one
    /// cannot be read; the message names the link.
    #[error("the rigid-body model needs the URDF's <inertial> elements: {message}")]
    NoInertia {
        /// What is missing or unreadable, naming the link(s).
        message: String,
    },
    /// A written geometry ([`crate::stewart::GeometrySpec`]) that is not one,
    /// with the key at fault.
    #[error("{key}: {reason}")]
    Geometry {
        /// The key, with the anchor's index (`base_anchors[2]`).
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A pose given with a number of values other than 3 or 6.
    #[error("needs [x, y, z] or [x, y, z, roll, pitch, yaw], got {found} values")]
    PoseValues {
        /// How many were given.
        found: usize,
    },
    /// An error about a URDF element, with the element's line.
    #[error("line {line}: {error}")]
    AtLine {
        /// 1-based line of the element in the URDF text.
        line: usize,
        /// The error.
        error: Box<KinematicsError>,
    },
    /// A joint value outside the joint's position limits.
    #[error(transparent)]
    Limit(zd_core::LimitViolation),
    /// Two links share a name.
    #[error("duplicate link name {name:?}")]
    DuplicateLink {
        /// The repeated name.
        name: String,
    },
    /// Two joints share a name.
    #[error("duplicate joint name {name:?}")]
    DuplicateJoint {
        /// The repeated name.
        name: String,
    },
    /// A joint refers to a link that does not exist.
    #[error("joint {joint:?} refers to missing {role} link {link:?}")]
    MissingLink {
        /// The joint.
        joint: String,
        /// `"parent"` or `"child"`.
        role: &'static str,
        /// The missing link's name.
        link: String,
    },
    /// A link is the child of more than one joint.
    #[error("link {link:?} is the child of more than one joint ({first:?} and {second:?})")]
    MultipleParents {
        /// The link.
        link: String,
        /// One parent joint.
        first: String,
        /// Another parent joint.
        second: String,
    },
    /// The joints form a cycle.
    #[error("the kinematic tree has a cycle through link {link:?}")]
    Cycle {
        /// A link on the cycle.
        link: String,
    },
    /// No link is without a parent, or several are and no base was chosen.
    #[error("cannot choose the base link: root links are [{}]; name the base link", roots.join(", "))]
    AmbiguousRoot {
        /// The parentless links.
        roots: Vec<String>,
    },
    /// A base or tip link name that is not in the URDF.
    #[error("no link named {name:?} in the URDF")]
    UnknownLink {
        /// The name asked for.
        name: String,
    },
    /// Several leaves below the base and no tip was chosen.
    #[error("cannot choose the tip link: leaves below {base:?} are [{}]; name the tip link", candidates.join(", "))]
    AmbiguousTip {
        /// The base link.
        base: String,
        /// The leaf links below it.
        candidates: Vec<String>,
    },
    /// The tip is not a descendant of the base.
    #[error("tip link {tip:?} is not below base link {base:?}")]
    TipNotBelowBase {
        /// Base link.
        base: String,
        /// Tip link.
        tip: String,
    },
    /// A movable joint with a zero axis.
    #[error("joint {joint:?} is movable but its axis is zero")]
    ZeroAxis {
        /// The joint.
        joint: String,
    },
    /// A NaN or infinite number in the URDF.
    #[error("joint {joint:?}: {field} is not finite")]
    NonFiniteValue {
        /// The joint.
        joint: String,
        /// Which attribute (`origin xyz`, `axis`, `limit lower`, …).
        field: &'static str,
    },
    /// A joint type the chain cannot contain.
    #[error("joint {joint:?} of type {kind} cannot be part of a serial chain (supported: revolute, continuous, prismatic, fixed)")]
    UnsupportedJoint {
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A mimic relation that cannot be supported.
    #[error("mimic joint {joint:?}: {reason}")]
    UnsupportedMimic {
        /// The mimicking joint.
        joint: String,
        /// Why it is not supported.
        reason: String,
    },
    /// Joint limits with `lower > upper`.
    #[error("joint {joint:?}: lower limit {lower} exceeds upper limit {upper}")]
    InvalidLimits {
        /// The joint.
        joint: String,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// Stewart forward kinematics did not reach its tolerance.
    #[error("forward kinematics did not converge: residual {residual:.3e} m after {iterations} iterations (unreachable leg lengths or a singular pose)")]
    NotConverged {
        /// Iterations made.
        iterations: usize,
        /// Largest leg residual at the last iterate (m).
        residual: f64,
    },
}

impl KinematicsError {
    /// The error without the line it was found at (for matching on the
    /// variant): [`KinematicsError::AtLine`] unwrapped, anything else as is.
    pub fn without_line(self) -> KinematicsError {
        match self {
            KinematicsError::AtLine { error, .. } => error.without_line(),
            other => other,
        }
    }
}

/// Shorthand for `Result<T, KinematicsError>`.
pub type Result<T> = std::result::Result<T, KinematicsError>;
