//! Stewart platform: IK, IK Jacobian, Newton FK, failures, no allocation.

use nalgebra::{Matrix3, Rotation3, Vector3};
use proptest::prelude::*;
use proptest::test_runner::TestRunner;
use zd_kinematics::stewart::{FkOptions, PlatformPose, StewartData, StewartGeometry};
use zd_kinematics::KinematicsError;

fn runner(cases: u32) -> TestRunner {
    zd_testkit::seeded_runner(cases, 5)
}

/// Poses within ±0.15 m and ±0.25 rad of home: the workspace of Example 2.
fn pose_strategy() -> impl Strategy<Value = PlatformPose> {
    (
        prop::array::uniform3(-0.15f64..0.15),
        prop::array::uniform3(-0.25f64..0.25),
    )
        .prop_map(|(p, r)| PlatformPose::from_xyz_rpy([p[0], p[1], 1.0 + p[2]], r).unwrap())
}

#[test]
fn default_geometry_and_home_legs() {
    let g = StewartGeometry::default();
    let a = g.base_anchors()[0];
    assert!((a.norm() - 0.8).abs() < 1e-15 && (a.y.atan2(a.x).to_degrees() - 15.0).abs() < 1e-12);
    let b = g.platform_anchors()[5];
    assert!((b.norm() - 0.5).abs() < 1e-15 && (b.y.atan2(b.x).to_degrees() + 45.0).abs() < 1e-12);
    let mut d = StewartData::default();
    g.ik_jacobian(&PlatformPose::home(), &mut d).unwrap();
    // Leg 1 at home: |(0.5∠45° − 0.8∠15°, 1)|.
    let d1 = Vector3::new(
        0.5 * 45f64.to_radians().cos() - 0.8 * 15f64.to_radians().cos(),
        0.5 * 45f64.to_radians().sin() - 0.8 * 15f64.to_radians().sin(),
        1.0,
    );
    assert!((d.legs()[0] - d1.norm()).abs() < 1e-15);
    // By symmetry all six legs are equally long at home.
    for l in d.legs() {
        assert!((l - d.legs()[0]).abs() < 1e-14);
    }
    // Conditioning at home (an SVD gives 0.44774).
    assert!(
        (d.smallest_singular_value() - 0.44774).abs() < 1e-5,
        "{}",
        d.smallest_singular_value()
    );
}

