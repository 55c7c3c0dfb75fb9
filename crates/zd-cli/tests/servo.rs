//! `zd servo`: a second-order servo's sampled model and its inverse's pole.

mod common;
use common::{json, zd};

#[test]
fn the_inverse_of_a_stiff_servo_is_stable_and_of_a_soft_one_fragile() {
    let rows = json(&[
        "servo",
        "--kp",
        "4500",
        "--kv",
        "450",
        "--inertia",
        "0.5",
        "--json",
    ]);
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 4, "the default taus");
    let at = |i: usize, k: &str| rows[i][k].as_f64().unwrap();
    // 1 ms: a steady gain of tau kp/kv = 0.01, the command pole -0.742.
    assert!((at(2, "tau") - 1e-3).abs() < 1e-15);
    assert!(
        (at(2, "steady_gain") - 0.00995).abs() < 1e-4,
        "{}",
        at(2, "steady_gain")
    );
    assert!((at(2, "command_pole") + 0.742).abs() < 1e-3);
    assert_eq!(rows[2]["verdict"], "stable");
    // The static gain is 1: 1 + a1 + a2 = b0 + b1.
    let dc = 1.0 + at(2, "a1") + at(2, "a2") - at(2, "b0") - at(2, "b1");
    assert!(dc.abs() < 1e-14, "{dc}");
    let soft = json(&[
        "servo",
        "--kp",
        "450",
        "--kv",
        "45",
        "--inertia",
        "1.4",
        "--tau",
        "0.001",
        "--json",
    ]);
    assert!(soft[0]["verdict"].as_str().unwrap().starts_with("fragile"));
    // A simulator's one semi-implicit Euler step has no delayed term.
    let euler = json(&[
        "servo",
        "--kp",
        "4500",
        "--kv",
        "450",
        "--inertia",
        "0.5",
        "--tau",
        "0.001",
        "--euler-substeps",
        "1",
        "--json",
    ]);
    assert!(euler[0]["b1"].as_f64().unwrap().abs() < 1e-15);
}

#[test]
fn bad_parameters_are_named_in_one_line() {
    for (args, says) in [
        (&["--kp", "-1", "--inertia", "1"][..], "servo kp"),
        (&["--kp", "1", "--inertia", "0"][..], "servo inertia"),
        (
            &["--kp", "1", "--inertia", "1", "--tau", "0"][..],
            "--tau: 0 must be finite and positive",
        ),
        (&["--kp", "1", "--inertia", "1", "--tau", "x"][..], "--tau"),
    ] {
        let mut all = vec!["servo"];
        all.extend_from_slice(args);
        let out = zd(&all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains(says) && err.lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}

/// `--kp 1e300 --inertia 1e-300`: each valid, but kp/inertia overflows
/// and the sampled coefficients are NaN. Refused in one line naming the
/// arguments and the coefficient, in text and in `--json` alike, never
/// called `stable` with null numbers.
#[test]
fn coefficients_that_are_not_numbers_are_refused() {
    for json_flag in [false, true] {
        let mut args = vec!["servo", "--kp", "1e300", "--inertia", "1e-300"];
        if json_flag {
            args.push("--json");
        }
        let out = zd(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(
            out.stdout.is_empty(),
            "{}",
            String::from_utf8_lossy(&out.stdout)
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(
            err.contains("--kp 1e300 --kv 0 --inertia 1e-300 at --tau 0.005: servo a1 = NaN is invalid: a sampled coefficient must be finite"),
            "{err}"
        );
    }
}

/// `--euler-substeps 1000000000` took 37 s; refused at once at the one cap
/// every servo model shares (MAX_EULER_SUBSTEPS, 10 000), which is taken.
#[test]
fn euler_substeps_past_the_cap_are_refused() {
    let base = [
        "servo",
        "--kp",
        "4500",
        "--kv",
        "450",
        "--inertia",
        "0.5",
        "--tau",
        "0.001",
    ];
    let start = std::time::Instant::now();
    let mut args = base.to_vec();
    args.extend(["--euler-substeps", "1000000000"]);
    let out = zd(&args);
    assert!(start.elapsed().as_secs_f64() < 10.0);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(
        err.trim(),
        "zd: error: servo euler_substeps = 1000000000 is invalid: 0 (sampled exactly) to 10000 substeps"
    );
    let mut args = base.to_vec();
    args.extend(["--euler-substeps", "10000", "--json"]);
    let rows = json(&args);
    // 10 000 substeps are close to the exact step: the steady gain ~0.00995.
    let gain = rows[0]["steady_gain"].as_f64().unwrap();
    assert!((gain - 0.00995).abs() < 1e-4, "{gain}");
}
