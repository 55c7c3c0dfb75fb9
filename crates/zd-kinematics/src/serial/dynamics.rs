//! Rigid-body dynamics of a chain from the URDF's inertials
//! (docs/real-plants.md, "The arm's own dynamics"): the joint-space mass
//! matrix by the composite-rigid-body algorithm and the bias forces
//! (Coriolis, centrifugal, gravity) by recursive Newton–Euler, both in the
//! base frame with spatial vectors `[ω; v_O]` about the base origin
//! (Featherstone, *Rigid Body Dynamics Algorithms*, 2008, ch. 6 and 5).
//!
//! Each movable joint carries one body: every link fixed to its frame up
//! to the next movable joint, and every link off the chain hanging from
//! those (a gripper's fingers), with the joints off the chain held at 0.
//! A link whose `<inertial>` has zero mass carries nothing (its rotational
//! inertia, without mass, is not one that matter can have).

use nalgebra::{Matrix3, Matrix6, Vector3, Vector6};

use super::joint::JointKind;
use super::{ChainData, SerialChain};
use crate::error::{KinematicsError, Result};

/// Standard gravity in the base frame, `(0, 0, −9.80665)` m/s².
pub const STANDARD_GRAVITY: Vector3<f64> = Vector3::new(0.0, 0.0, -9.80665);

/// The mass of one body, in the frame of its joint (after the joint's
/// motion): additive, so lumped links are sums.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct BodyInertia {
    /// Mass (kg).
    pub mass: f64,
    /// First moment `m·c`, `c` the centre of mass (kg·m).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia about the frame's origin (kg·m²).
    pub inertia: Matrix3<f64>,
}

impl BodyInertia {
    /// A rigid part of `mass` with its centre at `com` and rotational
    /// inertia `about_com` about it (both in this frame).
    pub fn from_com(mass: f64, com: Vector3<f64>, about_com: Matrix3<f64>) -> Self {
        Self {
            mass,
            first_moment: mass * com,
            inertia: about_com
                + mass * (Matrix3::identity() * com.norm_squared() - com * com.transpose()),
        }
    }

    /// The sum of two bodies in one frame.
    pub fn plus(&self, other: &Self) -> Self {
        Self {
            mass: self.mass + other.mass,
            first_moment: self.first_moment + other.first_moment,
            inertia: self.inertia + other.inertia,
        }
    }

    /// The same body seen from a frame in which this one has rotation `r`
    /// and origin `p`.
    pub fn moved(&self, r: &Matrix3<f64>, p: &Vector3<f64>) -> Self {
        let h = r * self.first_moment;
        let m = self.mass;
        let e = Matrix3::identity();
        Self {
            mass: m,
            first_moment: m * p + h,
            inertia: r * self.inertia * r.transpose()
                + m * (e * p.norm_squared() - p * p.transpose())
                + e * (2.0 * p.dot(&h))
                - p * h.transpose()
                - h * p.transpose(),
        }
    }

    /// The 6 × 6 spatial inertia about this frame's origin, on `[ω; v]`.
    fn spatial(&self) -> Matrix6<f64> {
        let hx = self.first_moment.cross_matrix();
        let mut s = Matrix6::zeros();
        s.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.inertia);
        s.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        s.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        s.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        s
    }
}

/// What the dynamics write per movable joint (in [`ChainData`]).
#[derive(Clone, Debug, Default)]
pub(crate) struct DynamicsScratch {
    /// Motion subspace `S_j` in the base frame.
    motion: Vec<Vector6<f64>>,
    /// Spatial inertias, then their composites.
    inertia: Vec<Matrix6<f64>>,
    /// The force of each body.
    force: Vec<Vector6<f64>>,
}

impl DynamicsScratch {
    pub(crate) fn new(joints: usize) -> Self {
        Self {
            motion: vec![Vector6::zeros(); joints],
            inertia: vec![Matrix6::zeros(); joints],
            force: vec![Vector6::zeros(); joints],
        }
    }
}

