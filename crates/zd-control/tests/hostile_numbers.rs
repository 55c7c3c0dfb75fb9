//! NaN and infinity wherever a user can put a number: a typed error at the
//! boundary whose message names the field, and trackers left as they were.

use nalgebra::{Isometry3, Vector3};
use zd_control::path::{Circle, Clover, CylinderRose, DesiredPath, Line, Lissajous, Waypoints};
use zd_control::{
    example1, example2, run_closed_loop, Algorithm, Derivative, RunOptions, SerialTracker,
    StewartTracker,
};
use zd_kinematics::stewart::{PlatformPose, StewartGeometry};
use zd_kinematics::SerialChain;

/// The message of `r`'s error, which must exist and name `field`.
fn names<T, E: std::fmt::Display>(r: Result<T, E>, field: &str) {
    let msg = match r {
        Ok(_) => panic!("{field}: accepted a non-finite value"),
        Err(e) => e.to_string(),
    };
    assert!(!msg.contains('\n'), "{field}: one line: {msg}");
    assert!(msg.contains(field), "{field}: the message names it: {msg}");
}

#[test]
fn every_numeric_input_is_checked_and_named() {
    let zd3 = "ZD-III".parse::<Algorithm>().unwrap();
    let origin = Vector3::zeros();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        let nan3 = Vector3::new(0.0, bad, 0.0);
        // τ and h.
        let mut c = example1::config(zd3, Derivative::Known, bad);
        names(SerialTracker::new(example1::chain(), c), "tau");
        c = example1::config(zd3, Derivative::Known, 0.01);
        c.law.h = bad;
        names(SerialTracker::new(example1::chain(), c), "h");
        // θ0 and θ_k.
        let mut t = SerialTracker::new(
            example1::chain(),
            example1::config(zd3, Derivative::Known, 0.01),
        )
        .unwrap();
        let opts = RunOptions {
            duration: 0.5,
            record_trace: false,
            tolerance: None,
            ..RunOptions::default()
        };
        names(
            run_closed_loop(&mut t, &example1::path(), &[0.1, bad, 0.1, 0.1, 0.1], opts),
            "theta0",
        );
        let mut next = [0.0; 5];
        names(
            t.step(&example1::path().sample(0.0), &[bad; 5], &mut next),
            "theta",
        );
        // Desired samples.
        let mut s = example1::path().sample(0.0);
        s.position.y = bad;
        names(
            t.step(&s, &example1::theta0(), &mut next),
            "desired position",
        );
        let mut s = example1::path().sample(0.0);
        s.velocity.x = bad;
        names(
            t.step(&s, &example1::theta0(), &mut next),
            "desired velocity",
        );
        // Path parameters.
        names(Circle::new(nan3, 1.0, 1.0), "center");
        names(Circle::new(origin, bad, 1.0), "radius");
        names(Clover::new(origin, 1.0, bad), "period");
        names(
            Lissajous::new(origin, [1.0, 1.0], [1.0, 1.0], bad, 1.0),
            "phase",
        );
        names(
            Lissajous::new(origin, [bad, 1.0], [1.0, 1.0], 0.0, 1.0),
            "amplitude x",
        );
        names(Line::new(origin, nan3, 1.0), "end");
        names(CylinderRose::new(bad, 1.0, 3.0, 1.0), "speed");
        names(
            Waypoints::from_csv(&format!("t,x,y\n0,0,0\n1,{bad},0\n")),
            "CSV line 3",
        );
        names(
            Waypoints::new(vec![0.0, 1.0], vec![origin, nan3]),
            "waypoint 2",
        );
        // Tool offset and link lengths.
        let tool = Isometry3::translation(0.0, bad, 0.0);
        names(
            SerialChain::planar(&[1.0; 3]).unwrap().with_tool(tool),
            "tool offset",
        );
        names(SerialChain::planar(&[1.0, bad]), "link length");
        // Stewart anchors, leg limits, poses and leg lengths.
        let g = StewartGeometry::default();
        let mut base = *g.base_anchors();
        base[4].z = bad;
        names(
            StewartGeometry::new(base, *g.platform_anchors()),
            "base anchor",
        );
        names(g.with_leg_limits(0.5, bad), "leg limits");
        names(
            PlatformPose::from_xyz_rpy([0.0, 0.0, bad], [0.0; 3]),
            "pose",
        );
        let mut pose = example2::pose0();
        pose.position.x = bad;
        let sc = example2::config(zd3, Derivative::Known, 0.01);
        names(
            StewartTracker::new(example2::geometry(), sc.clone(), pose),
            "initial pose position",
        );
        let mut st =
            StewartTracker::new(example2::geometry(), sc.clone(), example2::pose0()).unwrap();
        let legs = st.legs_at(&example2::pose0()).unwrap();
        let mut bad_legs = legs;
        bad_legs[2] = bad;
        let mut out = [0.0; 6];
        names(
            st.step(&example2::path().sample(0.0), &bad_legs, &mut out),
            "legs",
        );
        // The good step afterwards is a first step: nothing was stored.
        st.step(&example2::path().sample(0.0), &legs, &mut out)
            .unwrap();
        let mut fresh = StewartTracker::new(example2::geometry(), sc, example2::pose0()).unwrap();
        let mut expected = [0.0; 6];
        fresh
            .step(&example2::path().sample(0.0), &legs, &mut expected)
            .unwrap();
        assert_eq!(out, expected);
    }
}

#[test]
fn desired_samples_too_large_for_f64_are_named_as_such() {
    use zd_control::path::PathSample;
    let zd3 = "ZD-III".parse::<zd_control::Algorithm>().unwrap();
    let mut t = SerialTracker::new(
        example1::chain(),
        example1::config(zd3, Derivative::Known, 0.01),
    )
    .unwrap();
    let mut next = [0.0; 5];
    let huge = nalgebra::Vector3::new(1e308, 1e308, 0.0);
    let s = PathSample::translational(huge, -huge);
    let e = t
        .step(&s, &example1::theta0(), &mut next)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("the desired samples are too large for f64"),
        "{e}"
    );
    assert!(!e.contains("tau_xdot"), "{e}");
}
