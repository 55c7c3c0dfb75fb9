//! `zd track` with a `[redundancy]` table (docs/redundancy.md): the shipped
//! ten-minute scenario, shortened; the report's drift and limit distances;
//! the CSV's command columns; bad tables named.

mod common;
use common::{json, repo, zd};

/// The shipped scenario with `edit` applied, written beside it.
fn shipped(name: &str, edit: impl Fn(String) -> String) -> String {
    let text = std::fs::read_to_string(repo().join("scenarios/panda-posture-600s.toml")).unwrap();
    let dir = repo()
        .join("target")
        .join(format!("zd-redundancy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let text = edit(text).replace("\"../crates/", &format!("\"{}/crates/", repo().display()));
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    file.display().to_string()
}

#[test]
fn the_posture_scenario_tracks_without_drift_and_reports_it() {
    let s = shipped("posture.toml", |t| {
        t.replace("duration = 600.0", "duration = 20.0")
    });
    let doc = json(&["track", &s, "--json"]);
    let runs = doc["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 3);
    for r in runs {
        assert_eq!(r["verdict"], "tracked", "{r}");
        assert_eq!(r["clamps"], 0, "{r}");
        assert!(r["cycle_drift"].as_f64().unwrap() < 1e-9, "{r}");
        let d = r["min_limit_distance"].as_array().unwrap();
        assert_eq!(d.len(), 7);
        assert!(d.iter().all(|v| v.as_f64().unwrap() > 0.5), "{r}");
    }
    let by = |name: &str| runs.iter().find(|r| r["algorithm"] == name).unwrap();
    assert!(by("ZD-III")["msste"].as_f64().unwrap() < 1e-11);
    assert!(by("DIK")["msste"].as_f64().unwrap() > 100.0 * by("ZD-III")["msste"].as_f64().unwrap());
    assert!(by("NI")["h"].is_null() && by("DIK")["h"].is_null());
    assert_eq!(by("ZD-III")["h"], 0.1);
    let out = zd(&["track", &s]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("redundancy: posture at 1 /s"), "{text}");
    assert!(
        text.contains("ZD-III at tau = 0.001 s: cycle drift "),
        "{text}"
    );
}

#[test]
fn the_csv_commands_are_the_next_joints_on_the_ideal_plant() {
    let s = shipped("csv.toml", |t| {
        t.replace("duration = 600.0", "duration = 0.05")
            .replace("[\"NI\", \"DIK\", \"ZD-III\"]", "[\"ZD-III\"]")
    });
    let csv = std::path::Path::new(&s).with_extension("csv");
    let out = zd(&["track", &s, "--csv", csv.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let joint = header.iter().position(|h| *h == "panda_joint1").unwrap();
    let command = header
        .iter()
        .position(|h| *h == "command_panda_joint1")
        .unwrap();
    assert_eq!(header.len(), command + 7);
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 51);
    for k in 0..50 {
        for j in 0..7 {
            assert_eq!(
                rows[k][command + j],
                rows[k + 1][joint + j],
                "row {k} joint {j}"
            );
        }
    }
    assert!(rows[50][command..].iter().all(|c| c.is_empty()));
}

#[test]
fn bad_redundancy_tables_are_named() {
    for (edit, words) in [
        (
            "posture = \"home\"",
            "redundancy.posture: expected \"theta0\"",
        ),
        (
            "posture = [0.0, 1.0]",
            "redundancy.posture: 2 values for a chain of 7 joints",
        ),
        (
            "posture = \"theta0\"\nposture_gain = -1.0",
            "redundancy.posture_gain",
        ),
        (
            "limit_margin = 0.2",
            "redundancy.limit_margin: needs limit_avoidance",
        ),
        (
            "limit_avoidance = true\nlimit_margin = 0.8",
            "redundancy.limit_margin",
        ),
        (
            "manipulability_gain = 1.0",
            "redundancy.manipulability_gain: needs manipulability",
        ),
        ("nullspace = true", "unknown field `nullspace`"),
    ] {
        let s = shipped("bad.toml", |t| {
            t.replace("posture = \"theta0\"       # or a list of 7 joint values\nposture_gain = 1.0       # 1/s", edit)
        });
        let out = zd(&["track", &s]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{edit}: {err}");
        assert!(err.contains(words), "{edit}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
    }
}

#[test]
fn bounds_as_constraints_keep_the_drifting_arm_tracking_and_say_so() {
    // Without an objective, with the joint limits as the QP's bounds: no
    // clamp, every bound step counted, the task kept.
    let s = shipped("qp.toml", |t| {
        t.replace("duration = 600.0", "duration = 200.0")
            .replace("task = \"pose\"", "task = \"position\"")
            .replace("[\"NI\", \"DIK\", \"ZD-III\"]", "[\"ZD-III\"]")
            .replace("posture = \"theta0\"       # or a list of 7 joint values\nposture_gain = 1.0       # 1/s\n", "")
            .replace("[path]", "[limits]\npolicy = \"qp\"\nposition_margin = 0.01\n\n[path]")
    });
    let doc = json(&["track", &s, "--json"]);
    let r = &doc["runs"][0];
    assert_eq!(
        (r["verdict"].as_str(), r["clamps"].as_u64()),
        (Some("tracked"), Some(0)),
        "{r}"
    );
    assert!(r["bound_steps"].as_u64().unwrap() > 1000, "{r}");
    assert_eq!(r["broken_steps"], 0);
    let d = r["min_limit_distance"].as_array().unwrap();
    assert!(d.iter().all(|v| v.as_f64().unwrap() > 0.01 - 1e-9), "{r}");
    // In the table: limits never set are "-", and the line never empty.
    let text = String::from_utf8(zd(&["track", &s]).stdout).unwrap();
    assert!(
        text.contains("limits: joint positions (0.01 inside) (qp)"),
        "{text}"
    );
    assert!(
        text.contains("peak/limit velocity -, acceleration -, jerk -"),
        "{text}"
    );
    // A margin without the qp policy, or too wide, is named.
    for (edit, words) in [
        (
            "policy = \"qp\"\n",
            "limits.position_margin: only with policy = \"qp\"",
        ),
        ("position_margin = 0.01", "limits.position_margin: must be"),
    ] {
        let bad = shipped("qp-bad.toml", |t| {
            let with = t.replace(
                "[path]",
                "[limits]\npolicy = \"qp\"\nposition_margin = 0.01\n\n[path]",
            );
            match edit {
                "position_margin = 0.01" => with.replace(edit, "position_margin = 5.0"),
                _ => with.replace(edit, "velocity = \"urdf\"\n"),
            }
        });
        let out = zd(&["track", &bad]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(words), "{err}");
    }
}

/// The Panda's ready pose with panda_joint4 at 1.0, outside its limits
/// [-3.0718, -0.0698]: refused before any run, naming the joint and its
/// limits (it ran before, the posture pulling the joint against its limit).
#[test]
fn a_posture_outside_the_joint_limits_is_refused() {
    let s = shipped("posture-outside.toml", |t| {
        t.replace(
            "posture = \"theta0\"       # or a list of 7 joint values",
            "posture = [0, -0.785, 0, 1.0, 0, 1.571, 0.785]",
        )
    });
    let out = zd(&["track", &s, "--json"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(out.stdout.is_empty());
    assert!(
        err.contains(
            "redundancy.posture: joint \"panda_joint4\" = 1 is outside its limits [-3.0718, -0.0698]"
        ),
        "{err}"
    );
    assert_eq!(err.trim().lines().count(), 1, "{err}");
}
