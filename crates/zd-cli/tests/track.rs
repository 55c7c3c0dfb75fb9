//! `zd track`: scenario files, outputs, and one-line errors naming the field.

mod common;
use common::{repo, zd};

/// Writes a scenario next to the shipped robots and returns its path.
fn scenario(name: &str, body: &str) -> String {
    let dir = std::env::temp_dir().join(format!("zd-track-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let robots = repo().join("crates/zd-kinematics/robots");
    let text = body.replace("@ROBOTS@", &robots.display().to_string());
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.display().to_string()
}

const GOOD: &str = r#"
urdf = "@ROBOTS@/planar5.urdf"
task = "planar"
theta0 = [0.5235987755982988, 0.5235987755982988, 0.5235987755982988, 0.5235987755982988, 0.5235987755982988]
tau = [0.01, 0.005]
duration = 20.0
h = 0.1
algorithms = ["NI", "ZD-III"]
derivative = "known"
tolerance = 0.01

[path]
kind = "clover"
radius = 0.5
period = 10.0
"#;

#[test]
fn json_summary_per_run() {
    let s = scenario("good.toml", GOOD);
    let out = zd(&["track", &s, "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    assert_eq!(runs[0]["algorithm"], "NI");
    assert_eq!(runs[3]["algorithm"], "ZD-III");
    assert_eq!(runs[3]["tau"], 0.005);
    for key in ["msste", "max_error", "actpu_ns", "clamps"] {
        assert!(runs[2].get(key).is_some(), "{key}");
    }
    // The same numbers as Example 1 in code (docs/tracking.md): NI at 10 ms ~ 6.3e-3, ZD-III ~ 9e-8.
    let ni = runs[0]["msste"].as_f64().unwrap();
    let zd3 = runs[2]["msste"].as_f64().unwrap();
    assert!((ni - 6.286e-3).abs() < 1e-5, "{ni}");
    assert!((zd3 - 9.011e-8).abs() < 1e-10, "{zd3}");
    assert_eq!(runs[2]["clamps"], 0);
    assert_eq!(v["tolerance"], 0.01);
    for r in runs {
        assert_eq!(r["verdict"], "tracked", "{r}");
        assert_eq!(r["warnings"].as_array().unwrap().len(), 0);
    }
}

#[test]
fn shipped_scenarios_run_and_write_csv_and_svg() {
    let dir = std::env::temp_dir().join(format!("zd-track-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for name in [
        "example1.toml",
        "panda-pose-circle.toml",
        "planar-waypoints.toml",
    ] {
        let s = repo().join("scenarios").join(name);
        let csv = dir.join(format!("{name}.csv"));
        let svg = dir.join(format!("{name}.svg"));
        let out = zd(&[
            "track",
            s.to_str().unwrap(),
            "--csv",
            csv.to_str().unwrap(),
            "--plot",
            svg.to_str().unwrap(),
        ]);
        let text = String::from_utf8(out.stdout).unwrap();
        // Example 1 at 10 ms: NI lags by 6.3 mm, over 1 % of the clover's
        // 0.5 m radius: that run failed, and the exit status says so.
        let expected = if name == "example1.toml" { 1 } else { 0 };
        assert_eq!(
            out.status.code(),
            Some(expected),
            "{name}: {text} {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(text.contains("ZD-III"), "{text}");
        if name == "example1.toml" {
            let failed: Vec<&str> = text.lines().filter(|l| l.contains(" failed ")).collect();
            assert_eq!(failed.len(), 1, "{text}");
            assert!(
                failed[0].starts_with("NI ") && failed[0].contains(" 10 "),
                "{text}"
            );
            assert!(text.contains("tolerance 5.000e-3 m"), "{text}");
        }
        let csv = std::fs::read_to_string(&csv).unwrap();
        let header = csv.lines().next().unwrap();
        let expected = match name {
            "panda-pose-circle.toml" => "algorithm,tau,t,panda_joint1,panda_joint2,panda_joint3,panda_joint4,panda_joint5,panda_joint6,panda_joint7,x,y,z,x_d,y_d,z_d,error,rx,ry,rz,rx_d,ry_d,rz_d,orientation_error,damped,clamped,status,command_panda_joint1,command_panda_joint2,command_panda_joint3,command_panda_joint4,command_panda_joint5,command_panda_joint6,command_panda_joint7",
            _ => "",
        };
        if expected.is_empty() {
            assert!(
                header.starts_with("algorithm,tau,t,")
                    && header.contains(",x,y,z,x_d,y_d,z_d,error,damped,clamped,status,command_"),
                "{header}"
            );
            assert!(!header.contains("theta"), "{header}");
        } else {
            assert_eq!(header, expected);
            // Every row has every column, and the Panda's hand points down:
            // its rotation vector is about (pi, 0, 0), the desired's too.
            let status = header.split(',').position(|h| h == "status").unwrap();
            let fields: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
            assert_eq!(fields[status], "tracking", "{fields:?}");
            let row: Vec<f64> = fields
                .iter()
                .enumerate()
                .skip(1)
                .filter(|(i, _)| *i != status)
                .map(|(_, c)| c.parse().unwrap())
                .collect();
            assert_eq!(row.len() + 2, header.split(',').count());
            // The last row has no update: its status is empty.
            let last: Vec<&str> = csv.lines().last().unwrap().split(',').collect();
            assert_eq!(last[status], "");
            assert!(
                (row[16] - std::f64::consts::PI).abs() < 1e-6 && (row[19] - row[16]).abs() < 1e-12,
                "{row:?}"
            );
        }
        let svg = std::fs::read_to_string(&svg).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("desired") && svg.contains("actual"));
    }
}

#[test]
fn bad_scenarios_name_the_field() {
    let cases: Vec<(&str, String, &str)> = vec![
        (
            "unknown-key.toml",
            GOOD.replace("h = 0.1", "h = 0.1\ntaus = 1"),
            "unknown field `taus`",
        ),
        (
            "wrong-type.toml",
            GOOD.replace("duration = 20.0", "duration = \"long\""),
            "line 6",
        ),
        (
            "unknown-algo.toml",
            GOOD.replace("\"NI\", \"ZD-III\"", "\"NI\", \"ZD-9\""),
            "algorithms[1]: unknown algorithm \"ZD-9\"",
        ),
        (
            "unstable-h.toml",
            GOOD.replace("h = 0.1", "h = 0.3"),
            "outside the stable range (0, 0.280776)",
        ),
        (
            "missing-urdf.toml",
            GOOD.replace("planar5.urdf", "nope.urdf"),
            "urdf: cannot read",
        ),
        (
            "short-theta.toml",
            GOOD.replace("theta0 = [0.5235987755982988, ", "theta0 = ["),
            "theta0: has 4 values but the chain has 5 actuated joints",
        ),
        (
            "bad-task.toml",
            GOOD.replace("task = \"planar\"", "task = \"planer\""),
            "task: unknown task \"planer\": expected one of planar, position, pose",
        ),
        (
            "bad-path.toml",
            GOOD.replace("kind = \"clover\"", "kind = \"spiral\""),
            "path.kind",
        ),
        (
            "no-radius.toml",
            GOOD.replace("radius = 0.5\n", ""),
            "path.radius: required for kind = \"clover\"",
        ),
        (
            "nan-tau.toml",
            GOOD.replace("tau = [0.01, 0.005]", "tau = [0.01, nan]"),
            "tau[1]",
        ),
        (
            "neg-radius.toml",
            GOOD.replace("radius = 0.5", "radius = -0.5"),
            "radius = -0.5",
        ),
        (
            "bad-limits.toml",
            GOOD.replace("derivative = \"known\"", "joint_limits = \"soft\""),
            "joint_limits",
        ),
        (
            "bad-derivative.toml",
            GOOD.replace("derivative = \"known\"", "derivative = \"maybe\""),
            "derivative",
        ),
        (
            "nan-theta.toml",
            GOOD.replace("theta0 = [0.5235987755982988,", "theta0 = [nan,"),
            "theta0[0] is not finite",
        ),
    ];
    for (name, body, needle) in cases {
        let s = scenario(name, &body);
        let out = zd(&["track", &s]);
        assert_eq!(out.status.code(), Some(2), "{name}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(err.trim_end().lines().count(), 1, "{name}: {err}");
        assert!(err.contains(needle), "{name}: expected {needle:?} in {err}");
    }
    let out = zd(&["track", "/no/such/scenario.toml"]);
    assert_eq!(out.status.code(), Some(2));
    let out = zd(&["track", &scenario("ok.toml", GOOD), "--plot", "x.pdf"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("--plot: x.pdf: a plot is written as .png or .svg, not .pdf"),
        "{err}"
    );
    let out = zd(&[
        "track",
        &scenario("ok.toml", GOOD),
        "--plot",
        "x.svg",
        "--plot-run",
        "ZD-9@0.01",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(
        err.contains("--plot-run: \"ZD-9\" is not one of the scenario's algorithms"),
        "{err}"
    );
    assert!(
        !std::path::Path::new("x.svg").exists(),
        "nothing written before the runs"
    );
}

#[test]
fn a_gain_at_the_edge_of_its_range_is_noted() {
    let path = scenario(
        "edge.toml",
        &GOOD
            .replace("h = 0.1", "h = 0.27")
            .replace("duration = 20.0", "duration = 2.0"),
    );
    let out = zd(&["track", &path]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    let notes: Vec<&str> = text.lines().filter(|l| l.starts_with("warning:")).collect();
    // ZD-III at both taus; NI has no gain.
    assert_eq!(notes.len(), 2, "{text}");
    assert_eq!(text.matches(" degraded ").count(), 2, "{text}");
    assert!(
        notes[0].contains("ZD-III") && notes[0].contains("edge of its stable range"),
        "{}",
        notes[0]
    );
    let out = zd(&["track", &path, "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs[0]["edge_of_range"], false);
    assert_eq!(runs[2]["edge_of_range"], true);
    assert_eq!(runs[2]["zero_unstable"], false);
    assert_eq!(runs[2]["verdict"], "degraded");
    assert!(runs[2]["spectral_radius"].as_f64().unwrap() < 1.0);
    // The default gain is not flagged.
    let calm = zd(&[
        "track",
        &scenario(
            "calm.toml",
            &GOOD.replace("duration = 20.0", "duration = 2.0"),
        ),
    ]);
    assert!(!String::from_utf8_lossy(&calm.stdout).contains("warning:"));
    assert_eq!(calm.status.code(), Some(0));
}

/// Every file zd reads is capped: /dev/zero (no end) as a URDF, a
/// scenario, a scenario's URDF or waypoints, a Stewart geometry stops at
/// its kind's cap and is refused in one line naming the cap (before, zd
/// kinematics --urdf /dev/zero reached 4.4 GB in 3 s).
#[cfg(target_os = "linux")]
#[test]
fn files_without_end_are_refused_at_their_cap() {
    let urdf = GOOD.replace("@ROBOTS@/planar5.urdf", "/dev/zero");
    let waypoints = GOOD.replace(
        "kind = \"clover\"\nradius = 0.5\nperiod = 10.0",
        "kind = \"waypoints\"\nfile = \"/dev/zero\"",
    );
    assert_ne!(waypoints, GOOD);
    let (urdf, waypoints) = (
        scenario("zero-urdf.toml", &urdf),
        scenario("zero-waypoints.toml", &waypoints),
    );
    for (args, says) in [
        (
            vec!["kinematics", "--urdf", "/dev/zero"],
            "zd: error: /dev/zero is larger than the 64 MiB a URDF may be".to_string(),
        ),
        (
            vec!["track", "/dev/zero"],
            "zd: error: /dev/zero is larger than the 16 MiB a scenario may be".to_string(),
        ),
        (
            vec!["track", "/dev/zero", "--json"],
            "zd: error: /dev/zero is larger than the 16 MiB a scenario may be".to_string(),
        ),
        (
            vec!["track", &urdf],
            format!("zd: error: {urdf}: urdf: /dev/zero is larger than the 64 MiB a URDF may be"),
        ),
        (
            vec!["track", &waypoints],
            "/dev/zero is larger than the 256 MiB a waypoint CSV may be".to_string(),
        ),
        (
            vec![
                "stewart",
                "ik",
                "--pose",
                "0,0,1",
                "--geometry",
                "/dev/zero",
            ],
            "zd: error: /dev/zero is larger than the 16 MiB a geometry file may be".to_string(),
        ),
    ] {
        let start = std::time::Instant::now();
        let out = zd(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(&says), "{args:?}: {err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(start.elapsed().as_secs_f64() < 30.0, "{args:?}");
    }
}
