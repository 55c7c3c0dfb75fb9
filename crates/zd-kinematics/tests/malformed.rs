//! Every malformed URDF gives a typed error naming what and where.

use zd_kinematics::{ChainSpec, KinematicsError, SerialChain};

fn load(text: &str) -> Result<SerialChain, KinematicsError> {
    SerialChain::from_urdf_str(text, &ChainSpec::default())
}

fn robot(body: &str) -> String {
    format!("<?xml version=\"1.0\"?><robot name=\"r\">{body}</robot>")
}

fn joint(name: &str, kind: &str, parent: &str, child: &str, extra: &str) -> String {
    format!("<joint name=\"{name}\" type=\"{kind}\"><parent link=\"{parent}\"/><child link=\"{child}\"/>{extra}</joint>")
}

const LIMIT: &str = "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";

#[test]
fn broken_xml() {
    for text in [
        "",
        "<robot",
        "<robot name='r'><link name='a'></robot>",
        "not xml at all",
        "<robot name='r'><link/></robot>",
    ] {
        let e = load(text).unwrap_err();
        assert!(matches!(e, KinematicsError::Urdf { .. }), "{text:?}: {e:?}");
        assert!(!e.to_string().contains('\n'));
    }
}

#[test]
fn missing_link() {
    let t = robot(&format!(
        "<link name=\"a\"/>{}",
        joint("j", "revolute", "a", "ghost", LIMIT)
    ));
    assert_eq!(
        load(&t).unwrap_err(),
        KinematicsError::MissingLink {
            joint: "j".into(),
            role: "child",
            link: "ghost".into()
        }
    );
}

#[test]
fn cycle() {
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/>{}{}",
        joint("j1", "revolute", "a", "b", LIMIT),
        joint("j2", "revolute", "b", "a", LIMIT)
    ));
    assert!(matches!(
        load(&t).unwrap_err(),
        KinematicsError::Cycle { .. }
    ));
}

#[test]
fn duplicate_names_and_two_parents() {
    let t = robot("<link name=\"a\"/><link name=\"a\"/>");
    assert_eq!(
        load(&t).unwrap_err(),
        KinematicsError::DuplicateLink { name: "a".into() }
    );
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>{}{}",
        joint("j", "revolute", "a", "b", LIMIT),
        joint("j", "revolute", "b", "c", LIMIT)
    ));
    assert_eq!(
        load(&t).unwrap_err(),
        KinematicsError::DuplicateJoint { name: "j".into() }
    );
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>{}{}",
        joint("j1", "revolute", "a", "c", LIMIT),
        joint("j2", "revolute", "b", "c", LIMIT)
    ));
    assert!(matches!(
        load(&t).unwrap_err(),
        KinematicsError::MultipleParents { .. }
    ));
}

#[test]
fn tip_not_below_base_unknown_and_ambiguous_ends() {
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>{}{}",
        joint("j1", "revolute", "a", "b", LIMIT),
        joint("j2", "revolute", "a", "c", LIMIT)
    ));
    let e = load(&t).unwrap_err();
    assert_eq!(
        e,
        KinematicsError::AmbiguousTip {
            base: "a".into(),
            candidates: vec!["b".into(), "c".into()]
        }
    );
    assert!(e.to_string().contains("b, c"));
    let spec = ChainSpec::new(Some("b"), Some("c"));
    assert!(matches!(
        SerialChain::from_urdf_str(&t, &spec).unwrap_err(),
        KinematicsError::TipNotBelowBase { .. }
    ));
    let spec = ChainSpec::new(None, Some("nope"));
    assert_eq!(
        SerialChain::from_urdf_str(&t, &spec).unwrap_err(),
        KinematicsError::UnknownLink {
            name: "nope".into()
        }
    );
    let spec = ChainSpec::new(Some("a"), Some("c"));
    assert_eq!(SerialChain::from_urdf_str(&t, &spec).unwrap().dof(), 1);
    // Two roots.
    let t = robot("<link name=\"a\"/><link name=\"b\"/>");
    assert!(matches!(
        load(&t).unwrap_err(),
        KinematicsError::AmbiguousRoot { .. }
    ));
    // A single link: no tip below the base.
    let t = robot("<link name=\"a\"/>");
    assert!(matches!(
        load(&t).unwrap_err(),
        KinematicsError::AmbiguousTip { .. }
    ));
}

