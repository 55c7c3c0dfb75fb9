//! Every malformed URDF gives a typed error naming what and where.

use zd_kinematics::{ChainSpec, KinematicsError, SerialChain};

fn load(text: &str) -> Result<SerialChain, KinematicsError> {
    SerialChain::from_urdf_str(text, &ChainSpec::default()).map_err(KinematicsError::without_line)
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
    // A single link (a cube, as ROS loads it): a chain without joints.
    let chain = load(&robot("<link name=\"a\"/>")).unwrap();
    assert_eq!((chain.dof(), chain.tip_link()), (0, "a"));
    // No links at all.
    let e = load("<robot name=\"r\"></robot>").unwrap_err();
    assert!(e.to_string().contains("no <link> elements"), "{e}");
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
fn mimics_of_joints_off_the_chain_load_as_independent_joints() {
    let mimic = |of: &str| format!("{LIMIT}<mimic joint=\"{of}\"/>");
    // Mimics a joint that does not exist (urdfdom loads it).
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/>{}{}",
        joint("j1", "revolute", "a", "b", LIMIT),
        joint("j2", "revolute", "b", "c", &mimic("ghost"))
    ));
    let chain = load(&t).unwrap();
    assert_eq!(chain.dof(), 2);
    assert_eq!(chain.warnings().len(), 1);
    assert!(chain.warnings()[0].contains("\"j2\" mimics \"ghost\", which does not exist"));
    // Mimics a joint off the chain (a gripper's other finger).
    let t = robot(&format!(
        "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/><link name=\"d\"/>{}{}{}",
        joint("j1", "revolute", "a", "b", LIMIT),
        joint("j2", "revolute", "b", "c", &mimic("side")),
        joint("side", "revolute", "a", "d", LIMIT)
    ));
    let chain = SerialChain::from_urdf_str(&t, &ChainSpec::new(None, Some("c"))).unwrap();
    assert_eq!((chain.dof(), chain.joint_names()), (2, vec!["j1", "j2"]));
    assert!(chain.warnings()[0].contains("not a movable joint of the chain"));
    // A mimic of a mimic (on the chain) is still refused, whatever the order.
    for (second, third) in [("j1", "j2"), ("j3", "j1")] {
        let t = robot(&format!(
            "<link name=\"a\"/><link name=\"b\"/><link name=\"c\"/><link name=\"d\"/>{}{}{}",
            joint("j1", "revolute", "a", "b", LIMIT),
            joint("j2", "revolute", "b", "c", &mimic(second)),
            joint("j3", "revolute", "c", "d", &mimic(third))
        ));
        let e = load(&t).unwrap_err();
        assert!(e.to_string().contains("itself a mimic"), "{e}");
    }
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
    // urdfdom loads it; pybullet reads it as "no limits" (cube_no_rotation.urdf).
    let chain = load(&t).unwrap();
    assert_eq!(chain.joint_limits()[0].lower, None);
    assert!(
        chain.warnings()[0].contains("lower limit 1 above upper limit -1"),
        "{:?}",
        chain.warnings()
    );
}

/// What ROS's parser reads must load: content kinematics does not need
/// never makes a load fail (patterns met in iCub, Romeo, pybullet files).
#[test]
fn non_kinematic_content_never_fails_a_load() {
    let j = joint("j", "revolute", "a", "b", LIMIT);
    let bodies = [
        // A texture without a filename, a material at the top level.
        "<material name=\"m\"><texture/></material><link name=\"a\"><visual><geometry><box size=\"1 1 1\"/></geometry><material name=\"m\"><texture/></material></visual></link><link name=\"b\"/>",
        // A mesh scale with 4 numbers, an unknown geometry type.
        "<link name=\"a\"><collision><geometry><mesh filename=\"x.stl\" scale=\"1 1 1 1\"/></geometry></collision></link><link name=\"b\"><visual><geometry><cdf filename=\"y\"/></geometry></visual></link>",
        // gazebo and transmission blocks, unknown elements, sub-elements twice.
        "<gazebo reference=\"a\"><mu1>0.2</mu1></gazebo><transmission name=\"t\"><type>x</type></transmission><link name=\"a\"><inertial/><inertial/></link><link name=\"b\"/><ros2_control name=\"c\"/>",
    ];
    for body in bodies {
        let chain = load(&robot(&format!("{body}{j}"))).unwrap_or_else(|e| panic!("{body}: {e}"));
        assert_eq!(chain.dof(), 1);
    }
    // A joint's sub-element given twice: the first counts, as in urdfdom.
    let twice = robot("<link name=\"a\"/><link name=\"b\"/><joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><origin xyz=\"1 0 0\"/><origin xyz=\"5 0 0\"/><axis xyz=\"0 0 1\"/><axis xyz=\"1 0 0\"/><limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/><dynamics damping=\"1\"/></joint>");
    let chain = load(&twice).unwrap();
    assert_eq!(chain.joints()[0].origin.translation.x, 1.0);
    assert_eq!(chain.joints()[0].axis.z, 1.0);
}

#[test]
fn deep_nesting_and_xacro_are_one_line_errors() {
    let depth = 20_000;
    let deep = format!(
        "<robot name=\"r\"><link name=\"a\">{}{}</link></robot>",
        "<x>".repeat(depth),
        "</x>".repeat(depth)
    );
    let e = SerialChain::from_urdf_str(&deep, &ChainSpec::default()).unwrap_err();
    assert!(e.to_string().contains("nested deeper than 500"), "{e}");
    for text in [
        "<robot name=\"r\">\n<link name=\"${prefix}base\"/></robot>",
        "<robot name=\"r\" xmlns:xacro=\"http://www.ros.org/wiki/xacro\">\n<xacro:property name=\"l\" value=\"1\"/></robot>",
    ] {
        let e = SerialChain::from_urdf_str(text, &ChainSpec::default()).unwrap_err().to_string();
        assert!(e.contains("line 2") && e.contains("xacro") && e.contains("expand it first"), "{e}");
    }
    // Errors about an element carry its line.
    let t = "<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/><axis xyz=\"0 0 0\"/></joint></robot>";
    let e = SerialChain::from_urdf_str(t, &ChainSpec::default()).unwrap_err();
    assert_eq!(
        e.to_string(),
        "line 4: joint \"j\" is movable but its axis is zero"
    );
}

/// A velocity limit of NaN is no number: refused naming the joint (it read
/// as "no limit" before, so `limits.velocity = "urdf"` said the joint had
/// none); an absent or zero velocity stays "no limit".
#[test]
fn a_nan_velocity_limit_is_refused_naming_the_joint() {
    let with = |v: &str| {
        robot(&format!(
            "<link name=\"a\"/><link name=\"b\"/>{}",
            joint(
                "elbow",
                "revolute",
                "a",
                "b",
                &format!("<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"{v}\"/>")
            )
        ))
    };
    let e = load(&with("nan")).unwrap_err().to_string();
    assert!(
        e.contains("joint \"elbow\": limit velocity is not finite"),
        "{e}"
    );
    let chain = load(&with("0")).unwrap();
    assert_eq!(chain.joint_limits()[0].velocity, None);
    let chain = load(&with("2.5")).unwrap();
    assert_eq!(chain.joint_limits()[0].velocity, Some(2.5));
}
