//! `zd stewart ik|fk` and Stewart scenarios for `zd track`.

use std::path::Path;

mod common;
use common::{json, zd};

#[test]
fn ik_then_fk_round_trips() {
    let ik = json(&[
        "stewart",
        "ik",
        "--pose",
        "0.05,-0.03,1.08,0.1,-0.05,0.2",
        "--json",
    ]);
    for key in ["legs", "position", "rotation", "iterations"] {
        assert!(ik.get(key).is_some(), "{key}");
    }
    assert_eq!(ik["iterations"], 0);
    let legs: Vec<String> = ik["legs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| format!("{}", v.as_f64().unwrap()))
        .collect();
    let fk = json(&["stewart", "fk", "--legs", &legs.join(","), "--json"]);
    let p = fk["position"].as_array().unwrap();
    for (got, want) in p.iter().zip([0.05, -0.03, 1.08]) {
        assert!((got.as_f64().unwrap() - want).abs() < 1e-11);
    }
    for r in 0..3 {
        for c in 0..3 {
            let (a, b) = (
                fk["rotation"][r][c].as_f64().unwrap(),
                ik["rotation"][r][c].as_f64().unwrap(),
            );
            assert!((a - b).abs() < 1e-11);
        }
    }
    assert!(fk["iterations"].as_u64().unwrap() >= 1);
}

#[test]
fn geometry_file_and_errors() {
    let dir = std::env::temp_dir().join(format!("zd-stewart-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let g = dir.join("wide.toml");
    std::fs::write(
        &g,
        "base_anchors = [[1,0,0],[0.5,0.866,0],[-0.5,0.866,0],[-1,0,0],[-0.5,-0.866,0],[0.5,-0.866,0]]\n\
         platform_anchors = [[0.5,0.1,0],[0.1,0.5,0],[-0.4,0.3,0],[-0.5,-0.1,0],[-0.1,-0.5,0],[0.4,-0.3,0]]\n",
    )
    .unwrap();
    let a = json(&[
        "stewart",
        "ik",
        "--pose",
        "0,0,1",
        "--geometry",
        g.to_str().unwrap(),
        "--json",
    ]);
    let b = json(&["stewart", "ik", "--pose", "0,0,1", "--json"]);
    assert_ne!(a["legs"], b["legs"]);
    let bad = dir.join("bad.toml");
    std::fs::write(&bad, "base_anchors = [[1,0,0]]\n").unwrap();
    for (args, needle) in [
        (vec!["stewart", "ik", "--pose", "0,0"], "--pose"),
        (vec!["stewart", "ik", "--pose", "0,0,nan"], "not finite"),
        (vec!["stewart", "fk", "--legs", "1,1,1"], "6 values"),
        (
            vec!["stewart", "fk", "--legs", "0.3,3,0.3,3,0.3,3"],
            "did not converge",
        ),
        (
            vec![
                "stewart",
                "ik",
                "--pose",
                "0,0,1",
                "--geometry",
                bad.to_str().unwrap(),
            ],
            "base_anchors: needs 6 anchors",
        ),
        (
            vec![
                "stewart",
                "ik",
                "--pose",
                "0,0,1",
                "--geometry",
                "/no/file.toml",
            ],
            "/no/file.toml",
        ),
    ] {
        let out = zd(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn stewart_scenario_tracks_example2() {
    let s = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/stewart-example2.toml");
    let svg = std::env::temp_dir().join(format!("zd-stewart-plot-{}.svg", std::process::id()));
    let v = json(&[
        "track",
        s.to_str().unwrap(),
        "--json",
        "--plot",
        svg.to_str().unwrap(),
    ]);
    let svg = std::fs::read_to_string(svg).unwrap();
    assert!(
        svg.contains("leg lengths")
            && svg.contains("tip path, top view")
            && svg.contains("tip path, side view")
            && svg.contains("position error")
            && svg.contains("orientation error")
    );
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 8);
    // ZD-III at 10 ms, as in verify-order's Example 2 table.
    let zd3 = runs
        .iter()
        .find(|r| r["algorithm"] == "ZD-III" && r["tau"] == 0.01)
        .unwrap();
    assert!(
        (zd3["msste"].as_f64().unwrap() - 7.297e-8).abs() < 1e-10,
        "{zd3}"
    );
    assert!(zd3.get("msste_orientation").is_some());
    let dir = std::env::temp_dir().join(format!("zd-stewart-track-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = std::fs::read_to_string(&s).unwrap();
    for (name, from, to, needle) in [
        (
            "urdf.toml",
            "robot = \"stewart\"",
            "robot = \"stewart\"\nurdf = \"x.urdf\"",
            "urdf: not used for robot = \"stewart\"",
        ),
        (
            "pose0.toml",
            "pose0 = [0.0, 0.0, 1.0]",
            "pose0 = [0.0, 1.0]",
            "pose0: needs",
        ),
        (
            "robot.toml",
            "robot = \"stewart\"",
            "robot = \"hexapod\"",
            "robot: \"hexapod\"",
        ),
        (
            "anchors.toml",
            "  [0.7727406610312546, 0.20705523608201659, 0.0],\n",
            "",
            "geometry.base_anchors: needs 6 anchors",
        ),
    ] {
        let body = text.replacen(from, to, 1);
        assert_ne!(body, text, "{name}: replacement applied");
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        let out = zd(&["track", p.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(
            err.contains(needle) && err.trim_end().lines().count() == 1,
            "{name}: {err}"
        );
    }
}

/// The cycle drift is over the path's whole period: Example 2's closed lap
/// (over one petal it read 0.152 m for every law), a Lissajous figure's
/// common period of its axes (over the faster axis's period, half the
/// figure for [1, 2]), and none, with a note, for a figure that never
/// repeats whole.
#[test]
fn the_cycle_drift_is_over_the_whole_period() {
    let s = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios/stewart-example2.toml");
    let v = json(&["track", s.to_str().unwrap(), "--json"]);
    assert!(v["cycle_drift_note"].is_null(), "{v}");
    for r in v["runs"].as_array().unwrap() {
        let drift = r["cycle_drift"].as_f64().unwrap();
        let bound = if r["tau"] == 0.001 { 2e-6 } else { 2e-4 };
        assert!(drift < bound, "{r}");
    }
    let text = std::fs::read_to_string(&s).unwrap();
    let head = &text[..text.find("[path]").unwrap()];
    let dir = std::env::temp_dir().join(format!("zd-stewart-lap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, frequency, whole) in [
        ("halves.toml", "[1.0, 2.0]", true),
        ("never.toml", "[1.4142135623730951, 1.0]", false),
    ] {
        let body = head
            .replace("duration = 20.943951023931955", "duration = 16.0")
            .replace(r#"["NI", "ZD-I", "ZD-II", "ZD-III"]"#, r#"["ZD-I", "ZD-III"]"#)
            + &format!(
                "[path]\nkind = \"lissajous\"\namplitude = [0.05, 0.04]\nfrequency = {frequency}\nphase = 0.0\nperiod = 8.0\n"
            );
        let p = dir.join(name);
        std::fs::write(&p, body).unwrap();
        let v = json(&["track", p.to_str().unwrap(), "--json"]);
        let runs = v["runs"].as_array().unwrap();
        assert_eq!(runs.len(), 4);
        let out = String::from_utf8(zd(&["track", p.to_str().unwrap()]).stdout).unwrap();
        if whole {
            assert!(v["cycle_drift_note"].is_null(), "{v}");
            for r in runs {
                assert!(r["cycle_drift"].as_f64().unwrap() < 1e-12, "{r}");
            }
            assert!(
                out.contains("ZD-III at tau = 0.001 s: cycle drift "),
                "{out}"
            );
        } else {
            let note = v["cycle_drift_note"].as_str().unwrap();
            assert!(
                note.contains("no cycle drift: the lissajous path"),
                "{note}"
            );
            assert!(runs.iter().all(|r| r["cycle_drift"].is_null()), "{v}");
            assert!(
                out.contains(note) && !out.contains("cycle drift 0"),
                "{out}"
            );
        }
    }
}
