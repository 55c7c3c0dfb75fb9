//! The Franka Panda of example-robot-data (its collision meshes and SRDF)
//! tracking a 5 cm circle past a box placed 1 cm into the path of its
//! elbow, with and without collision constraints (docs/collision.md):
//!
//! ```text
//! cargo run --release -p zd-control --example panda_obstacle -- SHARE
//! ```
//!
//! `SHARE` is the folder that holds `example-robot-data/` (pip's
//! `example-robot-data` puts it under `site-packages/cmeel.prefix/share`).

use std::path::{Path, PathBuf};

use zd_collision::{CollisionConfig, CollisionModel, Geometry, Obstacle};
use zd_control::path::{Circle, DesiredPath, Line};
use zd_control::{Algorithm, Redundancy, SerialTracker, StepStatus, Tracker, TrackerConfig};
use zd_kinematics::{ChainSpec, SerialChain, Task};

const TAU: f64 = 1e-3;
const PERIOD: f64 = 4.0;
const READY: [f64; 7] = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785];
/// The box's edge (m).
const SIDE: f64 = 0.1;

struct Panda {
    urdf: PathBuf,
    chain: SerialChain,
    config: CollisionConfig,
}

impl Panda {
    fn load(share: &Path) -> Result<Self, Box<dyn std::error::Error>> {
        let root = share.join("example-robot-data/robots/panda_description");
        let urdf = root.join("urdf/panda.urdf");
        let spec = ChainSpec::new(Some("panda_link0"), Some("panda_hand"));
        let chain = SerialChain::from_urdf_file(&urdf, &spec)?;
        let config = CollisionConfig {
            srdf: Some(root.join("srdf/panda.srdf")),
            package_path: vec![share.to_path_buf()],
            ..CollisionConfig::default()
        };
        Ok(Self {
            urdf,
            chain,
            config,
        })
    }

    fn model(&self, config: &CollisionConfig, obstacles: &[Obstacle]) -> CollisionModel {
        CollisionModel::from_urdf_file(&self.chain, &self.urdf, config, obstacles)
            .expect("the Panda's collision model")
    }

    fn tracker(&self, obstacles: Option<&[Obstacle]>) -> SerialTracker {
        self.tracker_for(Task::Position, obstacles)
    }

