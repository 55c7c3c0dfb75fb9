//! Command limits and a smooth start (docs/real-plants.md): the shipped
//! Panda scenario with Franka's published limits, checked from its CSV.

mod common;
use common::{repo, zd};

/// Franka's published acceleration and jerk limits, and the URDF's velocities.
const ACCELERATION: [f64; 7] = [15.0, 7.5, 10.0, 12.5, 15.0, 20.0, 20.0];
const JERK: [f64; 7] = [7500.0, 3750.0, 5000.0, 6250.0, 7500.0, 10000.0, 10000.0];
const VELOCITY: [f64; 7] = [2.175, 2.175, 2.175, 2.175, 2.61, 2.61, 2.61];

/// The shipped `scenarios/panda-limits.toml`, edited, in a temporary
/// directory (its robot path made absolute).
fn variant(name: &str, edit: impl Fn(String) -> String) -> std::path::PathBuf {
    let text = std::fs::read_to_string(repo().join("scenarios/panda-limits.toml")).unwrap();
    let text = text.replace("\"../crates/", &format!("\"{}/crates/", repo().display()));
    let dir = std::env::temp_dir().join(format!("zd-limits-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join(name);
    std::fs::write(&p, edit(text)).unwrap();
    p
}

/// Per algorithm, the joint angles of each row of a `zd track` CSV.
fn joints_by_run(csv: &str) -> Vec<(String, Vec<Vec<f64>>)> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    // The joints by their URDF names, between `t` and `x`.
    let x = header.iter().position(|h| *h == "x").unwrap();
    assert_eq!(header[3], "panda_joint1");
    let joints: Vec<usize> = (3..x).collect();
    assert_eq!(joints.len(), 7);
    let mut runs: Vec<(String, Vec<Vec<f64>>)> = Vec::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        let row: Vec<f64> = joints.iter().map(|&i| cells[i].parse().unwrap()).collect();
        match runs.last_mut() {
            Some((name, rows)) if name == cells[0] => rows.push(row),
            _ => runs.push((cells[0].to_string(), vec![row])),
        }
    }
    runs
}

/// Per run in order, how many of its rows have each `status`.
fn statuses(csv: &str) -> Statuses {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let at = header.iter().position(|h| *h == "status").unwrap();
    let mut runs: Vec<(String, std::collections::BTreeMap<String, usize>)> = Vec::new();
    for line in lines {
        let cells: Vec<&str> = line.split(',').collect();
        if runs.last().is_none_or(|(name, _)| name != cells[0]) {
            runs.push((cells[0].to_string(), Default::default()));
        }
        *runs
            .last_mut()
            .unwrap()
            .1
            .entry(cells[at].to_string())
            .or_default() += 1;
    }
    runs.into_iter().map(|(_, s)| s).collect()
}

/// The largest ratio of `|Δ^k θ|/τ^k` to its limit over a run (the ideal
/// plant reaches each command: row k + 1 is command k), from rest.
fn worst_ratios(rows: &[Vec<f64>], tau: f64) -> [f64; 3] {
    let mut worst = [0.0f64; 3];
    let start = &rows[0];
    let at = |k: isize| if k < 0 { start } else { &rows[k as usize] };
    for k in 1..rows.len() as isize {
        for j in 0..start.len() {
            let (c, p1, p2, p3) = (at(k)[j], at(k - 1)[j], at(k - 2)[j], at(k - 3)[j]);
            let (d, d1, d2) = (c - p1, p1 - p2, p2 - p3);
            let r = [
                d.abs() / tau / VELOCITY[j],
                (d - d1).abs() / (tau * tau) / ACCELERATION[j],
                (d - 2.0 * d1 + d2).abs() / (tau * tau * tau) / JERK[j],
            ];
            for (w, x) in worst.iter_mut().zip(r) {
                *w = w.max(x);
            }
        }
    }
    worst
}

/// What each run of a CSV counts of each status.
type Statuses = Vec<std::collections::BTreeMap<String, usize>>;

/// `zd track` of `p`: the exit code, the JSON, per run its peak ratios to
/// the limits and its status counts.
fn track(p: &std::path::Path) -> (i32, serde_json::Value, Vec<(String, [f64; 3])>, Statuses) {
    let csv = p.with_extension("csv");
    let out = zd(&[
        "track",
        p.to_str().unwrap(),
        "--json",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(&out.stderr)));
    let text = std::fs::read_to_string(&csv).unwrap();
    let ratios = joints_by_run(&text)
        .into_iter()
        .map(|(name, rows)| (name, worst_ratios(&rows, 1e-3)))
        .collect();
    (out.status.code().unwrap(), v, ratios, statuses(&text))
}

