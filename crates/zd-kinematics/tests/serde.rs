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
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    for i in 0..6 {
        value["base"][i] = serde_json::json!([i as f64, 0.0, 0.0]);
    }
    let e = serde_json::from_value::<StewartGeometry>(value).unwrap_err();
    assert!(
        e.to_string().contains("the six anchors lie on one line"),
        "{e}"
    );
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
