//! The Stewart-platform tracker (docs/tracking.md): the input is the six leg lengths,
//! the actual pose is `FK(l)`, and `τ·l̇_k := J_IK(x_a,k)(τ·ẋ_d,k − h·e_k)`.

use zd_core::InputName;
use zd_kinematics::stewart::{FkOptions, PlatformPose, StewartData, StewartGeometry};
use zd_kinematics::Task;

use super::plant::{zd3, LawConfig, MapInfo, Measured, Plant, ZdTracker};
use super::{Algorithm, LimitPolicy, StepInfo};
use crate::error::Result;
use crate::path::PathSample;

/// Settings of a [`StewartTracker`]: the law's options ([`LawConfig`], its
/// limit policy for the legs, applied when the geometry has limits) and the
/// platform's own, its forward kinematics. The law's builder methods are
/// here too, forwarded.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default))]
pub struct StewartConfig {
    /// The law's options; its `limits` policy applies to the legs.
    #[cfg_attr(feature = "serde", serde(flatten))]
    pub law: LawConfig,
    /// Tolerance and cap of the forward kinematics that measures the pose.
    pub fk: FkOptions,
}

impl Default for StewartConfig {
    /// ZD-III at 1 kHz; the rest as [`StewartConfig::new`].
    fn default() -> Self {
        Self::new(Algorithm::Zd(zd3()), zd_core::DEFAULT_TAU)
    }
}

impl StewartConfig {
    /// The law of [`LawConfig::new`] at `tau` with the default gain,
    /// default FK options.
    pub fn new(algorithm: Algorithm, tau: f64) -> Self {
        Self {
            law: LawConfig::new(algorithm, tau, zd_core::DEFAULT_H),
            fk: FkOptions::default(),
        }
    }

    /// The law's part of these settings.
    pub fn law(&self) -> LawConfig {
        self.law.clone()
    }

    /// With this leg-limit policy (the law's `limits`).
    #[must_use]
    pub fn with_leg_limits(mut self, policy: LimitPolicy) -> Self {
        self.law.limits = policy;
        self
    }
}

super::plant::law_setters!(StewartConfig);

zd_core::with_setters!(StewartConfig {
    /// With these forward-kinematics options.
    with_fk: fk: FkOptions,
    /// With these law options.
    with_law: law: LawConfig,
});

/// A Stewart platform as a [`Plant`]: the input is the six leg lengths,
/// the measurement their forward kinematics warm-started at the last pose
/// (or a sensor's pose), the input map `τl̇ := J_IK u`.
#[derive(Clone, Debug)]
pub struct StewartPlatform {
    geometry: StewartGeometry,
    fk: FkOptions,
    data: StewartData,
    pose: PlatformPose,
}

impl StewartPlatform {
    /// The last measured pose.
    pub fn pose(&self) -> PlatformPose {
        self.pose
    }

    /// The geometry.
    pub fn geometry(&self) -> &StewartGeometry {
        &self.geometry
    }

    /// The pose of leg lengths `legs`, by forward kinematics warm-started
    /// at the last measured pose (which it does not change); the IK
    /// Jacobian at that pose is left in the workspace.
    fn pose_of(&mut self, legs: &[f64]) -> Result<PlatformPose> {
        let legs = as_legs(legs)?;
        let (pose, _) =
            self.geometry
                .forward_kinematics_with(&legs, &self.pose, &mut self.data, self.fk)?;
        Ok(pose)
    }
}

impl Plant for StewartPlatform {
    fn input_dim(&self) -> usize {
        6
    }
    fn task(&self) -> Task {
        Task::Pose
    }
    fn limits(&self) -> Vec<(f64, f64)> {
        let legs = self
            .geometry
            .leg_limits()
            .map_or((f64::NEG_INFINITY, f64::INFINITY), |l| (l.min, l.max));
        vec![legs; 6]
    }
    fn io_names(&self) -> (&'static str, &'static str) {
        ("legs", "legs_next")
    }
    fn measure(&mut self, legs: &[f64]) -> Result<Measured> {
        let pose = self.pose_of(legs)?;
        Ok(measured(&pose))
    }
    fn pose_at(&mut self, legs: &[f64]) -> Result<Measured> {
        self.measure(legs)
    }
    fn map(&mut self, u: &mut [f64], ldot: &mut [f64]) -> Result<MapInfo> {
        // τ·l̇_k := J_IK(x_a,k) u_k.
        let j = self.data.jacobian();
        for (r, ld) in ldot.iter_mut().enumerate() {
            *ld = (0..6).map(|c| j[(r, c)] * u[c]).sum();
        }
        Ok(MapInfo {
            damped: false,
            sigma_min: f64::INFINITY,
            objectives_capped: false,
        })
    }
    fn input(&self, index: usize) -> InputName {
        InputName::Leg(index + 1)
    }
    fn accept(&mut self, m: &Measured) {
        self.pose = PlatformPose {
            position: m.position,
            rotation: m.rotation,
        };
    }
}

