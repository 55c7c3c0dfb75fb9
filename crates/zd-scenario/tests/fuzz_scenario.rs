//! Seeded fuzzing of the scenario parser: mutated versions of the shipped
//! scenarios never panic or hang; each ends in a one-line error or a
//! scenario whose trackers build (the parser builds them all to check).

use std::path::{Path, PathBuf};

use proptest::prelude::*;
use zd_scenario::scenario::Scenario;
use zd_testkit::mutate::{apply, edits};
use zd_testkit::seeded_runner as runner;

/// Fragments of real scenario files and of values a user may type.
const FRAGMENTS: &[&str] = &[
    "nan",
    "inf",
    "-inf",
    "1e308",
    "-1",
    "0",
    "1e-300",
    "\"",
    "[",
    "]",
    ",",
    "=",
    "\n",
    "#",
    "[path]",
    "[geometry]",
    "kind = \"clover\"",
    "kind = \"waypoints\"",
    "kind = \"cylinder-rose\"",
    "robot = \"stewart\"",
    "task = \"pose\"",
    "algorithms = [\"NI\", \"zd-wide6\", \"ZD-IV\"]",
    "tau = [0.01, 0.005]",
    "h = 0.27",
    "derivative = \"unknown\"",
    "joint_limits = \"error\"",
    "theta0 = [1, 2]",
    "pose0 = [0, 0, 1, 0.1, 0.1, 0.1]",
    "urdf = \"missing.urdf\"",
    "ü",
    "\u{0}",
    // Inputs a hostile sweep found handled badly once (docs/reliability.md).
    "algorithms = [\"NI\", \"NI\"]",
    "algorithms = [\"ZD-III\", \"lzlm-2018\", \"3/2,-2,1/2\", \"2,-3,1\"]",
    "[limits]\nstart_ramp = 1e300",
    "[limits]\npolicy = \"qp\"\nposition_margin = 0.01",
    "[limits]\nvelocity = \"URDF\"",
    "[plant]\nquantization = 5e-324",
    "[model]\nservo_gain = \"Estimate\"",
    "[redundancy]\nposture = \"theta0\"\nlimit_avoidance = true\nmanipulability = true",
    "[redundancy]\nposture = [0.0]\nposture_gain = -1",
    "duration = 0.002",
];

fn shipped() -> Vec<(PathBuf, String)> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 4, "the shipped scenarios are found");
    files
        .into_iter()
        .map(|p| {
            let text = std::fs::read_to_string(&p).unwrap();
            (p, text)
        })
        .collect()
}

#[test]
fn every_shipped_scenario_parses() {
    for (path, text) in shipped() {
        Scenario::parse(&text, &path).unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
    }
}

#[test]
fn mutated_scenarios_never_panic() {
    let sources = shipped();
    let outcomes = [std::cell::Cell::new(0usize), std::cell::Cell::new(0usize)];
    runner(400, 23)
        .run(&(0..sources.len(), edits(FRAGMENTS)), |(which, edits)| {
            let (path, text) = &sources[which];
            let mutated = apply(text, &edits);
            let result = std::panic::catch_unwind(|| Scenario::parse(&mutated, path));
            prop_assert!(result.is_ok(), "the parser panicked on {:?}", edits);
            match result.unwrap() {
                Ok(s) => {
                    prop_assert!(!s.taus.is_empty() && s.duration > 0.0 && s.h.is_finite());
                    outcomes[0].set(outcomes[0].get() + 1);
                }
                Err(e) => {
                    let msg = format!("{e:#}");
                    prop_assert!(!msg.contains('\n'), "one-line message: {}", msg);
                    prop_assert!(!msg.is_empty());
                    outcomes[1].set(outcomes[1].get() + 1);
                }
            }
            Ok(())
        })
        .unwrap();
    let (ok, err) = (outcomes[0].get(), outcomes[1].get());
    assert!(ok > 20 && err > 20, "valid {ok}, errors {err}");
}