#[test]
fn fk_inverts_ik_over_random_poses() {
    let g = StewartGeometry::default();
    runner(128)
        .run(&pose_strategy(), |pose| {
            let mut d = StewartData::default();
            g.inverse_kinematics(&pose, &mut d).unwrap();
            let legs = *d.legs();
            // From home (a cold start) and from the pose itself (warm).
            for guess in [PlatformPose::home(), pose] {
                let (found, report) = g.forward_kinematics(&legs, &guess, &mut d).unwrap();
                prop_assert!((found.position - pose.position).norm() < 1e-11);
                prop_assert!((found.rotation - pose.rotation).norm() < 1e-11);
                prop_assert!(report.residual <= 1e-13 && report.iterations <= 12);
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn ik_jacobian_matches_finite_differences() {
    let g = StewartGeometry::default();
    runner(64)
        .run(&pose_strategy(), |pose| {
            let mut d = StewartData::default();
            g.ik_jacobian(&pose, &mut d).unwrap();
            let j = *d.jacobian();
            let h = 1e-6;
            for c in 0..6 {
                let perturb = |s: f64| {
                    let mut p = pose;
                    if c < 3 {
                        p.position[c] += s * h;
                    } else {
                        let mut w = Vector3::zeros();
                        w[c - 3] = s * h;
                        p.rotation = Rotation3::from_scaled_axis(w).matrix() * p.rotation;
                    }
                    let mut dd = StewartData::default();
                    g.inverse_kinematics(&p, &mut dd).unwrap();
                    *dd.legs()
                };
                let (lp, lm) = (perturb(1.0), perturb(-1.0));
                for r in 0..6 {
                    let fd = (lp[r] - lm[r]) / (2.0 * h);
                    prop_assert!(
                        (fd - j[(r, c)]).abs() < 5e-8,
                        "J[{}][{}] = {} vs {}",
                        r,
                        c,
                        j[(r, c)],
                        fd
                    );
                }
            }
            Ok(())
        })
        .unwrap();
}

#[test]
fn far_guess_and_unreachable_legs_end_in_bounded_time() {
    let g = StewartGeometry::default();
    let mut d = StewartData::default();
    let target = PlatformPose::from_xyz_rpy([0.1, -0.05, 1.1], [0.1, -0.2, 0.15]).unwrap();
    g.inverse_kinematics(&target, &mut d).unwrap();
    let legs = *d.legs();
    let far = PlatformPose::from_xyz_rpy([-0.3, 0.3, 0.7], [-0.5, 0.5, -0.6]).unwrap();
    match g.forward_kinematics(&legs, &far, &mut d) {
        Ok((p, _)) => {
            // Converged: then to a pose with exactly these legs.
            g.inverse_kinematics(&p, &mut d).unwrap();
            for (got, want) in d.legs().iter().zip(&legs) {
                assert!((got - want).abs() < 1e-12);
            }
        }
        Err(e) => assert!(matches!(e, KinematicsError::NotConverged { .. }), "{e}"),
    }
    // Legs far too long for any pose with these anchors' spacing, and wildly unequal.
    let impossible = [0.3, 3.0, 0.3, 3.0, 0.3, 3.0];
    let opts = FkOptions {
        tolerance: 1e-12,
        max_iterations: 40,
    };
    let e = g
        .forward_kinematics_with(&impossible, &PlatformPose::home(), &mut d, opts)
        .unwrap_err();
    match e {
        KinematicsError::NotConverged {
            iterations,
            residual,
        } => {
            assert_eq!(iterations, 40);
            assert!(residual > 1e-6);
        }
        other => panic!("{other}"),
    }
    assert!(e.to_string().contains("did not converge"));
}

#[test]
fn bad_inputs_are_typed_errors() {
    let g = StewartGeometry::default();
    let mut d = StewartData::default();
    let home = PlatformPose::home();
    assert!(matches!(
        g.forward_kinematics(&[1.0, 1.0, f64::NAN, 1.0, 1.0, 1.0], &home, &mut d),
        Err(KinematicsError::Input(zd_core::InputError::NotFinite {
            index: 2,
            ..
        }))
    ));
    assert!(g
        .forward_kinematics(&[1.0, 1.0, -1.0, 1.0, 1.0, 1.0], &home, &mut d)
        .is_err());
    let mut bad = home;
    bad.position.z = f64::INFINITY;
    assert!(g.inverse_kinematics(&bad, &mut d).is_err());
    assert!(PlatformPose::from_xyz_rpy([0.0, 0.0, f64::NAN], [0.0; 3]).is_err());
    let opts = FkOptions {
        tolerance: -1.0,
        max_iterations: 5,
    };
    assert!(g
        .forward_kinematics_with(&[1.0; 6], &home, &mut d, opts)
        .is_err());
    let line = [0.0, 1.0, 2.0, 3.0, 4.0, 5.0].map(|x| Vector3::new(x, 0.0, 0.0));
    assert!(StewartGeometry::new(line, *g.platform_anchors()).is_err());
    let mut nan = *g.base_anchors();
    nan[3].y = f64::NAN;
    assert!(matches!(
        StewartGeometry::new(nan, *g.platform_anchors()),
        Err(KinematicsError::Input(zd_core::InputError::NotFinite {
            index: 3,
            ..
        }))
    ));
    assert!(g.with_leg_limits(1.0, 0.5).is_err());
    assert_eq!(
        g.with_leg_limits(0.8, 1.5)
            .unwrap()
            .leg_limits()
            .unwrap()
            .max,
        1.5
    );
    // A pose where a leg has zero length.
    let custom = StewartGeometry::new(*g.base_anchors(), *g.base_anchors()).unwrap();
    let zero = PlatformPose {
        position: Vector3::zeros(),
        rotation: Matrix3::identity(),
    };
    assert!(custom.inverse_kinematics(&zero, &mut d).is_err());
}
