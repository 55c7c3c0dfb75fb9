//! Trust at the edges (docs/reliability.md, "Verdicts and refusals"): the
//! scenarios of `tests/scenarios/` with the verdict and exit status each
//! must give, the inputs refused before anything runs, and the memory of a
//! long run with every output.

mod common;
use common::{repo, zd};

fn shipped(name: &str) -> String {
    repo()
        .join("tests/scenarios")
        .join(name)
        .display()
        .to_string()
}

/// A scenario written beside the shipped ones (so its relative paths hold).
fn variant(name: &str, from: &str, edit: impl Fn(String) -> String) -> String {
    let text = std::fs::read_to_string(shipped(from)).unwrap();
    let path = repo()
        .join("tests/scenarios")
        .join(format!("{}-{name}", std::process::id()));
    std::fs::write(&path, edit(text)).unwrap();
    path.display().to_string()
}

/// [`run_json`] of a [`variant`], which is removed afterwards.
fn run_variant(
    name: &str,
    from: &str,
    edit: impl Fn(String) -> String,
) -> (i32, serde_json::Value) {
    let p = variant(name, from, edit);
    let out = run_json(&p);
    std::fs::remove_file(&p).unwrap();
    out
}

/// [`refused`] of a [`variant`], which is removed afterwards.
fn refused_variant(name: &str, from: &str, edit: impl Fn(String) -> String) -> (i32, String) {
    let p = variant(name, from, edit);
    let out = refused(&p);
    std::fs::remove_file(&p).unwrap();
    out
}

fn run_json(path: &str) -> (i32, serde_json::Value) {
    let out = zd(&["track", path, "--json"]);
    let v = serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!("{path}: {e}: {}", String::from_utf8_lossy(&out.stderr));
    });
    (out.status.code().unwrap(), v)
}

/// `(exit status, the one stderr line)` of a refused scenario.
fn refused(path: &str) -> (i32, String) {
    let out = zd(&["track", path]);
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.trim_end().lines().count(), 1, "{path}: {err}");
    assert!(out.stdout.is_empty(), "nothing ran for {path}");
    (out.status.code().unwrap(), err)
}

