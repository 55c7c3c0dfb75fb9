//! The collision model of an arm (docs/collision.md): every collision
//! shape of the links the chain moves, the obstacles around it, and the
//! pairs of them that can come together.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use nalgebra::{Isometry3, UnitQuaternion, Vector3};
use parry3d_f64::shape::SharedShape;
use zd_kinematics::SerialChain;

use crate::config::{CollisionConfig, Obstacle};
use crate::error::{CollisionError, Result};
use crate::geometry::MeshFiles;
use crate::urdf::{self, UrdfCollisions};

/// One collision shape: a link's or an obstacle's.
#[derive(Clone)]
pub(crate) struct Item {
    /// The link's or obstacle's name.
    pub owner: String,
    /// Whether it is an obstacle (else a link of the arm).
    pub obstacle: bool,
    pub shape: SharedShape,
    /// The movable joint whose frame carries it (`None`: the base frame).
    pub after_joint: Option<usize>,
    /// Its pose in that frame.
    pub local: Isometry3<f64>,
    /// Its bounding sphere in its own frame: centre and radius.
    pub center: Vector3<f64>,
    pub radius: f64,
    /// An obstacle's twist in the base frame: its origin's velocity (m/s)
    /// and its angular velocity (rad/s); zero for a link and an obstacle
    /// at rest.
    pub twist: (Vector3<f64>, Vector3<f64>),
}

impl std::fmt::Debug for Item {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Item")
            .field("owner", &self.owner)
            .field("obstacle", &self.obstacle)
            .field("after_joint", &self.after_joint)
            .finish_non_exhaustive()
    }
}

/// The collision model of one chain: its shapes, its obstacles and the
/// pairs that are checked. Built once; [`CollisionModel::update`] does not
/// allocate.
#[derive(Clone, Debug)]
pub struct CollisionModel {
    pub(crate) items: Vec<Item>,
    pub(crate) pairs: Vec<(usize, usize)>,
    pub(crate) config: CollisionConfig,
    pub(crate) dof: usize,
    /// Per obstacle, its first item.
    obstacles: Vec<usize>,
    /// The obstacles as given (shape, name, starting pose).
    given: Vec<Obstacle>,
}

impl CollisionModel {
    /// The model of `chain` from the URDF file it was loaded from, with
    /// `config`'s self-collision pairs and `obstacles`.
    ///
    /// # Errors
    /// [`CollisionError::File`] when a file cannot be read; as
    /// [`CollisionModel::from_urdf_str`].
    pub fn from_urdf_file(
        chain: &SerialChain,
        urdf: &Path,
        config: &CollisionConfig,
        obstacles: &[Obstacle],
    ) -> Result<Self> {
        let text =
            zd_core::read_text(urdf, zd_core::FileCap::URDF).map_err(CollisionError::File)?;
        let files = MeshFiles::new(Some(urdf), &config.package_path);
        Self::from_urdf_str(chain, &text, &files, config, obstacles)
    }

    /// The model of `chain` from URDF text, meshes found through `files`.
    ///
    /// # Errors
    /// [`CollisionError::Input`] for a bad setting; [`CollisionError::Xml`]
    /// for URDF or SRDF text that cannot be read; [`CollisionError::Shape`]
    /// and [`CollisionError::Mesh`] naming the link or obstacle whose
    /// geometry cannot be used; [`CollisionError::UnknownLink`] for an SRDF
    /// naming a link the URDF does not have.
    pub fn from_urdf_str(
        chain: &SerialChain,
        text: &str,
        files: &MeshFiles,
        config: &CollisionConfig,
        obstacles: &[Obstacle],
    ) -> Result<Self> {
        config.check()?;
        let urdf = urdf::read(text)?;
        let mut items = link_items(chain, &urdf, files)?;
        let first_obstacle = items.len();
        let mut starts = Vec::with_capacity(obstacles.len());
        for (i, o) in obstacles.iter().enumerate() {
            o.check(i)?;
            let taken =
                urdf.links.contains_key(&o.name) || obstacles[..i].iter().any(|p| p.name == o.name);
            if taken {
                return Err(CollisionError::Shape {
                    owner: format!("obstacles[{i}] ({:?})", o.name),
                    reason: "its name is a link's or another obstacle's: reports would not tell them apart".into(),
                });
            }
            starts.push(items.len());
            items.push(obstacle_item(o, i, files)?);
        }
        let disabled = match &config.srdf {
            Some(path) => known_pairs(path, &urdf)?,
            None => HashSet::new(),
        };
        let adjacent: HashSet<(String, String)> = urdf
            .joints
            .iter()
            .map(|(child, j)| ordered(child, &j.parent))
            .collect();
        let mut pairs = Vec::new();
        for a in 0..first_obstacle {
            for b in a + 1..first_obstacle {
                let (ia, ib) = (&items[a], &items[b]);
                let key = ordered(&ia.owner, &ib.owner);
                let apart = ia.owner != ib.owner
                    && ia.after_joint != ib.after_joint
                    && !adjacent.contains(&key)
                    && !disabled.contains(&key);
                if config.self_collision && apart {
                    pairs.push((a, b));
                }
            }
            if items[a].after_joint.is_some() {
                pairs.extend((first_obstacle..items.len()).map(|o| (a, o)));
            }
        }
        Ok(Self {
            items,
            pairs,
            config: config.clone(),
            dof: chain.dof(),
            obstacles: starts,
            given: obstacles.to_vec(),
        })
    }

