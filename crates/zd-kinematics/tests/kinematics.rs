//! Forward kinematics, Jacobians and task maps against independent references.

use std::f64::consts::FRAC_PI_2;

use approx::assert_relative_eq;
use nalgebra::{Isometry3, Matrix3, Matrix4, Rotation3, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;
use proptest::test_runner::TestRunner;
use zd_kinematics::serial::JointKind;
use zd_kinematics::{samples, ChainSpec, SerialChain, Task};

const MIXED: &str = include_str!("fixtures/mixed.urdf");

fn runner(cases: u32) -> TestRunner {
    zd_testkit::seeded_runner(cases, 42)
}

fn planar_closed_form(q: &[f64]) -> (f64, f64) {
    let mut phi = 0.0;
    let (mut x, mut y) = (0.0, 0.0);
    for &qi in q {
        phi += qi;
        x += phi.cos();
        y += phi.sin();
    }
    (x, y)
}

#[test]
fn planar_fk_matches_closed_form_from_code_and_urdf() {
    let code = SerialChain::planar(&[1.0; 5]).unwrap();
    let urdf = SerialChain::from_urdf_str(samples::PLANAR5_URDF, &ChainSpec::default()).unwrap();
    assert_eq!(urdf.base_link(), "base");
    assert_eq!(urdf.tip_link(), "tip");
    assert_eq!(
        urdf.joint_names(),
        vec!["joint1", "joint2", "joint3", "joint4", "joint5"]
    );
    runner(64)
        .run(&prop::collection::vec(-3.0f64..3.0, 5), |q| {
            let (mut dc, mut du) = (code.data(), urdf.data());
            code.compute_jacobian(&mut dc, &q).unwrap();
            urdf.compute_jacobian(&mut du, &q).unwrap();
            let (x, y) = planar_closed_form(&q);
            prop_assert!((dc.tip_position().x - x).abs() < 1e-12);
            prop_assert!((dc.tip_position().y - y).abs() < 1e-12);
            prop_assert!(dc.tip_position().z.abs() < 1e-15);
            for (a, b) in dc.jacobian().iter().zip(du.jacobian()) {
                prop_assert!((a - b).abs() < 1e-12);
            }
            // Planar Jacobian closed form: ∂x/∂θ_j = −Σ_{i≥j} sin φ_i.
            let n = 5;
            for j in 0..n {
                let mut phi = 0.0;
                let (mut jx, mut jy) = (0.0, 0.0);
                for (i, &qi) in q.iter().enumerate() {
                    phi += qi;
                    if i >= j {
                        jx -= phi.sin();
                        jy += phi.cos();
                    }
                }
                prop_assert!((dc.jacobian()[j] - jx).abs() < 1e-12);
                prop_assert!((dc.jacobian()[n + j] - jy).abs() < 1e-12);
                // Angular rows: rotation about z only.
                prop_assert_eq!(dc.jacobian()[5 * n + j], 1.0);
            }
            Ok(())
        })
        .unwrap();
}

/// Craig's modified DH transform RotX(α)·TransX(a)·RotZ(θ)·TransZ(d).
fn mdh(a: f64, d: f64, alpha: f64, theta: f64) -> Matrix4<f64> {
    let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), alpha).to_homogeneous();
    let tx = Translation3::new(a, 0.0, 0.0).to_homogeneous();
    let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), theta).to_homogeneous();
    let tz = Translation3::new(0.0, 0.0, d).to_homogeneous();
    rx * tx * rz * tz
}

#[test]
fn panda_urdf_matches_its_published_dh_parameters() {
    let panda = samples::panda().unwrap();
    assert_eq!(panda.dof(), 7);
    assert_eq!(panda.tip_link(), "panda_hand_tcp");
    let limits = panda.joint_limits();
    assert_eq!(limits[3].lower, Some(-3.0718));
    assert_eq!(limits[5].upper, Some(3.7525));
    assert_eq!(limits[6].velocity, Some(2.61));
    let dh = [
        (0.0, 0.333, 0.0),
        (0.0, 0.0, -FRAC_PI_2),
        (0.0, 0.316, FRAC_PI_2),
        (0.0825, 0.0, FRAC_PI_2),
        (-0.0825, 0.384, -FRAC_PI_2),
        (0.0, 0.0, FRAC_PI_2),
        (0.088, 0.0, FRAC_PI_2),
    ];
    runner(64)
        .run(&prop::collection::vec(-2.5f64..2.5, 7), |q| {
            let mut data = panda.data();
            let mut t: Matrix4<f64> = Matrix4::identity();
            for (i, &(a, d, alpha)) in dh.iter().enumerate() {
                t *= mdh(a, d, alpha, q[i]);
            }
            t *= mdh(0.0, 0.107, 0.0, 0.0);
            t *= Rotation3::from_axis_angle(&Vector3::z_axis(), -std::f64::consts::FRAC_PI_4)
                .to_homogeneous();
            t *= Translation3::new(0.0, 0.0, 0.1034).to_homogeneous();
            panda.forward_kinematics(&mut data, &q).unwrap();
            let p: Vector3<f64> = data.tip_position();
            for r in 0..3 {
                prop_assert!((p[r] - t[(r, 3)]).abs() < 1e-12, "position row {}", r);
                for c in 0..3 {
                    prop_assert!((data.tip_rotation()[(r, c)] - t[(r, c)]).abs() < 1e-12);
                }
            }
            Ok(())
        })
        .unwrap();
}