/// `V ×ₘ m`: the motion cross product.
fn cross_motion(v: &Vector6<f64>, m: &Vector6<f64>) -> Vector6<f64> {
    let (w, u) = (v.fixed_rows::<3>(0), v.fixed_rows::<3>(3));
    let (mw, mu) = (m.fixed_rows::<3>(0), m.fixed_rows::<3>(3));
    let top = w.cross(&mw);
    let bottom = w.cross(&mu) + u.cross(&mw);
    Vector6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z)
}

/// `V ×_f f`: the force cross product.
fn cross_force(v: &Vector6<f64>, f: &Vector6<f64>) -> Vector6<f64> {
    let (w, u) = (v.fixed_rows::<3>(0), v.fixed_rows::<3>(3));
    let (n, lin) = (f.fixed_rows::<3>(0), f.fixed_rows::<3>(3));
    let top = w.cross(&n) + u.cross(&lin);
    let bottom = w.cross(&lin);
    Vector6::new(top.x, top.y, top.z, bottom.x, bottom.y, bottom.z)
}

impl SerialChain {
    /// Whether the chain has the inertials its dynamics need (every URDF
    /// link it lumps had a readable `<inertial>`, or none at all).
    ///
    /// # Errors
    /// [`KinematicsError::NoInertia`] naming the link whose inertial could
    /// not be read, or the links when none has mass.
    pub fn check_inertia(&self) -> Result<()> {
        match &self.inertia_error {
            Some(message) => Err(KinematicsError::NoInertia {
                message: message.clone(),
            }),
            None => Ok(()),
        }
    }

    /// The body each movable joint carries, in its frame.
    pub fn bodies(&self) -> &[BodyInertia] {
        &self.bodies
    }

    /// Places the motion subspaces and the bodies' spatial inertias at
    /// `q` (forward kinematics into `data`).
    fn place_bodies(&self, data: &mut ChainData, q: &[f64]) -> Result<()> {
        self.check_inertia()?;
        self.forward_kinematics(data, q)?;
        self.place(data);
        Ok(())
    }

    /// Places the bodies at the frames `data` holds.
    fn place(&self, data: &mut ChainData) {
        let scratch = &mut data.dynamics;
        let placed = self.joints.iter().zip(&data.frames).zip(&data.axes);
        for (j, ((joint, frame), z)) in placed.enumerate() {
            scratch.motion[j] = match joint.kind {
                JointKind::Revolute | JointKind::Continuous => {
                    let v = frame.p.cross(z);
                    Vector6::new(z.x, z.y, z.z, v.x, v.y, v.z)
                }
                JointKind::Prismatic => Vector6::new(0.0, 0.0, 0.0, z.x, z.y, z.z),
            };
            scratch.inertia[j] = self.bodies[j].moved(&frame.r, &frame.p).spatial();
        }
    }

    /// The joint-space mass matrix `M(q)` (n × n over the actuated
    /// coordinates, row-major into `out`), by the composite-rigid-body
    /// algorithm.
    ///
    /// # Errors
    /// As [`SerialChain::forward_kinematics`]; a wrong `out` length;
    /// [`SerialChain::check_inertia`]'s error.
    pub fn mass_matrix(&self, data: &mut ChainData, q: &[f64], out: &mut [f64]) -> Result<()> {
        zd_core::check_length("mass matrix", out, self.dof() * self.dof())?;
        self.place_bodies(data, q)?;
        self.composite_mass(data, out);
        Ok(())
    }

