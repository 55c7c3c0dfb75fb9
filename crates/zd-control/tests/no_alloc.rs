//! `SerialTracker::step` does not allocate (counting global allocator, 10 000 steps).

use zd_control::path::{Circle, DesiredPath, FixedOrientation};
use zd_control::{
    example1, example2, Algorithm, Derivative, SerialTracker, StewartTracker, TrackerConfig,
};
use zd_kinematics::{samples, Task};

#[global_allocator]
static GLOBAL: zd_testkit::CountingAllocator = zd_testkit::CountingAllocator;

#[test]
fn ten_thousand_steps_allocate_nothing() {
    let tau = 0.001;
    let mut planar: Vec<SerialTracker> = ["NI", "ZD-I", "ZD-II", "ZD-III"]
        .iter()
        .flat_map(|n| {
            [Derivative::Known, Derivative::Estimated].map(|d| {
                SerialTracker::new(
                    example1::chain(),
                    example1::config(n.parse::<Algorithm>().unwrap(), d, tau),
                )
                .unwrap()
            })
        })
        .collect();
    let clover = example1::path();
    let panda = samples::panda().unwrap();
    let mut pose_cfg = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), Task::Pose, tau);
    pose_cfg.law.derivative = Some(Derivative::Estimated);
    let mut pose = SerialTracker::new(panda.clone(), pose_cfg).unwrap();
    let start = pose.tip_pose(&samples::PANDA_READY).unwrap().position;
    let mut d = panda.data();
    panda
        .forward_kinematics(&mut d, &samples::PANDA_READY)
        .unwrap();
    let circle = FixedOrientation {
        path: Circle::through(start, 0.05, 4.0).unwrap(),
        rotation: *d.tip_rotation(),
    };
    let mut thetas = vec![example1::theta0(); planar.len()];
    let mut next = [0.0; 5];
    let mut q = samples::PANDA_READY;
    let mut qn = [0.0; 7];
    let rose = example2::path();
    let mut stewart: Vec<StewartTracker> = [Derivative::Known, Derivative::Estimated]
        .map(|d| {
            StewartTracker::new(
                example2::geometry(),
                example2::config("ZD-III".parse::<Algorithm>().unwrap(), d, tau),
                example2::pose0(),
            )
            .unwrap()
        })
        .into();
    let legs0 = stewart[0].legs_at(&example2::pose0()).unwrap();
    let mut legs = [legs0; 2];
    let mut ln = [0.0; 6];

    let before = zd_testkit::allocations();
    for k in 0..10_000 {
        let t = k as f64 * tau;
        let s = clover.sample(t);
        for (tracker, theta) in planar.iter_mut().zip(thetas.iter_mut()) {
            tracker.step(&s, theta, &mut next).unwrap();
            *theta = next;
        }
        pose.step(&circle.sample(t), &q, &mut qn).unwrap();
        q = qn;
        for (tracker, l) in stewart.iter_mut().zip(legs.iter_mut()) {
            tracker.step(&rose.sample(t), l, &mut ln).unwrap();
            *l = ln;
        }
    }
    assert_eq!(zd_testkit::allocations() - before, 0);
    assert!(q.iter().all(|v| v.is_finite()));
}

#[test]
fn steps_with_every_secondary_objective_dik_and_the_bounded_qp_allocate_nothing() {
    let tau = 0.001;
    let panda = samples::panda().unwrap();
    let every = zd_control::Redundancy::default()
        .with_posture(1.0)
        .with_limit_avoidance(1.0, 0.1)
        .with_manipulability(0.1);
    // Bounds as constraints, from rest without a ramp: the Franka jerk
    // bounds are active from the first steps, so the QP runs.
    let mut franka = zd_control::MotionLimits::none(7, zd_control::MotionPolicy::Qp);
    franka.acceleration = vec![15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];
    franka.jerk = vec![7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0];
    let none = zd_control::Redundancy::NONE;
    let mut trackers: Vec<SerialTracker> = [
        ("ZD-III", every, false),
        ("DIK", every, false),
        ("ZD-III", none, true),
    ]
    .iter()
    .map(|(name, r, bounded)| {
        let cfg = TrackerConfig::new(name.parse::<Algorithm>().unwrap(), Task::Position, tau)
            .with_redundancy(*r);
        let t = SerialTracker::new(panda.clone(), cfg).unwrap();
        if *bounded {
            t.with_motion_limits(&franka).unwrap()
        } else {
            t
        }
    })
    .collect();
    let start = trackers[0]
        .tip_pose(&samples::PANDA_READY)
        .unwrap()
        .position;
    let circle = Circle::through(start, 0.05, 4.0).unwrap();
    let mut qs = [samples::PANDA_READY; 3];
    let mut next = [0.0; 7];
    let before = zd_testkit::allocations();
    for k in 0..10_000 {
        let s = circle.sample(k as f64 * tau);
        for (tracker, q) in trackers.iter_mut().zip(qs.iter_mut()) {
            tracker.step(&s, q, &mut next).unwrap();
            *q = next;
        }
    }
    assert_eq!(zd_testkit::allocations() - before, 0);
    assert!(qs.iter().flatten().all(|v| v.is_finite()));
    assert!(
        trackers[2].stats().bound_steps > 10,
        "{:?}",
        trackers[2].stats()
    );
}

