//! Scenarios whose runs could not be told apart or judged: duplicate
//! algorithms, several user formulas, a start ramp that covers the
//! steady-state window, a run too short to judge.

mod common;
use common::{json, repo, zd};

/// Example 1's planar arm at 10 ms with `algorithms` and `extra` lines.
fn scenario(name: &str, algorithms: &str, extra: &str) -> String {
    let dir = repo()
        .join("target")
        .join(format!("zd-edges-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = repo().join("crates/zd-kinematics/robots/planar5.urdf");
    let text = format!(
        "urdf = {:?}\ntask = \"planar\"\ntheta0 = [0.5235987755982988, 0.5235987755982988, 0.5235987755982988, 0.5235987755982988, 0.5235987755982988]\ntau = 0.01\nduration = 20.0\nalgorithms = {algorithms}\nderivative = \"known\"\n{extra}\n[path]\nkind = \"clover\"\nradius = 0.5\nperiod = 10.0\n",
        urdf.display().to_string()
    );
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    file.display().to_string()
}

fn refused(file: &str) -> String {
    let out = zd(&["track", file]);
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    err
}

#[test]
fn the_same_algorithm_twice_is_refused_naming_both() {
    for (list, words) in [
        (
            r#"["NI", "NI"]"#,
            r#"algorithms[1] = "NI" is the same algorithm as algorithms[0] = "NI""#,
        ),
        (
            r#"["ZD-III", "lzlm-2018"]"#,
            r#"algorithms[1] = "lzlm-2018" is the same algorithm as algorithms[0] = "ZD-III""#,
        ),
        (r#"["8/18,1/18,-6/18,-5/18,2/18", "ZD-III"]"#, "(ZD-III)"),
    ] {
        let err = refused(&scenario("dup.toml", list, ""));
        assert!(err.contains(words), "{list}: {err}");
    }
}

#[test]
fn user_formulas_get_labels_of_their_own_with_their_coefficients() {
    let s = scenario(
        "users.toml",
        r#"["26/51, -5/34, -3/17, -19/102, -1/17, 1/17", "7/12, -3/8, 0, -1/12, -1/4, 1/8", "ZD-III"]"#,
        "",
    );
    let doc = json(&["track", &s, "--json"]);
    let runs = doc["runs"].as_array().unwrap();
    let labels: Vec<&str> = runs
        .iter()
        .map(|r| r["algorithm"].as_str().unwrap())
        .collect();
    assert_eq!(labels, ["user-1", "user-2", "ZD-III"]);
    assert_eq!(runs[1]["coefficients"][0], "7/12");
    assert!(runs[2].get("coefficients").is_none());
    // --plot-run takes a label, or another name of the algorithm.
    let svg = std::path::Path::new(&s).with_extension("svg");
    for run in ["user-2@0.01", "lzlm-2018@0.01"] {
        let out = zd(&[
            "track",
            &s,
            "--plot",
            svg.to_str().unwrap(),
            "--plot-run",
            run,
        ]);
        assert!(
            out.status.success(),
            "{run}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
}

#[test]
fn runs_that_cannot_be_judged_are_refused_naming_the_minimum() {
    for ramp in ["10.5", "1e300"] {
        let err = refused(&scenario(
            "ramp.toml",
            r#"["NI"]"#,
            &format!("[limits]\nstart_ramp = {ramp}"),
        ));
        assert!(
            err.contains("limits.start_ramp = ") && err.contains("start_ramp <= 10 s"),
            "{err}"
        );
        assert!(!err.contains("00000000000"), "{err}");
    }
    let short = scenario("short.toml", r#"["NI"]"#, "");
    let text = std::fs::read_to_string(&short)
        .unwrap()
        .replace("duration = 20.0", "duration = 0.02");
    std::fs::write(&short, text).unwrap();
    let err = refused(&short);
    assert!(
        err.contains("need between 20 (a steady-state window of 10)"),
        "{err}"
    );
}

#[test]
fn an_output_never_overwrites_an_input_or_another_output() {
    let s = scenario("outputs.toml", r#"["ZD-III"]"#, "");
    let before = std::fs::read_to_string(&s).unwrap();
    let urdf = repo().join("crates/zd-kinematics/robots/planar5.urdf");
    let dir = std::path::Path::new(&s).parent().unwrap().to_path_buf();
    let same = dir.join("same.svg");
    for (args, words) in [
        (vec!["--csv", s.as_str()], "--csv: "),
        (
            vec!["--csv", urdf.to_str().unwrap()],
            "is one of the files this run reads",
        ),
        (
            vec![
                "--csv",
                same.to_str().unwrap(),
                "--plot",
                same.to_str().unwrap(),
            ],
            "is also the output of --csv",
        ),
    ] {
        let mut all = vec!["track", s.as_str()];
        all.extend(args);
        let out = zd(&all);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(words), "{err}");
        assert!(
            out.stdout.is_empty(),
            "nothing ran: {}",
            String::from_utf8_lossy(&out.stdout)
        );
    }
    assert_eq!(std::fs::read_to_string(&s).unwrap(), before);
    // Through another spelling of the same file, too.
    let dotted = format!(
        "{}/./{}",
        dir.display(),
        std::path::Path::new(&s)
            .file_name()
            .unwrap()
            .to_string_lossy()
    );
    let out = zd(&["track", &s, "--csv", &dotted]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&s).unwrap(), before);
}

#[test]
fn a_plot_of_runs_that_all_ended_in_an_error_is_no_file_and_exit_1() {
    let dir = repo()
        .join("target")
        .join(format!("zd-edges-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let urdf = repo().join("crates/zd-kinematics/robots/panda.urdf");
    let file = dir.join("err.toml");
    std::fs::write(
        &file,
        format!(
            "urdf = {:?}\nbase = \"panda_link0\"\ntip = \"panda_hand_tcp\"\ntask = \"pose\"\ntheta0 = [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]\ntau = 0.001\nduration = 1.0\nalgorithms = [\"NI\", \"ZD-III\"]\n[limits]\nvelocity = [0.001, 0.001, 0.001, 0.001, 0.001, 0.001, 0.001]\npolicy = \"error\"\n[path]\nkind = \"circle\"\nradius = 0.05\nperiod = 4.0\n",
            urdf.display().to_string()
        ),
    )
    .unwrap();
    let png = dir.join("err.png");
    let _ = std::fs::remove_file(&png);
    let out = zd(&[
        "track",
        file.to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("no run finished; nothing to draw, no file written"),
        "{err}"
    );
    assert!(!png.exists());
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains("zd-part"))
        .collect();
    assert!(leftovers.is_empty(), "{leftovers:?}");
}

#[test]
fn values_that_cannot_work_are_refused_when_read() {
    for (extra, words) in [
        (
            "[plant]\nquantization = 5e-324",
            "plant.quantization: 5e-324 rad or m per count is below 1e-15",
        ),
        (
            "[plant]\nservo_time_constant = 1e300",
            "plant.servo_time_constant = 1e300 s: at tau = 0.01 s the servo closes under 1e-9",
        ),
        (
            "[plant]\nservo_gain = 1e-300",
            "plant.servo_gain: 1e-300 per step is below 1e-9",
        ),
        (
            "[plant]\nlatency = 2000",
            "plant.latency = 2000 steps: not shorter than the run at tau = 0.01 s (2000 steps)",
        ),
    ] {
        let err = refused(&scenario("plant.toml", r#"["ZD-III"]"#, extra));
        assert!(err.contains(words), "{extra}: {err}");
    }
}

#[test]
fn messages_name_the_users_words() {
    let out = zd(&["formula", "analyze", "--name", "ZD-III", "--h", "nan"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--h: the gain h must be finite and positive, got NaN"),
        "{err}"
    );
    let thirty = vec!["1/30"; 30].join(",");
    let out = zd(&["formula", "analyze", "--coeffs", &thirty]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("at most 12 instants (coefficients), got 30"),
        "{err}"
    );
}

#[test]
fn a_path_of_huge_coordinates_gets_a_tolerance_of_its_size() {
    let dir = repo()
        .join("target")
        .join(format!("zd-edges-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("huge.csv"),
        "t,x,y\n0,0,0\n10,1e200,1e200\n20,0,0\n",
    )
    .unwrap();
    let s = scenario("huge.toml", r#"["NI"]"#, "");
    let text = std::fs::read_to_string(&s)
        .unwrap()
        .replace(
            "kind = \"clover\"\nradius = 0.5\nperiod = 10.0",
            "kind = \"waypoints\"\nfile = \"huge.csv\"",
        )
        .replace("derivative = \"known\"", "derivative = \"unknown\"");
    std::fs::write(&s, text).unwrap();
    let out = zd(&["track", &s]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("tolerance 1.414e198 m"),
        "{text} {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn the_formula_list_keeps_its_columns() {
    let out = zd(&["formula", "list"]);
    let text = String::from_utf8(out.stdout).unwrap();
    // The order columns ("derivative" O(τ^3), "tracking" O(τ^4)) end at the
    // same character on every line, however long a tracker's name
    // ("ZD-III-W5"); the last line says which error each is.
    let end = |line: &str, word: &str, len: usize| {
        let byte = line.find(word).unwrap();
        line[..byte].chars().count() + len
    };
    let mut lines: Vec<&str> = text.lines().collect();
    let legend = lines.pop().unwrap();
    assert!(legend.starts_with("derivative: the formula's truncation error in the derivative; tracking: the steady-state tracking error"), "{legend}");
    let header = end(lines[0], "derivative", 10);
    let tracking = end(lines[0], "tracking", 8);
    for l in &lines[1..] {
        assert_eq!(end(l, "O(τ^", 6), header, "{text}");
        let second = l.rfind("O(τ^").unwrap();
        assert_eq!(l[..second].chars().count() + 6, tracking, "{text}");
    }
    let zd3 = lines.iter().find(|l| l.contains(" ZD-III ")).unwrap();
    assert!(zd3.contains("O(τ^3)     O(τ^4)"), "{zd3}");
}

#[test]
fn limits_a_command_broke_anyway_get_a_warning_and_numbers_stay_short() {
    let text = std::fs::read_to_string(repo().join("scenarios/panda-limits.toml")).unwrap();
    let text = text
        .replace(
            "velocity = \"urdf\"",
            "velocity = [0.2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]",
        )
        .replace(
            "acceleration = [15, 7.5, 10, 12.5, 15, 20, 20]",
            "acceleration = [1, 1, 1, 1, 1, 1, 1]",
        )
        .replace(
            "jerk = [7500, 3750, 5000, 6250, 7500, 10000, 10000]",
            "jerk = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5]",
        )
        .replace("\"../crates/", &format!("\"{}/crates/", repo().display()));
    let dir = repo()
        .join("target")
        .join(format!("zd-edges-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("conflict.toml");
    std::fs::write(&file, text).unwrap();
    let out = zd(&["track", file.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.lines().any(|l| l.starts_with("warning: ")
            && l.contains("jerk reached")
            && l.contains("times its limit on panda_joint")
            && l.contains("(peak ")
            && l.contains("try \"qp\"")),
        "{stdout}"
    );
    // A gain NI does not read, shown as a reader can take it.
    let s = scenario("h.toml", r#"["NI"]"#, "");
    let t = std::fs::read_to_string(&s)
        .unwrap()
        .replace("algorithms = [\"NI\"]", "algorithms = [\"NI\"]\nh = 1e300");
    std::fs::write(&s, t).unwrap();
    let out = zd(&["track", &s]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("h = 1e300)"), "{stdout}");
}