    fn tracker_for(&self, task: Task, obstacles: Option<&[Obstacle]>) -> SerialTracker {
        let mut c = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), task, TAU);
        c.arm.redundancy = Redundancy {
            posture: 1.0,
            ..Redundancy::default()
        };
        let t = SerialTracker::new(self.chain.clone(), c).expect("tracker");
        match obstacles {
            Some(o) => t
                .with_collision(self.model(&self.config, o))
                .expect("with collision"),
            None => t,
        }
    }

    /// The smallest distance over `qs` of the pairs of `obstacles` (and the
    /// self-collision pairs), measured without a broad phase.
    fn smallest(&self, qs: &[[f64; 7]], obstacles: &[Obstacle], self_collision: bool) -> f64 {
        let wide = CollisionConfig {
            d_influence: 10.0,
            self_collision,
            ..self.config.clone()
        };
        let m = self.model(&wide, obstacles);
        let mut data = m.data(&self.chain);
        qs.iter()
            .map(|q| {
                m.update(&self.chain, q, &mut data).unwrap();
                let obstacle_pairs = data.near().iter().filter(|n| {
                    let (a, b) = m.pair_names(n.pair).unwrap();
                    self_collision || obstacles.iter().any(|o| o.name == a || o.name == b)
                });
                obstacle_pairs
                    .map(|n| n.distance)
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(f64::INFINITY, f64::min)
    }
}

struct Run {
    qs: Vec<[f64; 7]>,
    statuses: Vec<StepStatus>,
    errors: Vec<f64>,
}

fn run(t: &mut SerialTracker, laps: f64) -> Run {
    let start = t.tip_pose(&READY).unwrap().position;
    let path = Circle::through(start, 0.05, PERIOD).unwrap();
    run_along(t, &path, (laps * PERIOD / TAU) as usize)
}

fn run_along(t: &mut SerialTracker, path: &dyn DesiredPath, steps: usize) -> Run {
    let (mut q, mut next) = (READY, [0.0; 7]);
    let mut r = Run {
        qs: vec![q],
        statuses: Vec::new(),
        errors: Vec::new(),
    };
    for k in 0..steps {
        let info = t.step(&path.sample(k as f64 * TAU), &q, &mut next).unwrap();
        r.statuses.push(info.status());

        r.errors.push(info.position_error);
        q = next;
        r.qs.push(q);
    }
    r
}

/// A box beside the elbow (link 4) where the free run has it at half the
/// lap, moved toward it until the free run passes 1 cm into it.
fn box_in_the_way(panda: &Panda, free: &Run) -> Obstacle {
    let chain = &panda.chain;
    let mut data = chain.data();
    chain
        .forward_kinematics(&mut data, &free.qs[free.qs.len() / 2])
        .unwrap();
    let elbow = data.joint_isometry(3).unwrap().translation.vector;
    let out = nalgebra::Vector3::new(elbow.x, elbow.y, 0.0).normalize();
    let place = |s: f64| {
        let c = elbow + out * s;
        Obstacle::new("box", Geometry::Box { size: [SIDE; 3] }, c.into(), [0.0; 3])
    };
    let (mut near, mut far) = (0.0, 0.5);
    for _ in 0..40 {
        let s = 0.5 * (near + far);
        if panda.smallest(&free.qs, &[place(s)], false) < -0.01 {
            near = s;
        } else {
            far = s;
        }
    }
    place(near)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let share = std::env::args()
        .nth(1)
        .ok_or("usage: panda_obstacle SHARE (the folder holding example-robot-data/)")?;
    let panda = Panda::load(Path::new(&share))?;
    let free = run(&mut panda.tracker(None), 1.0);
    let obstacle = box_in_the_way(&panda, &free);
    let boxed = [obstacle.clone()];
    println!(
        "box at {:?}: the free run reaches {:.6} m into it",
        obstacle.pose.translation.vector.as_slice(),
        -panda.smallest(&free.qs, &boxed, false)
    );
    let mut t = panda.tracker(Some(&boxed));
    let model = t.plant().collision_model().unwrap();
    println!("{} pairs checked", model.pair_count());
    let held = run(&mut t, 1.0);
    let count = |f: fn(&StepStatus) -> bool| held.statuses.iter().filter(|s| f(s)).count();
    let avoiding = count(|s| matches!(s, StepStatus::Avoiding(_)));
    let collision = count(|s| matches!(s, StepStatus::Collision(_)));
    let first = held
        .statuses
        .iter()
        .position(|s| matches!(s, StepStatus::Avoiding(_)));
    println!(
        "with constraints: box distance ≥ {:.6} m, self-collision distance ≥ {:.6} m",
        panda.smallest(&held.qs, &boxed, false),
        panda.smallest(&held.qs, &[], true),
    );
    println!(
        "{avoiding} steps avoiding (first {first:?}: {:?}), {collision} held by a pair",
        first.map(|k| held.statuses[k]),
    );
    if let Some(StepStatus::Avoiding(pair)) = first.map(|k| held.statuses[k]) {
        println!(
            "the pair: {:?}",
            t.plant().collision_model().unwrap().pair_names(pair)
        );
    }
    println!(
        "largest tip error after the first {WARM_UP} steps: free {:.3e} m, with constraints {:.3e} m",
        worst_after(&free.errors),
        worst_after(&held.errors),
    );
    let avoiding_worst = held
        .errors
        .iter()
        .zip(&held.statuses)
        .filter(|(_, s)| matches!(s, StepStatus::Avoiding(_)))
        .fold(0.0f64, |a, (e, _)| a.max(*e));
    println!("largest tip error over the avoiding steps: {avoiding_worst:.3e} m");
    println!("report: {:?}", t.report().collision);
    toward_itself(&panda, "link0", |_| nalgebra::Vector3::new(0.08, 0.0, 0.05))?;
    toward_itself(&panda, "upper arm", |d| {
        d.joint_isometry(1).unwrap().translation.vector + nalgebra::Vector3::new(0.1, 0.0, 0.0)
    })?;
    // Held there with the joints at their velocity limits: the run whose
    // distance crept to 4.993 mm before each step was checked at its
    // command (docs/collision.md, "The step's second order").
    toward_itself(&panda, "(-0.1, 0.1, 0.1) m", |_| {
        nalgebra::Vector3::new(-0.1, 0.1, 0.1)
    })?;
    folded_onto_the_forearm(&panda)?;
    Ok(())
}

/// The wrist folded in 2 s from the ready pose to joint 6 at its lower limit
/// and joint 7 at its upper one, where the left finger is 3.7 mm from the
/// forearm (link 5), as a pose path, then held for 1 s: the hand toward
/// its forearm (the SRDF leaves the fingers' pairs with link 5 in).
fn folded_onto_the_forearm(panda: &Panda) -> Result<(), Box<dyn std::error::Error>> {
    let mut folded = READY;
    folded[5] = -0.0175;
    folded[6] = 2.8973;
    println!(
        "folded: the fingers {:.6} m from the arm",
        panda.smallest(&[folded], &[], true)
    );
    let path = JointPath {
        chain: panda.chain.clone(),
        from: READY,
        to: folded,
        duration: 2.0,
    };
    // The posture drawn to the folded joints, so that the arm's one spare
    // degree of freedom folds the wrist too (alone it reaches the same hand
    // pose with the fingers 3 cm from the forearm).
    let mut t = panda
        .tracker_for(Task::Pose, Some(&[]))
        .with_posture_reference(&folded)?;
    let r = run_along(&mut t, &path, 3000);
    report_held(panda, &t, &r, "its forearm (wrist folded)");
    Ok(())
}

/// The tip pose of the joints moving from `from` to `to` in `duration`
/// (a smooth step, at rest at both ends), held after.
struct JointPath {
    chain: SerialChain,
    from: [f64; 7],
    to: [f64; 7],
    duration: f64,
}

impl JointPath {
    fn pose(&self, t: f64) -> nalgebra::Isometry3<f64> {
        let u = (t / self.duration).clamp(0.0, 1.0);
        let s = u * u * (3.0 - 2.0 * u);
        let q: Vec<f64> = (0..7)
            .map(|i| self.from[i] + s * (self.to[i] - self.from[i]))
            .collect();
        let mut data = self.chain.data();
        self.chain.forward_kinematics(&mut data, &q).unwrap();
        data.tip_isometry()
    }
}

impl DesiredPath for JointPath {
    fn sample(&self, t: f64) -> zd_control::path::PathSample {
        // Rates by central differences (to about 1e-10 of the motion).
        let h = 1e-5;
        let (a, b, c) = (self.pose(t - h), self.pose(t), self.pose(t + h));
        let velocity = (c.translation.vector - a.translation.vector) / (2.0 * h);
        let turn = (c.rotation * a.rotation.inverse()).scaled_axis() / (2.0 * h);
        zd_control::path::PathSample {
            position: b.translation.vector,
            velocity,
            velocity_known: true,
            orientation: None,
        }
        .with_orientation(b.rotation.to_rotation_matrix().into_inner(), turn)
    }
    fn name(&self) -> &str {
        "joint path"
    }
}

/// The hand driven in 2 s from its ready pose onto a point of the arm's
/// own body (`target` of the ready pose's joint frames), then held there
/// for 1 s: the run stops at the safety distance, and says which pair.
fn toward_itself(
    panda: &Panda,
    what: &str,
    target: impl Fn(&zd_kinematics::ChainData) -> nalgebra::Vector3<f64>,
) -> Result<(), Box<dyn std::error::Error>> {
    let mut data = panda.chain.data();
    panda.chain.forward_kinematics(&mut data, &READY)?;
    let mut t = panda.tracker(Some(&[]));
    let start = t.tip_pose(&READY)?.position;
    let path = Line::new(start, target(&data), 2.0)?;
    let r = run_along(&mut t, &path, 3000);
    report_held(panda, &t, &r, what);
    Ok(())
}

/// How a run toward the arm's own body ended: its smallest self-collision
/// distance, the steps a pair held, which pair first and last.
fn report_held(panda: &Panda, t: &SerialTracker, r: &Run, what: &str) {
    let model = t.plant().collision_model().unwrap();
    let held: Vec<usize> = r
        .statuses
        .iter()
        .enumerate()
        .filter_map(|(k, s)| matches!(s, StepStatus::Collision(_)).then_some(k))
        .collect();
    let name = |k: Option<&usize>| match k.map(|&k| r.statuses[k]) {
        Some(StepStatus::Collision(p)) => model.pair_names(p),
        _ => None,
    };
    let last = match r.statuses.last() {
        Some(StepStatus::Collision(p) | StepStatus::Avoiding(p)) => model.pair_names(*p),
        _ => None,
    };
    let avoiding = r
        .statuses
        .iter()
        .filter(|s| matches!(s, StepStatus::Avoiding(_)))
        .count();
    println!(
        "hand toward {what}: self-collision distance ≥ {:.9} m; {} of {} steps held (first at step {:?} by {:?}, last by {:?}), {avoiding} avoiding; the last status {:?} ({last:?}); tip {:.4} m short at the end",
        panda.smallest(&r.qs, &[], true),
        held.len(),
        r.statuses.len(),
        held.first(),
        name(held.first()),
        name(held.last()),
        r.statuses.last().unwrap(),
        r.errors.last().unwrap()
    );
}

/// Steps of ZD-III's start from rest with the circle already moving (its
/// error falls below 1e-9 m within 65 steps on the free run).
const WARM_UP: usize = 100;

fn worst_after(errors: &[f64]) -> f64 {
    errors[WARM_UP..].iter().fold(0.0f64, |a, e| a.max(*e))
}
