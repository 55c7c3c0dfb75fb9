//! The planar fast path: a chain whose joints all turn about the base z axis
//! (every fixed rotation a turn about z, every joint revolute about ±z).
//!
//! Then every frame's rotation is `Rz(φ)` with `φ` a sum of angles, so the
//! forward kinematics needs one `sincos` and a 2-D rotation per joint instead
//! of 3 × 3 products, and the Jacobian's last four rows are constant. The
//! results are those of the general loop up to rounding (tested on every
//! shipped planar chain and on seeded random ones).

use nalgebra::{Matrix3, Vector3};

use super::joint::{ChainJoint, JointKind};
use super::ChainData;
use crate::frame::Frame;

/// What the fast path needs of one joint.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PlanarJoint {
    /// `(cos α, sin α)` of the fixed origin rotation (a turn about z by α).
    origin: (f64, f64),
    /// `+1` or `−1`: the joint axis is `σ·z`.
    sigma: f64,
}

/// How far from an exact turn about z a rotation may be (entries of `R`)
/// and still take the fast path: below the rounding of the general loop.
const TOLERANCE: f64 = 1e-14;

/// The fast-path data of a chain, or `None` when some joint is not a turn
/// about the base z axis.
pub(crate) fn planar_joints(joints: &[ChainJoint]) -> Option<Vec<PlanarJoint>> {
    joints
        .iter()
        .map(|j| {
            if !matches!(j.kind, JointKind::Revolute | JointKind::Continuous) {
                return None;
            }
            let r = &j.r0;
            let off_plane = [r[(0, 2)], r[(1, 2)], r[(2, 0)], r[(2, 1)], r[(2, 2)] - 1.0];
            let axis_off = [j.axis.x, j.axis.y, j.axis.z.abs() - 1.0];
            if off_plane
                .iter()
                .chain(&axis_off)
                .any(|v| v.abs() > TOLERANCE)
            {
                return None;
            }
            // A turn about z by α: the first column is (cos α, sin α, 0).
            Some(PlanarJoint {
                origin: (r[(0, 0)], r[(1, 0)]),
                sigma: j.axis.z.signum(),
            })
        })
        .collect()
}

/// `Rz(φ)` from `(sin φ, cos φ)`.
#[inline]
fn rz(s: f64, c: f64) -> Matrix3<f64> {
    Matrix3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// Forward kinematics of a planar chain into `data` (frames, axes, tip),
/// `q` already checked. With `jacobian`, also the 6 × n Jacobian.
pub(crate) fn forward(
    joints: &[ChainJoint],
    planar: &[PlanarJoint],
    tip_and_tool: &Frame,
    data: &mut ChainData,
    q: &[f64],
    n: usize,
    jacobian: bool,
) {
    // (c, s) = (cos φ, sin φ) of the frame so far, composed turn by turn:
    // the joint values themselves are small angles, where sincos needs no
    // argument reduction, unlike their running sum.
    let (mut s, mut c) = (0.0f64, 1.0f64);
    let (mut x, mut y, mut z) = (0.0f64, 0.0f64, 0.0f64);
    let slots = data.frames.iter_mut().zip(data.axes.iter_mut());
    for ((joint, pj), (frame, axis)) in joints.iter().zip(planar).zip(slots) {
        let p0 = &joint.p0;
        x += c * p0.x - s * p0.y;
        y += s * p0.x + c * p0.y;
        z += p0.z;
        let value = joint.multiplier * q[joint.coordinate] + joint.offset;
        let (sq, cq) = libm::sincos(pj.sigma * value);
        let (ca, sa) = pj.origin;
        // Rz(φ)·Rz(α)·Rz(σ·value).
        let (ct, st) = (ca * cq - sa * sq, sa * cq + ca * sq);
        (c, s) = (c * ct - s * st, s * ct + c * st);
        *frame = Frame {
            r: rz(s, c),
            p: Vector3::new(x, y, z),
        };
        *axis = Vector3::new(0.0, 0.0, pj.sigma);
    }
    let t = &tip_and_tool.p;
    let tip = Vector3::new(x + c * t.x - s * t.y, y + s * t.x + c * t.y, z + t.z);
    data.tip = Frame {
        r: rz(s, c) * tip_and_tool.r,
        p: tip,
    };
    data.has_kinematics = true;
    if !jacobian {
        return;
    }
    data.jacobian.iter_mut().for_each(|v| *v = 0.0);
    let (vx, rest) = data.jacobian.split_at_mut(n);
    let (vy, rest) = rest.split_at_mut(n);
    let wz = &mut rest[3 * n..4 * n];
    for ((joint, pj), frame) in joints.iter().zip(planar).zip(&data.frames) {
        let col = joint.coordinate;
        let m = joint.multiplier * pj.sigma;
        // σz × (tip − p_j) = σ(−(y_t − y_j), x_t − x_j, 0); ω = σz.
        vx[col] -= m * (tip.y - frame.p.y);
        vy[col] += m * (tip.x - frame.p.x);
        wz[col] += m;
    }
}
