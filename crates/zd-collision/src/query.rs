//! The near pairs of one configuration (docs/collision.md, "The
//! distances"): a broad phase of bounding spheres against the influence
//! distance, then parry3d's distance, witness points and normal of each
//! pair that passes it, and the distance's gradient in the joints.

use nalgebra::{Isometry3, Point3, Vector3};
use parry3d_f64::math::{Pose, Vector as PVec};
use parry3d_f64::query::{ContactManifold, DefaultQueryDispatcher, PersistentQueryDispatcher};
use zd_kinematics::{ChainData, SerialChain};

use crate::error::{CollisionError, Result};
use crate::geometry::{Geometry, MeshFiles};
use crate::model::{quarter_turn, CollisionModel};

/// One pair within the influence distance.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NearPair {
    /// Which pair of [`CollisionModel::pair_names`].
    pub pair: usize,
    /// Their signed distance (m; negative when they overlap).
    pub distance: f64,
    /// The closest point on the first (base frame).
    pub point_a: [f64; 3],
    /// The closest point on the second (base frame).
    pub point_b: [f64; 3],
    /// The unit normal from the first toward the second.
    pub normal: [f64; 3],
    /// How fast the obstacles' own motion changes the distance (m/s;
    /// negative when it closes it): `n·(v_b(p_b) − v_a(p_a))` with each
    /// obstacle's twist ([`CollisionModel::set_obstacle_motion`]), zero for
    /// a pair of links or of obstacles at rest.
    pub drift: f64,
}

/// What [`CollisionModel::update`] writes: the near pairs and, per near
/// pair, the gradient of its distance in the chain's coordinates. Made
/// once by [`CollisionModel::data`]; reused without allocation.
#[derive(Clone, Debug)]
pub struct CollisionData {
    chain: ChainData,
    world: Vec<Isometry3<f64>>,
    near: Vec<NearPair>,
    /// Row-major `near × dof`.
    gradients: Vec<f64>,
    /// Every contact point of the near pairs: each pair's witness, then
    /// the other points of its contact manifold.
    points: Vec<NearPair>,
    /// Row-major `points × dof`.
    point_gradients: Vec<f64>,
    manifold: ContactManifold<(), ()>,
    /// Per item, how far any of its points moved since the last update
    /// (m; a bound from its bounding sphere).
    moved: Vec<f64>,
    /// Per pair, a lower bound of its distance, kept across updates and
    /// lowered by what its shapes moved: a pair whose bound stays beyond
    /// the influence distance is not measured (−∞ before the first).
    lower: Vec<f64>,
    dof: usize,
}

/// The most contact points a pair adds beside its witness (the corners of
/// a face on a face; a box on a box has up to eight, the nearest kept).
pub const EXTRA_POINTS: usize = 4;

impl CollisionData {
    /// The pairs within the influence distance, in pair order.
    pub fn near(&self) -> &[NearPair] {
        &self.near
    }

    /// The gradient of near pair `k`'s distance in the chain's coordinates.
    pub fn gradient(&self, k: usize) -> &[f64] {
        &self.gradients[k * self.dof..(k + 1) * self.dof]
    }

    /// Every contact point of the near pairs, the rows of a step's
    /// constraint: each pair's witness first, then the other points of
    /// its contact manifold within the influence distance (two features
    /// that are nearly parallel, as a hull's edge along a box's face, give
    /// a point at each end, so that the nearest point switching from one
    /// end to the other does not jump the constraint).
    pub fn points(&self) -> &[NearPair] {
        &self.points
    }

    /// The gradient of contact point `k`'s distance in the joints.
    pub fn point_gradient(&self, k: usize) -> &[f64] {
        &self.point_gradients[k * self.dof..(k + 1) * self.dof]
    }

    /// The nearest near pair, if any pair is within the influence distance.
    pub fn nearest(&self) -> Option<&NearPair> {
        self.near
            .iter()
            .min_by(|a, b| a.distance.total_cmp(&b.distance))
    }
}