/// Tip pose as a function of q, for finite differences.
fn tip(chain: &SerialChain, q: &[f64]) -> (Vector3<f64>, Matrix3<f64>) {
    let mut d = chain.data();
    chain.forward_kinematics(&mut d, q).unwrap();
    (d.tip_position(), *d.tip_rotation())
}

/// Central finite differences of the tip pose: linear and angular velocity columns.
fn fd_jacobian(chain: &SerialChain, q: &[f64]) -> Vec<[f64; 6]> {
    let h = 1e-6;
    (0..chain.dof())
        .map(|j| {
            let (mut qp, mut qm) = (q.to_vec(), q.to_vec());
            qp[j] += h;
            qm[j] -= h;
            let (pp, rp) = tip(chain, &qp);
            let (pm, rm) = tip(chain, &qm);
            let (_, r0) = tip(chain, q);
            let v = (pp - pm) / (2.0 * h);
            // Ṙ Rᵀ = [ω]×, with Ṙ by central differences.
            let s = (rp - rm) / (2.0 * h) * r0.transpose();
            let w = Vector3::new(
                s[(2, 1)] - s[(1, 2)],
                s[(0, 2)] - s[(2, 0)],
                s[(1, 0)] - s[(0, 1)],
            ) / 2.0;
            [v.x, v.y, v.z, w.x, w.y, w.z]
        })
        .collect()
}

#[test]
fn jacobians_match_finite_differences_on_every_shipped_robot() {
    let robots = [
        (
            "planar5",
            SerialChain::from_urdf_str(samples::PLANAR5_URDF, &ChainSpec::default()).unwrap(),
        ),
        ("panda", samples::panda().unwrap()),
        (
            "mixed",
            SerialChain::from_urdf_str(MIXED, &ChainSpec::default()).unwrap(),
        ),
        (
            "panda+tool",
            samples::panda()
                .unwrap()
                .with_tool(Isometry3::from_parts(
                    Translation3::new(0.01, -0.02, 0.05),
                    UnitQuaternion::from_euler_angles(0.1, 0.2, 0.3),
                ))
                .unwrap(),
        ),
    ];
    for (name, chain) in &robots {
        let n = chain.dof();
        runner(32)
            .run(&prop::collection::vec(-1.4f64..1.4, n), |q| {
                let mut data = chain.data();
                chain.compute_jacobian(&mut data, &q).unwrap();
                let fd = fd_jacobian(chain, &q);
                let jac = data.jacobian();
                // Central differences with h = 1e-6: error ~ h² + ε/h ≈ 1e-10; tolerance near √ε.
                for (c, col) in fd.iter().enumerate() {
                    for r in 0..6 {
                        let (a, b) = (jac[r * n + c], col[r]);
                        prop_assert!(
                            (a - b).abs() < 5e-8 * (1.0 + b.abs()),
                            "{} J[{}][{}] = {} vs fd {}",
                            name,
                            r,
                            c,
                            a,
                            b
                        );
                    }
                }
                Ok(())
            })
            .unwrap();
    }
}

#[test]
fn mixed_chain_reads_every_joint_feature() {
    let chain = SerialChain::from_urdf_str(MIXED, &ChainSpec::default()).unwrap();
    assert_eq!(chain.name(), "ns/mixed");
    assert_eq!(chain.base_link(), "world");
    assert_eq!(chain.tip_link(), "ns/tool");
    // The mimic joint is not an actuated coordinate.
    assert_eq!(
        chain.joint_names(),
        vec!["j_cont", "j_rev_default_axis", "j_prism"]
    );
    let joints = chain.joints();
    assert_eq!(joints.len(), 4);
    assert_eq!(joints[0].kind, JointKind::Continuous);
    assert_eq!(joints[0].axis, Vector3::z()); // normalised from (0, 0, 2)
    assert_eq!(joints[1].axis, Vector3::x()); // URDF default axis
    assert_relative_eq!(joints[2].axis, Vector3::new(1.0, 1.0, 0.0).normalize());
    assert_eq!(joints[2].kind, JointKind::Prismatic);
    assert_eq!(joints[3].mimics.as_deref(), Some("j_rev_default_axis"));
    assert_eq!(
        (joints[3].coordinate, joints[3].multiplier, joints[3].offset),
        (1, -2.0, 0.1)
    );
    let limits = chain.joint_limits();
    assert_eq!(limits[0].lower, None);
    assert_eq!(
        (limits[1].lower, limits[1].upper, limits[1].velocity),
        (Some(-1.5), Some(1.5), Some(3.0))
    );
    assert_eq!(chain.links().len(), 7);
    // Every link pose is available; the tool link is the tip.
    let mut data = chain.data();
    chain
        .forward_kinematics(&mut data, &[0.3, -0.2, 0.1])
        .unwrap();
    let last = data.link_isometry(&chain, chain.links().len() - 1).unwrap();
    assert_relative_eq!(
        last.translation.vector,
        data.tip_position(),
        epsilon = 1e-14
    );
    let first = data.link_isometry(&chain, 1).unwrap();
    assert_relative_eq!(
        first.translation.vector,
        Vector3::new(0.1, 0.2, 0.3),
        epsilon = 1e-14
    );
}

