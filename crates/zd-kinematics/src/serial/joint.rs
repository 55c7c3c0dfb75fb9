//! The joints of a chain: their kind, limits and the data precomputed for
//! the forward-kinematics loop (the general form, and the aligned form of a
//! joint whose motion is a column shuffle and one turn).

use nalgebra::{Isometry3, Matrix3, Vector3};

use crate::frame::Frame;

/// Kind of a movable joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis, with position limits.
    Revolute,
    /// Rotation about the axis without position limits.
    Continuous,
    /// Translation along the axis.
    Prismatic,
}

impl JointKind {
    /// The URDF type name.
    pub fn name(self) -> &'static str {
        match self {
            JointKind::Revolute => "revolute",
            JointKind::Continuous => "continuous",
            JointKind::Prismatic => "prismatic",
        }
    }
}

/// Limits of a joint, as far as the URDF gives them.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointLimits {
    /// Lower position limit (rad or m).
    pub lower: Option<f64>,
    /// Upper position limit.
    pub upper: Option<f64>,
    /// Velocity limit (rad/s or m/s).
    pub velocity: Option<f64>,
    /// Effort limit (N·m or N): the largest torque or force its actuator
    /// gives, as the URDF's `effort` (None where it is not positive).
    #[cfg_attr(feature = "serde", serde(default))]
    pub effort: Option<f64>,
}

impl JointLimits {
    /// Whether `q` lies within the position limits (true when there are none).
    pub fn contains(&self, q: f64) -> bool {
        self.lower.is_none_or(|l| q >= l) && self.upper.is_none_or(|u| q <= u)
    }

    /// `q` clamped into the position limits.
    pub fn clamp(&self, q: f64) -> f64 {
        let q = self.lower.map_or(q, |l| q.max(l));
        self.upper.map_or(q, |u| q.min(u))
    }

    /// `(lower, upper)`, with −∞ and +∞ where a limit is missing.
    pub fn bounds(&self) -> (f64, f64) {
        (
            self.lower.unwrap_or(f64::NEG_INFINITY),
            self.upper.unwrap_or(f64::INFINITY),
        )
    }

    /// The middle of the position limits, or 0 when either is missing.
    pub fn middle(&self) -> f64 {
        match (self.lower, self.upper) {
            (Some(l), Some(u)) => 0.5 * (l + u),
            _ => 0.0,
        }
    }
}

/// One movable joint on the chain.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainJoint {
    /// URDF joint name.
    pub name: String,
    /// Its kind.
    pub kind: JointKind,
    /// Unit axis in the joint frame.
    pub axis: Vector3<f64>,
    /// Transform from the previous movable joint's frame (or the base) to
    /// this joint's frame, fixed joints in between folded in.
    pub origin: Isometry3<f64>,
    /// Limits from the URDF.
    pub limits: JointLimits,
    /// Index of the actuated coordinate that drives this joint.
    pub coordinate: usize,
    /// `value = multiplier · q[coordinate] + offset` (1 and 0 unless mimic).
    pub multiplier: f64,
    /// See `multiplier`.
    pub offset: f64,
    /// The joint this one mimics, if any.
    pub mimics: Option<String>,
    // Precomputed for the loop: origin rotation R0, R0·K, R0·K², R0·axis.
    pub(crate) r0: Matrix3<f64>,
    pub(crate) p0: Vector3<f64>,
    pub(crate) r0k: Matrix3<f64>,
    pub(crate) r0kk: Matrix3<f64>,
    pub(crate) r0axis: Vector3<f64>,
    /// Set for a revolute joint whose origin rotation is a signed
    /// permutation and whose axis is a coordinate axis (URDFs from DH
    /// tables with twists of 0 and ±π/2, the Panda's): then the joint's
    /// motion is a column shuffle and one 2-D turn of two columns instead
    /// of two 3 × 3 products.
    pub(crate) aligned: Option<Aligned>,
}

