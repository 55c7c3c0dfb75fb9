//! Serde round trips (feature `serde`): configs, summaries and paths, with
//! what is read back validated.
#![cfg(feature = "serde")]

use zd_control::path::{
    Circle, CylinderRose, DesiredPath, Line, Lissajous, PathOrigin, PathSpec, Waypoints,
};
use zd_control::{example1, Algorithm, Derivative, RunOptions, RunSummary, TrackerConfig};
use zd_core::Formula;

#[test]
fn configs_round_trip_and_fill_in_defaults() {
    let c = TrackerConfig::default()
        .with_algorithm("ZD-II".parse().unwrap())
        .with_derivative(Derivative::Estimated);
    let json = serde_json::to_string(&c).unwrap();
    assert!(json.contains(r#""algorithm":"ZD-II""#), "{json}");
    assert!(json.contains(r#""derivative":"estimated""#), "{json}");
    assert_eq!(serde_json::from_str::<TrackerConfig>(&json).unwrap(), c);
    // Missing keys take the defaults; an unknown algorithm says what is valid.
    let partial: TrackerConfig = serde_json::from_str(r#"{"tau": 0.002}"#).unwrap();
    assert_eq!(partial, TrackerConfig::default().with_tau(0.002));
    let e = serde_json::from_str::<TrackerConfig>(r#"{"algorithm": "ZD-9"}"#).unwrap_err();
    assert!(
        e.to_string().contains("expected one of NI, DIK, ZD-I"),
        "{e}"
    );
    let options: RunOptions = serde_json::from_str(r#"{"duration": 3.0}"#).unwrap();
    assert_eq!(options, RunOptions::new(3.0));
}

#[test]
fn a_user_formula_travels_as_its_coefficients() {
    let f = Formula::parse("3/2, -2, 1/2")
        .unwrap()
        .with_name("mine")
        .unwrap();
    let a = Algorithm::with_formula(f);
    let json = serde_json::to_string(&a).unwrap();
    assert_eq!(
        json,
        r#"{"name":"mine","coefficients":["3/2","-2","1/2"],"order":1}"#
    );
    assert_eq!(serde_json::from_str::<Algorithm>(&json).unwrap(), a);
    assert_eq!(
        serde_json::from_str::<Algorithm>(r#""NI""#).unwrap(),
        Algorithm::Newton
    );
}

#[test]
fn run_summaries_round_trip() {
    let zd3: Algorithm = "ZD-III".parse().unwrap();
    let r = example1::run(zd3, Derivative::Known, 0.01).unwrap();
    let json = serde_json::to_string(&r).unwrap();
    let back: RunSummary = serde_json::from_str(&json).unwrap();
    assert_eq!(back, r);
    let value: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!(value["verdict"], "tracked");
    assert_eq!(value["msste"].as_f64().unwrap(), r.msste);
    // Unlimited joints are null in JSON, and come back unlimited.
    assert!(r.min_limit_distance.iter().all(|d| d.is_infinite()));
    assert!(value["min_limit_distance"][0].is_null());
}

#[test]
fn paths_round_trip_and_bad_parameters_are_refused() {
    let c = Circle::new([0.1, 0.2, 0.3].into(), 0.05, 4.0).unwrap();
    let json = serde_json::to_string(&c).unwrap();
    assert_eq!(
        json,
        r#"{"kind":"circle","radius":0.05,"period":4.0,"center":[0.1,0.2,0.3]}"#
    );
    assert_eq!(serde_json::from_str::<Circle>(&json).unwrap(), c);
    // The form without its kind reads too; another kind is refused.
    let bare = r#"{"center":[0.1,0.2,0.3],"radius":0.05,"period":4.0}"#;
    assert_eq!(serde_json::from_str::<Circle>(bare).unwrap(), c);
    let e = serde_json::from_str::<Circle>(&json.replace("circle", "clover")).unwrap_err();
    assert!(
        e.to_string()
            .contains("path.kind: \"clover\" where a \"circle\" path is read"),
        "{e}"
    );
    let e = serde_json::from_str::<Circle>(r#"{"radius":0.05,"period":4.0}"#).unwrap_err();
    assert!(
        e.to_string()
            .contains("path.center: required for kind = \"circle\""),
        "{e}"
    );
    let e = serde_json::from_str::<Circle>(r#"{"center":[0,0,0],"radius":-1,"period":4}"#);
    assert!(e
        .unwrap_err()
        .to_string()
        .contains("radius = -1 must be finite and positive"));
    let l = Line::new([0.0; 3].into(), [0.1, 0.0, 0.0].into(), 2.0).unwrap();
    assert_eq!(
        serde_json::from_str::<Line>(&serde_json::to_string(&l).unwrap()).unwrap(),
        l
    );
    let w = Waypoints::from_csv("0,0,0\n1,1,1\n2,0,2\n").unwrap();
    let back: Waypoints = serde_json::from_str(&serde_json::to_string(&w).unwrap()).unwrap();
    assert_eq!((back.dimension(), back), (2, w));
    let e = serde_json::from_str::<Waypoints>(r#"{"times":[0,0],"points":[[0,0,0],[1,1,1]]}"#);
    assert!(e.is_err());
    let l = Lissajous::new([0.0, 0.0, 1.0].into(), [0.1, 0.2], [1.0, 2.0], 0.3, 5.0).unwrap();
    let json = serde_json::to_string(&l).unwrap();
    assert_eq!(serde_json::from_str::<Lissajous>(&json).unwrap(), l);
    let r = CylinderRose::new(0.6, 0.2, 2.5, 1.0).unwrap();
    let json = serde_json::to_string(&r).unwrap();
    assert_eq!(
        json,
        r#"{"kind":"cylinder-rose","radius":0.2,"speed":0.6,"petals":2.5,"height":1.0}"#
    );
    assert_eq!(serde_json::from_str::<CylinderRose>(&json).unwrap(), r);
}

#[test]
fn one_written_form_reads_every_kind_and_names_the_key() {
    // What a scenario's [path] table holds is what the types' serde forms are.
    let spec: PathSpec = serde_json::from_str(
        r#"{"kind":"waypoints","times":[0,1,2],"points":[[0,0,0],[1,1,1],[2,0,2]]}"#,
    )
    .unwrap();
    let path = spec.curve(PathOrigin::none()).unwrap();
    assert_eq!(
        path.sample(1.0).position,
        nalgebra::Vector3::new(1.0, 1.0, 1.0)
    );
    let written =
        serde_json::to_value(Waypoints::from_csv("0,0,0,0\n1,1,1,1\n2,0,2,2\n").unwrap()).unwrap();
    assert_eq!(
        serde_json::from_value::<PathSpec>(written).unwrap().kind,
        "waypoints"
    );
    let start = nalgebra::Vector3::new(0.3, 0.0, 0.5);
    for (text, message) in [
        (
            r#"{"kind":"spiral"}"#,
            "path.kind: \"spiral\" is not one of circle,",
        ),
        (r#"{}"#, "path.kind: required, one of circle,"),
        (
            r#"{"kind":"line","time":1}"#,
            "path.end: required for kind = \"line\"",
        ),
        (
            r#"{"kind":"line","end":[1,2],"time":1}"#,
            "path.end: needs 3 values, got 2",
        ),
        (
            r#"{"kind":"lissajous","amplitude":[1],"period":1}"#,
            "path.amplitude: needs 2 values, got 1",
        ),
        (
            r#"{"kind":"waypoints"}"#,
            "path.file: give either file or times and points",
        ),
        (
            r#"{"kind":"circle","radius":0.05,"period":4,"amplitude":[0.1,0.1]}"#,
            "path.amplitude: not a key of kind = \"circle\" (its keys: radius, period, center, and rpy for a pose task)",
        ),
        (
            r#"{"kind":"line","end":[1,2,3],"time":1,"period":2}"#,
            "path.period: not a key of kind = \"line\"",
        ),
        (
            r#"{"kind":"waypoints","points":[[0,0,0]]}"#,
            "path.times: required with points: one time (s) per point",
        ),
    ] {
        let spec: PathSpec = match serde_json::from_str(text) {
            Ok(s) => s,
            Err(e) => panic!("{text}: {e}"),
        };
        let e = spec
            .curve(PathOrigin::at(start))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(e.contains(message), "{text}: {e}");
    }
    assert!(serde_json::from_str::<PathSpec>(r#"{"kind":"circle","radious":1}"#).is_err());
    let spec = PathSpec {
        kind: "circle".into(),
        radius: Some(1.0),
        period: Some(1.0),
        center: Some(vec![0.0, f64::INFINITY, 0.0]),
        ..PathSpec::default()
    };
    let e = spec.curve(PathOrigin::at(start)).err().unwrap();
    assert_eq!(e.to_string(), "path.center[1]: not finite");
}