impl CollisionModel {
    /// A workspace for [`CollisionModel::update`].
    pub fn data(&self, chain: &SerialChain) -> CollisionData {
        CollisionData {
            chain: chain.data(),
            world: vec![Isometry3::identity(); self.items.len()],
            near: Vec::with_capacity(self.pairs.len()),
            gradients: vec![0.0; self.pairs.len() * self.dof],
            points: Vec::with_capacity(self.point_capacity()),
            point_gradients: vec![0.0; self.point_capacity() * self.dof],
            manifold: ContactManifold::new(),
            moved: vec![0.0; self.items.len()],
            lower: vec![f64::NEG_INFINITY; self.pairs.len()],
            dof: self.dof,
        }
    }

    /// The near pairs at configuration `q` of `chain` (the chain the model
    /// was built for), with their gradients.
    ///
    /// # Errors
    /// Kinematics errors for a `q` of the wrong length or not finite;
    /// [`CollisionError::Input`] for a shape pair parry3d cannot measure.
    pub fn update(&self, chain: &SerialChain, q: &[f64], data: &mut CollisionData) -> Result<()> {
        self.update_within(chain, q, data, self.config.d_influence)
    }

    /// [`CollisionModel::update`] with the pairs within `reach` (m) instead
    /// of the influence distance: a step that moves the shapes farther than
    /// the influence band looks that far (docs/collision.md, "A step longer
    /// than the band").
    ///
    /// # Errors
    /// As [`CollisionModel::update`].
    pub fn update_within(
        &self,
        chain: &SerialChain,
        q: &[f64],
        data: &mut CollisionData,
        reach: f64,
    ) -> Result<()> {
        chain.forward_kinematics(&mut data.chain, q)?;
        self.move_items(data);
        data.near.clear();
        data.points.clear();
        for (p, &(a, b)) in self.pairs.iter().enumerate() {
            let Some(c) = self.narrow(p, (a, b), data, reach)? else {
                continue;
            };
            let (ia, ib) = (&self.items[a], &self.items[b]);
            let (wa, wb) = (&data.world[a], &data.world[b]);
            let k = data.near.len();
            let near = polished(
                (ia.shape.as_ref(), &pose(wa)),
                (ib.shape.as_ref(), &pose(wb)),
                &c,
            );
            let drift = self.drift((a, b), &near);
            data.near.push(NearPair {
                pair: p,
                drift,
                ..near
            });
            let row = &mut data.gradients[k * self.dof..(k + 1) * self.dof];
            self.gradient(chain, &data.chain, (a, b), &data.near[k], row);
            self.add_points(chain, data, (a, b), k, reach);
        }
        Ok(())
    }

    /// The shapes moved to configuration `q` without measuring any pair:
    /// for [`CollisionModel::distance_of`]. The kept distance bounds are
    /// lowered by what the shapes moved, so a later
    /// [`CollisionModel::update`] of the same `data` misses nothing.
    ///
    /// # Errors
    /// Kinematics errors for a `q` of the wrong length or not finite.
    pub fn place(&self, chain: &SerialChain, q: &[f64], data: &mut CollisionData) -> Result<()> {
        chain.forward_kinematics(&mut data.chain, q)?;
        self.move_items(data);
        for (lower, &(a, b)) in data.lower.iter_mut().zip(&self.pairs) {
            *lower -= data.moved[a] + data.moved[b];
        }
        data.moved.fill(0.0);
        Ok(())
    }

