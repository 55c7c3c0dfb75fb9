//! The immutable chain model.

use nalgebra::{Isometry3, Matrix3, Vector3};

use super::joint::{ChainJoint, JointKind, JointLimits};
use super::planar::{self, PlanarJoint};
use super::ChainData;
use crate::error::{KinematicsError, Result};
use crate::frame::Frame;

/// A link on the chain, placed relative to the movable joint before it.
#[derive(Clone, Debug, PartialEq)]
pub struct ChainLink {
    /// URDF link name.
    pub name: String,
    /// Index of the movable joint whose frame it is fixed to (`None`: the base).
    pub after_joint: Option<usize>,
    /// Fixed transform from that joint's frame (after its motion) to the link.
    pub offset: Isometry3<f64>,
    pub(crate) frame: Frame,
}

/// An immutable serial chain: base link to tip link, movable joints in
/// order, fixed joints folded into constant transforms.
///
/// Algorithms take `&self` and write into a [`ChainData`] made by
/// [`SerialChain::data`]; after that, nothing allocates.
#[derive(Clone, Debug, PartialEq)]
pub struct SerialChain {
    pub(crate) name: String,
    pub(crate) base: String,
    pub(crate) tip: String,
    pub(crate) joints: Vec<ChainJoint>,
    pub(crate) links: Vec<ChainLink>,
    pub(crate) tip_offset: Frame,
    pub(crate) tool: Frame,
    pub(crate) tip_and_tool: Frame,
    pub(crate) actuated: Vec<usize>,
    /// Set when every joint turns about the base z axis (the fast path).
    pub(crate) planar: Option<Vec<PlanarJoint>>,
    /// What loading noticed and tolerated (a mimic of a joint off the chain).
    pub(crate) warnings: Vec<String>,
    /// The body each movable joint carries (zero without inertials).
    pub(crate) bodies: Vec<super::BodyInertia>,
    /// Why the chain has no dynamics, when it has none.
    pub(crate) inertia_error: Option<String>,
}

impl SerialChain {
    /// The planar arm of the paper's Example 1 in code: revolute joints about z, link
    /// `i` of length `lengths[i]` along its x axis, base at the origin; the
    /// tip is at the end of the last link.
    ///
    /// # Errors
    /// [`zd_core::InputError::InvalidParameter`] for no links or a non-finite or
    /// negative length.
    pub fn planar(lengths: &[f64]) -> Result<Self> {
        if lengths.is_empty() {
            return Err(KinematicsError::Input(
                zd_core::InputError::InvalidParameter {
                    what: "number of links",
                    value: 0.0,
                    reason: "a planar arm needs at least one link",
                },
            ));
        }
        if let Some(&l) = lengths.iter().find(|l| !l.is_finite() || **l < 0.0) {
            return Err(KinematicsError::Input(
                zd_core::InputError::InvalidParameter {
                    what: "link length",
                    value: l,
                    reason: "lengths must be finite and non-negative",
                },
            ));
        }
        let mut joints = Vec::new();
        let mut links = vec![ChainLink {
            name: "base".into(),
            after_joint: None,
            offset: Isometry3::identity(),
            frame: Frame::identity(),
        }];
        for i in 0..lengths.len() {
            let x = if i == 0 { 0.0 } else { lengths[i - 1] };
            let origin = Frame::from_xyz_rpy([x, 0.0, 0.0], [0.0; 3]);
            let mut j = ChainJoint::new(
                format!("joint{}", i + 1),
                JointKind::Continuous,
                Vector3::z(),
                origin,
                JointLimits::default(),
            );
            j.coordinate = i;
            joints.push(j);
            links.push(ChainLink {
                name: format!("link{}", i + 1),
                after_joint: Some(i),
                offset: Isometry3::identity(),
                frame: Frame::identity(),
            });
        }
        let tip_offset = Frame::from_xyz_rpy([lengths[lengths.len() - 1], 0.0, 0.0], [0.0; 3]);
        links.push(ChainLink {
            name: "tip".into(),
            after_joint: Some(lengths.len() - 1),
            offset: tip_offset.to_isometry(),
            frame: tip_offset,
        });
        Ok(Self {
            name: format!("planar{}", lengths.len()),
            base: "base".into(),
            tip: "tip".into(),
            actuated: (0..lengths.len()).collect(),
            joints,
            links,
            tip_offset,
            tool: Frame::identity(),
            tip_and_tool: tip_offset,
            planar: None,
            warnings: Vec::new(),
            bodies: vec![super::BodyInertia::default(); lengths.len()],
            inertia_error: Some("the planar arm built in code has no inertials".into()),
        }
        .with_fast_paths())
    }