fn measured(pose: &PlatformPose) -> Measured {
    Measured {
        position: pose.position,
        rotation: pose.rotation,
    }
}

/// A look-ahead tracker for a Stewart platform: from the desired pose at
/// `t_k` and the measured leg lengths `l_k` (the pose is their forward
/// kinematics, warm-started at the last pose, or given by a sensor) it
/// computes `l_{k+1}`. Nothing allocates after construction.
///
/// # Example
/// ```
/// use zd_control::path::{CylinderRose, DesiredPath};
/// use zd_control::{Algorithm, StewartConfig, StewartTracker};
/// use zd_kinematics::stewart::{PlatformPose, StewartGeometry};
/// let config = StewartConfig::new("ZD-III".parse::<Algorithm>().unwrap(), 0.01);
/// let mut t = StewartTracker::new(StewartGeometry::default(), config, PlatformPose::home()).unwrap();
/// let path = CylinderRose::example2();
/// let mut legs = t.legs_at(&PlatformPose::home()).unwrap();
/// let mut next = [0.0; 6];
/// for k in 0..2000 {
///     t.step(&path.sample(k as f64 * 0.01), &legs, &mut next).unwrap();
///     legs = next;
/// }
/// let err = (t.pose().position - path.sample(19.99).position).norm();
/// assert!(err < 1e-4);
/// ```
pub type StewartTracker = ZdTracker<StewartPlatform>;

impl ZdTracker<StewartPlatform> {
    /// A tracker whose first forward kinematics starts from `initial_pose`.
    ///
    /// # Errors
    /// As for serial trackers: a bad τ, a gain outside the formula's stable
    /// range, a 0-unstable formula without the opt-in; a non-finite pose;
    /// [`ControlError::NotARotation`](crate::ControlError::NotARotation)
    /// for a rotation that is not one.
    pub fn new(
        geometry: StewartGeometry,
        config: StewartConfig,
        initial_pose: PlatformPose,
    ) -> Result<Self> {
        super::check_rotation("initial pose rotation", &initial_pose.rotation)?;
        let plant = StewartPlatform {
            geometry,
            fk: config.fk,
            data: StewartData::default(),
            pose: initial_pose,
        };
        let tracker = Self::with_plant(plant, config.law)?;
        zd_core::check_input("initial pose position", initial_pose.position.as_slice(), 3)?;
        zd_core::check_input("initial pose rotation", initial_pose.rotation.as_slice(), 9)?;
        Ok(tracker)
    }

    /// The geometry.
    pub fn geometry(&self) -> &StewartGeometry {
        self.plant().geometry()
    }

    /// The options of its forward kinematics.
    pub fn fk_options(&self) -> FkOptions {
        self.plant().fk
    }

    /// The last measured pose.
    pub fn pose(&self) -> PlatformPose {
        self.plant().pose()
    }

    /// Leg lengths of a pose (closed-form IK).
    ///
    /// # Errors
    /// Kinematics errors for a bad pose;
    /// [`ControlError::NotARotation`](crate::ControlError::NotARotation) for
    /// a rotation that is not one.
    pub fn legs_at(&mut self, pose: &PlatformPose) -> Result<[f64; 6]> {
        super::check_rotation("pose rotation", &pose.rotation)?;
        let p = self.plant_mut();
        p.geometry.inverse_kinematics(pose, &mut p.data)?;
        Ok(*p.data.legs())
    }

    /// The pose of leg lengths `legs`, by forward kinematics warm-started at
    /// the last measured pose (which it does not change).
    ///
    /// # Errors
    /// [`zd_kinematics::KinematicsError::NotConverged`] (wrapped) and input errors.
    pub fn pose_of(&mut self, legs: &[f64]) -> Result<PlatformPose> {
        self.plant_mut().pose_of(legs)
    }

    /// One real-time update with the pose reported by a sensor.
    ///
    /// # Errors
    /// As [`ZdTracker::step`].
    pub fn step_with_pose(
        &mut self,
        desired: &PathSample,
        legs_k: &[f64],
        pose_k: &PlatformPose,
        legs_next: &mut [f64],
    ) -> Result<StepInfo> {
        self.check_io(legs_k, legs_next)?;
        let p = self.plant_mut();
        p.geometry.ik_jacobian(pose_k, &mut p.data)?;
        self.update_from(desired, [legs_k, legs_k], &measured(pose_k), legs_next)
    }
}

/// Six leg lengths as an array (the forward kinematics checks them finite).
fn as_legs(legs: &[f64]) -> Result<[f64; 6]> {
    zd_core::check_length("legs", legs, 6)?;
    let mut l = [0.0; 6];
    l.copy_from_slice(legs);
    Ok(l)
}