#[test]
fn a_non_finite_value_names_its_field() {
    let (path, text) = shipped()
        .into_iter()
        .find(|(p, _)| p.ends_with("example1.toml"))
        .unwrap();
    for (from, to, field) in [
        ("duration = ", "duration = nan #", "duration"),
        ("tau = ", "tau = inf #", "tau"),
    ] {
        let mut bad = text.replacen(from, to, 1);
        assert_ne!(bad, text);
        if to.contains("waypoints") {
            // A waypoints path has no radius nor period (refused first).
            let kept: Vec<&str> = bad
                .lines()
                .filter(|l| !l.starts_with("radius") && !l.starts_with("period"))
                .collect();
            bad = kept.join("\n");
        }
        let msg = format!("{:#}", Scenario::parse(&bad, &path).err().unwrap());
        assert!(msg.contains(field), "{field}: {msg}");
    }
}

#[test]
fn a_file_name_with_a_newline_stays_on_one_line() {
    // Found by `cargo fuzz run scenario`: a TOML escape put a newline into
    // the URDF file name, and the "cannot read" message broke in two.
    let (path, text) = shipped()
        .into_iter()
        .find(|(p, _)| p.ends_with("example1.toml"))
        .unwrap();
    for (from, to) in [
        ("planar5.urdf\"", "plan\\nar5.urdf\""),
        (
            "kind = \"clover\"",
            "kind = \"waypoints\"\nfile = \"a\\nb.csv\"",
        ),
    ] {
        let mut bad = text.replacen(from, to, 1);
        assert_ne!(bad, text);
        if to.contains("waypoints") {
            // A waypoints path has no radius nor period (refused first).
            let kept: Vec<&str> = bad
                .lines()
                .filter(|l| !l.starts_with("radius") && !l.starts_with("period"))
                .collect();
            bad = kept.join("\n");
        }
        let msg = format!("{:#}", Scenario::parse(&bad, &path).err().unwrap());
        assert!(!msg.contains('\n') && msg.contains("\\n"), "{msg}");
    }
}

#[test]
fn a_second_order_servo_and_its_model_are_read_with_their_errors_named() {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/panda-second-order.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let s = Scenario::parse(&text, &path).unwrap();
    assert!(matches!(s.plant.servo, zd_control::Servo::Pd(p) if p.kp == 4500.0 && p.load == -2.0));
    match &s.model.second_order {
        Some(zd_core::SecondOrderModel::Identified(e)) => {
            assert_eq!(e.initial_time_constant, 0.1);
        }
        other => panic!("{other:?}"),
    }
    let known = text.replace("second_order = \"identify\"\nidentify_time_constant = 0.1   # s, kv/kp: the initial guess\n# servo_kp", "servo_kp");
    let known = known
        .replace("# servo_kv = ", "servo_kv = ")
        .replace("# servo_inertia = ", "servo_inertia = ")
        .replace("# servo_load = ", "servo_load = ");
    let s = Scenario::parse(&known, &path).unwrap();
    assert!(
        matches!(&s.model.second_order, Some(zd_core::SecondOrderModel::Known(p)) if p.len() == 1)
    );
    for (bad, says) in [
        (
            "[plant]\nservo_kp = 10.0",
            "plant.servo_kp = 10 without servo_inertia: a second-order servo needs servo_kp and servo_inertia",
        ),
        (
            "[plant]\nservo_kp = 10.0\nservo_inertia = -1.0",
            "servo inertia",
        ),
        (
            "[plant]\nservo_gain = 0.1\nservo_kp = 1.0\nservo_inertia = 1.0",
            "a first-order servo and servo_kp",
        ),
        (
            "[model]\nsecond_order = \"guess\"",
            "model.second_order: expected \"identify\"",
        ),
        (
            "[model]\nidentify_window = 10",
            "identify_*: only with second_order",
        ),
        (
            "[model]\nsecond_order = \"identify\"\nidentify_forgetting = 1.5",
            "forgetting",
        ),
        (
            "[model]\nsecond_order = \"identify\"\nservo_gain = 0.1",
            "not both",
        ),
    ] {
        let base = "urdf = \"../crates/zd-kinematics/robots/panda.urdf\"\ntask = \"position\"\ntau = 0.001\nduration = 0.1\nalgorithms = [\"ZD-III\"]\n[path]\nkind = \"circle\"\nradius = 0.05\nperiod = 4.0\n";
        match Scenario::parse(&format!("{base}{bad}\n"), &path) {
            Err(e) => assert!(format!("{e:#}").contains(says), "{bad}: {e:#}"),
            Ok(_) => panic!("{bad}: accepted"),
        }
    }
}
