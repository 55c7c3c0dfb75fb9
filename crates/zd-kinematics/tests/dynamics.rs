//! The chain's dynamics from its URDF inertials against Pinocchio's (the
//! numbers of `fixtures/dynamics_arm.pinocchio.json`, written by
//! `fixtures/pinocchio_reference.py`), and the identities any mass matrix
//! and bias force must meet.

use nalgebra::{DMatrix, DVector, Vector3};
use zd_kinematics::serial::{ChainSpec, SerialChain, STANDARD_GRAVITY};

const URDF: &str = include_str!("fixtures/dynamics_arm.urdf");
const REFERENCE: &str = include_str!("fixtures/dynamics_arm.pinocchio.json");

fn arm() -> SerialChain {
    SerialChain::from_urdf_str(URDF, &ChainSpec::new(Some("base"), Some("tip"))).unwrap()
}

fn mass(chain: &SerialChain, q: &[f64]) -> DMatrix<f64> {
    let n = chain.dof();
    let mut out = vec![0.0; n * n];
    chain.mass_matrix(&mut chain.data(), q, &mut out).unwrap();
    DMatrix::from_row_slice(n, n, &out)
}

fn bias(chain: &SerialChain, q: &[f64], v: &[f64], g: &Vector3<f64>) -> DVector<f64> {
    let mut out = vec![0.0; chain.dof()];
    chain
        .bias_forces(&mut chain.data(), q, v, g, &mut out)
        .unwrap();
    DVector::from_vec(out)
}

fn numbers(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn mass_matrix_and_bias_forces_equal_pinocchios() {
    let chain = arm();
    assert_eq!(chain.joint_names(), ["j1", "j2", "j3", "j4"]);
    let reference: serde_json::Value = serde_json::from_str(REFERENCE).unwrap();
    for case in reference["cases"].as_array().unwrap() {
        let (q, v) = (numbers(&case["q"]), numbers(&case["v"]));
        let m = mass(&chain, &q);
        let m_ref = DMatrix::from_row_slice(4, 4, &numbers(&case["mass_matrix"]));
        assert!((&m - &m_ref).amax() < 1e-9, "M {m} vs {m_ref}");
        let b = bias(&chain, &q, &v, &STANDARD_GRAVITY);
        let b_ref = DVector::from_vec(numbers(&case["bias"]));
        assert!((&b - &b_ref).amax() < 1e-9, "b {b} vs {b_ref}");
        let g = bias(&chain, &q, &[0.0; 4], &STANDARD_GRAVITY);
        let g_ref = DVector::from_vec(numbers(&case["gravity"]));
        assert!((&g - &g_ref).amax() < 1e-9, "g {g} vs {g_ref}");
    }
}

#[test]
fn the_kinetic_energy_changes_by_the_power_of_the_forces() {
    // d/dt (½ vᵀMv) = vᵀ(τ − g) for τ = M·a + b: checked along a short
    // step by central differences (the identity Ṁ − 2C skew behind it).
    let chain = arm();
    let (q, v, a) = (
        [0.3, -0.4, 0.05, 0.9],
        [0.7, -1.1, 0.2, 1.3],
        [0.5, 0.2, -0.3, 0.1],
    );
    let energy = |t: f64| {
        let qt: Vec<f64> = (0..4)
            .map(|i| q[i] + v[i] * t + 0.5 * a[i] * t * t)
            .collect();
        let vt = DVector::from_iterator(4, (0..4).map(|i| v[i] + a[i] * t));
        0.5 * vt.dot(&(mass(&chain, &qt) * &vt))
    };
    let h = 1e-5;
    let rate = (energy(h) - energy(-h)) / (2.0 * h);
    let none = Vector3::zeros();
    let tau = mass(&chain, &q) * DVector::from_row_slice(&a) + bias(&chain, &q, &v, &none);
    let power = DVector::from_row_slice(&v).dot(&tau);
    assert!(
        (rate - power).abs() < 1e-8 * power.abs().max(1.0),
        "{rate} vs {power}"
    );
}

#[test]
fn the_mass_matrix_is_symmetric_positive_definite_and_bias_is_quadratic() {
    let chain = arm();
    let q = [-0.7, 1.1, 0.12, -2.0];
    let m = mass(&chain, &q);
    assert!((&m - m.transpose()).amax() < 1e-15);
    assert!(m.clone().cholesky().is_some());
    let none = Vector3::zeros();
    let v = [0.4, -0.3, 0.1, 0.8];
    let v2: Vec<f64> = v.iter().map(|x| 2.0 * x).collect();
    let (b1, b2) = (bias(&chain, &q, &v, &none), bias(&chain, &q, &v2, &none));
    assert!((b2 - 4.0 * &b1).amax() < 1e-12 * b1.amax().max(1.0));
}

#[test]
fn a_chain_without_inertials_says_so() {
    let chain = SerialChain::planar(&[1.0, 1.0]).unwrap();
    let mut out = [0.0; 4];
    let e = chain
        .mass_matrix(&mut chain.data(), &[0.0, 0.0], &mut out)
        .unwrap_err();
    assert!(e.to_string().contains("no inertials"), "{e}");
    let bad = URDF.replace("<mass value=\"1.1\"/>", "<mass value=\"heavy\"/>");
    let chain =
        SerialChain::from_urdf_str(&bad, &ChainSpec::new(Some("base"), Some("tip"))).unwrap();
    let e = chain.check_inertia().unwrap_err().to_string();
    assert!(
        e.contains("link \"l3\": <inertial> value is missing or not a finite number"),
        "{e}"
    );
    assert!(e.contains("line "), "{e}");
}

#[test]
fn dynamics_read_the_frames_of_the_last_kinematics() {
    // A loop that has measured the arm (its Jacobian) gets the same mass
    // matrix and bias forces as from the configuration, without a second
    // forward kinematics; before any, it is told so.
    let chain = arm();
    let (q, v) = ([0.4, -0.2, 0.1, 1.3], [0.5, 0.3, -0.2, 0.9]);
    let mut data = chain.data();
    let (mut m, mut b) = ([0.0; 16], [0.0; 4]);
    let e = chain
        .dynamics(&mut data, &v, &STANDARD_GRAVITY, &mut m, &mut b)
        .unwrap_err();
    assert!(e.to_string().contains("no forward kinematics yet"), "{e}");
    chain.compute_jacobian(&mut data, &q).unwrap();
    chain
        .dynamics(&mut data, &v, &STANDARD_GRAVITY, &mut m, &mut b)
        .unwrap();
    assert_eq!(DMatrix::from_row_slice(4, 4, &m), mass(&chain, &q));
    assert_eq!(
        DVector::from_row_slice(&b),
        bias(&chain, &q, &v, &STANDARD_GRAVITY)
    );
}
