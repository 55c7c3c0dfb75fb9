//! `zd kinematics`: description, evaluation JSON, errors.

mod common;
use common::{robot, zd};

#[test]
fn evaluates_planar5_as_its_closed_form() {
    let urdf = robot("planar5.urdf");
    let out = zd(&[
        "kinematics",
        "--urdf",
        &urdf,
        "--q",
        "0.1,0.2,-0.3,0.4,0.5",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let q = [0.1, 0.2, -0.3, 0.4, 0.5];
    let (mut phi, mut x, mut y) = (0.0, 0.0, 0.0);
    for qi in q {
        phi += qi;
        x += f64::cos(phi);
        y += f64::sin(phi);
    }
    assert!((v["position"][0].as_f64().unwrap() - x).abs() < 1e-12);
    assert!((v["position"][1].as_f64().unwrap() - y).abs() < 1e-12);
    assert_eq!(v["joints"][4], "joint5");
    assert_eq!(v["rotation"].as_array().unwrap().len(), 3);
    let jac = v["jacobian"].as_array().unwrap();
    assert_eq!(jac.len(), 6);
    assert_eq!(jac[0].as_array().unwrap().len(), 5);
    assert!(
        (jac[0][0].as_f64().unwrap() + y).abs() < 1e-12,
        "∂x/∂θ1 = −y"
    );
    assert_eq!(jac[5][2], 1.0);
}

#[test]
fn describes_the_panda_and_a_sub_chain() {
    let urdf = robot("panda.urdf");
    let out = zd(&["kinematics", "--urdf", &urdf, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dof"], 7);
    assert_eq!(v["joints"][3]["upper"], -0.0698);
    assert_eq!(v["joints"][0]["type"], "revolute");
    let out = zd(&[
        "kinematics",
        "--urdf",
        &urdf,
        "--base",
        "panda_link2",
        "--tip",
        "panda_link5",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dof"], 3);
    let text = String::from_utf8(zd(&["kinematics", "--urdf", &urdf]).stdout).unwrap();
    assert!(
        text.contains("panda_joint7") && text.contains("[-3.0718, -0.0698]"),
        "{text}"
    );
}

#[test]
fn errors_exit_2_with_one_line() {
    let urdf = robot("planar5.urdf");
    let bad = std::env::temp_dir().join("zd-cli-test-broken.urdf");
    std::fs::write(&bad, "<robot name='x'><link name='a'>").unwrap();
    let bad = bad.display().to_string();
    for (args, needle) in [
        (
            vec!["kinematics", "--urdf", &urdf, "--q", "1,2"],
            "5 actuated joints",
        ),
        (
            vec!["kinematics", "--urdf", &urdf, "--q", "1,2,x,4,5"],
            "entry 3",
        ),
        (
            vec!["kinematics", "--urdf", &urdf, "--q", "1,2,nan,4,5"],
            "not finite",
        ),
        (
            vec!["kinematics", "--urdf", "/no/such.urdf"],
            "/no/such.urdf",
        ),
        (
            vec!["kinematics", "--urdf", &urdf, "--tip", "link9"],
            "link9",
        ),
        (vec!["kinematics", "--urdf", &bad], "invalid URDF"),
    ] {
        let out = zd(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// A mimic joint is listed with the others but takes no `--q` value: the
/// JSON marks it (`"actuated": false`, and the `actuated` list holds only
/// the joints `--q` takes), and the text numbers only the actuated ones.
#[test]
fn mimic_joints_are_marked_as_not_actuated() {
    let urdf = common::repo().join("tests/robots/arm3-mimic.urdf");
    let urdf = urdf.to_str().unwrap();
    let v = common::json(&["kinematics", "--urdf", urdf, "--json"]);
    assert_eq!(v["dof"], 4);
    assert_eq!(v["joints"].as_array().unwrap().len(), 5);
    assert_eq!(
        v["actuated"],
        serde_json::json!(["j1", "j2", "j3", "finger_left_joint"])
    );
    let flags: Vec<bool> = v["joints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["actuated"].as_bool().unwrap())
        .collect();
    assert_eq!(flags, [true, true, true, true, false]);
    assert_eq!(v["joints"][4]["mimics"], "finger_left_joint");
    // --q takes the four actuated joints.
    let out = zd(&["kinematics", "--urdf", urdf, "--q", "0,0.1,0.2,0.01"]);
    assert!(out.status.success());
    let text = String::from_utf8(zd(&["kinematics", "--urdf", urdf]).stdout).unwrap();
    let last = text.lines().last().unwrap();
    assert!(
        last.trim_start().starts_with("-  finger_right_joint"),
        "{text}"
    );
    assert!(text.contains("  4  finger_left_joint"), "{text}");
}