    /// Pair `pair`'s signed distance (m) at the poses of the last
    /// [`CollisionModel::place`] or [`CollisionModel::update`] of `data`:
    /// parry3d's with its witness points polished, as
    /// [`CollisionModel::update`] measures it (no contact points, no
    /// gradient), up to `up_to` (a farther pair reads as `up_to`).
    ///
    /// # Errors
    /// [`CollisionError::Input`] for a pair index past the model's or a
    /// shape pair parry3d cannot measure.
    pub fn distance_of(&self, pair: usize, data: &CollisionData, up_to: f64) -> Result<f64> {
        let &(a, b) = self.pairs.get(pair).ok_or_else(|| unmeasurable(pair))?;
        let probe = up_to;
        let (ia, ib) = (&self.items[a], &self.items[b]);
        let (pa, pb) = (pose(&data.world[a]), pose(&data.world[b]));
        let contact =
            parry3d_f64::query::contact(&pa, ia.shape.as_ref(), &pb, ib.shape.as_ref(), probe)
                .map_err(|_| unmeasurable(pair))?;
        Ok(contact.map_or(probe, |c| {
            polished((ia.shape.as_ref(), &pa), (ib.shape.as_ref(), &pb), &c).distance
        }))
    }

    /// Each item's pose in the world at the chain's configuration, and how
    /// far any of its points moved from the last: its centre's shift plus
    /// its radius times the angle it turned.
    fn move_items(&self, data: &mut CollisionData) {
        for ((w, item), moved) in data.world.iter_mut().zip(&self.items).zip(&mut data.moved) {
            let now = match item.after_joint {
                Some(j) => data.chain.joint_isometry(j).unwrap_or_default() * item.local,
                None => item.local,
            };
            let c = Point3::from(item.center);
            let turn = w.rotation.angle_to(&now.rotation);
            *moved = (now * c - *w * c).norm() + item.radius * turn;
            *w = now;
        }
    }

    /// Pair `p`'s contact within `reach`, or `None`: its
    /// kept lower bound, lowered by what its shapes moved, then its
    /// bounding spheres, then parry3d's distance (up to [`PROBE`] times the
    /// influence distance, which it keeps as the new bound).
    fn narrow(
        &self,
        p: usize,
        (a, b): (usize, usize),
        data: &mut CollisionData,
        reach: f64,
    ) -> Result<Option<parry3d_f64::query::Contact>> {
        let lower = &mut data.lower[p];
        *lower -= data.moved[a] + data.moved[b];
        if *lower > reach {
            return Ok(None);
        }
        let (ia, ib) = (&self.items[a], &self.items[b]);
        let (wa, wb) = (&data.world[a], &data.world[b]);
        let gap = (wa * Point3::from(ia.center) - wb * Point3::from(ib.center)).norm()
            - ia.radius
            - ib.radius;
        if gap > reach {
            *lower = gap;
            return Ok(None);
        }
        let probe = PROBE * reach;
        let contact = parry3d_f64::query::contact(
            &pose(wa),
            ia.shape.as_ref(),
            &pose(wb),
            ib.shape.as_ref(),
            probe,
        )
        .map_err(|_| unmeasurable(p))?;
        *lower = contact.map_or(probe, |c| c.dist);
        Ok(contact.filter(|c| c.dist <= reach))
    }

    /// How many contact points [`CollisionData::points`] may hold.
    pub fn point_capacity(&self) -> usize {
        self.pairs.len() * (1 + EXTRA_POINTS)
    }

