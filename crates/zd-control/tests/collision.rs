//! Collision pairs as constraints of the step (docs/collision.md): an
//! obstacle on the path holds the arm at the safety distance, a far one
//! leaves the step as it was to the bit, a bad model is refused.

use nalgebra::Vector3;
use zd_collision::{CollisionConfig, CollisionModel, Geometry, MeshFiles, Obstacle};
use zd_control::path::{Circle, DesiredPath};
use zd_control::{Algorithm, SerialTracker, StepStatus, TrackerConfig};
use zd_kinematics::{ChainSpec, SerialChain, Task};

/// A three-joint arm (yaw, pitch, pitch) of two 0.4 m capsule links.
const ARM: &str = r#"<robot name="capsule_arm">
  <link name="base"><collision><origin xyz="0 0 0.1"/>
    <geometry><cylinder radius="0.06" length="0.2"/></geometry></collision></link>
  <link name="turret"/>
  <link name="upper"><collision><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
    <geometry><capsule radius="0.04" length="0.4"/></geometry></collision></link>
  <link name="fore"><collision><origin xyz="0.2 0 0" rpy="0 1.5707963267948966 0"/>
    <geometry><capsule radius="0.04" length="0.4"/></geometry></collision></link>
  <link name="tip"/>
  <joint name="yaw" type="revolute"><parent link="base"/><child link="turret"/>
    <origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>
  <joint name="shoulder" type="revolute"><parent link="turret"/><child link="upper"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>
  <joint name="elbow" type="revolute"><parent link="upper"/><child link="fore"/>
    <origin xyz="0.4 0 0"/><axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>
  <joint name="tip_joint" type="fixed"><parent link="fore"/><child link="tip"/>
    <origin xyz="0.4 0 0"/></joint>
</robot>"#;

const TAU: f64 = 1e-3;
const PERIOD: f64 = 2.0;
const START: [f64; 3] = [0.0, -0.4, 1.2];

fn chain() -> SerialChain {
    SerialChain::from_urdf_str(ARM, &ChainSpec::default()).unwrap()
}

fn model(chain: &SerialChain, config: &CollisionConfig, obstacles: &[Obstacle]) -> CollisionModel {
    CollisionModel::from_urdf_str(chain, ARM, &MeshFiles::default(), config, obstacles).unwrap()
}

fn tracker(obstacles: Option<&[Obstacle]>) -> SerialTracker {
    let config = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), Task::Position, TAU);
    let t = SerialTracker::new(chain(), config).unwrap();
    match obstacles {
        Some(o) => t
            .with_collision(model(&chain(), &CollisionConfig::default(), o))
            .unwrap(),
        None => t,
    }
}

fn circle(t: &mut SerialTracker) -> Circle {
    let start = t.tip_pose(&START).unwrap().position;
    Circle::through(start, 0.2, PERIOD).unwrap()
}

/// Every joint vector of a run of `steps`, and every step's status.
fn run(t: &mut SerialTracker, steps: usize) -> (Vec<[f64; 3]>, Vec<StepStatus>, Vec<f64>) {
    let path = circle(t);
    let (mut q, mut next) = (START, [0.0; 3]);
    let (mut qs, mut statuses, mut errors) = (vec![q], Vec::new(), Vec::new());
    for k in 0..steps {
        let info = t.step(&path.sample(k as f64 * TAU), &q, &mut next).unwrap();
        assert!(info.health.healthy(), "step {k}: {:?}", info.health);
        statuses.push(info.status());
        errors.push(info.position_error);
        q = next;
        qs.push(q);
    }
    (qs, statuses, errors)
}

/// A point 0.35 m along the forearm at `q`, and the unit vector along it.
fn forearm(q: &[f64; 3]) -> (Vector3<f64>, Vector3<f64>) {
    let chain = chain();
    let mut data = chain.data();
    chain.forward_kinematics(&mut data, q).unwrap();
    let elbow = data.joint_isometry(2).unwrap();
    let along = elbow.rotation * Vector3::x();
    (elbow.translation.vector + 0.35 * along, along)
}

/// A 3 cm sphere 1 cm into the forearm where the free run has it at half
/// the lap.
fn sphere_in_the_way() -> Obstacle {
    let (qs, _, _) = run(&mut tracker(None), (PERIOD / 2.0 / TAU) as usize);
    let (middle, along) = forearm(qs.last().unwrap());
    let up = (Vector3::z() - along * along.z).normalize();
    let c = middle + up * (0.04 + 0.03 - 0.01);
    Obstacle::new(
        "ball",
        Geometry::Sphere { radius: 0.03 },
        c.into(),
        [0.0; 3],
    )
}