    /// The bias forces `b(q, v) = C(q, v)·v + g(q)` (n, into `out`): the
    /// joint forces that hold the arm at zero acceleration under `gravity`
    /// (base frame, e.g. [`STANDARD_GRAVITY`]), by recursive Newton–Euler.
    ///
    /// # Errors
    /// As [`SerialChain::mass_matrix`]; a `v` of the wrong length or not finite.
    pub fn bias_forces(
        &self,
        data: &mut ChainData,
        q: &[f64],
        v: &[f64],
        gravity: &Vector3<f64>,
        out: &mut [f64],
    ) -> Result<()> {
        zd_core::check_input("v", v, self.dof())?;
        zd_core::check_length("bias forces", out, self.dof())?;
        self.place_bodies(data, q)?;
        self.newton_euler(data, v, gravity, out);
        Ok(())
    }

    /// Both [`SerialChain::mass_matrix`] and [`SerialChain::bias_forces`]
    /// at the configuration of the last forward kinematics into `data`
    /// ([`SerialChain::forward_kinematics`] or
    /// [`SerialChain::compute_jacobian`]): a loop that has just measured
    /// the arm pays for no second forward kinematics.
    ///
    /// # Errors
    /// As those two; [`zd_core::InputError::InvalidParameter`] for `data`
    /// without a forward kinematics yet.
    pub fn dynamics(
        &self,
        data: &mut ChainData,
        v: &[f64],
        gravity: &Vector3<f64>,
        mass: &mut [f64],
        bias: &mut [f64],
    ) -> Result<()> {
        let n = self.dof();
        zd_core::check_input("v", v, n)?;
        zd_core::check_length("mass matrix", mass, n * n)?;
        zd_core::check_length("bias forces", bias, n)?;
        self.check_inertia()?;
        data.check_shape(self)?;
        if !data.has_kinematics {
            return Err(KinematicsError::Input(
                zd_core::InputError::InvalidParameter {
                    what: "chain data",
                    value: 0.0,
                    reason: "no forward kinematics yet: the dynamics read its frames",
                },
            ));
        }
        self.place(data);
        self.newton_euler(data, v, gravity, bias);
        self.composite_mass(data, mass);
        Ok(())
    }

    /// CRBA over placed bodies (their inertias become the composites; the
    /// forces `F_j = I^c_j S_j` go in the force scratch).
    fn composite_mass(&self, data: &mut ChainData, out: &mut [f64]) {
        let n = self.dof();
        let s = &mut data.dynamics;
        for j in (0..self.joints.len().saturating_sub(1)).rev() {
            let child = s.inertia[j + 1];
            s.inertia[j] += child;
        }
        for ((f, i), m) in s.force.iter_mut().zip(&s.inertia).zip(&s.motion) {
            *f = i * m;
        }
        out.iter_mut().for_each(|v| *v = 0.0);
        for (i, ji) in self.joints.iter().enumerate() {
            for (j, jj) in self.joints.iter().enumerate().skip(i) {
                let mij = s.motion[i].dot(&s.force[j]) * ji.multiplier * jj.multiplier;
                out[ji.coordinate * n + jj.coordinate] += mij;
                if i != j {
                    out[jj.coordinate * n + ji.coordinate] += mij;
                }
            }
        }
    }

    /// RNEA over placed bodies at zero acceleration.
    fn newton_euler(
        &self,
        data: &mut ChainData,
        v: &[f64],
        gravity: &Vector3<f64>,
        out: &mut [f64],
    ) {
        let s = &mut data.dynamics;
        let mut vel = Vector6::zeros();
        let mut acc = Vector6::new(0.0, 0.0, 0.0, -gravity.x, -gravity.y, -gravity.z);
        for (j, joint) in self.joints.iter().enumerate() {
            let rate = joint.multiplier * v[joint.coordinate];
            vel += s.motion[j] * rate;
            acc += cross_motion(&vel, &s.motion[j]) * rate;
            let i = &s.inertia[j];
            s.force[j] = i * acc + cross_force(&vel, &(i * vel));
        }
        out.iter_mut().for_each(|x| *x = 0.0);
        let mut total = Vector6::zeros();
        for (j, joint) in self.joints.iter().enumerate().rev() {
            total += s.force[j];
            out[joint.coordinate] += joint.multiplier * s.motion[j].dot(&total);
        }
    }
}