#[test]
fn runs_that_did_not_track_fail_with_their_reasons() {
    // A 7-joint arm from its singular mid-range start: every update damped,
    // about 5 mm off on a 5 cm circle.
    let (code, v) = run_json(&shipped("arm7-singular-start.toml"));
    assert_eq!(code, 1);
    assert_eq!(v["tolerance"], 5e-4);
    for r in v["runs"].as_array().unwrap() {
        assert_eq!(r["verdict"], "failed", "{r}");
        let w: Vec<&str> = r["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w.as_str().unwrap())
            .collect();
        assert!(w[0].contains("exceeds the tolerance 5.000e-4 m"), "{w:?}");
        assert!(w.iter().any(|w| w.contains("updates were damped")), "{w:?}");
        assert!(r["msste"].as_f64().unwrap() > 1e-3);
    }
    // Out of reach: a 10 m circle.
    let (code, v) = run_json(&shipped("panda-10m-circle.toml"));
    assert_eq!(code, 1);
    assert_eq!(v["tolerance"], 0.1);
    let runs = v["runs"].as_array().unwrap();
    assert!(runs.iter().all(|r| r["verdict"] == "failed"), "{v}");
    assert!(runs.iter().all(|r| r["msste"].as_f64().unwrap() > 1.0));
}

#[test]
fn a_tolerance_can_be_given() {
    // The same singular start judged against 1 cm: within it, but damped.
    let (code, v) = run_variant("tol.toml", "arm7-singular-start.toml", |t| {
        t.replace("tau = 0.001", "tau = 0.001\ntolerance = 0.01")
    });
    assert_eq!(code, 0);
    assert_eq!(v["tolerance"], 0.01);
    for r in v["runs"].as_array().unwrap() {
        assert_eq!(r["verdict"], "degraded", "{r}");
    }
}

#[test]
fn inputs_that_cannot_work_are_refused_before_anything_runs() {
    for (name, needle) in [
        (
            "arm5-pose.toml",
            "task: the pose task has 6 rows but the chain has only 5 actuated joints",
        ),
        (
            "theta0-outside-limits.toml",
            "theta0: joint \"panda_joint4\" is at 0.5, outside its limits [-3.0718, -0.0698]",
        ),
        (
            "waypoints-no-z.toml",
            "the rows are t,x,y without z, but the position task is 3-D",
        ),
        (
            "aliased-circle.toml",
            "tau = 1e-3 s samples the circle path's period of 1e-6 s fewer than 20 times",
        ),
    ] {
        let (code, err) = refused(&shipped(name));
        assert_eq!(code, 2, "{name}");
        assert!(err.contains(needle), "{name}: {err}");
        assert!(
            err.contains(name),
            "{name}: the message names the file: {err}"
        );
    }
}

#[test]
fn underactuated_tasks_run_in_least_squares_by_opt_in() {
    let (_, v) = run_variant("ls.toml", "arm5-pose.toml", |t| {
        t.replace("tau = 0.001", "tau = 0.001\nunderactuated = true")
    });
    let r = &v["runs"][0];
    let w = r["warnings"].to_string();
    assert!(
        w.contains("least-squares tracking: the pose task has 6 rows but the chain has 5 joints"),
        "{w}"
    );
    assert_ne!(r["verdict"], "tracked");
}

#[test]
fn waypoints_must_cover_the_run_and_keep_their_columns() {
    let dir = std::env::temp_dir().join(format!("zd-trust-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("w.csv");
    let scenario = |rows: &str| {
        std::fs::write(&csv, rows).unwrap();
        variant("wp.toml", "waypoints-no-z.toml", |t| {
            t.replace("xy-waypoints.csv", &csv.display().to_string())
        })
    };
    let p = scenario("t,x,y,z\n0,0.3,0,0.5\n0.5,0.31,0,0.5\n");
    let (code, err) = refused(&p);
    assert_eq!(code, 2);
    assert!(
        err.contains("run from t = 0 s to t = 0.5 s, but the run needs [0, 1] s"),
        "{err}"
    );
    let p = scenario("t,x,y,z\n# a comment\n0,0.3,0,0.5\n0.5,0.31,0\n1,0.3,0,0.5\n");
    let (code, err) = refused(&p);
    assert_eq!(code, 2);
    assert!(
        err.contains("CSV line 4: 3 columns, but line 3 has 4"),
        "{err}"
    );
    std::fs::remove_file(&p).unwrap();
}

#[test]
fn messages_name_the_field() {
    for (name, from, to, needle) in [
        (
            "nan-radius",
            "radius = 0.1",
            "radius = nan",
            "radius = NaN must be finite and positive",
        ),
        (
            "tau-string",
            "tau = 0.001",
            "tau = \"0.001\"",
            "tau: expected a number of seconds, got a string",
        ),
        (
            "tiny-tau",
            "tau = 0.001",
            "tau = 1e-300",
            "duration / tau = 1.000e300 updates for tau = 1e-300 s",
        ),
        (
            "too-many",
            "duration = 1.0",
            "duration = 1e6",
            "duration / tau = 1000000000 updates",
        ),
    ] {
        let (code, err) = refused_variant(&format!("{name}.toml"), "aliased-circle.toml", |t| {
            t.replace("period = 1e-6", "period = 1.0").replace(from, to)
        });
        assert_eq!(code, 2, "{name}");
        assert!(err.contains(needle), "{name}: {err}");
        assert!(
            !err.contains("OneOrMany") && !err.contains("untagged"),
            "{err}"
        );
    }
    // The sum over all runs is capped too.
    let (_, err) = refused_variant("total.toml", "aliased-circle.toml", |t| {
        t.replace("period = 1e-6", "period = 1.0")
            .replace("duration = 1.0", "duration = 1e5")
            .replace(
                "algorithms = [\"NI\"]",
                "algorithms = [\"NI\", \"ZD-I\", \"ZD-III\"]",
            )
    });
    assert!(
        err.contains("3e8 updates in all (3 algorithms x 1 values of tau)")
            || err.contains("300000000 updates in all"),
        "{err}"
    );
    // A chain without joints is named as such (not blamed on h).
    let urdf = std::env::temp_dir().join(format!("zd-one-link-{}.urdf", std::process::id()));
    std::fs::write(&urdf, "<robot name=\"cube\"><link name=\"box\"/></robot>").unwrap();
    let (code, err) = refused_variant("cube.toml", "aliased-circle.toml", |t| {
        t.replace(
            "../../crates/zd-kinematics/robots/planar5.urdf",
            &urdf.display().to_string(),
        )
        .replace("theta0 = [0.5, 0.5, 0.5, 0.5, 0.5]\n", "")
        .replace("period = 1e-6", "period = 1.0")
    });
    assert_eq!(code, 2);
    assert!(
        err.contains("urdf: the chain from \"box\" to \"box\" has no actuated joints"),
        "{err}"
    );
}

#[test]
fn output_files_are_opened_before_the_runs() {
    let p = shipped("panda-10m-circle.toml");
    for flag in ["--csv", "--plot"] {
        let out = zd(&["track", &p, flag, "/no/such/dir/out.svg"]);
        assert_eq!(out.status.code(), Some(2), "{flag}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(&format!("{flag}: cannot create")), "{err}");
        assert!(out.stdout.is_empty(), "no run happened before the error");
    }
}

#[test]
fn a_million_step_run_streams_its_csv_in_bounded_memory() {
    let dir = std::env::temp_dir().join(format!("zd-trust-mem-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = variant("long.toml", "aliased-circle.toml", |t| {
        t.replace("period = 1e-6", "period = 10.0")
            .replace("duration = 1.0", "duration = 1000.0")
    });
    let (csv, svg) = (dir.join("long.csv"), dir.join("long.svg"));
    let (status, said, peak_kb, _) = watched(&[
        "track",
        &p,
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
    ]);
    std::fs::remove_file(&p).unwrap();
    assert!(status.success());
    // A million steps would show a progress bar on a terminal; into a pipe
    // nothing is drawn, and stderr only says which files were written.
    assert!(
        said.lines().all(|l| l.starts_with("wrote ")),
        "stderr of a run into a pipe: {said}"
    );
    assert_eq!(said.lines().count(), 2, "{said}");
    assert!(peak_kb > 0, "no memory reading");
    assert!(peak_kb < 150 * 1024, "peak resident memory {peak_kb} kB");
    // Every instant is in the CSV (header + 10^6 + 1 rows); the SVG is decimated.
    let lines =
        std::io::BufRead::lines(std::io::BufReader::new(std::fs::File::open(&csv).unwrap()))
            .count();
    assert_eq!(lines, 1_000_002);
    let svg_len = std::fs::metadata(&svg).unwrap().len();
    assert!(svg_len < 2_000_000, "SVG of {svg_len} bytes");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Runs `zd` with `args`, stdout to nowhere and stderr into a pipe; its
/// exit status, stderr, peak resident memory (kB) and wall time (s).
fn watched(args: &[&str]) -> (std::process::ExitStatus, String, u64, f64) {
    let started = std::time::Instant::now();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_zd"))
        .args(args)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = child.stderr.take().unwrap();
    let errors = std::thread::spawn(move || {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut stderr, &mut text).unwrap();
        text
    });
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak_kb = 0u64;
    let status = loop {
        if let Ok(text) = std::fs::read_to_string(&status_file) {
            if let Some(line) = text.lines().find(|l| l.starts_with("VmHWM:")) {
                let kb: u64 = line.split_whitespace().nth(1).unwrap().parse().unwrap();
                peak_kb = peak_kb.max(kb);
            }
        }
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    (
        status,
        errors.join().unwrap(),
        peak_kb,
        started.elapsed().as_secs_f64(),
    )
}

#[test]
fn memory_does_not_grow_with_the_run_and_a_long_run_into_a_pipe_says_how_far() {
    // 10⁶ and 10⁷ updates: the per-update times are kept in a fixed
    // histogram, so the peak is the same (the old per-update vector cost
    // 80 MB more at 10⁷). A 10⁸-step run stays under 50 MB the same way.
    let run = |steps: &str| {
        let p = variant(&format!("mem{steps}.toml"), "aliased-circle.toml", |t| {
            t.replace("period = 1e-6", "period = 10.0")
                .replace("duration = 1.0", &format!("duration = {steps}"))
        });
        let out = watched(&["track", &p]);
        std::fs::remove_file(&p).unwrap();
        out
    };
    let (s6, e6, m6, _) = run("1000.0");
    let (s7, e7, m7, seconds) = run("10000.0");
    assert!(s6.success() && s7.success(), "{e6} {e7}");
    assert!(m6 > 0 && m7 > 0, "no memory reading");
    assert!(
        m7 < 50 * 1024,
        "peak resident memory {m7} kB at 10^7 updates"
    );
    assert!(m7 < m6 + 8 * 1024, "{m6} kB at 10^6, {m7} kB at 10^7");
    // Into a pipe: nothing for 10⁶ steps; a line every five seconds beyond.
    assert_eq!(e6, "");
    assert!(
        e7.lines()
            .all(|l| l.starts_with("zd track: ") && l.contains("% (")),
        "{e7}"
    );
    if seconds > 6.0 {
        assert!(!e7.is_empty(), "{seconds:.1} s without a progress line");
    }
}

#[test]
fn a_million_step_plot_of_four_algorithms_is_a_small_svg() {
    let p = variant("four.toml", "aliased-circle.toml", |t| {
        t.replace("period = 1e-6", "period = 10.0")
            .replace("duration = 1.0", "duration = 1000.0")
            .replace(
                "algorithms = [\"NI\"]",
                "algorithms = [\"NI\", \"DIK\", \"ZD-I\", \"ZD-III\"]",
            )
    });
    let svg = std::env::temp_dir().join(format!("zd-four-{}.svg", std::process::id()));
    let out = zd(&["track", &p, "--plot", svg.to_str().unwrap()]);
    std::fs::remove_file(&p).unwrap();
    assert!(
        out.status.code().is_some_and(|c| c <= 1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let len = std::fs::metadata(&svg).unwrap().len();
    std::fs::remove_file(&svg).unwrap();
    assert!(len < 2_000_000, "SVG of {len} bytes");
}

#[test]
fn kinematics_warns_of_q_outside_the_limits_and_bench_refuses_underactuated_tasks() {
    let panda = repo().join("crates/zd-kinematics/robots/panda.urdf");
    let panda = panda.to_str().unwrap();
    let out = zd(&["kinematics", "--urdf", panda, "--q", "0,0,0,0.5,0,1,0"]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.starts_with("warning: --q: joint \"panda_joint4\" is at 0.5, outside its limits"),
        "{err}"
    );
    let arm5 = repo().join("tests/robots/arm5.urdf");
    let arm5 = arm5.to_str().unwrap();
    let out = zd(&[
        "bench",
        "--urdf",
        arm5,
        "--task",
        "pose",
        "--updates",
        "100",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--task: the pose task has 6 rows") && err.contains("--underactuated"),
        "{err}"
    );
    let out = zd(&[
        "bench",
        "--urdf",
        arm5,
        "--task",
        "pose",
        "--updates",
        "100",
        "--underactuated",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_damping_table_sets_the_threshold() {
    // A threshold above every sigma_min of the singular start's neighbourhood
    // damps every update when no exact step is taken within the velocity
    // limits; with them (the default) the steps the joints can take are
    // exact. A zero threshold damps none and the exactly singular start is
    // an error of the run (failed, exit 1).
    let (code, v) = run_variant("damp.toml", "arm7-singular-start.toml", |t| {
        t.replace(
            "[path]",
            "[damping]\nthreshold = 0.5\nmax_damping = 0.01\nexact_within_limits = false\n\n[path]",
        )
    });
    assert_eq!(code, 1);
    assert_eq!(v["runs"][0]["damped_steps"], 4000);
    let (_, v) = run_variant("damp-exact.toml", "arm7-singular-start.toml", |t| {
        t.replace(
            "[path]",
            "[damping]\nthreshold = 0.5\nmax_damping = 0.01\n\n[path]",
        )
    });
    let damped = v["runs"][0]["damped_steps"].as_u64().unwrap();
    assert!((1..4000).contains(&damped), "{damped}");
    let (code, v) = run_variant("nodamp.toml", "arm7-singular-start.toml", |t| {
        t.replace(
            "[path]",
            "[damping]\nthreshold = 0.0\nmax_damping = 0.0\n\n[path]",
        )
    });
    assert_eq!(code, 1);
    let w = v["runs"][0]["warnings"][0].as_str().unwrap();
    assert!(
        w.contains("the run ended in an error") && w.contains("singular"),
        "{w}"
    );
    assert!(
        w.contains("arm7-singular-start") || w.contains("nodamp.toml"),
        "names the scenario: {w}"
    );
    let (code, err) = refused_variant("baddamp.toml", "arm7-singular-start.toml", |t| {
        t.replace("[path]", "[damping]\nthreshold = -1\n\n[path]")
    });
    assert_eq!(code, 2);
    assert!(
        err.contains("damping.threshold = -1: must be finite and at least 0"),
        "{err}"
    );
}

#[test]
fn a_servo_plant_is_simulated_and_its_lag_fails_the_runs() {
    let path = repo()
        .join("scenarios/panda-servo.toml")
        .display()
        .to_string();
    let (code, v) = run_json(&path);
    assert_eq!(code, 1, "every run lags past its tolerance");
    assert_eq!(v["plant"]["description"], "servo gain 0.1");
    let msste = |i: usize| v["runs"][i]["msste"].as_f64().unwrap();
    // The lag of a first-order servo (docs/real-plants.md): NI τv/kp, ZD-III
    // (8/18)(1 − kp)τv/(kp·h), with v = 0.0785 m/s, kp = h = 0.1.
    let v_tip = 2.0 * std::f64::consts::PI * 0.05 / 4.0;
    assert!(
        (msste(0) / (1e-3 * v_tip / 0.1) - 1.0).abs() < 0.01,
        "{}",
        msste(0)
    );
    let zd3 = 8.0 / 18.0 * 0.9 * 1e-3 * v_tip / 0.01;
    assert!((msste(2) / zd3 - 1.0).abs() < 0.01, "{}", msste(2));
    for i in 0..3 {
        assert_eq!(v["runs"][i]["verdict"], "failed");
    }
}

#[test]
fn a_bad_plant_is_refused_by_its_key() {
    let servo = repo().join("scenarios/panda-servo.toml");
    let text = std::fs::read_to_string(&servo).unwrap();
    for (edit, expected) in [
        ("servo_gain = 1.5", "plant.servo_gain: 1.5 is not in (0, 1]"),
        (
            "servo_gain = 0.1\nservo_time_constant = 0.01",
            "plant: servo_gain and servo_time_constant: give one of them",
        ),
        (
            "servo_gain = 0.1\nnoise_sigma = -1.0",
            "plant.noise_sigma: -1 must be finite and non-negative",
        ),
        ("servo_gain = 0.1\nlag = 2", "unknown field `lag`"),
    ] {
        let p = repo().join(format!("scenarios/{}-bad-plant.toml", std::process::id()));
        std::fs::write(&p, text.replace("servo_gain = 0.1        # fraction of the gap closed per step (or servo_time_constant, s)", edit)).unwrap();
        let (code, err) = refused(&p.display().to_string());
        std::fs::remove_file(&p).unwrap();
        assert_eq!(code, 2);
        assert!(err.contains(expected), "{edit}: {err}");
    }
}

#[test]
fn a_law_that_knows_the_servo_tracks_through_it() {
    let servo = repo().join("scenarios/panda-servo.toml");
    let text = std::fs::read_to_string(&servo).unwrap();
    let known = text
        .replace("# [model]", "[model]")
        .replace("# servo_gain = 0.1", "servo_gain = 0.1");
    let p = repo().join(format!("scenarios/{}-known-servo.toml", std::process::id()));
    std::fs::write(&p, &known).unwrap();
    let (code, v) = run_json(&p.display().to_string());
    std::fs::remove_file(&p).unwrap();
    assert_eq!(code, 0);
    assert_eq!(
        v["model"]["description"],
        "measured history, servo gain 0.1"
    );
    let msste = |i: usize| v["runs"][i]["msste"].as_f64().unwrap();
    // NI and ZD-I keep their ideal-plant lags; ZD-III its 1e-12 m.
    assert!(
        msste(0) < 1e-4 && msste(2) < 1e-11,
        "{} {}",
        msste(0),
        msste(2)
    );
    for (edit, expected) in [
        (
            "history = \"guess\"",
            "model.history: unknown history \"guess\": expected one of measured, commanded",
        ),
        (
            "estimate_window = 20",
            "model.estimate_window: only with servo_gain = \"estimate\"",
        ),
        (
            "servo_gain = \"estimate\"\nestimate_window = 1",
            "model.servo_gain estimate window = 1 is invalid: a window of 2 to 100000 steps",
        ),
        (
            "servo_gain = \"guess\"",
            "model.servo_gain: expected a number in (0, 1] or \"estimate\", got \"guess\"",
        ),
        (
            "latency = -2",
            "latency: expected a whole number of steps >= 0, got -2",
        ),
        ("servo_gain = 1.5", "model.servo_gain = 1.5"),
    ] {
        let bad = known.replace(
            "servo_gain = 0.1      # the law",
            &format!("{edit}\n# the law"),
        );
        let p = repo().join(format!("scenarios/{}-bad-model.toml", std::process::id()));
        std::fs::write(&p, bad).unwrap();
        let (code, err) = refused(&p.display().to_string());
        std::fs::remove_file(&p).unwrap();
        assert_eq!(code, 2);
        assert!(err.contains(expected), "{edit}: {err}");
    }
}

#[test]
fn a_law_that_estimates_the_servo_tracks_through_it() {
    let servo = repo().join("scenarios/panda-servo.toml");
    let text = std::fs::read_to_string(&servo).unwrap();
    let estimating = text
        .replace("# [model]", "[model]")
        .replace("# servo_gain = 0.1", "servo_gain = \"estimate\"");
    let p = repo().join(format!("scenarios/{}-estimate.toml", std::process::id()));
    std::fs::write(&p, &estimating).unwrap();
    let (code, v) = run_json(&p.display().to_string());
    std::fs::remove_file(&p).unwrap();
    assert_eq!(code, 0, "{v}");
    assert_eq!(
        v["model"]["description"],
        "measured history, servo gain estimated over 50 steps"
    );
    assert_eq!(
        (
            v["model"]["servo_gain"].as_str(),
            v["model"]["estimate_window"].as_u64()
        ),
        (Some("estimate"), Some(50))
    );
    for run in v["runs"].as_array().unwrap() {
        let kp = run["servo_gain"].as_f64().unwrap();
        assert!((kp - 0.1).abs() < 1e-9, "{run}");
    }
    assert!(v["runs"][2]["msste"].as_f64().unwrap() < 1e-11, "{v}");
}

#[test]
fn a_law_that_knows_the_latency_tracks_through_it() {
    let servo = repo().join("scenarios/panda-servo.toml");
    let text = std::fs::read_to_string(&servo).unwrap();
    let late = text
        .replace("servo_gain = 0.1        # fraction", "# fraction")
        .replace(
            "# latency = 0           # steps between",
            "latency = 2 # steps between",
        )
        .replace("# [model]", "[model]")
        .replace(
            "# latency = 0           # steps to",
            "latency = 2 # steps to",
        );
    let p = repo().join(format!("scenarios/{}-late.toml", std::process::id()));
    std::fs::write(&p, &late).unwrap();
    let (code, v) = run_json(&p.display().to_string());
    std::fs::remove_file(&p).unwrap();
    assert_eq!(v["plant"]["description"], "ideal servo, latency 2 steps");
    assert_eq!(
        (
            v["plant"]["latency"].as_u64(),
            v["plant"]["servo_gain"].is_null()
        ),
        (Some(2), true)
    );
    assert_eq!(
        v["model"]["description"],
        "measured history, latency 2 steps"
    );
    assert_eq!(v["model"]["history"], "measured");
    assert_eq!(code, 0, "{v}");
    assert!(v["runs"][2]["msste"].as_f64().unwrap() < 1e-11, "{v}");
}