#[test]
fn steps_with_a_rigid_body_servo_model_and_latency_allocate_nothing() {
    // Two joints with inertials; the model's command through M(q) and the
    // bias forces, predicted across a step of latency; holding them over
    // its two substeps, or following them.
    rigid_body_steps(false);
    rigid_body_steps(true);
}

fn rigid_body_steps(follow_substeps: bool) {
    let urdf = r#"<robot name="two"><link name="base"/>
      <link name="a"><inertial><origin xyz="0.2 0 0"/><mass value="2"/>
        <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
      <link name="b"><inertial><origin xyz="0.15 0 0"/><mass value="1"/>
        <inertia ixx="0.005" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
        <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>
      <joint name="j2" type="revolute"><parent link="a"/><child link="b"/>
        <origin xyz="0.4 0 0"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="3" effort="10"/></joint>
      <link name="tip"/>
      <joint name="jt" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="0.3 0 0"/></joint>
    </robot>"#;
    let spec = zd_kinematics::ChainSpec::default();
    let chain = zd_kinematics::SerialChain::from_urdf_str(urdf, &spec).unwrap();
    let rigid = zd_core::RigidPd {
        kp: vec![400.0],
        kv: vec![40.0],
        euler_substeps: 2,
        gravity: [0.0; 3],
        identify: None,
        follow_substeps,
        effort: None,
    };
    let model = zd_control::ActuatorModel::default()
        .with_latency(1)
        .with_second_order(zd_core::SecondOrderModel::Rigid(rigid));
    let cfg = TrackerConfig::new("ZD-III".parse::<Algorithm>().unwrap(), Task::Planar, 2e-3)
        .with_model(model);
    let mut t = SerialTracker::new(chain.clone(), cfg).unwrap();
    let (mut q, mut v) = ([0.3, 0.8], [0.0; 2]);
    let start = t.tip_pose(&q).unwrap().position;
    let circle = Circle::through(start, 0.02, 4.0).unwrap();
    let (mut next, mut acting) = ([0.0; 2], q);
    let mut data = chain.data();
    let (mut m, mut b) = ([0.0; 4], [0.0; 2]);
    let before = zd_testkit::allocations();
    for k in 0..5_000 {
        t.step(&circle.sample((k + 1) as f64 * 2e-3), &q, &mut next)
            .unwrap();
        // The plant the model describes: two Euler substeps of 1 ms.
        for _ in 0..2 {
            chain.mass_matrix(&mut data, &q, &mut m).unwrap();
            chain
                .bias_forces(&mut data, &q, &v, &nalgebra::Vector3::zeros(), &mut b)
                .unwrap();
            let a = nalgebra::Matrix2::new(m[0] + 0.04, m[1], m[2], m[3] + 0.04);
            let f = nalgebra::Vector2::from_fn(|i, _| {
                1e-3 * (400.0 * (acting[i] - q[i]) - 40.0 * v[i] - b[i])
            });
            let dv = a.try_inverse().unwrap() * f;
            for i in 0..2 {
                v[i] += dv[i];
                q[i] += 1e-3 * v[i];
            }
        }
        acting = next;
    }
    assert_eq!(zd_testkit::allocations() - before, 0);
    let end = t.tip_pose(&q).unwrap().position;
    let err = (end - circle.sample(5_000.0 * 2e-3).position).norm();
    assert!(err < 1e-6, "{follow_substeps}: {err}");
}