#[test]
fn the_panda_with_franka_limits_and_a_start_ramp_respects_them_in_its_csv() {
    let (code, v, ratios, counts) = track(&variant("ramp.toml", |t| t));
    assert_eq!(code, 0, "{v}");
    assert_eq!(
        v["limits"]["description"],
        "velocity, acceleration, jerk (scale); start ramp 0.5 s"
    );
    assert_eq!(v["limits"]["policy"], "scale");
    assert_eq!(v["limits"]["start_ramp"], 0.5);
    assert_eq!(v["limits"]["jerk"][1], 3750.0);
    assert_eq!(ratios.len(), 3);
    for ((name, r), run) in ratios.iter().zip(v["runs"].as_array().unwrap()) {
        eprintln!("{name} with the ramp: peak/limit {r:?}");
        assert!(r.iter().all(|&x| x <= 1.0), "{name}: {r:?}");
        // The ramp alone keeps the stream inside: the limiter never acts.
        assert_eq!(run["limit_events"], 0, "{name}");
        // The run's own peaks are the CSV's.
        let peak = run["peak_jerk"].as_array().unwrap();
        let worst = peak
            .iter()
            .zip(JERK)
            .map(|(p, l)| p.as_f64().unwrap() / l)
            .fold(0.0f64, f64::max);
        assert!((worst / r[2] - 1.0).abs() < 1e-6, "{worst} vs {}", r[2]);
        assert_eq!(run["verdict"], "tracked");
    }
    assert!(v["runs"][2]["msste"].as_f64().unwrap() < 1e-11);
    // Every update's status says so; the last row has none; the JSON's
    // counts are the CSV's.
    for (s, run) in counts.iter().zip(v["runs"].as_array().unwrap()) {
        assert_eq!(s.keys().collect::<Vec<_>>(), ["", "tracking"], "{s:?}");
        assert_eq!(
            run["status_steps"],
            serde_json::json!({"tracking": run["steps"]})
        );
        assert_eq!(run["status_steps"]["tracking"], s["tracking"] as u64);
    }
}

#[test]
fn without_the_ramp_the_start_breaks_the_limits_unless_they_are_enforced() {
    // No limits, no ramp: the first commands ask for over ten times
    // Franka's acceleration and over twenty times its jerk.
    let free = variant("free.toml", |t| {
        let head = t.split("[limits]").next().unwrap().to_string();
        head + "[path]\nkind = \"circle\"\nradius = 0.05\nperiod = 4.0\n"
    });
    let (code, _, ratios, _) = track(&free);
    assert_eq!(code, 0);
    for (name, r) in &ratios {
        eprintln!("{name} free: peak/limit {r:?}");
        assert!(r[1] > 10.0 && r[2] > 20.0, "{name}: {r:?}");
    }
    // Enforced by scaling, without the ramp: every command respects them.
    // The ZD laws absorb the slowed start and track; NI, which corrects
    // its whole error each step, is held in a limit cycle and fails.
    for policy in ["scale", "saturate"] {
        let p = variant(&format!("{policy}.toml"), |t| {
            t.replace("start_ramp = 0.5", "start_ramp = 0.0")
                .replace("policy = \"scale\"", &format!("policy = \"{policy}\""))
        });
        let (code, v, ratios, counts) = track(&p);
        assert_eq!(code, 1, "NI fails");
        for ((name, r), run) in ratios.iter().zip(v["runs"].as_array().unwrap()) {
            eprintln!("{name} {policy}: peak/limit {r:?}, {}", run["limit_events"]);
            assert!(r.iter().all(|&x| x <= 1.0 + 1e-9), "{name}: {r:?}");
            assert!(run["limit_events"].as_u64().unwrap() > 0);
            let tracked = run["verdict"] == "tracked";
            assert_eq!(tracked, name != "NI", "{name}: {run}");
        }
        // The steps the limits changed say `limited` (or worse).
        for (s, run) in counts.iter().zip(v["runs"].as_array().unwrap()) {
            for (status, n) in s.iter().filter(|(k, _)| !k.is_empty()) {
                assert_eq!(run["status_steps"][status], *n as u64, "{status}: {run}");
            }
            let limited = s.get("limited").copied().unwrap_or(0) as u64;
            assert!(
                limited > 0 && limited <= run["limit_events"].as_u64().unwrap(),
                "{s:?}"
            );
        }
    }
    // Refused: the step that would break a limit is named.
    let p = variant("error.toml", |t| {
        t.replace("start_ramp = 0.5", "start_ramp = 0.0")
            .replace("policy = \"scale\"", "policy = \"error\"")
    });
    let out = zd(&["track", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains(
            "step 1 (t = 0.001000 s): joint \"panda_joint1\" would move with acceleration"
        ),
        "{text}"
    );
}

#[test]
fn bad_limits_are_refused_by_their_key() {
    for (edit, expected) in [
        (
            (
                "acceleration = [15, 7.5, 10, 12.5, 15, 20, 20]",
                "acceleration = [15, 7.5]",
            ),
            "limits.acceleration: 2 values for 7 inputs",
        ),
        (
            ("jerk = [7500,", "jerk = [0,"),
            "limits.jerk[0] = 0: a limit must be positive",
        ),
        (
            ("policy = \"scale\"", "policy = \"slow\""),
            "limits.policy: unknown motion limit policy \"slow\"",
        ),
        (
            ("start_ramp = 0.5", "start_ramp = -1"),
            "limits.start_ramp = -1 s: expected a finite time of at least 0",
        ),
        (
            ("velocity = \"urdf\"", "velocity = \"fast\""),
            "limits.velocity: expected \"urdf\" or a list of 7 numbers, got \"fast\"",
        ),
    ] {
        let p = variant("bad.toml", |t| t.replace(edit.0, edit.1));
        let out = zd(&["track", p.to_str().unwrap()]);
        let err = String::from_utf8(out.stderr).unwrap();
        assert_eq!(out.status.code(), Some(2), "{edit:?}: {err}");
        assert!(err.contains(expected), "{edit:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
}
