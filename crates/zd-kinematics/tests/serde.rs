//! Serde round trips (feature `serde`): what is read back is validated.
#![cfg(feature = "serde")]

use zd_kinematics::stewart::{PlatformPose, StewartGeometry};
use zd_kinematics::Task;

#[test]
fn a_geometry_round_trips_and_a_degenerate_one_is_refused() {
    let g = StewartGeometry::default()
        .with_leg_limits(0.9, 1.6)
        .unwrap();
    let json = serde_json::to_string(&g).unwrap();
    let back: StewartGeometry = serde_json::from_str(&json).unwrap();
    assert_eq!(back, g);
    assert!(json.contains("\"leg_limits\":[0.9,1.6]"), "{json}");
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    for i in 0..6 {
        value["base_anchors"][i] = serde_json::json!([i as f64, 0.0, 0.0]);
    }
    let e = serde_json::from_value::<StewartGeometry>(value).unwrap_err();
    assert!(
        e.to_string().contains("the six anchors lie on one line"),
        "{e}"
    );
}

#[test]
fn the_written_form_is_the_scenario_table_and_names_the_key() {
    // One key left out is the paper's; the serde form's first names read too.
    let g: StewartGeometry = serde_json::from_str(r#"{"leg_limits": [0.9, 1.6]}"#).unwrap();
    assert_eq!(
        g,
        StewartGeometry::default()
            .with_leg_limits(0.9, 1.6)
            .unwrap()
    );
    let base = serde_json::to_value(StewartGeometry::default().base_anchors()).unwrap();
    let old: StewartGeometry = serde_json::from_value(serde_json::json!({ "base": base })).unwrap();
    assert_eq!(old, StewartGeometry::default());
    for (text, message) in [
        (
            r#"{"base_anchors": [[0, 0, 0]]}"#,
            "base_anchors: needs 6 anchors, got 1",
        ),
        (
            r#"{"platform_anchors": [[0,0,0],[1,0,0],[0,1,0],[1,1,0],[2,0,0],[0,2]]}"#,
            "platform_anchors[5]: needs [x, y, z], got 2 values",
        ),
        (
            r#"{"leg_limits": [1.0]}"#,
            "leg_limits: needs [min, max], got 1 values",
        ),
        (
            r#"{"leg_limits": [2.0, 1.0]}"#,
            "leg_limits: leg limits = 2 is invalid",
        ),
        (r#"{"legs": 6}"#, "unknown field `legs`"),
    ] {
        let e = serde_json::from_str::<StewartGeometry>(text)
            .unwrap_err()
            .to_string();
        assert!(e.contains(message), "{text}: {e}");
    }
}

#[test]
fn tasks_and_poses_round_trip() {
    assert_eq!(serde_json::to_string(&Task::Pose).unwrap(), "\"pose\"");
    assert_eq!(
        serde_json::from_str::<Task>("\"planar\"").unwrap(),
        Task::Planar
    );
    let p = PlatformPose::from_xyz_rpy([0.1, 0.0, 1.0], [0.0, 0.1, 0.2]).unwrap();
    let back: PlatformPose = serde_json::from_str(&serde_json::to_string(&p).unwrap()).unwrap();
    assert_eq!(back, p);
}
