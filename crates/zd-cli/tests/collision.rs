//! `zd track` with `[[obstacles]]` (docs/collision.md): a ball moving along
//! an `[obstacles.path]` across the forearm of a capsule arm pushes it off
//! its target and lets it come back; the JSON and CSV report the distances;
//! bad tables are refused by name.

mod common;
use common::{repo, zd};

/// A three-joint arm (yaw, pitch, pitch) of two 0.4 m capsule links (the
/// fixture of crates/zd-control/tests/collision.rs).
const ARM: &str = include_str!("../../zd-control/tests/fixtures/capsule_arm.urdf");

/// The tip on a 2 mm circle while a 4 cm ball crosses the forearm 1 cm
/// deep, at 0.1 m/s along y, over 6 s.
const SCENARIO: &str = r#"urdf = "arm.urdf"
task = "position"
theta0 = [0.0, -0.4, 1.2]
tau = 0.001
duration = 6.0
algorithms = ["ZD-III"]

[path]
kind = "circle"
radius = 0.002
period = 4.0

[[obstacles]]
shape = "sphere"
name = "ball"
radius = 0.04
xyz = [0.662, -0.3, 0.254]

[obstacles.path]
kind = "line"
end = [0.662, 0.3, 0.254]
time = 6.0
"#;

/// The scenario with `edit` applied, written beside the arm in a folder of
/// its own (one per scenario: the tests run at once); its path.
fn scenario(name: &str, edit: impl Fn(&str) -> String) -> String {
    let dir = repo().join("target").join(format!(
        "zd-collision-{}-{}",
        std::process::id(),
        name.replace(".toml", "")
    ));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("arm.urdf"), ARM).unwrap();
    let file = dir.join(name);
    std::fs::write(&file, edit(SCENARIO)).unwrap();
    file.display().to_string()
}

#[test]
fn a_ball_along_a_path_holds_the_arm_off_and_lets_it_back() {
    let s = scenario("moving.toml", str::to_string);
    // A run that did not track fails the command; its JSON is still there.
    let out = zd(&["track", &s, "--json"]);
    assert!(!out.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let r = &doc["runs"][0];
    let d = r["min_distance"].as_f64().unwrap();
    assert!((0.005 - 1e-6..0.0052).contains(&d), "{r}");
    assert_eq!(r["min_distance_pair"], serde_json::json!(["fore", "ball"]));
    let held = r["collision_steps"].as_u64().unwrap();
    assert!((300..1500).contains(&held), "{r}");
    // The ball kept the tip 1.7 cm off its circle: not a run that tracked.
    assert_eq!(r["verdict"], "failed", "{r}");
    let csv = s.replace(".toml", ".csv");
    let out = zd(&["track", &s, "--csv", &csv]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("steps a collision pair held the task (first \"fore\" and \"ball\")"),
        "{text}"
    );
    let rows = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (error, status, distance) = (col("error"), col("status"), col("min_distance"));
    let cells: Vec<Vec<&str>> = rows
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let held_rows: Vec<usize> = (0..cells.len())
        .filter(|&k| cells[k][status] == "collision")
        .collect();
    assert_eq!(held_rows.len() as u64, held);
    for &k in &held_rows {
        let d: f64 = cells[k][distance].parse().unwrap();
        assert!(d >= 0.005 - 1e-6, "row {k}: {d}");
    }
    // Back on the circle once the ball has passed.
    let last = held_rows.last().unwrap();
    let after = cells[last + 500..]
        .iter()
        .map(|c| c[error].parse::<f64>().unwrap())
        .fold(0.0f64, f64::max);
    assert!(after < 1e-9, "{after}");
}

#[test]
fn bad_obstacle_tables_are_refused_by_name() {
    let cases = [
        (
            "name = \"ball\"\n",
            "name = \"ball\"\ncolour = \"red\"\n",
            "unknown field `colour`",
        ),
        (
            "time = 6.0\n",
            "time = 6.0\nspeed = 3\n",
            "obstacles[0].path.speed: not a key of kind = \"line\"",
        ),
        (
            "time = 6.0\n",
            "time = 6.0\nrpy = [0, 0, 1]\n",
            "obstacles[0].path.rpy",
        ),
        (
            "radius = 0.04\n",
            "radius = -0.04\n",
            "obstacles[0] (\"ball\"): sphere radius must be positive and at most 1000 m, got -0.04",
        ),
        (
            "radius = 0.04\n",
            "radius = 1e300\n",
            "sphere radius must be positive and at most 1000 m, got 1e300",
        ),
        (
            "xyz = [0.662, -0.3, 0.254]\n",
            "xyz = [1e20, -0.3, 0.254]\n",
            "its pose must be finite, xyz within 1000 m of the base",
        ),
        (
            "[path]\n",
            "[collision]\nd_influence = 0.001\n\n[path]\n",
            "d_influence",
        ),
    ];
    for (i, (from, to, says)) in cases.iter().enumerate() {
        let s = scenario(&format!("bad{i}.toml"), |t| t.replacen(from, to, 1));
        let out = zd(&["track", &s]);
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(!out.status.success() && err.contains(says), "{to}: {err}");
    }
}

#[test]
fn a_start_in_collision_is_noted_and_the_pair_moved_apart() {
    // The ball where the forearm is at theta0 (8 cm deep), and in the way
    // of the tip's circle for the whole run.
    let s = scenario("start_in.toml", |t| {
        let t = t.replacen("xyz = [0.662, -0.3, 0.254]", "xyz = [0.612, 0.0, 0.205]", 1);
        t[..t.find("[obstacles.path]").unwrap()].to_string()
    });
    let out = zd(&["track", &s, "--json"]);
    assert!(!out.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let note = doc["notes"][0].as_str().unwrap();
    assert!(
        note.starts_with("theta0 starts in collision: \"fore\" and \"ball\" are -0.07998"),
        "{note}"
    );
    assert_eq!(doc["runs"][0]["verdict"], "failed");
    let csv = s.replace(".toml", ".csv");
    zd(&["track", &s, "--csv", &csv]);
    let rows = std::fs::read_to_string(&csv).unwrap();
    let header: Vec<&str> = rows.lines().next().unwrap().split(',').collect();
    let col = header.iter().position(|h| *h == "min_distance").unwrap();
    let d: Vec<f64> = rows
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').nth(col).unwrap().parse().ok())
        .collect();
    // Apart at the approach speed (0.5 m/s, 0.5 mm a step) while that deep,
    // then by the damper's share, and held at d_safe.
    assert!(
        (d[50] - d[0] - 0.025).abs() < 0.001,
        "{} -> {}",
        d[0],
        d[50]
    );
    assert!(
        d[1500..].iter().all(|v| *v >= 0.005 - 1e-6),
        "{:?}",
        &d[1500..1510]
    );
}