/// The true smallest distance of the run's configurations to `obstacles`.
fn smallest_distance(qs: &[[f64; 3]], obstacles: &[Obstacle]) -> f64 {
    let chain = chain();
    let wide = CollisionConfig {
        d_influence: 10.0,
        self_collision: false,
        ..CollisionConfig::default()
    };
    let m = model(&chain, &wide, obstacles);
    let mut data = m.data(&chain);
    qs.iter()
        .map(|q| {
            m.update(&chain, q, &mut data).unwrap();
            data.nearest().map_or(f64::INFINITY, |n| n.distance)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn an_obstacle_in_the_way_holds_the_arm_at_the_safety_distance() {
    let ball = [sphere_in_the_way()];
    let steps = (PERIOD / TAU) as usize;
    let (free, _, _) = run(&mut tracker(None), steps);
    let free_distance = smallest_distance(&free, &ball);
    assert!(
        free_distance < -0.009,
        "the free run passes 1 cm into the ball: {free_distance}"
    );
    let mut t = tracker(Some(&ball));
    let (held, statuses, errors) = run(&mut t, steps);
    let d = smallest_distance(&held, &ball);
    let d_safe = CollisionConfig::default().d_safe;
    assert!(
        d >= d_safe - 1e-6,
        "smallest distance {d} below d_safe {d_safe}"
    );
    let collision = statuses
        .iter()
        .filter(|s| matches!(s, StepStatus::Collision(_)))
        .count();
    let stats = t.stats();
    assert!(collision > 10, "{collision} steps held by the ball");
    assert_eq!(stats.collision_steps, collision as u64);
    assert!(
        stats.min_distance >= d_safe - 1e-6 && stats.min_distance < 0.01,
        "{stats:?}"
    );
    let pair = stats.min_distance_pair.unwrap();
    assert_eq!(
        t.plant().collision_model().unwrap().pair_names(pair),
        Some(("fore", "ball"))
    );
    // Away from the ball the task is met as without it: the last tenth of
    // the lap tracks to ZD-III's error.
    let tail = errors[steps * 9 / 10..]
        .iter()
        .fold(0.0f64, |a, e| a.max(*e));
    assert!(tail < 1e-9, "tip error after the ball {tail}");
}

#[test]
fn a_far_obstacle_leaves_every_step_as_it_was_to_the_bit() {
    let far = [Obstacle::new(
        "far",
        Geometry::Box { size: [0.1; 3] },
        [3.0, 3.0, 3.0],
        [0.0; 3],
    )];
    let steps = (PERIOD / TAU) as usize;
    let (free, free_status, _) = run(&mut tracker(None), steps);
    let (held, held_status, _) = run(&mut tracker(Some(&far)), steps);
    assert_eq!(free, held);
    assert_eq!(free_status, held_status);
}

#[test]
fn a_bad_collision_setting_or_obstacle_is_refused_by_name() {
    let chain = chain();
    let files = MeshFiles::default();
    let nan = Obstacle::new(
        "nan",
        Geometry::Box {
            size: [f64::NAN, 1.0, 1.0],
        },
        [0.0; 3],
        [0.0; 3],
    );
    let e = CollisionModel::from_urdf_str(&chain, ARM, &files, &CollisionConfig::default(), &[nan])
        .unwrap_err()
        .to_string();
    assert!(e.contains("obstacles[0]") && e.contains("size"), "{e}");
    let close = CollisionConfig {
        d_influence: 0.001,
        ..CollisionConfig::default()
    };
    let e = CollisionModel::from_urdf_str(&chain, ARM, &files, &close, &[])
        .unwrap_err()
        .to_string();
    assert!(e.contains("d_influence"), "{e}");
    let mesh = ARM.replace(
        r#"<cylinder radius="0.06" length="0.2"/>"#,
        r#"<mesh filename="package://nowhere/base.stl"/>"#,
    );
    let e = CollisionModel::from_urdf_str(&chain, &mesh, &files, &CollisionConfig::default(), &[])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("link \"base\"") && e.contains("nowhere/base.stl"),
        "{e}"
    );
}