    /// Detects the chains a specialised loop serves (planar ones).
    pub(crate) fn with_fast_paths(mut self) -> Self {
        self.planar = planar::planar_joints(&self.joints);
        self
    }

    /// The chain's length scale `L` (m): the distances between consecutive
    /// movable joints, the tip and the tool, summed; prismatic joints add
    /// their stroke where both limits are given. A Jacobian's position rows
    /// divided by `L` are unit-free, so a singularity test on them holds
    /// for a chain of any size. 1 for a chain without length (all joints at
    /// one point).
    pub fn length_scale(&self) -> f64 {
        let offsets: f64 = self.joints.iter().skip(1).map(|j| j.p0.norm()).sum::<f64>()
            + self.tip_and_tool.p.norm();
        let strokes: f64 = self
            .joints
            .iter()
            .filter(|j| j.kind == JointKind::Prismatic)
            .filter_map(|j| Some(j.limits.upper? - j.limits.lower?))
            .sum();
        let l = offsets + strokes;
        if l.is_finite() && l > 1e-12 {
            l
        } else {
            1.0
        }
    }

    /// Whether every joint turns about the base z axis, so forward
    /// kinematics and the Jacobian take the planar fast path (one `sincos`
    /// and a 2-D rotation per joint; same results up to rounding).
    pub fn is_planar(&self) -> bool {
        self.planar.is_some()
    }

    /// The same chain with a fixed tool transform after the tip link.
    ///
    /// # Errors
    /// [`zd_core::InputError::NotFinite`] for a non-finite tool transform.
    pub fn with_tool(mut self, tool: Isometry3<f64>) -> Result<Self> {
        let t = tool.translation.vector;
        let q = tool.rotation.coords;
        zd_core::check_input("tool offset", &[t.x, t.y, t.z, q.x, q.y, q.z, q.w], 7)?;
        self.tool = Frame::from_isometry(&tool);
        self.tip_and_tool = self.tip_offset.compose(&self.tool);
        Ok(self)
    }

    /// A fresh workspace for this chain (the only allocation).
    pub fn data(&self) -> ChainData {
        ChainData::new(self)
    }

    /// Robot name from the URDF.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Base link name.
    pub fn base_link(&self) -> &str {
        &self.base
    }

    /// Tip link name.
    pub fn tip_link(&self) -> &str {
        &self.tip
    }

    /// Number of actuated coordinates `n` (the length of `q`).
    pub fn dof(&self) -> usize {
        self.actuated.len()
    }

    /// All movable joints on the chain in order (mimic joints included).
    pub fn joints(&self) -> &[ChainJoint] {
        &self.joints
    }

    /// The actuated joints, in `q` order.
    pub fn actuated_joints(&self) -> impl Iterator<Item = &ChainJoint> {
        self.actuated.iter().map(|&i| &self.joints[i])
    }

    /// Names of the actuated joints in `q` order.
    pub fn joint_names(&self) -> Vec<&str> {
        self.actuated_joints().map(|j| j.name.as_str()).collect()
    }

    /// Limits of the actuated joints in `q` order.
    pub fn joint_limits(&self) -> Vec<JointLimits> {
        self.actuated_joints().map(|j| j.limits).collect()
    }

    /// The middle of every actuated joint's limits (0 where a limit is
    /// missing): the default start configuration.
    pub fn middle_configuration(&self) -> Vec<f64> {
        self.actuated_joints().map(|j| j.limits.middle()).collect()
    }

    /// Checks that `q` lies within every actuated joint's position limits.
    ///
    /// # Errors
    /// [`KinematicsError::Limit`] naming the first joint outside,
    /// its value and its limits.
    pub fn check_limits(&self, q: &[f64]) -> Result<()> {
        for (j, &v) in self.actuated_joints().zip(q) {
            if !j.limits.contains(v) {
                return Err(KinematicsError::Limit(zd_core::LimitViolation {
                    input: zd_core::InputName::Joint(j.name.clone()),
                    value: v,
                    lower: j.limits.lower.unwrap_or(f64::NEG_INFINITY),
                    upper: j.limits.upper.unwrap_or(f64::INFINITY),
                    commanded: false,
                }));
            }
        }
        Ok(())
    }

