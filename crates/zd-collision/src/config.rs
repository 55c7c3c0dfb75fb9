//! The settings of the collision constraints and the obstacles, in the
//! words of the scenario file's `[collision]` and `[[obstacles]]`
//! (docs/collision.md, docs/scenario.md).

use std::path::PathBuf;

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use crate::error::{bad, CollisionError, Result};
use crate::geometry::Geometry;

/// How the step keeps the arm's shapes apart (docs/collision.md, "The
/// constraint"): inside the influence distance `d_influence` each pair's
/// approach per step is bounded by the velocity damper
/// `Δd ≥ −min(1, ξτ/(d_i − d_s))·(d − d_s)`, so the distance never falls
/// below `d_safe` in the step's linear model.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct CollisionConfig {
    /// Self-collision pairs of the chain (all but adjacent links, links
    /// moved by the same joint, and the SRDF's disabled pairs).
    #[cfg_attr(feature = "serde", serde(rename = "self"))]
    pub self_collision: bool,
    /// The distance never to come closer than (m).
    pub d_safe: f64,
    /// The distance where a pair starts to count (m, > `d_safe`).
    pub d_influence: f64,
    /// ξ: the fastest approach speed allowed at the influence distance
    /// (m/s); it falls linearly to 0 at `d_safe`.
    pub approach_speed: f64,
    /// An SRDF whose `<disable_collisions>` pairs are left out.
    pub srdf: Option<PathBuf>,
    /// Folders where `package://` mesh names are looked up (also the
    /// environment variable `ZD_PACKAGE_PATH`).
    pub package_path: Vec<PathBuf>,
}

impl Default for CollisionConfig {
    fn default() -> Self {
        Self {
            self_collision: true,
            d_safe: 0.005,
            d_influence: 0.05,
            approach_speed: 0.5,
            srdf: None,
            package_path: Vec::new(),
        }
    }
}

impl CollisionConfig {
    /// Checks the distances and the speed.
    ///
    /// # Errors
    /// [`zd_core::InputError::InvalidParameter`] naming the setting.
    pub fn check(&self) -> Result<()> {
        if !(self.d_safe.is_finite() && self.d_safe >= 0.0) {
            return Err(bad(
                "collision.d_safe",
                self.d_safe,
                "must be finite and ≥ 0 (m)",
            ));
        }
        if !(self.d_influence.is_finite() && self.d_influence > self.d_safe) {
            return Err(bad(
                "collision.d_influence",
                self.d_influence,
                "must be finite and greater than d_safe (m)",
            ));
        }
        if !(self.approach_speed.is_finite() && self.approach_speed > 0.0) {
            return Err(bad(
                "collision.approach_speed",
                self.approach_speed,
                "must be finite and positive (m/s)",
            ));
        }
        Ok(())
    }

    /// The share of `d − d_safe` a pair may close in one step of `tau`.
    pub fn step_share(&self, tau: f64) -> f64 {
        (self.approach_speed * tau / (self.d_influence - self.d_safe)).min(1.0)
    }
}

/// An obstacle: a shape at a pose in the base frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    /// Its name, in reports.
    pub name: String,
    /// Its shape.
    pub geometry: Geometry,
    /// Its pose in the base frame.
    pub pose: Isometry3<f64>,
}

impl Obstacle {
    /// A named shape at `xyz` turned by `rpy` (as URDF's `<origin>`).
    pub fn new(name: impl Into<String>, geometry: Geometry, xyz: [f64; 3], rpy: [f64; 3]) -> Self {
        Self {
            name: name.into(),
            geometry,
            pose: Isometry3::from_parts(
                Translation3::new(xyz[0], xyz[1], xyz[2]),
                UnitQuaternion::from_euler_angles(rpy[0], rpy[1], rpy[2]),
            ),
        }
    }

    /// Checks that its pose is finite, `index` naming it in the error.
    ///
    /// # Errors
    /// [`CollisionError::Shape`] for a pose that is not finite.
    pub fn check(&self, index: usize) -> Result<()> {
        let p = &self.pose;
        let extent = crate::geometry::MAX_EXTENT;
        let finite = p.translation.vector.iter().all(|v| v.abs() <= extent)
            && p.rotation.coords.iter().all(|v| v.is_finite());
        if finite {
            Ok(())
        } else {
            Err(CollisionError::Shape {
                owner: format!("obstacles[{index}] ({:?})", self.name),
                reason: format!("its pose must be finite, xyz within {extent} m of the base"),
            })
        }
    }
}