    /// The obstacles as the model was given them: each one's name, shape
    /// and starting pose (its pose now: [`CollisionModel::obstacle_pose`]).
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.given
    }

    /// How many coordinates the chain it was built for has.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The settings.
    pub fn config(&self) -> &CollisionConfig {
        &self.config
    }

    /// How many pairs are checked (self-collision and obstacle pairs).
    pub fn pair_count(&self) -> usize {
        self.pairs.len()
    }

    /// The farthest a point of a link's shape lies from the origin of the
    /// frame it moves with (m; 0 without shapes): with the chain's length, a
    /// bound of how far a shape reaches from any joint's axis.
    pub fn shape_reach(&self) -> f64 {
        self.items
            .iter()
            .filter(|i| !i.obstacle)
            .map(|i| (i.local * nalgebra::Point3::from(i.center)).coords.norm() + i.radius)
            .fold(0.0, f64::max)
    }

    /// How many collision shapes the arm's links have.
    pub fn link_shapes(&self) -> usize {
        self.items.iter().filter(|i| !i.obstacle).count()
    }

    /// The two names of pair `pair` (link or obstacle names).
    pub fn pair_names(&self, pair: usize) -> Option<(&str, &str)> {
        let (a, b) = *self.pairs.get(pair)?;
        Some((&self.items[a].owner, &self.items[b].owner))
    }

    /// The pairs, by their names (for inspection; allocates).
    pub fn pair_list(&self) -> Vec<(String, String)> {
        (0..self.pairs.len())
            .filter_map(|p| self.pair_names(p))
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect()
    }

    /// Obstacle `index`'s pose now (base frame).
    ///
    /// # Errors
    /// [`zd_core::InputError::InvalidParameter`] for an index past the
    /// obstacles.
    pub fn obstacle_pose(&self, index: usize) -> Result<Isometry3<f64>> {
        let Some(&item) = self.obstacles.get(index) else {
            return Err(crate::error::bad(
                "obstacle index",
                index as f64,
                "past the obstacles",
            ));
        };
        let it = &self.items[item];
        Ok(it.local * it.local_turn().inverse())
    }

    /// Moves obstacle `index` to `pose` (base frame) and holds it there
    /// (at rest): [`CollisionModel::set_obstacle_motion`] with a zero twist.
    ///
    /// # Errors
    /// As [`CollisionModel::set_obstacle_motion`].
    pub fn set_obstacle_pose(&mut self, index: usize, pose: &Isometry3<f64>) -> Result<()> {
        self.set_obstacle_motion(index, pose, [0.0; 3], [0.0; 3])
    }

    /// Moves obstacle `index` to `pose` (base frame), moving on with its
    /// origin's `velocity` (m/s) and `angular` velocity (rad/s), both in the
    /// base frame: each near pair's [`crate::NearPair::drift`] is then how
    /// fast the obstacle's own motion closes or opens its distance, which
    /// the step's constraint takes into account (docs/collision.md,
    /// "Moving obstacles").
    ///
    /// # Errors
    /// [`zd_core::InputError::InvalidParameter`] for an index past the
    /// obstacles or a pose or twist that is not finite.
    pub fn set_obstacle_motion(
        &mut self,
        index: usize,
        pose: &Isometry3<f64>,
        velocity: [f64; 3],
        angular: [f64; 3],
    ) -> Result<()> {
        let Some(&item) = self.obstacles.get(index) else {
            return Err(crate::error::bad(
                "obstacle index",
                index as f64,
                "past the obstacles",
            ));
        };
        let extent = crate::geometry::MAX_EXTENT;
        if let Some(v) = pose
            .translation
            .vector
            .iter()
            .find(|v| !v.is_finite() || v.abs() > extent)
        {
            return Err(crate::error::bad(
                "obstacle position",
                *v,
                // MAX_EXTENT: the reason is a static string.
                "must be finite and within 1e3 m of the base",
            ));
        }
        if !pose.rotation.coords.iter().all(|v| v.is_finite()) {
            return Err(crate::error::bad(
                "obstacle rotation",
                f64::NAN,
                "must be finite",
            ));
        }
        if let Some(v) = velocity.iter().chain(&angular).find(|v| !v.is_finite()) {
            return Err(crate::error::bad("obstacle twist", *v, "must be finite"));
        }
        let turn = self.items[item].local_turn();
        self.items[item].local = pose * turn;
        self.items[item].twist = (Vector3::from(velocity), Vector3::from(angular));
        Ok(())
    }
}