    /// Near pair `k`'s witness as a contact point, then the other points
    /// of its contact manifold (parry3d's) within the influence distance,
    /// the nearest [`EXTRA_POINTS`] of them, each with its gradient.
    fn add_points(
        &self,
        chain: &SerialChain,
        data: &mut CollisionData,
        (a, b): (usize, usize),
        k: usize,
        reach: f64,
    ) {
        let witness = data.near[k];
        self.push_point(chain, data, (a, b), witness);
        let (pa, pb) = (pose(&data.world[a]), pose(&data.world[b]));
        let (ia, ib) = (&self.items[a], &self.items[b]);
        data.manifold.clear();
        let found = DefaultQueryDispatcher.contact_manifold_convex_convex(
            &pa.inv_mul(&pb),
            ia.shape.as_ref(),
            ib.shape.as_ref(),
            None,
            None,
            reach,
            &mut data.manifold,
        );
        if found.is_err() || witness.distance <= 0.0 {
            return;
        }
        let n = pa.rotation * data.manifold.local_n1;
        let mut extra = [None; EXTRA_POINTS];
        for c in &data.manifold.points {
            let (p1, p2) = (
                pa.transform_point(c.local_p1),
                pb.transform_point(c.local_p2),
            );
            let same = (p1 - PVec::from(witness.point_a)).length() < 1e-6
                && (p2 - PVec::from(witness.point_b)).length() < 1e-6;
            if same || c.dist > reach || !c.dist.is_finite() {
                continue;
            }
            let point = NearPair {
                distance: c.dist,
                point_a: p1.into(),
                point_b: p2.into(),
                normal: n.into(),
                ..witness
            };
            keep_nearest(&mut extra, point);
        }
        for point in extra.into_iter().flatten() {
            let drift = self.drift((a, b), &point);
            self.push_point(chain, data, (a, b), NearPair { drift, ..point });
        }
    }

    fn push_point(
        &self,
        chain: &SerialChain,
        data: &mut CollisionData,
        (a, b): (usize, usize),
        point: NearPair,
    ) {
        let k = data.points.len();
        data.points.push(point);
        let row = &mut data.point_gradients[k * self.dof..(k + 1) * self.dof];
        self.gradient(chain, &data.chain, (a, b), &point, row);
    }

    /// `n·(v_b(p_b) − v_a(p_a))` of the obstacles' twists, at the witness
    /// points (world frame).
    fn drift(&self, (a, b): (usize, usize), near: &NearPair) -> f64 {
        let n = Vector3::from(near.normal);
        let speed = |item: usize, p: [f64; 3]| {
            let it = &self.items[item];
            let (v, w) = it.twist;
            let r = Vector3::from(p) - it.local.translation.vector;
            v + w.cross(&r)
        };
        n.dot(&(speed(b, near.point_b) - speed(a, near.point_a)))
    }

    /// `∂d/∂q = n·(J_b(p_b) − J_a(p_a))`, each `J` the translational
    /// Jacobian of the witness point fixed on its shape (zero for an
    /// obstacle or the base).
    fn gradient(
        &self,
        chain: &SerialChain,
        data: &ChainData,
        (a, b): (usize, usize),
        near: &NearPair,
        row: &mut [f64],
    ) {
        row.iter_mut().for_each(|v| *v = 0.0);
        let n = Vector3::from(near.normal);
        for (item, point, sign) in [(a, near.point_a, -1.0), (b, near.point_b, 1.0)] {
            let Some(last) = self.items[item].after_joint else {
                continue;
            };
            let p = Vector3::from(point);
            for (j, joint) in chain.joints().iter().enumerate().take(last + 1) {
                let Some(frame) = data.joint_isometry(j) else {
                    continue;
                };
                let z = frame.rotation * joint.axis;
                let column = if joint.kind == zd_kinematics::serial::JointKind::Prismatic {
                    z
                } else {
                    z.cross(&(p - frame.translation.vector))
                };
                row[joint.coordinate] += sign * joint.multiplier * n.dot(&column);
            }
        }
    }
}

/// The signed distance of two shapes at their poses (base frame), with
/// the witness points and the normal from the first toward the second:
/// what the step's constraint reads of a pair, for a check against another
/// library (docs/collision.md, "What is checked").
///
/// # Errors
/// As [`Geometry::shape`] for either shape; [`CollisionError::Input`]
/// for a pair parry3d cannot measure.
pub fn pair_distance(
    (a, pose_a): (&Geometry, &Isometry3<f64>),
    (b, pose_b): (&Geometry, &Isometry3<f64>),
    files: &MeshFiles,
) -> Result<NearPair> {
    let placed = |g: &Geometry, p: &Isometry3<f64>, owner: &str| -> Result<_> {
        let (shape, turned) = g.shape(owner, files)?;
        Ok((shape, if turned { p * quarter_turn() } else { *p }))
    };
    let (sa, pa) = placed(a, pose_a, "the first shape")?;
    let (sb, pb) = placed(b, pose_b, "the second shape")?;
    let far = 1e6;
    let (pa, pb) = (pose(&pa), pose(&pb));
    let c = parry3d_f64::query::contact(&pa, sa.as_ref(), &pb, sb.as_ref(), far)
        .map_err(|_| unmeasurable(0))?
        .ok_or_else(|| unmeasurable(0))?;
    Ok(polished((sa.as_ref(), &pa), (sb.as_ref(), &pb), &c))
}