/// The aligned form of a joint: `R0 = [σ₀e_{c₀} σ₁e_{c₁} σ₂e_{c₂}]`, axis
/// `σ·e_a`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Aligned {
    /// Column `k` of `r·R0` is `sign[k]` times column `source[k]` of `r`.
    source: [usize; 3],
    sign: [f64; 3],
    /// The axis index `a` (the motion mixes the two columns after it,
    /// cyclically) and its sign.
    axis: usize,
    axis_sign: f64,
}

/// Entries this close to 0 or ±1 count as exact (`cos(π/2)` is 6e-17).
const ALIGNED_TOLERANCE: f64 = 1e-15;

impl Aligned {
    /// The aligned form of a joint, if it has one.
    pub(super) fn detect(kind: JointKind, r0: &Matrix3<f64>, axis: &Vector3<f64>) -> Option<Self> {
        if kind == JointKind::Prismatic {
            return None;
        }
        // The index and sign of the one entry of `v` that is ±1, the others 0.
        let unit = |v: [f64; 3]| -> Option<(usize, f64)> {
            let mut found = None;
            for (i, x) in v.iter().enumerate() {
                if (x.abs() - 1.0).abs() <= ALIGNED_TOLERANCE {
                    if found.is_some() {
                        return None;
                    }
                    found = Some((i, x.signum()));
                } else if x.abs() > ALIGNED_TOLERANCE {
                    return None;
                }
            }
            found
        };
        let mut source = [0; 3];
        let mut sign = [0.0; 3];
        for k in 0..3 {
            let (i, sg) = unit([r0[(0, k)], r0[(1, k)], r0[(2, k)]])?;
            source[k] = i;
            sign[k] = sg;
        }
        let (a, axis_sign) = unit([axis.x, axis.y, axis.z])?;
        Some(Self {
            source,
            sign,
            axis: a,
            axis_sign,
        })
    }

    /// `r · R0 · Rot(axis, value)` from `r` and `(sin, cos)` of the value,
    /// and the world joint axis. The axis' column is unchanged by the turn;
    /// the columns are named by the axis, so that none is indexed at run
    /// time (an indexed column is a store and a reload on the chain's
    /// critical path).
    #[inline]
    pub(super) fn apply(&self, r: &Matrix3<f64>, s: f64, c: f64) -> (Matrix3<f64>, Vector3<f64>) {
        let col = |k: usize| {
            let src = self.source[k];
            Vector3::new(r[(0, src)], r[(1, src)], r[(2, src)]) * self.sign[k]
        };
        let (c0, c1, c2) = (col(0), col(1), col(2));
        let s = s * self.axis_sign;
        // e_i ↦ c e_i + s e_k, e_k ↦ −s e_i + c e_k for (i, a, k) cyclic.
        let turn = |ci: Vector3<f64>, ck: Vector3<f64>| (ci * c + ck * s, ck * c - ci * s);
        let (cols, axis) = match self.axis {
            0 => {
                let (n1, n2) = turn(c1, c2);
                ([c0, n1, n2], c0)
            }
            1 => {
                let (n2, n0) = turn(c2, c0);
                ([n0, c1, n2], c1)
            }
            _ => {
                let (n0, n1) = turn(c0, c1);
                ([n0, n1, c2], c2)
            }
        };
        (Matrix3::from_columns(&cols), axis * self.axis_sign)
    }
}

impl ChainJoint {
    /// A joint with precomputed loop data.
    pub(crate) fn new(
        name: String,
        kind: JointKind,
        axis: Vector3<f64>,
        origin: Frame,
        limits: JointLimits,
    ) -> Self {
        let k = axis.cross_matrix();
        Self {
            name,
            kind,
            axis,
            origin: origin.to_isometry(),
            limits,
            coordinate: 0,
            multiplier: 1.0,
            offset: 0.0,
            mimics: None,
            r0: origin.r,
            p0: origin.p,
            r0k: origin.r * k,
            r0kk: origin.r * k * k,
            r0axis: origin.r * axis,
            aligned: Aligned::detect(kind, &origin.r, &axis),
        }
    }
}