#[test]
fn file_and_string_give_the_same_model() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let from_file =
        SerialChain::from_urdf_file(format!("{dir}/robots/panda.urdf"), &ChainSpec::default())
            .unwrap();
    assert_eq!(from_file, samples::panda().unwrap());
    let err = SerialChain::from_urdf_file("/no/such/file.urdf", &ChainSpec::default()).unwrap_err();
    assert!(err.to_string().contains("/no/such/file.urdf"), "{err}");
}

/// /dev/zero has no end: read to the URDF's cap of 64 MiB and refused,
/// not read until memory runs out.
#[cfg(target_os = "linux")]
#[test]
fn a_urdf_without_end_is_refused_at_its_cap() {
    let err = SerialChain::from_urdf_file("/dev/zero", &ChainSpec::default()).unwrap_err();
    assert!(
        matches!(
            err,
            zd_kinematics::KinematicsError::File(zd_core::FileError::TooLarge { .. })
        ),
        "{err:?}"
    );
    assert_eq!(
        err.to_string(),
        "/dev/zero is larger than the 64 MiB a URDF may be"
    );
}

#[test]
fn chosen_base_and_tip_select_a_sub_chain() {
    let spec = ChainSpec::new(Some("panda_link2"), Some("panda_link6"));
    let sub = SerialChain::from_urdf_str(samples::PANDA_URDF, &spec).unwrap();
    assert_eq!(
        sub.joint_names(),
        vec![
            "panda_joint3",
            "panda_joint4",
            "panda_joint5",
            "panda_joint6"
        ]
    );
}

#[test]
fn task_maps_are_row_prefixes() {
    let panda = samples::panda().unwrap();
    let mut data = panda.data();
    panda
        .compute_jacobian(&mut data, &samples::PANDA_READY)
        .unwrap();
    assert_eq!(data.task_jacobian(Task::Planar), &data.jacobian()[..14]);
    assert_eq!(data.task_jacobian(Task::Position), &data.jacobian()[..21]);
    assert_eq!(data.task_jacobian(Task::Pose), data.jacobian());
    let mut pos = [0.0; 3];
    data.task_position(Task::Position, &mut pos);
    assert_eq!(
        pos,
        [
            data.tip_position().x,
            data.tip_position().y,
            data.tip_position().z
        ]
    );
    let m = data.jacobian_matrix();
    assert_eq!(m[(4, 2)], data.jacobian()[4 * 7 + 2]);
    assert_eq!("pose".parse::<Task>(), Ok(Task::Pose));
    assert_eq!("Pose".parse::<Task>(), Ok(Task::Pose));
    assert_eq!(
        "joint".parse::<Task>().unwrap_err().to_string(),
        "unknown task \"joint\": expected one of planar, position, pose"
    );
    for t in [Task::Planar, Task::Position, Task::Pose] {
        assert_eq!(t.to_string().parse::<Task>(), Ok(t));
    }
}

#[test]
fn bad_q_is_a_typed_error() {
    let panda = samples::panda().unwrap();
    let mut data = panda.data();
    assert!(panda.forward_kinematics(&mut data, &[0.0; 6]).is_err());
    let mut q = samples::PANDA_READY;
    q[3] = f64::NAN;
    let e = panda.compute_jacobian(&mut data, &q).unwrap_err();
    assert_eq!(e.to_string(), "q[3] is not finite");
    let planar = SerialChain::planar(&[1.0; 3]).unwrap();
    assert!(
        planar.forward_kinematics(&mut data, &[0.0; 3]).is_err(),
        "data of another chain"
    );
    assert!(SerialChain::planar(&[]).is_err());
    assert!(SerialChain::planar(&[1.0, f64::NAN]).is_err());
}

#[test]
fn generated_spatial_arms_load_with_their_joint_count() {
    for n in [1, 6, 7, 64] {
        let arm = samples::spatial_arm(n).unwrap();
        assert_eq!(arm.dof(), n);
        let mut d = arm.data();
        arm.compute_jacobian(&mut d, &vec![0.1; n]).unwrap();
        let fd = fd_jacobian(&arm, &vec![0.1; n]);
        for (c, col) in fd.iter().enumerate() {
            for (r, want) in col.iter().enumerate() {
                assert!((d.jacobian()[r * n + c] - want).abs() < 5e-8 * (1.0 + want.abs()));
            }
        }
    }
}
