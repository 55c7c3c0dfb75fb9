//! Serde round trips (feature `serde`): configs, summaries and paths, with
//! what is read back validated.
#![cfg(feature = "serde")]

use zd_control::path::{Circle, Line, Waypoints};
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
        r#"{"center":[0.1,0.2,0.3],"radius":0.05,"period":4.0}"#
    );
    assert_eq!(serde_json::from_str::<Circle>(&json).unwrap(), c);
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
}