    /// What loading noticed and tolerated, one sentence each (a joint that
    /// mimics a joint off the chain is loaded as an independent joint).
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// Every link on the chain from base to tip.
    pub fn links(&self) -> &[ChainLink] {
        &self.links
    }

    /// The tool transform after the tip link.
    pub fn tool(&self) -> Isometry3<f64> {
        self.tool.to_isometry()
    }

    /// Runs the planar fast path (with the Jacobian if asked) when the chain
    /// takes it, `q` and `data` already checked; false otherwise.
    fn planar_fast_path(&self, data: &mut ChainData, q: &[f64], jacobian: bool) -> bool {
        let Some(pl) = &self.planar else {
            return false;
        };
        let n = self.dof();
        planar::forward(&self.joints, pl, &self.tip_and_tool, data, q, n, jacobian);
        true
    }

    /// Forward kinematics: every joint frame and the tip, into `data`.
    ///
    /// # Errors
    /// [`zd_core::InputError::DimensionMismatch`] or [`zd_core::InputError::NotFinite`] for `q`.
    pub fn forward_kinematics(&self, data: &mut ChainData, q: &[f64]) -> Result<()> {
        zd_core::check_input("q", q, self.dof())?;
        data.check_shape(self)?;
        if self.planar_fast_path(data, q, false) {
            return Ok(());
        }
        let mut r = Matrix3::identity();
        let mut p = Vector3::zeros();
        let slots = data.frames.iter_mut().zip(data.axes.iter_mut());
        for (joint, (slot, axis_slot)) in self.joints.iter().zip(slots) {
            let value = joint.multiplier * q[joint.coordinate] + joint.offset;
            p += r * joint.p0;
            match joint.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    let (s, c) = libm::sincos(value);
                    if let Some(aligned) = &joint.aligned {
                        (r, *axis_slot) = aligned.apply(&r, s, c);
                    } else {
                        let m = joint.r0 + joint.r0k * s + joint.r0kk * (1.0 - c);
                        *axis_slot = r * joint.r0axis;
                        r *= m;
                    }
                }
                JointKind::Prismatic => {
                    let axis = r * joint.r0axis;
                    *axis_slot = axis;
                    p += axis * value;
                    r *= joint.r0;
                }
            }
            *slot = Frame { r, p };
        }
        let tip = Frame { r, p }.compose(&self.tip_and_tool);
        data.tip = tip;
        data.has_kinematics = true;
        Ok(())
    }

    /// Forward kinematics and the 6 × n geometric Jacobian of the tip
    /// (base frame, at the tip's origin, linear rows first), into `data`.
    ///
    /// # Errors
    /// As [`SerialChain::forward_kinematics`].
    pub fn compute_jacobian(&self, data: &mut ChainData, q: &[f64]) -> Result<()> {
        if self.is_planar() {
            zd_core::check_input("q", q, self.dof())?;
            data.check_shape(self)?;
            self.planar_fast_path(data, q, true);
            return Ok(());
        }
        self.forward_kinematics(data, q)?;
        let n = self.dof();
        if n == 0 {
            return Ok(());
        }
        data.jacobian.iter_mut().for_each(|v| *v = 0.0);
        let tip = data.tip.p;
        // Six row slices, so the column writes need one index check each.
        let mut rows = data.jacobian.chunks_exact_mut(n);
        let mut row = || rows.next().unwrap_or_default();
        let [vx, vy, vz, wx, wy, wz] = [row(), row(), row(), row(), row(), row()];
        let joints = self.joints.iter().zip(&data.axes).zip(&data.frames);
        for ((joint, z), frame) in joints {
            let (col, m) = (joint.coordinate, joint.multiplier);
            let (lin, ang) = match joint.kind {
                JointKind::Revolute | JointKind::Continuous => (z.cross(&(tip - frame.p)), *z),
                JointKind::Prismatic => (*z, Vector3::zeros()),
            };
            vx[col] += m * lin.x;
            vy[col] += m * lin.y;
            vz[col] += m * lin.z;
            wx[col] += m * ang.x;
            wy[col] += m * ang.y;
            wz[col] += m * ang.z;
        }
        Ok(())
    }
}
