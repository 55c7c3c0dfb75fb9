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
