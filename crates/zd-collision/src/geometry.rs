//! Collision shapes in URDF's vocabulary (`<box size>`, `<sphere radius>`,
//! `<cylinder radius length>`, `<capsule radius length>`, `<mesh filename
//! scale>`), made into parry3d shapes: primitives as they are, a mesh as
//! the convex hull of its vertices (docs/collision.md, "The model").

use std::path::{Path, PathBuf};

use parry3d_f64::math::Vector as PVec;
use parry3d_f64::shape::SharedShape;

use crate::error::{CollisionError, Result};
use crate::mesh;

/// The largest size, scaled mesh coordinate and obstacle position (m) a
/// shape may have: beyond it parry3d's distances lose their precision (a
/// box of 1e20 m measured 0.0135 m from an arm inside it) or fail.
pub const MAX_EXTENT: f64 = 1e3;

/// One collision shape, in its own frame (a cylinder and a capsule along
/// z, centred at the origin, as URDF has them).
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A box of full lengths `size` along x, y, z (m).
    Box {
        /// Full lengths (m).
        size: [f64; 3],
    },
    /// A sphere.
    Sphere {
        /// Radius (m).
        radius: f64,
    },
    /// A cylinder along z.
    Cylinder {
        /// Radius (m).
        radius: f64,
        /// Length along z (m).
        length: f64,
    },
    /// A capsule along z: a cylinder of `length` with two hemispheres.
    Capsule {
        /// Radius (m).
        radius: f64,
        /// Length of its cylinder along z (m).
        length: f64,
    },
    /// A mesh file (STL or OBJ), taken as its convex hull.
    Mesh {
        /// The file, as written (`package://`, relative or absolute).
        filename: String,
        /// Scale along x, y, z.
        scale: [f64; 3],
    },
}

impl Geometry {
    /// Its kind in words (`box`, `mesh`, …).
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Box { .. } => "box",
            Self::Sphere { .. } => "sphere",
            Self::Cylinder { .. } => "cylinder",
            Self::Capsule { .. } => "capsule",
            Self::Mesh { .. } => "mesh",
        }
    }

    /// The parry3d shape, with the local turn it needs (parry's cylinder is
    /// along y: a quarter turn about x puts it along z).
    ///
    /// # Errors
    /// [`CollisionError::Shape`] for a size that is not finite and
    /// positive, or a mesh with no volume; [`CollisionError::Mesh`] for a
    /// mesh that cannot be found or read. `owner` names the link or
    /// obstacle in the message; `files` resolves mesh paths.
    pub fn shape(&self, owner: &str, files: &MeshFiles) -> Result<(SharedShape, bool)> {
        let bad = |reason: String| CollisionError::Shape {
            owner: owner.to_string(),
            reason,
        };
        let positive = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 && v <= MAX_EXTENT {
                Ok(v)
            } else {
                Err(bad(format!(
                    "{} {what} must be positive and at most {MAX_EXTENT} m, got {}",
                    self.kind(),
                    zd_core::ShortNumber(v)
                )))
            }
        };
        Ok(match self {
            Self::Box { size } => {
                for v in size {
                    positive("size", *v)?;
                }
                let h = PVec::new(size[0] / 2.0, size[1] / 2.0, size[2] / 2.0);
                (SharedShape::cuboid(h.x, h.y, h.z), false)
            }
            Self::Sphere { radius } => (SharedShape::ball(positive("radius", *radius)?), false),
            Self::Cylinder { radius, length } => {
                let (r, l) = (positive("radius", *radius)?, positive("length", *length)?);
                (SharedShape::cylinder(l / 2.0, r), true)
            }
            Self::Capsule { radius, length } => {
                let (r, l) = (positive("radius", *radius)?, positive("length", *length)?);
                let p = PVec::new(0.0, 0.0, l / 2.0);
                (SharedShape::capsule(-p, p, r), false)
            }
            Self::Mesh { filename, scale } => {
                for v in scale {
                    if !(v.is_finite() && *v != 0.0 && v.abs() <= MAX_EXTENT) {
                        return Err(bad(format!(
                            "mesh scale must be finite, not 0 and at most {MAX_EXTENT} in size (negative mirrors), got {}",
                            zd_core::ShortNumber(*v)
                        )));
                    }
                }
                let path = files
                    .resolve(filename)
                    .ok_or_else(|| CollisionError::Mesh {
                        owner: owner.to_string(),
                        filename: filename.clone(),
                        reason: files.not_found(),
                    })?;
                let hull =
                    mesh::convex_hull(&path, *scale).map_err(|reason| CollisionError::Mesh {
                        owner: owner.to_string(),
                        filename: filename.clone(),
                        reason,
                    })?;
                let volume = hull.mass_properties(1.0).mass();
                if !(volume.is_finite() && volume > 1e-12) {
                    return Err(bad(format!(
                        "mesh {filename:?} has no volume (its convex hull holds {volume:e} m³)"
                    )));
                }
                (hull, false)
            }
        })
    }
}

/// Where mesh files are found: a URDF's own folder for relative names, and
/// a package path for `package://name/…` (each folder holding packages as
/// subfolders, as ROS's `ROS_PACKAGE_PATH` does), extended by the
/// environment variable [`MeshFiles::ENV`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshFiles {
    /// The folder relative mesh names are read from (the URDF's).
    pub folder: Option<PathBuf>,
    /// Folders that hold packages.
    pub package_path: Vec<PathBuf>,
}

impl MeshFiles {
    /// The environment variable whose folders (separated as `PATH`'s are)
    /// follow [`MeshFiles::package_path`].
    pub const ENV: &'static str = "ZD_PACKAGE_PATH";

    /// Meshes of the URDF at `urdf`, looked up in `package_path` and then in
    /// [`MeshFiles::ENV`]'s folders.
    pub fn new(urdf: Option<&Path>, package_path: &[PathBuf]) -> Self {
        let mut path = package_path.to_vec();
        if let Some(env) = std::env::var_os(Self::ENV) {
            path.extend(std::env::split_paths(&env));
        }
        Self {
            folder: urdf.and_then(Path::parent).map(Path::to_path_buf),
            package_path: path,
        }
    }

    /// The file `name` names, if it exists.
    pub fn resolve(&self, name: &str) -> Option<PathBuf> {
        if let Some(rest) = name.strip_prefix("package://") {
            return self
                .package_path
                .iter()
                .map(|dir| dir.join(rest))
                .find(|p| p.is_file());
        }
        let name = name.strip_prefix("file://").unwrap_or(name);
        let path = Path::new(name);
        let path = match (&self.folder, path.is_relative()) {
            (Some(dir), true) => dir.join(path),
            _ => path.to_path_buf(),
        };
        path.is_file().then_some(path)
    }

    fn not_found(&self) -> String {
        if self.package_path.is_empty() {
            format!(
                "not found (no package path given: set [collision] package_path or {})",
                Self::ENV
            )
        } else {
            format!("not found under {:?}", self.package_path)
        }
    }
}