/// An obstacle as the scenario file and Python write it: URDF's words,
/// flat (`shape = "box"`, `size`, `xyz`, `rpy`; `radius`, `length`;
/// `filename`, `scale`).
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
#[cfg_attr(feature = "schema", derive(schemars::JsonSchema))]
pub struct ObstacleSpec {
    /// `box`, `sphere`, `cylinder`, `capsule` or `mesh`.
    pub shape: String,
    /// Its name in reports (default `obstacle<i>`).
    #[cfg_attr(feature = "serde", serde(default))]
    pub name: Option<String>,
    /// A box's full lengths along x, y, z (m).
    #[cfg_attr(feature = "serde", serde(default))]
    pub size: Option<[f64; 3]>,
    /// A sphere's, cylinder's or capsule's radius (m).
    #[cfg_attr(feature = "serde", serde(default))]
    pub radius: Option<f64>,
    /// A cylinder's or capsule's length along its z axis (m).
    #[cfg_attr(feature = "serde", serde(default))]
    pub length: Option<f64>,
    /// A mesh's file (STL or OBJ).
    #[cfg_attr(feature = "serde", serde(default))]
    pub filename: Option<String>,
    /// A mesh's scale along x, y, z (default 1).
    #[cfg_attr(feature = "serde", serde(default))]
    pub scale: Option<[f64; 3]>,
    /// Position in the base frame (m).
    #[cfg_attr(feature = "serde", serde(default))]
    pub xyz: [f64; 3],
    /// Roll, pitch, yaw in the base frame (rad).
    #[cfg_attr(feature = "serde", serde(default))]
    pub rpy: [f64; 3],
}

impl ObstacleSpec {
    /// The obstacle, `index` naming it in errors and by default.
    ///
    /// # Errors
    /// [`CollisionError::Shape`] for an unknown shape or a key the shape
    /// needs and lacks (or takes and was given for another).
    pub fn obstacle(&self, index: usize) -> Result<Obstacle> {
        let name = self
            .name
            .clone()
            .unwrap_or_else(|| format!("obstacle{index}"));
        let owner = format!("obstacles[{index}] ({name:?})");
        let need = |key: &str, v: Option<f64>| {
            v.ok_or_else(|| CollisionError::Shape {
                owner: owner.clone(),
                reason: format!("a {} needs {key}", self.shape),
            })
        };
        let given: [(&str, bool); 5] = [
            ("size", self.size.is_some()),
            ("radius", self.radius.is_some()),
            ("length", self.length.is_some()),
            ("filename", self.filename.is_some()),
            ("scale", self.scale.is_some()),
        ];
        let (geometry, takes): (Geometry, &[&str]) = match self.shape.as_str() {
            "box" => (
                Geometry::Box {
                    size: self.size.ok_or_else(|| CollisionError::Shape {
                        owner: owner.clone(),
                        reason: "a box needs size = [x, y, z]".into(),
                    })?,
                },
                &["size"],
            ),
            "sphere" => (
                Geometry::Sphere {
                    radius: need("radius", self.radius)?,
                },
                &["radius"],
            ),
            "cylinder" | "capsule" => {
                let (radius, length) = (need("radius", self.radius)?, need("length", self.length)?);
                let g = if self.shape == "cylinder" {
                    Geometry::Cylinder { radius, length }
                } else {
                    Geometry::Capsule { radius, length }
                };
                (g, &["radius", "length"])
            }
            "mesh" => (
                Geometry::Mesh {
                    filename: self.filename.clone().ok_or_else(|| CollisionError::Shape {
                        owner: owner.clone(),
                        reason: "a mesh needs filename".into(),
                    })?,
                    scale: self.scale.unwrap_or([1.0; 3]),
                },
                &["filename", "scale"],
            ),
            other => {
                return Err(CollisionError::Shape {
                    owner,
                    reason: format!(
                        "unknown shape {other:?} (box, sphere, cylinder, capsule or mesh)"
                    ),
                })
            }
        };
        if let Some((key, _)) = given.iter().find(|(k, g)| *g && !takes.contains(k)) {
            return Err(CollisionError::Shape {
                owner,
                reason: format!("a {} takes no {key}", self.shape),
            });
        }
        Ok(Obstacle::new(name, geometry, self.xyz, self.rpy))
    }
}