/// Alternating projections that sharpen a separated pair's witness points.
const POLISH_ROUNDS: usize = 8;

/// How far beyond the influence distance (a multiple of it) a pair's
/// distance is measured, to keep as its bound while its shapes move.
const PROBE: f64 = 4.0;

/// A round that moves the witness points less than this (m) ends the
/// polishing: they have settled.
const POLISH_SETTLED: f64 = 1e-13;

/// `point` into `kept` in place of its farthest entry, if nearer (an empty
/// slot first).
fn keep_nearest(kept: &mut [Option<NearPair>], point: NearPair) {
    let slot = kept.iter_mut().max_by(|x, y| match (x, y) {
        (None, None) => std::cmp::Ordering::Equal,
        (None, _) => std::cmp::Ordering::Greater,
        (_, None) => std::cmp::Ordering::Less,
        (Some(x), Some(y)) => x.distance.total_cmp(&y.distance),
    });
    if let Some(slot) = slot {
        if slot.is_none_or(|s| point.distance < s.distance) {
            *slot = Some(point);
        }
    }
}

/// The pair of `contact` with its witness points sharpened: GJK meets the
/// distance to second order in the witness points, so a point on a flat
/// face or at a box's corner may be off along it by 1e-5 m, and the
/// distance's gradient with it. For a separated pair, alternating exact
/// projections of each point onto the other shape (each never increases
/// the gap) settle them; an overlapping pair keeps EPA's.
fn polished(
    (sa, pa): (&dyn parry3d_f64::shape::Shape, &Pose),
    (sb, pb): (&dyn parry3d_f64::shape::Shape, &Pose),
    c: &parry3d_f64::query::Contact,
) -> NearPair {
    let (mut p1, mut p2) = (c.point1, c.point2);
    if c.dist > 0.0 {
        for _ in 0..POLISH_ROUNDS {
            let q2 = sb.project_point(pb, p1, false).point;
            let q1 = sa.project_point(pa, q2, false).point;
            if (q2 - q1).length() > (p2 - p1).length() {
                break;
            }
            let settled = (q1 - p1).length() + (q2 - p2).length() < POLISH_SETTLED;
            (p1, p2) = (q1, q2);
            if settled {
                break;
            }
        }
    }
    let gap = p2 - p1;
    let length = gap.length();
    let normal = if c.dist > 0.0 && length > 0.0 {
        gap / length
    } else {
        c.normal1
    };
    NearPair {
        pair: 0,
        distance: if c.dist > 0.0 { length } else { c.dist },
        point_a: [p1.x, p1.y, p1.z],
        point_b: [p2.x, p2.y, p2.z],
        normal: [normal.x, normal.y, normal.z],
        drift: 0.0,
    }
}

fn unmeasurable(pair: usize) -> CollisionError {
    CollisionError::Input(zd_core::InputError::InvalidParameter {
        what: "collision pair",
        value: pair as f64,
        reason: "parry3d cannot measure this pair of shapes",
    })
}

fn pose(iso: &Isometry3<f64>) -> Pose {
    let t = iso.translation.vector;
    let q = iso.rotation.coords;
    Pose::from_parts(
        PVec::new(t.x, t.y, t.z),
        parry3d_f64::math::Rotation::from_xyzw(q.x, q.y, q.z, q.w),
    )
}
