//! FK and Jacobian do not allocate after setup (counting global allocator).

use zd_kinematics::stewart::{PlatformPose, StewartData, StewartGeometry};
use zd_kinematics::{samples, Task};

#[global_allocator]
static GLOBAL: zd_testkit::CountingAllocator = zd_testkit::CountingAllocator;

#[test]
fn fk_and_jacobian_do_not_allocate() {
    let panda = samples::panda().unwrap();
    let planar = samples::planar_arm(5, 1.0).unwrap();
    let (mut dp, mut dq) = (panda.data(), planar.data());
    let mut q = samples::PANDA_READY;
    let mut pos = [0.0; 3];
    let mut sum = 0.0;
    let before = zd_testkit::allocations();
    for k in 0..10_000 {
        q[0] = 1e-4 * k as f64;
        panda.compute_jacobian(&mut dp, &q).unwrap();
        planar.compute_jacobian(&mut dq, &q[..5]).unwrap();
        dp.task_position(Task::Pose, &mut pos);
        sum += dp.task_jacobian(Task::Position)[0] + dq.jacobian()[0] + pos[2];
    }
    assert_eq!(zd_testkit::allocations() - before, 0);
    assert!(sum.is_finite());
}

#[test]
fn stewart_ik_and_warm_fk_do_not_allocate() {
    let g = StewartGeometry::default();
    let mut d = StewartData::default();
    let mut pose = PlatformPose::home();
    let mut sum = 0.0;
    let before = zd_testkit::allocations();
    for k in 0..10_000 {
        let t = k as f64 * 1e-3;
        let target = PlatformPose::from_xyz_rpy(
            [0.1 * t.sin(), 0.1 * t.cos() - 0.1, 1.0],
            [0.0, 0.0, 0.05 * t.sin()],
        )
        .unwrap();
        g.ik_jacobian(&target, &mut d).unwrap();
        let legs = *d.legs();
        let (found, _) = g.forward_kinematics(&legs, &pose, &mut d).unwrap();
        pose = found;
        sum += d.smallest_singular_value();
    }
    assert_eq!(zd_testkit::allocations() - before, 0);
    assert!(sum.is_finite());
}

#[test]
fn mass_matrix_and_bias_forces_do_not_allocate() {
    let urdf = include_str!("fixtures/dynamics_arm.urdf");
    let spec = zd_kinematics::ChainSpec::new(Some("base"), Some("tip"));
    let chain = zd_kinematics::SerialChain::from_urdf_str(urdf, &spec).unwrap();
    let mut data = chain.data();
    let (mut m, mut b) = ([0.0; 16], [0.0; 4]);
    let g = zd_kinematics::serial::STANDARD_GRAVITY;
    let mut sum = 0.0;
    let before = zd_testkit::allocations();
    for k in 0..10_000 {
        let q = [1e-4 * k as f64, 0.2, 0.05, -0.3];
        chain.mass_matrix(&mut data, &q, &mut m).unwrap();
        chain
            .bias_forces(&mut data, &q, &[0.1, 0.2, 0.0, -0.1], &g, &mut b)
            .unwrap();
        sum += m[0] + b[3];
    }
    assert_eq!(zd_testkit::allocations() - before, 0);
    assert!(sum.is_finite());
}