impl Item {
    fn new(
        owner: String,
        obstacle: bool,
        (shape, turned): (SharedShape, bool),
        after_joint: Option<usize>,
        local: Isometry3<f64>,
    ) -> Self {
        let local = if turned {
            local * quarter_turn()
        } else {
            local
        };
        let sphere = shape.compute_local_bounding_sphere();
        let c = sphere.center();
        Self {
            owner,
            obstacle,
            shape,
            after_joint,
            local,
            center: Vector3::new(c.x, c.y, c.z),
            radius: sphere.radius(),
            twist: (Vector3::zeros(), Vector3::zeros()),
        }
    }

    /// The turn from its owner's frame to parry's frame of the shape.
    fn local_turn(&self) -> Isometry3<f64> {
        if self.shape.as_cylinder().is_some() {
            quarter_turn()
        } else {
            Isometry3::identity()
        }
    }
}

/// A quarter turn about x: parry's cylinder (along y) along z, as URDF's.
pub(crate) fn quarter_turn() -> Isometry3<f64> {
    Isometry3::from_parts(
        nalgebra::Translation3::identity(),
        UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0),
    )
}

fn ordered(a: &str, b: &str) -> (String, String) {
    if a <= b {
        (a.to_string(), b.to_string())
    } else {
        (b.to_string(), a.to_string())
    }
}

/// The SRDF's disabled pairs, every link checked against the URDF's.
fn known_pairs(path: &Path, urdf: &UrdfCollisions) -> Result<HashSet<(String, String)>> {
    let pairs = crate::srdf::disabled_pairs(path)?;
    for (a, b) in &pairs {
        for link in [a, b] {
            if !urdf.links.contains_key(link) {
                return Err(CollisionError::UnknownLink {
                    path: path.to_path_buf(),
                    link: link.clone(),
                });
            }
        }
    }
    Ok(pairs.iter().map(|(a, b)| ordered(a, b)).collect())
}

/// Where each link the chain carries sits: its movable joint and its pose
/// in that joint's frame. The chain's own links, then every link below
/// one of them off the chain, at its joints' zero.
fn link_frames(
    chain: &SerialChain,
    urdf: &UrdfCollisions,
) -> Vec<(String, Option<usize>, Isometry3<f64>)> {
    let mut placed: HashMap<String, (Option<usize>, Isometry3<f64>)> = chain
        .links()
        .iter()
        .map(|l| (l.name.clone(), (l.after_joint, l.offset)))
        .collect();
    let mut out: Vec<_> = chain
        .links()
        .iter()
        .map(|l| (l.name.clone(), l.after_joint, l.offset))
        .collect();
    // Links off the chain, each placed once its parent is (a tree has no
    // cycles; a pass adds at least one link or ends).
    let mut pending: Vec<&String> = urdf
        .joints
        .keys()
        .filter(|c| !placed.contains_key(*c))
        .collect();
    pending.sort();
    loop {
        let before = pending.len();
        pending.retain(|child| {
            let joint = &urdf.joints[*child];
            let Some(&(after, offset)) = placed.get(&joint.parent) else {
                return true;
            };
            let pose = offset * joint.origin;
            placed.insert((*child).clone(), (after, pose));
            out.push(((*child).clone(), after, pose));
            false
        });
        if pending.len() == before {
            break;
        }
    }
    out
}

fn link_items(chain: &SerialChain, urdf: &UrdfCollisions, files: &MeshFiles) -> Result<Vec<Item>> {
    let mut items = Vec::new();
    for (name, after, offset) in link_frames(chain, urdf) {
        let Some(collisions) = urdf.links.get(&name) else {
            continue;
        };
        for c in collisions {
            let owner = format!("link {name:?} (URDF line {})", c.line);
            let shape = c.geometry.shape(&owner, files)?;
            items.push(Item::new(
                name.clone(),
                false,
                shape,
                after,
                offset * c.origin,
            ));
        }
    }
    Ok(items)
}

fn obstacle_item(o: &Obstacle, index: usize, files: &MeshFiles) -> Result<Item> {
    let owner = format!("obstacles[{index}] ({:?})", o.name);
    let shape = o.geometry.shape(&owner, files)?;
    Ok(Item::new(o.name.clone(), true, shape, None, o.pose))
}