#[test]
fn zero_axis_on_a_movable_joint() {
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/>{}",
        joint(
            "j",
            "revolute",
            "a",
            "b",
            &format!("<axis xyz=\"0 0 0\"/>{LIMIT}")
        )
    ));
    assert_eq!(
        load(&t).unwrap_err(),
        KinematicsError::ZeroAxis { joint: "j".into() }
    );
    // A fixed joint with a zero axis is fine.
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>{}{}",
        joint("f", "fixed", "a", "b", "<axis xyz=\"0 0 0\"/>"),
        joint("j", "revolute", "b", "c", LIMIT)
    ));
    assert_eq!(load(&t).unwrap().dof(), 1);
}

#[test]
fn nan_in_an_origin_or_axis() {
    for (extra, field) in [
        ("<origin xyz=\"0 NaN 0\" rpy=\"0 0 0\"/>", "origin xyz"),
        ("<origin xyz=\"0 0 0\" rpy=\"0 inf 0\"/>", "origin rpy"),
        ("<axis xyz=\"0 nan 1\"/>", "axis"),
    ] {
        let t = robot(&format!(
            "<link name=\"a\"/><link name=\"b\"/>{}",
            joint("j", "revolute", "a", "b", &format!("{extra}{LIMIT}"))
        ));
        match load(&t) {
            Err(KinematicsError::NonFiniteValue { joint, field: f }) => {
                assert_eq!((joint.as_str(), f), ("j", field));
            }
            // The parser itself may refuse the number: also a typed error.
            Err(KinematicsError::Urdf { .. }) => {}
            other => panic!("{extra}: {other:?}"),
        }
    }
}

#[test]
fn floating_and_planar_joints_in_the_chain() {
    for kind in ["floating", "planar"] {
        let t = robot(&format!(
            "<link name=\"a\"/><link name=\"b\"/>{}",
            joint("j", kind, "a", "b", "")
        ));
        assert_eq!(
            load(&t).unwrap_err(),
            KinematicsError::UnsupportedJoint {
                joint: "j".into(),
                kind: kind.into()
            }
        );
    }
}

#[test]
fn unsupported_mimics() {
    let mimic = |of: &str| format!("{LIMIT}<mimic joint=\"{of}\"/>");
    // Mimics a joint that does not exist.
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>{}{}",
        joint("j1", "revolute", "a", "b", LIMIT),
        joint("j2", "revolute", "b", "c", &mimic("ghost"))
    ));
    let e = load(&t).unwrap_err();
    assert!(
        matches!(&e, KinematicsError::UnsupportedMimic { joint, .. } if joint == "j2"),
        "{e}"
    );
    // Mimics a joint off the chain.
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/><link name=\"d\"/>{}{}{}",
        joint("j1", "revolute", "a", "b", LIMIT),
        joint("j2", "revolute", "b", "c", &mimic("side")),
        joint("side", "revolute", "a", "d", LIMIT)
    ));
    let e = SerialChain::from_urdf_str(&t, &ChainSpec::new(None, Some("c"))).unwrap_err();
    assert!(
        e.to_string().contains("not a movable joint of the chain"),
        "{e}"
    );
    // A mimic of a mimic.
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/><link name=\"d\"/>{}{}{}",
        joint("j1", "revolute", "a", "b", LIMIT),
        joint("j2", "revolute", "b", "c", &mimic("j1")),
        joint("j3", "revolute", "c", "d", &mimic("j2"))
    ));
    assert!(load(&t).unwrap_err().to_string().contains("itself a mimic"));
}

#[test]
fn inverted_limits() {
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/>{}",
        joint(
            "j",
            "revolute",
            "a",
            "b",
            "<limit lower=\"1\" upper=\"-1\" effort=\"1\" velocity=\"1\"/>"
        )
    ));
    assert!(matches!(
        load(&t).unwrap_err(),
        KinematicsError::InvalidLimits { .. }
    ));
}
